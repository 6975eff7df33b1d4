"""What each figure says, read from matplotlib's objects (issue 33): every axis labelled in the
paper's words with its unit and free of offset or scientific notation once drawn, the step lines in
the legend, a title naming the model and what was asked; the MuJoCo figure is the compiled
engine's plus the measured CoP; the point mass draws Figure 3; the sweep map's axes carry units."""
import os

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import cli, plots, rollout_options, sweep_plot, walk  # noqa: E402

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
    title = fig.get_suptitle()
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
    assert fig.get_suptitle().startswith("articulated, Section 4.1: ZMP manipulation walk (Figure 9)\n")
    assert fig.get_suptitle().endswith(f"walked the {leg.options['steps']} steps asked")
    assert "MuJoCo" not in fig.get_suptitle()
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
    assert "mass_aware controller" in fig.get_suptitle()
    plt.close(fig)
    monkeypatch.setattr(biped, "event", ("fell", 1.234), raising=False)
    fig = plots.zmp_figure(biped)
    assert fig.get_suptitle().endswith("at t = 1.234 s: fell")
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
    assert fig.get_suptitle().startswith("articulated in MuJoCo, Section ")
    assert fig.get_suptitle() == compiled.get_suptitle()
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


@pytest.fixture(scope="module")
def short_walk():
    return walk.simulate("articulated", steps=3)


def lines(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def test_figure9_plots_the_record_against_its_references(short_walk):
    """Figure 9 plots x, y and delta against their dashed references with its labels, title, sole band, step marks and
    legends."""
    import matplotlib.pyplot as plt
    r, o = short_walk, short_walk.options
    fig = plots.figure9(r)
    top, middle, bottom = fig.axes
    x_ref, y_ref = f"x_ref = x(0) + v_ref t, v_ref {o['v_ref']:g} m/s", f"y_ref = {o['y_ref'] * 1e3:g} mm"
    np.testing.assert_array_equal(lines(top)["trunk x"].get_xydata(), np.column_stack([r.t, r.x]))
    np.testing.assert_allclose(lines(top)[x_ref].get_xydata(), np.column_stack([r.t, r.x[0] + o["v_ref"] * r.t]))
    np.testing.assert_allclose(lines(middle)["trunk y"].get_xydata(), np.column_stack([r.t, r.y * 1e3]))
    assert lines(middle)[y_ref].get_ydata() == pytest.approx([o["y_ref"] * 1e3] * 2)
    np.testing.assert_allclose(lines(bottom)["ZMP delta"].get_xydata(), np.column_stack([r.t, r.delta * 1e3]))
    assert [ax.get_ylabel() for ax in fig.axes] == ["trunk position x [m]", "trunk height y [mm]",
                                                    "ZMP position delta [mm],\nfrom the stance ankle"]
    assert bottom.get_xlabel() == "time [s]" and fig.get_suptitle() == (
        f"{r.name}, Section 4.1: ZMP manipulation walk (Figure 9)\n"
        f"v_ref {o['v_ref']:g} m/s; ran {r.t[-1]:.2f} s, {r.steps} support exchanges: {walk.outcome(r, explain=False)}")
    # the references dashed, y_ref in the second colour of the cycle (y the first)
    assert lines(top)[x_ref].get_linestyle() == "--" and lines(middle)[y_ref].get_linestyle() == "--"
    assert lines(middle)[y_ref].get_color() == "C1"
    sole = next(p for p in bottom.patches if p.get_label() == "sole (heel to toe)")
    ys = sole.get_path().vertices[:, 1] if hasattr(sole, "get_path") else sole.get_xy()[:, 1]
    lo, hi = sole.get_transform().transform([[0, min(ys)], [0, max(ys)]])[:, 1]
    lo, hi = bottom.transData.inverted().transform([[0, lo], [0, hi]])[:, 1]
    assert (lo, hi) == pytest.approx((o["heel"] * 1e3, o["toe"] * 1e3))
    for ax in fig.axes:  # each step instant marked on every axis (the first named), every curve in the legend
        marked = [line for line in ax.get_lines() if line.get_label() in (plots.STEP, "_step")]
        assert [line.get_xdata()[0] for line in marked] == pytest.approx(list(r.step_times))
        assert [line.get_label() for line in marked] == [plots.STEP] + ["_step"] * (len(marked) - 1)
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert legend and all(not t.startswith("_") for t in legend) and legend[-1] == plots.STEP
    plt.close(fig)


def test_figure9_layout_sole_band_behind_and_legends_upper_left(short_walk):
    """The sole is a light grey band (the ZMP trace over it stays readable), and every panel's legend
    sits in its upper left corner, as in the paper's Figure 9."""
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt
    fig = plots.figure9(short_walk)
    sole = next(p for p in fig.axes[2].patches if p.get_label() == "sole (heel to toe)")
    r, g, b, _ = sole.get_facecolor()
    assert r == g == b and r >= 0.85, mcolors.to_hex(sole.get_facecolor())
    fig.canvas.draw()
    for ax in fig.axes:
        box = ax.get_legend().get_window_extent().transformed(ax.transAxes.inverted())
        assert box.x0 < 0.05 and box.y1 > 0.95, (ax.get_ylabel(), box)
    # three panels stacked, 8 x 7 in, on one time axis: zooming one zooms them all
    assert len(fig.axes) == 3 and tuple(fig.get_size_inches()) == (8, 7)
    assert [ax.get_subplotspec().get_geometry()[:2] for ax in fig.axes] == [(3, 1)] * 3
    assert all(fig.axes[0].get_shared_x_axes().joined(fig.axes[0], ax) for ax in fig.axes[1:])
    # legends asked for upper left in 8 pt; each step instant a thin light grey line on every panel
    assert len(short_walk.step_times) >= 2
    for ax in fig.axes:
        legend = ax.get_legend()
        assert legend._loc == 2 and {t.get_fontsize() for t in legend.get_texts()} == {8.0}
        steps = [line for line in ax.get_lines() if line.get_xdata()[0] in short_walk.step_times
                 and line.get_xdata()[0] == line.get_xdata()[1]]
        assert len(steps) == len(short_walk.step_times)
        assert {(mcolors.to_hex(line.get_color()), line.get_linewidth()) for line in steps} == {(mcolors.to_hex("0.7"), 0.5)}
    plt.close(fig)


def test_a_figure_written_to_a_file_is_100_dpi_and_closed(short_walk, tmp_path):
    """At 100 dpi whatever the user's matplotlibrc says (here 30 and 50), and the figure written is
    the one closed, also when it is not the current figure."""
    import matplotlib.image as mimage
    import matplotlib.pyplot as plt
    before = set(plt.get_fignums())
    with plt.rc_context({"savefig.dpi": 30, "figure.dpi": 50}):
        fig = plots.figure9(short_walk, tmp_path / "f9.png")
        assert mimage.imread(tmp_path / "f9.png").shape[:2] == (700, 800)  # 8 x 7 in at 100 dpi
        assert not plt.fignum_exists(fig.number) and set(plt.get_fignums()) == before
        fig, current = plt.figure(figsize=(2, 1)), plt.figure()
        assert plots.written(fig, tmp_path / "small.png") is fig
        assert mimage.imread(tmp_path / "small.png").shape[:2] == (100, 200)
        assert not plt.fignum_exists(fig.number) and plt.fignum_exists(current.number)
        plt.close(current)


def test_animation_draws_the_declared_skeleton_with_its_joints(short_walk, monkeypatch, tmp_path):
    """The first frame's stick figure is NAME_skeleton of the first sample, shifted to the stance
    foot, each joint marked; the ZMP dot sits on the ground at foot + zmp."""
    from matplotlib.animation import FuncAnimation
    drawn = {}

    def save(self, path, writer=None):  # draw the first frame instead of writing a GIF
        drawn["artists"] = self._func(0)
    monkeypatch.setattr(FuncAnimation, "save", save)
    r = short_walk
    model = runtime.load("articulated")
    plots.animate(r, tmp_path / "a.gif", model)
    leg, sole, trunk, zmp, title = drawn["artists"]
    expected = np.asarray(model.skeleton(r.q[[0]])).reshape(-1, 2) + [r.foot[0], 0]
    np.testing.assert_allclose(leg.get_xydata(), expected)
    assert leg.get_marker() == "o" and leg.get_linestyle() == "-"
    assert trunk.get_xydata().tolist() == [[r.x[0], r.y[0]]]
    zmp_x = r.zmp[0] if "zmp" in r.columns else r.delta[0]
    assert zmp.get_xydata().tolist() == [[r.foot[0] + zmp_x, 0]]
    assert sole.get_xydata()[:, 0].tolist() == [r.foot[0] + r.options["heel"], r.foot[0] + r.options["toe"]]


def test_feasibility_map_shares_one_colour_scale_and_marks_the_default_gait():
    """The feasibility map puts all runs on one colour scale and marks the default gait with a cross larger than the
    run markers."""
    import matplotlib.pyplot as plt
    from zmpkit.runtime import sweep_plot
    codes = walk.event_names()
    events = [codes[0], codes[1], codes[0], codes[1]]
    table = {"v_ref": [0.1, 0.2, 0.3, 0.4], "step_length": [0.05, 0.06, 0.07, 0.08],
             "steps": [1.0, 2.0, 30.0, 40.0], "event": events}
    fig = sweep_plot.feasibility_map(table, "v_ref", "step_length", default=(0.25, 0.065))
    ax = fig.axes[0]
    scales = {(c.norm.vmin, c.norm.vmax) for c in ax.collections}
    assert len(ax.collections) == 2 and scales == {(1.0, 40.0)}  # one scale: a colour means one value
    (cross,) = [line for line in ax.get_lines() if line.get_label() == "default gait"]
    assert cross.get_xydata().tolist() == [[0.25, 0.065]]
    assert cross.get_marker() == "+" and cross.get_linestyle() == "None"
    runs = ax.collections[0].get_sizes()[0] ** 0.5  # a scatter's size is in points^2
    assert cross.get_markersize() > 2 * runs  # the cross stands out over the run markers
    plt.close(fig)


def test_figure3_plots_the_closed_form_the_simulation_and_the_ramp_as_labelled(tmp_path):
    """Figure 3's analogue: 7 x 4 in at 100 dpi, the closed form solid, the simulation dashed, the
    ramp dotted, each under its label in the legend, time [s] against horizontal position [m]."""
    from PIL import Image
    t = np.linspace(0.0, 1.0, 5)
    section2, simulated = (t, t ** 2, 0.1 * t), (t[::2], t[::2] ** 2 + 0.01)
    with matplotlib.rc_context({"savefig.dpi": 72}):  # its own 100 dpi, whatever the user's matplotlibrc says
        fig = plots.figure3(section2, simulated, tmp_path / "f3.png")
    (ax,) = fig.axes
    assert tuple(fig.get_size_inches()) == (7, 4) and Image.open(tmp_path / "f3.png").size == (700, 400)
    curves = {"mass x(t), Section 2 closed form": (section2[:2], "-"), "mass x, simulated (eq 8, RK4)": (simulated, "--"),
              "ZMP delta(t), the ramp": ((t, section2[2]), ":")}
    assert [line.get_label() for line in ax.get_lines()] == list(curves)
    for line, ((x, y), style) in zip(ax.get_lines(), curves.values()):
        np.testing.assert_array_equal(line.get_xydata(), np.column_stack([x, y]))
        assert line.get_linestyle() == style
    assert [text.get_text() for text in ax.get_legend().get_texts()] == list(curves)
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("time [s]", "horizontal position [m]")


def test_feasibility_map_draws_each_event_with_its_marker_and_names_what_it_shows(tmp_path):
    """The runs of each event one scatter, in the order of the event codes, its marker SHAPES[code]
    and its label the event and its count; viridis over the colour column's finite range (0-1 when
    it has none), black edges; the colour bar labelled as LABELS says; a table read from CSV (text)
    plots as numbers; the default gait a red cross; 8 x 5.5 in at 100 dpi; a missing column named.
    (A run whose colour is NaN is drawn by no marker: matplotlib masks it.)"""
    import matplotlib.pyplot as plt
    from PIL import Image

    from zmpkit.runtime import sweep_plot
    codes = walk.event_names()
    events = [codes[2], codes[0], codes[2], codes[2]]
    table = {"v_ref": ["0.1", "0.2", "0.3", "0.4"], "step_length": [0.05, 0.06, 0.07, 0.08],
             "steps": [1.0, 2.0, np.nan, 40.0], "zmp_margin_min": [np.nan] * 4, "event": events}
    with matplotlib.rc_context({"savefig.dpi": 72}):
        fig = sweep_plot.feasibility_map(table, "v_ref", "step_length", default=(0.25, 0.065), path=tmp_path / "f.png")
    assert tuple(fig.get_size_inches()) == (8, 5.5) and Image.open(tmp_path / "f.png").size == (800, 550)
    ax, bar = fig.axes
    first, second = ax.collections
    assert (first.get_label(), second.get_label()) == (f"{codes[0]} (1)", f"{codes[2]} (3)")
    assert first.get_offsets().tolist() == [[0.2, 0.06]]
    assert np.asarray(second.get_offsets().data).tolist() == [[0.1, 0.05], [0.3, 0.07], [0.4, 0.08]]
    for scatter, code in ((first, 0), (second, 2)):
        marker = matplotlib.markers.MarkerStyle(sweep_plot.SHAPES[code])
        assert (scatter.get_paths()[0].vertices == marker.get_path().transformed(marker.get_transform()).vertices).all()
        assert scatter.cmap.name == "viridis" and (scatter.norm.vmin, scatter.norm.vmax) == (1.0, 40.0)
        assert scatter.get_sizes().tolist() == [60.0] and scatter.get_linewidths().tolist() == [0.4]
        assert scatter.get_edgecolors().tolist() == [[0.0, 0.0, 0.0, 1.0]]
    assert bar.get_ylabel() == "steps walked"
    scale = bar._colorbar.mappable  # the colour bar's own scale: the runs' one
    assert scale.cmap.name == "viridis" and (scale.norm.vmin, scale.norm.vmax) == (1.0, 40.0)
    (cross,) = [line for line in ax.get_lines() if line.get_label() == "default gait"]
    assert cross.get_color() == "red" and cross.get_markeredgewidth() == 2.5
    plt.close(fig)
    fig = sweep_plot.feasibility_map(table, "v_ref", "step_length", color="zmp_margin_min")
    assert {(c.norm.vmin, c.norm.vmax) for c in fig.axes[0].collections} == {(0.0, 1.0)}  # no finite value
    assert fig.axes[1].get_ylabel() == "least ZMP margin to the sole's edge [m]"
    plt.close(fig)
    fig = sweep_plot.feasibility_map({**table, "k_px": [0.1, 0.2, 0.3, 0.4]}, "v_ref", "step_length", color="k_px")
    assert fig.axes[1].get_ylabel() == "k_px"  # a column LABELS does not name is its own label
    plt.close(fig)
    with pytest.raises(ValueError) as info:
        sweep_plot.feasibility_map(table, "v_ref", "k_px")
    assert str(info.value) == "the table has no column 'k_px'; columns: v_ref, step_length, steps, zmp_margin_min, event"


def test_feasibility_map_orders_events_by_code_keeps_its_colours_under_any_style_and_labels_everything():
    """The events in the order of their codes (not of their names); viridis whatever colour map the
    user's style sets; axes labelled by their columns; the legend "ended by", in 8 pt, its upper left
    corner at (1.25, 1) of the axes, its event markers grey; the title the count of gaits or the one
    given; the default gait's cross 22 pt."""
    import matplotlib.pyplot as plt

    from zmpkit.runtime import sweep_plot
    codes = walk.event_names()
    assert sorted(codes[:2]) != list(codes[:2])  # their names sort the other way round
    table = {"v_ref": [0.1, 0.2, 0.3], "step_length": [0.05, 0.06, 0.07], "steps": [1.0, 2.0, 3.0],
             "event": [codes[1], codes[0], codes[1]]}
    with matplotlib.rc_context({"image.cmap": "plasma"}):
        fig = sweep_plot.feasibility_map(table, "v_ref", "step_length", default=(0.2, 0.06))
    ax, bar = fig.axes
    assert [c.get_label() for c in ax.collections] == [f"{codes[0]} (1)", f"{codes[1]} (2)"]
    assert {c.cmap.name for c in ax.collections} == {"viridis"} and bar._colorbar.mappable.cmap.name == "viridis"
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_title()) == ("v_ref", "step_length", "3 gaits")
    legend = ax.get_legend()
    assert legend.get_title().get_text() == "ended by" and {t.get_fontsize() for t in legend.get_texts()} == {8.0}
    assert legend._loc == 2  # upper left
    assert legend.get_bbox_to_anchor().transformed(ax.transAxes.inverted()).bounds == pytest.approx((1.25, 1, 0, 0))
    for handle in legend.legend_handles[:2]:
        assert handle.get_array() is None and handle.get_facecolor().tolist() == [[0.8, 0.8, 0.8, 1.0]]
    (cross,) = ax.get_lines()
    assert cross.get_markersize() == 22
    plt.close(fig)
    fig = sweep_plot.feasibility_map(table, "v_ref", "step_length", title="a sweep")
    assert fig.axes[0].get_title() == "a sweep"
    plt.close(fig)


def test_zmp_figure_plots_the_actual_zmp_beside_delta_the_margin_dashed_and_titles_the_walk(monkeypatch):
    """A biped's figure: delta and the plant's ZMP in mm on the third axis, the margin's interval
    dashed in grey (none without a margin; the first named), "ZMP position [mm]" from the stance ankle,
    the title the model, controller, and the outcome in words (walk.outcome: the steps asked walked,
    or the step and event that ended it)."""
    import matplotlib.pyplot as plt

    r = walk.simulate("articulated_biped", steps=2, margin=0.005)
    o = r.options
    fig = plots.zmp_figure(r)
    bottom = fig.axes[2]
    assert bottom.get_ylabel() == "ZMP position [mm],\nfrom the stance ankle"
    np.testing.assert_allclose(lines(bottom)["delta, the commanded ZMP"].get_xydata(), np.column_stack([r.t, r.delta * 1e3]))
    actual = lines(bottom)["the plant's actual ZMP"]
    np.testing.assert_allclose(actual.get_xydata(), np.column_stack([r.t, r.zmp * 1e3]))
    assert actual.get_linewidth() == 0.8
    dashed = [line for line in bottom.get_lines() if line.get_linestyle() == "--"]
    assert [line.get_ydata()[0] for line in dashed] == pytest.approx([(o["heel"] + 0.005) * 1e3, (o["toe"] - 0.005) * 1e3])
    assert all(line.get_color() == "0.5" and line.get_linewidth() == 0.8 for line in dashed)
    assert [line.get_label() for line in dashed] == ["sole less the margin (5 mm)", "_margin"]
    asked = f"v_ref {o['v_ref']:g} m/s; ran {r.t[-1]:.2f} s, {r.steps} support exchanges"
    section = runtime.manifest()["models"]["articulated_biped"]["section"]
    assert fig.get_suptitle() == (f"articulated_biped, Section {section}: mass_aware controller\n"
                                        f"{asked}: walked the 2 steps asked")
    plt.close(fig)
    monkeypatch.setattr(r, "event", ("fell", 1.234), raising=False)
    monkeypatch.setitem(r.options, "margin", 0.0)
    fig = plots.zmp_figure(r)
    assert not [line for line in fig.axes[2].get_lines() if line.get_linestyle() == "--"]
    # the step under way is one past the landings, at most the last asked
    assert fig.get_suptitle() == (f"articulated_biped, Section {section}: mass_aware controller\n"
                                        f"{asked}: stopped in step 2 of 2 at t = 1.234 s: fell")
    plt.close(fig)


@pytest.fixture(scope="module")
def biped_walk():
    return walk.simulate("articulated_biped", steps=2)


def _animated(monkeypatch, tmp_path, r, model, **options):
    """plots.animate's FuncAnimation recorded instead of run: its figure, drawing function, frames,
    blit, and the file and writer it was to save to (outputs' temporary file beside walk.gif, in
    ``tmp_path``); and the figures plt.close closed."""
    import matplotlib.animation
    import matplotlib.pyplot as plt

    got, close = {"closed": []}, plt.close

    class Recorded:
        def __init__(self, fig, func, frames=None, blit=False):
            got.update(fig=fig, func=func, frames=frames, blit=blit)

        def save(self, path, writer=None):
            got.update(path=path, writer=writer)

    monkeypatch.setattr(matplotlib.animation, "FuncAnimation", Recorded)
    monkeypatch.setattr(plt, "close", lambda fig=None: got["closed"].append(fig))
    monkeypatch.chdir(tmp_path)
    plots.animate(r, "walk.gif", model, **options)
    close(got["fig"])
    return got


@pytest.mark.parametrize("fps", [25, 10])
def test_the_animation_draws_every_frame_of_a_biped_at_its_rate(biped_walk, monkeypatch, tmp_path, fps):
    """A frame every 1 / (fps dt) samples, saved at fps by Pillow, blitted; at every frame the stance
    and swing legs (the skeleton's two polylines, C0 and C4, joints marked) from the stance foot, the
    sole under it, the trunk, the plant's ZMP on the ground, the time in the title. The view: the
    walk's x range with 15 cm either side, from 2 cm below the ground to 8 cm over the trunk's
    highest, to scale, the ground drawn; the figure closed once saved. Its styles are its own under a
    matplotlibrc that sets others."""
    from matplotlib.animation import PillowWriter

    import matplotlib

    r, o = biped_walk, biped_walk.options
    model = runtime.load("articulated_biped")
    with matplotlib.rc_context({"lines.markersize": 2, "lines.linestyle": "--"}):  # a user's style: not ours
        got = _animated(monkeypatch, tmp_path, r, model, fps=fps)
    every = round(1 / (fps * o["dt"]))
    assert list(got["frames"]) == list(range(0, len(r.t), every)) and got["blit"] is True
    saved = os.path.basename(got["path"])  # through runtime/outputs.py: its temporary file, renamed to walk.gif
    assert os.path.dirname(got["path"]) == str(tmp_path) and saved.startswith(".walk.gif.") and saved.endswith(".gif")
    assert os.listdir(tmp_path) == ["walk.gif"]
    assert isinstance(got["writer"], PillowWriter) and got["writer"].fps == fps
    assert got["closed"] == [got["fig"]]
    ax, = got["fig"].axes
    assert ax.get_xlim() == pytest.approx((r.x.min() - 0.15, r.x.max() + 0.15))
    assert ax.get_ylim() == pytest.approx((-0.02, max(r.y.max(), o["y_ref"]) + 0.08))
    assert ax.get_aspect() == 1.0 and tuple(got["fig"].get_size_inches()) == (8, 3)
    ground, = [line for line in ax.get_lines() if line.get_color() == "k"]  # axhline: y 0 across the axes
    assert list(ground.get_ydata()) == [0, 0] and ground.get_linewidth() == 0.8
    for k in list(got["frames"])[::7] + [list(got["frames"])[-1]]:
        stance, swing, sole, trunk, zmp, title = got["func"](k)
        for line, points, colour in zip((stance, swing), model.skeleton(r.q[[k]]), ("C0", "C4")):
            np.testing.assert_allclose(line.get_xydata(), np.asarray(points).reshape(-1, 2) + [r.foot[k], 0])
            assert (line.get_color(), line.get_marker(), line.get_linestyle(), line.get_linewidth()) == (colour, "o", "-", 2)
        assert sole.get_xydata().tolist() == [[r.foot[k] + o["heel"], 0], [r.foot[k] + o["toe"], 0]]
        assert (sole.get_color(), sole.get_linewidth(), sole.get_linestyle()) == ("C2", 4, "-")
        assert trunk.get_xydata().tolist() == [[r.x[k], r.y[k]]]
        assert (trunk.get_marker(), trunk.get_color(), trunk.get_markersize()) == ("s", "C3", 12)
        assert zmp.get_xydata().tolist() == [[r.foot[k] + r.zmp[k], 0]]
        assert (zmp.get_marker(), zmp.get_color(), zmp.get_markersize()) == ("o", "C1", 6)
        assert title.get_text() == f"articulated_biped  t = {r.t[k]:.2f} s"
    assert len(set(r.foot[list(got["frames"])[::7]])) == 2  # frames drawn on either side of a landing


def test_an_animation_at_a_rate_above_the_samples_draws_every_sample(short_walk, monkeypatch, tmp_path):
    """fps above 1 / dt: every sample is a frame (not none); a leg draws its one polyline, and its
    ZMP dot is delta (it records no other). By default 25 frames a second."""
    r = short_walk
    default = _animated(monkeypatch, tmp_path, r, runtime.load("articulated"))
    assert default["writer"].fps == 25 and list(default["frames"]) == list(range(0, len(r.t), 40))
    got = _animated(monkeypatch, tmp_path, r, runtime.load("articulated"), fps=5000)
    assert list(got["frames"]) == list(range(len(r.t)))
    k = len(r.t) // 2
    leg, sole, trunk, zmp, title = got["func"](k)
    assert zmp.get_xydata().tolist() == [[r.foot[k] + r.delta[k], 0]]
    assert title.get_text() == f"articulated  t = {r.t[k]:.2f} s"
