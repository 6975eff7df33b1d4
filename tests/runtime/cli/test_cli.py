"""The ``zmpkit`` command's outputs checked for their data: each flag honoured, each CSV column the
rollout's column, ``zmpkit derive`` printing each result under its own equation, ``--animate`` a GIF
of the walk's frames. In-process (``cli.main``), so each takes well under a second."""
import csv
import re

import numpy as np
import pytest
import sympy as sp

from zmpkit.derive import paper
from zmpkit.derive.trig import TrigRing
from zmpkit.runtime import cli, walk


def run(capsys, *argv):
    code = cli.main(list(argv))
    out = capsys.readouterr()
    assert code == 0, out.err
    return out.out


def read_csv(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def expected_columns(r, coordinates, forces):
    """The CSV's columns as the rollout holds them, named per coordinate (README)."""
    out = {}
    for key, values in r.columns.items():
        if values.ndim == 1:
            out[key] = values.astype(float)
            continue
        names = {"tau": forces, "q": coordinates, "dq": ["d" + c for c in coordinates]}[key]
        out.update({n: values[:, i] for i, n in enumerate(names)})
    return out


@pytest.mark.parametrize("name,argv,options", [
    ("prismatic", ["--steps", "2", "--v-ref", "0.18", "--k-py", "650", "--x0", "0.01", "--vy0", "-0.01"],
     dict(steps=2, v_ref=0.18, k_py=650.0, x0=0.01, vy0=-0.01)),
    ("articulated", ["--law", "printed", "--param", "m=1.6"], dict(law="printed", params={"m": 1.6})),
    ("point_mass", ["--law", "regulation", "--x-ref", "0.4", "--duration", "1", "--vx0", "0.1"],
     dict(law="regulation", x_ref=0.4, duration=1.0, vx0=0.1)),
])
def test_csv_holds_each_column_of_the_rollout_the_flags_ask_for(capsys, tmp_path, name, argv, options):
    path = tmp_path / "run.csv"
    run(capsys, "simulate", name, *argv, "--csv", str(path))
    header, data = read_csv(path)
    r = walk.simulate(name, **options)
    coords = {"prismatic": (["theta", "l"], ["tau", "f"]), "articulated": (["theta1", "theta2"], ["tau1", "tau2"]),
              "point_mass": ([], [])}[name]
    expected = expected_columns(r, *coords)
    assert header == list(expected)
    for i, key in enumerate(header):
        np.testing.assert_array_equal(data[:, i], expected[key], err_msg=key)  # repr round-trips exactly


def test_law_flag_is_honoured(capsys, tmp_path):
    """--law printed fails within a step where the derived law walks (test_walk), here via the CLI."""
    out = run(capsys, "simulate", "articulated", "--law", "printed")
    assert re.search(r"outcome\s+stopped in step [12] of 20 at t = \S+ s: \w+ \(", out)
    out = run(capsys, "simulate", "point_mass", "--law", "regulation", "--x-ref", "0.5")
    assert re.search(r"law\s+regulation", out)
    final = float(re.search(r"final x \[m\]\s+(\S+)", out).group(1))
    assert final == pytest.approx(walk.simulate("point_mass", law="regulation", x_ref=0.5).x[-1], abs=1e-6)
    assert abs(final - 0.5) < 1e-6


def test_summary_rows_are_the_walks_figures(capsys):
    out = run(capsys, "simulate", "prismatic", "--steps", "12")
    s = walk.simulate("prismatic", steps=12).summary
    assert re.search(rf"outcome\s+walked the {s['steps']} steps asked\n", out) and s["steps"] == 12
    assert f"{s['mean_speed']:.4f} (v_ref 0.2000)" in out and "last 10 steps" in out
    assert f"{s['rms_height_error'] * 1e3:.4f}" in out
    assert f"{s['time_saturated'] * 100:.1f} %" in out


def blocks(text):
    """``zmpkit derive`` output as [(label, title, expression text)]."""
    found = re.findall(r"^\[(.+?)\] (.+?):\n((?:    .*\n?|[^\[].*\n?)+)", text, flags=re.M)
    return [(label, title, body.strip()) for label, title, body in found]


def parse(text, symbols):
    return sp.parse_expr(text, local_dict={s.name: s for s in symbols})


def test_derive_prints_each_point_mass_result_under_its_equation(capsys):
    """Each block labelled eq N holds the printed form of eq N (paper.PRINTED, data typed from the
    transcription): a result under the wrong label fails."""
    printed = {"eq 7": paper.PRINTED[7].rhs, "eq 8": paper.PRINTED[8].rhs, "eq 9": paper.PRINTED[9].rhs,
               "eq 10": paper.PRINTED[10].lhs - paper.PRINTED[10].rhs, "eq 12": paper.PRINTED[12].rhs,
               "eq 13": paper.PRINTED[13].lhs, "eq 14": paper.PRINTED[14].rhs, "eq 16": paper.PRINTED[16].rhs,
               "eq 18": paper.PRINTED[18].rhs}
    found = blocks(run(capsys, "derive", "point_mass"))
    labels = [label for label, _, _ in found]
    assert set(printed) <= set(labels) and len(labels) == len(set(labels))
    ring = TrigRing(())
    for label, _, body in found:
        if label in printed:
            expr = parse(body, printed[label].free_symbols | {sp.Symbol("delta", real=True)})
            expr = expr.rhs if isinstance(expr, sp.Eq) else expr
            assert ring.is_zero(expr - printed[label]), (label, body)


def test_derive_prints_the_prismatic_constraint_and_reduced_dynamics_under_their_labels(capsys):
    found = {title: (label, body) for label, title, body in blocks(run(capsys, "derive", "prismatic"))}
    from zmpkit import derive
    leg = derive.model("prismatic")
    label, body = found["ZMP constraint a(q, delta) . tau = 0"]
    assert label == "eq 33"
    symbols = set(leg.coordinates) | set(leg.parameters) | {leg.delta, leg.u} | set(sp.symbols("tau f", real=True))
    assert leg.ring.is_zero(parse(body, symbols).lhs - paper.PRINTED[33].lhs)
    label, body = found["vertical scale c in c (ydd + g) = -(y + h) u"]
    assert label == "eq 27-28 (by analogy)" and parse(body, symbols) == paper.m_p


def test_animate_writes_a_gif_of_the_walk(capsys, tmp_path):
    from PIL import Image
    path = tmp_path / "walk.gif"
    run(capsys, "simulate", "articulated", "--steps", "1", "--animate", str(path))
    r = walk.simulate("articulated", steps=1)
    every = int(round(1.0 / (25 * r.options["dt"])))  # 25 frames a second of walk
    with Image.open(path) as gif:
        assert gif.format == "GIF" and gif.n_frames == len(range(0, len(r.t), every))
        frames = []
        for k in (0, gif.n_frames - 1):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("L"), dtype=float))
    assert np.abs(frames[0] - frames[1]).mean() > 0.1  # the figure moves


# --- issue 35: the CLI's outputs and messages ---------------------------------------------------

def fails(capsys, *argv, code=2):
    got = cli.main(list(argv))
    err = capsys.readouterr().err
    assert got == code and err.count("\n") == 1 and "Traceback" not in err, err
    return err.strip()


def test_csv_into_a_device_or_a_fifo_is_streamed_not_replaced(capsys, tmp_path):
    """As root, /dev/null used to become a regular file; a FIFO's reader hung on a replaced FIFO."""
    import os
    import stat
    import threading

    from support.devices import is_device, null_device
    device = null_device(tmp_path)
    before = os.stat(device)
    assert f"wrote {device}" in run(capsys, "simulate", "--steps", "1", "--csv", device)
    assert is_device(device, before)
    fifo = tmp_path / "walk.csv"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo).read()))
    reader.start()
    run(capsys, "simulate", "--steps", "1", "--csv", str(fifo))
    reader.join(30)
    assert got and got[0].startswith("t,x,y") and stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_read_only_csv_or_folder_is_refused_before_the_rollout(capsys, tmp_path):
    ro = tmp_path / "ro.csv"
    ro.write_text("keep")
    ro.chmod(0o444)
    assert fails(capsys, "simulate", "--csv", str(ro)) == (f"zmpkit: error: --csv {ro}: is read-only (mode 0444); "
                                                           "make it writable or give another name")
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        assert fails(capsys, "simulate", "--plot", str(folder / "w.png")) == (
            f"zmpkit: error: --plot {folder / 'w.png'}: the directory {folder} is read-only (mode 0555)")
    finally:
        folder.chmod(0o755)
    assert ro.read_text() == "keep" and list(folder.iterdir()) == []


def test_a_csv_on_a_symlink_loop_is_one_line_naming_it(capsys, tmp_path):
    (tmp_path / "loop.csv").symlink_to("loop.csv")
    assert fails(capsys, "simulate", "--csv", str(tmp_path / "loop.csv")) == (
        f"zmpkit: error: --csv {tmp_path / 'loop.csv'}: symlink loop; give a file name that resolves")


def test_ctrl_c_between_the_renames_leaves_every_output_as_it_was_and_says_so(capsys, tmp_path, monkeypatch):
    """The CSV used to be new, the PNG and GIF old, and the message "no output was written" false."""
    import os
    paths = {flag: tmp_path / name for flag, name in (("--csv", "w.csv"), ("--plot", "w.png"), ("--animate", "w.gif"))}
    for path in paths.values():
        path.write_text("old")
    replace = os.replace

    def interrupted(src, dst):  # the GIF's rename onto its target, after the CSV's and the PNG's
        if os.fspath(dst) == str(paths["--animate"]) and not os.fspath(src).endswith(".old"):
            raise KeyboardInterrupt
        return replace(src, dst)
    monkeypatch.setattr(os, "replace", interrupted)
    argv = [a for flag, path in paths.items() for a in (flag, str(path))]
    assert fails(capsys, "simulate", "--steps", "1", *argv, code=130) == "zmpkit: interrupted; no output was written"
    assert [path.read_text() for path in paths.values()] == ["old"] * 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.csv", "w.gif", "w.png"]


def test_derive_without_a_model_is_one_line_naming_the_argument_and_the_models(capsys):
    from zmpkit import derive
    with pytest.raises(SystemExit) as stop:
        cli.main(["derive"])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err == ("zmpkit derive: error: the following arguments are required: name "
                                            f"(one of {', '.join(derive.models())})\n")


def test_ctrl_c_while_the_console_script_imports_is_one_line_and_exit_130():
    """The console script ([project.scripts]), started as pip's wrapper starts it, with a Ctrl-C
    raised where numpy is imported (the runtime's first ~0.3 s): it used to print a KeyboardInterrupt
    traceback and die of SIGINT (exit -2)."""
    import subprocess
    import sys
    from importlib import metadata
    (script,) = metadata.entry_points(group="console_scripts", name="zmpkit")
    code = ("import sys\n"
            "class CtrlC:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'numpy':\n"
            "            raise KeyboardInterrupt\n"
            "sys.meta_path.insert(0, CtrlC())\n"
            f"from {script.module} import {script.attr}\n"
            f"sys.exit({script.attr}())\n")
    proc = subprocess.run([sys.executable, "-c", code, "simulate"], capture_output=True, text=True, timeout=60)
    assert (proc.returncode, proc.stderr) == (130, "zmpkit: interrupted; no output was written\n")
