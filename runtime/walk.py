"""Closed-loop walking of the paper's robots (Section 4) and the point mass (Section 3).

One call runs a whole rollout in compiled C (``zmpkit_rollout.c``): the controller
(NAME_control, eqs 29-30, ZMP saturated to the sole) and the dynamics (NAME_forward_dynamics)
integrated by fixed-step RK4, the control held over each step. No Python runs per step.

The gait: the stance ankle stays put; once the trunk is ``step_trigger`` past it (moving forward;
by default half a step, a symmetric gait),
the swing foot lands one step length ahead and becomes the stance foot; the new stance leg's
joint coordinates follow from the trunk position by inverse kinematics (massless legs).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import _zmpkit, load

EVENTS = {
    1: "foot_lift",  # the vertical reaction would not be positive: beta <= 0
    2: "singular",  # the leg's Jacobian is (near) singular: sin(theta1 - theta2) ~ 0 for the articulated leg
    3: "unreachable",  # no stance-leg configuration puts the trunk where it is (out of reach)
    4: "out_of_range",  # a coordinate left its range (the prismatic leg's length)
    5: "fell",  # the trunk is below the height bound y_min
    6: "not_finite",  # a state or input is not finite
    7: "timeout",  # the steps were not completed in the time allowed
}

# Documented defaults per robot (README, "Walking"). Gains: the closed loop of the derived law is
# beta xdd = -k_px (x - x_ref) - k_vx (xd - v_ref) and c ydd = -k_py (y - y_ref) - k_vy yd.
DEFAULTS = {
    "articulated": dict(v_ref=0.15, y_ref=0.24, step_length=0.10, heel=-0.03, toe=0.05,
                        k_px=0.22, k_vx=0.15, k_py=85.0, k_vy=6.0, steps=20, dt=1e-3,
                        x0=0.0, y0=None, vx0=0.0, vy0=0.0, y_min=0.15, singular_min=0.1, step_trigger=None,
                        q_guess=(0.5, -0.5)),
    "prismatic": dict(v_ref=0.20, y_ref=0.36, step_length=0.12, heel=-0.03, toe=0.05,
                      k_px=0.33, k_vx=0.22, k_py=700.0, k_vy=49.0, steps=20, dt=1e-3,
                      x0=0.0, y0=None, vx0=0.0, vy0=0.0, y_min=0.2, singular_min=0.1, step_trigger=None,
                      q_guess=(0.0, 0.36)),
}
POINT_MASS_DEFAULTS = dict(law="velocity", v_ref=0.3, x_ref=1.0, h_ref=0.8, duration=20.0, dt=1e-3,
                           x0=0.0, y0=0.8, vx0=0.0, vy0=0.0)
LAWS = ("derived", "printed")


@dataclass
class WalkResult:
    """A rollout: arrays per sample (world frame for the trunk; delta relative to the stance ankle)."""

    name: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    foot: np.ndarray
    delta: np.ndarray
    delta_saturated: np.ndarray
    u: np.ndarray
    tau: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    stepped: np.ndarray
    steps: int
    event: tuple | None
    options: dict
    summary: dict = field(default_factory=dict)

    @property
    def step_times(self):
        return self.t[self.stepped]


def _check_number(name, value, low=-math.inf, high=math.inf, strict_low=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"option {name!r} must be a real number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value) or value < low or value > high or (strict_low and value == low):
        bound = f"{'>' if strict_low else '>='} {low}" if math.isfinite(low) else ""
        upper = f"<= {high}" if math.isfinite(high) else ""
        raise ValueError(f"option {name!r} = {value} is out of range (expected {' and '.join(filter(None, [bound, upper]))})")
    return value


MAX_SAMPLES = 20_000_000  # about 2.5 GB of records for a leg: refuse more rather than exhaust memory


def _merge(defaults, options):
    """``defaults`` updated by ``options``, refusing any option it does not know."""
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        raise ValueError(f"unknown option(s) {unknown}; options: {', '.join(sorted(defaults))}")
    return {**defaults, **options}


def _check_samples(n, what):
    if n > MAX_SAMPLES:
        raise ValueError(f"{what} needs {n} samples, more than {MAX_SAMPLES}: use a larger 'dt'")
    return n


def walk_options(name, **options):
    """Every option as used: the robot's defaults updated by ``options``, checked."""
    if name not in DEFAULTS:
        raise ValueError(f"no walking defaults for {name!r}; walking models: {', '.join(sorted(DEFAULTS))}")
    opts = _merge(dict(DEFAULTS[name], law="derived", params={}), options)
    for key in ("v_ref", "k_px", "k_vx", "k_py", "k_vy"):
        opts[key] = _check_number(key, opts[key], 0.0, strict_low=True)
    opts["y_ref"] = _check_number("y_ref", opts["y_ref"], 0.0, strict_low=True)
    opts["step_length"] = _check_number("step_length", opts["step_length"], 0.0, 10.0, strict_low=True)
    opts["dt"] = _check_number("dt", opts["dt"], 0.0, 0.05, strict_low=True)
    opts["heel"] = _check_number("heel", opts["heel"], -1.0, 1.0)
    opts["toe"] = _check_number("toe", opts["toe"], -1.0, 1.0)
    if opts["heel"] >= opts["toe"]:
        raise ValueError(f"option 'heel' ({opts['heel']}) must be behind option 'toe' ({opts['toe']})")
    for key in ("x0", "vx0", "vy0"):
        opts[key] = _check_number(key, opts[key], -1.0, 1.0)
    opts["y0"] = opts["y_ref"] if opts["y0"] is None else _check_number("y0", opts["y0"], 0.0, strict_low=True)
    opts["y_min"] = _check_number("y_min", opts["y_min"], 0.0)
    opts["singular_min"] = _check_number("singular_min", opts["singular_min"], 0.0, 1.0)
    half = opts["step_length"] / 2
    opts["step_trigger"] = half if opts["step_trigger"] is None else _check_number(
        "step_trigger", opts["step_trigger"], -half, opts["step_length"])
    steps = opts["steps"]
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or not 1 <= steps <= 10_000:
        raise ValueError(f"option 'steps' must be a whole number from 1 to 10000, got {steps!r}")
    if opts["law"] not in LAWS:
        raise ValueError(f"option 'law' must be one of {LAWS}, got {opts['law']!r}")
    if not isinstance(opts["params"], dict):
        raise TypeError("option 'params' must be a dict of parameter overrides")
    opts["q_guess"] = tuple(float(v) for v in opts["q_guess"])
    return opts


def solve_trunk(model, q_guess, target, tol=1e-12, iterations=50):
    """The coordinates that put the trunk at ``target``, by Newton's method on the compiled
    kinematics from ``q_guess`` (as the C rollout does at a step), or None if it fails."""
    q = np.array(q_guess, dtype=float)
    for _ in range(iterations):
        err = model.trunk(q) - target
        if np.sum(np.abs(err)) < tol:
            return q
        q = q - np.linalg.solve(model.trunk_jacobian(q).reshape(2, 2), err)
    return None


def initial_state(model, opts):
    """The stance leg's (q, dq) with the trunk at (x0, y0) moving at (vx0, vy0), solved from the
    robot's ``q_guess`` posture."""
    q = solve_trunk(model, opts["q_guess"], np.array([opts["x0"], opts["y0"]]), tol=1e-13)
    if q is None:
        raise ValueError(f"options 'x0', 'y0': the trunk cannot start at ({opts['x0']}, {opts['y0']}), "
                         "out of the leg's reach")
    J = model.trunk_jacobian(q).reshape(2, 2)
    dq = np.linalg.solve(J, [opts["vx0"], opts["vy0"]])
    return q, dq


def law_inputs(opts):
    """The gains and v_ref the compiled law sees. The derived law (eq 29 as corrected) is used as
    is; the printed eq 29, delta = x - k_px (x - x_ref) + k_vx xd, is the derived law with k_px
    negated and v_ref = 0 (tests/test_walk.py checks this identity symbolically)."""
    if opts["law"] == "printed":
        return -opts["k_px"], 0.0
    return opts["k_px"], opts["v_ref"]


def _pack(opts, q0, dq0):
    k_px, law_v_ref = law_inputs(opts)
    head = [opts["dt"], opts["steps"], opts["v_ref"], opts["y_ref"], opts["step_length"], opts["heel"], opts["toe"],
            k_px, opts["k_vx"], opts["k_py"], opts["k_vy"], law_v_ref, opts["y_min"], opts["singular_min"],
            opts["step_trigger"]]
    return np.ascontiguousarray(head + list(q0) + list(dq0), dtype=float)


def max_samples(opts):
    """Time allowed: three times the nominal walk plus 2 s, at most 600 s (then: timeout)."""
    nominal = opts["steps"] * opts["step_length"] / opts["v_ref"]
    return _check_samples(int(min(3 * nominal + 2.0, 600.0) / opts["dt"]) + 1, "the walk")


def simulate(name="articulated", **options):
    """Walk ``name`` (articulated, prismatic) or run the point mass (point_mass); see the module
    docstring. Returns a :class:`WalkResult` whose ``summary`` has the figures of the run."""
    if name == "point_mass":
        return simulate_point_mass(**options)
    opts = walk_options(name, **options)
    model = load(name, **opts["params"])
    q0, dq0 = initial_state(model, opts)
    n = len(q0)
    rec = np.empty((max_samples(opts), 10 + 3 * n))
    start = time.perf_counter()
    code, rows = _zmpkit.walk(name, model.p, _pack(opts, q0, dq0), rec)
    wall = time.perf_counter() - start
    return _result(name, rec[:rows], n, code, opts, wall)


def _result(name, rec, n, code, opts, wall):
    stepped = rec[:, 9].astype(bool)
    event = None if code == 0 else (EVENTS[code], float(rec[-1, 0]))
    result = WalkResult(
        name=name, t=rec[:, 0], x=rec[:, 1], y=rec[:, 2], vx=rec[:, 3], vy=rec[:, 4], foot=rec[:, 5],
        delta=rec[:, 6], u=rec[:, 7], delta_saturated=rec[:, 8].astype(bool), stepped=stepped,
        tau=rec[:, 10:10 + n], q=rec[:, 10 + n:10 + 2 * n], dq=rec[:, 10 + 2 * n:10 + 3 * n],
        steps=int(stepped.sum()), event=event, options=opts)
    result.summary = summarize(result, wall)
    return result


def summarize(r, wall):
    """The figures of a walk: steps, mean speed over the last 10 steps, RMS height error after the
    first step, the ZMP's range against the sole, the time saturated, the event, the wall time."""
    o = r.options
    idx = np.flatnonzero(r.stepped)
    if len(idx) >= 2:
        a, b = idx[max(0, len(idx) - 11)], idx[-1]
        speed = (r.x[b] - r.x[a]) / (r.t[b] - r.t[a])
    else:
        speed = (r.x[-1] - r.x[0]) / max(r.t[-1] - r.t[0], 1e-12)
    after = slice(idx[0], None) if len(idx) else slice(0, None)
    return {
        "steps": r.steps,
        "mean_speed": float(speed),
        "v_ref": o["v_ref"],
        "rms_height_error": float(np.sqrt(np.mean((r.y[after] - o["y_ref"]) ** 2))),
        "delta_min": float(r.delta.min()),
        "delta_max": float(r.delta.max()),
        "heel": o["heel"],
        "toe": o["toe"],
        "time_saturated": float(r.delta_saturated.mean()),
        "event": None if r.event is None else f"{r.event[0]} at t = {r.event[1]:.3f} s",
        "wall_time": wall,
    }


@dataclass
class PointMassResult:
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    delta: np.ndarray
    f_y: np.ndarray
    event: tuple | None
    options: dict
    summary: dict = field(default_factory=dict)


def simulate_point_mass(**options):
    """Eqs 1-2 under eq 9 with eq 14 (law="velocity": xd -> v_ref, eq 17) or eq 18
    (law="regulation": x -> x_ref), by RK4 in compiled C."""
    opts = _merge(dict(POINT_MASS_DEFAULTS, params={}), options)
    if opts["law"] not in ("velocity", "regulation"):
        raise ValueError(f"option 'law' must be 'velocity' (eq 14) or 'regulation' (eq 18), got {opts['law']!r}")
    for key in ("v_ref", "x_ref", "x0", "vx0", "vy0"):
        opts[key] = _check_number(key, opts[key], -100.0, 100.0)
    for key in ("h_ref", "y0"):
        opts[key] = _check_number(key, opts[key], 0.0, 100.0, strict_low=True)
    opts["duration"] = _check_number("duration", opts["duration"], 0.0, 1e4, strict_low=True)
    opts["dt"] = _check_number("dt", opts["dt"], 0.0, 0.05, strict_low=True)
    model = load("point_mass", **opts["params"])
    n = _check_samples(int(round(opts["duration"] / opts["dt"])) + 1, f"option 'duration' = {opts['duration']} s")
    rec = np.empty((n, 7))
    head = [opts["dt"], 0.0 if opts["law"] == "velocity" else 1.0, opts["v_ref"], opts["x_ref"], opts["h_ref"],
            opts["x0"], opts["y0"], opts["vx0"], opts["vy0"]]
    start = time.perf_counter()
    code, rows = _zmpkit.point_mass_rollout(model.p, np.array(head, dtype=float), rec)
    wall = time.perf_counter() - start
    rec = rec[:rows]
    res = PointMassResult(t=rec[:, 0], x=rec[:, 1], y=rec[:, 2], vx=rec[:, 3], vy=rec[:, 4], delta=rec[:, 5],
                          f_y=rec[:, 6], event=None if code == 0 else (EVENTS[code], float(rec[rows - 1, 0])),
                          options=opts)
    res.summary = {"final_x": float(res.x[-1]), "final_vx": float(res.vx[-1]), "final_y": float(res.y[-1]),
                   "law": opts["law"], "event": None if res.event is None else res.event[0], "wall_time": wall}
    return res


def ramp_point_mass(x0=0.0, v0=0.0, delta_lo=-0.05, delta_hi=0.05, T=1.0, y=0.8, g=9.81, dt=1e-3):
    """Section 2 / Figure 3: the point mass at constant height whose ZMP moves from delta_lo to
    delta_hi at constant velocity, xdd = g (x - delta(t)) / y (eq 8), by RK4. Returns (t, x, delta)."""
    n = int(round(T / dt)) + 1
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
