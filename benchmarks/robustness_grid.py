"""The robustness grid (issue 32) for zmpkit's controller and the LIPM baseline side by side: runtime.robustness
on the same cases, zmpkit's law on the native loop, the baseline (benchmarks/lipm_baseline.py, which the
runtime does not import) through the driver's ``controller_step`` hook in the Python loop; the
hand-written articulated biped (tests/support/fixtures) is the ``plant`` axis's robot file with --hand.

    python benchmarks/robustness_grid.py [--model articulated_biped] [--random 200] [--steps 20]
        [--axes AXIS ...] [--workers N] [--baseline] [--csv PREFIX]

prints, per controller, the cases that walked every step and the wall time, then the table's case,
steps, event, CoP - delta RMS [mm], foot pitch max [rad] and touchdown speed max [m/s]."""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from zmpkit import runtime

ROOT = Path(__file__).resolve().parents[1]
HAND = ROOT / "tests" / "support" / "fixtures" / "articulated_biped_hand.xml"
HAND_MAP = HAND.with_name("articulated_biped_hand_map.json")
sys.path.insert(0, str(Path(__file__).resolve().parent))  # lipm_baseline, importable by the worker processes


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="articulated_biped", choices=("articulated_biped", "prismatic_biped"))
    parser.add_argument("--random", type=int, default=200)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--axes", nargs="+")
    parser.add_argument("--workers", type=int)
    parser.add_argument("--baseline", action="store_true", help="the LIPM baseline on the same cases too")
    parser.add_argument("--hand", action="store_true", help="the hand-written MJCF as the plant axis (articulated "
                        "biped; today the attached plant with the senses stops: _ThroughMap has no 'h')")
    parser.add_argument("--csv", metavar="PREFIX", help="write PREFIX_zmpkit.csv (and PREFIX_lipm.csv)")
    args = parser.parse_args(argv)
    mjcf = (HAND, json.loads(HAND_MAP.read_text())) if args.hand else None
    runs = [("zmpkit mass-aware", None)]
    if args.baseline:
        from lipm_baseline import LipmController
        runs.append(("LIPM preview + DCM", LipmController))
    for label, step in runs:
        begun = time.perf_counter()
        table = runtime.robustness(args.model, axes=args.axes, n_random=args.random, steps=args.steps, mjcf=mjcf,
                                   controller_step=step, workers=args.workers, progress=True)
        wall = time.perf_counter() - begun
        steps = np.asarray(table["steps"])
        print(f"{label}: {int(np.sum(steps >= args.steps))} of {len(steps)} cases walked {args.steps} steps, "
              f"{wall:.1f} s wall")
        for row in table.to_dict("records"):
            print(f"  {row['case']:24s} {row['steps']:3d}  {row['event']:10s} {row['cop_error_rms'] * 1e3:8.4f} "
                  f"{row['foot_pitch_max']:9.2e} {row['touchdown_speed_max']:9.3g}")
        if args.csv:
            from zmpkit.runtime.sweep_output import write_csv
            write_csv(table, f"{args.csv}_{'lipm' if step else 'zmpkit'}.csv")


if __name__ == "__main__":
    main()
