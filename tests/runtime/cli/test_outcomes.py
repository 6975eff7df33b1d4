"""Outcomes in words (issue 33): a run that did what was asked says so, one that ended early names
its event (the manifest's name and words), its step and its time; the same sentence in the CLI's
table for both engines and in the walk figures' titles. And the CLI's other words: `zmpkit sweep`
without --csv prints its table, `zmpkit derive --latex` dots derivatives and writes one result with
--only."""
import re

import numpy as np
import pytest

from zmpkit import runtime
from zmpkit.runtime import cli, walk


def run(capsys, *argv):
    assert cli.main(list(argv)) == 0
    return capsys.readouterr().out


def test_a_walk_that_walked_its_steps_says_so():
    r = walk.simulate("articulated", steps=3)
    assert r.event is None and walk.outcome(r) == "walked the 3 steps asked"
    assert walk.outcome(walk.simulate("articulated", steps=1)) == "walked the 1 step asked"


def test_a_point_mass_that_ran_its_duration_says_so():
    r = walk.simulate("point_mass", duration=2.5)
    assert r.event is None and walk.outcome(r) == "ran the 2.5 s asked"


def test_a_walk_that_stopped_names_its_event_its_step_and_its_time():
    """The massless law on the biped tips within a few steps: the step under way is one past the
    landings so far; the event's words are the manifest's."""
    r = walk.simulate("articulated_biped", controller="massless", steps=5)
    assert r.event is not None and r.event[0] == "tip"
    docs = {e["name"]: e["doc"] for e in runtime.manifest()["events"]}
    assert walk.outcome(r) == (f"stopped in step {r.steps + 1} of 5 at t = {r.event[1]:.3f} s: tip ({docs['tip']})")
    assert walk.outcome(r, explain=False) == f"stopped in step {r.steps + 1} of 5 at t = {r.event[1]:.3f} s: tip"


@pytest.mark.parametrize("event", [e["name"] for e in runtime.manifest()["events"]][1:])
def test_every_event_of_the_manifest_is_told_in_its_own_words(event):
    doc = next(e["doc"] for e in runtime.manifest()["events"] if e["name"] == event)
    stepped = np.array([False, True, False, True, False])  # two landings: the third step was under way
    r = walk.Rollout("articulated", {"t": np.arange(5.0), "stepped": stepped}, (event, 4.0), {"steps": 6})
    assert walk.outcome(r) == f"stopped in step 3 of 6 at t = 4.000 s: {event} ({doc})"


def test_the_cli_table_says_the_outcome_in_words_not_event_none(capsys):
    out = run(capsys, "simulate", "articulated", "--steps", "2")
    assert re.search(r"\noutcome +walked the 2 steps asked\n", out)
    assert "event" not in out and "steps walked" not in out
    out = run(capsys, "simulate", "point_mass", "--duration", "3")
    assert re.match(r"outcome +ran the 3 s asked\n", out)
    out = run(capsys, "simulate", "articulated_biped", "--controller", "massless", "--steps", "5")
    assert re.search(r"\noutcome +stopped in step \d of 5 at t = [\d.]+ s: tip \(the plant's actual ZMP", out)


def test_the_massless_leg_in_mujoco_walked_its_one_single_support_phase(capsys):
    pytest.importorskip("mujoco")
    out = run(capsys, "simulate", "articulated", "--engine", "mujoco", "--contact", "stiff")  # model-exact there
    assert re.search(r"\noutcome +walked 1 single-support phase, as asked\n", out)
    assert "steps walked" not in out and "none" not in out


def test_the_walk_figures_title_tells_the_outcome():
    from zmpkit.runtime import plots
    r = walk.simulate("articulated_biped", controller="massless", steps=5)
    fig = plots.zmp_figure(r)
    title = fig.get_suptitle()
    assert title.startswith("articulated_biped, Section") and "massless controller\n" in title
    assert title.endswith(f": {walk.outcome(r, explain=False)}") and "stopped in step 2 of 5" in title
    assert "1 steps" not in fig.get_suptitle()
    r = walk.simulate("articulated", steps=2)
    fig = plots.figure9(r)
    assert fig.get_suptitle().startswith("articulated, Section 4.1: ZMP manipulation walk")
    assert fig.get_suptitle().endswith(": walked the 2 steps asked")
    plots.pyplot().close("all")


def test_sweep_without_csv_prints_its_first_and_last_rows_and_the_count(capsys):
    out = run(capsys, "sweep", "articulated", "--sample", "v_ref=uniform:0.1:0.2", "--n-samples", "13",
              "--set", "steps=2", "--workers", "1")
    lines = out.splitlines()
    assert lines[0].startswith("13 runs of articulated in ")
    header = lines[1].split()
    assert header[:2] == ["v_ref", "event"] and "steps" in header
    assert len(lines) == 2 + 5 + 1 + 5 + 1
    assert lines[7] == "... 3 more runs ..." and lines[-1] == "(13 runs)"
    assert all(len(row.split()) == len(header) for row in lines[2:7] + lines[8:13])


def test_text_table_shows_a_short_table_whole_and_aligned():
    from zmpkit.runtime import sweeps
    text = sweeps.text_table({"v_ref": [0.1, 0.25], "event": ["none", "fell"], "steps": [20, 3]})
    assert text.splitlines() == ["v_ref  event  steps", "  0.1   none     20", " 0.25   fell      3", "(2 runs)"]


def test_derive_latex_writes_derivatives_as_dotted_symbols():
    from zmpkit.derive import report
    text = report.render("articulated", latex=True)
    assert "\\dot{\\theta}_{1}" in text and "\\ddot{\\theta}_{2}" in text
    assert not re.search(r"d+theta", text)
    assert "\\ddot{x}" in report.render("point_mass", latex=True)
    assert report.dotted_name("ddtheta1_est", {"theta1"}) == "thetaddot1_est"
    assert report.dotted_name("xd", {"x"}) == "xdot" and report.dotted_name("delta", {"x"}) is None


def test_derive_only_writes_one_result_and_a_wrong_name_lists_them(capsys):
    out = run(capsys, "derive", "articulated", "--only", "zmp_of_the_torques")
    assert out.startswith("[eq 21-22] ZMP of the torques:\n") and out.count("\n[") == 0
    out = run(capsys, "derive", "articulated", "--only", "zmp")
    assert re.findall(r"^\[[^\]]*\] (.*):$", out, re.M) == ["ZMP of the motion", "ZMP of the torques",
                                                           "ZMP constraint a(q, delta) . tau = 0"]
    assert cli.main(["derive", "articulated", "--only", "bogus"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--only 'bogus'" in err and "feedback_law_delta, feedback_law_u" in err
