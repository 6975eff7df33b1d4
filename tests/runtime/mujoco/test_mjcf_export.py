"""The MJCF export stands up (issue 33): every exported walking model carries the keyframe
``stance`` at the MuJoCo driver's start and its declared coordinate limits as joint ranges; reset to
the keyframe it stands 1 s under a gravity-compensating hold, and dropped it keeps its limits."""
import json
import pathlib
import warnings
import xml.etree.ElementTree as ET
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
EXPORTED = sorted(n for n, e in MODELS.items() if "error" not in e["mjcf"])
# the option sets the recorded models were exported with (a foot_mass only where the declaration has none)
OPTION_SETS = {"defaults": {}, "sole": dict(heel=-0.02, toe=0.07), "masses": dict(link_mass=0.002, foot_mass=0.005),
               "contact": dict(solref=(-1e4, -10), solimp=(0.9, 0.95, 1e-3, 0.4, 3), noslip_iterations=3,
                               friction=0.6, timestep=1e-3),
               "joint_friction": dict(damping=0.1, frictionloss=0.02)}
RECORDED = pathlib.Path(__file__).parents[2] / "support" / "fixtures" / "mjcf_recorded.json"
RECORDED_CASES = {f"{name}/{label}": (name, {k: v for k, v in options.items()
                                              if k != "foot_mass" or MODELS[name]["mjcf"]["foot"] is None})
                  for name in EXPORTED for label, options in OPTION_SETS.items()}
RECORDED_NOW = sorted(set(RECORDED_CASES) & set(json.loads(RECORDED.read_text())["cases"]))
# a model declared after the recording (one file added) has no record: reported, not failed; its export
# is still checked against its declaration (test_the_compiled_bodies_weigh_sit_and_move_as_the_manifest_declares)
UNRECORDED = sorted({RECORDED_CASES[c][0] for c in set(RECORDED_CASES) - set(RECORDED_NOW)})
if UNRECORDED:
    warnings.warn(f"no recorded MJCF arrays for {', '.join(UNRECORDED)} (tests/support/fixtures/mjcf_recorded.json): "
                  "checked against the declaration only")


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


def recorded_arrays(mj):
    """Every numeric array of the compiled model's bodies, geoms, joints, dofs, sites, equalities,
    actuators and keys, its sizes and every number of mj.opt, by name."""
    prefixes = ("body_", "geom_", "jnt_", "dof_", "site_", "eq_", "actuator_", "key_")
    out = {k: np.array(getattr(mj, k)) for k in dir(mj) if k.startswith(prefixes)
           and isinstance(getattr(mj, k), np.ndarray) and getattr(mj, k).dtype.kind in "fiub"}
    out.update({k: np.array(getattr(mj, k)) for k in ("nq", "nv", "nu", "nbody", "njnt", "ngeom", "nsite", "neq",
                                                      "nkey")})
    out.update({f"opt.{k}": np.array(getattr(mj.opt, k)) for k in dir(mj.opt) if not k.startswith("_")
                and isinstance(getattr(mj.opt, k), (int, float, np.ndarray))})
    return out


@pytest.mark.parametrize("case", RECORDED_NOW)
def test_the_mjcf_compiles_to_the_model_the_string_built_export_made(case):
    """The MJCF built as an element tree compiles to the very model (every array of recorded_arrays,
    exactly) that the export built by string concatenation made (tests/support/fixtures/mjcf_recorded.json,
    recorded from 90c5d55's runtime/mujoco/mjcf.py loaded beside) for each exported model and option
    set: the sole, the filler masses, the contact and the joints' friction; compile_model's too."""
    recorded = json.loads(RECORDED.read_text())["cases"][case]
    name, options = RECORDED_CASES[case]
    for mj in (mujoco.MjModel.from_xml_string(zm.model(name, **options)), zm.compile_model(name, **options)[0]):
        got = recorded_arrays(mj)
        assert sorted(got) == sorted(recorded)
        for key, values in recorded.items():
            assert np.array_equal(got[key], np.array(values, dtype=got[key].dtype).reshape(got[key].shape),
                                  equal_nan=True), key


def test_every_record_is_an_exported_model_with_its_option_set():
    """No stale record: each recorded case is an exported model and one of OPTION_SETS."""
    assert set(json.loads(RECORDED.read_text())["cases"]) <= set(RECORDED_CASES)


@pytest.mark.parametrize("name", EXPORTED)
def test_the_compiled_bodies_weigh_sit_and_move_as_the_manifest_declares(name):
    """From the manifest's chain and the model's mjcf_geometry, not the export: each declared body's
    mass on the MuJoCo body of its frame (link{k} at segment k's joint, end{k} at its end, then the
    share bodies), the filler link_mass on a jointed frame carrying none, the feet FOOT_MASS or the
    declared foot's; link{k} at its parent's end, end{k} its length along it, the foot its ankle
    height up; the gravity and the step; the joints ranged by the declared limits (the shipped
    limited joints are a coordinate each)."""
    chain, leg = MODELS[name]["mjcf"], runtime.load(name)
    mj = zm.compile_model(name)[0]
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
    for k in range(nseg):
        assert mj.body(f"link{k}").pos.tolist() == [0.0, 0.0, 0.0]
        assert mj.body(f"end{k}").pos.tolist() == [0.0, 0.0, float(length[k])]
    assert mj.opt.gravity.tolist() == [0.0, 0.0, -float(gravity[0])] and mj.opt.timestep == zm.TIMESTEP
    for c in MODELS[name]["coordinates"]:
        if c["limits"] and c["name"] in chain["joints"]:
            assert mj.joint(c["name"]).range.tolist() == c["limits"]


def test_compile_model_compiles_the_mjcf_once(monkeypatch):
    """compile_model compiles the MJCF once: the keyframe's state, solved on that compiled model, is
    written into it (it compiled the text twice, 2.5 ms each, measured)."""
    compiled, real = [], mujoco.MjModel.from_xml_string
    monkeypatch.setattr(mujoco.MjModel, "from_xml_string", lambda text: compiled.append(text) or real(text))
    for name in WALKING:
        compiled.clear()
        mj, data, leg = zm.compile_model(name)
        assert len(compiled) == 1 and mj.nkey == 1 and leg.name == name
        fresh = mujoco.MjData(mj)
        zm.set_state(mj, fresh, leg, *zm.start_state(name, leg, walk.walk_options(name)))
        assert mj.key("stance").qpos.tolist() == fresh.qpos.tolist()


@pytest.mark.parametrize("name", EXPORTED)
def test_export_mjcf_prints_mjcf_that_parses_and_compiles(name, capsys):
    """zmpkit export-mjcf NAME prints one <mujoco> document of elements only (no text between them),
    which MuJoCo compiles, with the chain's joints and a motor each."""
    assert cli.main(["export-mjcf", name]) == 0
    out = capsys.readouterr().out
    root = ET.fromstring(out)
    assert root.tag == "mujoco" and root.get("model") == name
    assert all(not (e.text or "").strip() and not (e.tail or "").strip() for e in root.iter())
    mj = mujoco.MjModel.from_xml_string(out)
    assert set(MODELS[name]["mjcf"]["joints"]) <= {mj.joint(j).name for j in range(mj.njnt)}
    assert set(MODELS[name]["mjcf"]["joints"]) <= {mj.actuator(a).name for a in range(mj.nu)}
