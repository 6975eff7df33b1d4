"""The options of a sweep's runs: what a sweep of a model may vary (simulate's options and
``OVERRIDES.NAME``, one model parameter of an option of parameter overrides), the swept values folded
into simulate's options and checked, and the default gait a sweep varies."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import load, manifest
from .sweep_rows import NEEDS
from .walk import option_table, walk_options


@lru_cache(maxsize=None)
def override_options(name):
    """The options of ``name``'s rollout that are parameter overrides by name (kind ``params``)."""
    return tuple(o["name"] for o in option_table(name) if o["kind"] == "params")


def _split(name, key):
    """'OVERRIDES.NAME' -> ('OVERRIDES', 'NAME') for an option of parameter overrides, else None."""
    option, dot, parameter = key.partition(".")
    return (option, parameter) if dot and option in override_options(name) else None


def sweepable(name):
    """Every option a sweep of ``name`` may vary: simulate's options and ``OVERRIDES.NAME`` for
    each option of parameter overrides (``params.m``, ``controller_params.m_link``). Only a walk
    (a rollout recording :data:`~zmpkit.runtime.sweep_rows.NEEDS`) can be summarized in a row."""
    overrides = override_options(name)
    options = set(walk_options(name)) - set(overrides)
    m = manifest()
    recorded = {column["name"] for column in m["rollouts"][m["models"][name]["rollout"]["kind"]]["record"]}
    missing = [column for column in NEEDS if column not in recorded]
    if missing:
        raise ValueError(f"sweep summarizes walks; {name}'s rollout records no {', '.join(missing)}")
    return options | {f"{option}.{key}" for option in overrides for key in load(name).parameters}


def check_overrides(name, grid):
    """Each value of a swept parameter, checked as the model would (once the sweep is counted)."""
    for key, values in grid.items():
        if _split(name, key):
            for value in values:
                try:
                    load(name, **{_split(name, key)[1]: plain_scalar(value)})
                except TypeError as exc:
                    raise ValueError(f"grid option {key!r}: {exc}") from None


def plain_scalar(value):
    """A numpy scalar as the Python scalar (small to pickle, plain in the table)."""
    return value.item() if isinstance(value, np.generic) else value


def simulate_options(name, fixed, values, index=None):
    """simulate's options for one run (``index``; None: the fixed options alone): ``OVERRIDES.NAME``
    entries folded into the dict ``OVERRIDES`` (over the fixed one); checked."""
    options = fold_options(name, fixed, values)
    try:
        walk_options(name, **options)
    except (ValueError, TypeError) as exc:
        raise ValueError(str(exc) if index is None else f"run {index} ({describe_values(values)}): {exc}") from None
    return options


def fold_options(name, fixed, values):
    """simulate's options for the swept ``values`` over ``fixed``, unchecked: ``OVERRIDES.NAME``
    entries folded into the dict ``OVERRIDES`` (over the fixed one)."""
    given = {**fixed, **values}
    options = {key: value for key, value in given.items() if _split(name, key) is None}
    for key, value in given.items():
        if _split(name, key):
            option, parameter = _split(name, key)
            base = options.get(option, {})
            if not isinstance(base, dict):
                raise ValueError(f"option {option!r} must be a dict of parameter overrides, got {base!r}")
            options[option] = {**base, parameter: value}
    return options


def describe_values(values):
    """A run's swept values as one line's words, ``key=value, ...`` (what a bad run's error names)."""
    return ", ".join(f"{key}={value!r}" for key, value in values.items())


def default_gait(name, keys, **fixed):
    """The value of each option in ``keys`` in the gait the sweep varies (defaults plus ``fixed``); a
    parameter not overridden is the model's (for a biped's controller: the plant's, its default)."""
    opts = walk_options(name, **simulate_options(name, fixed, {}))
    parameters = load(name, **opts["params"]).parameters

    def value(key):
        split = _split(name, key)
        if split is None:  # a per-coordinate option (friction) equal on every coordinate is that one number
            same = isinstance(opts[key], list) and len(set(opts[key])) == 1
            return opts[key][0] if same else opts[key]
        option, parameter = split
        return opts[option].get(parameter, parameters[parameter])
    return [value(key) for key in keys]
