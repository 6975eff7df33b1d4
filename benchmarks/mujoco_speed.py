"""Wall time per simulated second: the compiled controller in MuJoCo (runtime.mujoco.simulate, a
Python loop over MuJoCo steps) against zmpkit's compiled rollout (runtime.simulate), same model,
same step (0.25 ms), the same single-support phase, side by side in one run.

    python benchmarks/mujoco_speed.py
"""
import time

from zmpkit import runtime
from zmpkit.runtime import mujoco as zm


def per_second(run, repeat=3):
    best = None
    for _ in range(repeat):
        start = time.perf_counter()
        r = run()
        wall = time.perf_counter() - start
        best = wall / r.t[-1] if best is None else min(best, wall / r.t[-1])
    return best


def main():
    print(f"{'model':12s} {'mujoco [s/s]':>13s} {'compiled [s/s]':>15s} {'ratio':>8s}")
    for name in ("articulated", "prismatic"):
        r = zm.simulate(name)
        sole = dict(heel=r.options["heel"] + zm.MARGIN, toe=r.options["toe"] - zm.MARGIN)
        mj = per_second(lambda: zm.simulate(name))
        compiled = per_second(lambda: runtime.simulate(name, dt=zm.TIMESTEP, steps=1, **sole))
        print(f"{name:12s} {mj:13.4f} {compiled:15.6f} {mj / compiled:8.0f}")


if __name__ == "__main__":
    main()
