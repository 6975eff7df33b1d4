"""The floating plant's MuJoCo step restores each contact's velocity-product acceleration
(runtime/mujoco/contact_bias.py): MuJoCo's soft contact acts on J qacc alone, so a contact on a
turning leaf body stands off by Jdot qdot / (k d)."""
import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit.runtime.mujoco import contact_bias  # noqa: E402

ARM = 0.4  # m: the hinge above the ball's centre
PENDULUM = f"""<mujoco><option cone="{{cone}}"/><worldbody><geom type="plane" size="1 1 0.1"/>
  <body pos="0 0 {ARM + 0.01 - 1e-5}"><joint name="swing" type="hinge" axis="0 1 0"/>
    <geom type="sphere" size="0.01" pos="0 0 -{ARM}" mass="1"/></body></worldbody></mujoco>"""


@pytest.mark.parametrize("cone, rows", [("pyramidal", 4), ("elliptic", 1)])
def test_a_ball_swinging_through_the_ground_has_its_centripetal_acceleration_taken_off_aref(cone, rows):
    """A ball on a 0.4 m arm turning at 3 rad/s through its lowest point, 10 um in the ground: its
    contact point accelerates up at w^2 (distance to the hinge), which MuJoCo's J qacc leaves out;
    restore_bias takes it off each normal-carrying row's aref (all four of the pyramid's, the
    ellipse's normal row) and leaves the elliptic friction rows as they were."""
    mj = mujoco.MjModel.from_xml_string(PENDULUM.format(cone=cone))
    data = mujoco.MjData(mj)
    w = 3.0
    data.qvel[0] = w
    mujoco.mj_step1(mj, data)
    assert data.ncon == 1
    contact = data.contact[0]
    before = data.efc_aref[:data.nefc].copy()
    contact_bias.restore_bias(mj, data)
    lever = mj.body_pos[1][2] - contact.pos[2]
    expected = before.copy()
    expected[:rows] -= w ** 2 * lever
    np.testing.assert_allclose(data.efc_aref[:data.nefc], expected, rtol=0, atol=1e-9)
    assert w ** 2 * lever > 3.0  # a shift of the rows by far more than the tolerance


def test_a_still_contact_is_left_as_mujoco_makes_it():
    """With nothing moving Jdot qdot is 0: the step is MuJoCo's mj_step, bit for bit."""
    mj = mujoco.MjModel.from_xml_string(PENDULUM.format(cone="pyramidal"))
    ours, theirs = mujoco.MjData(mj), mujoco.MjData(mj)
    for _ in range(5):
        contact_bias.step(mj, ours)
        mujoco.mj_step(mj, theirs)
    np.testing.assert_array_equal(ours.qpos, theirs.qpos)
    np.testing.assert_array_equal(ours.qvel, theirs.qvel)
