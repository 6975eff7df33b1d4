"""The MJCF export stands up (issue 33): every exported walking model carries the keyframe
``stance`` at the MuJoCo driver's start and its declared coordinate limits as joint ranges; reset to
the keyframe it stands 1 s under a gravity-compensating hold, and dropped it keeps its limits."""
from types import SimpleNamespace

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import cli, mujoco as zm, walk  # noqa: E402

MODELS = runtime.manifest()["models"]
WALKING = sorted(n for n, e in MODELS.items() if e["rollout"] is not None and "error" not in e["mjcf"])
LIMITED = [n for n in WALKING if any(c["limits"] for c in MODELS[n]["coordinates"])]
# m: how far a limit (as stiff as the contact, timeconst 2 ms) gives way when the dropped trunk hits it
# at ~1.8 m/s (v * timeconst = 3.6 mm, less with damping: the prismatic leg's slide 2.0 mm measured)
GIVE = 3e-3


def _at_keyframe(name, text=None):
    mj = mujoco.MjModel.from_xml_string(zm.model(name) if text is None else text)
    data = mujoco.MjData(mj)
    mujoco.mj_resetDataKeyframe(mj, data, mj.key("stance").id)
    mujoco.mj_forward(mj, data)
    return mj, data


def _warnings(data):
    return {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning) if w.number}


def _sole_bottoms(mj, data):
    """The lowest corner of each sole box [m above the floor]."""
    out = []
    for g in range(mj.ngeom):
        if mj.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * mj.geom_size[g]
            out.append((data.geom_xpos[g] + corners @ data.geom_xmat[g].reshape(3, 3).T)[:, 2].min())
    return out


def test_every_walking_model_with_a_chain_is_exported():
    assert WALKING and LIMITED  # the shipped manifest has both (a telescopic leg declares its length's range)


@pytest.mark.parametrize("name", WALKING)
def test_the_keyframe_is_the_drivers_start(name):
    """The keyframe puts the trunk where the walk begins, (x0, y0) of the rollout's defaults above
    the ankle, at rest (vx0 = vy0 = 0), the sole on the floor (and a biped's swing sole beside it, a
    step behind): the state set_state writes for the driver's start."""
    mj, data = _at_keyframe(name)
    opts = walk.walk_options(name)
    ankle, trunk = data.xpos[mj.body("foot").id], data.site_xpos[mj.site("trunk").id]
    assert trunk[[0, 2]] - ankle[[0, 2]] == pytest.approx([opts["x0"], opts["y0"]], abs=1e-9)
    assert np.all(data.qvel == 0) and (opts["vx0"], opts["vy0"]) == (0.0, 0.0)
    assert min(_sole_bottoms(mj, data)) == pytest.approx(0.0, abs=1e-9)
    leg = runtime.load(name)
    q, dq = zm.start_state(name, leg, opts)
    fresh = mujoco.MjData(mj)
    zm.set_state(mj, fresh, leg, q, dq)
    assert fresh.qpos.tolist() == data.qpos.tolist() and fresh.qvel.tolist() == data.qvel.tolist()
    if name.endswith("biped"):
        swing = data.xpos[mj.body("swing_foot").id]
        assert swing[[0, 2]] - ankle[[0, 2]] == pytest.approx([-opts["step_length"], 0.0], abs=1e-9)


@pytest.mark.parametrize("name", WALKING)
def test_at_its_keyframe_the_export_stands_1_s_under_a_gravity_compensating_hold(name):
    """mj_resetDataKeyframe, then 1 s of MuJoCo with every joint but the foot's held by
    qfrc_applied = qfrc_bias at each step (MuJoCo's own gravity and Coriolis forces: the
    inverse-dynamics hold at rest), the foot free on the floor, sunk into contact equilibrium first
    as the driver starts (settle: dropped onto an unloaded contact, the 1 g foot of a massless leg
    spins under the hold's torques). No warning (no NaN or huge QACC), the trunk within 2 mm of its
    start, no contact deeper than 1 mm and no sole below the floor by more."""
    mj, data = _at_keyframe(name)
    held = [j for j in range(mj.njnt) if mj.joint(j).name not in zm.BASE]
    dofs = mj.jnt_dofadr[held]
    trunk = mj.site("trunk").id
    start = data.site_xpos[trunk].copy()
    data.qfrc_applied[dofs] = data.qfrc_bias[dofs]
    zm.settle(mj, data)  # as the driver starts: the foot sunk into contact equilibrium under the hold, not dropped
    drift = deepest = 0.0
    lowest = np.inf
    for _ in range(round(1.0 / mj.opt.timestep)):
        mujoco.mj_step1(mj, data)
        data.qfrc_applied[dofs] = data.qfrc_bias[dofs]  # this step's, of its state (mj_step1)
        mujoco.mj_step2(mj, data)
        drift = max(drift, np.abs(data.site_xpos[trunk] - start).max())
        deepest = min([deepest] + [data.contact[i].dist for i in range(data.ncon)])
        lowest = min([lowest] + _sole_bottoms(mj, data))
    assert _warnings(data) == {} and np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert drift < 2e-3, drift
    assert deepest >= -1e-3 and lowest >= -1e-3, (deepest, lowest)
    assert data.ncon > 0  # it stands on the floor, not held in the air


@pytest.mark.parametrize("name", LIMITED)
def test_dropped_from_its_keyframe_with_no_joint_force_every_coordinate_keeps_its_declared_limits(name):
    """Without any joint force the robot falls from the keyframe (a telescopic leg collapses under the
    trunk, or a swinging one is flung out): MuJoCo's joint limits, from the manifest's coordinate
    limits, keep every coordinate zmpkit reads back within them (to GIVE), one of them reached, with no NaN
    or warning."""
    mj, data = _at_keyframe(name)
    leg = runtime.load(name)
    limits = np.array(list(leg.limits.values()))
    q = np.array(walk.walk_options(name)["q_guess"], float)
    low, high = np.full(len(q), np.inf), np.full(len(q), -np.inf)
    with zm.engine.warnings_kept([]) as warned:
        for _ in range(round(0.5 / mj.opt.timestep)):
            mujoco.mj_step(mj, data)
            q, _ = zm.read_state(data, leg, q)
            low, high = np.minimum(low, q), np.maximum(high, q)
    assert warned == [] and _warnings(data) == {} and np.all(np.isfinite(q))
    bounded = np.isfinite(limits).all(axis=1)
    assert np.all(low[bounded] >= limits[bounded, 0] - GIVE) and np.all(high[bounded] <= limits[bounded, 1] + GIVE), \
        (low, high, limits)
    assert np.any(np.isclose(low, limits[:, 0], atol=GIVE) | np.isclose(high, limits[:, 1], atol=GIVE))  # one reached


@pytest.mark.parametrize("name", WALKING)
def test_only_joints_of_limited_coordinates_are_limited(name):
    """A joint is limited where its value moves with a coordinate that declares limits: in the
    shipped chains each such joint is that coordinate itself (a telescopic leg's length), its range
    the declared one in metres; every other joint (angles, share slides, the feet's) is free."""
    mj = mujoco.MjModel.from_xml_string(zm.model(name))
    coordinates = MODELS[name]["coordinates"]
    joints = MODELS[name]["mjcf"]["joints"]
    leg = runtime.load(name)
    n = len(coordinates)
    J = leg.joint_jacobian(np.zeros(n)).reshape(n, n)
    for j in range(mj.njnt):
        jname = mj.joint(j).name
        expected = None
        if jname in joints:
            used = np.flatnonzero(J[joints.index(jname)])
            if all(coordinates[i]["limits"] for i in used):
                (i,) = used  # the shipped models' limited joints are one coordinate each
                expected = coordinates[i]["limits"]
        assert bool(mj.jnt_limited[j]) == (expected is not None), jname
        if expected is not None:
            assert mj.jnt_range[j].tolist() == expected


def _leg(limits, joint_map, jacobian):
    return SimpleNamespace(limits=dict(zip("ab", limits)), joint_map=lambda q: np.array(joint_map(*q)),
                           joint_jacobian=lambda q: np.array(jacobian(*q), float).ravel())


def test_a_joints_range_is_the_image_of_the_coordinates_limits_where_its_value_is_affine_in_them():
    """MuJoCo limits joints, zmpkit declares coordinates: a joint moving with limited coordinates only,
    affinely, ranges over their box's image (a relative angle b - a: [low_b - high_a, high_b - low_a]);
    one moving with an unlimited coordinate, or not affinely, gets none."""
    inf = np.inf
    leg = _leg([(-0.5, 0.5), (0.1, 0.3)], lambda a, b: (a, b - a), lambda a, b: ((1, 0), (-1, 1)))
    assert zm.mjcf.joint_ranges(leg, ["hinge0", "hinge1"], np.array([0.2, 0.2])) == [(-0.5, 0.5), (0.1 - 0.5, 0.3 + 0.5)]
    free = _leg([(-inf, inf), (0.1, 0.3)], lambda a, b: (a, b - a), lambda a, b: ((1, 0), (-1, 1)))
    assert zm.mjcf.joint_ranges(free, ["hinge0", "hinge1"], np.array([0.2, 0.2])) == [None, None]
    square = _leg([(-0.5, 0.5), (0.1, 0.3)], lambda a, b: (a, b ** 2), lambda a, b: ((1, 0), (0, 2 * b)))
    assert zm.mjcf.joint_ranges(square, ["hinge0", "slide0"], np.array([0.2, 0.2])) == [(-0.5, 0.5), None]


def test_a_stance_given_is_the_keyframe_and_a_default_start_out_of_reach_is_one_line():
    """model(stance=(q, dq)) writes that state (the drivers pass their start); with parameters that
    put the default start out of reach the export says so in one line; a bad stance is named."""
    leg = runtime.load("articulated")
    q, dq = np.array([0.4, -0.3]), np.array([0.1, -0.2])
    mj, data = _at_keyframe("articulated", zm.model("articulated", stance=(q, dq)))
    fresh = mujoco.MjData(mj)
    zm.set_state(mj, fresh, leg, q, dq)
    assert data.qpos.tolist() == fresh.qpos.tolist() and data.qvel.tolist() == fresh.qvel.tolist()
    with pytest.raises(ValueError) as error:
        zm.model("articulated", l=0.1)  # two 0.1 m links cannot hold the trunk 0.24 m up
    assert "\n" not in str(error.value) and "no keyframe" in str(error.value) and "stance" in str(error.value)
    with pytest.raises(ValueError) as error:
        zm.model("articulated", stance=([0.1], [0.0, 0.0]))
    assert "\n" not in str(error.value) and "'stance q'" in str(error.value)


def test_export_mjcf_prints_the_keyframe_and_the_ranges(capsys):
    assert cli.main(["export-mjcf", "prismatic"]) == 0
    out = capsys.readouterr().out
    assert out == zm.model("prismatic") and '<key name="stance"' in out and 'range="0.2 0.4"' in out
