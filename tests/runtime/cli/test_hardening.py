"""Hostile input and interruptions (issue 12): every behaviour fails in one line, before any work,
and leaves every file as it was."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from zmpkit import runtime

CLI = [sys.executable, "-m", "zmpkit.runtime.cli"]


def zmpkit(*argv, cwd):
    return subprocess.run([*CLI, *argv], capture_output=True, text=True, cwd=cwd)


def one_line_error(proc, *fragments):
    assert proc.returncode != 0
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr, proc.stderr
    for fragment in fragments:
        assert fragment in proc.stderr, proc.stderr


@pytest.mark.parametrize("argv,says", [
    (["--plot", "walk"], "--plot walk: the file name must end in .png"),
    (["--plot", "."], "must end in .png"),
    (["--animate", "walk.png"], "must end in .gif"),
    (["--csv", "out.csv", "--plot", "fig.png", "--animate", "fig.png"], "must end in .gif"),
    (["--csv", ""], "--csv: give a file name"),
    (["--dt", "1e-320"], "out of range (expected >= 1e-06 and <= 0.05)"),
    (["--steps", "10000"], "option 'steps' = 10000 needs 6667 s of walking"),
    (["--v-ref", "1e308", "--steps", "1"], "option 'v_ref' = 1e+308 is out of range (expected > 0 and <= 10)"),
    (["--steps", "x"], "argument --steps: invalid int value: 'x'"),
    (["--bogus"], "unrecognized arguments: --bogus"),
])
def test_bad_requests_are_one_line_before_the_rollout(argv, says, tmp_path):
    one_line_error(zmpkit("simulate", *argv, cwd=tmp_path), says)
    assert list(tmp_path.iterdir()) == []


def test_the_same_path_for_two_outputs_is_refused(tmp_path):
    one_line_error(zmpkit("simulate", "--csv", "x.png", "--plot", "x.png", cwd=tmp_path), "name the same file")
    one_line_error(zmpkit("simulate", "--csv", str(tmp_path), cwd=tmp_path), "is a directory")


def test_outputs_are_written_all_or_none_and_never_through_a_symlink(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    (tmp_path / ".partial-walk.csv").symlink_to(victim)  # the old fixed temporary name, as a trap
    (tmp_path / "walk.csv").write_text("old csv")
    (tmp_path / "walk.png").mkdir()  # --plot will fail: its target is a directory
    proc = zmpkit("simulate", "--steps", "2", "--csv", "walk.csv", "--plot", "walk.png", cwd=tmp_path)
    one_line_error(proc, "is a directory")
    (tmp_path / "walk.png").rmdir()
    proc = zmpkit("simulate", "--steps", "2", "--csv", "walk.csv", "--plot", "walk.png", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert victim.read_text() == "keep me" and (tmp_path / "walk.csv").read_text().startswith("t,x,y")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".partial-walk.csv", "victim.txt", "walk.csv", "walk.png"]


def test_a_failing_later_output_leaves_the_earlier_one_untouched(tmp_path, monkeypatch):
    from zmpkit.runtime import outputs
    (tmp_path / "a.csv").write_text("before")

    def boom(path):
        raise OSError("disk full")
    with pytest.raises(OSError, match="disk full"):
        outputs.write_all([(tmp_path / "a.csv", lambda p: open(p, "w").write("after")), (tmp_path / "b.png", boom)])
    assert (tmp_path / "a.csv").read_text() == "before"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]


@pytest.mark.parametrize("options", [dict(params={"m": 1e-320}), dict(y0=0.27)])
def test_plot_and_animation_of_a_run_that_ended_in_an_event(options, tmp_path):
    from zmpkit.runtime import plots
    r = runtime.simulate("articulated", **options).finite_part()
    assert np.isfinite(r.x).all() and len(r.t) >= 1
    plots.figure9(r, tmp_path / "f.png")
    plots.animate(r, tmp_path / "a.gif", runtime.load("articulated", **options.get("params", {})))
    assert (tmp_path / "f.png").stat().st_size > 0 and (tmp_path / "a.gif").stat().st_size > 0


def test_ctrl_c_stops_a_long_rollout_at_once(tmp_path):
    (tmp_path / "walk.csv").write_text("old")
    # a walk that never steps (gains near zero) runs to its horizon, 122 s at 10 us: about 12 million samples
    proc = subprocess.Popen([*CLI, "simulate", "--steps", "60", "--k-px", "1e-9", "--k-vx", "1e-9", "--dt", "1e-5",
                             "--csv", "walk.csv"], cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)  # inside the compiled loop: the run needs several seconds
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=30)[1]
    assert proc.returncode == 130 and time.perf_counter() - sent < 0.2 + 0.3  # 0.2 s, plus the process exit
    assert err.strip() == "zmpkit: interrupted; no output was written"
    assert (tmp_path / "walk.csv").read_text() == "old"


def test_debug_shows_the_traceback(tmp_path):
    proc = zmpkit("simulate", "--debug", "--dt", "1e-320", cwd=tmp_path)
    assert proc.returncode != 0 and "Traceback" in proc.stderr


@pytest.mark.parametrize("name,options,says", [
    ("prismatic", dict(y_ref=0.5), "needs l = 0.5, outside its range [0.2, 0.4]"),
    ("articulated", dict(y_ref=0.3), "out of the reach of the leg with m=1.54, l=0.138"),
    ("articulated", dict(q_guess=(0.3, 0.3)), "q_guess is singular"),
    ("articulated", dict(y0=1e300), "out of the reach of the leg with m=1.54, l=0.138"),
    ("articulated", dict(vx0=1e300), "'vx0'"),
])
def test_simulate_refuses_what_the_leg_cannot_do_before_the_rollout(name, options, says):
    with pytest.raises(ValueError, match=None) as info:
        runtime.simulate(name, **options)
    assert says in str(info.value)
    assert f"{name}_trunk" not in str(info.value) and "\n" not in str(info.value)  # no internal function names


@pytest.mark.parametrize("value,says", [(-1.0, "must be positive"), (0.0, "must be positive"),
                                        (10**400, "too large for a float"), (float("inf"), "must be finite")])
def test_load_refuses_non_physical_parameters(value, says):
    with pytest.raises(ValueError, match=says):
        runtime.load("articulated", m=value)


def test_a_vanishing_leg_mass_is_allowed_a_negative_one_is_not():
    assert runtime.load("articulated_biped", m_link=0.0).parameters["m_link"] == 0.0
    with pytest.raises(ValueError, match="'m_link' .* must be nonnegative"):
        runtime.load("articulated_biped", m_link=-0.1)


def test_outputs_get_the_umask_or_the_existing_mode_and_a_linked_target_keeps_its_link(tmp_path):
    from zmpkit.runtime import outputs
    old = os.umask(0o022)
    try:
        (tmp_path / "kept.csv").write_text("x")
        os.chmod(tmp_path / "kept.csv", 0o640)
        real = tmp_path / "real.csv"
        real.write_text("x")
        (tmp_path / "link.csv").symlink_to(real)
        write = lambda p: open(p, "w").write("new")  # noqa: E731
        outputs.write_all([(tmp_path / "new.csv", write), (tmp_path / "kept.csv", write),
                           (tmp_path / "link.csv", write)], say=lambda _: None)
    finally:
        os.umask(old)
    assert (tmp_path / "new.csv").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "kept.csv").stat().st_mode & 0o777 == 0o640
    assert (tmp_path / "link.csv").is_symlink() and real.read_text() == "new"


@pytest.mark.parametrize("name,options,says", [
    ("articulated_biped", dict(margin=0.05), "option 'margin' (0.05) leaves no sole"),
    ("articulated", dict(y_min=1.0), "option 'y_min' (1.0) must be less than option 'y_ref'"),
])
def test_options_that_cannot_go_together_are_refused(name, options, says):
    with pytest.raises(ValueError) as info:
        runtime.simulate(name, **options)
    assert says in str(info.value)


def test_a_coordinate_unit_must_be_rad_or_m_and_sin_takes_only_angles():
    import sympy as sp
    from zmpkit.derive import Coordinate, Gait, GeometryError, LegGeometry, Parameter
    a, b = sp.symbols("a b", real=True)
    m, l, g = sp.symbols("m l g", positive=True)
    spec = dict(name="demo", parameters=(Parameter(m, "kg", 1.0), Parameter(l, "m", 0.1), Parameter(g, "m/s^2", 9.81)),
                trunk=(l * (sp.sin(a) + sp.sin(b)), l * (sp.cos(a) + sp.cos(b))), mass=m, gravity=g,
                gait=Gait(v_ref=0.1, y_ref=0.15, step_length=0.05))
    with pytest.raises(GeometryError, match="coordinate a has unit 'deg'"):
        LegGeometry(coordinates=(Coordinate(a, "deg"), Coordinate(b, "rad")), **spec)
    with pytest.raises(GeometryError, match=r"coordinate\(s\) \['b'\], declared as lengths"):
        LegGeometry(coordinates=(Coordinate(a, "rad"), Coordinate(b, "m")), **spec)


def test_the_optional_modules_are_attributes_of_the_runtime():
    code = ("import sys; from zmpkit import runtime; assert 'mujoco' not in sys.modules; "
            "assert callable(runtime.mujoco.model) and callable(runtime.sweeps.sweep)")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_an_output_that_cannot_be_written_is_refused_before_the_rollout(tmp_path):
    one_line_error(zmpkit("simulate", "--csv", "/proc/walk.csv", cwd=tmp_path), "cannot write in /proc")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("options, says", [
    (dict(T=0), "option 'T' = 0 is out of range (expected > 0)"),
    (dict(T=-1.0), "option 'T' = -1 is out of range (expected > 0)"),
    (dict(dt=0.0), "option 'dt' = 0 is out of range (expected > 0 and <= 1)"),
    (dict(dt=2.0), "option 'dt' = 2 is out of range (expected > 0 and <= 1)"),
    (dict(y=0.0), "option 'y' = 0 is out of range (expected > 0)"),
    (dict(g=float("nan")), "option 'g' = nan is out of range (expected > 0)"),
    (dict(x0=float("inf")), "option 'x0' = inf is out of range (expected a finite number)"),
    (dict(delta_hi="far"), "option 'delta_hi' must be a real number, got str"),
    (dict(T=1e9), "ramp_point_mass needs 1e+12 samples at dt = 0.001 s, more than "),
])
def test_the_ramp_of_figure_3_refuses_a_bad_argument_in_one_line_naming_it(options, says):
    """Issue 35 #15: ramp_point_mass(T=0) raised ZeroDivisionError; every argument goes through the
    option checker."""
    from zmpkit.runtime import walk

    with pytest.raises((ValueError, TypeError)) as info:
        walk.ramp_point_mass(**options)
    assert str(info.value).startswith(says) and "\n" not in str(info.value)
    t, x, ramp = walk.ramp_point_mass(T=0.01)  # a short ramp still runs
    assert len(t) == 11 and ramp[-1] == pytest.approx(0.05)
