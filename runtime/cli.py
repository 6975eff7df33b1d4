"""The ``zmpkit`` command. ``simulate`` uses the compiled runtime only; ``derive`` and
``regenerate`` are developer tools that import zmpkit.derive (the ``derive`` extra)."""
import argparse
import sys
from pathlib import Path


def _cmd_derive(args):
    from zmpkit.derive import report
    print(report.render(args.name, latex=args.latex))
    return 0


def _cmd_simulate(args):
    import csv

    from zmpkit.runtime import load, walk

    options = {k: v for k, v in vars(args).items() if k in walk.DEFAULTS["articulated"] and v is not None}
    if args.law:
        options["law"] = args.law
    if args.name == "point_mass":
        outputs = [flag for flag, value in (("--csv", args.csv), ("--plot", args.plot), ("--animate", args.animate))
                   if value]
        if outputs:
            raise ValueError(f"not available for point_mass (only for the walking robots): {', '.join(outputs)}")
        allowed = {k: v for k, v in options.items() if k in walk.POINT_MASS_DEFAULTS}
        if set(options) - set(allowed):
            raise ValueError(f"option(s) {sorted(set(options) - set(allowed))} do not apply to point_mass")
        r = walk.simulate_point_mass(**allowed)
        print(_table({"law": r.summary["law"], "final x [m]": r.summary["final_x"],
                      "final vx [m/s]": r.summary["final_vx"], "final y [m]": r.summary["final_y"],
                      "event": r.summary["event"] or "none", "wall time [s]": r.summary["wall_time"]}))
        return 0
    for flag, path in (("--csv", args.csv), ("--plot", args.plot), ("--animate", args.animate)):
        if path and not Path(path).resolve().parent.is_dir():
            raise ValueError(f"{flag} {path}: the directory {Path(path).resolve().parent} does not exist")
    r = walk.simulate(args.name, **options)
    s = r.summary
    print(_table({
        "robot": r.name,
        "steps walked": s["steps"],
        "mean speed (last 10 steps) [m/s]": f"{s['mean_speed']:.4f} (v_ref {s['v_ref']:.4f})",
        "RMS height error after step 1 [mm]": f"{s['rms_height_error'] * 1e3:.4f}",
        "ZMP range [mm]": f"{s['delta_min'] * 1e3:.1f} .. {s['delta_max'] * 1e3:.1f} "
                          f"(sole {s['heel'] * 1e3:.1f} .. {s['toe'] * 1e3:.1f})",
        "time saturated": f"{s['time_saturated'] * 100:.1f} %",
        "event": s["event"] or "none",
        "wall time [ms]": f"{s['wall_time'] * 1e3:.2f}",
    }))
    if args.csv:
        def write_csv(path):
            n = r.tau.shape[1]
            with open(path, "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(["t", "x", "y", "vx", "vy", "foot", "delta", "u"] + [f"tau{i + 1}" for i in range(n)])
                cols = [r.t, r.x, r.y, r.vx, r.vy, r.foot, r.delta, r.u] + [r.tau[:, i] for i in range(n)]
                w.writerows(zip(*[c.tolist() for c in cols]))
        _write_whole(args.csv, write_csv)
    if args.plot or args.animate:
        from zmpkit.runtime import plots
    if args.plot:
        _write_whole(args.plot, lambda path: plots.figure9(r, path))
    if args.animate:
        _write_whole(args.animate, lambda path: plots.animate(r, path, load(r.name, **r.options["params"])))
    return 0


def _write_whole(path, write):
    """Write through a sibling temporary file (same extension) renamed over ``path``: an
    interrupted or failed write never leaves a half-written file."""
    import os

    target = Path(path)
    partial = target.with_name(f".partial-{target.name}")
    try:
        write(str(partial))
        os.replace(partial, target)
    finally:
        partial.unlink(missing_ok=True)
    print(f"wrote {target}")


def _table(rows):
    width = max(len(k) for k in rows)
    return "\n".join(f"{k:<{width}}  {v if not isinstance(v, float) else f'{v:.6g}'}" for k, v in rows.items())


def _simulate_arguments(p):
    p.add_argument("name", nargs="?", default="articulated", choices=["articulated", "prismatic", "point_mass"])
    floats = ["v_ref", "y_ref", "step_length", "heel", "toe", "k_px", "k_vx", "k_py", "k_vy", "dt",
              "x0", "y0", "vx0", "vy0", "y_min", "singular_min", "step_trigger"]
    p.add_argument("--steps", type=int, help="steps to walk (default 20)")
    for name in floats:
        p.add_argument("--" + name.replace("_", "-"), dest=name, type=float,
                       help=f"{name} (default: the robot's, see README)")
    p.add_argument("--law", help="derived (default) or printed (eq 29 as printed); point_mass: velocity or regulation")
    p.add_argument("--csv", help="write the samples to this CSV file")
    p.add_argument("--plot", help="write the Figure 9 analog to this PNG file")
    p.add_argument("--animate", help="write a stick-figure animation to this GIF file")
    p.set_defaults(run=_cmd_simulate)


def build_parser():
    parser = argparse.ArgumentParser(prog="zmpkit", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    _simulate_arguments(sub.add_parser("simulate", help="walk a robot in closed loop (default: articulated, 20 steps)"))
    p = sub.add_parser("derive", help="print every derived result of a model, labelled with the paper's equations")
    p.add_argument("name", help="articulated, prismatic or point_mass")
    p.add_argument("--latex", action="store_true", help="print LaTeX instead of plain text")
    p.set_defaults(run=_cmd_derive)
    p = sub.add_parser("regenerate", help="rederive and rewrite generated/, then rebuild the runtime in place")
    _regenerate_arguments(p)
    return parser


def _regenerate_arguments(parser):
    try:
        from zmpkit.derive.codegen import regenerate
    except ImportError:  # the derive extra is not installed
        parser.set_defaults(run=lambda args: _missing_derive())
        return
    regenerate.add_arguments(parser)
    parser.set_defaults(run=regenerate.command)


def _missing_derive():
    print("zmpkit: error: regenerate needs the derive extra: pip install 'zmpkit[derive]'", file=sys.stderr)
    return 2


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, TypeError, OSError) as exc:
        print(f"zmpkit: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
