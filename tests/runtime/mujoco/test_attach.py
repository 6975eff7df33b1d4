"""Any user's MJCF (issue 31): the articulated biped written by hand (tests/support/fixtures/
articulated_biped_hand.xml, its own body layout, names and axis signs) attached as the model's
plant. Its dynamics agree with the declaration's after the joint map; a bad file or map is one line
naming what is wrong."""
import json
import math
import re

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit.runtime import mujoco as zm  # noqa: E402
from zmpkit.runtime.mujoco.attach import attach  # noqa: E402
from support.paths import ROOT  # noqa: E402

HAND = ROOT / "tests" / "support" / "fixtures" / "articulated_biped_hand.xml"
NAME = "articulated_biped"
MAP = ROOT / "tests" / "support" / "fixtures" / "articulated_biped_hand_map.json"  # its names by role
JOINTS, FEET, SENSORS = (json.loads(MAP.read_text())[key] for key in ("joints", "feet", "sensors"))
SAMPLE = [(0.1, 0.9), (-0.9, -0.1), (-0.9, -0.1), (0.1, 0.9)]  # the declaration's sample boxes of theta1..4
L = 0.138  # the declaration's link length (derive/models/articulated_biped.py)
# The right thigh written turned 0.3 rad forward about its hip (the lower leg with it, knee straight):
# its zero is not the layout's, a constant offset; its frame at the knee, so it moves by l sin, l cos
TURN = 0.3
TURNED = ('<body name="r_thigh" pos="0 -0.04 -0.188">',
          f'<body name="r_thigh" pos="{-L * math.sin(TURN)!r} -0.04 {-0.05 - L * math.cos(TURN)!r}" '
          f'euler="0 {TURN} 0">')


def _variant(tmp_path, *edits):
    """The hand-written file with each (old, new) text edit made once, written under ``tmp_path``."""
    text = HAND.read_text()
    for old, new in edits:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = tmp_path / "variant.xml"
    path.write_text(text)
    return path


def held_roles(q, dq, h=0.0, l=L):
    """The floating layout's role values, the Jacobian J = d(values)/dq and dJ/dt dq of zmpkit's
    absolute link angles q (theta1..4, derive/models/articulated_biped.py) with the stance (left)
    foot flat, its ankle at (0, h), the trunk upright and the swing foot level: written here by hand
    from the declaration, a route of its own. A hinge's value is its child's turn from its parent
    about +y; a link at theta turns its downward axis by theta (its axis up the leg is (sin, cos))."""
    t1, t2, t3, t4 = q
    w1, w2 = dq[0], dq[1]
    values = np.array([l * math.sin(t1) + l * math.sin(t2), h + l * math.cos(t1) + l * math.cos(t2), 0.0,
                       t2, t1 - t2, -t1, t3, t4 - t3, -t4])
    J = np.zeros((9, 4))
    J[0, :2] = l * math.cos(t1), l * math.cos(t2)
    J[1, :2] = -l * math.sin(t1), -l * math.sin(t2)
    J[3:] = [[0, 1, 0, 0], [1, -1, 0, 0], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 0, -1, 1], [0, 0, 0, -1]]
    bend = np.zeros(9)
    bend[:2] = (-l * (math.sin(t1) * w1 ** 2 + math.sin(t2) * w2 ** 2),
                -l * (math.cos(t1) * w1 ** 2 + math.cos(t2) * w2 ** 2))
    return values, J, bend


def _states(leg, count, seed):
    """``count`` seeded random (q, dq, ddq), q in the coordinates' declared sample boxes."""
    rng = np.random.default_rng(seed)
    boxes = np.array(SAMPLE)
    for _ in range(count):
        yield rng.uniform(boxes[:, 0], boxes[:, 1]), rng.normal(0, 2, 4), rng.normal(0, 5, 4)


@pytest.mark.parametrize("edits", [(), (TURNED,)], ids=["as_written", "right_leg_turned_at_qpos0"])
def test_the_hand_written_dynamics_are_the_declarations_after_the_joint_map(tmp_path, edits):
    """At 20 seeded random states, the stance foot held flat, the trunk upright and the swing foot
    level (contact off: mj_fullM and qfrc_bias do not see it anyway), the hand-written model's mass
    matrix and bias forces, mapped to the roles, give the declaration's inverse dynamics:
    tau = J^T (M (J ddq + dJ dq) + c) = NAME_inverse_dynamics(q, dq, ddq) to 1e-10 relative. A file
    whose right leg is written turned at qpos0 agrees as well: its zero is an offset."""
    plant = attach(_variant(tmp_path, *edits), NAME, JOINTS, FEET, SENSORS)
    mj, data, jmap = plant.mj, plant.data, plant.map
    mj.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    M = np.zeros((mj.nv, mj.nv))
    worst = 0.0
    for q, dq, ddq in _states(plant.leg, 20, seed=31):
        values, J, bend = held_roles(q, dq)
        jmap.set(data, values, J @ dq)
        mujoco.mj_forward(mj, data)
        assert np.allclose(jmap.values(data.qpos), values, rtol=0, atol=1e-14)
        mujoco.mj_fullM(mj, data, M)
        tau = J.T @ (jmap.matrix(M) @ (J @ ddq + bend) + jmap.vector(data.qfrc_bias))
        want = np.asarray(plant.leg.inverse_dynamics(q, dq, ddq))
        worst = max(worst, np.abs(tau - want).max() / np.abs(want).max())
    assert worst < 1e-10, worst


def test_the_map_is_the_files_signs_offsets_motors_sole_and_sensors(tmp_path):
    """The map of the hand-written file, data: the root's hinge and the knees, hips and ankles whose
    axis is -y read with sign -1; root_z's offset is the hips' height at qpos0 (2 l, the ankle height
    0); ctrl is the role's force times the sign; the sole is the gait's (heel -0.03, toe 0.05 m); each
    sensor role has its sensor's address. With the right leg turned 0.3 rad at qpos0, its roles'
    values there are the layout's: hip 0.3, knee and ankle 0 (the foot turned with the shank)."""
    plant = attach(HAND, NAME, JOINTS, FEET, SENSORS)
    jmap = plant.map
    assert jmap.sign.tolist() == [1, 1, -1, 1, -1, 1, -1, 1, -1]
    assert np.allclose(jmap.offset, [0, 2 * L, 0, 0, 0, 0, 0, 0, 0], atol=1e-15)
    assert jmap.ctrl_scale.tolist() == [1, -1, 1, -1, 1, -1]
    jmap.apply(plant.data, [1, 2, 3, 4, 5, 6])
    assert plant.data.ctrl.tolist() == [1, -2, 3, -4, 5, -6]
    assert (plant.heel, plant.toe) == pytest.approx((-0.03, 0.05), abs=1e-15)
    assert plant.sensors["imu_quat"] == (6, 4) and plant.sensors["right_torque"] == (22, 3)
    turned = attach(_variant(tmp_path, TURNED), NAME, JOINTS, FEET)
    data = turned.data
    data.qpos[:] = turned.mj.qpos0
    assert np.allclose(turned.map.values(data.qpos)[6:], [TURN, 0, 0], atol=1e-12)
    assert turned.sensors == {}


@pytest.mark.parametrize("case, edits, joints, message", [
    ("missing joint", (), {**JOINTS, "left_hinge1": "l_kne"},
     "articulated_biped_hand.xml: joints: role 'left_hinge1' -> 'l_kne': no joint of that name in the file"),
    ("wrong axis", (('name="l_knee" type="hinge" axis="0 -1 0"', 'name="l_knee" type="hinge" axis="0 0 1"'),),
     JOINTS, "variant.xml: joint 'l_knee' (role left_hinge1): its axis at qpos0 is (0, 0, 1), not +-y"),
    ("link 5 mm too long", (('<body name="r_foot" pos="0.01 0 -0.133">', '<body name="r_foot" pos="0.01 0 -0.138">'),),
     JOINTS, "variant.xml: the right leg's segment 'r_knee' -> 'r_ankle' is 0.143 m long, the declaration's 0.138 m "
             "(tolerance 1e-06 m)"),
    ("foot 10 g heavier", (('<inertial pos="0 0 0" mass="0.003"', '<inertial pos="0 0 0" mass="0.013"'),),
     JOINTS, "variant.xml: the left foot (body 'l_foot') weighs 0.013 kg, the declaration's 0.003 kg "
             "(tolerance 1e-06 kg)"),
    ("root hinge above the hips", (('name="base_pitch" type="hinge" axis="0 -1 0" pos="0 0 -0.05"',
                                    'name="base_pitch" type="hinge" axis="0 -1 0" pos="0 0 0"'),),
     JOINTS, "variant.xml: joint 'base_pitch' (role root_pitch) is not at the hip 'l_hip' (0.05 m away): root_x and "
             "root_z would not be the trunk point's"),
    ("role left out", (), {k: v for k, v in JOINTS.items() if k != "right_hip"},
     "articulated_biped_hand.xml: joints: role 'right_hip' is not mapped"),
    ("joint in no role", (('<site name="imu" pos="0 0 0.02" size="0.005"/>',
                           '<site name="imu" pos="0 0 0.02" size="0.005"/><body name="tail"><joint name="tail"/>'
                           '<inertial pos="0 0 0" mass="0.01" diaginertia="1e-6 1e-6 1e-6"/></body>'),),
     JOINTS, "variant.xml: joint 'tail' is in no role: the floating layout has only the roles' joints"),
    ("body turned out of the plane", (('<site name="imu" pos="0 0 0.02" size="0.005"/>',
                                       '<site name="imu" pos="0 0 0.02" size="0.005"/>'
                                       '<body name="head" euler="0.2 0 0"><geom type="sphere" size="0.01" mass="0" '
                                       'contype="0" conaffinity="0"/></body>'),),
     JOINTS, "variant.xml: body 'head' is turned out of the x-z plane at qpos0: the layout is planar"),
    ("sole turned in its foot", (('<geom name="l_sole" class="sole" pos="0.01 0 0.005"/>',
                                  '<geom name="l_sole" class="sole" pos="0.01 0 0.005" euler="0 0.1 0"/>'),),
     JOINTS, "variant.xml: sole 'l_sole' (left) is turned in its foot's frame"),
    ("a servo, not a motor", (('<motor name="m_l_knee" joint="l_knee"/>',
                               '<position name="m_l_knee" joint="l_knee"/>'),),
     JOINTS, "variant.xml: actuator 'm_l_knee' on joint 'l_knee' (role left_hinge1) is not a motor"),
    ("a driven root", (('<motor name="m_l_hip" joint="l_hip"/>',
                        '<motor name="m_l_hip" joint="l_hip"/><motor name="push" joint="base_x"/>'),),
     JOINTS, "variant.xml: actuator 'push' drives the root joint 'base_x' (role root_x)"),
    ("no motor", (('<motor name="m_r_ankle" joint="r_ankle"/>', ''),),
     JOINTS, "variant.xml: joint 'r_ankle' (role right_hinge0) has 0 actuators: a leg joint has one motor"),
    ("force sensor off the ankle", (('<site name="l_ft" size="0.005"/>',
                                     '<site name="l_ft" pos="0.01 0 0" size="0.005"/>'),),
     JOINTS, "variant.xml: sensor 'l_ft_force' (role left_force) is 0.01 m from the ankle 'l_ankle' "
             "(tolerance 1e-06 m)"),
    ("force sensor on a welded body", (('<site name="l_ft" size="0.005"/>',
                                        '<body name="l_plate"><site name="l_ft" size="0.005"/></body>'),),
     JOINTS, "variant.xml: sensor 'l_ft_force' (role left_force) is at site 'l_ft' on a body welded to 'l_foot'"),
    ("IMU turned out of the plane", (('<site name="imu" pos="0 0 0.02" size="0.005"/>',
                                      '<site name="imu" pos="0 0 0.02" euler="0.2 0 0" size="0.005"/>'),),
     JOINTS, "variant.xml: sensor 'imu_orientation' (role imu_quat) is turned out of the x-z plane at qpos0"),
])
def test_a_bad_file_or_map_is_one_line_naming_it(tmp_path, case, edits, joints, message):
    """Each disagreement is a ValueError of one line naming the file, the role and the user's name
    (and for a length or mass the figure, the declaration's and the tolerance)."""
    path = _variant(tmp_path, *edits) if edits else HAND
    with pytest.raises(ValueError) as error:
        attach(path, NAME, joints, FEET, SENSORS)
    text = str(error.value)
    assert "\n" not in text
    assert text.startswith(message), (case, text)


@pytest.mark.parametrize("feet, sensors, message", [
    ({**FEET, "left": "l_sol"}, SENSORS, "feet: left -> 'l_sol': no geom of that name in the file"),
    ({**FEET, "left": "r_sole"}, SENSORS, "sole 'r_sole' (left) is not on the body of the ankle 'l_ankle'"),
    ({**FEET, "left": "torso"}, SENSORS, "sole 'torso' (left) is not on the body of the ankle 'l_ankle'"),
    ({"left": "l_sole"}, SENSORS, "feet must be {leg: sole geom} for the legs left, right"),
    (FEET, {k: v for k, v in SENSORS.items() if k != "imu_gyro"}, "sensors: role 'imu_gyro' is not mapped"),
    (FEET, {**SENSORS, "imu_gyro": "imu_gyr"}, "sensors: role 'imu_gyro' -> 'imu_gyr': no sensor of that name"),
    (FEET, {**SENSORS, "left_hip_pos": "enc_l_knee"}, "sensor 'enc_l_knee' (role left_hip_pos) is not a jointpos on "
                                                      "joint 'l_hip'"),
    (FEET, {**SENSORS, "imu_quat": "imu_rate"}, "sensor 'imu_rate' (role imu_quat) is not a framequat on body 'torso'"),
    (FEET, {**SENSORS, "right_force": "l_ft_force"}, "sensor 'l_ft_force' (role right_force) is not a force on body "
                                                     "'r_foot'"),
    (FEET, {**SENSORS, "nose": "imu_rate"}, "sensors: no sensor role 'nose' in the floating layout"),
])
def test_a_bad_foot_or_sensor_map_is_one_line_naming_it(feet, sensors, message):
    with pytest.raises(ValueError) as error:
        attach(HAND, NAME, JOINTS, feet, sensors)
    assert "\n" not in str(error.value) and str(error.value).startswith("articulated_biped_hand.xml: " + message), \
        str(error.value)



# The declaration's trunk inertia as the hand-written file has it (a 0.1 m x 0.1 m box of its 0.9 kg)
TRUNK_INERTIA = 0.9 * (0.1 ** 2 + 0.1 ** 2) / 12
# MuJoCo's default contact (its XML reference: solref, solimp, noslip_iterations), the file's friction
DEFAULT_CONTACT = dict(solref=(0.02, 1.0), solimp=(0.9, 0.95, 0.001), noslip_iterations=0, friction=0.6)


def _export(**options):
    """The floating export of the model compiled (runtime/mujoco/floating.py), its trunk given the
    declared box's inertia where the declaration in this checkout gives it none (the export's floor)."""
    mj, data, leg = zm.compile_model(NAME, base="floating", **options)
    trunk = mj.body("trunk").id
    if mj.body_inertia[trunk][1] == zm.INERTIA_FLOOR:
        mj.body_inertia[trunk] = TRUNK_INERTIA
    assert mj.body_inertia[trunk][1] == pytest.approx(TRUNK_INERTIA, rel=1e-12)
    return mj, data, leg


def test_the_hand_written_mass_matrix_and_bias_are_the_floating_exports_after_the_joint_map():
    """At 20 seeded random states of the roles (both feet off the ground: the robot in the air, any
    trunk pitch, any joint angles and rates), the hand-written model's mj_fullM and qfrc_bias,
    mapped to the roles, equal the floating export's (whose joint values are the roles') to 1e-10
    relative."""
    plant = attach(HAND, NAME, JOINTS, FEET)
    mj, data, jmap = plant.mj, plant.data, plant.map
    ref, ref_data, _ = _export()
    at = [ref.joint(role).dofadr[0] for role in jmap.roles]
    assert at == [ref.joint(role).qposadr[0] for role in jmap.roles] == list(range(9))
    rng = np.random.default_rng(31)
    M, M_ref = np.zeros((mj.nv, mj.nv)), np.zeros((ref.nv, ref.nv))
    worst = 0.0
    for _ in range(20):
        values = np.concatenate([[rng.uniform(-0.2, 0.2), rng.uniform(0.4, 0.6)], rng.uniform(-1.0, 1.0, 7)])
        rates = rng.normal(0, 2, 9)
        jmap.set(data, values, rates)
        ref_data.qpos[at], ref_data.qvel[at] = values, rates
        for m, d, full in ((mj, data, M), (ref, ref_data, M_ref)):
            mujoco.mj_forward(m, d)
            mujoco.mj_fullM(m, d, full)
        scale = np.abs(M_ref).max(), np.abs(ref_data.qfrc_bias).max()
        worst = max(worst, np.abs(jmap.matrix(M) - M_ref).max() / scale[0],
                    np.abs(jmap.vector(data.qfrc_bias) - ref_data.qfrc_bias).max() / scale[1])
    assert worst < 1e-10, worst


def _plants(path=HAND, sensors=None, **contact):
    """The attached hand-written file's plant (or the file at ``path``, its ``sensors`` mapped) and
    the floating export's at the walk's start, built as the driver builds them (the same export options)."""
    from zmpkit.runtime import walk
    from zmpkit.runtime.mujoco.chains import start_state
    from zmpkit.runtime.mujoco.plants import Floating
    attached = attach(path, NAME, JOINTS, FEET, sensors)
    opts = walk.walk_options(NAME, controller="mass_aware", dt=zm.TIMESTEP)
    constants = walk.model_rollout(NAME)[1]["constants"]
    q, dq = start_state(NAME, attached.leg, opts)
    export = dict(heel=opts["heel"], toe=opts["toe"], timestep=opts["dt"], **contact)
    return (attached.plant(NAME, attached.leg, q, dq, export, True, constants),
            Floating(NAME, attached.leg, q, dq, export, True, constants), q, dq)


def test_the_attached_plant_reads_and_drives_as_the_floating_exports():
    """At the walk's start both plants read the same (q, dq), put the stance ankle and the hip at the
    same place, and for the same controller forces (seeded random) drive every role with the same
    joint force: the file's ctrl, through its signs, is the export's."""
    mine, theirs, q, dq = _plants()
    for plant in (mine, theirs):
        read = plant.read(q)
        assert np.abs(read[0] - q).max() < 1e-12 and np.abs(read[1] - dq).max() < 1e-12
    assert np.allclose(mine.foot_state(), theirs.foot_state(), rtol=0, atol=1e-12)
    foot = mine.soles()[0][1], theirs.soles()[0][1]
    assert np.allclose(mine.ankle_point(foot[0])[[0, 2]], theirs.ankle_point(foot[1])[[0, 2]], rtol=0, atol=1e-12)
    assert np.allclose(mine.trunk_point()[[0, 2]], theirs.trunk_point()[[0, 2]], rtol=0, atol=1e-12)
    tau = np.random.default_rng(5).normal(0, 1, len(q))
    for plant in (mine, theirs):
        plant.apply(q, tau)
        plant.servo()
    jmap = mine.attached.map
    roles = jmap.roles[3:]
    forces = dict(zip(roles, mine.data.ctrl[jmap.actuators] / jmap.ctrl_scale))
    for role in roles:
        assert forces[role] == pytest.approx(theirs.data.ctrl[theirs.motor[role]], rel=1e-12, abs=1e-15), role


def test_the_attached_plant_steps_as_mujocos_own_mj_step():
    """The attached file's plant steps (it inherits the floating plant's step) as a plain mj_step
    replay of the same file, bit for bit: the tuned contact's Jdot qdot restoration is the export's,
    never a user's file's. (Before: an AttributeError at every attached walk's first step.)"""
    mine, _, q, dq = _plants()
    assert not mine.restores_bias
    tau = np.random.default_rng(5).normal(0, 1, len(q))
    replay = mujoco.MjData(mine.mj)
    replay.qpos[:], replay.qvel[:] = mine.data.qpos, mine.data.qvel
    mine.apply(q, tau)
    for _ in range(5):
        m = mine.step(1)
        replay.ctrl[:] = mine.data.ctrl
        mujoco.mj_step(mine.mj, replay)
        assert m.fz is not None
        np.testing.assert_array_equal(mine.data.qpos, replay.qpos)
        np.testing.assert_array_equal(mine.data.qvel, replay.qvel)
    read = mine.read(q)
    assert np.all(np.isfinite(read[0])) and np.abs(read[0] - q).max() > 0  # it moved


@pytest.mark.slow
def test_the_attached_file_walks_as_the_floating_export_under_the_same_contact():
    """The mass-aware walk, 20 steps asked, on the attached hand-written file (MuJoCo's default
    contact, friction 0.6) and on the floating export given the same contact: the same run, sample
    for sample (the same end, the same centre of pressure and foot pitch to 1e-9). What the run
    reaches is the issue's baseline (a failure is a result): this checkout walks 1 step, then slips
    at 0.445 s."""
    attached = attach(HAND, NAME, JOINTS, FEET, SENSORS)
    mine = zm.simulate(NAME, controller="mass_aware", steps=20, plant=attached)
    again = zm.simulate(NAME, controller="mass_aware", steps=20, plant=attached)  # each walk from MuJoCo's reset
    theirs = zm.simulate(NAME, controller="mass_aware", steps=20, base="floating", **DEFAULT_CONTACT)
    assert np.array_equal(mine.cop, again.cop, equal_nan=True) and mine.event == again.event
    assert mine.event[0] == theirs.event[0] and mine.event[1] == pytest.approx(theirs.event[1], abs=1e-12)
    assert mine.summary["steps"] == theirs.summary["steps"]
    assert mine.options["base"] == "attached"
    for column in ("cop", "delta", "foot_pitch", "x"):
        a, b = np.asarray(mine.columns[column]), np.asarray(theirs.columns[column])
        assert a.shape == b.shape and np.allclose(a, b, rtol=0, atol=1e-9, equal_nan=True), column


def test_a_sensing_walk_of_the_attached_file_reads_as_the_floating_exports():
    """The mass-aware walk, 2 steps asked, sensing at its defaults at 1 kHz (physics at 0.25 ms), on
    the attached hand-written file and on the floating export given the same contact: the file's
    sensors, read by role through its joint map (its -y axes' encoders read with sign -1), give the
    controller the export's readings sample for sample over the first 0.5 s (the measured state, the
    true one and the sole sensor's CoP to 1e-9; measured: the true state first differs by 1e-9 at
    1.3 s, the two files' rounding, and an encoder's count first differs at 2.0 s), and both end
    alike. (Before: an AttributeError at the walk's start.) How far they walk is the robustness
    issue's figure, not this test's: chaotic at the sole's edge (here both slip at 0.526 s; with
    benchmarks/robot_baseline.py's 1 mm margin, the file walks 20 of 20 steps)."""
    walk = dict(controller="mass_aware", steps=2, sensors=zm.Sensors(), control_dt=1e-3)
    mine = zm.simulate(NAME, plant=attach(HAND, NAME, JOINTS, FEET, SENSORS), **walk)
    theirs = zm.simulate(NAME, base="floating", **DEFAULT_CONTACT, **walk)
    assert mine.event == theirs.event and len(mine.t) == len(theirs.t) >= 500, (mine.event, theirs.event)
    assert mine.summary["steps"] == theirs.summary["steps"] and mine.options["sensors"] == zm.Sensors()
    for column in ("q", "dq", "q_true", "cop", "cop_true", "delta", "foot_pitch", "x"):
        a, b = np.asarray(mine.columns[column])[:500], np.asarray(theirs.columns[column])[:500]
        assert a.shape == b.shape and np.allclose(a, b, rtol=0, atol=1e-9, equal_nan=True), column


# The IMU written turned 0.2 rad on the trunk: the trunk's pitch is its reading less the turn
IMU_TURNED = ('<site name="imu" pos="0 0 0.02" size="0.005"/>', '<site name="imu" pos="0 0 0.02" euler="0 0.2 0" '
              'size="0.005"/>')


@pytest.mark.parametrize("edits", [(), (TURNED,), (IMU_TURNED,)], ids=["as written", "thigh turned", "IMU turned"])
def test_the_senses_read_the_roles_values_of_the_files_sensors(tmp_path, edits):
    """At the walk's start the senses of the attached file (the right thigh's zero turned 0.3 rad
    from the layout's, or its IMU turned 0.2 rad on the trunk) give the controller the roles' values:
    the state within the encoders' counts of the true one and of the floating export's senses, the
    servos' trunk pitch the true one and the swing foot's pitch its true one within the counts."""
    from zmpkit.runtime.mujoco.measurement import Sensed
    mine, theirs, q, dq = _plants(_variant(tmp_path, *edits), SENSORS, **DEFAULT_CONTACT)
    spec, period = zm.Sensors(), 1e-3
    counts = 4 * spec.angle_resolution  # q's absolute angles sum up to three joints' counts
    read = {}
    for plant in (mine, theirs):
        reader = Sensed(spec, plant, period)
        reader.start()
        read[plant] = reader.sample(q)[:2], reader.levels()
        assert np.abs(read[plant][0][0] - q).max() < counts
        true = plant.true_levels()
        assert read[plant][1][0] == pytest.approx(true[0], abs=1e-9)
        assert read[plant][1][2] == pytest.approx(true[2], abs=counts)
    assert np.abs(read[mine][0][0] - read[theirs][0][0]).max() < counts


def test_a_sensing_walk_on_a_file_without_its_sensors_is_one_line_naming_the_role():
    """The file attached without a sensor map: a sensing walk says which role the map lacks, in one line."""
    with pytest.raises(ValueError) as error:
        zm.simulate(NAME, controller="mass_aware", steps=1, plant=attach(HAND, NAME, JOINTS, FEET),
                    sensors=zm.Sensors())
    text = str(error.value)
    assert "\n" not in text and text.startswith(
        "option 'sensors': the file articulated_biped_hand.xml's sensor map lacks role 'left_hip_pos'"), text


def test_a_plant_and_a_base_together_are_refused_in_one_line():
    attached = attach(HAND, NAME, JOINTS, FEET)
    with pytest.raises(ValueError, match=r"^options 'base' and 'plant': [^\n]*$"):
        zm.simulate(NAME, plant=attached, base="floating")
    with pytest.raises(ValueError, match=r"^option 'plant': the file articulated_biped_hand.xml steps 0.00025 s, "
                                         r"the walk dt / substeps = 0.0005 s[^\n]*$"):
        zm.simulate(NAME, plant=attached, dt=5e-4)


def _cli(capsys, *argv):
    from zmpkit.runtime import cli
    code = cli.main(["simulate", NAME, "--engine", "mujoco", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("edits, message", [
    ((), None),
    ((('<inertial pos="0 0 0" mass="0.003"', '<inertial pos="0 0 0" mass="0.013"'),),
     "zmpkit: error: variant.xml: the left foot (body 'l_foot') weighs 0.013 kg, the declaration's 0.003 kg"),
    ((('name="l_knee" type="hinge" axis="0 -1 0"', 'name="l_knee" type="hinge" axis="0 0 1"'),),
     "zmpkit: error: variant.xml: joint 'l_knee' (role left_hinge1): its axis at qpos0 is (0, 0, 1), not +-y"),
])
def test_the_cli_refuses_a_bad_file_in_one_line_before_it_walks(tmp_path, capsys, monkeypatch, edits, message):
    """zmpkit simulate --engine mujoco --mjcf FILE --map JSON: the file attached (and checked) before
    the walk; a bad file is one line on stderr, exit 2. (The walk itself is stubbed out here: the
    slow test walks it.)"""
    walked = []
    monkeypatch.setattr(zm, "simulate", lambda name, **options: walked.append(options) or (_ for _ in ()).throw(
        ValueError("stub: the walk")))
    path = _variant(tmp_path, *edits) if edits else HAND
    code, out, err = _cli(capsys, "--mjcf", str(path), "--map", str(MAP))
    assert code == 2 and out == "" and err.count("\n") == 1
    if message is None:
        assert err == "zmpkit: error: stub: the walk\n" and walked[0]["plant"].path == HAND
    else:
        assert err.startswith(message) and not walked


@pytest.mark.parametrize("argv, message", [
    (["--mjcf", str(HAND)], "--mjcf FILE and --map JSON go together"),
    (["--map", str(MAP)], "--mjcf FILE and --map JSON go together"),
    (["--mjcf", str(HAND), "--map", str(HAND)], "--map " + str(HAND) + ": not JSON"),
    (["--mjcf", str(HAND), "--map", str(HAND.with_name("mjcf_recorded.json"))],
     "--map " + str(HAND.with_name("mjcf_recorded.json")) + ": expected an object with keys joints and feet"),
])
def test_the_cli_names_a_bad_mjcf_or_map_option(capsys, argv, message):
    code, _, err = _cli(capsys, *argv)
    assert code == 2 and err.startswith("zmpkit: error: " + message) and err.count("\n") == 1


def test_the_cli_walks_a_robot_file_in_mujoco_only(capsys):
    from zmpkit.runtime import cli
    assert cli.main(["simulate", NAME, "--mjcf", str(HAND), "--map", str(MAP)]) == 2
    assert capsys.readouterr().err == ("zmpkit: error: --mjcf and --map walk a robot file in MuJoCo: give --engine "
                                       "mujoco\n")


@pytest.mark.slow
def test_the_cli_walks_the_hand_written_file(capsys):
    """The CLI walks the attached file and prints its figures: the run the slow walk test checks."""
    code, out, err = _cli(capsys, "--mjcf", str(HAND), "--map", str(MAP), "--controller", "mass_aware",
                          "--steps", "20")
    assert code == 0 and err == ""
    assert re.search(r"^outcome\s+stopped in step 2 of 20 at t = 0\.445 s: slip ", out, re.M), out
    assert re.search(r"^CoP - delta max / RMS / p99 \(without 20 ms after each landing\) \[mm\]\s+0\.1609 / 0\.0398 / "
                     r"0\.0994$", out, re.M), out
