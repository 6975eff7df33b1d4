"""Issue 9's figures, from one run: the paper's massless law on the real-mass plant (its ZMP error and
the step at which it tips), the paper's remedy (a narrower ZMP interval: sweep the sole margin)
against the mass-aware law, the margin the mass-aware law needs with joint friction in the plant,
and the speed of a 10 s biped walk in compiled C against the same walk in Python over the same compiled
calls (tests/support/reference_biped.py: the controller, swing references, plant RK4, events and landings, the
independent rollout the tests check the compiled one against), side by side in one run.

Run: python benchmarks/biped_walk.py [NAME]   (default articulated_biped)
"""
import sys
import time
from pathlib import Path

import numpy as np

from zmpkit import runtime
from zmpkit.runtime import walk

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import reference_biped  # noqa: E402 - the Python rollout lives with the tests it is the oracle of

MARGINS = (0.0, 0.0025, 0.005, 0.0075, 0.01, 0.0125, 0.015, 0.02)
# Joint friction of a small hobby servo's gear train: Coulomb ~0.01 N m (about 1 % of a 1 N m stall
# torque), viscous ~0.002 N m s/rad; on every coordinate.
COULOMB, VISCOUS = 0.01, 0.002
REPEATS = 30  # the compiled walk's best of: it takes ~15 ms, so a busy machine's pauses hit single runs


def row(r):
    s = r.summary
    event = f"{r.event[0]} in step {r.steps + 1}" if r.event else "none"
    return (f"{r.steps:5d}  {event:18s} {s['zmp_error_max'] * 1e3:9.3g} {s['zmp_error_rms'] * 1e3:9.3g} "
            f"{s['mean_speed']:7.4f} {s['rms_height_error'] * 1e3:8.3f}")


HEADER = "steps  event              max|e| mm  RMS e mm   speed   RMS dy mm"


def python_rk4(name, seconds):
    """A lower bound of a Python rollout: the plant alone (whole-robot forward dynamics, RK4 at 1 kHz), the control evaluated every
    step by the compiled law, all through the Python binding: what the C rollout does per step
    without its swing references and events (so a lower bound of a Python rollout's time)."""
    opts = walk.walk_options(name)
    r = walk.simulate(name, steps=1)
    model = runtime.load(name)
    q, dq = r.q[0].copy(), r.dq[0].copy()
    dt = opts["dt"]
    ref, gains = np.array([0.0, opts["v_ref"], opts["y_ref"]]), np.array([opts[k] for k in ("k_px", "k_vx", "k_py", "k_vy")])
    sole, sg = np.array([opts["heel"], opts["toe"], 0.0]), np.array([opts["k_ps"], opts["k_vs"]])
    swing = np.concatenate([q[2:], np.zeros(4)])
    start = time.perf_counter()
    for k in range(int(round(seconds / dt))):
        tau, _, _, _ = model.control(q, dq, ref, gains, sole, swing, sg)
        model.zmp(q, dq, tau)
        model.ground_reaction(q, dq, tau)

        def f(q_, dq_):
            return dq_, model.forward_dynamics(q_, dq_, tau)
        a1, b1 = f(q, dq)
        a2, b2 = f(q + dt / 2 * a1, dq + dt / 2 * b1)
        a3, b3 = f(q + dt / 2 * a2, dq + dt / 2 * b2)
        a4, b4 = f(q + dt * a3, dq + dt * b3)
        q, dq = q + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4), dq + dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
    return time.perf_counter() - start


def main(name="articulated_biped"):
    print(f"{name}: the paper's massless law on the plant with the real masses (default gait)")
    print(HEADER)
    print(row(walk.simulate(name, controller="massless")))
    print("\nthe paper's remedy, a narrower ZMP interval [heel + margin, toe - margin], against the mass-aware law")
    print("margin mm  controller   " + HEADER)
    for margin in MARGINS:
        for controller in ("massless", "mass_aware"):
            print(f"{margin * 1e3:8.2f}   {controller:11s}  " + row(walk.simulate(name, controller=controller, margin=margin)))
    print(f"\njoint friction in the plant (Coulomb {COULOMB} N m, viscous {VISCOUS} N m s/rad per coordinate), "
          "mass-aware law")
    print("margin mm  " + HEADER)
    for margin in MARGINS:
        print(f"{margin * 1e3:8.2f}   " + row(walk.simulate(name, margin=margin, coulomb=COULOMB, viscous=VISCOUS)))

    steps = int(np.ceil(10.0 * walk.walk_options(name)["v_ref"] / walk.walk_options(name)["step_length"])) + 1
    # wall time (the summary's, the rollout call alone) and this thread's CPU time (what other
    # processes on a shared machine do not add to), each the best of its repeats
    best, cpu, simulated = np.inf, np.inf, 0.0
    for _ in range(REPEATS):
        start = time.thread_time()
        r = walk.simulate(name, steps=steps)
        best, cpu, simulated = min(best, r.summary["wall_time"]), min(cpu, time.thread_time() - start), r.t[-1]
    c_10s = best * 10.0 / simulated
    py_best, py_cpu = np.inf, np.inf
    for _ in range(3):
        start, start_cpu = time.perf_counter(), time.thread_time()
        columns, event, _ = reference_biped.rollout(name, r.options)
        py_best, py_cpu = min(py_best, time.perf_counter() - start), min(py_cpu, time.thread_time() - start_cpu)
    py_10s = py_best * 10.0 / simulated
    assert event == "none" and len(columns["t"]) == len(r.t), (event, len(columns["t"]), len(r.t))
    # 0.2 s measured: with its swing references held the robot falls, and by 1 s its state leaves
    # where the dynamics are defined (forward_dynamics refuses the NaN)
    bound_10s = python_rk4(name, 0.2) * 50
    print(f"\nspeed: a 10 s walk ({simulated:.2f} s simulated, {steps} steps, {len(r.t)} samples) in compiled C: "
          f"{c_10s * 1e3:.1f} ms (best of {REPEATS}, {best / len(r.t) * 1e6:.2f} us a sample)")
    print(f"  the same walk in Python over the same compiled calls (tests/support/reference_biped.py): {py_10s:.2f} s "
          f"(best of 3, {py_best / len(r.t) * 1e6:.0f} us a sample); ratio {py_10s / c_10s:.0f}x")
    print(f"  in CPU time of this thread (simulate() whole against the Python rollout): compiled "
          f"{cpu / len(r.t) * 1e6:.2f} us a sample, Python {py_cpu / len(r.t) * 1e6:.0f} us; ratio {py_cpu / cpu:.0f}x")
    print(f"  lower bound of a Python rollout (plant RK4 and the control call only, 0.2 s measured): {bound_10s:.2f} s "
          f"per 10 s; ratio {bound_10s / c_10s:.0f}x")

if __name__ == "__main__":
    main(*sys.argv[1:])
