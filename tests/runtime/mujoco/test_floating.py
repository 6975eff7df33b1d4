"""The floating-base export (issue 31): its layout (/work/prompts/floating.md), and its dynamics
equal to the declaration's after the joint map (the issue's first bullet of "What it must show")."""
import re

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import cli, mujoco as zm, walk  # noqa: E402
from zmpkit.runtime.mujoco import floating, legs as legs_module  # noqa: E402
from zmpkit.runtime.mujoco.engine import warnings_kept  # noqa: E402
from zmpkit.runtime.mujoco.floating_map import LEGS  # noqa: E402

MODELS = runtime.manifest()["models"]
EXPORTED = sorted(n for n, e in MODELS.items() if "error" not in e["mjcf"])
BIPEDS = sorted(n for n in EXPORTED if MODELS[n]["mjcf"]["foot"] is not None)
HELD = [n for n in EXPORTED if floating.holds(n) is None]  # the chains the floating layout builds


def _names(mj, kind):
    return [mujoco.mj_id2name(mj, kind, i) for i in range({mujoco.mjtObj.mjOBJ_JOINT: mj.njnt,
                                                           mujoco.mjtObj.mjOBJ_BODY: mj.nbody,
                                                           mujoco.mjtObj.mjOBJ_ACTUATOR: mj.nu}[kind])]


def test_the_shipped_manifest_has_bipeds_and_legs_to_export():
    assert len(BIPEDS) == 2 and set(EXPORTED) - set(BIPEDS)


def test_a_model_is_exported_on_the_floating_base_where_its_layout_holds_the_chain_else_stance_rooted():
    """The default base is the robot where the floating layout builds the chain (every shipped model),
    the stance-rooted tree where it does not (a leg segment welded to the one below, as a new geometry's
    trunk offset may be), and asking for the floating base there is the one line naming the segment."""
    for name in EXPORTED:
        reason = floating.holds(name)
        assert zm.model(name) == zm.model(name, base="stance" if reason else "floating")
        if reason:
            with pytest.raises(ValueError, match=f"^{re.escape(reason)}$"):
                zm.model(name, base="floating")


@pytest.mark.parametrize("name", HELD)
def test_the_floating_layout_names_its_root_legs_feet_and_motors(name):
    """floating.md: trunk on root_x, root_z, root_pitch; per leg {L}_hip and {L}_{j} for each joint j
    of the chain's stance part; {L}_foot with {L}_sole; a motor per leg joint, none on the root."""
    mj, _, _ = zm.compile_model(name, base="floating")
    chain = MODELS[name]["mjcf"]
    n_stance = (chain["trunk_frame"] + 1) // 2
    stance_joints = [j for j in chain["joints"] if int(j[-1]) < n_stance]
    legs = LEGS if name in BIPEDS else LEGS[:1]
    joints = set(_names(mj, mujoco.mjtObj.mjOBJ_JOINT))
    motors = set(_names(mj, mujoco.mjtObj.mjOBJ_ACTUATOR))
    expected = {f"{leg}_{j}" for leg in legs for j in ["hip", *stance_joints]}
    assert expected <= joints and {"root_x", "root_z", "root_pitch"} <= joints
    assert motors == expected
    bodies = _names(mj, mujoco.mjtObj.mjOBJ_BODY)
    assert bodies[1] == "trunk" and mj.body_parentid[1] == 0 and mj.site("trunk").bodyid[0] == 1
    for leg in legs:
        assert mj.geom(f"{leg}_sole").bodyid[0] == mj.body(f"{leg}_foot").id


def _declared_masses_only(mj):
    """The compiled model with MuJoCo's fillers taken out (FILLER_MASS on a body that declares none,
    INERTIA_FLOOR on a point mass): what is left is the declaration's, to be compared at 1e-10."""
    mj.body_mass[mj.body_mass == zm.FILLER_MASS] = 0.0
    mj.body_inertia[mj.body_inertia == zm.INERTIA_FLOOR] = 0.0
    return mj


@pytest.mark.parametrize("stance", LEGS)
@pytest.mark.parametrize("name", BIPEDS)
def test_the_floating_dynamics_are_the_declarations_after_the_joint_map(name, stance):
    """At seeded random states about the walk's start, the stance foot held (its acceleration zero),
    the trunk upright and the swing foot level: tau = J^T (M qacc + qfrc_bias), J the joint map's
    Jacobian, equals the declaration's inverse dynamics to 1e-10 relative, for either stance leg."""
    mj, data, leg = zm.compile_model(name, base="floating")
    _declared_masses_only(mj)
    mapping = floating.floating_map(mj, leg)
    q0, _ = zm.start_state(name, leg, walk.walk_options(name))
    rng = np.random.default_rng(31)
    for _ in range(5):
        q = q0 + rng.uniform(-0.2, 0.2, len(q0)) * np.maximum(np.abs(q0), 0.3)
        dq, ddq = rng.normal(0, 1.0, len(q0)), rng.normal(0, 5.0, len(q0))
        qpos, qvel, qacc = mapping.motion(q, dq, ddq, stance, planted=0.37)
        data.qpos[:], data.qvel[:] = qpos, qvel
        with warnings_kept([]):  # the fillers taken out, MuJoCo warns of a singular M (its qacc unused)
            mujoco.mj_forward(mj, data)
        M = np.zeros((mj.nv, mj.nv))
        mujoco.mj_fullM(mj, data, M)
        J = mapping.jacobian(q, stance)
        tau = J.T @ (M @ qacc + data.qfrc_bias)
        expected = np.asarray(leg.inverse_dynamics(q, dq, ddq), float)
        assert np.abs(tau - expected).max() <= 1e-10 * np.abs(expected).max(), (tau, expected)


@pytest.mark.parametrize("stance", LEGS)
@pytest.mark.parametrize("name", BIPEDS)
def test_the_joint_map_reads_back_the_state_it_wrote(name, stance):
    """map then read: (q, dq) again, in the stance foot's frame, for either stance leg."""
    mj, data, leg = zm.compile_model(name, base="floating")
    mapping = floating.floating_map(mj, leg)
    q0, _ = zm.start_state(name, leg, walk.walk_options(name))
    rng = np.random.default_rng(7)
    q, dq = q0 + rng.uniform(-0.1, 0.1, len(q0)), rng.normal(0, 1.0, len(q0))
    qpos, qvel, _ = mapping.motion(q, dq, np.zeros(len(q)), stance, planted=-0.2)
    back = mapping.read(qpos, qvel, stance, q0)
    assert np.abs(back[0] - q).max() < 1e-12 and np.abs(back[1] - dq).max() < 1e-12


@pytest.mark.parametrize("name", BIPEDS)
def test_at_the_keyframe_the_left_foot_is_flat_at_0_and_the_right_level_a_step_behind(name):
    mj, data, _ = zm.compile_model(name, base="floating")
    mujoco.mj_resetDataKeyframe(mj, data, mj.key("stance").id)
    mujoco.mj_forward(mj, data)
    opts = walk.walk_options(name)
    left, right = (data.xpos[mj.body(f"{leg}_foot").id] for leg in LEGS)
    trunk = data.site_xpos[mj.site("trunk").id]
    assert left[[0, 2]] == pytest.approx([0.0, 0.0], abs=1e-12)
    assert right[[0, 2]] - left[[0, 2]] == pytest.approx([-opts["step_length"], 0.0], abs=1e-9)
    assert trunk[[0, 2]] - left[[0, 2]] == pytest.approx([opts["x0"], opts["y0"]], abs=1e-9)
    for leg in LEGS:
        assert zm.pitch(data, mj.body(f"{leg}_foot").id) == pytest.approx(0.0, abs=1e-12)


def test_a_swing_part_that_is_not_the_stance_parts_mirror_is_refused_in_one_line():
    entry = MODELS["articulated_biped"]["mjcf"]
    leg = runtime.load("articulated_biped")
    geometry = [np.array(np.atleast_1d(v), float) for v in leg.mjcf_geometry()]
    geometry[1][2] *= 1.01  # the swing thigh longer
    with pytest.raises(ValueError, match=r"^model 'articulated_biped': swing segment 2 is not the mirror "
                                         r"of stance segment 1 [^\n]*$"):
        legs_module.legs("articulated_biped", entry, geometry)
    geometry[1][2] /= 1.01
    geometry[2][4] += 1e-3  # the swing shank heavier
    with pytest.raises(ValueError, match="swing segment 3 is not the mirror of stance segment 0"):
        legs_module.legs("articulated_biped", entry, geometry)


def test_an_unknown_base_is_refused_in_one_line():
    with pytest.raises(ValueError, match="base"):
        zm.model("articulated_biped", base="hanging")


def test_the_robot_is_the_default_plant_and_the_stance_rooted_tree_is_asked_for(capsys):
    """The floating robot is the default of model, compile_model, export-mjcf and simulate (issue
    31); base="stance" is the model-exact tree, given explicitly."""
    text = zm.model("articulated_biped")
    assert text == zm.model("articulated_biped", base="floating") != zm.model("articulated_biped", base="stance")
    joints = set(_names(zm.compile_model("articulated_biped")[0], mujoco.mjtObj.mjOBJ_JOINT))
    assert {"root_x", "root_z", "root_pitch"} <= joints and not {"foot_x", "swing_ankle"} & joints
    assert {"foot_x", "swing_ankle"} <= set(_names(zm.compile_model("articulated_biped", base="stance")[0],
                                                   mujoco.mjtObj.mjOBJ_JOINT))
    assert cli.main(["export-mjcf", "articulated_biped"]) == 0 and capsys.readouterr().out == text
    assert zm.simulate("articulated_biped", steps=1, contact="stiff").options["base"] == "floating"
