"""The CLI's interface, in process (the subprocess tests elsewhere run the same code but a mutation
tool cannot see which functions they reach): every option the manifest's rollout tables give a
flag is a flag of `zmpkit simulate` with its documented help, every command and option has help,
and `zmpkit derive` dispatches by name and labels each result with its equation."""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import cli, walk  # noqa: E402

OWN = {"--engine", "--mjcf", "--map", "--base", "--contact", "--cone", "--csv", "--plot", "--animate"}  # simulate's options that are not rollout options


def subparsers(parser):
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))


def simulate_flags():
    """simulate's parser, and its options by their first flag (-h among them)."""
    simulate = subparsers(cli.build_parser()).choices["simulate"]
    return simulate, {a.option_strings[0]: a for a in simulate._actions if a.option_strings}


def flagged_options():
    """{flag: option} of every rollout option with a flag, as the manifest's tables declare them (an
    option of several kinds of rollout: as the first kind by name declares it)."""
    options = {}
    tables = runtime.manifest()["rollouts"]
    for kind in sorted(tables):
        for opt in tables[kind]["options"]:
            if opt["flag"] and not opt["computed"]:
                flag = "--" + opt["name"].replace("_", "-")
                options.setdefault(flag[:-1] if opt["kind"] == "params" else flag, opt)
    return options


def test_every_flagged_rollout_option_is_a_documented_flag_of_simulate():
    """Every flagged rollout option of the manifest is a simulate flag with its dest, doc, kind and choices, and
    simulate has no flag beyond them and its own."""
    _, actions = simulate_flags()
    del actions["-h"]
    options = flagged_options()
    assert set(actions) == set(options) | OWN
    for flag, opt in options.items():
        a = actions[flag]
        assert a.dest == opt["name"]
        assert a.help.replace("%%", "%").startswith(opt["doc"])
        if opt["kind"] == "params":
            assert a.metavar == "NAME=VALUE" and a.type("m=1.5") == ("m", 1.5)
        if opt["kind"] == "choice":
            assert set(a.choices) >= set(opt["choices"])
    assert set(actions["--engine"].choices) == {"compiled", "mujoco"} and actions["--engine"].default == "compiled"


def test_every_command_and_option_has_help():
    """Every command and every option of zmpkit, --debug included, has a help text."""
    parser = cli.build_parser()
    assert parser.prog == "zmpkit"
    helps = {c.dest: c.help for c in subparsers(parser)._choices_actions}
    assert set(helps) == {"simulate", "derive", "regenerate", "export-mjcf", "sweep", "robustness", "new"} and \
        all(helps.values())
    debug = next(a for a in parser._actions if "--debug" in a.option_strings)
    assert isinstance(debug, argparse._StoreTrueAction) and debug.help
    for name, sub in subparsers(parser).choices.items():
        for a in sub._actions:
            assert a.help, f"zmpkit {name}: {a.option_strings or a.dest} has no help"


def test_derive_prints_each_result_under_its_equation(capsys):
    """zmpkit derive prints each result under its equation label, followed by its expression."""
    assert cli.main(["derive", "point_mass"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[lines.index("[eq 9] vertical law f_y:") + 1].strip() == "g*m + h_ref - y - yd"


def test_a_derive_tool_error_is_one_line_naming_the_tool(capsys):
    """A bad argument to zmpkit derive exits 2 with an error naming zmpkit derive."""
    with pytest.raises(SystemExit) as exit_:
        cli.main(["derive", "no_such_model", "--bogus"])
    assert exit_.value.code == 2
    assert "zmpkit derive" in capsys.readouterr().err


def test_derive_help_names_the_command_what_it_does_and_its_argument(capsys):
    """zmpkit derive --help shows its usage, what it does, its argument and each option's help."""
    with pytest.raises(SystemExit) as done:
        cli.main(["derive", "--help"])
    assert done.value.code == 0
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps to the terminal's width
    assert out.startswith("usage: zmpkit derive [-h] [--latex] [--only RESULT] name ")
    assert f" {cli.DERIVE_TOOLS['derive']} " in out
    assert " name a declared model (zmpkit.derive.models()) " in out
    assert " --latex print LaTeX instead of plain text" in out
    assert " --only RESULT print only the result of this name" in out


def test_derive_latex_prints_latex(capsys):
    """--latex prints LaTeX, and the plain run does not."""
    assert cli.main(["derive", "point_mass", "--latex"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("[eq 7] ZMP of the point mass:\n    ") and "\\frac{" in out
    assert cli.main(["derive", "point_mass"]) == 0 and "\\frac{" not in capsys.readouterr().out


def test_a_bad_argument_of_the_runtime_commands_exits_2_in_one_line(capsys):
    """An unknown argument of simulate exits 2 with argparse's one line and nothing else."""
    with pytest.raises(SystemExit) as exit_:
        cli.main(["simulate", "--bogus"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err == "zmpkit: error: unrecognized arguments: --bogus\n"


def test_zmpkit_regenerate_hands_its_arguments_to_the_derivation_tool(monkeypatch):
    """zmpkit regenerate hands its arguments unchanged to the derivation tool and returns its status."""
    from zmpkit.derive.codegen import regenerate
    calls = []
    monkeypatch.setattr(regenerate, "main", lambda argv: calls.append(argv) or 7)
    assert cli.main(["regenerate", "--check", "--model", "prismatic"]) == 7  # its status
    assert calls == [["--check", "--model", "prismatic"]]


@pytest.mark.parametrize("error,says", [
    (ModuleNotFoundError("No module named 'sympy.polys'", name="sympy.polys"),
     "zmpkit regenerate: error: needs the derive extra (sympy.polys is not installed): pip install 'zmpkit[derive]'"),
    (ModuleNotFoundError("No module named 'numpy'", name="numpy"),
     "zmpkit regenerate: error: cannot import the derivation (No module named 'numpy'): reinstall zmpkit with the "
     "derive extra, pip install -e '.[derive]' in a checkout"),
    (ImportError("cannot import name 'Leg'"),
     "zmpkit regenerate: error: cannot import the derivation (cannot import name 'Leg'): reinstall zmpkit with the "
     "derive extra, pip install -e '.[derive]' in a checkout"),
])
def test_a_derivation_tool_that_cannot_import_says_what_to_install(error, says, monkeypatch, capsys):
    """A derivation tool that cannot import says in one line what to install, telling a missing derive extra from a
    broken install."""
    def failing(argv):
        raise error
    monkeypatch.setattr(cli, "regenerate_command", failing)
    assert cli.main(["regenerate", "--check"]) == 2
    assert capsys.readouterr().err == says + "\n"


def test_export_mjcf_prints_the_model_or_writes_it_to_an_xml_file(tmp_path, capsys):
    """export-mjcf prints the model's MJCF as it is and refuses an -o file not ending in .xml without writing it."""
    from zmpkit.runtime import mujoco
    text = mujoco.model("articulated")
    assert cli.main(["export-mjcf", "articulated"]) == 0
    assert capsys.readouterr().out == text  # as it is: no newline added
    assert cli.main(["export-mjcf", "articulated", "-o", str(tmp_path / "a.txt")]) == 2
    assert capsys.readouterr().err.strip() == f"zmpkit: error: -o {tmp_path / 'a.txt'}: the file name must end in .xml"
    assert not (tmp_path / "a.txt").exists()


def _arguments(parser):
    """{first option string or dest: (help, default, type, nargs, choices, metavar, action)}."""
    return {(a.option_strings or [a.dest])[0]: (a.help, a.default, a.type, a.nargs,
                                                 None if a.choices is None else list(a.choices), a.metavar,
                                                 type(a).__name__) for a in parser._actions if a.dest != "help"}


CONTACT_FLAGS = {  # simulate's and export-mjcf's: the MuJoCo export's plant and contact
    "--base": ("the robot in MuJoCo: floating, one free planar tree, support passed through contact; stance, rooted "
               "at the stance foot (the model-exact plant) (default: floating)", None, None, None,
               ["floating", "stance"], None, "_StoreAction"),
    "--contact": ("the contact in MuJoCo: default, MuJoCo's own (what a robot file has); stiff, the tuned setting the "
                  "walks are model-exact on (default: default)", None, None, None, ["default", "stiff"], None,
                  "_StoreAction"),
    "--cone": ("the friction cone in MuJoCo (default: pyramidal, MuJoCo's)", None, None, None,
               ["pyramidal", "elliptic"], None, "_StoreAction")}


def test_the_commands_and_their_own_options_say_what_they_do():
    """The help of zmpkit, its commands and the options that are the CLI's own (not the rollout
    tables', whose docs the test above checks), as `--help` shows them."""
    parser = cli.build_parser()
    assert parser.description == (
        "ZMP control of walking robots (Mitobe, Capi and Nasu, Robotica 2000): walk the paper's robots in closed "
        "loop, map gaits, export MuJoCo models; derive, regenerate and new are developer tools (the derive extra)")
    assert {a.option_strings[0]: a.help for a in parser._actions if a.option_strings[:1] not in ([], ["-h"])} == {
        "--debug": "show the traceback of an error (anywhere in the line)",
        "--version": "print zmpkit's version and the digest of the generated code it runs, then exit"}
    assert {c.dest: c.help for c in subparsers(parser)._choices_actions} == {
        "simulate": "walk a robot in closed loop (default: articulated, 20 steps)",
        "derive": cli.DERIVE_TOOLS["derive"], "regenerate": cli.DERIVE_TOOLS["regenerate"],
        "export-mjcf": "write a model's MJCF (MuJoCo) file, generated from its declaration",
        "sweep": "gait map: simulate over a grid of options, a summary row each",
        "robustness": "walk a biped in MuJoCo over the robustness grid of perturbed plants: a table and a map",
        "new": "write a commented declaration file derive/models/NAME.py, every optional part filled"}
    commands = subparsers(parser).choices
    assert not commands["derive"].add_help and not commands["regenerate"].add_help  # their own parsers help
    walking = sorted(name for name, e in runtime.manifest()["models"].items() if e["rollout"])
    simulate = _arguments(commands["simulate"])
    assert simulate["name"] == ("the model (default: articulated)", "articulated", None, "?", walking, None,
                                "_StoreAction")
    assert {flag: simulate[flag] for flag in OWN} == {
        "--engine": ("compiled: zmpkit's own rollout; mujoco: the compiled controller against MuJoCo's contact (a "
                     "biped walks its steps, a massless leg one single-support phase; needs the mujoco extra)",
                     "compiled", None, None, ["compiled", "mujoco"], None, "_StoreAction"),
        "--mjcf": ("with --engine mujoco: walk this robot file, your own MJCF of the model, instead of the export "
                   "(checked against the declaration; needs --map)", None, None, None, None, "FILE", "_StoreAction"),
        "--map": ("the --mjcf file's names by role, a JSON file: {\"joints\": {role: joint}, \"feet\": {leg: sole "
                  "geom}, \"sensors\": {role: sensor}} (runtime.mujoco.attach)", None, None, None, None, "JSON",
                  "_StoreAction"),
        **CONTACT_FLAGS,
        "--csv": ("write the samples to this CSV file", None, None, None, None, None, "_StoreAction"),
        "--plot": ("write the model's figure to this PNG file (a walk's Figure 9 analog; point_mass: Figure 3)", None, None, None, None, None,
                   "_StoreAction"),
        "--animate": ("write a stick-figure animation to this GIF file (walking models)", None, None, None, None,
                      None, "_StoreAction")}
    assert _arguments(commands["export-mjcf"]) == {
        "name": ("a model with a joint chain (see the manifest's mjcf entries)", None, None, None, None, None,
                 "_StoreAction"),
        "-o": ("the file to write (default: print it)", None, None, None, None, None, "_StoreAction"), **CONTACT_FLAGS}
    from zmpkit.runtime import sweeps
    kinds = ", ".join(sweeps.DISTRIBUTIONS)
    assert _arguments(commands["sweep"]) == {
        "name": ("walking model (default articulated)", "articulated", None, "?", None, None, "_StoreAction"),
        "--grid": ("swept option: N values from LO to HI, or OPTION=A,B,C; repeat for a product", [], None, None,
                   None, "OPTION=LO:HI:N", "_AppendAction"),
        "--sample": (f"randomly drawn option, KIND one of {kinds} (e.g. params.m=uniform:1.2:1.8, "
                     "law=choice:derived,printed)", [], None, None, None, "OPTION=KIND:ARGS", "_AppendAction"),
        "--n-samples": ("number of random draws (with --sample)", None, int, None, None, None, "_StoreAction"),
        "--seed": ("seed of the random draws (default 0)", 0, int, None, None, None, "_StoreAction"),
        "--set": ("a fixed option of every run, e.g. steps=10 or params.m=1.6", [], None, None, None, "OPTION=VALUE",
                  "_AppendAction"),
        "--workers": ("threads (default: every core)", None, int, None, None, None, "_StoreAction"),
        "--dask": ("run on the Dask scheduler at ADDRESS instead", None, None, None, None, "ADDRESS", "_StoreAction"),
        "--csv": ("write the table to this CSV file", None, None, None, None, None, "_StoreAction"),
        "--plot": ("write the feasibility map over the first two swept options to this PNG", None, None, None, None,
                   None, "_StoreAction"),
        "--color": ("what the map's colour shows (default steps)", "steps", None, None, ["steps", "zmp_margin_min"],
                    None, "_StoreAction")}
    assert commands["sweep"].get_default("run") is sweeps.command
    from zmpkit.runtime import robustness_command
    axes = ", ".join(axis.name for axis in robustness_command.AXES)
    assert _arguments(commands["robustness"]) == {
        "name": ("a biped (the grid walks it in MuJoCo: needs the mujoco extra)", None, None, None, None, None,
                 "_StoreAction"),
        "--axes": (f"the axes varied (default every one): {axes}", None, None, "+", None, "AXIS", "_StoreAction"),
        "--random": ("seeded random combinations of the axes (default 200)", 200, int, None, None, "N",
                     "_StoreAction"),
        "--seed": ("seed of the random combinations (default 0)", 0, int, None, None, None, "_StoreAction"),
        "--steps": ("steps asked of each walk (default 20)", 20, int, None, None, None, "_StoreAction"),
        "--controller": ("zmpkit's law the walks run (default mass_aware); the LIPM baseline is "
                         "benchmarks/robustness_grid.py's (it is no part of the runtime)", None, None, None, None,
                         None, "_StoreAction"),
        "--mjcf": ("a robot file of the model: adds the axis plant=attached (needs --map)", None, None, None, None,
                   "FILE", "_StoreAction"),
        "--map": ("the --mjcf file's names by role, a JSON file (as for simulate)", None, None, None, None, "JSON",
                  "_StoreAction"),
        "--workers": ("processes (default: every core)", None, int, None, None, None, "_StoreAction"),
        "--dask": ("run on the Dask scheduler at ADDRESS instead", None, None, None, None, "ADDRESS", "_StoreAction"),
        "--csv": ("write the table to this CSV file", None, None, None, None, None, "_StoreAction"),
        "--plot": ("write the map (cases x figures) to this PNG file", None, None, None, None, None,
                   "_StoreAction")}
    assert commands["robustness"].get_default("run") is robustness_command.command
    assert commands["simulate"].get_default("run") is cli.simulate_command
    assert commands["export-mjcf"].get_default("run") is cli.export_command


def test_a_rollout_options_flag_has_its_kinds_type_and_shows_its_unit_and_default():
    """A count is an int, a real a float, a vector one float or more, a choice its choices once each
    (an option of several rollouts: their choices together); every help is the doc, the unit and
    the default, all the manifest's (a params option: its doc alone)."""
    _, actions = simulate_flags()
    m = runtime.manifest()
    for flag, opt in flagged_options().items():
        a, doc = actions[flag], cli.option_help(m, opt["name"]).replace("%", "%%")
        kind = opt["kind"]
        assert a.help == doc and "see README" not in doc, flag
        assert a.help.startswith(opt["doc"].replace("%", "%%") + (f" [{opt['unit']}]" if opt["unit"] else "")), flag
        if kind in ("count", "real"):
            assert a.type is (int if kind == "count" else float) and a.nargs is None, flag
        elif kind == "vector":
            assert (a.type, a.nargs) == (float, "+"), flag
        elif kind == "choice":
            assert a.choices == list(dict.fromkeys(a.choices)) and a.type is None, flag
        else:
            assert kind == "params" and isinstance(a, argparse._AppendAction) and a.help == opt["doc"], flag
        if kind != "params":
            assert "(default: " in a.help, flag
    gait = {name: e["gait"] for name, e in sorted(m["models"].items()) if e["rollout"]}
    assert actions["--v-ref"].help == "reference speed [m/s] (default: " + ", ".join(
        f"{name} {g['v_ref']:g}" for name, g in gait.items()) + ")"
    assert actions["--y0"].help == "initial trunk y [m] (default: " + ", ".join(
        f"{name} {g['y0']:g}" if "y0" in g else f"{name} y_ref" for name, g in gait.items()) + ")"
    assert actions["--steps"].help == "steps to walk (default: 20)"
    law = [o["doc"] for kind in ("leg", "point_mass") for o in m["rollouts"][kind]["options"] if o["name"] == "law"]
    assert actions["--law"].help == f"{law[0]}; {law[1]} (default: articulated derived, point_mass velocity, prismatic derived)"
    assert actions["--step-trigger"].help.endswith(" [m] (default: 0.5 step_length)")
    assert actions["--q-guess"].help.endswith("(default: articulated 0.5 -0.5, articulated_biped 0.5 -0.5 -0.5 0.5, "
                                              "prismatic 0 0.36, prismatic_biped 0 0.36 0 0.3)")
    law = {c for t in runtime.manifest()["rollouts"].values() for o in t["options"] if o["name"] == "law"
           for c in o["choices"]}
    assert set(actions["--law"].choices) == law and len(actions["--law"].choices) == len(law)


def test_an_option_without_a_flag_or_computed_is_no_flag_and_a_percent_in_a_doc_is_shown_as_is(monkeypatch):
    """Only an option the manifest flags, and the run does not compute, is a flag; a doc's % is
    escaped for argparse, so the help prints it."""
    import copy

    m = copy.deepcopy(runtime.manifest())
    for table in m["rollouts"].values():
        for opt in table["options"]:
            if opt["name"] == "k_px":
                opt["flag"] = False
            if opt["computed"]:
                opt["flag"] = True
            if opt["name"] == "dt":
                opt["doc"] = "time step, 1% of a step"
    assert "--k-px" in simulate_flags()[1]  # a parser built before, from the real manifest
    monkeypatch.setattr(runtime, "manifest", lambda: m)
    simulate, flags = simulate_flags()
    assert "--k-px" not in flags and "--k-py" in flags
    assert not {"--q0", "--dq0", "--p-ctl", "--state0"} & set(flags)
    assert flags["--dt"].help == "time step, 1%% of a step [s] (default: 0.001)"
    assert "1% of a step" in " ".join(simulate.format_help().split())


def test_zmpkit_without_a_command_is_one_line_naming_it(capsys):
    """zmpkit with no command exits 2 with one line saying a command is required."""
    with pytest.raises(SystemExit) as exit_:
        cli.main([])
    assert exit_.value.code == 2
    assert capsys.readouterr().err == "zmpkit: error: the following arguments are required: command\n"


@pytest.mark.parametrize("text", ["m", "m1.2", "=1.2", "1m=1.2", "m=", "m=x", "m=1=2", "m.x=1"])
def test_a_param_that_is_not_name_equals_number_is_one_line_naming_it(text, capsys):
    """--param NAME=VALUE: the name an identifier, the value a number; anything else is refused with
    the form it expects and what it got (argparse's one line, exit 2)."""
    with pytest.raises(SystemExit) as exit_:
        cli.main(["simulate", "--param", text])
    assert exit_.value.code == 2
    assert capsys.readouterr().err == (f"zmpkit simulate: error: argument --param: expected NAME=VALUE with a "
                                       f"number, e.g. m=1.2, got {text!r}\n")
    assert cli.build_parser().parse_args(["simulate", "--param", "m_trunk=-1.5e-1"]).params == [("m_trunk", -0.15)]


def test_the_summary_rows_are_the_summarys_figures_in_their_units_and_order():
    """`zmpkit simulate`'s table from a summary made by hand: a walk's rows (a biped's ZMP rows
    before the event), the point mass's, each figure in the unit its label names; the table's
    labels padded to the longest and its floats to 6 significant digits."""
    from types import SimpleNamespace

    # the millimetres' values such that a scale of 1001 for 1e3 changes their first decimal
    walk_summary = dict(steps=12, mean_speed=0.2001234, speed_steps=10, v_ref=0.2, rms_height_error=1.23456e-4,
                        delta_min=-0.0554, delta_max=0.0854, heel=-0.0654, toe=0.0954, time_saturated=0.01234,
                        event=None, wall_time=0.0123456)
    ran = SimpleNamespace(event=None, options={"steps": 12}, columns={"stepped": None}, steps=12)
    rows = cli.summary_rows(SimpleNamespace(name="articulated", summary=walk_summary, **vars(ran)), True)
    assert list(rows.items()) == [
        ("robot", "articulated"), ("outcome", "walked the 12 steps asked"),
        ("mean speed (last 10 steps) [m/s]", "0.2001 (v_ref 0.2000)"),
        ("RMS height error (after step 1) [mm]", "0.1235"),
        ("ZMP range [mm]", "-55.4 .. 85.4 (sole -65.4 .. 95.4)"), ("time saturated", "1.2 %"),
        ("wall time [ms]", "12.35")]
    biped = dict(walk_summary, steps=0, speed_steps=0, event="fell at t = 0.512 s", controller="mass_aware",
                 zmp_min=-0.0564, zmp_max=0.0844, zmp_error_max=1.23456e-6, zmp_error_rms=9.87e-8)
    fell = SimpleNamespace(event=("fell", 0.512), options={"steps": 20}, columns={"stepped": None}, steps=0)
    rows = cli.summary_rows(SimpleNamespace(name="articulated_biped", summary=biped, **vars(fell)), True)
    assert rows["outcome"] == "stopped in step 1 of 20 at t = 0.512 s: fell (the trunk is below y_min)"
    assert list(rows.items())[2:4] == [("mean speed (whole run) [m/s]", "0.2001 (v_ref 0.2000)"),
                                       ("RMS height error (whole run) [mm]", "0.1235")]
    assert list(rows.items())[6:] == [
        ("controller", "mass_aware"), ("actual ZMP range [mm]", "-56.4 .. 84.4"),
        ("ZMP error max |zmp - delta| [mm]", "0.00123"), ("ZMP error RMS [mm]", "9.87e-05"),
        ("wall time [ms]", "12.35")]
    point = dict(law="velocity", final_x=0.123456789, final_vx=0.2, final_y=0.3, event="fell", wall_time=0.001)
    stopped = SimpleNamespace(event=("not_finite", 1.5), options={"duration": 20.0}, columns={})
    rows = cli.summary_rows(SimpleNamespace(name="point_mass", summary=point, **vars(stopped)), False)
    assert list(rows.items()) == [("outcome", "stopped at t = 1.500 s: not_finite (a state or input is not finite)"),
                                  ("law", "velocity"), ("final x [m]", 0.123456789), ("final vx [m/s]", 0.2),
                                  ("final y [m]", 0.3), ("wall time [s]", 0.001)]
    ran = SimpleNamespace(name="point_mass", summary=dict(point, event=None), **dict(vars(stopped), event=None))
    assert cli.summary_rows(ran, False)["outcome"] == "ran the 20 s asked"
    assert cli.summary_table({"a": 0.123456789, "longer label": "text", "n": 3}) == (
        "a             0.123457\nlonger label  text\nn             3")


@pytest.mark.parametrize("argv, says", [
    (["point_mass", "--steps", "3"], "option(s) --steps do not apply to point_mass"),
    (["articulated", "--x-ref", "0.1", "--duration", "2"], "option(s) --duration, --x-ref do not apply to articulated"),
    (["point_mass", "--animate", "a.gif"], "--animate is not available for this model: it does not walk (--csv and --plot are)"),
    (["articulated", "--plot", "a.svg"], "--plot a.svg: the file name must end in .png"),
])
def test_simulate_refuses_what_does_not_apply_to_the_model_in_one_line(argv, says, capsys, tmp_path, monkeypatch):
    """simulate refuses options and outputs that do not apply to the model, or a wrong file suffix, in one line,
    writing nothing."""
    monkeypatch.chdir(tmp_path)
    assert cli.main(["simulate", *argv]) == 2
    assert capsys.readouterr().err == f"zmpkit: error: {says}\n" and list(tmp_path.iterdir()) == []


def test_simulate_animates_only_a_model_that_declares_a_skeleton(capsys, tmp_path, monkeypatch):
    """--animate is refused for a model that declares no skeleton function, and a model's functions are read from the
    manifest."""
    import copy
    monkeypatch.chdir(tmp_path)
    declared = copy.deepcopy(runtime.manifest())  # the articulated leg as if it declared no joints to draw
    entry = declared["models"]["articulated"]
    assert "skeleton" in [f["name"] for f in entry["functions"]]
    entry["functions"] = [f for f in entry["functions"] if f["name"] != "skeleton"]
    monkeypatch.setattr(runtime, "manifest", lambda: declared)
    assert cli.main(["simulate", "articulated", "--animate", "a.gif"]) == 2
    assert capsys.readouterr().err == ("zmpkit: error: --animate is not available for articulated: it declares no "
                                       "skeleton to draw\n")
    assert list(tmp_path.iterdir()) == []


def test_simulate_hands_the_rollout_its_options_and_draws_a_failed_walk_up_to_its_last_finite_sample(
        capsys, tmp_path, monkeypatch):
    """--param NAME=VALUE (repeated) becomes params {NAME: VALUE}, an unset flag is not passed; the
    figure of a walk that ended not_finite is drawn from its finite part (the plot's path as given)."""
    from zmpkit.runtime import plots
    got, drawn = {}, {}
    simulate = walk.simulate
    monkeypatch.setattr(walk, "simulate", lambda name, **o: got.update(name=name, options=o) or simulate(name, **o))
    monkeypatch.setattr(plots, "figure9", lambda r, path: drawn.update(r=r, path=path))
    monkeypatch.chdir(tmp_path)
    assert cli.main(["simulate", "articulated", "--param", "m=1e-320", "--param", "l=0.138", "--steps", "2",
                     "--plot", "f.png"]) == 0
    assert got == {"name": "articulated", "options": {"params": {"m": 1e-320, "l": 0.138}, "steps": 2}}
    r = drawn["r"]
    assert drawn["path"].endswith(".png") and os.path.dirname(drawn["path"]) == str(tmp_path)
    assert r.event is not None and r.event[0] == "not_finite" and len(r.t) >= 1
    assert all(np.isfinite(v).all() for v in r.columns.values())
    assert "\noutcome" in (out := capsys.readouterr().out) and ": not_finite (a state or input is not finite)\n" in out


def test_simulate_writes_every_sample_to_the_csv_and_draws_with_the_models_own_figure(tmp_path, monkeypatch):
    """The CSV of a walk that ended not_finite holds its failing sample whether or not a figure is
    drawn too (the figure gets the finite part); a leg's --plot is figure9, a biped's zmp_figure (its
    actual ZMP); --animate draws the record on the model loaded with the run's params."""
    from zmpkit.runtime import plots
    monkeypatch.chdir(tmp_path)
    drawn = []
    for figure in ("figure9", "zmp_figure", "animate"):
        monkeypatch.setattr(plots, figure, lambda r, path, *model, figure=figure: drawn.append((figure, r, model)))
    failing = ["simulate", "articulated", "--param", "m=1e-320", "--param", "l=0.15"]
    assert cli.main([*failing, "--csv", "alone.csv"]) == 0
    assert cli.main([*failing, "--csv", "drawn.csv", "--plot", "f.png", "--animate", "a.gif"]) == 0
    rows = (tmp_path / "alone.csv").read_text().splitlines()
    r = walk.simulate("articulated", params={"m": 1e-320, "l": 0.15})
    assert r.event[0] == "not_finite" and len(rows) == 1 + len(r.t) and "nan" in rows[-1]
    assert (tmp_path / "drawn.csv").read_text().splitlines() == rows
    (plot, plotted, _), (animate, animated, (model,)) = drawn
    assert (plot, animate) == ("figure9", "animate") and len(plotted.t) == len(animated.t) == len(r.t) - 1
    q = np.array([0.1, -0.3])
    assert np.array_equal(model.skeleton(q), runtime.load("articulated", m=1e-320, l=0.15).skeleton(q))
    assert not np.array_equal(model.skeleton(q), runtime.load("articulated").skeleton(q))
    drawn.clear()
    assert cli.main(["simulate", "articulated_biped", "--steps", "1", "--plot", "z.png"]) == 0
    assert [(figure, "zmp" in r.columns) for figure, r, _ in drawn] == [("zmp_figure", True)]


def _failing_with(monkeypatch, exc):
    """zmpkit's parser stood in: every command's run raises ``exc``."""
    def run(args):
        raise exc
    parser = argparse.ArgumentParser()
    parser.set_defaults(run=run)
    parser.add_argument("rest", nargs="*")
    monkeypatch.setattr(cli, "build_parser", lambda: parser)


@pytest.mark.parametrize("exc, says", [
    (ValueError("option 'x'\n   is bad"), "zmpkit: error: option 'x' is bad"),
    (TypeError("not a number"), "zmpkit: error: not a number"),
    (OSError(28, "No space left on device"), "zmpkit: error: [Errno 28] No space left on device"),
    (ImportError("needs the mujoco extra"), "zmpkit: error: needs the mujoco extra"),
    (RuntimeError("the C said no"), "zmpkit: error: the C said no (RuntimeError; --debug shows where)"),
    (KeyError(), "zmpkit: error: KeyError (KeyError; --debug shows where)"),
])
def test_every_error_is_one_line_and_a_surprise_says_its_type_and_how_to_see_where(exc, says, monkeypatch, capsys):
    """Every error is one line with its message flattened, an unexpected type adds its name and the --debug hint, and
    --debug anywhere raises it."""
    _failing_with(monkeypatch, exc)
    assert cli.main(["simulate"]) == 2
    assert capsys.readouterr().err == says + "\n"
    with pytest.raises(type(exc)):
        cli.main(["simulate", "--debug"])  # anywhere in the line: the traceback


def test_ctrl_c_is_one_line_and_exit_130_and_a_closed_pipe_is_quiet(monkeypatch, capsys):
    """Ctrl-C is one line and exit 130 (raised with --debug), and a closed stdout pipe exits 0 quietly by pointing
    stdout at /dev/null."""
    _failing_with(monkeypatch, KeyboardInterrupt())
    assert cli.main(["simulate"]) == 130
    assert capsys.readouterr().err == "zmpkit: interrupted; no output was written\n"
    with pytest.raises(KeyboardInterrupt):
        cli.main(["--debug", "simulate"])
    _failing_with(monkeypatch, BrokenPipeError())
    redirected = []
    monkeypatch.setattr(os, "open", lambda path, flags: redirected.append((path, flags)) or 99)
    monkeypatch.setattr(os, "dup2", lambda fd, to: redirected.append((fd, to)))
    monkeypatch.setattr(sys, "stdout", type("Stdout", (), {"fileno": lambda self: 7})())
    assert cli.main(["simulate"]) == 0 and capsys.readouterr().err == ""
    assert redirected == [(os.devnull, os.O_WRONLY), (99, 7)]  # stdout onto /dev/null: no second error at exit


def test_the_derive_tools_get_their_own_arguments_and_regenerate_its_debug(monkeypatch):
    """The derive tools get their own arguments from sys.argv, regenerate keeps --debug and derive does not."""
    got = []
    monkeypatch.setattr(cli, "run_derive_tool", lambda tool, argv: got.append((tool, argv)) or 0)
    monkeypatch.setattr(sys, "argv", ["zmpkit", "derive", "articulated", "--latex"])
    assert cli.main() == 0
    assert cli.main(["regenerate", "--check", "--debug"]) == 0 and cli.main(["derive", "--debug", "prismatic"]) == 0
    assert got == [("derive", ["articulated", "--latex"]), ("regenerate", ["--check", "--debug"]),
                   ("derive", ["prismatic"])]


def test_write_csv_heads_each_column_and_a_wide_one_without_names_by_its_index_from_1(tmp_path, monkeypatch):
    """--csv from a record made by hand: a 1-D column under its key (a boolean one as 0/1 floats),
    tau, q and dq under the coordinates' forces and names, any other wide column as key1, key2, ...
    (no shipped record has one); the file opened with newline="" as the csv module requires (rows
    end \\r\\n, which a file opened otherwise makes \\r\\r\\n on Windows)."""
    from types import SimpleNamespace

    opened = []

    def spy(path, mode="r", **kwargs):
        opened.append((mode, kwargs))
        return open(path, mode, **kwargs)
    monkeypatch.setattr(cli, "open", spy, raising=False)
    columns = {"t": np.array([0.0, 0.5]), "stepped": np.array([False, True]),
               "tau": np.array([[1.0, 2.0], [3.0, 4.0]]), "q": np.array([[0.1, 0.2], [0.3, 0.4]]),
               "dq": np.array([[5.0, 6.0], [7.0, 8.0]]), "wide": np.array([[9.0, 10.0, 11.0], [12.0, 13.0, 14.0]])}
    cli.write_csv(SimpleNamespace(name="articulated", columns=columns), tmp_path / "r.csv")
    assert opened == [("w", {"newline": ""})]
    assert (tmp_path / "r.csv").read_bytes().decode().split("\r\n") == [
        "t,stepped,tau1,tau2,theta1,theta2,dtheta1,dtheta2,wide1,wide2,wide3",
        "0.0,0.0,1.0,2.0,0.1,0.2,5.0,6.0,9.0,10.0,11.0",
        "0.5,1.0,3.0,4.0,0.3,0.4,7.0,8.0,12.0,13.0,14.0", ""]


def test_an_error_without_a_message_is_named_by_its_type(monkeypatch, capsys):
    """An error raised without a message is named by its type rather than shown as an empty line."""
    def fail(*args, **kwargs):
        raise RuntimeError()

    monkeypatch.setattr(walk, "simulate", fail)
    monkeypatch.setattr(runtime, "simulate", fail)
    assert cli.main(["simulate", "--steps", "1"]) == 2
    assert capsys.readouterr().err.startswith("zmpkit: error: RuntimeError")


@pytest.mark.parametrize("flag, fmt", [("--csv", "CSV"), ("--plot", "PNG"), ("--animate", "GIF")])
def test_an_output_files_help_names_its_format_as_the_readme_does(flag, fmt):
    """Each output file option's help names its format (CSV, PNG, GIF) as the README does."""
    simulate = cli.build_parser()._subparsers._group_actions[0].choices["simulate"]
    (action,) = [a for a in simulate._actions if flag in a.option_strings]
    assert f"this {fmt} file" in action.help


def test_every_help_is_a_phrase_in_lower_case():
    """argparse's own style ("show this help message and exit"), kept by every option of every command."""
    for name, command in cli.build_parser()._subparsers._group_actions[0].choices.items():
        for action in command._actions:
            assert action.help and action.help[0].islower(), (name, action.option_strings, action.help)
