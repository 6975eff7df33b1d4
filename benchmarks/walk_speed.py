"""Walking speed figures from one run: 10 s of walking at 1 kHz in compiled C, the same RK4
loop in Python over sympy.lambdify functions, and scipy's solve_ivp on the same closed loop.

Run: python benchmarks/walk_speed.py
"""
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from zmpkit import derive, runtime
from zmpkit.runtime import walk

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import reference  # noqa: E402  (the test oracle: the same loop in Python)

NAME = "articulated"


class Lambdified:
    """The model functions as sympy.lambdify (numpy) callables: what the Python loop calls."""

    def __init__(self, name, p):
        leg = derive.model(name)
        sub = dict(zip(leg.parameters, p))
        q, dq, tau = leg.coordinates, leg.velocities, leg.torques
        law = leg.control
        self._trunk = sp.lambdify([q], list(leg.trunk.xreplace(sub)))
        self._jac = sp.lambdify([q], list(leg.jacobian.xreplace(sub)))
        self._fd = sp.lambdify([q, dq, tau], list(leg.forward_dynamics.xreplace(sub)))
        self._ctl = sp.lambdify([q, dq, law.references, law.gains, law.sole],
                                [list(law.tau.xreplace(sub)), law.delta_saturated.xreplace(sub), law.u.xreplace(sub)])

    def trunk(self, q):
        return np.array(self._trunk(q))

    def trunk_jacobian(self, q):
        return np.array(self._jac(q))

    def forward_dynamics(self, q, dq, tau):
        return np.array(self._fd(q, dq, tau))

    def control(self, q, dq, ref, gains, sole):
        tau, delta, u = self._ctl(q, dq, ref, gains, sole)
        return np.array(tau), float(delta), float(u)


def main():
    duration = 10.0
    # 10 s at the default v_ref and step length is 15 steps; walk far enough to fill 10 s
    opts = walk.walk_options(NAME, steps=15)
    model = runtime.load(NAME)
    q0, dq0 = reference.start(model, opts)
    best = min(_timed(lambda: walk.simulate(NAME, steps=15)) for _ in range(20))
    r = walk.simulate(NAME, steps=15)
    simulated = r.t[-1]
    c_10s = best * duration / simulated
    print(f"compiled rollout: {simulated:.2f} s simulated in {best * 1e3:.2f} ms -> 10 s of walking in "
          f"{c_10s * 1e3:.2f} ms (goal <= 20 ms)")

    lam = Lambdified(NAME, model.p)
    limits = [(-np.inf, np.inf)] * 2
    n = int(round(1.0 / opts["dt"]))  # 1 s of the Python loop, scaled to 10 s
    py = _timed(lambda: reference.rollout(lam, dict(opts, steps=10_000), limits, n))
    py_10s = py * duration / ((n - 1) * opts["dt"])
    print(f"Python RK4 loop over sympy.lambdify: 10 s of walking in {py_10s:.2f} s "
          f"-> compiled is {py_10s / c_10s:.0f}x faster (goal >= 100x)")

    # solve_ivp on the same closed loop over one stance phase (no stepping: the events need the gait)
    def rhs(t, s):
        ref = np.array([model.trunk(q0)[0] + opts["v_ref"] * t, opts["v_ref"], opts["y_ref"]])
        tau, _, _ = model.control(s[:2], s[2:], ref, [opts["k_px"], opts["k_vx"], opts["k_py"], opts["k_vy"]],
                                  [opts["heel"], opts["toe"]])
        return np.concatenate([s[2:], model.forward_dynamics(s[:2], s[2:], tau)])

    stance = float(r.step_times[0])
    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0, stance), np.concatenate([q0, dq0]), method="RK45", rtol=1e-9, atol=1e-12)
    ivp = time.perf_counter() - t0
    err = np.max(np.abs(sol.y[:, -1] - np.concatenate([r.q[r.stepped.argmax() - 1], r.dq[r.stepped.argmax() - 1]])))
    print(f"scipy solve_ivp (RK45, rtol 1e-9) on the first stance phase ({stance:.3f} s): {ivp * 1e3:.1f} ms, "
          f"{sol.nfev} evaluations; scaled to 10 s: {ivp * duration / stance * 1e3:.0f} ms; "
          f"state difference to the compiled RK4 (control held over each 1 ms step) near its end {err:.1e}")


def _timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
