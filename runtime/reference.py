"""A slow reference of the compiled walking rollout, in Python: the same RK4, control hold,
stepping and events as ``zmpkit_rollout.c``, over any set of model functions (the compiled
ones, or sympy.lambdify ones for the benchmark). For tests and benchmarks only."""
from __future__ import annotations

import numpy as np

from .walk import law_inputs, solve_trunk


def rollout(fns, opts, q0, dq0, limits, n_max):
    """Rows t, x, y, vx, vy, foot, delta, u, saturated, stepped, tau, q, dq as in the C.
    ``fns`` has trunk(q), trunk_jacobian(q), control(q, dq, ref, gains, sole), forward_dynamics(q, dq, tau)."""
    n = len(q0)
    k_px, law_v_ref = law_inputs(opts)
    gains = np.array([k_px, opts["k_vx"], opts["k_py"], opts["k_vy"]])
    sole = np.array([opts["heel"], opts["toe"]])
    dt, step = opts["dt"], opts["step_length"]
    s = np.concatenate([q0, dq0]).astype(float)
    foot, steps, stepped = 0.0, 0, 0
    x_ref0 = fns.trunk(s[:n])[0]
    rows = []

    def deriv(state, tau):
        return np.concatenate([state[n:], fns.forward_dynamics(state[:n], state[n:], tau)])

    def kin(state):
        pos = np.asarray(fns.trunk(state[:n]))
        J = np.asarray(fns.trunk_jacobian(state[:n])).reshape(2, 2)
        return pos, J, J @ state[n:]

    for k in range(n_max):
        t = k * dt
        pos, J, vel = kin(s)
        ref = np.array([x_ref0 + opts["v_ref"] * t - foot, law_v_ref, opts["y_ref"]])
        tau, delta, u = fns.control(s[:n], s[n:], ref, gains, sole)
        tau = np.asarray(tau)
        rows.append([t, foot + pos[0], pos[1], vel[0], vel[1], foot, delta, u,
                     float(delta <= sole[0] or delta >= sole[1]), stepped, *tau, *s])
        if not np.all(np.isfinite(rows[-1])):
            return np.array(rows), "not_finite"
        if u >= 0:
            return np.array(rows), "foot_lift"
        if abs(np.linalg.det(J)) < opts["singular_min"] * np.prod(np.linalg.norm(J, axis=0)):
            return np.array(rows), "singular"
        if any(not lo <= v <= hi for v, (lo, hi) in zip(s[:n], limits)):
            return np.array(rows), "out_of_range"
        if pos[1] < opts["y_min"]:
            return np.array(rows), "fell"
        if steps >= opts["steps"]:
            return np.array(rows), None
        k1 = deriv(s, tau)
        k2 = deriv(s + 0.5 * dt * k1, tau)
        k3 = deriv(s + 0.5 * dt * k2, tau)
        k4 = deriv(s + dt * k3, tau)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        stepped = 0
        pos, J, vel = kin(s)
        if pos[0] >= opts["step_trigger"] and vel[0] > 0:
            q = solve_trunk(fns, q0, np.array([pos[0] - step, pos[1]]))
            if q is None:
                return np.array(rows), "unreachable"
            J = np.asarray(fns.trunk_jacobian(q)).reshape(2, 2)
            s = np.concatenate([q, np.linalg.solve(J, vel)])
            foot += step
            steps += 1
            stepped = 1
    return np.array(rows), "timeout"
