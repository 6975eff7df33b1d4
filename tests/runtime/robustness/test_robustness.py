"""runtime.robustness and ``zmpkit robustness`` (issue 32's robustness grid): the declared axes, their
one-factor cases and seeded combinations, a case's MuJoCo options, the touchdown speed, a small grid
run end to end (in this process and on processes, each row the walk asked directly) and the CLI's
table and map; bad axes and values are one line."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from zmpkit import runtime
from zmpkit.runtime import cli, robustness_cases as cases
from zmpkit.runtime.robustness_run import run_case, touchdown_speeds
from zmpkit.runtime.robustness_grid import AXES, NOISE

pytest.importorskip("mujoco")

BIPED = "articulated_biped"


def test_the_one_factor_cases_set_every_declared_axis_at_each_end_and_nothing_else():
    """nominal first, then every axis (the robot file's too) at each end of its range that is not its
    nominal, every other axis nominal but for the varied axis's ``alongside`` (a push's direction,
    duration or phase beside the largest push)."""
    base = cases.nominal()
    found = cases.one_factor_cases(cases.axes(attached=True), base)
    assert found[0] == ("nominal", base)
    varied = {}
    for label, values in found[1:]:
        axis = cases.BY_NAME[label.partition("=")[0]]
        changed = [key for key in values if values[key] != base[key]]
        assert sorted(changed) == sorted({axis.name, *dict(axis.alongside)}), (label, changed)
        assert all(values[key] == value for key, value in axis.alongside), label
        varied.setdefault(axis.name, set()).add(values[axis.name])
    assert set(varied) == {axis.name for axis in AXES}
    for axis in AXES:
        assert varied[axis.name] == {end for end in axis.ends if end != base[axis.name]}, axis.name


def test_a_push_case_pushes_the_trunk_in_the_fifth_steps_rhythm():
    """A push's case options: t = (PUSH_STEP + phase) step_length / v_ref of the case's gait, the
    impulse signed by its direction, its duration; no push at the nominal (impulse 0)."""
    base = cases.nominal()
    assert "push" not in cases.case_options(BIPED, base)
    values = {**base, "push": 0.2, "push_direction": "backward", "push_duration": 0.02, "push_phase": 0.25,
              "v_ref": 1.2}
    t, impulse, duration = cases.case_options(BIPED, values)["push"]
    gait = runtime.manifest()["models"][BIPED]["gait"]
    assert t == pytest.approx((4 + 0.25) * gait["step_length"] / (1.2 * gait["v_ref"]))
    assert (impulse, duration) == (-0.2, 0.02)


def test_the_random_combinations_are_seeded_and_within_every_axiss_range():
    chosen = cases.axes()
    base = cases.nominal()
    drawn = cases.random_cases(chosen, base, 50, seed=3)
    assert drawn == cases.random_cases(chosen, base, 50, seed=3) != cases.random_cases(chosen, base, 50, seed=4)
    for _, values in drawn:
        for axis in chosen:
            assert cases.value(axis, values[axis.name]) == values[axis.name]
    assert all(values["plant"] == "export" for _, values in drawn)  # the robot file is a one-factor case alone
    assert len({values["leg_mass"] for _, values in drawn}) == 50


@pytest.mark.parametrize("call, says", [
    (dict(axes=["leg_masses"]), "option 'axes' must be one of"),
    (dict(axes=[]), "option 'axes' is empty"),
    (dict(axes="leg_mass"), "option 'axes' must be a list of axis names"),
    (dict(axes=["plant"]), "axis 'plant' walks a robot file"),
    (dict(nominal_values={"leg_mass": 1.5}), "option 'leg_mass' = 1.5 is out of range (expected >= 0.8 and <= 1.2)"),
    (dict(nominal_values={"encoder_bits": 9}), "option 'encoder_bits' must be a whole number from 10 to 14"),
    (dict(nominal_values={"contact": "soft"}), "option 'contact' must be one of ('stiff', 'default')"),
    (dict(nominal_values={"mass": 1.0}), "option 'nominal' must be one of"),
    (dict(n_random=-1), "option 'n_random' must be a whole number"),
    (dict(controller="lipm"), "option 'controller' must be one of ('mass_aware', 'massless')"),
])
def test_a_bad_axis_or_value_is_one_line_naming_it(call, says):
    with pytest.raises(ValueError) as error:
        runtime.robustness(BIPED, **call)
    assert says in str(error.value) and "\n" not in str(error.value)


def test_a_bad_axis_on_the_command_line_is_one_line_and_exit_2(capsys):
    assert cli.main(["robustness", BIPED, "--axes", "leg_mass", "wind"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "option 'axes' must be one of" in err and "'wind'" in err


def test_a_model_that_is_no_biped_is_one_line():
    with pytest.raises(ValueError, match="the robustness grid walks a biped in MuJoCo; the bipeds: "
                                         "articulated_biped, prismatic_biped"):
        runtime.robustness("articulated")


def test_the_mass_roles_are_read_off_each_bipeds_geometry():
    assert cases.mass_roles("articulated_biped") == dict(leg=("m_link",), foot=("m_foot",), trunk=("m_trunk",),
                                                         trunk_inertia=("I_trunk",))
    assert cases.mass_roles("prismatic_biped") == dict(leg=("m_leg",), foot=("m_foot",), trunk=("m_trunk",),
                                                       trunk_inertia=("I_trunk",))


def test_a_cases_options_scale_the_plant_against_the_declared_controller():
    """Mass errors are the plant's params, the controller keeping the declared; the losses every joint's;
    the rate the control period; the senses' fields and noise profile; the gait scaled."""
    declared = {p["name"]: p["value"] for p in runtime.manifest()["models"][BIPED]["parameters"]}
    values = {**cases.nominal(), "leg_mass": 0.8, "foot_mass": 0.03, "damping": 0.05, "control_rate": 500,
              "encoder_bits": 10, "sensor_noise": 0.5, "latency": 2, "v_ref": 1.2, "friction": 0.4}
    o = cases.case_options(BIPED, values, seed=7)
    assert o["params"]["m_link"] == pytest.approx(0.8 * declared["m_link"]) and o["params"]["m_foot"] == 0.03
    assert o["controller_params"] == {key: declared[key] for key in o["params"]}
    assert o["viscous"] == [0.05] * 4 and o["coulomb"] == [0.0] * 4 and o["friction"] == 0.4
    assert o["control_dt"] == 2e-3 and o["dt"] == 2.5e-4 and o["base"] == "floating" and o["contact"] == "stiff"
    s = o["sensors"]
    assert (s.encoder_bits, s.latency, s.seed) == (10, 2, 7)
    assert dict(s.noise) == {key: 0.5 * sigma for key, sigma in NOISE.items()}
    assert o["v_ref"] == pytest.approx(1.2 * runtime.manifest()["models"][BIPED]["gait"]["v_ref"])


def test_the_touchdown_speed_is_the_landing_foots_descent_over_the_samples_before_the_exchange():
    t = np.arange(12) * 1e-3
    swing_y = np.where(t < 6e-3, 0.01 - 0.2 * t, 0.05)  # descending at 0.2 m/s, the new swing foot after
    stepped = np.zeros(12, bool)
    stepped[6] = True  # sample 5's step detected the touchdown
    r = SimpleNamespace(stepped=stepped, swing_y=swing_y, options={"dt": 1e-3})
    assert touchdown_speeds(r) == pytest.approx([0.2])


def _row_of(name, values, seed, steps=4):
    from zmpkit.runtime import mujoco as zm
    try:
        r = zm.simulate(name, **cases.case_options(name, values, seed=seed, steps=steps))
    except ValueError as error:
        return dict(steps=0, event="refused", note=" ".join(str(error).split()))
    return dict(steps=r.steps, event="none" if r.event is None else r.event[0],
                cop_error_rms=r.summary["cop_error_rms"])


def _same(table, expected):
    for i, want in enumerate(expected):
        for key, value in want.items():
            got = np.asarray(table[key])[i]
            assert got == value or (isinstance(value, float) and math.isnan(value) and math.isnan(got)), (i, key)


def test_a_two_case_grid_runs_end_to_end_each_row_the_walk_asked_directly():
    """The nominal and cone=elliptic, 4 steps, in this process: each row's steps, event and CoP RMS
    are those of runtime.mujoco.simulate with the case's options."""
    table = runtime.robustness(BIPED, axes=["cone"], n_random=0, steps=4, workers=1)
    assert list(table["case"]) == ["nominal", "cone=elliptic"] and list(table["cone"]) == ["pyramidal", "elliptic"]
    base = cases.nominal()
    _same(table, [_row_of(BIPED, base, 0), _row_of(BIPED, {**base, "cone": "elliptic"}, 1)])
    assert set(table["event"]) <= {"none", "refused", *runtime.walk.event_names()}


def test_on_processes_the_grid_is_the_same_table():
    one = runtime.robustness(BIPED, axes=["leg_mass"], n_random=1, steps=2, workers=1)
    two = runtime.robustness(BIPED, axes=["leg_mass"], n_random=1, steps=2, workers=2)
    assert one.astype(str).equals(two.astype(str))


def test_the_command_prints_what_ended_how_and_writes_the_table_and_the_map(tmp_path, capsys):
    csv, png = tmp_path / "grid.csv", tmp_path / "grid.png"
    assert cli.main(["robustness", BIPED, "--axes", "latency", "--random", "0", "--steps", "2", "--workers", "1",
                     "--csv", str(csv), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"2 cases of {BIPED} in ") and "walked 2 steps; ended: " in out
    import csv as reader
    rows = list(reader.DictReader(csv.open()))
    assert [row["case"] for row in rows] == ["nominal", "latency=2"] and [row["latency"] for row in rows] == ["1", "2"]
    assert {"steps", "event", "cop_error_rms", "cop_error_p99", "cop_error_max", "foot_pitch_max",
            "touchdown_speed_max"} <= set(rows[0])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_command_checks_its_outputs_before_any_walk(tmp_path, capsys, monkeypatch):
    from zmpkit.runtime import robustness_run as module
    monkeypatch.setattr(module, "on_processes", lambda *a, **k: pytest.fail("ran"))
    assert cli.main(["robustness", BIPED, "--plot", str(tmp_path / "map.jpg")]) == 2
    assert "--plot" in capsys.readouterr().err


def test_a_refused_walk_is_a_row_naming_why():
    """A case the driver refuses before its first sample is event 'refused', its one line kept."""
    row = run_case(BIPED, dict(values={**cases.nominal(), "leg_mass": 0.8}, seed=0, steps=2, mjcf=None,
                               controller="mass_aware", controller_step=None))
    want = _row_of(BIPED, {**cases.nominal(), "leg_mass": 0.8}, 0, steps=2)
    assert row["event"] == want["event"]
    if row["event"] == "refused":
        assert row["note"] == want["note"] and "\n" not in row["note"]
