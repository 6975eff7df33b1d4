"""MuJoCo's default contact against the tuned stiff one (issue 31): a biped under the mass-aware law,
``--steps`` asked, per contact ("default": MuJoCo's own, what a robot file has; "stiff": the tuned
setting, runtime/mujoco/settings.py CONTACT) and friction cone (pyramidal, MuJoCo's default, and
elliptic): steps walked, the event, CoP - delta (max over every sample; max, RMS and 99th
percentile without the 20 ms after each landing; the max also without the 2 ms after each change of
the contact set, all at the same instant), the stance foot's pitch and slip. Failures on the default
contact are results: the baseline the robust-walking issue has to beat.

    python benchmarks/mujoco_contact.py [--model articulated_biped] [--steps 20] [--margin 0.001]
"""
import argparse

from mujoco_walk import row  # the walk's figures, one row (benchmarks/mujoco_walk.py)

from zmpkit.runtime import mujoco as zm
from zmpkit.runtime.mujoco.settings import CONES, CONTACTS


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="articulated_biped")
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--margin", type=float, default=1e-3, help="sole margin of the walks [m] (default 1 mm)")
    args = parser.parse_args(argv)
    print(f"{args.model}, mass_aware, {args.steps} steps asked, margin {args.margin * 1e3:g} mm")
    print(f"{'contact, cone':24s} {'steps':>5s}  {'event':24s} {'max all':>8s} {'max':>8s} {'RMS':>8s} {'p99':>8s} "
          f"{'settled':>8s} {'pitch':>9s} {'slip':>8s}   (CoP - delta and slip in mm, pitch in rad)")
    for contact in CONTACTS:
        for cone in CONES:
            r = zm.simulate(args.model, controller="mass_aware", steps=args.steps, margin=args.margin,
                            contact=contact, cone=cone)
            print(row(f"{contact}, {cone}", r), flush=True)


if __name__ == "__main__":
    main()
