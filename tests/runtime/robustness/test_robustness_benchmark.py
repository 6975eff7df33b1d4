"""benchmarks/robustness_grid.py: zmpkit's law and the LIPM baseline (through the controller_step hook)
on the same cases, each table the one runtime.robustness gives."""
import importlib.util

import numpy as np
import pytest

from support.paths import ROOT
from zmpkit import runtime

pytest.importorskip("mujoco")

_spec = importlib.util.spec_from_file_location("zmpkit_robustness_grid", ROOT / "benchmarks" / "robustness_grid.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


def test_both_controllers_run_the_same_cases_and_the_baseline_is_the_hooks_walk(capsys, tmp_path):
    bench.main(["--axes", "cone", "--random", "0", "--steps", "2", "--workers", "1", "--baseline",
                "--csv", str(tmp_path / "grid")])
    out = capsys.readouterr().out
    assert "zmpkit mass-aware: " in out and "LIPM preview + DCM: " in out and out.count("of 2 cases walked 2") == 2
    from lipm_baseline import LipmController
    table = runtime.robustness("articulated_biped", axes=["cone"], n_random=0, steps=2, workers=1,
                               controller_step=LipmController)
    written = (tmp_path / "grid_lipm.csv").read_text().splitlines()
    assert [line.split(",")[0] for line in written[1:]] == list(table["case"])
    events = [line.split(",")[written[0].split(",").index("event")] for line in written[1:]]
    assert events == list(np.asarray(table["event"]))
