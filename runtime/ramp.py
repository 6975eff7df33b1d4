"""Section 2's toy: the point mass at constant height under a ZMP ramp (Figure 3)."""
from __future__ import annotations

import numpy as np

from . import _models, load, options as checks
from .rollout_options import samples


def ramp_point_mass(x0=0.0, v0=0.0, delta_lo=-0.05, delta_hi=0.05, T=1.0, y=None, g=None, dt=1e-3):
    """Section 2 / Figure 3: the point mass at constant height whose ZMP moves from delta_lo to
    delta_hi at constant velocity, xdd = g (x - delta(t)) / y (eq 8), by RK4. Returns (t, x, delta).
    y and g default to the declared point mass's (its gait's h_ref and its parameter g, from the manifest).
    Every argument is checked by :mod:`zmpkit.runtime.options` (T, y, g, dt > 0, dt <= T, at most the
    rollouts' sample cap), so a bad one is one line naming it, never a ZeroDivisionError."""
    y = _models()["point_mass"]["gait"]["h_ref"] if y is None else y
    g = load("point_mass").parameters["g"] if g is None else g
    x0, v0, delta_lo, delta_hi = (checks.number(k, v) for k, v in
                                  (("x0", x0), ("v0", v0), ("delta_lo", delta_lo), ("delta_hi", delta_hi)))
    T, y, g = (checks.number(k, v, 0.0, strict=True) for k, v in (("T", T), ("y", y), ("g", g)))
    dt = checks.number("dt", dt, 0.0, T, strict=True)
    n = samples(T, dt, "ramp_point_mass")
    t = np.arange(n) * dt
    ramp = lambda s: delta_lo + (delta_hi - delta_lo) / T * s  # noqa: E731
    f = lambda s, z: np.array([z[1], g * (z[0] - ramp(s)) / y])  # noqa: E731
    z = np.array([x0, v0], dtype=float)
    xs = np.empty(n)
    for k in range(n):
        xs[k] = z[0]
        s = t[k]
        k1 = f(s, z)
        k2 = f(s + dt / 2, z + dt / 2 * k1)
        k3 = f(s + dt / 2, z + dt / 2 * k2)
        k4 = f(s + dt, z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return t, xs, ramp(t)
