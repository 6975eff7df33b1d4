"""The ``zmpkit robustness`` command: the robustness grid of a biped (runtime.robustness), what ended
how, the table (CSV) and the map (PNG)."""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .robustness_grid import AXES, N_RANDOM, STEPS


def add_arguments(parser):
    """The ``zmpkit robustness`` arguments."""
    parser.add_argument("name", help="a biped (the grid walks it in MuJoCo: needs the mujoco extra)")
    parser.add_argument("--axes", metavar="AXIS", nargs="+",
                        help=f"the axes varied (default every one): {', '.join(axis.name for axis in AXES)}")
    parser.add_argument("--random", type=int, default=N_RANDOM, metavar="N",
                        help=f"seeded random combinations of the axes (default {N_RANDOM})")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random combinations (default 0)")
    parser.add_argument("--steps", type=int, default=STEPS, help=f"steps asked of each walk (default {STEPS})")
    parser.add_argument("--controller", help="zmpkit's law the walks run (default mass_aware); the LIPM baseline "
                        "is benchmarks/robustness_grid.py's (it is no part of the runtime)")
    parser.add_argument("--mjcf", metavar="FILE", help="a robot file of the model: adds the axis plant=attached "
                        "(needs --map)")
    parser.add_argument("--map", metavar="JSON", help="the --mjcf file's names by role, a JSON file (as for simulate)")
    parser.add_argument("--workers", type=int, help="processes (default: every core)")
    parser.add_argument("--dask", metavar="ADDRESS", help="run on the Dask scheduler at ADDRESS instead")
    parser.add_argument("--csv", help="write the table to this CSV file")
    parser.add_argument("--plot", help="write the map (cases x figures) to this PNG file")
    parser.set_defaults(run=command)


def command(args):
    """``zmpkit robustness``: run the grid with a progress bar, print what ended how, write the CSV and the map."""
    from . import outputs as files
    from .robustness_run import robustness
    from .sweep_output import text_table, write_csv

    files.check({flag: (path, suffixes) for flag, path, suffixes in (("--csv", args.csv, ()),
                                                                      ("--plot", args.plot, (".png",)))
                 if path is not None})
    if (args.mjcf is None) != (args.map is None):
        raise ValueError("--mjcf FILE and --map JSON go together: the robot file and its names by role")
    mjcf = None
    if args.mjcf is not None:
        try:
            mjcf = (args.mjcf, json.loads(Path(args.map).read_text()))
        except json.JSONDecodeError as error:
            raise ValueError(f"--map {args.map}: not JSON ({error})") from None
    client = None
    if args.dask:
        from distributed import Client
        client = Client(args.dask)
    start = time.perf_counter()
    try:
        table = robustness(args.name, axes=args.axes, n_random=args.random, seed=args.seed, steps=args.steps,
                           mjcf=mjcf, workers=args.workers, client=client, progress=True,
                           **({} if args.controller is None else {"controller": args.controller}))
    finally:
        if client is not None:
            client.close()
    wall = time.perf_counter() - start
    steps = np.asarray(table["steps"])
    events = np.asarray(table["event"]).astype(str)
    counts = ", ".join(f"{event} {int(np.sum(events == event))}" for event in sorted(set(events.tolist())))
    print(f"{len(steps)} cases of {args.name} in {wall:.1f} s; {int(np.sum(steps >= args.steps))} walked "
          f"{args.steps} steps; ended: {counts}")
    writes = []
    if args.csv:
        writes.append((args.csv, lambda path: write_csv(table, path)))
    else:
        print(text_table({key: table[key] for key in ("case", "steps", "event", "cop_error_rms", "foot_pitch_max",
                                                       "touchdown_speed_max")}))
    if args.plot:
        from .robustness_plot import robustness_map
        writes.append((args.plot, lambda path: robustness_map(table, args.steps, title=f"{args.name}: robustness",
                                                              path=path)))
    files.write_all(writes)
    return 0
