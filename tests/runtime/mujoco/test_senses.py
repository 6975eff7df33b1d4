"""Issue 31, the robot's senses at its own rate: the MJCF's sensors, the sensor models, the control
rate, and a walk whose controller sees only what they measure."""
import math
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402
from zmpkit.runtime.mujoco import mjcf, mjcf_sensors, sensors  # noqa: E402
from zmpkit.runtime.mujoco.control_rate import control_substeps  # noqa: E402
from zmpkit.runtime.mujoco.measurement import stance_rooted_feet  # noqa: E402
from support.mujoco_patch import everywhere  # noqa: E402

EXPORTED = [name for name, entry in runtime.manifest()["models"].items() if "error" not in entry["mjcf"]]


def _sensors(mj):
    """{sensor name: (MuJoCo's sensor type name, the object it is on)}."""
    out = {}
    for i in range(mj.nsensor):
        s = mj.sensor(i)
        kind = mujoco.mjtSensor(int(mj.sensor_type[i])).name
        obj = mujoco.mj_id2name(mj, int(mj.sensor_objtype[i]), int(mj.sensor_objid[i]))
        out[s.name] = (kind, obj)
    return out


@pytest.mark.parametrize("name", EXPORTED)
def test_the_stance_rooted_export_carries_encoders_an_imu_and_an_ankle_force_torque_sensor_per_foot(name):
    """floating.md's sensors on today's export: a jointpos {joint}_pos per motor, framequat and gyro
    at the trunk site, force and torque at {L}_ankle per foot (labels stance, swing), the ankle site at
    the foot's frame: on the leg's first body for the stance foot (the tree's root hangs from the
    world), on the swing foot itself."""
    mj, _, _ = zm.compile_model(name, base="stance")
    swings = mj.nu > len(runtime.manifest()["models"][name]["mjcf"]["joints"])
    motors = [mj.joint(int(mj.actuator_trnid[a][0])).name for a in range(mj.nu)]
    feet = ["stance", "swing"] if swings else ["stance"]
    expected = {f"{j}_pos": ("mjSENS_JOINTPOS", j) for j in motors}
    expected.update(imu_quat=("mjSENS_FRAMEQUAT", "trunk"), imu_gyro=("mjSENS_GYRO", "trunk"))
    for label in feet:
        expected.update({f"{label}_force": ("mjSENS_FORCE", f"{label}_ankle"),
                         f"{label}_torque": ("mjSENS_TORQUE", f"{label}_ankle")})
    assert _sensors(mj) == expected
    stance = mj.site("stance_ankle")
    assert mj.body(int(stance.bodyid[0])).name == "link0" and mj.body("link0").parentid[0] == mj.body("foot").id
    assert np.all(mj.body("link0").pos == 0) and np.all(stance.pos == 0)
    if swings:
        swing = mj.site("swing_ankle")
        assert mj.body(int(swing.bodyid[0])).name == "swing_foot" and np.all(swing.pos == 0)


def test_add_sensors_names_what_it_cannot_find():
    with pytest.raises(ValueError, match=r"^add_sensors: no foot body 'left_foot' in the MJCF$"):
        mjcf_sensors.add_sensors(mjcf.document("articulated")[0], {"left": "left_foot"})


def test_sensors_are_passive_a_walk_is_the_same_to_the_bit_without_them(monkeypatch):
    """MuJoCo computes sensors beside the dynamics: a biped's step with the export's sensors and one
    without (add_sensors a no-op) record the same columns exactly."""
    with_sensors = zm.simulate("articulated_biped", steps=1, margin=1e-3)
    everywhere(monkeypatch, "add_sensors", lambda root, feet: root)  # in both exports
    assert "<sensor" not in zm.model("articulated_biped")
    without = zm.simulate("articulated_biped", steps=1, margin=1e-3)
    assert with_sensors.event is None and with_sensors.steps == 1
    assert list(with_sensors.columns) == list(without.columns)
    for key, column in with_sensors.columns.items():
        assert np.array_equal(column, without.columns[key], equal_nan=True), key


BAD_SPECS = [
    (dict(encoder_bits=7), "option 'encoder_bits' must be a whole number from 8 to 24, got 7"),
    (dict(encoder_bits=25), "option 'encoder_bits' must be a whole number from 8 to 24, got 25"),
    (dict(encoder_bits=12.0), "option 'encoder_bits' must be a whole number from 8 to 24, got 12.0"),
    (dict(latency=1.5), "option 'latency' must be a whole number from 0 to 10, got 1.5"),
    (dict(latency=11), "option 'latency' must be a whole number from 0 to 10, got 11"),
    (dict(latency=True), "option 'latency' must be a whole number from 0 to 10, got True"),
    (dict(noise={"encoder": -1e-3}), "option 'noise encoder' = -0.001 is out of range (expected >= 0)"),
    (dict(noise={"lidar": 0.1}), "option 'noise' must be one of ('encoder', 'slide', 'imu_pitch', 'imu_rate', "
                                 "'force', 'torque'), got 'lidar'"),
    (dict(noise=0.1), "option 'noise' must be a dict {sensor: sigma} of sensors ('encoder', 'slide', 'imu_pitch', "
                      "'imu_rate', 'force', 'torque'), got 0.1"),
    (dict(slide_resolution=0.0), "option 'slide_resolution' = 0 is out of range (expected > 0 and <= 1)"),
    (dict(rate_cutoff=-5.0), "option 'rate_cutoff' = -5 is out of range (expected > 0)"),
    (dict(seed=-1), "option 'seed' must be a whole number from 0 to 9223372036854775807, got -1"),
]


@pytest.mark.parametrize("spec,says", BAD_SPECS)
def test_a_bad_sensor_spec_is_one_line_naming_it(spec, says):
    with pytest.raises(ValueError, match=f"^{re.escape(says)}$"):
        sensors.Sensors(**spec)


def test_the_defaults_are_12_bit_encoders_one_sample_late_and_no_noise():
    spec = sensors.Sensors()
    assert (spec.encoder_bits, spec.latency, spec.seed) == (12, 1, 0)
    assert spec.angle_resolution == 2 * math.pi / 4096
    assert dict(spec.noise) == {key: 0.0 for key in sensors.NOISY}
    assert dict(sensors.Sensors(noise={"force": 0.5}).noise)["force"] == 0.5


def test_a_sensing_walk_runs_at_1_khz_its_observer_on_at_the_senses_latency_unless_told():
    """sensors=Sensors() alone: the controller every 1 ms over MuJoCo's 0.25 ms steps, its observer on at
    OBSERVER_W_DT / dt (100 rad/s) with the senses' latency; each given option is kept; without
    senses, the plant's step and no observer, as before."""
    r = zm.simulate("articulated_biped", steps=1, sensors=sensors.Sensors(latency=2))
    assert (r.options["dt"], r.options["substeps"]) == (1e-3, 4)
    assert r.options["observer"] == pytest.approx(100.0) and r.options["latency"] == 2
    told = zm.simulate("articulated_biped", steps=1, sensors=sensors.Sensors(), control_dt=5e-4, observer=50.0,
                       latency=0)
    assert (told.options["dt"], told.options["observer"], told.options["latency"]) == (5e-4, 50.0, 0)
    truth = zm.simulate("articulated_biped", steps=1)
    assert (truth.options["dt"], truth.options["observer"], truth.options["latency"]) == (2.5e-4, 0.0, 0)


def test_senses_later_than_the_observer_carries_are_one_line_unless_it_is_off():
    """Sensors(latency=3): the observer carries a measurement forward 2 samples at most (the option's
    latency_max), so the walk says so in one line; with observer=0 the senses come as they are."""
    with pytest.raises(ValueError) as error:
        zm.simulate("articulated_biped", steps=1, sensors=sensors.Sensors(latency=3))
    assert "\n" not in str(error.value) and str(error.value).startswith(
        "Sensors(latency=3): the controller's observer carries a late measurement forward 2 samples at most")
    r = zm.simulate("articulated_biped", steps=1, sensors=sensors.Sensors(latency=3), observer=0.0)
    assert r.options["observer"] == 0.0 and len(r.t) > 10


def test_an_encoder_reads_the_nearest_count():
    res = sensors.Sensors().angle_resolution
    angles = np.linspace(-3, 3, 1001)
    read = sensors.quantise(angles, res)
    assert np.abs(read - angles).max() <= res / 2 + 1e-15
    assert np.allclose(read / res, np.round(read / res), atol=1e-9)
    assert sensors.quantise(0.7 * res, res) == res and sensors.quantise(0.3 * res, res) == 0.0
    revolution = np.linspace(-res / 2, 2 * math.pi - res / 2, 100001)[1:-1]  # one turn, a count's width centred on 0
    assert len(np.unique(sensors.quantise(revolution, res))) == 4096


@pytest.mark.parametrize("angle", [-2.5, -0.3, 0.0, 0.7, 3.0])
def test_the_imus_pitch_is_the_quaternions_turn_about_y_as_a_bodys_pitch(angle):
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, [0.0, angle, 0.0], "xyz")
    assert sensors.quaternion_pitch(quat) == pytest.approx(angle, abs=1e-12)
    data = type("Data", (), {"xmat": np.zeros((1, 9))})()
    mujoco.mju_quat2Mat(data.xmat[0], quat)
    assert sensors.quaternion_pitch(quat) == pytest.approx(zm.pitch(data, 0), abs=1e-12)


def test_a_soles_load_and_centre_of_pressure_are_the_ankles_force_and_moment_on_a_static_foot():
    """The leg pushes the foot down by 30 N and back by 2 N at the sole 3 cm ahead of the ankle,
    h = 5 cm below it: at the ankle that is f = (-2, -30) and m_y = r_z f_x - r_x f_z with
    r = (0.03, -0.05). The load is 30 N at 3 cm; the sole's normal force adds the foot's weight;
    no load, no centre of pressure."""
    f, r = np.array([-2.0, -30.0]), np.array([0.03, -0.05])
    m = r[1] * f[0] - r[0] * f[1]
    s = sensors.sole(f, m, 0.2, 9.81, 0.05)
    assert s.load == 30.0 and s.cop == pytest.approx(0.03, abs=1e-15) and s.normal == pytest.approx(30 + 0.2 * 9.81)
    lifted = sensors.sole([0.0, 0.5], 0.0, 0.2, 9.81, 0.05)
    assert lifted.load == -0.5 and math.isnan(lifted.cop)


def test_the_rate_filter_is_a_first_order_lowpass_of_the_backward_difference():
    """On a ramp of slope v from rate v0 the backward difference is v at every sample, so the rate is
    v + (v0 - v) a^k, a = exp(-2 pi f_c T); a step of the value by d is d / T into the filter once."""
    T, fc, v, v0 = 1e-3, 50.0, 2.0, -1.0
    a = math.exp(-2 * math.pi * fc * T)
    rate = sensors.RateFilter(T, fc, [0.0], [v0])
    got = [rate([v * T * k])[0] for k in range(1, 200)]
    assert np.allclose(got, [v + (v0 - v) * a ** k for k in range(1, 200)], rtol=1e-12, atol=1e-12)
    held = sensors.RateFilter(T, fc, [1.0], [0.0])
    assert held([1.0 + 1e-3])[0] == pytest.approx((1 - a) * 1.0)
    assert held([1.0 + 1e-3])[0] == pytest.approx(a * (1 - a))


@pytest.mark.parametrize("samples", [0, 1, 3])
def test_a_reading_comes_latency_samples_late_the_first_until_then(samples):
    late = sensors.Delay(samples)
    got = [late(k) for k in range(8)]
    assert got == [max(k - samples, 0) for k in range(8)]


def _standing(name):
    """``name`` at its keyframe, every joint but the foot's held by qfrc_bias for 0.5 s, forward at the
    end: a robot standing on its sole, at rest."""
    mj, data, leg = zm.compile_model(name, base="stance", contact="stiff")  # a foot at rest, as the sole model assumes
    mujoco.mj_resetDataKeyframe(mj, data, 0)
    mujoco.mj_forward(mj, data)
    dofs = mj.jnt_dofadr[[j for j in range(mj.njnt) if mj.joint(j).name not in zm.BASE]]
    data.qfrc_applied[dofs] = data.qfrc_bias[dofs]
    zm.settle(mj, data)
    for _ in range(2000):
        mujoco.mj_step1(mj, data)
        data.qfrc_applied[dofs] = data.qfrc_bias[dofs]
        mujoco.mj_step2(mj, data)
    mujoco.mj_forward(mj, data)
    return mj, data, leg


def _feet(mj, leg):
    """The export's feet for Senses: {label: (body, its mass, the ankle height)}."""
    return stance_rooted_feet(mj, leg, "swing_foot" in {mj.body(b).name for b in range(mj.nbody)})


@pytest.mark.parametrize("name", EXPORTED)
def test_the_sole_sensors_give_contact_pressures_centre_and_load_on_a_standing_robot(name):
    """Without noise, a standing robot's stance sole as its ankle force/torque sensor gives it: the
    centre of pressure of contact_pressure (the foot's weight taken off), from the ankle along the sole
    (the foot's frame), to 1e-9 m,
    the load and the sole's normal force (contact_pressure without the body) to 1e-9 relative; a
    swing sole in the air carries nothing (its normal force the foot's m a, under 1e-6 N)."""
    mj, data, leg = _standing(name)
    senses = sensors.Senses(sensors.Sensors(latency=0), mj, _feet(mj, leg), 1e-3)
    senses.start(data)
    measured, true = senses.read(data)
    foot, sole = mj.body("foot").id, mj.geom("sole").id
    cop, load, _, _ = zm.contact_pressure(mj, data, sole, foot)
    normal = zm.contact_pressure(mj, data, sole)[1]
    # the sensor's CoP is along the sole, in the foot's frame: MuJoCo's ground CoP there (the two differ by
    # the ankle height times the foot's pitch, 2.6e-7 m for a 10 mm ankle at the stiff contact's 2.6e-5 rad)
    along = (data.xmat[foot].reshape(3, 3).T @ (np.array([cop, 0.0, 0.0]) - data.xpos[foot]))[0]
    for reading in (measured, true):
        got = reading.soles["stance"]
        assert abs(got.cop - along) < 1e-9
        assert got.load == pytest.approx(load, rel=1e-9) and got.normal == pytest.approx(normal, rel=1e-9)
    if "swing" in true.soles:
        assert zm.contact_pressure(mj, data, mj.geom("swing_sole").id)[1] == 0.0
        assert abs(true.soles["swing"].normal) < 1e-6 and math.isnan(true.soles["swing"].cop)


def test_the_encoders_read_counts_late_and_their_rates_are_the_filters_not_mujocos():
    """12-bit encoders one sample late: the first reading is the start's counts and its rates the
    start's; after the robot moves, sample k delivers sample k - 1's counts, its rates the filter's
    of them; the true reading is MuJoCo's joint values and qvel now, the IMU's pitch and rate the
    trunk site's."""
    mj, data, leg = zm.compile_model("articulated_biped", base="stance")
    mujoco.mj_resetDataKeyframe(mj, data, 0)
    v0 = np.array([0.3, -0.2, 0.5, 0.1, -0.4])
    data.qvel[3:] = v0
    mujoco.mj_forward(mj, data)
    spec = sensors.Sensors()
    senses = sensors.Senses(spec, mj, _feet(mj, leg), 1e-3)
    assert senses.joints == ["hinge0", "hinge1", "hinge2", "hinge3", "swing_ankle"]
    senses.start(data)
    res, trunk = spec.angle_resolution, mj.site("trunk").id
    readings, states = [], []
    for _ in range(3):
        readings.append(senses.read(data))
        R = data.site_xmat[trunk].reshape(3, 3)
        states.append((data.qpos[3:].copy(), data.qvel[3:].copy(), math.atan2(R[0, 2], R[0, 0]),
                       (R.T @ data.cvel[mj.site_bodyid[trunk]][:3])[1]))
        for _ in range(4):
            mujoco.mj_step(mj, data)
        mujoco.mj_forward(mj, data)
    counts = [np.array(list(m.joints.values())) / res for m, _ in readings]
    assert np.allclose(counts, np.round(counts), rtol=0, atol=1e-9)  # whole counts
    counts = np.round(counts)
    assert np.array_equal(counts[0], np.round(states[0][0] / res)) and np.array_equal(counts[1], counts[0])
    assert np.array_equal(counts[2], np.round(states[1][0] / res)) and not np.array_equal(counts[2], counts[1])
    a = math.exp(-2 * math.pi * spec.rate_cutoff * 1e-3)
    rates = [np.array(list(m.rates.values())) for m, _ in readings]
    # read at the start, the start's rates; then a sample late, no count moved: the filter decays
    assert np.allclose(rates[0], v0, atol=1e-12) and np.allclose(rates[1], a * v0, atol=1e-12)
    assert np.allclose(rates[2], a * a * v0 + (1 - a) * (counts[2] - counts[1]) * res / 1e-3, atol=1e-12)
    for (_, true), (qpos, qvel, pitch, rate) in zip(readings, states):
        assert np.array_equal(list(true.joints.values()), qpos) and np.array_equal(list(true.rates.values()), qvel)
        assert true.pitch == pytest.approx(pitch, abs=1e-12) and true.pitch_rate == pytest.approx(rate, abs=1e-12)


def test_a_model_without_a_sensor_the_spec_needs_is_named():
    root = mjcf.document("articulated")[0]
    sensor = root.find("sensor")
    sensor.remove(sensor.find("gyro"))
    mj = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    with pytest.raises(ValueError, match=r"^missing sensor imu_gyro in the MJCF$"):
        sensors.Senses(sensors.Sensors(), mj, {"stance": ("foot", 1e-3, 0.05)}, 1e-3)


def _noisy_readings(spec, samples=5):
    mj, data, leg = _standing("articulated_biped")
    senses = sensors.Senses(spec, mj, _feet(mj, leg), 1e-3)
    senses.start(data)
    return [senses.read(data)[0] for _ in range(samples)]


def test_the_noise_is_the_seeds_and_each_channels_own():
    """The same seed reads the same noise; another seed other noise; a channel's sigma changes its
    channel alone (every channel draws at every sample); noise on the encoders is then counted."""
    noise = {"encoder": 1e-3, "imu_pitch": 1e-3, "imu_rate": 1e-2, "force": 0.1, "torque": 1e-3}
    one, again = _noisy_readings(sensors.Sensors(noise=noise)), _noisy_readings(sensors.Sensors(noise=noise))
    other = _noisy_readings(sensors.Sensors(noise=noise, seed=1))
    assert one == again and one != other
    quiet = _noisy_readings(sensors.Sensors(noise={**noise, "force": 0.0}))
    assert [(r.joints, r.pitch, r.pitch_rate) for r in quiet] == [(r.joints, r.pitch, r.pitch_rate) for r in one]
    assert [r.soles for r in quiet] != [r.soles for r in one]
    res = sensors.Sensors().angle_resolution
    values = np.array([list(r.joints.values()) for r in one]) / res
    assert np.allclose(values, np.round(values), rtol=0, atol=1e-9) and len({tuple(v) for v in np.round(values)}) > 1


def test_the_control_period_is_a_whole_number_of_mujoco_steps_to_1e_9():
    assert control_substeps(2.5e-4, 1e-3) == 4 and control_substeps(2.5e-4, 2.5e-4) == 1
    assert control_substeps(1e-4, 3e-4) == 3  # 3e-4 / 1e-4 is 2.9999999999999996 in floating point
    assert control_substeps(2.5e-4, 1e-3 * (1 + 5e-10)) == 4
    for dt, control_dt in ((2.5e-4, 1e-3 * (1 + 2e-9)), (2.5e-4, 1.1e-3), (1e-3, 2.5e-4)):
        says = (f"options 'control_dt' ({control_dt:g}) and 'dt' ({dt:g}): the control period must be a whole "
                "multiple of MuJoCo's step")
        with pytest.raises(ValueError, match=f"^{re.escape(says)}$"):
            control_substeps(dt, control_dt)
    with pytest.raises(ValueError, match=r"^option 'control_dt' = 0 is out of range \(expected > 0 and <= 1\)$"):
        control_substeps(2.5e-4, 0.0)


WALK = dict(name="articulated_biped", steps=1, margin=1e-3, contact="stiff")  # the figures below are the stiff contact's


@pytest.mark.parametrize("options,says", [
    (dict(control_dt=1.1e-3), "options 'control_dt' (0.0011) and 'dt' (0.00025): the control period must be a whole "
                              "multiple of MuJoCo's step"),
    (dict(control_dt=1e-3, dt=3e-4), "options 'control_dt' (0.001) and 'dt' (0.0003): the control period must be a "
                                     "whole multiple of MuJoCo's step"),
    (dict(control_dt=1e-3, substeps=4), "options 'control_dt' and 'substeps': give one (control_dt is the "
                                        "controller's period, dt MuJoCo's step)"),
    (dict(sensors=3), "option 'sensors' must be None or a runtime.mujoco.Sensors, got 3"),
    (dict(sensors={"encoder_bits": 12}), "option 'sensors' must be None or a runtime.mujoco.Sensors, got "
                                         "{'encoder_bits': 12}"),
])
def test_a_bad_control_rate_or_sensors_option_is_one_line(options, says):
    with pytest.raises(ValueError, match=f"^{re.escape(says)}$"):
        zm.simulate(**{**WALK, **options})


def test_control_dt_runs_the_controller_at_its_period_and_mujoco_at_dt_the_forces_held(monkeypatch):
    """control_dt = 1 ms over MuJoCo's 0.25 ms: the record's samples 1 ms apart, four MuJoCo steps of
    0.25 ms each (the MJCF's timestep), the joint forces set once a sample and held over its steps."""
    steps = []
    real_step = mujoco.mj_step

    def counted(mj, data):
        steps.append((mj.opt.timestep, data.ctrl[:4].copy()))
        real_step(mj, data)

    monkeypatch.setattr(mujoco, "mj_step", counted)
    r = zm.simulate(**WALK, base="stance", control_dt=1e-3, dt=2.5e-4, controller="mass_aware")
    assert r.options["dt"] == 1e-3 and r.options["substeps"] == 4
    assert np.allclose(np.diff(r.t), 1e-3, rtol=0, atol=1e-12)
    assert {t for t, _ in steps} == {2.5e-4} and len(steps) == 4 * len(r.t)
    for k in range(len(r.t)):  # each sample's four steps under the same forces, the next sample's others
        forces = [f for _, f in steps[4 * k:4 * k + 4]]
        assert all(np.array_equal(f, forces[0]) for f in forces)
        assert k == 0 or not np.array_equal(forces[0], steps[4 * k - 1][1])


def _fine(**extra):
    """Senses as good as the truth: 24-bit encoders, no latency, the raw backward difference."""
    return sensors.Sensors(encoder_bits=24, latency=0, rate_cutoff=1e6, **extra)


def test_the_controller_reads_only_the_sensors_and_the_true_state_is_recorded_beside(monkeypatch):
    """With the default senses (12-bit encoders, a sample late, the 50 Hz rate filter) the controller's
    every input is the measured state the record's q, dq hold: its joint values whole counts of 2 pi /
    4096 (the joint map of q read back), not MuJoCo's; q_true and dq_true are MuJoCo's (read_state),
    cop_true MuJoCo's contact, beside the sole sensor's cop; the summary's CoP figures are the true
    CoP's."""
    from zmpkit.runtime import controller as controller_module
    seen = []
    call = controller_module.Controller.__call__

    def spy(self, q, dq, t):
        seen.append((np.array(q), np.array(dq)))
        return call(self, q, dq, t)

    monkeypatch.setattr(controller_module.Controller, "__call__", spy)
    r = zm.simulate(**WALK, base="stance", control_dt=1e-3, sensors=sensors.Sensors())
    assert r.options["sensors"] == sensors.Sensors()
    inputs = seen[1:1 + len(r.t)]  # the first call is the start's torques, before the walk
    assert np.array_equal([q for q, _ in inputs], r.q) and np.array_equal([dq for _, dq in inputs], r.dq)
    leg = runtime.load("articulated_biped")
    counts = np.array([leg.joint_map(q) for q in r.q]) / sensors.Sensors().angle_resolution
    assert np.abs(counts - np.round(counts)).max() < 1e-6
    assert r.q.shape == r.q_true.shape == r.dq_true.shape and np.abs(r.q - r.q_true).max() > 1e-5
    true_counts = np.array([leg.joint_map(q) for q in r.q_true]) / sensors.Sensors().angle_resolution
    assert np.abs(true_counts - np.round(true_counts)).max() > 0.1
    assert len(r.t) > 50 and not np.array_equal(r.cop, r.cop_true, equal_nan=True)
    assert r.summary["cop_error_max_all"] == pytest.approx(np.nanmax(np.abs(r.cop_true - r.delta)))


@pytest.mark.parametrize("base", ["stance", "floating"])
def test_senses_as_good_as_the_truth_give_the_controller_the_true_state_on_both_plants(base):
    """24-bit encoders, no latency and no filter: the controller's q within 1e-6 of the true one and its
    rates within the backward difference's (a few mrad/s at 0.25 ms) over the walk, both plants. The
    sole sensor's CoP is a static foot's: MuJoCo's contact's to 1e-5 m at 95 % of the samples
    (measured 1.2e-6 m stance-rooted, the foot's micro-motion in contact), within 0.2 mm outside 2 ms
    after a change of the contact set (measured 3e-8 m floating; 0.1 mm where the stance-rooted swing
    foot lands: the impact reaches the stance foot; the floating foot lifting at its last samples,
    1.7 mm)."""
    r = zm.simulate(**WALK, sensors=_fine(), base=base, control_dt=2.5e-4)
    assert len(r.t) > 200
    assert np.abs(r.q - r.q_true).max() < 1e-6 and np.abs(r.dq - r.dq_true).max() < 1e-2
    error = np.abs(r.cop - r.cop_true)
    assert np.percentile(error[np.isfinite(error)], 95) < 1e-5
    assert np.nanmax(error[~zm.after_changes(r.t, zm.contact_changes(r), 2e-3)]) < 2e-4


@pytest.mark.parametrize("base", ["stance", "floating"])
def test_the_forward_pass_that_reads_the_sensors_changes_nothing_of_the_motion(base):
    """Sensed reads MuJoCo's sensors by a forward pass before each sample's steps: 400 steps of a
    biped under fixed joint forces end in the same state to the bit with and without it."""
    mj, data, _ = zm.compile_model("articulated_biped", base=base)
    states = []
    for read in (False, True):
        mujoco.mj_resetDataKeyframe(mj, data, 0)
        data.ctrl[:] = 0.05 * np.arange(mj.nu)
        for k in range(400):
            if read and k % 4 == 0:
                mujoco.mj_forward(mj, data)
            mujoco.mj_step(mj, data)
        states.append((data.qpos.copy(), data.qvel.copy(), data.qacc_warmstart.copy()))
    assert all(np.array_equal(a, b) for a, b in zip(*states))


def test_a_sensing_controller_lands_at_the_foot_its_own_kinematics_put_down(monkeypatch):
    """At a landing the controller begins its next step at the ankle its senses give: the swing
    foot's x at the last measured state, from the stance ankle's (the start's, x = 0), within 0.1 mm
    of MuJoCo's ankle (the foot's slip); its state the first reading after the exchange."""
    from zmpkit.runtime import controller as controller_module
    begun = []
    begin = controller_module.Controller.begin
    monkeypatch.setattr(controller_module.Controller, "begin",
                        lambda self, **named: begun.append(named) or begin(self, **named))
    r = zm.simulate(**WALK, base="stance", sensors=_fine(), control_dt=2.5e-4)
    assert r.event is None and r.steps == 1 and len(begun) == 1
    assert begun[0]["foot"] == pytest.approx(runtime.load(r.name).swing_foot(r.q[-2])[0], abs=1e-12)
    assert begun[0]["foot"] == pytest.approx(r.foot[r.stepped][0], abs=1e-4) and begun[0]["foot"] != r.foot[-1]


@pytest.mark.parametrize("base", ["stance", "floating"])
def test_a_sensing_walks_servos_read_the_senses_at_the_control_rate_never_the_true_state(monkeypatch, base):
    """On a sensing walk at 1 kHz over 0.25 ms steps the servos (the floating trunk's pitch, the swing
    foot's level) read what the controller's measurement gives, once a sample (the Python loop, whose
    MuJoCo steps are seen here; the native one is equal to it, test_native): every motor's force is
    the same over a sample's four MuJoCo steps, and the plants' true reading is never called once the
    senses have started (the settling before the walk is the start's)."""
    from zmpkit.runtime.mujoco import measurement, plants
    started, truth, ctrls = [], [], []
    start = measurement.Sensed.start
    monkeypatch.setattr(measurement.Sensed, "start", lambda self: started.append(1) or start(self))
    for plant in (plants.StanceRooted, plants.Floating):
        read = plant.true_levels
        monkeypatch.setattr(plant, "true_levels", lambda self, read=read: truth.append(bool(started)) or read(self))
    real_step = mujoco.mj_step
    monkeypatch.setattr(mujoco, "mj_step", lambda mj, data: ctrls.append(data.ctrl.copy()) or real_step(mj, data))
    r = zm.simulate(**WALK, control_dt=1e-3, dt=2.5e-4, base=base, sensors=sensors.Sensors(), native=False)
    assert len(r.t) > 50 and started and truth == [False]  # the pre-walk servo only
    walked = np.array(ctrls[-4 * len(r.t):]).reshape(len(r.t), 4, -1)
    assert np.array_equal(walked, np.repeat(walked[:, :1], 4, axis=1))


@pytest.mark.parametrize("base", ["stance", "floating"])
def test_the_servos_senses_are_the_imus_pitch_and_the_swing_foots_by_the_encoders_kinematics(monkeypatch, base):
    """Senses as good as the truth: the servos' trunk pitch and rate (the IMU's) and the swing foot's
    pitch (the IMU's and the encoders' hinges down the swing leg, each tenths of a radian: a hinge
    missed or turned the wrong way is seen) within 1e-6 rad of MuJoCo's, its
    rate (the encoders' backward difference) within 1e-2 rad/s; on the stance-rooted tree, whose
    trunk is the paper's point, the foot alone."""
    from zmpkit.runtime.mujoco import measurement
    pairs = []
    levels = measurement.Sensed.levels
    monkeypatch.setattr(measurement.Sensed, "levels",
                        lambda self: pairs.append((levels(self), self.plant.true_levels())) or pairs[-1][0])
    r = zm.simulate(**WALK, sensors=_fine(), base=base, native=False, control_dt=2.5e-4)
    sensed, true = (np.array(side) for side in zip(*pairs))
    assert len(pairs) == len(r.t) > 200
    error = np.abs(sensed - true).max(axis=0)
    assert error[2] < 1e-6 and error[3] < 1e-2
    if base == "floating":
        assert error[0] < 1e-6 and error[1] < 1e-2
