"""Gait maps: a sweep's rows are serial simulate's, whatever the workers and through Dask; the
seeded samples; the ZMP figures; every bad input; the command and its outputs."""
import csv
import math
import re
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import cli, sweep_command, sweep_output, sweep_plan, sweep_run, sweeps, walk  # noqa: E402

# short walks keep the suite fast; step_length 0.16 at v_ref 0.1 ends singular (a failing gait)
GRID = {"v_ref": [0.1, 0.25], "step_length": [0.08, 0.16]}
FIXED = {"steps": 3}


def serial_row(name, options):
    """The row from one simulate call, the ZMP of the applied torques computed here."""
    r = runtime.simulate(name, **options)
    leg = runtime.load(name, **options.get("params", {}))
    zmp = r.zmp if "zmp" in r.columns else leg.zmp(r.q, r.dq, r.tau)  # a biped records its plant's actual ZMP
    o, s = r.options, r.summary
    return {"event": "none" if r.event is None else r.event[0], "t_end": r.t[-1], "steps": r.steps,
            "speed_error": s["mean_speed"] - o["v_ref"], "rms_height_error": s["rms_height_error"],
            "zmp_error_max": np.max(np.abs(zmp - r.delta)),
            "zmp_margin_min": np.min(np.minimum(zmp - o["heel"], o["toe"] - zmp)),
            "time_saturated": s["time_saturated"]}


def rows(table):
    keys = list(table)
    return [dict(zip(keys, values)) for values in zip(*[np.asarray(table[k]).tolist() for k in keys])]


@pytest.fixture(scope="module")
def expected():
    out = []
    for v_ref in GRID["v_ref"]:
        for step_length in GRID["step_length"]:
            row = {"v_ref": v_ref, "step_length": step_length}
            row.update(serial_row("articulated", dict(FIXED, v_ref=v_ref, step_length=step_length)))
            out.append(row)
    return out


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_rows_equal_serial_simulate_for_any_workers(expected, workers):
    table = runtime.sweep("articulated", grid=GRID, workers=workers, **FIXED)
    assert list(table) == ["v_ref", "step_length", *sweeps.COLUMNS]
    assert rows(table) == expected  # exactly: the same compiled rollouts, in run order
    assert {r["event"] for r in expected} == {"none", "singular"}  # the grid has both outcomes


def test_rows_equal_serial_simulate_through_dask(expected):
    distributed = pytest.importorskip("distributed")
    cluster = dict(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=":0")
    with distributed.LocalCluster(**cluster) as local, distributed.Client(local) as client:
        table = runtime.sweep("articulated", grid=GRID, client=client, chunk=3, progress=True, **FIXED)
        default = runtime.sweep("articulated", grid=GRID, client=client, **FIXED)  # chunk from the threads
    assert rows(table) == expected
    assert rows(default) == expected


def test_zmp_of_the_applied_torques_is_the_commanded_delta_on_the_sole(expected):
    walked = [r for r in expected if r["event"] == "none"]
    # the controller puts the ZMP at delta (eqs 23-26): achieved ~5e-17, bound 100x that
    assert max(r["zmp_error_max"] for r in walked) < 1e-14
    # delta is saturated to the sole, so the least margin is ~0 (at an edge), never beyond it
    assert all(-1e-14 < r["zmp_margin_min"] < 1e-14 for r in walked if r["time_saturated"] > 0)


def test_a_parameter_is_an_option_like_any_other():
    table = runtime.sweep("articulated", grid={"params.m": [1.2, 1.8]}, workers=2, **FIXED)
    assert rows(table) == [dict({"params.m": m}, **serial_row("articulated", dict(FIXED, params={"m": m})))
                           for m in (1.2, 1.8)]


BIPED = {"controller": ["mass_aware", "massless"], "controller_params.m_link": [0.08, 0.16]}


def test_a_controller_parameter_is_an_option_like_any_other():
    # the plant keeps m_link 0.16; the controller's model is swept (issue 13's leg-mass error)
    table = runtime.sweep("articulated_biped", grid=BIPED, workers=2, steps=3, controller_params={"m_trunk": 0.9})
    expected = [dict({"controller": c, "controller_params.m_link": m},
                     **serial_row("articulated_biped", dict(steps=3, controller=c,
                                                            controller_params={"m_trunk": 0.9, "m_link": m})))
                for c in BIPED["controller"] for m in BIPED["controller_params.m_link"]]
    assert rows(table) == expected
    # only the mass-aware law with the plant's leg mass walks: the grid has both outcomes
    assert [r["event"] for r in expected] == ["scuff", "none", "scuff", "tip"]


def test_a_biped_row_has_its_plants_zmp_friction_included():
    r = runtime.simulate("articulated_biped", steps=3, coulomb=0.02)
    row = rows(runtime.sweep("articulated_biped", grid={"coulomb": [0.02]}, steps=3, workers=1))[0]
    # the torques put the ZMP at delta (~5e-17); the friction the plant adds moves it off by ~5 mm
    assert row["zmp_error_max"] == r.summary["zmp_error_max"] > 1e-3


def test_samples_are_seeded_bounded_and_crossed_with_the_grid():
    samples = {"k_px": ("uniform", 0.18, 0.26), "params.m": ("normal", 1.54, 0.05), "law": ("choice", ["derived"])}
    a = runtime.sweep("articulated", grid={"steps": [1, 2]}, samples=samples, n_samples=3, seed=7, workers=2)
    b = runtime.sweep("articulated", grid={"steps": [1, 2]}, samples=samples, n_samples=3, seed=7, workers=1)
    c = runtime.sweep("articulated", grid={"steps": [1, 2]}, samples=samples, n_samples=3, seed=8)
    assert rows(a) == rows(b)
    k_px = np.asarray(a["k_px"])
    assert len(k_px) == 6 and np.all((k_px >= 0.18) & (k_px < 0.26))
    assert np.array_equal(k_px[:3], k_px[3:])  # the same draws at every grid point
    assert not np.array_equal(k_px, np.asarray(c["k_px"]))
    first = rows(a)[4]
    options = {"steps": 2, "k_px": first["k_px"], "law": "derived", "params": {"m": first["params.m"]}}
    assert {k: first[k] for k in sweeps.COLUMNS} == serial_row("articulated", options)


def test_without_pandas_the_table_is_a_dict_of_numpy_columns(monkeypatch, expected):
    monkeypatch.setitem(sys.modules, "pandas", None)
    table = runtime.sweep("articulated", grid=GRID, **FIXED)
    assert isinstance(table, dict) and all(isinstance(v, np.ndarray) for v in table.values())
    assert rows(table) == expected


@pytest.mark.parametrize("kwargs,match", [
    (dict(grid={"speed": [0.1]}), "unknown grid option 'speed'"),
    (dict(grid={"params.mass": [1.0]}), "unknown grid option 'params.mass'"),
    (dict(), "needs a grid"),
    (dict(grid={}), "nothing to vary"),
    (dict(grid={"y_ref": [0.2, 0.5]}), r"run \(y_ref=0.5\): options 'x0', 'y0'"),
    (dict(grid={"v_ref": []}), "grid option 'v_ref' has no values"),
    (dict(grid={"v_ref": "0.1:0.4:16"}), "grid option 'v_ref' needs a list"),
    (dict(grid=[("v_ref", [0.1])]), "grid must be a dict"),
    (dict(grid={"v_ref": [-0.1]}), r"run 0 \(v_ref=-0.1\): option 'v_ref'"),
    (dict(grid={"heel": [0.0, 0.06]}), r"run 1 \(heel=0.06\): option 'heel'"),
    (dict(grid={"params.m": [float("nan")]}), "parameter 'm' must be finite"),
    (dict(grid={"params.m": ["heavy"]}), "grid option 'params.m': parameter 'm' must be a real number"),
    (dict(grid={"controller_params.m": [1.0]}), "unknown grid option 'controller_params.m'"),
    (dict(grid={"v_ref": [0.1]}, v_ref=0.2), "'v_ref' is both swept and fixed"),
    (dict(grid={"v_ref": [0.1]}, colour=1), "unknown option 'colour'"),
    (dict(samples={"v_ref": ("gauss", 0.1, 0.2)}, n_samples=2), "kind one of uniform"),
    (dict(samples={"v_ref": ("uniform", 0.3, 0.1)}, n_samples=2), "uniform takes LO, HI"),
    (dict(samples={"v_ref": ("uniform", 0.1)}, n_samples=2), "uniform takes LO, HI"),
    (dict(samples={"v_ref": ("loguniform", 0.0, 0.1)}, n_samples=2), "loguniform takes"),
    (dict(samples={"k_vx": ("normal", 0.1, 0.0)}, n_samples=2), "normal takes"),
    (dict(samples={"steps": ("integers", 1.5, 3)}, n_samples=2), "integers takes"),
    (dict(samples={"law": ("choice", [])}, n_samples=2), "choice takes"),
    (dict(samples={"v_ref": ("uniform", 0.1, 0.2)}), "samples need n_samples"),
    (dict(samples={"v_ref": ("uniform", 0.1, 0.2)}, grid={"v_ref": [0.1]}, n_samples=2), "both in the grid"),
    (dict(grid={"v_ref": [0.1]}, workers=0), r"^workers must be a whole number >= 1, got 0$"),
    (dict(grid={"v_ref": [0.1]}, workers=1.5), r"^workers must be a whole number >= 1, got 1.5$"),
    (dict(grid={"v_ref": [0.1]}, workers=True), r"^workers must be a whole number >= 1, got True$"),
    (dict(grid={"v_ref": [0.1]}, workers=2, client=object()), "with client, the cluster's workers"),
])
def test_bad_input_is_one_line_naming_it(kwargs, match):
    with pytest.raises(ValueError, match=match) as info:
        runtime.sweep("articulated", **kwargs)
    assert "\n" not in str(info.value)


def test_only_walking_models_sweep():
    with pytest.raises(ValueError, match="point_mass.s rollout records no delta_saturated, stepped, tau, q, dq"):
        runtime.sweep("point_mass", grid={"v_ref": [0.1]})


@pytest.mark.parametrize("text,match", [
    ("v_ref", "expected OPTION=SPEC"), ("v_ref=0.1:0.4", "expected OPTION=LO:HI:N"),
    ("v_ref=0.1:x:4", "expected OPTION=LO:HI:N"), ("v_ref=0.1:0.4:0", "expected OPTION=LO:HI:N"),
    ("v_ref=0.1:0.4:2.5", "expected OPTION=LO:HI:N"), ("v_ref=0.1:0.4:3:1", "expected OPTION=LO:HI:N"),
])
def test_bad_grid_spec(text, match):
    with pytest.raises(ValueError, match=match):
        sweeps.parse_grid(text)


def test_grid_and_sample_specs():
    assert sweeps.parse_grid("v_ref=0.1:0.4:4") == ("v_ref", pytest.approx([0.1, 0.2, 0.3, 0.4]))
    assert sweeps.parse_grid("law=derived,printed") == ("law", ["derived", "printed"])
    assert sweeps.parse_grid("steps=5,10") == ("steps", [5, 10])
    assert sweeps.parse_sample("params.m=uniform:1.2:1.8") == ("params.m", ("uniform", 1.2, 1.8))
    assert sweeps.parse_sample("law=choice:derived,printed") == ("law", ("choice", ["derived", "printed"]))


def test_command_writes_the_table_and_the_map(tmp_path, capsys, expected):
    table, png = tmp_path / "map.csv", tmp_path / "map.png"
    code = cli.main(["sweep", "--grid", "v_ref=0.1,0.25", "--grid", "step_length=0.08,0.16", "--set", "steps=3",
                     "--workers", "2", "--csv", str(table), "--plot", str(png)])
    assert code == 0
    assert "4 runs of articulated" in capsys.readouterr().out
    with open(table) as fh:
        written = list(csv.DictReader(fh))
    assert [{k: type(v)(w[k]) for k, v in row.items()} for row, w in zip(expected, written)] == expected
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.csv", "map.png"]  # no partial file left


@pytest.mark.parametrize("argv,match", [
    (["--grid", "v_ref=0.1:0.4"], "expected OPTION=LO:HI:N"),
    (["--grid", "speed=0.1,0.2"], "unknown grid option 'speed'"),
    (["--grid", "v_ref=0.1,0.2", "--plot", "map.png"], "--plot needs two swept options"),
    (["--grid", "v_ref=0.1,0.2", "--csv", "nowhere/map.csv"], "does not exist"),
])
def test_command_bad_input(argv, match, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["sweep", *argv]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_default_gait_is_the_defaults_with_the_fixed_options():
    assert sweeps.default_gait("articulated", ["v_ref", "params.m"], step_length=0.12) == [0.15, 1.54]
    assert sweeps.default_gait("articulated", ["v_ref", "params.m"], **{"params.m": 1.7}) == [0.15, 1.7]
    # a biped's controller has the plant's parameters unless told otherwise
    keys = ["controller_params.m_link", "params.m_link"]
    assert sweeps.default_gait("articulated_biped", keys) == [0.16, 0.16]
    assert sweeps.default_gait("articulated_biped", keys, controller_params={"m_link": 0.1}) == [0.1, 0.16]
    assert sweeps.default_gait("articulated_biped", keys, **{"params.m_link": 0.2}) == [0.2, 0.2]
    # friction on every coordinate alike is one number, as a sweep gives it
    assert sweeps.default_gait("articulated_biped", ["coulomb", "viscous"], viscous=[0, 0.1, 0, 0]) == [0.0, [0, 0.1, 0, 0]]


def test_progress_bar_counts_every_run(capsys):
    runtime.sweep("articulated", grid={"steps": [1, 2, 3]}, workers=2, progress=True)
    err = capsys.readouterr().err
    assert "sweep: 100%" in err and "3/3" in err and ("run/s" in err or "s/run" in err)  # counted in runs
    runtime.sweep("articulated", grid={"steps": [1, 2, 3]}, workers=2)  # short sweeps: no bar by default
    assert capsys.readouterr().err == ""


def test_default_gait_refuses_a_bad_fixed_option_naming_it_and_reads_every_override():
    """A bad fixed option is named as simulate names it (no run is involved); a per-coordinate
    option that differs between coordinates is the list, one equal on all is that number."""
    with pytest.raises(ValueError) as info:
        sweeps.default_gait("articulated", ["v_ref"], v_ref=-1)
    assert str(info.value) == "option 'v_ref' = -1 is out of range (expected > 0 and <= 10)"
    assert sweeps.default_gait("articulated_biped", ["viscous", "coulomb"], viscous=[0.1, 0.2, 0.3, 0.4],
                               coulomb=[0.2] * 4) == [[0.1, 0.2, 0.3, 0.4], 0.2]
    assert sweeps.default_gait("articulated_biped", ["params.m_link"]) == [
        runtime.load("articulated_biped").parameters["m_link"]]


def test_a_huge_grid_is_refused_by_its_count_before_any_value_is_made(capsys):
    """Issue 35 #5: 10^11 values were built (745 GiB, MemoryError) before the run limit was checked."""
    import time

    start = time.perf_counter()
    key, values = sweeps.parse_grid("v_ref=0.1:0.2:100000000000")
    assert len(values) == 10 ** 11 and values[0] == 0.1 and values[-1] == 0.2
    with pytest.raises(ValueError) as info:
        runtime.sweep("articulated", grid={key: values})
    assert str(info.value) == f"the sweep has 100000000000 runs, more than {sweeps.MAX_RUNS}: split it"
    with pytest.raises(ValueError) as info:  # the draws too: counted before drawing
        runtime.sweep("articulated", samples={"v_ref": ("uniform", 0.1, 0.2)}, n_samples=10 ** 11)
    assert str(info.value) == f"the sweep has 100000000000 runs, more than {sweeps.MAX_RUNS}: split it"
    assert cli.main(["sweep", "--grid", "v_ref=0.1:0.2:100000000000"]) == 2
    err = capsys.readouterr().err
    assert "the sweep has 100000000000 runs, more than 10000000: split it" in err and err.count("\n") == 1
    with pytest.raises(ValueError) as info:  # past what len() can count: refused as it is parsed, in the same words
        sweeps.parse_grid("v_ref=0:0:9223372036854775808")
    assert str(info.value) == f"the sweep has 9223372036854775808 runs, more than {sweeps.MAX_RUNS}: split it"
    assert time.perf_counter() - start < 2


def test_a_grid_of_an_endless_iterable_is_refused_after_max_runs_values(monkeypatch):
    import itertools

    monkeypatch.setattr(sweep_plan, "MAX_RUNS", 10)
    with pytest.raises(ValueError) as info:
        runtime.sweep("articulated", grid={"steps": itertools.count(1)})
    assert str(info.value) == "grid option 'steps' has more than 10 values, the most a sweep runs: split it"
    assert len(sweeps.plan("articulated", grid={"steps": (n for n in range(1, 11))})[1]) == 10


@pytest.mark.parametrize("lo, hi, n", [(0.1, 0.4, 16), (0.1, 0.2, 1), (-3.0, 7.5, 1001), (0.0, 1e-320, 7),
                                       (0.3, 0.3, 4), (1e300, -1e300, 5)])
def test_a_grid_range_is_numpys_linspace_value_for_value(lo, hi, n):
    assert sweeps.Linspace(lo, hi, n)[:] == np.linspace(lo, hi, n).tolist()


def test_a_range_beyond_float64s_span_is_exact_at_its_ends_and_finite():
    values = sweeps.Linspace(-1e308, 1e308, 5)[:]
    assert values == [-1e308, -5e307, 0.0, 5e307, 1e308]  # np.linspace gives nan and inf here


def test_a_plan_stores_no_run_and_is_the_product_in_order():
    """The runs are made from their index (the grid's last option fastest, then the draws), so a
    plan's memory does not grow with its runs."""
    import itertools
    import tracemalloc

    grid = {"v_ref": [0.1, 0.2, 0.3], "steps": [1, 2], "params.m": [1.2, 1.5]}
    swept, runs = sweeps.plan("articulated", grid=grid, samples={"k_px": ("uniform", 0.18, 0.26)}, n_samples=2)
    draws = sweeps.plan("articulated", samples={"k_px": ("uniform", 0.18, 0.26)}, n_samples=2)[1].draws["k_px"]
    expected = [{"v_ref": v, "steps": s, "params": {"m": m}, "k_px": k}
                for v, s, m in itertools.product(*grid.values()) for k in draws]
    assert list(runs) == expected and runs[-1] == expected[-1] and runs[3:5] == expected[3:5]
    assert list(swept["params.m"]) == [r["params"]["m"] for r in expected]

    def peak(n):  # the most memory planning n runs takes (the values made before)
        values = [0.1 + i * 1e-5 for i in range(n)]
        tracemalloc.start()
        try:
            assert len(sweeps.plan("articulated", grid={"v_ref": values}, progress=False)[1]) == n
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
    peak(300)  # the first plan in a process fills caches
    assert peak(3000) - peak(300) < 50_000  # 2700 more stored runs took ~400 kB


def test_planning_shows_its_own_progress_bar(capsys):
    runtime.sweep("articulated", grid={"steps": [1, 2, 3]}, workers=2, progress=True)
    err = capsys.readouterr().err
    assert "plan: 100%" in err and "sweep: 100%" in err


def test_a_uniform_sample_over_all_of_float64_is_drawn_not_an_overflow():
    """Issue 35 #15: LO + (HI - LO) u overflowed (OverflowError); the weights LO (1 - u) + HI u do not.
    An ordinary range keeps rng.uniform's draws, to the bit (a seeded sweep is reproducible)."""
    values = np.asarray(sweeps.draw(np.random.default_rng(3), "v_ref", ("uniform", -1e308, 1e308), 1000))
    assert np.all(np.isfinite(values)) and np.all((values >= -1e308) & (values < 1e308)) and (values / 1e308).std() > 0.1
    ordinary = sweeps.draw(np.random.default_rng(3), "v_ref", ("uniform", 0.18, 0.26), 100)
    assert np.array_equal(ordinary, np.random.default_rng(3).uniform(0.18, 0.26, 100))
    with pytest.raises(ValueError) as info:  # the draws are then refused per run, as any value out of range
        runtime.sweep("articulated", samples={"v_ref": ("uniform", -1e308, 1e308)}, n_samples=3)
    assert str(info.value).startswith("run 0 (v_ref=") and "option 'v_ref' = " in str(info.value)


def test_integer_samples_beyond_64_bits_are_one_line_naming_the_option():
    with pytest.raises(ValueError) as info:
        runtime.sweep("articulated", samples={"steps": ("integers", 1, 1e300)}, n_samples=2)
    assert str(info.value) == "sample option 'steps': integers takes LO, HI within 64-bit integers, got (1, 1e+300)"


def test_the_command_sweeps_the_named_model_and_reports_its_own_wall_time(capsys):
    """zmpkit sweep runs the named model and reports the count and a wall time no longer than the command took."""
    start = time.perf_counter()
    assert cli.main(["sweep", "prismatic", "--grid", "v_ref=0.1,0.2", "--set", "steps=2", "--workers", "1"]) == 0
    elapsed = time.perf_counter() - start
    out = capsys.readouterr().out
    found = re.search(r"2 runs of prismatic in ([0-9.]+) s", out)
    assert found, out
    assert 0 <= float(found.group(1)) <= elapsed + 0.005  # printed to 0.01 s


@pytest.mark.parametrize("chunk", [0, -1, 1.5, True])
def test_a_chunk_that_is_not_a_whole_number_from_1_is_refused(chunk):
    """A dask chunk of 0, a negative, a fraction or a bool is refused before the cluster is asked anything."""
    class Client:  # the refusal comes before the cluster is asked anything
        def map(self, *args, **kwargs):
            raise AssertionError("chunk not checked")

    with pytest.raises(ValueError, match=r"chunk must be a whole number >= 1"):
        sweep_run.on_dask(Client(), "articulated", [{}], chunk, None)


def test_the_command_table_is_the_named_models_sweep(tmp_path):
    """The command's CSV holds the same runs as sweeping the named model in Python."""
    out = tmp_path / "map.csv"
    assert cli.main(["sweep", "prismatic", "--grid", "v_ref=0.1,0.2", "--set", "steps=2", "--workers", "1",
                     "--csv", str(out)]) == 0
    table = sweeps.sweep("prismatic", grid={"v_ref": [0.1, 0.2]}, steps=2, workers=1, progress=False)
    rows = out.read_text().splitlines()
    assert [float(v) for v in (line.split(",")[list(table).index("t_end")] for line in rows[1:])] == \
        pytest.approx(list(table["t_end"]), rel=1e-12)


def test_a_bad_run_of_a_sweep_is_named_by_its_index_and_values():
    """A run whose options are out of range is named by its index and its values, with the option's own message."""
    with pytest.raises(ValueError) as info:
        sweeps.sweep("articulated", grid={"v_ref": [0.1, -1.0], "steps": [2]})
    assert str(info.value) == "run 1 (v_ref=-1.0, steps=2): option 'v_ref' = -1 is out of range (expected > 0 and <= 10)"


@pytest.mark.parametrize("argv,says", [
    (["--set", "steps"], "--set 'steps': expected OPTION=SPEC"),
    (["--csv", "/nonexistent/x.csv"], "--csv /nonexistent/x.csv: the directory /nonexistent does not exist"),
    (["--grid", "step_length=0.1,0.12", "--plot", "/nonexistent/x.png"],
     "--plot /nonexistent/x.png: the directory /nonexistent does not exist"),
])
def test_the_commands_bad_flags_are_named_before_any_run(argv, says, capsys, monkeypatch):
    """A malformed --set or an output file in a missing directory is refused in one line before anything is swept."""
    monkeypatch.setattr(sweep_command, "sweep", lambda *a, **k: pytest.fail("swept before the flags were checked"))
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

    monkeypatch.setattr(sweep_command, "sweep", fake_sweep)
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
    """--dask connects a client to the given scheduler, hands it to the sweep and closes it afterwards."""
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
    monkeypatch.setattr(sweep_command, "sweep", lambda name, **o: made.append(o["client"]) or {"event": np.array(["none"])})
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
    """A dask sweep is cut into chunks of about four per cluster thread, at least one run each, unless a chunk is
    given."""
    import sys
    import types
    monkeypatch.setitem(sys.modules, "distributed", types.SimpleNamespace(as_completed=None))
    cluster = _Cluster(nthreads)
    rows = sweep_run.on_dask(cluster, "articulated", list(range(runs)), chunk, None)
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
        sweep_run.on_dask(cluster, "articulated", list(range(6)), 2, None)
    assert cluster.cancelled is cluster.futures and len(cluster.futures) == 3


def test_runtime_sweep_sweeps_the_articulated_leg_by_default(monkeypatch):
    """runtime.sweep with no model sweeps the articulated leg and passes its options on unchanged."""
    from zmpkit import runtime
    monkeypatch.setattr(sweeps, "sweep", lambda name, **options: (name, options))
    assert runtime.sweep(grid={"v_ref": [0.1]}) == ("articulated", {"grid": {"v_ref": [0.1]}})


def test_a_walk_that_ended_on_a_nan_is_summarized_over_its_finite_samples():
    """A walk that ended on a NaN is summarized over its finite samples, and one with none gets NaN ZMP error and
    margin."""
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
    """The default workers are the cores in this process's affinity mask, else the machine's count, else 1."""
    import os
    monkeypatch.setattr(os, "cpu_count", lambda: 8)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 2, 5}, raising=False)
    assert sweeps.worker_count(None) == 3  # the affinity mask (a container's share), not the machine's 8
    monkeypatch.delattr(os, "sched_getaffinity")
    assert sweeps.worker_count(None) == 8  # where there is no affinity (macOS, Windows): every core
    monkeypatch.setattr(os, "cpu_count", lambda: None)
    assert sweeps.worker_count(None) == 1  # and 1 where even that is unknown


def test_a_run_is_summarized_with_its_own_parameters():
    """A leg's ZMP is that of its torques (eq 22) through the model of the run's parameters: read
    with the declared l instead of l = 0.15 it would be 4 mm off delta."""
    from zmpkit import runtime
    row = sweeps.run("articulated", {"steps": 2, "params": {"l": 0.15}})
    r = walk.simulate("articulated", steps=2, params={"l": 0.15})
    assert row == sweeps.summarize(r, runtime.load("articulated", l=0.15)) and row["zmp_error_max"] < 1e-12


def test_runs_are_run_on_this_thread_for_one_worker_and_on_at_most_workers_threads(monkeypatch):
    """One worker runs the sweep on the calling thread, and more run it in order on at most that many other threads."""
    import threading
    seen = []

    def run(name, options):
        seen.append(threading.get_ident())
        time.sleep(0.01)
        return options

    monkeypatch.setattr(sweep_run, "run", run)
    runs = [{"i": i} for i in range(12)]
    assert sweeps.on_threads("articulated", runs, 1, None) == runs and set(seen) == {threading.get_ident()}
    seen.clear()
    assert sweeps.on_threads("articulated", runs, 2, None) == runs
    assert threading.get_ident() not in seen and len(set(seen)) <= 2


def test_the_progress_bar_shows_from_progress_from_runs_and_needs_tqdm_when_asked_for(monkeypatch):
    """The progress bar shows from PROGRESS_FROM runs unless turned off, is skipped without tqdm, and progress=True
    without tqdm is one line."""
    import sys
    assert sweeps.progress_bar(None, sweeps.PROGRESS_FROM - 1) is None and sweeps.progress_bar(False, 10 ** 6) is None
    bar = sweeps.progress_bar(None, sweeps.PROGRESS_FROM)
    assert bar is not None and bar.total == sweeps.PROGRESS_FROM
    bar.close()
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)  # not installed
    assert sweeps.progress_bar(None, sweeps.PROGRESS_FROM) is None
    with pytest.raises(ValueError) as info:
        sweeps.progress_bar(True, 3)
    assert str(info.value) == "progress=True needs tqdm: pip install tqdm"


def test_sweep_defaults_to_the_articulated_leg_and_seed_0_and_hands_dask_its_chunk_and_bar(monkeypatch):
    """sweep defaults to the articulated leg and seed 0, hands dask its chunk and counts each run on the bar, and
    refuses workers with a client."""
    import sys
    import types
    monkeypatch.setattr(sweep_run, "run", lambda name, options: {c: name for c in sweeps.COLUMNS})
    table = sweeps.sweep(samples={"v_ref": ("uniform", 0.1, 0.2)}, n_samples=3, workers=1, progress=False)
    assert list(table["event"]) == ["articulated"] * 3
    assert list(table["v_ref"]) == sweeps.plan("articulated", samples={"v_ref": ("uniform", 0.1, 0.2)}, n_samples=3,
                                               seed=0)[1].draws["v_ref"]
    counted = []

    class Bar:
        def update(self, n=1):
            counted.append(n)

        def close(self):
            pass

    # the runs' bar (the plan's, which checks them first, is another)
    monkeypatch.setattr(sweep_run, "progress_bar", lambda progress, total, desc="sweep": Bar() if desc == "sweep" else None)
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
    monkeypatch.setattr(sweep_output, "open", spy, raising=False)
    sweeps.write_csv({"a": [1, 2], "b": [0.5, 1.5]}, tmp_path / "t.csv")
    assert opened == [("w", {"newline": ""})]
    assert (tmp_path / "t.csv").read_bytes() == b"a,b\r\n1,0.5\r\n2,1.5\r\n"


def test_the_command_maps_the_first_two_swept_options_with_their_default_gait_colour_and_title(tmp_path, monkeypatch):
    """--plot: the table, the first two swept options (of three), --color, the default gait of those
    two under the --set options (the controller's m_link follows the plant's), the title
    "MODEL: N gaits", the model (the axes' units), written to the --plot path (through a temporary file beside it)."""
    from zmpkit.runtime import sweep_plot

    table = {"v_ref": np.array([0.1, 0.2]), "event": np.array(["none", "fell"])}
    monkeypatch.setattr(sweep_command, "sweep", lambda name, **options: table)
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


def test_the_sweep_command_is_seeded_by_default(tmp_path, capsys):
    """Two sampled zmpkit sweep runs with no seed give the same table."""
    tables = []
    for i in range(2):
        out = tmp_path / f"{i}.csv"
        assert cli.main(["sweep", "--sample", "v_ref=uniform:0.1:0.3", "--n-samples", "2", "--set", "steps=1",
                         "--workers", "1", "--csv", str(out)]) == 0
        tables.append(out.read_text())
    assert tables[0] == tables[1]
