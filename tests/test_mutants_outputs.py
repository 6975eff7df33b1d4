"""What the figures plot and what the sweep's sampling draws, checked against the record and the
request (the other tests check that a figure is written, not what is on it), and the one-line
error of an exception that has no message."""
import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import cli, plots, sweeps, walk  # noqa: E402


@pytest.fixture(scope="module")
def short_walk():
    return walk.simulate("articulated", steps=3)


def lines(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def test_figure9_plots_the_record_against_its_references(short_walk):
    import matplotlib.pyplot as plt
    r, o = short_walk, short_walk.options
    fig = plots.figure9(r)
    top, middle, bottom = fig.axes
    np.testing.assert_array_equal(lines(top)["x"].get_xydata(), np.column_stack([r.t, r.x]))
    np.testing.assert_allclose(lines(top)["x_ref"].get_xydata(), np.column_stack([r.t, r.x[0] + o["v_ref"] * r.t]))
    np.testing.assert_allclose(lines(middle)["y"].get_xydata(), np.column_stack([r.t, r.y * 1e3]))
    assert lines(middle)["y_ref"].get_ydata() == pytest.approx([o["y_ref"] * 1e3] * 2)
    np.testing.assert_allclose(lines(bottom)["delta"].get_xydata(), np.column_stack([r.t, r.delta * 1e3]))
    sole = next(p for p in bottom.patches if p.get_label() == "sole")
    ys = sole.get_path().vertices[:, 1] if hasattr(sole, "get_path") else sole.get_xy()[:, 1]
    lo, hi = sole.get_transform().transform([[0, min(ys)], [0, max(ys)]])[:, 1]
    lo, hi = bottom.transData.inverted().transform([[0, lo], [0, hi]])[:, 1]
    assert (lo, hi) == pytest.approx((o["heel"] * 1e3, o["toe"] * 1e3))
    for ax in fig.axes:  # each step instant marked on every axis, every curve in the legend
        marked = [line.get_xdata()[0] for line in ax.get_lines() if line.get_label().startswith("_")]
        assert marked == pytest.approx(list(r.step_times))
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert legend and all(not t.startswith("_") for t in legend)
    plt.close(fig)


def test_integer_samples_are_drawn_from_low_to_below_high():
    _, runs = sweeps.plan("articulated", samples={"steps": ("integers", 2, 4)}, n_samples=200)
    assert {run["steps"] for run in runs} == {2, 3}


@pytest.mark.parametrize("samples,match", [
    ([("v_ref", "uniform", 0.1, 0.2)], "samples must be a dict of option -> \\(kind, \\*args\\), got list"),
    ({"v_ref": ()}, "v_ref"),
    ({"speed": ("uniform", 0.1, 0.2)}, "unknown sample option 'speed' for articulated; sweepable: "),
])
def test_bad_samples_are_one_line_naming_them(samples, match):
    with pytest.raises(ValueError, match=match) as info:
        runtime.sweep("articulated", samples=samples, n_samples=2)
    message = str(info.value)
    if "sweepable: " in message:  # the options it lists are the sweepable ones, comma separated
        listed = message.split("sweepable: ", 1)[1].split(", ")
        assert {"v_ref", "step_length", "params.m"} <= set(listed)


def test_the_sweep_command_is_seeded_by_default(tmp_path, capsys):
    tables = []
    for i in range(2):
        out = tmp_path / f"{i}.csv"
        assert cli.main(["sweep", "--sample", "v_ref=uniform:0.1:0.3", "--n-samples", "2", "--set", "steps=1",
                         "--workers", "1", "--csv", str(out)]) == 0
        tables.append(out.read_text())
    assert tables[0] == tables[1]


def test_an_error_without_a_message_is_named_by_its_type(monkeypatch, capsys):
    def fail(*args, **kwargs):
        raise RuntimeError()

    monkeypatch.setattr(walk, "simulate", fail)
    monkeypatch.setattr(runtime, "simulate", fail)
    assert cli.main(["simulate", "--steps", "1"]) == 2
    assert capsys.readouterr().err.startswith("zmpkit: error: RuntimeError")
