"""benchmarks/robot_baseline.py, the issue 31 baseline table: its --quick smoke run on one factor walks
the options it names (checked against the same walk asked directly), and a row not known is one line."""
import importlib.util
import re

import pytest

from support.paths import ROOT

pytest.importorskip("mujoco")

_spec = importlib.util.spec_from_file_location("zmpkit_robot_baseline", ROOT / "benchmarks" / "robot_baseline.py")
baseline = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(baseline)


@pytest.mark.slow
def test_the_quick_run_of_one_factor_is_that_walk_on_the_floating_plant(capsys):
    """--quick (4 steps) on MuJoCo's default contact: the row's steps and event are those of the walk
    asked with every option spelled out (the floating plant, native, pyramidal, margin 1 mm)."""
    from zmpkit.runtime import mujoco as zm
    baseline.main(["--quick", "--model", "articulated_biped", "--factor", "MuJoCo's default contact"])
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith("MuJoCo's default contact")]
    assert len(rows) == 1, out
    r = zm.simulate("articulated_biped", controller="mass_aware", steps=4, margin=1e-3, base="floating",
                    contact="default", cone="pyramidal", native=True)
    assert r.options["base"] == "floating" and r.options["native"]
    ending = "none" if r.event is None else f"{r.event[0]} at {r.event[1]:.4f} s"
    assert re.search(rf"\s{r.steps}/4\s+{re.escape(ending)}\s", rows[0]), (rows[0], ending)
    assert f"{r.summary['cop_error_rms'] * 1e3:7.4f}" in rows[0]


def test_a_factor_not_known_is_refused_in_one_line(capsys):
    with pytest.raises(SystemExit) as stop:
        baseline.main(["--quick", "--factor", "timestep 1 ms"])
    err = capsys.readouterr().err
    last = err.strip().splitlines()[-1]  # after argparse's usage, the one error line
    assert stop.value.code == 2 and ": error: --factor: no row 'timestep 1 ms'; the rows: 'reference" in last, err
    assert all(repr(label) in last for label, _, _ in baseline.FACTORS), last
