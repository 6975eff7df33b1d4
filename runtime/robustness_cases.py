"""The robustness grid's cases (:mod:`~zmpkit.runtime.robustness_grid`): the axes chosen and their
values checked (one line each, runtime.options), the one-factor cases (each axis at each end, the
rest nominal), the seeded random combinations, and the MuJoCo walk's options of a case (the one place
an axis's ``target`` becomes options)."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import load, manifest, options as checks
from .robustness_grid import AXES, CONTROL_TIMESTEP, NOISE, PUSH_STEP, STEPS

BY_NAME = {axis.name: axis for axis in AXES}
ROLES = ("leg", "foot", "trunk", "trunk_inertia")


def axes(names=None, attached=False):
    """The grid's axes: ``names`` (default every one), each checked to be declared; the ``plant``
    axis only with a robot file to attach (``attached``)."""
    if names is None:
        names = [axis.name for axis in AXES if attached or axis.target != "plant"]
    if isinstance(names, str) or not all(isinstance(name, str) for name in names):
        raise ValueError(f"option 'axes' must be a list of axis names, got {names!r}")
    for name in names:
        checks.choice("axes", name, tuple(BY_NAME))
        if BY_NAME[name].target == "plant" and not attached:
            raise ValueError("axis 'plant' walks a robot file: give mjcf=(file, names by role)")
    if not names:
        raise ValueError("option 'axes' is empty: name at least one axis of the grid")
    return [BY_NAME[name] for name in dict.fromkeys(names)]


def value(axis, given):
    """``given`` checked against ``axis``'s range: one line naming the axis."""
    if axis.kind == "choice":
        return checks.choice(axis.name, given, axis.choices)
    if axis.kind == "whole":
        return checks.whole(axis.name, given, axis.low, axis.high)
    return checks.number(axis.name, given, axis.low, axis.high)


def nominal(overrides=None):
    """{axis: its nominal value}, with ``overrides`` (axis -> value, each checked) in place."""
    overrides = {} if overrides is None else overrides
    if not isinstance(overrides, dict):
        raise ValueError(f"option 'nominal' must be a dict of axis -> value, got {overrides!r}")
    out = {axis.name: axis.nominal for axis in AXES}
    for name, given in overrides.items():
        checks.choice("nominal", name, tuple(BY_NAME))
        out[name] = value(BY_NAME[name], given)
    return out


def one_factor_cases(chosen, base):
    """[(label, {axis: value})]: "nominal", then each axis of ``chosen`` at each of its ends that is
    not its nominal in ``base`` (its other values ``base``'s but for its ``alongside``)."""
    cases = [("nominal", dict(base))]
    for axis in chosen:
        for end in axis.ends:
            if end != base[axis.name]:
                cases.append((f"{axis.name}={end:g}" if not isinstance(end, str) else f"{axis.name}={end}",
                              {**base, **dict(axis.alongside), axis.name: end}))
    return cases


def random_cases(chosen, base, n, seed):
    """[(label, {axis: value})]: ``n`` combinations of every axis of ``chosen`` that is ``random``,
    each drawn uniformly over its range (a choice, a whole number: each value alike) by numpy's
    generator seeded ``seed``: the same cases for the same seed."""
    n = checks.whole("n_random", n, 0, 10 ** 6)
    seed = checks.whole("seed", seed, 0, 2 ** 63 - 1)
    rng = np.random.default_rng(seed)
    drawn = [axis for axis in chosen if axis.random]
    cases = []
    for i in range(n):
        values = dict(base)
        for axis in drawn:
            if axis.kind == "choice":
                values[axis.name] = axis.choices[int(rng.integers(len(axis.choices)))]
            elif axis.kind == "whole":
                values[axis.name] = int(rng.integers(axis.low, axis.high + 1))
            else:
                values[axis.name] = float(rng.uniform(axis.low, axis.high))
        cases.append((f"random {i}", values))
    return cases


@lru_cache(maxsize=None)
def mass_roles(name):
    """{role: the model's parameters of it}: each mass parameter [kg] (inertia [kg m^2]) of ``name``
    doubled in turn and the floating export's legs (runtime/mujoco/legs.py, the bodies the MJCF
    builds) read again: a parameter that changes the trunk's parts' mass is the trunk's, its parts'
    inertia the trunk inertia's, the declared foot's mass the foot's, any leg segment's parts the leg's."""
    from .mujoco.legs import legs

    entry = manifest()["models"][name]
    chain = entry["mjcf"]
    declared = {p["name"]: p["value"] for p in entry["parameters"]}
    base = legs(name, chain, load(name).mjcf_geometry())
    roles = {role: [] for role in ROLES}
    for p in entry["parameters"]:
        if p["unit"] not in ("kg", "kg m^2") or not declared[p["name"]]:
            continue
        other = legs(name, chain, load(name, **{p["name"]: 2 * declared[p["name"]]}).mjcf_geometry())
        changed = {
            "trunk": [t.mass for t in base.trunk] != [t.mass for t in other.trunk],
            "trunk_inertia": [t.inertia for t in base.trunk] != [t.inertia for t in other.trunk],
            "foot": base.foot_mass != other.foot_mass,
            "leg": [[q.key() for q in s.parts] for s in base.segments] != [[q.key() for q in s.parts]
                                                                           for s in other.segments],
        }
        for role, yes in changed.items():
            if yes:
                roles[role].append(p["name"])
    return {role: tuple(found) for role, found in roles.items()}


def case_options(name, values, seed=0, steps=STEPS, attached=None, controller="mass_aware"):
    """The MuJoCo walk's options (runtime.mujoco.simulate) of the case ``values`` ({axis: value},
    every axis) of model ``name``: zmpkit's law ``controller`` (the walk's option), ``steps`` asked, the floating plant
    (or ``attached``, a robot file's plant, for ``plant="attached"``), the senses with ``seed``."""
    from .mujoco import Sensors

    entry = manifest()["models"][name]
    declared = {p["name"]: p["value"] for p in entry["parameters"]}
    roles = mass_roles(name)
    params, senses, options, push = {}, {}, {}, {}
    for axis in AXES:
        given = values[axis.name]
        kind, _, key = axis.target.partition(":")
        if given is None:  # the model's own (the declared foot, the walk's mu)
            continue
        if kind == "mass":
            for parameter in roles[key]:
                params[parameter] = given * declared[parameter] if axis.kind == "scale" else given
        elif kind == "option" and key in ("viscous", "coulomb"):
            options[key] = [float(given)] * len(entry["coordinates"])
        elif kind == "option":
            options[key] = given
        elif kind == "gait":
            options[key] = given * entry["gait"][key]
        elif kind == "rate":
            options.update(control_dt=1.0 / given, dt=CONTROL_TIMESTEP)
        elif kind == "senses" and key == "noise":
            senses["noise"] = {channel: given * sigma for channel, sigma in NOISE.items()}
        elif kind == "senses":
            senses[key] = given
        elif kind == "push":
            push[key] = given
        elif kind == "plant" and given == "attached":
            if attached is None:
                raise ValueError("axis 'plant' = 'attached' walks a robot file: give mjcf=(file, names by role)")
            options["plant"] = attached
    if push.get("impulse"):  # t in the step's rhythm of the case's gait
        gait = {key: options.get(key, entry["gait"][key]) for key in ("step_length", "v_ref")}
        at = (PUSH_STEP + push["phase"]) * gait["step_length"] / gait["v_ref"]
        sign = 1.0 if push["direction"] == "forward" else -1.0
        options["push"] = (at, sign * push["impulse"], push["duration"])
    options = {"controller": controller, "steps": steps, "sensors": Sensors(**senses, seed=seed), **options}
    if "plant" in options:  # the file's own contact, cone and friction
        for key in ("contact", "cone", "friction"):
            options.pop(key, None)
    else:
        options["base"] = "floating"
    # the controller keeps the declared model: the plant's changed masses are its error
    return {**options, "params": params, "controller_params": {key: declared[key] for key in params}}
