"""Wall time per simulated second: the compiled controller in MuJoCo (runtime.mujoco.simulate, a
Python loop over MuJoCo steps) against zmpkit's compiled rollout (runtime.simulate), same model,
same step (0.25 ms), side by side in one run: the massless legs' single-support phase, the bipeds'
walk (mass-aware law, ``--steps`` steps; the MuJoCo run may end sooner, in an event: it is printed),
every walk at a 1 mm sole margin (MARGIN: at the sole's very edge MuJoCo's box foot rocks), on the
tuned stiff contact and the stance-rooted plant (contact="stiff", base="stance": the walks these figures
time are model-exact on them; the floating plant's native loop: benchmarks/mujoco_native.py).

    python benchmarks/mujoco_speed.py [--steps 3] [--repeat 3]
"""
import argparse
import time

from zmpkit import runtime
from zmpkit.runtime import mujoco as zm

MARGIN = 1e-3  # m: the sole margin both runs of a model pass (the rollout's own default is 0)


def per_second(run, repeat):
    """The best wall time per simulated second over ``repeat`` runs, and the last run."""
    best, r = None, None
    for _ in range(repeat):
        start = time.perf_counter()
        r = run()
        wall = time.perf_counter() - start
        best = wall / r.t[-1] if best is None else min(best, wall / r.t[-1])
    return best, r


def cases(steps):
    """(model, MuJoCo run, the compiled rollout of the same walk) per walking model, by rollout kind."""
    for name in runtime.models():
        kind = (runtime.manifest()["models"][name]["rollout"] or {}).get("kind")
        if kind == "leg":
            yield (name, lambda n=name: zm.simulate(n, margin=MARGIN, contact="stiff", base="stance"),
                   lambda n=name: runtime.simulate(n, dt=zm.TIMESTEP, steps=1, margin=MARGIN))
        elif kind == "biped":
            yield (name, lambda n=name: zm.simulate(n, steps=steps, margin=MARGIN, contact="stiff", base="stance"),
                   lambda n=name: runtime.simulate(n, dt=zm.TIMESTEP, margin=MARGIN, steps=steps))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3, help="biped steps per run (default 3)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure, the best kept (default 3)")
    args = parser.parse_args(argv)
    print(f"{'model':18s} {'mujoco [s/s]':>13s} {'compiled [s/s]':>15s} {'ratio':>7s}  mujoco run")
    for name, mujoco_run, compiled_run in cases(args.steps):
        mj, r = per_second(mujoco_run, args.repeat)
        compiled, _ = per_second(compiled_run, args.repeat)
        ending = "none" if r.event is None else f"{r.event[0]} at {r.event[1]:.3f} s"
        print(f"{name:18s} {mj:13.4f} {compiled:15.6f} {mj / compiled:7.0f}  {r.t[-1]:.2f} s simulated, "
              f"{r.steps} steps, event {ending}")


if __name__ == "__main__":
    main()
