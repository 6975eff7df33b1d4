"""What each figure says, read from matplotlib's objects (issue 33): every axis labelled in the
paper's words with its unit and free of offset or scientific notation once drawn, the step lines in
the legend, a title naming the model and what was asked; the MuJoCo figure is the compiled
engine's plus the measured CoP; the point mass draws Figure 3; the sweep map's axes carry units."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import cli, plots, rollout_options, sweep_plot, sweeps, walk  # noqa: E402

HEIGHT, TIME = "trunk height y [mm]", "time [s]"
TOP = "trunk position x [m]"
ZMP_LEG = "ZMP position delta [mm],\nfrom the stance ankle"
ZMP_BIPED = "ZMP position [mm],\nfrom the stance ankle"


@pytest.fixture(scope="module")
def leg():
    return walk.simulate("articulated", steps=3)


@pytest.fixture(scope="module")
def biped():
    return walk.simulate("articulated_biped", steps=2, margin=0.005)


def legend(ax):
    return [text.get_text() for text in ax.get_legend().get_texts()]


def curves(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def assert_plain(fig):
    """No axis of ``fig`` shows an offset ("+2.4e2") or a scientific multiplier once drawn."""
    fig.canvas.draw()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            assert axis.get_offset_text().get_text() == "", (ax.get_ylabel(), axis.get_offset_text().get_text())


def assert_walk_layout(fig, r, zmp_label):
    """The three panels' labels, the step lines named once in each legend (if any), the title's model, section
    and request, the height panel at least y_ref +- 1 mm (a held height reads flat)."""
    o = r.options
    assert [ax.get_ylabel() for ax in fig.axes[:3]] == [TOP, HEIGHT, zmp_label]
    assert fig.axes[2].get_xlabel() == TIME
    for ax in fig.axes[:3]:
        assert legend(ax).count("step (support exchange)") == (1 if r.steps else 0)
    assert legend(fig.axes[0])[:2] == ["trunk x", f"x_ref = x(0) + v_ref t, v_ref {o['v_ref']:g} m/s"]
    assert legend(fig.axes[1])[:2] == ["trunk y", f"y_ref = {o['y_ref'] * 1e3:g} mm"]
    assert "sole (heel to toe)" in legend(fig.axes[2])
    section = runtime.manifest()["models"][r.name]["section"]
    title = fig._suptitle.get_text()
    assert title.startswith(f"{r.name}") and f"Section {section}" in title
    assert title.endswith(walk.outcome(r, explain=False)) and f"v_ref {o['v_ref']:g} m/s" in title  # the steps asked, in words
    assert f"{r.steps} support exchange" in title
    lo, hi = fig.axes[1].get_ylim()
    assert lo <= o["y_ref"] * 1e3 - 1 and hi >= o["y_ref"] * 1e3 + 1
    assert_plain(fig)


def test_walk_png_names_every_axis_the_steps_and_the_request(leg):
    """The Quick start's walk.png (figure9): the height panel read without "+2.4e2", the ZMP named
    from the stance ankle, the grey step lines in the legend, the title the model and the request."""
    fig = plots.figure9(leg)
    assert_walk_layout(fig, leg, ZMP_LEG)
    assert legend(fig.axes[2])[:2] == ["sole (heel to toe)", "ZMP delta"]
    np.testing.assert_array_equal(curves(fig.axes[2])["ZMP delta"].get_ydata(), leg.delta * 1e3)
    assert fig._suptitle.get_text().startswith("articulated, Section 4.1: ZMP manipulation walk (Figure 9)\n")
    assert fig._suptitle.get_text().endswith(f"walked the {leg.options['steps']} steps asked")
    assert "MuJoCo" not in fig._suptitle.get_text()
    plt.close(fig)


def test_a_written_figure_reads_without_offset_or_scientific_notation():
    """Any figure through plots.written (every figure of zmpkit): a height of 240 mm held to 4 um,
    or a value of 1e-7, reads as its ticks say, with no "+2.4e2" or "1e-7" beside the axis."""
    fig, (held, tiny) = plt.subplots(2, 1)
    held.plot([0, 1], [240.0, 240.004])
    tiny.plot([0, 1e-7], [0, 3e-7])
    plots.written(fig, None)
    assert_plain(fig)
    plt.close(fig)


def test_the_biped_figure_names_the_commanded_and_the_actual_zmp_and_the_margin(biped, monkeypatch):
    fig = plots.zmp_figure(biped)
    assert_walk_layout(fig, biped, ZMP_BIPED)
    assert legend(fig.axes[2])[:4] == ["sole (heel to toe)", "sole less the margin (5 mm)",
                                       "delta, the commanded ZMP", "the plant's actual ZMP"]
    np.testing.assert_array_equal(curves(fig.axes[2])["the plant's actual ZMP"].get_ydata(), biped.zmp * 1e3)
    assert "mass_aware controller" in fig._suptitle.get_text()
    plt.close(fig)
    monkeypatch.setattr(biped, "event", ("fell", 1.234), raising=False)
    fig = plots.zmp_figure(biped)
    assert fig._suptitle.get_text().endswith("at t = 1.234 s: fell")
    plt.close(fig)


def test_the_mujoco_figure_is_the_compiled_engines_plus_the_measured_cop(tmp_path):
    """plot_cop draws the compiled engine's figure of the MuJoCo run (same panels, labels, legends)
    with MuJoCo's CoP on the ZMP panel and MuJoCo in the title; the CLI's --plot writes it."""
    from zmpkit.runtime import mujoco
    r = mujoco.simulate("articulated").finite_part()
    compiled = plots.figure(r)
    fig = mujoco.plot_cop(r)
    assert [ax.get_ylabel() for ax in fig.axes] == [ax.get_ylabel() for ax in compiled.axes]
    assert [legend(ax) for ax in fig.axes[:2]] == [legend(ax) for ax in compiled.axes[:2]]
    assert legend(fig.axes[2]) == [*legend(compiled.axes[2]), "CoP measured (MuJoCo contact forces)"]
    np.testing.assert_array_equal(curves(fig.axes[2])["CoP measured (MuJoCo contact forces)"].get_ydata(), r.cop * 1e3)
    assert fig._suptitle.get_text().startswith("articulated in MuJoCo, Section ")
    assert fig._suptitle.get_text() == compiled._suptitle.get_text()
    assert_walk_layout(fig, r, ZMP_LEG)
    plt.close(compiled)
    plt.close(fig)
    out = tmp_path / "mj.png"
    assert cli.main(["simulate", "articulated", "--engine", "mujoco", "--plot", str(out)]) == 0
    assert out.stat().st_size > 10_000


def test_the_point_mass_plot_is_figure_3_from_the_runs_initial_state(tmp_path, capsys):
    """``zmpkit simulate point_mass --plot`` draws Figure 3: Section 2's ramp (eq 8 by RK4) from the
    run's initial x, velocity and height; --animate stays refused in one line."""
    r = walk.simulate("point_mass", x0=0.01, vx0=0.02)
    fig = plots.figure(r)
    (ax,) = fig.axes
    t, x, ramp = walk.ramp_point_mass(x0=0.01, v0=0.02, y=r.y[0])
    drawn = curves(ax)
    np.testing.assert_array_equal(drawn["mass x, simulated (eq 8, RK4)"].get_ydata(), x)
    np.testing.assert_array_equal(drawn["ZMP delta(t), the ramp"].get_ydata(), ramp)
    assert legend(ax) == ["mass x, simulated (eq 8, RK4)", "ZMP delta(t), the ramp"]
    assert (ax.get_xlabel(), ax.get_ylabel()) == (TIME, "horizontal position [m]")
    assert ax.get_title().startswith("point_mass, Section 2-3 (Figure 3): the ZMP ramped -50 to 50 mm in 1 s")
    assert "x(0) 0.01 m, xd(0) 0.02 m/s, height 0.8 m, g 9.81 m/s^2" in ax.get_title()
    assert_plain(fig)
    plt.close(fig)
    out = tmp_path / "pm.png"
    assert cli.main(["simulate", "point_mass", "--plot", str(out)]) == 0 and out.stat().st_size > 10_000
    assert cli.main(["simulate", "point_mass", "--animate", str(tmp_path / "pm.gif")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--animate is not available for this model" in err


def test_figure3_with_the_closed_form_names_all_three_curves():
    t = np.linspace(0, 1, 11)
    fig = plots.figure3((t, t ** 2, 0.1 * t), (t, t ** 2))
    assert legend(fig.axes[0]) == ["mass x(t), Section 2 closed form", "mass x, simulated (eq 8, RK4)",
                                   "ZMP delta(t), the ramp"]
    assert fig.axes[0].get_title() == "point mass (Section 2, Figure 3): its ZMP on a ramp"
    assert_plain(fig)
    plt.close(fig)


def test_the_sweep_maps_axes_carry_the_options_units(monkeypatch, tmp_path):
    """An option's unit is the manifest's ``unit``, a parameter override's the model's parameter's
    (walk.unit); ``zmpkit sweep --plot`` passes its model."""
    assert [walk.unit("articulated", key) for key in ("v_ref", "step_length", "params.m", "k_px")] == \
        ["m/s", "m", "kg", None]
    assert walk.unit("articulated_biped", "controller_params.m_link") == "kg"
    table = {"v_ref": [0.1, 0.2], "params.m": [1.2, 1.5], "steps": [1, 2], "event": ["none", "none"]}
    fig = sweep_plot.feasibility_map(table, "v_ref", "params.m", name="articulated")
    assert (fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()) == ("v_ref [m/s]", "params.m [kg]")
    assert_plain(fig)
    plt.close(fig)
    recorded = [dict(o, unit="rad/s") if o["name"] == "v_ref" else o for o in walk.option_table("articulated")]
    monkeypatch.setattr(rollout_options, "option_table", lambda name: recorded)  # where walk.unit reads it
    assert walk.unit("articulated", "v_ref") == "rad/s"  # read from the manifest's table, never typed
    monkeypatch.undo()
    drawn = []
    monkeypatch.setattr(sweep_plot, "written", lambda fig, path: drawn.append(fig))
    monkeypatch.setattr("zmpkit.runtime.outputs.write_all", lambda writes: [write(path) for path, write in writes])
    assert cli.main(["sweep", "--grid", "v_ref=0.1:0.2:2", "--grid", "step_length=0.05:0.06:2", "--set", "steps=1",
                     "--workers", "1", "--plot", str(tmp_path / "map.png")]) == 0
    (fig,) = drawn
    assert (fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()) == ("v_ref [m/s]", "step_length [m]")
    plt.close(fig)
