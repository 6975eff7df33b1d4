"""What tests/test_sweep.py leaves open: the command sweeps the model it is given and reports a
wall time it measured, a bad --sample is named as such, a bad Dask chunk is refused, and the
biped summary's figures are those of its record."""
import math
import re
from pathlib import Path
import time

import numpy as np
import pytest

from zmpkit.runtime import cli, sweeps, walk


def test_the_command_sweeps_the_named_model_and_reports_its_own_wall_time(capsys):
    start = time.perf_counter()
    assert cli.main(["sweep", "prismatic", "--grid", "v_ref=0.1,0.2", "--set", "steps=2", "--workers", "1"]) == 0
    elapsed = time.perf_counter() - start
    out = capsys.readouterr().out
    found = re.search(r"2 runs of prismatic in ([0-9.]+) s", out)
    assert found, out
    assert 0 <= float(found.group(1)) <= elapsed + 0.005  # printed to 0.01 s


def test_a_bad_sample_spec_names_the_sample_flag():
    with pytest.raises(ValueError, match=r"^--sample 'v_ref': expected OPTION=SPEC$"):
        sweeps.parse_sample("v_ref")


@pytest.mark.parametrize("chunk", [0, -1, 1.5, True])
def test_a_chunk_that_is_not_a_whole_number_from_1_is_refused(chunk):
    class Client:  # the refusal comes before the cluster is asked anything
        def map(self, *args, **kwargs):
            raise AssertionError("chunk not checked")

    with pytest.raises(ValueError, match=r"chunk must be a whole number >= 1"):
        sweeps._on_dask(Client(), "articulated", [{}], chunk, None)


def test_the_biped_summary_is_computed_from_its_record():
    r = walk.simulate("articulated_biped", steps=2)
    s = r.summary
    assert s["controller"] == r.options["controller"]
    assert s["friction_used"] == pytest.approx(np.max(np.abs(r.f_x) / r.f_y), rel=1e-12)


def test_the_command_table_is_the_named_models_sweep(tmp_path):
    out = tmp_path / "map.csv"
    assert cli.main(["sweep", "prismatic", "--grid", "v_ref=0.1,0.2", "--set", "steps=2", "--workers", "1",
                     "--csv", str(out)]) == 0
    table = sweeps.sweep("prismatic", grid={"v_ref": [0.1, 0.2]}, steps=2, workers=1, progress=False)
    rows = out.read_text().splitlines()
    assert [float(v) for v in (line.split(",")[list(table).index("t_end")] for line in rows[1:])] == \
        pytest.approx(list(table["t_end"]), rel=1e-12)


def test_an_out_of_range_option_names_its_range():
    with pytest.raises(ValueError, match=r"^option 'v_ref' = -1 is out of range \(expected > 0 and <= 10\)$"):
        walk.simulate("articulated", v_ref=-1.0)


def test_the_walk_summary_reports_the_record_extremes():
    r = walk.simulate("articulated", steps=3)
    assert (r.summary["delta_min"], r.summary["delta_max"]) == (r.delta.min(), r.delta.max())


@pytest.mark.parametrize("options,says", [
    (dict(steps=10000, v_ref=0.05), r"^option 'steps' = 10000 needs 2e\+04 s of walking at step_length 0.1 m and "
                                    r"v_ref 0.05 m/s, more than the 600 s a walk may take"),
    (dict(y_ref=0.28, y0=0.25), r"^option 'y_ref' = 0.28 m: the leg cannot hold the trunk that high above the ankle"),
])
def test_what_the_leg_cannot_do_is_refused_in_process_naming_the_option(options, says):
    with pytest.raises(ValueError, match=says):
        walk.simulate("articulated", **options)


def test_the_optional_modules_are_attributes_in_process():
    from zmpkit import runtime
    assert runtime.mujoco.__name__ == "zmpkit.runtime.mujoco" and runtime.sweeps is sweeps


def test_a_bad_run_of_a_sweep_is_named_by_its_index_and_values():
    with pytest.raises(ValueError) as info:
        sweeps.sweep("articulated", grid={"v_ref": [0.1, -1.0], "steps": [2]})
    assert str(info.value) == "run 1 (v_ref=-1.0, steps=2): option 'v_ref' = -1 is out of range (expected > 0 and <= 10)"


@pytest.mark.parametrize("spec,says", [
    (("gauss", 0.1, 0.2), "expected (kind, *args) with kind one of uniform, loguniform, normal, integers, choice, "
                          "got ('gauss', 0.1, 0.2)"),
    (("choice", "ab"), "choice takes a non-empty list of values, got ('ab',)"),  # a string is not a list
    (("uniform", True, 2.0), "uniform takes LO, HI with LO < HI, got (True, 2.0)"),  # a bool is not a number
    (("uniform", "0.1", 0.2), "uniform takes LO, HI with LO < HI, got ('0.1', 0.2)"),
    (("uniform", float("nan"), 0.2), "uniform takes LO, HI with LO < HI, got (nan, 0.2)"),
])
def test_a_bad_sample_spec_is_refused_in_one_line_naming_it(spec, says):
    with pytest.raises(ValueError) as info:
        sweeps.sweep("articulated", samples={"v_ref": spec}, n_samples=2)
    assert str(info.value) == f"sample option 'v_ref': {says}"


def test_each_kind_draws_from_its_range_and_the_bounds_are_checked_as_documented():
    """loguniform: exp of a uniform draw between the logs of its bounds (any 0 < LO < HI); uniform:
    any LO < HI, negative ones too; LO = HI is refused."""
    def draw(spec, seed=7):
        return np.asarray(sweeps._draw(np.random.default_rng(seed), "k", spec, 5))
    expected = np.exp(np.random.default_rng(7).uniform(np.log(0.5), np.log(2.0), 5))
    np.testing.assert_allclose(draw(("loguniform", 0.5, 2.0)), expected, rtol=1e-15)
    np.testing.assert_allclose(draw(("uniform", -1.0, -0.5)), np.random.default_rng(7).uniform(-1.0, -0.5, 5), rtol=0)
    with pytest.raises(ValueError, match=r"^sample option 'k': uniform takes LO, HI with LO < HI, got \(0.2, 0.2\)$"):
        draw(("uniform", 0.2, 0.2))


def test_a_grid_spec_of_one_value_or_an_infinite_bound_and_its_one_line():
    assert sweeps.parse_grid("v_ref=0.2:0.3:1") == ("v_ref", [0.2])  # N = 1: LO alone
    assert sweeps.parse_grid("v_ref=0.2:0.3:2") == ("v_ref", [0.2, 0.3])
    for text in ("v_ref=0.1:inf:3", "v_ref=nan:0.2:3"):
        with pytest.raises(ValueError) as info:
            sweeps.parse_grid(text)
        assert str(info.value) == (f"--grid {text!r}: expected OPTION=LO:HI:N (N >= 1 values from LO to HI) "
                                   "or OPTION=A,B,C")
    with pytest.raises(ValueError, match=r"^--grid 'v_ref': expected OPTION=SPEC$"):
        sweeps.parse_grid("v_ref")


@pytest.mark.parametrize("argv,says", [
    (["--set", "steps"], "--set 'steps': expected OPTION=SPEC"),
    (["--csv", "/nonexistent/x.csv"], "--csv /nonexistent/x.csv: the directory /nonexistent does not exist"),
    (["--grid", "step_length=0.1,0.12", "--plot", "/nonexistent/x.png"],
     "--plot /nonexistent/x.png: the directory /nonexistent does not exist"),
])
def test_the_commands_bad_flags_are_named_before_any_run(argv, says, capsys, monkeypatch):
    monkeypatch.setattr(sweeps, "sweep", lambda *a, **k: pytest.fail("swept before the flags were checked"))
    assert cli.main(["sweep", "prismatic", "--grid", "v_ref=0.1,0.2", *argv]) == 2
    assert capsys.readouterr().err.strip() == f"zmpkit: error: {says}"


def test_the_command_hands_sweep_its_options_and_prints_what_ended_how(capsys, monkeypatch):
    """Every option of zmpkit sweep reaches runtime.sweep; the line it prints counts each event and
    the rollouts a second of the wall time it measured."""
    calls = []

    def fake_sweep(name, **options):
        calls.append((name, options))
        time.sleep(0.2)
        return {"event": np.array(["none", "fall", "none"]), "v_ref": [0.1, 0.2, 0.3]}

    monkeypatch.setattr(sweeps, "sweep", fake_sweep)
    assert cli.main(["sweep", "prismatic", "--grid", "v_ref=0.1:0.3:3", "--sample", "k_vx=uniform:0.1:0.2",
                     "--n-samples", "3", "--seed", "4", "--workers", "1", "--set", "steps=2"]) == 0
    assert calls == [("prismatic", {"grid": {"v_ref": [0.1, 0.2, 0.3]}, "samples": {"k_vx": ("uniform", 0.1, 0.2)},
                                    "n_samples": 3, "seed": 4, "workers": 1, "client": None, "steps": 2})]
    found = re.fullmatch(r"3 runs of prismatic in ([0-9.]+) s \(([0-9]+) rollouts/s\); ended: fall 1, none 2\n"
                         r"event  v_ref\n none    0.1\n fall    0.2\n none    0.3\n\(3 runs\)\n",  # no --csv: the table
                         capsys.readouterr().out)
    assert found
    wall, rate = float(found.group(1)), int(found.group(2))
    assert wall >= 0.2 and abs(rate - 3 / wall) <= 0.1 * 3 / wall + 1


def test_the_command_connects_to_the_dask_scheduler_it_is_given_and_closes_it(capsys, monkeypatch):
    import sys
    import types

    made = []

    class Client:
        def __init__(self, address):
            made.append(address)
            self.closed = False

        def close(self):
            self.closed = True

    monkeypatch.setitem(sys.modules, "distributed", types.SimpleNamespace(Client=Client))
    monkeypatch.setattr(sweeps, "sweep", lambda name, **o: made.append(o["client"]) or {"event": np.array(["none"])})
    assert cli.main(["sweep", "prismatic", "--grid", "v_ref=0.1", "--dask", "tcp://scheduler:8786"]) == 0
    address, client = made
    assert address == "tcp://scheduler:8786" and isinstance(client, Client) and client.closed


class _Cluster:
    """A stand-in dask client: records the chunks it is handed, and gives each back as its rows."""

    def __init__(self, nthreads):
        self._nthreads, self.chunks = nthreads, []

    def nthreads(self):
        return self._nthreads

    def map(self, fn, names, chunks, pure):
        assert fn is sweeps.run_chunk and pure is False
        self.chunks = [list(c) for c in chunks]
        self.futures = [type("Future", (), {"key": i})() for i in range(len(chunks))]
        return self.futures

    def gather(self, futures):
        return [self.chunks[f.key] for f in futures]

    def cancel(self, futures):
        self.cancelled = futures


@pytest.mark.parametrize("nthreads,runs,chunk,sizes", [
    ({"a": 2, "b": 1}, 25, None, [3] * 8 + [1]),  # about 4 tasks a thread: ceil(25 / 12) runs each
    ({}, 8, None, [2] * 4),                       # no thread reported: counted as 1
    ({"a": 64}, 5, None, [1] * 5),                # never fewer than 1 run a task
    ({"a": 2}, 5, 1, [1] * 5),                    # a chunk given: 1 is a whole number >= 1
])
def test_a_dask_sweep_is_cut_into_chunks_of_about_four_a_thread(nthreads, runs, chunk, sizes, monkeypatch):
    import sys
    import types
    monkeypatch.setitem(sys.modules, "distributed", types.SimpleNamespace(as_completed=None))
    cluster = _Cluster(nthreads)
    rows = sweeps._on_dask(cluster, "articulated", list(range(runs)), chunk, None)
    assert [len(c) for c in cluster.chunks] == sizes and rows == list(range(runs))


def test_a_dask_sweep_cancels_its_tasks_when_a_run_fails(monkeypatch):
    """Ended by an error (or Ctrl-C), the sweep takes its tasks off the cluster, which would run on."""
    import sys
    import types
    monkeypatch.setitem(sys.modules, "distributed", types.SimpleNamespace(as_completed=None))
    cluster = _Cluster({"a": 1})

    def failing(futures):
        raise RuntimeError("a worker died")
    cluster.gather = failing
    with pytest.raises(RuntimeError, match="a worker died"):
        sweeps._on_dask(cluster, "articulated", list(range(6)), 2, None)
    assert cluster.cancelled is cluster.futures and len(cluster.futures) == 3


def test_an_assignment_splits_at_its_first_equals_and_needs_both_sides():
    assert sweeps.parse_assignment(" law = a=b ", "--set") == ("law", "a=b")
    for text in ("=0.1", "v_ref=", "v_ref", " = "):
        with pytest.raises(ValueError) as info:
            sweeps.parse_assignment(text, "--set")
        assert str(info.value) == f"--set {text!r}: expected OPTION=SPEC"


def test_runtime_sweep_sweeps_the_articulated_leg_by_default(monkeypatch):
    from zmpkit import runtime
    monkeypatch.setattr(sweeps, "sweep", lambda name, **options: (name, options))
    assert runtime.sweep(grid={"v_ref": [0.1]}) == ("articulated", {"grid": {"v_ref": [0.1]}})


def test_the_version_of_a_checkout_never_installed_says_so(monkeypatch):
    from importlib import metadata

    from zmpkit import runtime

    def missing(name):
        raise metadata.PackageNotFoundError(name)
    monkeypatch.setattr(metadata, "version", missing)
    assert cli._version() == f"zmpkit (not installed) (generated code {runtime.digest()})"


def test_a_walk_that_ended_on_a_nan_is_summarized_over_its_finite_samples():
    from types import SimpleNamespace
    nan = float("nan")
    result = SimpleNamespace(
        columns={"zmp": None}, zmp=np.array([0.01, 0.02, nan]), delta=np.array([0.0, 0.025, 0.0]),
        summary={"mean_speed": 0.1, "v_ref": 0.15, "rms_height_error": 1e-3, "time_saturated": 0.0},
        options={"heel": -0.03, "toe": 0.05}, event=("not_finite", 0.2), t=np.array([0.0, 0.1, 0.2]), steps=1)
    row = sweeps.summarize(result, model=None)
    assert row["event"] == "not_finite" and row["zmp_error_max"] == pytest.approx(0.01, abs=1e-15)
    assert row["zmp_margin_min"] == pytest.approx(0.03, abs=1e-15)  # toe - 0.02
    # a walk whose every sample is NaN (it diverged at its first step) has no ZMP error or margin: NaN
    result.zmp, result.delta = np.array([nan, nan]), np.array([0.0, nan])
    row = sweeps.summarize(result, model=None)
    assert math.isnan(row["zmp_error_max"]) and math.isnan(row["zmp_margin_min"]) and row["steps"] == 1


def test_the_default_workers_are_the_cores_this_process_may_use(monkeypatch):
    import os
    monkeypatch.setattr(os, "cpu_count", lambda: 8)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 2, 5}, raising=False)
    assert sweeps._workers(None) == 3  # the affinity mask (a container's share), not the machine's 8
    monkeypatch.delattr(os, "sched_getaffinity")
    assert sweeps._workers(None) == 8  # where there is no affinity (macOS, Windows): every core
    monkeypatch.setattr(os, "cpu_count", lambda: None)
    assert sweeps._workers(None) == 1  # and 1 where even that is unknown


def test_a_run_is_summarized_with_its_own_parameters():
    """A leg's ZMP is that of its torques (eq 22) through the model of the run's parameters: read
    with the declared l instead of l = 0.15 it would be 4 mm off delta."""
    from zmpkit import runtime
    row = sweeps.run("articulated", {"steps": 2, "params": {"l": 0.15}})
    r = walk.simulate("articulated", steps=2, params={"l": 0.15})
    assert row == sweeps.summarize(r, runtime.load("articulated", l=0.15)) and row["zmp_error_max"] < 1e-12


def test_runs_are_run_on_this_thread_for_one_worker_and_on_at_most_workers_threads(monkeypatch):
    import threading
    seen = []

    def run(name, options):
        seen.append(threading.get_ident())
        time.sleep(0.01)
        return options

    monkeypatch.setattr(sweeps, "run", run)
    runs = [{"i": i} for i in range(12)]
    assert sweeps._on_threads("articulated", runs, 1, None) == runs and set(seen) == {threading.get_ident()}
    seen.clear()
    assert sweeps._on_threads("articulated", runs, 2, None) == runs
    assert threading.get_ident() not in seen and len(set(seen)) <= 2


def test_the_progress_bar_shows_from_progress_from_runs_and_needs_tqdm_when_asked_for(monkeypatch):
    import sys
    assert sweeps._progress(None, sweeps.PROGRESS_FROM - 1) is None and sweeps._progress(False, 10 ** 6) is None
    bar = sweeps._progress(None, sweeps.PROGRESS_FROM)
    assert bar is not None and bar.total == sweeps.PROGRESS_FROM
    bar.close()
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)  # not installed
    assert sweeps._progress(None, sweeps.PROGRESS_FROM) is None
    with pytest.raises(ValueError) as info:
        sweeps._progress(True, 3)
    assert str(info.value) == "progress=True needs tqdm: pip install tqdm"


def test_a_swept_parameter_joins_the_fixed_overrides_which_must_be_a_dict():
    options = sweeps._simulate_options("articulated", {"params": {"l": 0.15}}, {"params.m": 1.6}, 0)
    assert options["params"] == {"l": 0.15, "m": 1.6}
    with pytest.raises(ValueError) as info:
        sweeps._simulate_options("articulated", {"params": 3}, {"params.m": 1.6}, 0)
    assert str(info.value) == "option 'params' must be a dict of parameter overrides, got 3"


def test_drawn_values_are_plain_python_numbers():
    draws = sweeps._draws("articulated", {"v_ref": ("uniform", 0.1, 0.2), "steps": ("integers", 2, 5)}, 3, 0,
                          {"v_ref", "steps"})
    assert {type(v) for v in draws["v_ref"]} == {float} and {type(v) for v in draws["steps"]} == {int}


def test_sweep_defaults_to_the_articulated_leg_and_seed_0_and_hands_dask_its_chunk_and_bar(monkeypatch):
    import sys
    import types
    monkeypatch.setattr(sweeps, "run", lambda name, options: {c: name for c in sweeps.COLUMNS})
    table = sweeps.sweep(samples={"v_ref": ("uniform", 0.1, 0.2)}, n_samples=3, workers=1, progress=False)
    assert list(table["event"]) == ["articulated"] * 3
    assert list(table["v_ref"]) == sweeps._draws("articulated", {"v_ref": ("uniform", 0.1, 0.2)}, 3, 0, {"v_ref"})["v_ref"]
    counted = []

    class Bar:
        def update(self, n=1):
            counted.append(n)

        def close(self):
            pass

    # the runs' bar (the plan's, which checks them first, is another)
    monkeypatch.setattr(sweeps, "_progress", lambda progress, total, desc="sweep": Bar() if desc == "sweep" else None)
    monkeypatch.setitem(sys.modules, "distributed", types.SimpleNamespace(as_completed=iter))
    cluster = _Cluster({"a": 1})
    cluster.gather = lambda futures: [[{c: 0 for c in sweeps.COLUMNS}] * len(cluster.chunks[f.key]) for f in futures]
    sweeps.sweep("articulated", grid={"v_ref": [0.1, 0.12, 0.14, 0.16, 0.18]}, client=cluster, chunk=1)
    assert [len(c) for c in cluster.chunks] == [1] * 5 and sum(counted) == 5  # (by itself: 2 a chunk)
    with pytest.raises(ValueError) as info:
        sweeps.sweep("articulated", grid={"v_ref": [0.1]}, client=cluster, workers=2)
    assert str(info.value) == "workers is for threads on this machine; with client, the cluster's workers run the sweep"


def test_write_csv_opens_its_file_with_newline_empty_as_the_csv_module_requires(tmp_path, monkeypatch):
    """csv.writer ends rows with \\r\\n itself: a file opened without newline="" turns them into
    \\r\\r\\n on Windows, which a byte check on Linux cannot see; so the open is checked."""
    opened = []

    def spy(path, mode="r", **kwargs):
        opened.append((mode, kwargs))
        return open(path, mode, **kwargs)
    monkeypatch.setattr(sweeps, "open", spy, raising=False)
    sweeps.write_csv({"a": [1, 2], "b": [0.5, 1.5]}, tmp_path / "t.csv")
    assert opened == [("w", {"newline": ""})]
    assert (tmp_path / "t.csv").read_bytes() == b"a,b\r\n1,0.5\r\n2,1.5\r\n"


def test_the_command_maps_the_first_two_swept_options_with_their_default_gait_colour_and_title(tmp_path, monkeypatch):
    """--plot: the table, the first two swept options (of three), --color, the default gait of those
    two under the --set options (the controller's m_link follows the plant's), the title
    "MODEL: N gaits", the model (the axes' units), written to the --plot path (through a temporary file beside it)."""
    from zmpkit.runtime import sweep_plot

    table = {"v_ref": np.array([0.1, 0.2]), "event": np.array(["none", "fell"])}
    monkeypatch.setattr(sweeps, "sweep", lambda name, **options: table)
    calls = []
    monkeypatch.setattr(sweep_plot, "feasibility_map", lambda t, x, y, **kw: calls.append((t, x, y, kw)))
    out = tmp_path / "map.png"
    assert cli.main(["sweep", "articulated_biped", "--grid", "v_ref=0.1,0.2", "--grid", "controller_params.m_link=0.1",
                     "--grid", "k_px=0.3", "--set", "params.m_link=0.2", "--color", "zmp_margin_min",
                     "--plot", str(out)]) == 0
    ((t, x, y, kw),) = calls
    assert t is table and (x, y) == ("v_ref", "controller_params.m_link")
    assert kw.pop("default") == [0.15, 0.2] == sweeps.default_gait("articulated_biped", ["v_ref", "controller_params.m_link"],
                                                                   **{"params.m_link": 0.2})
    path = Path(kw.pop("path"))
    assert kw == {"color": "zmp_margin_min", "title": "articulated_biped: 2 gaits", "name": "articulated_biped"}
    assert path.parent == tmp_path and path.name.startswith(".map.png.") and path.suffix == ".png"


@pytest.mark.parametrize("options,says", [
    (dict(samples={}, n_samples=5), "n_samples is given but samples is empty"),
    (dict(n_samples=0), "samples need n_samples, a whole number >= 1, got 0"),
    (dict(n_samples=1, seed=-1), "option 'seed' must be a whole number >= 0, got -1"),
    (dict(n_samples=1, seed="7"), "option 'seed' must be a whole number >= 0, got '7'"),
    (dict(n_samples=1, seed=True), "option 'seed' must be a whole number >= 0, got True"),
])
def test_a_bad_sample_count_or_seed_is_one_line_naming_it(options, says):
    options = {"samples": {"v_ref": ("uniform", 0.1, 0.2)}, **options}
    with pytest.raises(ValueError) as info:
        sweeps._draws("articulated", options.pop("samples"), options.pop("n_samples"), options.pop("seed", 0),
                      {"v_ref"})
    assert str(info.value) == says


def test_one_sample_is_enough():
    assert len(sweeps._draws("articulated", {"v_ref": ("uniform", 0.1, 0.2)}, 1, 0, {"v_ref"})["v_ref"]) == 1


def test_a_sweep_plan_refuses_what_it_cannot_run_in_one_line_naming_it(monkeypatch):
    known = ", ".join(sorted(sweeps.sweepable("articulated")))
    cases = [
        (dict(), "sweep needs a grid (option -> values) or samples (option -> distribution)"),
        (dict(grid=[0.1]), "grid must be a dict of option -> values, got list"),
        (dict(grid={"bogus": [1]}), f"unknown grid option 'bogus' for articulated; sweepable: {known}"),
        (dict(grid={"v_ref": [0.1]}, bogus=1), f"unknown option 'bogus' for articulated; sweepable: {known}"),
        (dict(grid={}), "the sweep has nothing to vary: its grid and samples are empty"),
    ]
    for options, says in cases:
        with pytest.raises(ValueError) as info:
            sweeps.plan("articulated", **options)
        assert str(info.value) == says
    # at most MAX_RUNS runs: the grid's points times the draws at each
    monkeypatch.setattr(sweeps, "MAX_RUNS", 6)
    assert len(sweeps.plan("articulated", grid={"v_ref": [0.1, 0.2], "k_px": [0.2, 0.3, 0.4]})[1]) == 6
    grid, samples = {"v_ref": [0.1, 0.2]}, {"k_px": ("uniform", 0.2, 0.4)}
    assert len(sweeps.plan("articulated", grid=grid, samples=samples, n_samples=3)[1]) == 6
    with pytest.raises(ValueError) as info:
        sweeps.plan("articulated", grid=grid, samples=samples, n_samples=4)
    assert str(info.value) == "the sweep has 8 runs, more than 6: split it"
    # the draws' seed is 0 unless given
    assert sweeps.plan("articulated", samples=samples, n_samples=3) == \
        sweeps.plan("articulated", samples=samples, n_samples=3, seed=0)
    assert sweeps.plan("articulated", samples=samples, n_samples=3) != \
        sweeps.plan("articulated", samples=samples, n_samples=3, seed=1)


def test_runtime_simulate_walks_the_articulated_leg_by_default():
    from zmpkit import runtime
    assert runtime.simulate(steps=1).name == "articulated"


def test_a_form_that_differs_is_shown_cut_at_200_characters():
    from zmpkit.derive.codegen.compact import _short
    assert _short("x" * 200) == "x" * 200 and _short("y") == "y"
    assert _short("x" * 201) == "x" * 200 + " ..."
    assert _short(12345, limit=3) == "123 ..."
