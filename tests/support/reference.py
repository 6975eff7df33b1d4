"""The test oracle of the compiled leg rollout, in Python: the same RK4, control hold, stepping and
events as ``rollout_leg.c.jinja``, written again from the README's description with its own Newton
step, law mapping, option defaults and horizon, over any set of model functions (the compiled ones, or sympy.lambdify ones
for the benchmark). Only the tests and benchmarks use it; it is not in the wheel."""
from __future__ import annotations

import numpy as np

def compensated_add(s, inc, carry):
    """s + inc by compensated (Kahan) summation, as the generated RK4 adds its increment: carry is what
    the previous additions lost to rounding (zeros when s is set anew). Returns (sum, carry)."""
    inc = inc - carry
    total = s + inc
    return total, (total - s) - inc


EVENTS = ("none", "foot_lift", "singular", "unreachable", "out_of_range", "fell", "not_finite", "timeout")


def options(manifest, name, **given):
    """Every option of ``name``'s walk as README states them: each given one, else the rollout's
    default (a number, or [option, factor]: step_trigger = step_length / 2, y0 = y_ref), else the
    model's gait."""
    table = manifest["rollouts"]["leg"]["options"]
    gait = manifest["models"][name]["gait"]
    out = {}
    for refers in (False, True):  # plain defaults first, then those that refer to another option
        for opt in table:
            default = opt["default"]
            if opt["computed"] or isinstance(default, list) != refers:
                continue
            key = opt["name"]
            if given.get(key) is not None:
                out[key] = given[key]
            elif isinstance(default, list):
                out[key] = out[default[0]] * default[1]
            else:
                out[key] = default if default is not None else gait[key]
    return out


def horizon(opts):
    """Samples allotted (README: three times the nominal walk plus 2 s, at most 600 s)."""
    seconds = min(3 * opts["steps"] * opts["step_length"] / opts["v_ref"] + 2, 600)
    return int(round(seconds / opts["dt"])) + 1


def solve2(J, v):
    """x with J x = v for a 2 x 2 J by Cramer's rule (the compiled rollout's method, in its order of
    operations), None if det J is zero or not finite."""
    (a, b), (c, d) = J
    det = a * d - b * c
    if det == 0 or not np.isfinite(det):
        return None
    return np.array([d * v[0] - b * v[1], a * v[1] - c * v[0]]) / det


def newton(fns, q, target, tol=1e-12, iterations=50):
    """trunk(q) = target from q by Newton's method, or None."""
    q = np.array(q, dtype=float)
    for _ in range(iterations):
        e = np.asarray(fns.trunk(q)) - target
        if np.sum(np.abs(e)) < tol:
            return q
        step = solve2(np.asarray(fns.trunk_jacobian(q)).reshape(2, 2), e)
        if step is None:
            return None
        q = q - step
    return None


def start(fns, opts):
    """(q0, dq0) with the trunk at (x0, y0) moving at (vx0, vy0), from q_guess."""
    q = newton(fns, opts["q_guess"], np.array([opts["x0"], opts["y0"]]), tol=1e-13)
    return q, solve2(np.asarray(fns.trunk_jacobian(q)).reshape(2, 2), [opts["vx0"], opts["vy0"]])


def rollout(fns, opts, limits, n_max):
    """(rows, event): rows t, x, y, vx, vy, foot, delta, u, saturated, stepped, tau, q, dq.
    ``fns`` has trunk(q), trunk_jacobian(q), control(q, dq, ref, gains, sole), forward_dynamics(q, dq, tau)."""
    q0, dq0 = start(fns, opts)
    n = len(q0)
    printed = opts["law"] == "printed"  # eq 29 as printed = the derived law, k_px negated, no v_ref
    gains = np.array([-opts["k_px"] if printed else opts["k_px"], opts["k_vx"], opts["k_py"], opts["k_vy"]])
    law_v_ref = 0.0 if printed else opts["v_ref"]
    sole = np.array([opts["heel"], opts["toe"]])
    dt, step = opts["dt"], opts["step_length"]
    s = np.concatenate([q0, dq0]).astype(float)
    carry = np.zeros_like(s)
    foot, steps, stepped = 0.0, 0, 0
    x_ref0 = fns.trunk(s[:n])[0]
    rows = []

    def deriv(state, tau):
        return np.concatenate([state[n:], fns.forward_dynamics(state[:n], state[n:], tau)])

    def kin(state):
        pos = np.asarray(fns.trunk(state[:n]))
        J = np.asarray(fns.trunk_jacobian(state[:n])).reshape(2, 2)
        return pos, J, J @ state[n:]

    def done(event):
        return np.array(rows), event

    for k in range(n_max):
        t = k * dt
        pos, J, vel = kin(s)
        ref = np.array([x_ref0 + opts["v_ref"] * t - foot, law_v_ref, opts["y_ref"]])
        tau, delta, u = fns.control(s[:n], s[n:], ref, gains, sole)
        tau = np.asarray(tau)
        rows.append([t, foot + pos[0], pos[1], vel[0], vel[1], foot, delta, u,
                     float(delta <= sole[0] or delta >= sole[1]), stepped, *tau, *s])
        if not np.all(np.isfinite(rows[-1])):
            return done("not_finite")
        if u >= 0:
            return done("foot_lift")
        if abs(np.linalg.det(J)) < opts["singular_min"] * np.prod(np.linalg.norm(J, axis=0)):
            return done("singular")
        if any(not lo <= v <= hi for v, (lo, hi) in zip(s[:n], limits)):
            return done("out_of_range")
        if pos[1] < opts["y_min"]:
            return done("fell")
        if steps >= opts["steps"]:
            return done("none")
        k1 = deriv(s, tau)
        k2 = deriv(s + 0.5 * dt * k1, tau)
        k3 = deriv(s + 0.5 * dt * k2, tau)
        k4 = deriv(s + dt * k3, tau)
        s, carry = compensated_add(s, dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), carry)
        stepped = 0
        pos, J, vel = kin(s)
        if pos[0] >= opts["step_trigger"] and vel[0] > 0:
            q = newton(fns, q0, np.array([pos[0] - step, pos[1]]))
            if q is None:
                return done("unreachable")
            s = np.concatenate([q, solve2(np.asarray(fns.trunk_jacobian(q)).reshape(2, 2), vel)])
            carry = np.zeros_like(s)
            foot += step
            steps += 1
            stepped = 1
    return done("timeout")
