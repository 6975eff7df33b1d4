"""Section 2's toy: the point mass at constant height under a ZMP ramp (Figure 3)."""
from __future__ import annotations

import numpy as np

from . import load, model_entries, options as checks
from .rollout_options import samples


def ramp_point_mass(x0=0.0, v0=0.0, delta_lo=-0.05, delta_hi=0.05, T=1.0, y=None, g=None, dt=1e-3):
    """Section 2 / Figure 3: the point mass at constant height y whose ZMP moves from delta_lo to
    delta_hi at constant velocity over T, by RK4 of the compiled point_mass's own functions: its
    dynamics (eqs 1-6, 11) under its vertical law (eq 9) holding the height at y (h_ref = y, from
    rest at y, so f_y = m g and ydd = 0: eq 8, xdd = g (x - delta(t)) / y). Returns (t, x, delta).
    The compiled rollout cannot run it: its ZMP is a feedback law of the state (eq 14 or 18), not a
    given delta(t). y and g default to the declared point mass's (its gait's h_ref and its parameter
    g, from the manifest). Every argument is checked by :mod:`zmpkit.runtime.options` (T, y, g, dt > 0,
    dt <= T, at most the rollouts' sample cap), so a bad one is one line naming it, never a
    ZeroDivisionError."""
    x0, v0, delta_lo, delta_hi = (checks.number(k, v) for k, v in
                                  (("x0", x0), ("v0", v0), ("delta_lo", delta_lo), ("delta_hi", delta_hi)))
    for key, value in (("T", T), ("y", y), ("g", g)):
        if value is not None or key == "T":
            checks.number(key, value, 0.0, strict=True)
    y = model_entries()["point_mass"]["gait"]["h_ref"] if y is None else y
    mass = load("point_mass") if g is None else load("point_mass", g=g)
    dt = checks.number("dt", dt, 0.0, T, strict=True)
    n = samples(T, dt, "ramp_point_mass")
    t = np.arange(n) * dt
    ramp = lambda s: delta_lo + (delta_hi - delta_lo) / T * s  # noqa: E731
    height = np.array([y], dtype=float)

    def rate(s, z):  # d(x, y, xd, yd)/dt at time s
        return np.concatenate([z[2:], mass.dynamics(z, [ramp(s)], mass.vertical_law(z, height))])

    z = np.array([x0, y, v0, 0.0], dtype=float)
    xs = np.empty(n)
    for k in range(n):
        xs[k] = z[0]
        s = t[k]
        k1 = rate(s, z)
        k2 = rate(s + dt / 2, z + dt / 2 * k1)
        k3 = rate(s + dt / 2, z + dt / 2 * k2)
        k4 = rate(s + dt, z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return t, xs, ramp(t)
