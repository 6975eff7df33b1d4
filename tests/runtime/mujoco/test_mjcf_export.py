"""The stance-rooted MJCF export (base="stance") stands up (issue 33): every exported walking model carries the keyframe
``stance`` at the MuJoCo driver's start and its declared coordinate limits as joint ranges; reset to
the keyframe it stands 1 s under a gravity-compensating hold, and dropped it keeps its limits."""
import json
import warnings
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import cli, mujoco as zm, walk  # noqa: E402
from support import record_mjcf  # noqa: E402
from support.mujoco_patch import everywhere  # noqa: E402

MODELS = runtime.manifest()["models"]
WALKING = sorted(n for n, e in MODELS.items() if e["rollout"] is not None and "error" not in e["mjcf"])
LIMITED = [n for n in WALKING if any(c["limits"] for c in MODELS[n]["coordinates"])]
# How far a limit (the contact's timeconst tc = 2 ms, MuJoCo's hardest impedance) gives way when the
# dropped robot runs into it, per coordinate unit. m: the trunk hits it at ~1.8 m/s, v tc = 3.6 mm
# (the prismatic leg's slide 2.0 mm measured). rad: a two-link leg's knee folds into it at ~13 rad/s,
# v tc = 26 mrad (a relative knee alone 11 mrad measured, the critically damped stop's v tc / e); where
# two limits lock the leg they carry the trunk's weight together through almost massless links,
# and MuJoCo, which softens each limit by its own light row, lets the pair sag ~1.5 v tc (the
# articulated leg's two absolute angles 33 and 38 mrad measured): 2 v tc
GIVE = {"m": 3e-3, "rad": 2 * 13.0 * 2e-3}
EXPORTED = sorted(n for n, e in MODELS.items() if "error" not in e["mjcf"])
RECORDED_CASES = record_mjcf.cases(MODELS)
RECORDED_NOW = sorted(set(RECORDED_CASES) & set(json.loads(record_mjcf.RECORDED.read_text())["cases"]))
# a model declared after the recording (one file added) has no record: reported, not failed; its export
# is still checked against its declaration (test_the_compiled_bodies_weigh_sit_and_move_as_the_manifest_declares)
UNRECORDED = sorted({RECORDED_CASES[c][0] for c in set(RECORDED_CASES) - set(RECORDED_NOW)})
if UNRECORDED:
    warnings.warn(f"no recorded MJCF arrays for {', '.join(UNRECORDED)} (tests/support/fixtures/mjcf_recorded.json): "
                  "checked against the declaration only")


def _at_keyframe(name, text=None):
    mj = mujoco.MjModel.from_xml_string(zm.model(name, base="stance") if text is None else text)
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
    start, no contact deeper than 1 mm and no sole below the floor by more: on the stiff contact (on
    MuJoCo's default one the 1 g feet of the massless legs sink far deeper)."""
    mj, data = _at_keyframe(name, zm.model(name, base="stance", contact="stiff"))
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


def _dropped(mj, data, leg, q, seconds=0.5, T=None):
    """(lowest, highest) of each coordinate zmpkit reads back over ``seconds`` of MuJoCo from
    ``data``'s state with no joint force, and the warnings MuJoCo gave. ``T``: the coordinates are
    T^-1 of the model's own, which read_state (the compiled model's joint_state) reads back."""
    T = np.eye(len(q)) if T is None else T
    low, high = np.full(len(q), np.inf), np.full(len(q), -np.inf)
    with zm.engine.warnings_kept([]) as warned:
        for _ in range(round(seconds / mj.opt.timestep)):
            mujoco.mj_step(mj, data)
            q = np.linalg.solve(T, zm.read_state(data, leg, T @ q)[0])
            low, high = np.minimum(low, q), np.maximum(high, q)
    assert np.all(np.isfinite(q))
    return low, high, list(warned) + [w for w, n in _warnings(data).items() if n]


def _assert_within_limits(low, high, limits, units):
    """Every limited coordinate within its limits to its unit's GIVE, and one of them reached."""
    limits = np.array(limits, float)
    give = np.array([GIVE[u] for u in units])
    bounded = np.isfinite(limits).all(axis=1)
    assert np.all(low[bounded] >= limits[bounded, 0] - give[bounded]), (low, limits)
    assert np.all(high[bounded] <= limits[bounded, 1] + give[bounded]), (high, limits)
    assert np.any((low <= limits[:, 0] + give) | (high >= limits[:, 1] - give))  # one reached


@pytest.mark.parametrize("name", LIMITED)
def test_dropped_from_its_keyframe_with_no_joint_force_every_coordinate_keeps_its_declared_limits(name):
    """Without any joint force the robot falls from the keyframe (a telescopic leg collapses under the
    trunk, a two-link leg folds, or a swinging one is flung out): MuJoCo's limits, from the manifest's
    coordinate limits, keep every coordinate zmpkit reads back within them (to its unit's GIVE), one
    of them reached, with no NaN or warning."""
    mj, data = _at_keyframe(name)
    leg = runtime.load(name)
    low, high, warned = _dropped(mj, data, leg, np.array(walk.walk_options(name)["q_guess"], float))
    assert warned == []
    _assert_within_limits(low, high, list(leg.limits.values()), [c["unit"] for c in MODELS[name]["coordinates"]])


class _Declared:
    """The shipped articulated leg (absolute angles theta1, theta2) as a declaration with ``limits``
    would load, in coordinates q = T^-1 theta (T = identity: its own; T = ((1, 0), (1, 1)): theta1
    and the relative knee kappa = theta2 - theta1, relative_leg's parametrisation): the same MuJoCo
    chain, its joint map and Jacobian through theta = T q."""

    def __init__(self, limits, T):
        self.real, self.limits, self.T = runtime.load("articulated"), limits, np.array(T, float)

    def __getattr__(self, key):
        return getattr(self.real, key)

    def joint_map(self, q):
        return self.real.joint_map(self.T @ q)

    def joint_jacobian(self, q):
        return (self.real.joint_jacobian(self.T @ q).reshape(2, 2) @ self.T).ravel()


@pytest.mark.parametrize("limits, T", [
    ({"theta1": (-0.2, 1.6), "theta2": (-1.6, 0.3)}, ((1, 0), (0, 1))),  # absolute: theta2 by a fixed tendon
    ({"theta1": (-0.2, 1.6), "kappa": (-2.5, -0.05)}, ((1, 0), (1, 1)))],  # relative knee: a hinge's range
    ids=["absolute", "relative"])
def test_a_two_link_leg_dropped_keeps_each_declared_angle_within_its_limits_absolute_or_relative(
        monkeypatch, limits, T):
    """A hinge limits a relative angle: an absolute thigh angle is held by a fixed tendon over the
    hinges (its row of the inverse joint map), a relative knee by its hinge's range; from the
    keyframe (MuJoCo's qpos0 there, so the limits are as stiff as at the stance) the leg folds with
    no joint force and each coordinate stays within its limits to GIVE (once 0.12 rad beyond with
    qpos0 straight, the knee's inverse inertia there 120x; the absolute angles' image box let theta2
    out of its own range)."""
    leg = _Declared(limits, T)
    everywhere(monkeypatch, "load", lambda name, **params: leg)
    theta, dtheta = zm.start_state("articulated", leg.real, walk.walk_options("articulated"))
    q = np.linalg.solve(leg.T, theta)
    mj, data = _at_keyframe("articulated", zm.model("articulated", base="stance", stance=(q, np.linalg.solve(leg.T, dtheta))))
    assert mj.ntendon == (1 if T[1][0] == 0 else 0)
    assert mj.qpos0.tolist() == mj.key("stance").qpos.tolist()  # MuJoCo's reference pose: the keyframe's
    low, high, warned = _dropped(mj, data, leg, q, T=leg.T)
    assert warned == []
    _assert_within_limits(low, high, list(limits.values()), ["rad", "rad"])


@pytest.mark.parametrize("name", WALKING)
def test_each_limited_coordinate_and_nothing_else_is_limited_in_mujoco(name):
    """One MuJoCo limit per limited coordinate, none for any other: a fixed tendon limit_COORDINATE,
    or the range of a joint whose value is that coordinate's alone (in the shipped chains a telescopic
    leg's length, its range the declared one in metres), the joint's values at the coordinate's
    limits; every other joint (angles, share slides, the feet's) is free."""
    mj = mujoco.MjModel.from_xml_string(zm.model(name, base="stance"))
    leg, chain = runtime.load(name), MODELS[name]["mjcf"]["joints"]
    limited = [c["name"] for c in MODELS[name]["coordinates"] if c["limits"]]
    ranged = {mj.joint(j).name: mj.jnt_range[j].tolist() for j in range(mj.njnt) if mj.jnt_limited[j]}
    tendons = [mj.tendon(t).name.removeprefix("limit_") for t in range(mj.ntendon) if mj.tendon_limited[t]]
    assert len(ranged) + len(tendons) == len(limited) and set(tendons) <= set(limited) and set(ranged) <= set(chain)
    q = np.array(walk.walk_options(name)["q_guess"], float) if MODELS[name]["rollout"] else np.zeros(len(leg.limits))
    for coordinate in sorted(set(limited) - set(tendons)):
        i = list(leg.limits).index(coordinate)
        at = [leg.joint_map(np.where(np.arange(len(q)) == i, bound, q)) for bound in leg.limits[coordinate]]
        (joint,) = [j for j, r in ranged.items() if sorted(float(s[chain.index(j)]) for s in at) == pytest.approx(r)]
        del ranged[joint]  # one joint per coordinate


def _leg(limits, joint_map, jacobian):
    return SimpleNamespace(limits=dict(zip("ab", limits)), joint_map=lambda q: np.array(joint_map(*q), float),
                           joint_jacobian=lambda q: np.array(jacobian(*q), float).ravel())


def test_a_coordinate_is_limited_by_its_joints_range_or_by_a_fixed_tendon_of_its_row_of_the_inverse_map():
    """q = J^-1 (s - s0) where the joint map is affine: a coordinate that is one joint's value (its row
    one entry c) gets that joint's range, s = q / c + s0; any other a fixed tendon of its row, the
    range shifted by row . s0 (an absolute thigh b over hinges (a, b - a): b = hinge0 + hinge1); an
    unlimited coordinate, or one whose row differs across the limits' box (not affine), neither."""
    inf = np.inf
    absolute = _leg([(-0.5, 0.5), (0.1, 0.3)], lambda a, b: (a, b - a), lambda a, b: ((1, 0), (-1, 1)))
    assert zm.mjcf.coordinate_limits(absolute, ["hinge0", "hinge1"], np.array([0.2, 0.2])) == (
        [(-0.5, 0.5), None], [("b", {"hinge0": 1.0, "hinge1": 1.0}, (0.1, 0.3))])
    relative = _leg([(-0.5, 0.5), (0.1, 0.3)], lambda a, b: (a, b), lambda a, b: ((1, 0), (0, 1)))
    assert zm.mjcf.coordinate_limits(relative, ["hinge0", "hinge1"], np.array([0.2, 0.2])) == (
        [(-0.5, 0.5), (0.1, 0.3)], [])
    shifted = _leg([(-0.5, 0.5), (0.1, 0.3)], lambda a, b: (2 * a + 0.1, b - a - 0.05),
                   lambda a, b: ((2, 0), (-1, 1)))  # a = (slide0 - 0.1) / 2, b = slide0 / 2 + hinge1 (- 0.05 + 0.05)
    ranges, tendons = zm.mjcf.coordinate_limits(shifted, ["slide0", "hinge1"], np.array([0.2, 0.2]))
    assert ranges == [(-0.9, 1.1), None] and len(tendons) == 1
    assert tendons[0][:2] == ("b", {"slide0": 0.5, "hinge1": 1.0}) and tendons[0][2] == pytest.approx((0.1, 0.3))
    free = _leg([(-inf, inf), (0.1, 0.3)], lambda a, b: (a, b - a), lambda a, b: ((1, 0), (-1, 1)))
    assert zm.mjcf.coordinate_limits(free, ["hinge0", "hinge1"], np.array([0.2, 0.2])) == (
        [None, None], [("b", {"hinge0": 1.0, "hinge1": 1.0}, (0.1, 0.3))])
    square = _leg([(-0.5, 0.5), (0.1, 0.3)], lambda a, b: (a, b ** 2), lambda a, b: ((1, 0), (0, 2 * b)))
    assert zm.mjcf.coordinate_limits(square, ["hinge0", "slide0"], np.array([0.2, 0.2])) == ([(-0.5, 0.5), None], [])


def test_a_stance_given_is_the_keyframe_and_a_default_start_out_of_reach_is_one_line():
    """model(stance=(q, dq)) writes that state (the drivers pass their start); with parameters that
    put the default start out of reach the export says so in one line; a bad stance is named."""
    leg = runtime.load("articulated")
    q, dq = np.array([0.4, -0.3]), np.array([0.1, -0.2])
    mj, data = _at_keyframe("articulated", zm.model("articulated", base="stance", stance=(q, dq)))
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


@pytest.mark.parametrize("case", RECORDED_NOW)
def test_the_mjcf_compiles_to_the_model_the_string_built_export_made(case):
    """The MJCF compiles to the very model (every array of record_mjcf.recorded_arrays, exactly) that
    the record holds (tests/support/fixtures/mjcf_recorded.json, written by tests/support/record_mjcf.py;
    first recorded from the export built by string concatenation, 90c5d55, then re-recorded at each
    deliberate change) for each exported model and option set: the sole, the filler masses, the
    contact and the joints' friction; compile_model's too."""
    recorded = json.loads(record_mjcf.RECORDED.read_text())["cases"][case]
    name, options = RECORDED_CASES[case]
    for mj in (mujoco.MjModel.from_xml_string(zm.model(name, **options)), zm.compile_model(name, **options)[0]):
        got = record_mjcf.recorded_arrays(mj)
        assert sorted(got) == sorted(recorded)
        for key, values in recorded.items():
            assert np.array_equal(got[key], np.array(values, dtype=got[key].dtype).reshape(got[key].shape),
                                  equal_nan=True), key


def test_every_record_is_an_exported_model_with_its_option_set():
    """No stale record: each recorded case is an exported model and one of record_mjcf.OPTION_SETS."""
    assert set(json.loads(record_mjcf.RECORDED.read_text())["cases"]) <= set(RECORDED_CASES)


@pytest.mark.parametrize("name", EXPORTED)
def test_the_compiled_bodies_weigh_sit_and_move_as_the_manifest_declares(name):
    """From the manifest's chain and the model's mjcf_geometry, not the export: each declared body's
    mass on the MuJoCo body of its frame (link{k} at segment k's joint, end{k} at its end, then the
    share bodies), the filler link_mass on a jointed frame carrying none, the feet FOOT_MASS or the
    declared foot's; link{k} at its parent's end, end{k} its length along it, the foot its ankle
    height up, link{k} turned by its segment's fixed angle from its parent, with every joint at zero;
    the gravity and the step."""
    chain, leg = MODELS[name]["mjcf"], runtime.load(name)
    mj = zm.compile_model(name, base="stance")[0]
    angle, length, mass, *_, ankle_height, gravity = (np.atleast_1d(v) for v in leg.mjcf_geometry())
    nseg = len(chain["segments"])
    frame_body = [f"{'link' if f % 2 == 0 else 'end'}{f // 2}" for f in range(2 * nseg)] + \
        [c["name"] for c in chain["couplings"]]
    biped = MODELS[name]["rollout"]["kind"] == "biped"
    expected = {body: 0.0 for body in frame_body}
    for k, body in enumerate(chain["bodies"]):
        if k != chain["foot"]:
            expected[frame_body[body["frame"]]] += float(mass[k])
    jointed = [f"link{k}" for k, s in enumerate(chain["segments"]) if s["hinge"]] + \
        [f"end{k}" for k, s in enumerate(chain["segments"]) if s["slide"]] + [c["name"] for c in chain["couplings"]]
    for body in jointed:
        expected[body] = expected[body] or (zm.FILLER_MASS if biped else zm.LINK_MASS)
    feet = zm.FOOT_MASS if chain["foot"] is None else float(mass[chain["foot"]])
    expected.update({"foot": feet, **({"swing_foot": feet} if biped else {})})
    assert {b: float(mj.body(b).mass[0]) for b in expected} == pytest.approx(expected, rel=1e-15, abs=0)
    assert mj.body("foot").pos.tolist() == [0.0, 0.0, float(ankle_height[0])]
    data = mujoco.MjData(mj)
    data.qpos[:] = 0  # every joint at zero (MjData starts at qpos0, the keyframe's pose): the declared chain
    mujoco.mj_kinematics(mj, data)
    for k, seg in enumerate(chain["segments"]):
        link, end = mj.body(f"link{k}").id, mj.body(f"end{k}").id
        parent = mj.body_parentid[link]
        assert data.xpos[link] == pytest.approx(data.xpos[parent], abs=1e-12)
        along = data.xmat[link].reshape(3, 3).T @ (data.xpos[end] - data.xpos[link])
        assert along == pytest.approx([0.0, 0.0, float(length[k])], abs=1e-12)
        assert zm.pitch(data, link) - zm.pitch(data, parent) == pytest.approx(float(angle[k]), abs=1e-12)
    assert mj.opt.gravity.tolist() == [0.0, 0.0, -float(gravity[0])] and mj.opt.timestep == zm.TIMESTEP


def test_compile_model_compiles_the_mjcf_once(monkeypatch):
    """compile_model compiles the MJCF once: the keyframe's state, solved on that compiled model, is
    written into it (it compiled the text twice, 2.5 ms each, measured)."""
    compiled, real = [], mujoco.MjModel.from_xml_string
    monkeypatch.setattr(mujoco.MjModel, "from_xml_string", lambda text: compiled.append(text) or real(text))
    for name in WALKING:
        compiled.clear()
        mj, data, leg = zm.compile_model(name, base="stance")
        assert len(compiled) == 1 and mj.nkey == 1 and leg.name == name
        fresh = mujoco.MjData(mj)
        zm.set_state(mj, fresh, leg, *zm.start_state(name, leg, walk.walk_options(name)))
        assert mj.key("stance").qpos.tolist() == fresh.qpos.tolist()


@pytest.mark.parametrize("name", EXPORTED)
def test_export_mjcf_prints_mjcf_that_parses_and_compiles(name, capsys):
    """zmpkit export-mjcf NAME prints one <mujoco> document of elements only (no text between them),
    which MuJoCo compiles, with the chain's joints and a motor each."""
    assert cli.main(["export-mjcf", name, "--base", "stance"]) == 0
    out = capsys.readouterr().out
    root = ET.fromstring(out)
    assert root.tag == "mujoco" and root.get("model") == name
    assert all(not (e.text or "").strip() and not (e.tail or "").strip() for e in root.iter())
    mj = mujoco.MjModel.from_xml_string(out)
    assert set(MODELS[name]["mjcf"]["joints"]) <= {mj.joint(j).name for j in range(mj.njnt)}
    assert set(MODELS[name]["mjcf"]["joints"]) <= {mj.actuator(a).name for a in range(mj.nu)}
