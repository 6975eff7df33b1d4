"""The native MuJoCo loop (runtime/mujoco/native/loop.c, issue 31 "Speed"): the Python loop's walk,
sample for sample, and its build's failures as one line."""
import types

import numpy as np
import pytest

pytest.importorskip("mujoco")

from zmpkit.runtime import mujoco as zm  # noqa: E402
from zmpkit.runtime.mujoco import native  # noqa: E402

# (model, walk options, the least samples it walks): the articulated biped's first step (through its
# touchdown), under MuJoCo's default contact (MuJoCo's own mj_step) and the tuned stiff one (its
# contacts' Jdot qdot restored), a massless leg's single-support phase under each (under the default
# contact it slips at 19.75 ms: a result, compared as far as it goes), and the prismatic biped through
# a touchdown and support exchange (on the stiff contact: under the default one it scuffs at 15 ms)
WALKS = [("articulated_biped", dict(steps=1), 100), ("articulated_biped", dict(steps=1, contact="stiff"), 100),
         ("articulated", {}, 40), ("articulated", dict(contact="stiff"), 100), ("prismatic_biped", dict(steps=1, contact="stiff"), 100)]


@pytest.mark.slow
@pytest.mark.parametrize("name, options, least", WALKS,
                         ids=[f"{name}-{o.get('contact', 'default')}" for name, o, _ in WALKS])
def test_the_native_loop_walks_as_the_python_loop_sample_for_sample(name, options, least):
    python = zm.simulate(name, base="floating", native=False, **options)
    c = zm.simulate(name, base="floating", native=True, **options)
    assert c.options["native"] and not python.options["native"]
    assert c.options["restores_bias"] == python.options["restores_bias"] == (options.get("contact") == "stiff")
    assert c.event == python.event and len(c.t) == len(python.t) > least
    assert c.steps == python.steps and c.options["double_support"] == python.options["double_support"]
    if name == "prismatic_biped":
        assert c.steps == 1 and (c.stance == 1).any()  # the exchange ran: the right foot took support
    assert sorted(c.columns) == sorted(python.columns)
    for key, column in python.columns.items():
        np.testing.assert_allclose(np.asarray(c.columns[key], float), np.asarray(column, float), rtol=0, atol=1e-12,
                                   err_msg=key)


NOISE = {"encoder": 1e-4, "imu_pitch": 1e-4, "imu_rate": 1e-3, "force": 0.05, "torque": 1e-3}
# sensing walks: the default senses at 1 kHz (the floating articulated biped lifts its heel at 0.061 s,
# its servos on the late, quantised senses), a massless leg's with noise on every channel, and the
# prismatic biped's fine senses at 4 kHz through its touchdown and support exchange (the last two on
# the stiff contact: under the default one they tip at 14 ms and land on no step; the massless leg's
# phase to 40 mm past its ankle: at 0.411 s, 45 mm, its true joint rates jump and the two loops'
# round-off, 1e-16 from 14 ms on (restore_bias's sums in another order), is 3.5e-11 there)
SENSING = [("articulated_biped", dict(steps=1, control_dt=1e-3), {}),
           ("articulated", dict(control_dt=1e-3, contact="stiff", step_trigger=0.04), dict(noise=NOISE, seed=7)),
           ("prismatic_biped", dict(steps=1, contact="stiff", control_dt=2.5e-4), dict(encoder_bits=24, latency=0, rate_cutoff=1e6))]


@pytest.mark.slow
@pytest.mark.parametrize("name, options, spec", SENSING, ids=[name for name, _, _ in SENSING])
def test_the_native_loop_walks_on_the_senses_as_the_python_loop_sample_for_sample(name, options, spec):
    """The senses' models are senses.c's in both loops (the Python one through sensors.py): the same
    draws, readings, servo levels, landing and record, sample for sample."""
    sensed = zm.Sensors(**spec)
    python = zm.simulate(name, base="floating", native=False, sensors=sensed, **options)
    c = zm.simulate(name, base="floating", native=True, sensors=sensed, **options)
    assert c.options["native"] and not python.options["native"]
    assert c.event == python.event and len(c.t) == len(python.t) > 40 and c.steps == python.steps
    if name == "prismatic_biped":
        assert c.steps == 1 and (c.stance == 1).any()  # the exchange ran: the right foot took support
    assert sorted(c.columns) == sorted(python.columns) and {"q_true", "dq_true", "cop_true"} <= set(c.columns)
    assert np.abs(c.q - c.q_true).max() > 0  # the controller read the senses, not the truth
    for key, column in python.columns.items():
        np.testing.assert_allclose(np.asarray(c.columns[key], float), np.asarray(column, float), rtol=0, atol=1e-12,
                                   err_msg=key)


def test_a_missing_compiler_is_one_line_naming_it(monkeypatch):
    monkeypatch.setenv("CC", "no-such-cc-zmpkit")
    native.library.cache_clear()
    try:
        with pytest.raises(RuntimeError, match=r"'no-such-cc-zmpkit' is not on PATH.*native=False") as error:
            native.library()
    finally:
        native.library.cache_clear()
    assert "\n" not in str(error.value)


def test_missing_mujoco_headers_are_one_line_naming_the_file(monkeypatch, tmp_path):
    (tmp_path / "__init__.py").write_text("")
    fake = types.SimpleNamespace(__file__=str(tmp_path / "__init__.py"), __version__="0")
    monkeypatch.setattr(native, "import_mujoco", lambda: fake)
    native.library.cache_clear()
    try:
        with pytest.raises(RuntimeError, match=r"C header .*mujoco\.h, which is missing") as error:
            native.library()
    finally:
        native.library.cache_clear()
    assert "\n" not in str(error.value)


def test_the_native_loop_refuses_the_stance_rooted_plant():
    with pytest.raises(ValueError, match=r"option 'native': the native loop runs the floating plant"):
        zm.simulate("articulated", base="stance", native=True)


@pytest.mark.slow
def test_the_native_loop_times_its_mujoco_steps_only_when_asked():
    """Timing each step costs two clock reads a step: the walk times them only with zk_native_timing set
    (benchmarks/mujoco_native.py's "in walk" column)."""
    import ctypes

    plain = zm.simulate("articulated", base="floating", native=True)
    assert plain.options["mj_step_time"] == 0
    timing = ctypes.c_int.in_dll(native.library(), "zk_native_timing")
    timing.value = 1
    try:
        r = zm.simulate("articulated", base="floating", native=True)
    finally:
        timing.value = 0
    assert 0 < r.options["mj_step_time"] < r.summary["wall_time"]


def test_every_file_the_native_build_reads_is_installed_as_package_data():
    """A non-editable install carries what native/__init__.py compiles: each of its SOURCES and HEADERS
    matches a pattern of pyproject's package-data for the package (a fresh-clone CI install once lacked
    senses.c and every sensing walk failed)."""
    import fnmatch
    import tomllib

    from support.paths import ROOT

    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    patterns = data["zmpkit.runtime.mujoco.native"]
    for path in (*native.SOURCES, *native.HEADERS):
        assert any(fnmatch.fnmatch(path.name, p) for p in patterns), path.name
