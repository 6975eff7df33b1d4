"""Gait maps: a sweep's rows are serial simulate's, whatever the workers and through Dask; the
seeded samples; the ZMP figures; every bad input; the command and its outputs."""
import csv
import sys

import numpy as np
import pytest

from zmpkit import runtime
from zmpkit.runtime import cli, sweeps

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

    monkeypatch.setattr(sweeps, "MAX_RUNS", 10)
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
    draws = sweeps._draws("articulated", {"k_px": ("uniform", 0.18, 0.26)}, 2, 0, {"k_px"})["k_px"]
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
    values = np.asarray(sweeps._draw(np.random.default_rng(3), "v_ref", ("uniform", -1e308, 1e308), 1000))
    assert np.all(np.isfinite(values)) and np.all((values >= -1e308) & (values < 1e308)) and (values / 1e308).std() > 0.1
    ordinary = sweeps._draw(np.random.default_rng(3), "v_ref", ("uniform", 0.18, 0.26), 100)
    assert np.array_equal(ordinary, np.random.default_rng(3).uniform(0.18, 0.26, 100))
    with pytest.raises(ValueError) as info:  # the draws are then refused per run, as any value out of range
        runtime.sweep("articulated", samples={"v_ref": ("uniform", -1e308, 1e308)}, n_samples=3)
    assert str(info.value).startswith("run 0 (v_ref=") and "option 'v_ref' = " in str(info.value)


def test_integer_samples_beyond_64_bits_are_one_line_naming_the_option():
    with pytest.raises(ValueError) as info:
        runtime.sweep("articulated", samples={"steps": ("integers", 1, 1e300)}, n_samples=2)
    assert str(info.value) == "sample option 'steps': integers takes LO, HI within 64-bit integers, got (1, 1e+300)"
