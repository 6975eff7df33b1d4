"""The ``zmpkit`` command. ``simulate`` uses the compiled runtime only (its models, options and
their ranges come from the manifest); ``derive``, ``regenerate`` and ``new`` are developer tools that
import zmpkit.derive (the ``derive`` extra), only when they run."""
import argparse
import os
import sys
from pathlib import Path

DERIVE_TOOLS = {"derive": "print every derived result of a model, labelled with the paper's equations",
                "regenerate": "rederive and rewrite generated/, then rebuild the runtime in place",
                "new": "write a commented declaration file derive/models/NAME.py, every optional part filled"}
MISSING_DERIVE = ("sympy", "casadi", "jinja2")


def derive_command(argv):
    """``zmpkit derive ARGV``: print a model's derived results (imports zmpkit.derive)."""
    def declared():
        from zmpkit.derive import models
        return models()
    parser = _Parser(prog="zmpkit derive", description=DERIVE_TOOLS["derive"], allowed={"name": declared})
    parser.add_argument("name", help="a declared model (zmpkit.derive.models())")
    parser.add_argument("--latex", action="store_true", help="print LaTeX instead of plain text (derivatives dotted)")
    parser.add_argument("--only", metavar="RESULT", help="print only the result of this name: its title in lower case, "
                        "without what is in parentheses or after '=', words joined by _ (feedback_law_delta); a "
                        "beginning such as zmp prints each result whose name begins so; a wrong one lists them")
    args = parser.parse_args(argv)
    from zmpkit.derive import report
    print(report.render(args.name, latex=args.latex, only=args.only))
    return 0


def regenerate_command(argv):
    """``zmpkit regenerate ARGV``: regenerate.main's exit status (imports zmpkit.derive)."""
    from zmpkit.derive.codegen import regenerate
    return regenerate.main(argv)


def new_command(argv):
    """``zmpkit new ARGV``: write a declaration file (imports zmpkit.derive)."""
    from zmpkit.derive import new
    return new.main(argv)


def simulate_command(args):
    """What a parsed ``zmpkit simulate`` runs (``args`` from :func:`build_parser`): walk, print the
    summary table, write the outputs asked; 0, or a ValueError naming what is wrong."""
    from zmpkit.runtime import walk

    table = {o["name"]: o for o in walk.option_table(args.name)}
    given = {k: v for k, v in vars(args).items() if k in _FLAGS and v is not None}
    for key in given:
        if _FLAGS[key]["kind"] == "params":
            given[key] = dict(given[key])
    foreign = sorted(set(given) - set(table))
    if foreign:
        raise ValueError(f"option(s) {', '.join('--' + k.replace('_', '-') for k in foreign)} do not apply to "
                         f"{args.name}")
    contact = _plant_options(args)
    if contact and args.engine != "mujoco":
        raise ValueError(f"option(s) {', '.join('--' + k for k in contact)} set MuJoCo's plant: give --engine mujoco")
    walking = "stepped" in walk.record_names(args.name)
    outputs = {flag: path for flag, path in (("--csv", args.csv), ("--plot", args.plot), ("--animate", args.animate))
               if path is not None}
    if "--animate" in outputs and not walking:
        raise ValueError("--animate is not available for this model: it does not walk (--csv and --plot are)")
    from zmpkit.runtime import outputs as files
    files.check({flag: (path, SUFFIXES[flag]) for flag, path in outputs.items()})
    if "--animate" in outputs and "skeleton" not in _functions(args.name):
        raise ValueError(f"--animate is not available for {args.name}: it declares no skeleton to draw")
    attached = _attached(args)
    if attached is not None and contact:  # the file's own contact is the plant's
        raise ValueError(f"option(s) {', '.join('--' + k for k in contact)} set the export's plant; a --mjcf file "
                         "is its own: leave them out")
    if args.engine == "mujoco":
        from zmpkit.runtime import mujoco
        r = mujoco.simulate(args.name, **given, **contact, **({} if attached is None else {"plant": attached}))
        print(summary_table({**summary_rows(r, walking), **mujoco.summary_rows(r)}))
    else:
        r = walk.simulate(args.name, **given)
        print(summary_table(summary_rows(r, walking)))
    writers = {"--csv": lambda path: write_csv(r, path)}  # every sample, a failing last one too
    if "--plot" in outputs or "--animate" in outputs:
        drawn = r.finite_part()  # a run that ended not_finite is drawn up to its last finite sample
        from zmpkit.runtime import load, plots
        writers["--plot"] = lambda path: (mujoco.plot_cop if args.engine == "mujoco" else plots.figure)(drawn, path)
        writers["--animate"] = lambda path: plots.animate(drawn, path, load(drawn.name, **drawn.options["params"]))
    files.write_all([(path, writers[flag]) for flag, path in outputs.items()])
    return 0


MAP_KEYS = ("joints", "feet", "sensors")  # --map's JSON: attach's arguments (runtime/mujoco/attach.py)


def _attached(args):
    """The robot file of ``--mjcf FILE`` attached by the names of ``--map JSON`` (runtime.mujoco.attach),
    or None without them; checked before anything runs."""
    if args.mjcf is None and args.map is None:
        return None
    if args.mjcf is None or args.map is None:
        raise ValueError("--mjcf FILE and --map JSON go together: the robot file and its names by role")
    if args.engine != "mujoco":
        raise ValueError("--mjcf and --map walk a robot file in MuJoCo: give --engine mujoco")
    import json
    try:
        names = json.loads(Path(args.map).read_text())
    except json.JSONDecodeError as error:
        raise ValueError(f"--map {args.map}: not JSON ({error})") from None
    if not isinstance(names, dict) or set(names) - set(MAP_KEYS) or not {"joints", "feet"} <= set(names):
        raise ValueError(f"--map {args.map}: expected an object with keys joints and feet (and sensors), e.g. "
                         '{"joints": {"left_hip": "l_hip", ...}, "feet": {"left": "l_sole", ...}}')
    from zmpkit.runtime.mujoco.attach import attach
    return attach(args.mjcf, args.name, **names)


def export_command(args):
    """What a parsed ``zmpkit export-mjcf`` runs: print the MJCF or write it to ``args.output``."""
    from zmpkit.runtime import mujoco
    text = mujoco.model(args.name, **_plant_options(args))
    if args.output is None:
        print(text, end="")
        return 0
    from zmpkit.runtime import outputs as files
    files.check({"-o": (args.output, SUFFIXES["-o"])})
    files.write_all([(args.output, lambda path: Path(path).write_text(text))])
    return 0


def _contact_arguments(p):
    """--base, --contact and --cone: MuJoCo's plant and contact as the export writes them
    (runtime/mujoco/mjcf.py, settings.py)."""
    from zmpkit.runtime.mujoco.export import BASES
    from zmpkit.runtime.mujoco.settings import CONES, CONTACTS, DEFAULT_CONTACT
    p.add_argument("--base", choices=list(BASES), help="the robot in MuJoCo: floating, one free planar tree, support "
                   "passed through contact; stance, rooted at the stance foot (the model-exact plant) (default: "
                   f"{BASES[0]})")
    p.add_argument("--contact", choices=list(CONTACTS), help=f"the contact in MuJoCo: default, MuJoCo's own (what a "
                   f"robot file has); stiff, the tuned setting the walks are model-exact on (default: {DEFAULT_CONTACT})")
    p.add_argument("--cone", choices=list(CONES), help=f"the friction cone in MuJoCo (default: {CONES[0]}, MuJoCo's)")


def _plant_options(args):
    """The MuJoCo export's options (its base and contact) given on the command line."""
    return {k: getattr(args, k) for k in ("base", "contact", "cone") if getattr(args, k) is not None}


def _functions(name):
    from zmpkit.runtime import manifest
    return [f["name"] for f in manifest()["models"][name]["functions"]]


SUFFIXES = {"--csv": (), "--plot": (".png",), "--animate": (".gif",), "-o": (".xml",)}


def _over(count, label):
    """What a walk figure was measured over: ``label`` with the count, or the whole run."""
    return label.format(count) if count else "whole run"


def summary_rows(r, walking):
    """The table of ``zmpkit simulate`` (both engines): the outcome in words (walk.outcome) first."""
    from zmpkit.runtime import walk
    s = r.summary
    if not walking:
        return {"outcome": walk.outcome(r), "law": s["law"], "final x [m]": s["final_x"],
                "final vx [m/s]": s["final_vx"], "final y [m]": s["final_y"], "wall time [s]": s["wall_time"]}
    return {
        "robot": r.name,
        "outcome": walk.outcome(r),
        f"mean speed ({_over(s['speed_steps'], 'last {} steps')}) [m/s]": f"{s['mean_speed']:.4f} (v_ref {s['v_ref']:.4f})",
        f"RMS height error ({_over(s['steps'], 'after step 1')}) [mm]": f"{s['rms_height_error'] * 1e3:.4f}",
        "ZMP range [mm]": f"{s['delta_min'] * 1e3:.1f} .. {s['delta_max'] * 1e3:.1f} "
                          f"(sole {s['heel'] * 1e3:.1f} .. {s['toe'] * 1e3:.1f})",
        "time saturated": f"{s['time_saturated'] * 100:.1f} %",
        **({} if "zmp_error_max" not in s else {
            "controller": s["controller"],
            "actual ZMP range [mm]": f"{s['zmp_min'] * 1e3:.1f} .. {s['zmp_max'] * 1e3:.1f}",
            "ZMP error max |zmp - delta| [mm]": f"{s['zmp_error_max'] * 1e3:.3g}",
            "ZMP error RMS [mm]": f"{s['zmp_error_rms'] * 1e3:.3g}"}),
        "wall time [ms]": f"{s['wall_time'] * 1e3:.2f}",
    }


def write_csv(r, path):
    """Every record column; a column per coordinate is headed by the coordinate's (or its
    force's) name: tau -> tau1, tau2 (or tau, f), q -> theta1, theta2, dq -> dtheta1, dtheta2."""
    import csv

    from zmpkit.runtime import manifest
    coords = manifest()["models"][r.name]["coordinates"]
    names = {"tau": [c["force"] for c in coords], "q": [c["name"] for c in coords],
             "dq": ["d" + c["name"] for c in coords]}
    header, cols = [], []
    for key, values in r.columns.items():
        if values.ndim == 1:
            header.append(key)
            cols.append(values.astype(float))
        else:
            header += names.get(key, [f"{key}{i + 1}" for i in range(values.shape[1])])
            cols += [values[:, i] for i in range(values.shape[1])]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(zip(*[c.tolist() for c in cols]))


def summary_table(rows):
    """{label: value} as ``zmpkit simulate`` prints it: labels padded to the longest, floats to 6
    significant digits."""
    width = max(len(k) for k in rows)
    return "\n".join(f"{k:<{width}}  {v if not isinstance(v, float) else f'{v:.6g}'}" for k, v in rows.items())


_FLAGS = {}  # option name -> its manifest entry, for every option that is a flag of some model


def _simulate_arguments(p):
    from zmpkit.runtime import DEFAULT_MODEL, manifest
    m = manifest()
    _FLAGS.clear()  # this parser's manifest alone: a second build neither keeps a flag gone nor repeats choices
    names = sorted(name for name, entry in m["models"].items() if entry["rollout"])
    p.add_argument("name", nargs="?", default=DEFAULT_MODEL, choices=names, help=f"the model (default: {DEFAULT_MODEL})")
    for kind in sorted(m["rollouts"]):
        for opt in m["rollouts"][kind]["options"]:
            if not opt["flag"] or opt["computed"]:
                continue
            if opt["name"] in _FLAGS:
                if opt["kind"] == "choice":
                    _FLAGS[opt["name"]]["choices"] = _FLAGS[opt["name"]]["choices"] + opt["choices"]
                continue
            _FLAGS[opt["name"]] = dict(opt)
    for key, opt in _FLAGS.items():
        flag = "--" + key.replace("_", "-")
        doc = option_help(m, key).replace("%", "%%")
        if opt["kind"] == "params":
            p.add_argument(flag[:-1], dest=key, type=_param, action="append", metavar="NAME=VALUE", help=doc)
        elif opt["kind"] == "vector":
            p.add_argument(flag, dest=key, type=float, nargs="+", help=doc)
        elif opt["kind"] == "choice":
            p.add_argument(flag, dest=key, choices=list(dict.fromkeys(opt["choices"])), help=doc)
        else:
            p.add_argument(flag, dest=key, type=int if opt["kind"] == "count" else float, help=doc)
    p.add_argument("--engine", choices=("compiled", "mujoco"), default="compiled",
                   help="compiled: zmpkit's own rollout; mujoco: the compiled controller against MuJoCo's contact "
                        "(a biped walks its steps, a massless leg one single-support phase; needs the mujoco extra)")
    p.add_argument("--mjcf", metavar="FILE", help="with --engine mujoco: walk this robot file, your own MJCF of the "
                   "model, instead of the export (checked against the declaration; needs --map)")
    p.add_argument("--map", metavar="JSON", help="the --mjcf file's names by role, a JSON file: {\"joints\": {role: "
                   "joint}, \"feet\": {leg: sole geom}, \"sensors\": {role: sensor}} (runtime.mujoco.attach)")
    _contact_arguments(p)
    p.add_argument("--csv", help="write the samples to this CSV file")
    p.add_argument("--plot", help="write the model's figure to this PNG file (a walk's Figure 9 analog; point_mass: Figure 3)")
    p.add_argument("--animate", help="write a stick-figure animation to this GIF file (walking models)")
    p.set_defaults(run=simulate_command)


def _default_text(value):
    """A manifest default as the help shows it: a number by %g, a vector its numbers, [option,
    factor] that option (times the factor)."""
    if isinstance(value, list) and len(value) == 2 and isinstance(value[0], str):
        return value[0] if value[1] == 1 else f"{value[1]:g} {value[0]}"
    if isinstance(value, list):
        return " ".join(f"{v:g}" for v in value)
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def option_help(m, key):
    """The help of ``zmpkit simulate --KEY``, all read from the manifest ``m``: the option's doc, its
    unit and its default, the rollout's own or, where the rollout has none, each model's gait
    ("articulated 0.15, prismatic 0.2, ..." when the models differ); a choice, every rollout's doc
    of it. A params option has no default to show (its doc says what it overrides)."""
    per_model, docs = {}, {}
    opt = None
    for name, entry in sorted(m["models"].items()):
        if not entry["rollout"]:
            continue
        found = [o for o in m["rollouts"][entry["rollout"]["kind"]]["options"] if o["name"] == key and o["flag"]]
        if not found:
            continue
        opt = opt or found[0]
        docs[found[0]["doc"]] = None
        default = found[0]["default"] if found[0]["default"] is not None else entry["gait"].get(key)
        per_model[name] = "none, give it" if default is None else _default_text(default)
    # a choice whose rollouts name different choices (law: the legs' and the point mass's) gives each doc
    text = ("; ".join(docs) if opt["kind"] == "choice" else opt["doc"]) + (f" [{opt['unit']}]" if opt["unit"] else "")
    if opt["kind"] == "params" or not per_model:
        return text
    values = set(per_model.values())
    shown = values.pop() if len(values) == 1 else ", ".join(f"{n} {v}" for n, v in per_model.items())
    return f"{text} (default: {shown})"


def _param(text):
    """NAME=VALUE of --param, as (name, float)."""
    name, sep, value = text.partition("=")
    try:
        if not sep or not name.isidentifier():
            raise ValueError
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE with a number, e.g. m=1.2, got {text!r}") from None


def _version():
    """zmpkit's installed version and the generated code's digest (which derivation it runs)."""
    from importlib import metadata

    from zmpkit.runtime import digest
    try:
        version = metadata.version("zmpkit")
    except metadata.PackageNotFoundError:  # imported from a checkout that was never installed
        version = "(not installed)"
    return f"zmpkit {version} (generated code {digest()})"


class _Version(argparse.Action):
    """--version, looked up only when asked for (the package metadata costs tens of ms)."""

    def __call__(self, parser, namespace, values, option_string=None):
        print(_version())  # on stdout, as argparse's own version action prints
        parser.exit()


def build_parser():
    parser = _Parser(prog="zmpkit", description="ZMP control of walking robots (Mitobe, Capi and Nasu, Robotica "
                     "2000): walk the paper's robots in closed loop, map gaits, export MuJoCo models; derive, "
                     "regenerate and new are developer tools (the derive extra)")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error (anywhere in the line)")
    parser.add_argument("--version", action=_Version, nargs=0,
                        help="print zmpkit's version and the digest of the generated code it runs, then exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    from zmpkit.runtime import DEFAULT_MODEL
    _simulate_arguments(sub.add_parser("simulate", help=f"walk a robot in closed loop (default: {DEFAULT_MODEL}, 20 steps)"))
    for tool, help_text in DERIVE_TOOLS.items():  # listed here; their own parsers read their arguments
        sub.add_parser(tool, help=help_text, add_help=False)
    export = sub.add_parser("export-mjcf", help="write a model's MJCF (MuJoCo) file, generated from its declaration")
    export.add_argument("name", help="a model with a joint chain (see the manifest's mjcf entries)")
    export.add_argument("-o", "--output", help="the file to write (default: print it)")
    _contact_arguments(export)
    export.set_defaults(run=export_command)
    from zmpkit.runtime import sweeps
    sweeps.add_arguments(sub.add_parser("sweep", help="gait map: simulate over a grid of options, a summary row each"))
    from zmpkit.runtime import robustness_command
    robustness_command.add_arguments(sub.add_parser("robustness", help="walk a biped in MuJoCo over the robustness "
                                                    "grid of perturbed plants: a table and a map"))
    return parser


def run_derive_tool(tool, argv):
    """Run the developer tool ``tool`` (one of DERIVE_TOOLS) on its own arguments; a derivation that
    cannot import is one line naming what to install, exit 2."""
    try:
        return {"derive": derive_command, "regenerate": regenerate_command, "new": new_command}[tool](argv)
    except ImportError as exc:
        missing = getattr(exc, "name", None) or ""
        if isinstance(exc, ModuleNotFoundError) and missing.split(".")[0] in MISSING_DERIVE:
            print(f"zmpkit {tool}: error: needs the derive extra ({missing} is not installed): "
                  "pip install 'zmpkit[derive]'", file=sys.stderr)
        else:
            print(f"zmpkit {tool}: error: cannot import the derivation ({exc}): reinstall zmpkit with the derive "
                  "extra, pip install -e '.[derive]' in a checkout", file=sys.stderr)
        return 2


class _Parser(argparse.ArgumentParser):
    """argparse with its errors in one line (no usage block): every error here is one line.
    ``allowed``: {argument: a function giving its allowed values}, named when it is missing
    (looked up only then: zmpkit derive's models import the derivation)."""

    REQUIRED = "the following arguments are required: "

    def __init__(self, *args, allowed=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.allowed = allowed or {}

    def error(self, message):
        if message.startswith(self.REQUIRED):
            missing = message[len(self.REQUIRED):].split(", ")
            message = self.REQUIRED + ", ".join(
                f"{name} (one of {', '.join(self.allowed[name]())})" if name in self.allowed else name
                for name in missing)
        self.exit(2, f"{self.prog}: error: {message}\n")


def main(argv=None):
    """Every error is one line on stderr and exit 2 (Ctrl-C: one line, exit 130); ``--debug``
    anywhere in the arguments shows the traceback too."""
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    try:
        if argv and argv[0] in DERIVE_TOOLS:
            return run_derive_tool(argv[0], argv[1:] + (["--debug"] if debug and argv[0] == "regenerate" else []))
        args = build_parser().parse_args(argv)
        return args.run(args)
    except BrokenPipeError:  # the reader went away (| head): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt as exc:
        if debug:
            raise
        # outputs.write_all names what it wrote when stopped halfway; a bare Ctrl-C left every file as it was
        print(f"zmpkit: interrupted; {str(exc) or 'no output was written'}", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - every failure becomes one line; --debug shows the traceback
        if debug:
            raise
        text = " ".join(str(exc).split()) or type(exc).__name__
        known = isinstance(exc, (ValueError, TypeError, OSError, ImportError))  # ImportError: an optional extra
        print(f"zmpkit: error: {text}" + ("" if known else f" ({type(exc).__name__}; --debug shows where)"),
              file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
