"""The ``zmpkit`` command. ``simulate`` uses the compiled runtime only; ``derive`` and
``regenerate`` are developer tools that import zmpkit.derive (the ``derive`` extra)."""
import argparse
import sys


def _cmd_derive(args):
    from zmpkit.derive import report
    print(report.render(args.name, latex=args.latex))
    return 0


def build_parser():
    parser = argparse.ArgumentParser(prog="zmpkit", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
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
    except ValueError as exc:
        print(f"zmpkit: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
