"""The CLI's interface, in process (the subprocess tests elsewhere run the same code but a mutation
tool cannot see which functions they reach): every option the manifest's rollout tables give a
flag is a flag of `zmpkit simulate` with its documented help, every command and option has help,
and `zmpkit derive` dispatches by name and labels each result with its equation."""
import argparse

import pytest

from zmpkit import runtime
from zmpkit.runtime import cli

OWN = {"--engine", "--csv", "--plot", "--animate"}  # simulate's options that are not rollout options


def subparsers(parser):
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))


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
    simulate = subparsers(cli.build_parser()).choices["simulate"]
    actions = {a.option_strings[0]: a for a in simulate._actions if a.option_strings and a.dest != "help"}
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
    parser = cli.build_parser()
    assert parser.prog == "zmpkit"
    helps = {c.dest: c.help for c in subparsers(parser)._choices_actions}
    assert set(helps) == {"simulate", "derive", "regenerate", "export-mjcf", "sweep"} and all(helps.values())
    debug = next(a for a in parser._actions if "--debug" in a.option_strings)
    assert isinstance(debug, argparse._StoreTrueAction) and debug.help
    for name, sub in subparsers(parser).choices.items():
        for a in sub._actions:
            assert a.help, f"zmpkit {name}: {a.option_strings or a.dest} has no help"


def test_derive_prints_each_result_under_its_equation(capsys):
    assert cli.main(["derive", "point_mass"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[lines.index("[eq 9] vertical law f_y:") + 1].strip() == "g*m + h_ref - y - yd"


def test_a_derive_tool_error_is_one_line_naming_the_tool(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["derive", "no_such_model", "--bogus"])
    assert exit_.value.code == 2
    assert "zmpkit derive" in capsys.readouterr().err


def test_derive_help_names_the_command_what_it_does_and_its_argument(capsys):
    with pytest.raises(SystemExit) as done:
        cli.main(["derive", "--help"])
    assert done.value.code == 0
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps to the terminal's width
    assert out.startswith("usage: zmpkit derive [-h] [--latex] name ")
    assert f" {cli.DERIVE_TOOLS['derive']} " in out
    assert " name a declared model (zmpkit.derive.models()) " in out
    assert " --latex print LaTeX instead of plain text" in out


def test_derive_latex_prints_latex(capsys):
    assert cli.main(["derive", "point_mass", "--latex"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("[eq 7] ZMP of the point mass:\n    ") and "\\frac{" in out
    assert cli.main(["derive", "point_mass"]) == 0 and "\\frac{" not in capsys.readouterr().out


def test_a_bad_argument_of_the_runtime_commands_exits_2_in_one_line(capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["simulate", "--bogus"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err == "zmpkit: error: unrecognized arguments: --bogus\n"


def test_zmpkit_regenerate_hands_its_arguments_to_the_derivation_tool(monkeypatch):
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
    def failing(argv):
        raise error
    monkeypatch.setattr(cli, "_cmd_regenerate", failing)
    assert cli.main(["regenerate", "--check"]) == 2
    assert capsys.readouterr().err == says + "\n"


def test_export_mjcf_prints_the_model_or_writes_it_to_an_xml_file(tmp_path, capsys):
    from zmpkit.runtime import mujoco
    text = mujoco.model("articulated")
    assert cli.main(["export-mjcf", "articulated"]) == 0
    assert capsys.readouterr().out == text  # as it is: no newline added
    assert cli.main(["export-mjcf", "articulated", "-o", str(tmp_path / "a.txt")]) == 2
    assert capsys.readouterr().err.strip() == f"zmpkit: error: -o {tmp_path / 'a.txt'}: the file name must end in .xml"
    assert not (tmp_path / "a.txt").exists()
