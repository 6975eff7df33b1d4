"""The bipeds walking in MuJoCo (issue 10): per biped and controller, steps walked, the event (for the
massless law: the step and time at which it tips or falls), CoP - delta (max over every sample; max,
RMS and 99th percentile without the 20 ms after each landing; the max also without the 2 ms after
each change of the contact set), the stance foot's pitch and slip, and the same walk in zmpkit's own
rollout at the same step and margin; then the sole margin against the foot's pitch. The walks pass
``--margin`` (1 mm: at the sole's very edge MuJoCo's box foot rocks; the rollout's own default is 0),
on the stance-rooted, model-exact plant (base="stance"; the floating robot, the default:
benchmarks/robot_baseline.py) and the tuned stiff contact (contact="stiff"; MuJoCo's default contact: the same).

    python benchmarks/mujoco_walk.py [--model NAME ...] [--steps 20] [--margin 0.001] [--margins 0 0.0005 0.001 0.002]
"""
import argparse
import sys
from pathlib import Path

from zmpkit import runtime
from zmpkit.runtime import mujoco as zm

sys.path.insert(0, str(Path(__file__).resolve().parent))  # walk_row, beside this script wherever it is loaded from
from walk_row import ending, millimetres  # noqa: E402


def row(label, r):
    s = r.summary
    figures = millimetres(r, "cop_error_max_all", "cop_error_max", "cop_error_rms", "cop_error_p99",
                          "cop_error_max_settled", width=8)
    return (f"{label:24s} {r.steps:5d}  {ending(r):24s} {figures} {s['foot_pitch_max']:9.2e} "
            f"{s['foot_slip_max'] * 1e3:8.4f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", nargs="*", default=None, help="bipeds to walk (default: every biped)")
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--margin", type=float, default=1e-3, help="sole margin of the walks [m] (default 1 mm)")
    parser.add_argument("--margins", type=float, nargs="*", default=[0.0, 0.0005, 0.001, 0.002],
                        help="sole margins [m] for the mass-aware law (4 steps each)")
    args = parser.parse_args(argv)
    models = args.model or [n for n in runtime.models()
                            if (runtime.manifest()["models"][n]["rollout"] or {}).get("kind") == "biped"]
    print(f"{'run':24s} {'steps':>5s}  {'event':24s} {'max all':>8s} {'max':>8s} {'RMS':>8s} {'p99':>8s} "
          f"{'settled':>8s} {'pitch':>9s} {'slip':>8s}   (CoP - delta and slip in mm, pitch in rad)")
    for name in models:
        print(f"{name}  ({runtime.load(name).parameter_text})", flush=True)
        for law in ("mass_aware", "massless"):
            r = zm.simulate(name, controller=law, steps=args.steps, margin=args.margin, contact="stiff", base="stance")
            print(row(f"{law}", r), flush=True)
            own = runtime.simulate(name, controller=law, steps=args.steps, dt=zm.TIMESTEP, margin=r.options["margin"])
            ending = "none" if own.event is None else f"{own.event[0]} at {own.event[1]:.4f} s"
            print(f"{'  zmpkit rollout':24s} {own.steps:5d}  {ending:24s} (same step and margin)", flush=True)
        for margin in args.margins:
            walked = zm.simulate(name, steps=4, margin=margin, contact="stiff", base="stance")
            print(row(f"mass_aware margin {margin * 1e3:g} mm", walked), flush=True)


if __name__ == "__main__":
    main()
