"""Any user's MJCF (issue 31): the articulated biped written by hand (tests/support/fixtures/
articulated_biped_hand.xml, its own body layout, names and axis signs) attached as the model's
plant. Its dynamics agree with the declaration's after the joint map; a bad file or map is one line
naming what is wrong."""
import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit.runtime.mujoco.attach import attach  # noqa: E402
from support.paths import ROOT  # noqa: E402

HAND = ROOT / "tests" / "support" / "fixtures" / "articulated_biped_hand.xml"
NAME = "articulated_biped"
JOINTS = dict(root_x="base_x", root_z="base_z", root_pitch="base_pitch", left_hip="l_hip", left_hinge1="l_knee",
              left_hinge0="l_ankle", right_hip="r_hip", right_hinge1="r_knee", right_hinge0="r_ankle")
FEET = dict(left="l_sole", right="r_sole")
SENSORS = {"left_hip_pos": "enc_l_hip", "left_hinge1_pos": "enc_l_knee", "left_hinge0_pos": "enc_l_ankle",
           "right_hip_pos": "enc_r_hip", "right_hinge1_pos": "enc_r_knee", "right_hinge0_pos": "enc_r_ankle",
           "imu_quat": "imu_orientation", "imu_gyro": "imu_rate", "left_force": "l_ft_force",
           "left_torque": "l_ft_torque", "right_force": "r_ft_force", "right_torque": "r_ft_torque"}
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
        assert np.allclose(jmap.values(data), values, rtol=0, atol=1e-14)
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
    assert np.allclose(turned.map.values(data)[6:], [TURN, 0, 0], atol=1e-12)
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

