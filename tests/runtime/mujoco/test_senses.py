"""Issue 31, the robot's senses at its own rate: the MJCF's sensors, the sensor models, the control
rate, and a walk whose controller sees only what they measure."""
import math
import re

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402
from zmpkit.runtime.mujoco import mjcf, mjcf_sensors, sensors  # noqa: E402
from zmpkit.runtime.mujoco.control_rate import control_substeps  # noqa: E402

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
    mj, _, _ = zm.compile_model(name)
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
    monkeypatch.setattr(mjcf, "add_sensors", lambda root, feet: root)
    assert "<sensor" not in zm.model("articulated_biped")
    without = zm.simulate("articulated_biped", steps=1, margin=1e-3)
    assert with_sensors.event is None and with_sensors.steps == 1
    assert list(with_sensors.columns) == list(without.columns)
    for key, column in with_sensors.columns.items():
        assert np.array_equal(column, without.columns[key], equal_nan=True), key
