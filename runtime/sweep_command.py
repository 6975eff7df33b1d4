"""The ``zmpkit sweep`` command: its arguments (the --grid, --sample and --set grammar), the sweep,
what ended how, the CSV and the map."""
from __future__ import annotations

import math
import time

import numpy as np

from . import DEFAULT_MODEL
from .sweep_options import default_gait
from .sweep_output import text_table, write_csv
from .sweep_plan import Linspace
from .sweep_run import sweep
from .sweep_samples import DISTRIBUTIONS


def parse_assignment(text, flag):
    """'OPTION=SPEC' -> (OPTION, SPEC)."""
    key, sep, spec = text.partition("=")
    if not sep or not key.strip() or not spec.strip():
        raise ValueError(f"{flag} {text!r}: expected OPTION=SPEC")
    return key.strip(), spec.strip()


def parse_grid(text):
    """'v_ref=0.1:0.4:16' (16 values from 0.1 to 0.4) or 'law=derived,printed' -> (option, values)."""
    key, spec = parse_assignment(text, "--grid")
    if ":" not in spec:
        return key, [_scalar(item) for item in spec.split(",")]
    parts = spec.split(":")
    try:
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3 or n < 1 or not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError
    except (ValueError, IndexError):
        raise ValueError(f"--grid {text!r}: expected OPTION=LO:HI:N (N >= 1 values from LO to HI) "
                         "or OPTION=A,B,C") from None
    return key, Linspace(lo, hi, n)  # counted before any value is made (a plan refuses more than MAX_RUNS)


def parse_sample(text):
    """'params.m=uniform:1.2:1.8' or 'law=choice:derived,printed' -> (option, (kind, *args))."""
    key, spec = parse_assignment(text, "--sample")
    kind, _, rest = spec.partition(":")
    if kind == "choice":
        return key, (kind, [_scalar(item) for item in rest.split(",")])
    return key, (kind, *[_scalar(item) for item in rest.split(":")])


def _scalar(text):
    text = text.strip()
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def add_arguments(parser):
    """The ``zmpkit sweep`` arguments."""
    parser.add_argument("name", nargs="?", default=DEFAULT_MODEL, help=f"walking model (default {DEFAULT_MODEL})")
    parser.add_argument("--grid", action="append", default=[], metavar="OPTION=LO:HI:N",
                        help="swept option: N values from LO to HI, or OPTION=A,B,C; repeat for a product")
    parser.add_argument("--sample", action="append", default=[], metavar="OPTION=KIND:ARGS",
                        help=f"randomly drawn option, KIND one of {', '.join(DISTRIBUTIONS)} "
                             "(e.g. params.m=uniform:1.2:1.8, law=choice:derived,printed)")
    parser.add_argument("--n-samples", type=int, help="number of random draws (with --sample)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random draws (default 0)")
    parser.add_argument("--set", action="append", default=[], metavar="OPTION=VALUE",
                        help="a fixed option of every run, e.g. steps=10 or params.m=1.6")
    parser.add_argument("--workers", type=int, help="threads (default: every core)")
    parser.add_argument("--dask", metavar="ADDRESS", help="run on the Dask scheduler at ADDRESS instead")
    parser.add_argument("--csv", help="write the table to this CSV file")
    parser.add_argument("--plot", help="write the feasibility map over the first two swept options to this PNG")
    parser.add_argument("--color", default="steps", choices=["steps", "zmp_margin_min"],
                        help="what the map's colour shows (default steps)")
    parser.set_defaults(run=command)


def command(args):
    """``zmpkit sweep``: run the sweep, print what ended how, write the CSV and the map."""
    from . import outputs as files

    grid = dict(parse_grid(text) for text in args.grid)
    samples = dict(parse_sample(text) for text in args.sample)
    fixed = {key: _scalar(value) for key, value in (parse_assignment(t, "--set") for t in args.set)}
    swept = [*grid, *samples]
    if args.plot and len(swept) < 2:
        raise ValueError(f"--plot needs two swept options (--grid or --sample), got {swept}")
    files.check({flag: (path, suffixes) for flag, path, suffixes in (("--csv", args.csv, ()), ("--plot", args.plot, (".png",)))
                 if path is not None})
    client = None
    if args.dask:
        from distributed import Client
        client = Client(args.dask)
    start = time.perf_counter()
    try:
        table = sweep(args.name, grid=grid or None, samples=samples or None, n_samples=args.n_samples,
                      seed=args.seed, workers=args.workers, client=client, **fixed)
    finally:
        if client is not None:
            client.close()
    wall = time.perf_counter() - start
    events = np.asarray(table["event"])
    n = len(events)
    counts = ", ".join(f"{event} {int(np.sum(events == event))}" for event in sorted(set(events.tolist())))
    print(f"{n} runs of {args.name} in {wall:.2f} s ({n / wall:.0f} rollouts/s); ended: {counts}")
    writes = []
    if args.csv:
        writes.append((args.csv, lambda path: write_csv(table, path)))
    else:  # the table itself, or its first and last rows
        print(text_table(table))
    if args.plot:
        from .sweep_plot import feasibility_map
        default = default_gait(args.name, swept[:2], **fixed)
        writes.append((args.plot, lambda path: feasibility_map(table, *swept[:2], color=args.color, default=default,
                                                                title=f"{args.name}: {n} gaits", path=path,
                                                                name=args.name)))
    files.write_all(writes)
    return 0
