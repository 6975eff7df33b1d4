"""Option checking for every entry point, public API: the compiled engine (rollout_options), MuJoCo
(mujoco.inputs, mujoco.mjcf, the loops), sweeps and the CLI check their options here, and so should
any new entry point, so a value is refused the same way, in one line naming the option and its
range, wherever it is given. ``number``, ``whole``, ``choice`` and ``vector`` check one value;
``check`` one option of the manifest's tables, ``bound`` reads a bound that refers to another.

>>> number("dt", 0.001, 1e-6, 0.05)
0.001
>>> number("dt", 0.0, 0.0, None, strict=True)
Traceback (most recent call last):
...
ValueError: option 'dt' = 0 is out of range (expected > 0)
>>> vector("damping", 0.5, 2, low=0.0)
[0.5, 0.5]
"""
from __future__ import annotations

import math

import numpy as np

REAL = (int, float, np.integer, np.floating)


def is_real(value):
    """A real number (not a bool, which Python counts as an int)."""
    return isinstance(value, REAL) and not isinstance(value, bool)


def bound(bound, values):
    """A bound or default from the manifest: a number, None, or [option, factor] (that option's
    value times factor)."""
    if isinstance(bound, list):
        return values[bound[0]] * bound[1]
    return bound


def number(name, value, low=None, high=None, strict=False):
    """``value`` as a float in [low, high] (``strict``: low itself refused; None: that side open)."""
    if not is_real(value):
        raise TypeError(f"option {name!r} must be a real number, got {type(value).__name__}")
    try:
        value = float(value)
    except OverflowError:
        value = math.inf
    low = -math.inf if low is None else low
    high = math.inf if high is None else high
    if not math.isfinite(value) or value < low or value > high or (strict and value == low):
        shown = f"{value:.6g}" if math.isfinite(value) else str(value)
        raise ValueError(f"option {name!r} = {shown} is out of range (expected {_expected(low, high, strict)})")
    return value


def _expected(low, high, strict=False):
    """The range [low, high] in words ("> 0 and <= 0.05"); no bound at all: finiteness alone."""
    lower = f"{'>' if strict else '>='} {low:g}" if math.isfinite(low) else ""
    upper = f"<= {high:g}" if math.isfinite(high) else ""
    return " and ".join(filter(None, [lower, upper])) or "a finite number"


def whole(name, value, low, high):
    """``value`` as an int in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise ValueError(f"option {name!r} must be a whole number from {low} to {high}, got {value!r}")
    return int(value)


def choice(name, value, choices):
    """``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"option {name!r} must be one of {tuple(choices)}, got {value!r}")
    return value


def vector(name, value, n, low=None, high=None):
    """``value`` as a list of ``n`` finite floats in [low, high]; with a bound given, one number
    serves all n."""
    bounded = low is not None or high is not None
    if bounded and is_real(value):
        value = [value]
    try:
        if isinstance(value, (str, bytes, dict)):  # iterable, but not numbers: "12" is not [1, 2]
            raise TypeError
        vec = list(value)
        if not all(map(is_real, vec)):
            raise TypeError
        vec = [float(v) for v in vec]
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"option {name!r} must be {n} real numbers, got {value!r}") from None
    if bounded and len(vec) == 1:
        vec = vec * n
    if len(vec) != n or not all(map(math.isfinite, vec)):
        raise ValueError(f"option {name!r} must be {n} finite real numbers, got {value!r}")
    low = -math.inf if low is None else low
    high = math.inf if high is None else high
    if any(not low <= v <= high for v in vec):
        raise ValueError(f"option {name!r} must be {n} numbers {_expected(low, high)}, got {value!r}")
    return vec


def check(opt, value, values, n):
    """``value`` of the manifest's option ``opt`` checked against its kind and range (bounds that
    refer to another option read it from ``values``; ``n``: the model's coordinate count)."""
    name, kind = opt["name"], opt["kind"]
    if kind == "real":
        return number(name, value, bound(opt["low"], values), bound(opt["high"], values), opt["strict"])
    if kind == "count":
        return whole(name, value, opt["low"], opt["high"])
    if kind == "choice":
        return choice(name, value, opt["choices"])
    if kind == "vector":
        return vector(name, value, n, low=opt.get("low"))
    if not isinstance(value, dict):
        raise TypeError(f"option {name!r} must be a dict of parameter overrides")
    return dict(value)
