"""Issue 10: the models exported to MuJoCo and walked against real contact."""
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import walk  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402
from support.mujoco_patch import everywhere  # noqa: E402
from zmpkit.runtime.controller import trunk_regularity  # noqa: E402

# m: the sole margin these MuJoCo walks pass (the rollout's option; its one default, the manifest's,
# is 0): at the sole's very edge MuJoCo's box foot rocks onto two corners (measured at margin 0: the
# prismatic leg's contacts drop to 2, the articulated biped's 2-step trunk height 52 um off its
# kinematics, its 20-step walk ends foot_lift at 4.24 s, the prismatic biped's foot pitches 2.7e-3 rad)
FLAT_FOOT_MARGIN = 1e-3
EXPORTED = [name for name, entry in runtime.manifest()["models"].items() if "error" not in entry["mjcf"]]  # every model with a skeleton


def test_joint_map_of_the_articulated_leg_is_derived():
    """ankle = theta1, knee = theta2 - theta1, so ankle torque = tau1 + tau2, knee torque = tau2."""
    leg = runtime.load("articulated")
    q, tau = np.array([0.4, -0.3]), np.array([0.7, -1.9])
    assert np.allclose(leg.joint_map(q), [q[0], q[1] - q[0]], rtol=0, atol=1e-15)
    assert np.allclose(leg.joint_forces(q, tau), [tau[0] + tau[1], tau[1]], rtol=0, atol=1e-15)


@pytest.mark.parametrize("name", EXPORTED)
def test_joint_forces_do_the_work_of_the_generalised_forces(name):
    leg = runtime.load(name)
    rng = np.random.default_rng(1)
    n = len(leg.coordinates)
    for _ in range(20):
        q, dq, tau = rng.uniform(-1, 1, n) + 0.3, rng.uniform(-1, 1, n), rng.uniform(-2, 2, n)
        ds = leg.joint_jacobian(q).reshape(n, n) @ dq
        assert abs(leg.joint_forces(q, tau) @ ds - tau @ dq) < 1e-13


def test_export_is_deterministic_and_says_what_it_cannot_export():
    assert zm.model("articulated") == zm.model("articulated")
    assert zm.model("articulated", m=2.0) != zm.model("articulated")
    with pytest.raises(ValueError, match="point_mass is not a chain of links"):
        zm.model("point_mass")
    with pytest.raises(ValueError, match="unknown model 'nope'"):
        zm.model("nope")
    with pytest.raises(ValueError, match="parameter 'm'"):
        zm.model("articulated", m=-1.0)
    assert "<mujoco" in zm.model("articulated_biped")  # its sole comes from its gait
    # a biped's declared foot: both MuJoCo feet of its mass, centred at the ankle; its links carry none of it
    light = zm.model("prismatic_biped", m_foot=0.02)
    assert light.count('<inertial pos="0.0 0.0 0.0" mass="0.02"') == 2 and light != zm.model("prismatic_biped")
    assert runtime.manifest()["models"]["prismatic_biped"]["mjcf"]["foot"] == 3  # bodies[3]: swing_foot
    assert runtime.manifest()["models"]["articulated"]["mjcf"]["foot"] is None


def _states(name, n, rng):
    leg = runtime.load(name)
    low = [c["limits"][0] if c["limits"] else -1.0 for c in runtime.manifest()["models"][name]["coordinates"]]
    high = [c["limits"][1] if c["limits"] else 1.0 for c in runtime.manifest()["models"][name]["coordinates"]]
    return [(rng.uniform(low, high), rng.uniform(-2, 2, n)) for _ in range(30)], leg


@pytest.mark.parametrize("name", EXPORTED)
def test_mujoco_kinematics_and_dynamics_equal_zmpkits(name):
    """The trunk site is the runtime's trunk; in zmpkit's coordinates through the derived joint map's
    Jacobian J (of every MuJoCo joint of the chain, a telescopic leg's share slides included: the
    manifest's ratio of the slide they follow), mj_fullM and qfrc_bias equal zmpkit's dynamics:
    J' M_mj J = M and J' (c_mj + M_mj Jdot dq) = b (with 1e-12 kg links, so that the massless legs
    are massless, and their feet 1e-14 kg; a biped's feet are its declared ones, the swing foot held
    level by its ankle, MuJoCo's only joint, as its servo holds it: ankle rate = -(sum of the chain's
    hinge rates); the inertia floor 1e-10 kg m^2 is the remaining difference). The stance foot is held."""
    biped = name.endswith("biped")
    mj = mujoco.MjModel.from_xml_string(zm.model(name, base="stance", heel=-0.03, toe=0.05, link_mass=1e-12,
                                                  **({} if biped else dict(foot_mass=1e-14))))
    data = mujoco.MjData(mj)
    n = len(runtime.manifest()["models"][name]["coordinates"])
    _, dofs, shares = zm.joints(mj, name)
    ankle = [mj.joint(zm.SWING_ANKLE).dofadr[0]] if biped else []
    chain = list(dofs) + [s[1] for s in shares] + ankle
    assert mj.nv == len(zm.BASE) + len(chain)
    hinge_rows = [k for k, j in enumerate(runtime.manifest()["models"][name]["mjcf"]["joints"]) if j.startswith("hinge")]
    states, leg = _states(name, n, np.random.default_rng(2))
    zero = np.zeros(n)

    def jacobian(q):  # d(every chain joint)/dq, the swing ankle's keeping the swing foot level
        J = leg.joint_jacobian(q).reshape(n, n)
        level = [-J[hinge_rows].sum(axis=0)] if biped else []
        return np.vstack([J] + [ratio * J[follows] for _, _, follows, ratio in shares] + level)

    for q, dq in states:
        zm.set_state(mj, data, leg, q, dq)
        site = data.site_xpos[mj.site("trunk").id]
        h = float(np.atleast_1d(leg.mjcf_geometry()[6])[0])  # MuJoCo's z is from the ground: the ankle is h up
        assert np.abs([site[0], site[2] - h] - leg.trunk(q)).max() < 1e-14
        full = np.zeros((mj.nv, mj.nv))
        mujoco.mj_fullM(mj, data, full)
        M_mj, c_mj = full[np.ix_(chain, chain)], data.qfrc_bias[chain]
        J = jacobian(q)
        eps = 1e-6
        Jdot = (jacobian(q + eps * dq) - jacobian(q - eps * dq)) / (2 * eps)
        M = np.array([leg.inverse_dynamics(q, zero, e) - leg.inverse_dynamics(q, zero, zero) for e in np.eye(n)]).T
        b = leg.inverse_dynamics(q, dq, zero)
        assert np.abs(J.T @ M_mj @ J - M).max() < 1e-7 * np.abs(M).max()
        assert np.abs(J.T @ (c_mj + M_mj @ Jdot @ dq) - b).max() < 1e-8 * max(1.0, np.abs(b).max())


@pytest.fixture(scope="module", params=["articulated", "prismatic"])
def walked(request):
    name = request.param
    r = zm.simulate(name, base="stance", margin=FLAT_FOOT_MARGIN, contact="stiff")
    ref = runtime.simulate(name, dt=zm.TIMESTEP, margin=r.options["margin"], steps=1)
    return r, ref


def test_single_support_in_mujoco_follows_the_printed_law_as_the_rollout_does():
    """law="printed" (eq 29 as printed: k_px negated, no v_ref in the reference): the trunk within
    0.25 mm of runtime.simulate under the same law over the samples both have (measured 168 and
    214 um, at the phase's end, the trunk falling back at 0.67 m/s towards the singular posture
    both runs end at: MuJoCo's integration runs ahead of RK4 there by about a sample. The 12 and
    38 um measured before the one driver were the leg's record taking its positions one sample late,
    from the forward pass before, which cancelled that lead on this diverging phase only; the
    forward walk's own figures tightened with it: test_single_support_in_mujoco_puts_the_cop_at_delta)."""
    r = zm.simulate("articulated", base="stance", law="printed", contact="stiff")
    ref = runtime.simulate("articulated", dt=zm.TIMESTEP, margin=r.options["margin"], steps=1, law="printed")
    m = min(len(ref.t), len(r.t))
    assert m > 3000 and r.options["law"] == "printed"
    assert max(np.abs(ref.x[:m] - r.x[:m]).max(), np.abs(ref.y[:m] - r.y[:m]).max()) < 2.5e-4


def _calls(monkeypatch, name):
    """The keyword arguments of every call of ``name`` from the MuJoCo package from now on (it still
    does its work)."""
    calls = []
    real = everywhere(monkeypatch, name, lambda *a, **kw: calls.append(kw) or real(*a, **kw))
    return calls


def _state_changed_at_sample_10(monkeypatch, change):
    """zm.read_state as it is, but at sample 10 (its 11th call: sample 0's is the first), where
    ``change`` alters the (q, dq) it read in place."""
    read, calls = zm.read_state, []

    def stood_in(*a):
        q, dq = read(*a)
        calls.append(1)
        if len(calls) == 11:
            change(q, dq)
        return q, dq
    everywhere(monkeypatch, "read_state", stood_in)


def _law_changed_at(monkeypatch, change, sample=10):
    """The leg's compiled controller step as it is, but at ``sample`` (its call sample + 2: the start's
    torques first, then samples 0, 1, ...), where ``change`` takes the step's (tau, delta, u) and gives
    what the step returns instead, (event, tau, delta, u)."""
    calls = []

    class StoodIn(runtime.controller.Controller):
        def __call__(self, *inputs):
            calls.append(1)
            event, *outputs = super().__call__(*inputs)
            return change(*outputs) if len(calls) == sample + 2 else (event, *outputs)
    everywhere(monkeypatch, "Controller", StoodIn)


def _undefined(*outputs):
    """A step's outputs replaced by its failure: an output not finite (the step's not_finite)."""
    return ("not_finite", *(np.full(np.shape(o), np.nan) for o in outputs))


def test_single_support_settles_under_the_first_samples_torques_and_ends_where_it_should(monkeypatch):
    """The leg's loop settles its start under the law's torques at t = 0 (the first sample's, the
    printed law's too); it ends none at the first sample with the trunk step_trigger past the ankle
    (or exactly there) and moving forward; at y_min set to the lowest y it goes on, just above it it
    falls there; u = 0 at sample 10 (the law stood in) lifts the foot there."""
    got, settle = [], zm.settle
    with pytest.MonkeyPatch.context() as mp:
        everywhere(mp, "settle", lambda mj, data, *a: got.append(data.ctrl.copy()) or settle(mj, data, *a))
        r = zm.simulate("articulated", base="stance", contact="stiff")
        printed = zm.simulate("articulated", base="stance", law="printed", v_ref=0.2, contact="stiff")  # its reference: no velocity
    leg = runtime.load("articulated")
    np.testing.assert_allclose(got[0], leg.joint_forces(r.q[0], r.tau[0]), rtol=1e-12, atol=0)
    np.testing.assert_allclose(got[1], leg.joint_forces(printed.q[0], printed.tau[0]), rtol=1e-12, atol=0)
    ahead = r.x - r.foot
    assert r.event is None and ahead[-1] >= r.options["step_trigger"] > ahead[:-1].max() and r.vx[-1] > 0
    reached = zm.simulate("articulated", base="stance", step_trigger=float(ahead[-1]), contact="stiff")  # reached, not only passed
    assert reached.event is None and len(reached.t) == len(r.t)
    # the trunk at rest at t = 0 (vx0 = 0) already past a step_trigger behind it: not moving forward
    # there, it ends at sample 1, as the compiled rollout does
    behind = zm.simulate("articulated", base="stance", step_trigger=-0.01, contact="stiff")
    assert r.vx[0] == 0.0 and behind.event is None and len(behind.t) == 2
    assert len(runtime.simulate("articulated", step_trigger=-0.01, dt=zm.TIMESTEP, steps=1).t) == 2
    low = int(np.argmin(r.y))
    assert zm.simulate("articulated", base="stance", y_min=r.y[low], contact="stiff").event is None
    fell = zm.simulate("articulated", base="stance", y_min=np.nextafter(r.y[low], 1.0), contact="stiff")
    assert fell.event == ("fell", low * zm.TIMESTEP) and len(fell.t) == low + 1
    _law_changed_at(monkeypatch, lambda tau, delta, u: (None, tau, delta, 0.0))
    lifted = zm.simulate("articulated", base="stance", contact="stiff")
    assert lifted.event == ("foot_lift", 10 * zm.TIMESTEP) and len(lifted.t) == 11


def test_compile_model_hands_a_parameter_to_both_models_and_an_option_to_the_mjcf():
    """A parameter by name (m) reaches the MJCF's trunk mass and the bound zmpkit model; an MJCF
    option (timestep) reaches MuJoCo only."""
    mj, _, leg = zm.compile_model("articulated", m=2.0, timestep=0.002)
    assert leg.parameters == dict(runtime.load("articulated").parameters, m=2.0)
    assert mj.opt.timestep == 0.002 and mj.body_mass.max() == 2.0
    mj, _, leg = zm.compile_model("articulated")
    assert leg.parameters["m"] == 1.54 and mj.opt.timestep == zm.TIMESTEP and mj.body_mass.max() == 1.54


def test_the_chains_place_by_the_compiled_newton_and_a_start_out_of_reach_is_named():
    """Chains places the trunk and the swing foot by NAME_place, the rollout's Newton (the same q as
    _zmpkit.place), None out of reach; start_state is the compiled start, the walk's first sample."""
    name = "articulated_biped"
    leg = runtime.load(name)
    chains = zm.chains.Chains(leg)
    q0 = np.array(runtime.walk.walk_options(name)["q_guess"])
    q = chains.place_trunk(q0, [0.01, 0.25])
    assert np.array_equal(q, runtime._zmpkit.place(name, 0, q0, np.array([0.01, 0.25]), leg.p)[1])
    assert np.abs(leg.trunk(q) - [0.01, 0.25]).sum() < 1e-12 and chains.place_trunk(q0, [0.0, 5.0]) is None
    r = runtime.simulate(name, steps=1)
    q, dq = zm.start_state(name, leg, runtime.walk.walk_options(name, steps=1))
    assert np.array_equal(q, r.q[0]) and np.array_equal(dq, r.dq[0])


def test_pitch_is_a_bodys_turn_about_y_with_z_towards_plus_x():
    """zm.pitch reads the body's orientation matrix: for a turn of angle a about y (the plane x-z),
    a itself, across (-pi, pi)."""
    for a in (-2.5, -0.3, 0.0, 0.4, 3.0):
        c, s = np.cos(a), np.sin(a)
        rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # its z axis is (sin a, 0, cos a)
        data = SimpleNamespace(xmat=np.array([np.eye(3).ravel(), rot.ravel()]))
        assert zm.pitch(data, 1) == pytest.approx(a, abs=1e-15)


def test_the_change_masks_are_boolean_and_mark_the_first_sample():
    """contact_changes and saturation_changes: a boolean mask, True at the start and where the
    contact set or the saturation flag differs from the sample before."""
    r = SimpleNamespace(t=np.arange(5.0), contacts=np.array([3, 3, 1, 1, 3]),
                        delta_saturated=np.array([0, 1, 1, 0, 0]))
    assert zm.contact_changes(r).dtype == bool and zm.saturation_changes(r).dtype == bool
    assert zm.contact_changes(r).tolist() == [True, False, True, False, True]
    assert zm.saturation_changes(r).tolist() == [True, True, False, True, False]
    assert zm.after_changes(r.t, zm.saturation_changes(r), 0.5).tolist() == [True, True, False, True, False]


def test_single_support_in_mujoco_puts_the_cop_at_delta(walked):
    """CoP within 40 um of delta except within 5 ms of a change of saturation (the start counts; RMS
    under 20 um); the trunk within 40 um of runtime.simulate; the foot flat and still, on its four
    corners. (Measured 31 and 28 um, RMS 15 and 16, the trunk 16 and 34 um: each row's positions
    and contact forces are MuJoCo's at the row's own state and torques. The leg's loop before the
    one driver read them one sample late, from the previous forward pass: 75 and 90 um, RMS 50 and
    60, the trunk 46 and 68 um.)"""
    r, ref = walked
    assert r.event is None and r.x[-1] - r.foot[-1] >= r.options["step_trigger"]
    assert r.options["margin"] == ref.options["margin"] == FLAT_FOOT_MARGIN
    assert r.options["engine"] == "mujoco" and r.options["single_support"]
    assert r.options["steps"] == 1  # one single-support phase: its rows are one step's
    shared = set(ref.columns) & set(r.columns)
    assert {k: r.columns[k].dtype for k in shared} == {k: ref.columns[k].dtype for k in shared}  # stepped is bool
    assert "stepped" in shared and not r.stepped.any()
    names = runtime.walk.record_names(r.name)  # the runtime's record columns first, in its order, as a biped's
    assert list(r.columns) == names + ["contacts", "cop", "foot_pitch", "foot_slip", "stance", "trunk_pitch"]
    assert (r.summary["heel"], r.summary["toe"]) == (r.options["heel"], r.options["toe"])
    assert np.all(r.contacts == 4)  # the flat foot box's four bottom corners on the floor
    near = zm.after_changes(r.t, zm.saturation_changes(r), 5e-3)
    assert near.mean() < 0.1
    assert np.abs(r.cop - r.delta)[~near].max() < 4e-5
    m = min(len(ref.t), len(r.t))
    assert max(np.abs(ref.x[:m] - r.x[:m]).max(), np.abs(ref.y[:m] - r.y[:m]).max()) < 4e-5
    # y is the trunk's height over the ankle, as the leg's kinematics of the joints read puts it
    # (measured 3.6 and 4.4 um: the foot's pitch; over the floor the sole sinks into, 12.5 um)
    plant = runtime.load(r.name)
    assert np.abs(r.y - [plant.trunk(q)[1] for q in r.q]).max() < 8e-6
    assert r.summary["foot_pitch_max"] < 2e-4 and r.summary["foot_slip_max"] < 1e-6
    assert r.summary["cop_error_rms"] < 2e-5 and r.summary["cop_error_p99_settled"] < 4e-5
    for key in ("cop", "foot_pitch", "foot_slip", "q", "tau", "delta", "x", "y"):
        assert len(getattr(r, key)) == len(r.t)


MUJOCO_ONLY = [  # refusals of what only the MuJoCo loop has or cannot do, each in full
    (dict(name="point_mass"), "model 'point_mass' has no MuJoCo export: point_mass is not a chain of links"),
    (dict(name="articulated_biped", substeps=0), "option 'substeps' must be a whole number from 1 to 100, got 0"),
    (dict(name="articulated_biped", substeps=True), "option 'substeps' must be a whole number from 1 to 100, got True"),
    (dict(name="articulated_biped", sink=-1.0), "option 'sink' = -1 is out of range (expected >= 0 and <= 0.01)"),
    (dict(steps=3), "option 'steps' = 3: in MuJoCo the massless leg articulated walks one single-support phase "
                    "(it has no swing leg to land on); give steps=1"),
    # margin: the rollout's option, its one range and its one check (the manifest's, walk_options)
    (dict(margin=0.05), "option 'margin' (0.05) leaves no sole: delta is kept in [heel + margin, toe - margin] = "
                        "[0.02, 0]"),
    # heel + margin = toe - margin exactly (binary fractions): no sole left
    (dict(heel=-0.0625, toe=0.0625, margin=0.0625), "option 'margin' (0.0625) leaves no sole: delta is kept in "
                                                    "[heel + margin, toe - margin] = [0, 0]"),
    (dict(margin=-0.001), "option 'margin' = -0.001 is out of range (expected >= 0 and <= 0.5)"),
    (dict(margin=0.6), "option 'margin' = 0.6 is out of range (expected >= 0 and <= 0.5)"),
    # a biped's feet are its declared ones (m_foot): the export's foot_mass is for a model without
    (dict(name="prismatic_biped", foot_mass=0.01), "option 'foot_mass': prismatic_biped declares its feet's mass, "
                                                   "a parameter of the model: set that"),
]
SHARED = [  # refused by runtime.simulate too: the MuJoCo loop says the same
    dict(name="nope"),
    dict(name="articulated_biped", controller="bogus"),
    dict(controller="massless"),  # a leg's rollout has one law: no option 'controller', in MuJoCo neither
    dict(name="articulated_biped", steps=0),
    dict(name="articulated_biped", margin=0.05),
    dict(name="articulated_biped", params={"m_link": -1.0}),
    dict(name="articulated_biped", controller_params={"l": 0.0}),
    dict(name="articulated_biped", viscous=[1.0, 2.0]),
    dict(steps=1.5),
    dict(v_ref=-1.0),
    dict(bogus=1),
    dict(params={"m": 0.0}),
]


@pytest.mark.parametrize("options,says", MUJOCO_ONLY)
def test_bad_input_to_the_mujoco_loop_is_one_clear_error(options, says):
    name = options.pop("name", "articulated")
    with pytest.raises((ValueError, TypeError), match=f"^{re.escape(says)}$"):
        zm.simulate(name, **options)


def test_each_sample_is_substeps_mujoco_steps_from_1_to_100():
    """dt defaults to substeps MuJoCo steps of TIMESTEP, for every model (the one driver: a leg's
    phase too); 100 substeps are allowed (the walk goes on to check its other options), 101 are not."""
    for r in (zm.simulate("articulated_biped", substeps=2, steps=1, contact="stiff"), zm.simulate("articulated", substeps=2, contact="stiff")):
        assert r.options["dt"] == 2 * zm.TIMESTEP and r.options["substeps"] == 2 and r.event is None
        np.testing.assert_allclose(np.diff(r.t), 2 * zm.TIMESTEP, rtol=1e-9, atol=0)
    with pytest.raises(ValueError, match="^option 'sink' = -1 is out of range"):
        zm.simulate("articulated_biped", substeps=100, sink=-1.0, contact="stiff")
    with pytest.raises(ValueError, match="^option 'substeps' must be a whole number from 1 to 100, got 101$"):
        zm.simulate("articulated_biped", substeps=101, contact="stiff")


@pytest.mark.parametrize("name", ["articulated", "articulated_biped"])
def test_the_walk_exports_the_sole_it_is_given(monkeypatch, name):
    """heel and toe reach the MJCF (the sole MuJoCo's contact has), not only the controller: in the
    leg's loop and in the biped's."""
    seen = _calls(monkeypatch, "model")
    zm.simulate(name, heel=-0.025, toe=0.045, steps=1)
    ((kw,),) = [seen]
    assert (kw["heel"], kw["toe"]) == (-0.025, 0.045)


def test_the_biped_walk_hands_mujoco_its_plant_options_and_the_plant_its_parameters(monkeypatch):
    """A biped's MJCF has the timestep dt / substeps, the contact's friction mu, the joints' viscous
    and Coulomb friction and the overridden parameters; the plant model it maps torques with has the
    same parameters (and the export's own load too); its keyframe is the walk's start (the first
    sample's joints: settling moves only the foot)."""
    seen, loads = _calls(monkeypatch, "model"), _calls(monkeypatch, "load")
    viscous, coulomb = [0.01, 0.02, 0.03, 0.04], [1e-3, 2e-3, 3e-3, 4e-3]
    r = zm.simulate("articulated_biped", base="stance", substeps=2, dt=6e-4, steps=1, mu=0.9, viscous=viscous, coulomb=coulomb,
                    params={"m_link": 0.2})
    q, dq = seen[0].pop("stance")
    assert np.abs(q - r.q[0]).max() < 1e-12 and np.abs(dq - r.dq[0]).max() < 1e-12
    assert seen == [dict(base="stance", heel=-0.03, toe=0.05, timestep=3e-4, friction=0.9, damping=viscous, frictionloss=coulomb,
                         m_link=0.2)]
    assert loads == [{"m_link": 0.2}] * 2


def test_a_biped_walks_on_the_friction_given_its_controller_keeping_mu(monkeypatch):
    """Issue 35 #12: ``friction`` (the MJCF's) given to a biped's walk is its ground's, not a
    TypeError for model()'s friction given twice; the controller keeps its mu, and the options say
    both as used (friction defaults to mu)."""
    seen = _calls(monkeypatch, "model")
    monkeypatch.setattr(runtime.walk, "horizon", lambda table, opts: 50)  # the first 50 samples tell
    r = zm.simulate("articulated_biped", steps=1, friction=0.8)
    assert [kw["friction"] for kw in seen] == [0.8] and (r.options["friction"], r.options["mu"]) == (0.8, 0.6)
    r = zm.simulate("articulated_biped", steps=1, mu=0.7)
    assert [kw["friction"] for kw in seen] == [0.8, 0.7] and (r.options["friction"], r.options["mu"]) == (0.7, 0.7)
    with pytest.raises(ValueError, match=r"^option 'friction' = -1 is out of range \(expected >= 1e-05\)$"):
        zm.simulate("articulated_biped", steps=1, friction=-1.0)


def _compiled_refusal(name, **options):
    with pytest.raises(ValueError) as error:
        runtime.simulate(name, **options)
    return str(error.value)


@pytest.mark.parametrize("name, options", [
    ("articulated", dict(dt=1e-6, v_ref=1e-3)),  # the leg's one step: 600 s at 1 us
    ("prismatic", dict(dt=1e-5, v_ref=1e-3)),
    ("articulated_biped", dict(dt=1e-6)),  # 20 steps at 1 us
])
def test_a_mujoco_walk_too_long_for_the_sample_cap_is_refused_as_the_compiled_ones_before_building(
        name, options, monkeypatch):
    """Issue 35 #15: the MuJoCo loops take their rows from walk.horizon, so the walks the compiled
    rollout refuses for max_samples are refused in the same line, and at once: before the MJCF is
    built or anything runs."""
    says = _compiled_refusal(name, **options, steps=1 if "biped" not in name else 20)
    everywhere(monkeypatch, "model", lambda *a, **kw: pytest.fail("built the MJCF of a walk it must refuse"))
    with pytest.raises(ValueError) as error:
        zm.simulate(name, **options)
    assert str(error.value) == says and "more than 20000000" in says


def test_a_biped_walks_mujoco_steps_of_dt_over_substeps_held_to_the_compiled_cap_and_dt_range(monkeypatch):
    """Issue 35 #15: with substeps MuJoCo steps dt / substeps apart, which cost what a sample does:
    1e-4 s in 100 substeps is MuJoCo at 1 us, refused as the compiled rollout refuses dt = 1e-6
    (it ran for hours); dt / substeps below dt's least (1e-6) is refused too. Both before building."""
    everywhere(monkeypatch, "model", lambda *a, **kw: pytest.fail("built the MJCF of a walk it must refuse"))
    with pytest.raises(ValueError) as error:
        zm.simulate("articulated_biped", dt=1e-4, substeps=100)
    assert str(error.value) == ("options 'dt', 'substeps': MuJoCo's steps: "
                                + _compiled_refusal("articulated_biped", dt=1e-6))
    with pytest.raises(ValueError) as error:
        zm.simulate("articulated_biped", dt=1e-6, substeps=2, steps=1)
    assert str(error.value) == "option 'dt / substeps' = 5e-07 is out of range (expected >= 1e-06 and <= 0.05)"


def test_an_unreachable_biped_start_names_the_options_and_the_posture():
    with pytest.raises(ValueError, match=re.escape(
            "options 'x0', 'y0', 'q_guess': unreachable: no posture from q_guess (0.5, -0.5, -0.5, 0.5) puts the "
            "trunk at (0.01, 0.5) with the swing foot a step behind")):
        zm.simulate("articulated_biped", x0=0.01, y0=0.5)


def test_the_biped_start_settles_under_the_first_samples_torques_and_marks_the_soles_edges():
    """MuJoCo settles the start under the torques of the controller at t = 0 (the walk's first sample
    computes the same afresh); delta_saturated marks delta at the sole's edges heel + margin and
    toe - margin (both reached in one step)."""
    got, settle = [], zm.settle
    with pytest.MonkeyPatch.context() as mp:
        everywhere(mp, "settle", lambda mj, data, *a: got.append(data.ctrl.copy()) or settle(mj, data, *a))
        r = zm.simulate("articulated_biped", base="stance", steps=1)
    plant = runtime.load("articulated_biped")
    np.testing.assert_allclose(got[0][:4], plant.joint_forces(r.q[0], r.tau[0]), rtol=1e-12, atol=0)
    low, high = r.options["heel"] + r.options["margin"], r.options["toe"] - r.options["margin"]
    assert np.array_equal(r.delta_saturated, (r.delta <= low) | (r.delta >= high))
    assert (r.delta == low).any() and (r.delta == high).any()
    assert r.delta_saturated.dtype == r.stepped.dtype == r.landing.dtype == bool
    assert r.foot_slip[0] == 0.0  # from where the stance foot was planted: x, not its sink


@pytest.mark.parametrize("name", ["articulated", "articulated_biped"])
def test_a_walk_that_runs_out_of_rows_times_out_at_its_last_sample(monkeypatch, name):
    monkeypatch.setattr(runtime.walk, "horizon", lambda table, opts: 100)
    r = zm.simulate(name, steps=1, contact="stiff")
    assert r.event == ("timeout", 99 * zm.TIMESTEP) and len(r.t) == 100


def test_a_biped_controller_that_cannot_begin_at_the_start_is_named():
    with pytest.raises(ValueError, match=r"^options 'x0', 'y0', 'q_guess': the controller cannot begin at the "
                                         r"start \(unreachable\)$"):
        zm.simulate("articulated_biped", controller_params={"l": 0.1})


def _swing_loads(monkeypatch):
    """The list each MuJoCo walk from now on appends its swing sole's load to, sample by sample."""
    loads, pressure = [], zm.contact_pressure

    def spied(mj, data, geom, *body):
        out = pressure(mj, data, geom, *body)
        if not body:  # the swing sole's (the stance sole's is read with its foot's body)
            loads.append(out[1])
        return out
    everywhere(monkeypatch, "contact_pressure", spied)
    return loads


def test_touchdown_is_a_share_of_the_robots_weight_on_the_swing_sole(monkeypatch):
    """Support is exchanged at the first sample past LANDING_PHASE whose swing sole carries
    LANDING_LOAD of the robot's weight (its mass, summed from the declared parameters, times g):
    set just below the first touch's load it lands there; just above, not there."""
    loads = _swing_loads(monkeypatch)
    p = dict(runtime.load("articulated_biped").parameters)
    weight = (p["m_trunk"] + 4 * p["m_link"] + 2 * p["m_foot"]) * p["g"]
    landed = np.flatnonzero(zm.simulate("articulated_biped", base="stance", steps=1).stepped)
    touch = loads[landed[0] - 1]
    assert touch > 0 and loads[landed[0] - 2] < zm.LANDING_LOAD * weight
    for share, lands in ((0.9, True), (1.1, False)):
        loads.clear()
        everywhere(monkeypatch, "LANDING_LOAD", share * touch / weight)
        r = zm.simulate("articulated_biped", base="stance", steps=1)
        assert (len(r.t) > landed[0] and bool(r.stepped[landed[0]])) is lands, share


def test_the_swing_ankle_servo_is_critically_damped_on_the_foots_inertia_about_the_ankle(monkeypatch):
    """Its torque is -I (OMEGA**2 turn + 2 OMEGA rate), I the swing foot's inertia about the ankle
    hinge: MuJoCo's own joint-space inertia at that hinge (the foot is a leaf of the tree). The
    shipped bipeds' feet are points at the ankle with equal principal moments; here the swing foot's
    centre of mass is off the ankle and its moments differ, as an undeclared foot's would."""
    seen, step, model = [], mujoco.mj_step, zm.model
    foot = '<inertial pos="0.01 0 -0.005" mass="0.003" diaginertia="1e-06 2e-06 3e-06"/>'
    everywhere(monkeypatch, "model", lambda name, **kw: re.sub(
        r'(<joint name="swing_ankle"[^>]*/>\s*)<inertial [^>]*/>', lambda m: m.group(1) + foot, model(name, **kw)))

    def spied(mj, data, *a):
        dof, unit, column = mj.joint(zm.SWING_ANKLE).dofadr[0], np.zeros(mj.nv), np.zeros(mj.nv)
        unit[dof] = 1.0
        mujoco.mj_mulM(mj, data, column, unit)  # M's column at the hinge (of the last mj_forward's state)
        turn, rate = zm.swing_foot_pitch(data, zm.hinges(mj))
        seen.append((data.ctrl[-1], -column[dof] * (zm.SWING_FOOT_OMEGA**2 * turn + 2 * zm.SWING_FOOT_OMEGA * rate)))
        step(mj, data, *a)
    monkeypatch.setattr(mujoco, "mj_step", spied)
    zm.simulate("articulated_biped", base="stance", steps=1)
    servo, expected = np.array(seen[:400]).T
    assert len(seen) >= 400 and np.abs(expected).max() > 0
    np.testing.assert_allclose(servo, expected, rtol=1e-9, atol=1e-15)


def test_the_biped_records_the_stance_soles_pressure_without_the_foots_own_weight(monkeypatch):
    """f_y is the stance sole's contact force less the foot's own weight (m_foot g): the pressure of
    the robot the controller knows."""
    raw, pressure = [], zm.contact_pressure

    def spied(mj, data, geom, *body):
        if geom == mj.geom("sole").id:
            raw.append(pressure(mj, data, geom)[1::2])
        return pressure(mj, data, geom, *body)
    everywhere(monkeypatch, "contact_pressure", spied)
    r = zm.simulate("articulated_biped", base="stance", steps=1)
    p = dict(runtime.load("articulated_biped").parameters)
    f_y, f_x = np.array(raw[:1000]).T
    np.testing.assert_allclose(r.f_y[:1000], f_y - p["m_foot"] * p["g"], rtol=1e-12, atol=1e-12)
    assert np.array_equal(r.f_x[:1000], f_x) and np.abs(f_x).max() > 0.1  # the horizontal force as it is


def test_the_biped_records_the_trunks_velocity_the_path_and_the_swing_foot():
    """vx, vy are the stance chain's trunk velocity J(q) dq (and vx the rate of x, to 2 % of its size
    by finite differences of the record: measured 0.04 %; vy is too small in this walk for that);
    zmp is the centre of pressure; the phase rises from 0 past LANDING_PHASE before the landing; the
    swing foot starts a step behind on the ground, travels a step forward and lifts."""
    r = zm.simulate("articulated_biped", base="stance", steps=1, contact="stiff")
    dt, landed = r.options["dt"], int(np.flatnonzero(r.stepped)[0])
    inner = slice(100, landed - 100)
    assert np.median(np.abs(np.gradient(r.x, dt) - r.vx)[inner]) < 0.02 * np.median(np.abs(r.vx[inner]))
    plant = runtime.load("articulated_biped")
    for i in range(0, landed, 97):
        np.testing.assert_allclose(plant.trunk_jacobian(r.q[i]).reshape(2, 2) @ r.dq[i][:2], [r.vx[i], r.vy[i]],
                                   rtol=1e-12, atol=1e-15)
    assert np.abs(r.vy[:landed]).max() > 1e-3
    assert np.array_equal(r.zmp, r.cop, equal_nan=True)
    assert r.phase[0] == 0.0 and np.all(np.diff(r.phase[:landed]) >= 0) and r.phase[landed - 1] >= zm.LANDING_PHASE
    assert abs(r.swing_x[0] + r.options["step_length"]) < 1e-9 and abs(r.swing_y[0]) < 1e-5
    assert r.swing_x[:landed].max() - r.swing_x[0] > r.options["step_length"] and r.swing_y.max() > 5e-3


class _FailingController(runtime.controller.Controller):
    """The compiled controller, failing at its 11th call (the start's check is the first)."""
    calls = 0

    def __call__(self, q, dq, t):
        type(self).calls += 1
        if type(self).calls == 11:
            return "singular", np.full(4, np.nan), np.nan, np.nan, np.full(2, np.nan)
        return super().__call__(q, dq, t)


def test_the_biped_walk_ends_where_the_state_or_the_controller_fails(monkeypatch):
    """A non-finite state read at sample 10 (q, or dq alone) ends the walk not_finite there, and a
    controller failing at sample 9 ends it with the controller's event; the samples before are kept."""
    for bad in (0, 1):
        with pytest.MonkeyPatch.context() as mp:
            _state_changed_at_sample_10(mp, lambda q, dq, bad=bad: (q, dq)[bad].__setitem__(0, np.nan))
            r = zm.simulate("articulated_biped", base="stance", steps=1)
        assert r.event == ("not_finite", 10 * zm.TIMESTEP) and len(r.t) == 10
    everywhere(monkeypatch, "Controller", _FailingController)
    r = zm.simulate("articulated_biped", base="stance", steps=1)
    assert r.event == ("singular", 9 * zm.TIMESTEP) and len(r.t) == 9


WALKING = [name for name in EXPORTED if runtime.manifest()["models"][name]["rollout"]["kind"] in ("leg", "biped")]


@pytest.mark.parametrize("name", WALKING)
def test_a_mujoco_walk_given_no_margin_runs_at_the_manifests_one_default(name):
    """One margin (issue 30): the MuJoCo loops have no default of their own; a walk given none runs
    at the rollout's, as the compiled rollout does (the start below y_min: both end at the first sample)."""
    y_ref = walk.walk_options(name)["y_ref"]
    below = dict(y0=0.9 * y_ref, y_min=0.95 * y_ref)
    r, compiled = zm.simulate(name, base="stance", **below, contact="stiff"), runtime.simulate(name, **below)
    assert r.event == compiled.event == ("fell", 0.0)
    assert r.options["margin"] == compiled.options["margin"] == walk.walk_options(name)["margin"]


def test_the_leg_loop_hands_mujoco_its_timestep_and_parameters(monkeypatch):
    """A leg's MJCF has the timestep dt, the overridden parameters and the export's own
    options (link_mass, friction), and its leg model the same parameters; its keyframe is the walk's
    start (the first sample's joints: settling moves only the foot)."""
    seen, loads = _calls(monkeypatch, "model"), _calls(monkeypatch, "load")
    r = zm.simulate("articulated", base="stance", dt=5e-4, params={"m": 2.0}, link_mass=0.002, friction=0.9)
    q, dq = seen[0].pop("stance")
    assert np.abs(q - r.q[0]).max() < 1e-12 and np.abs(dq - r.dq[0]).max() < 1e-12
    assert seen == [dict(base="stance", heel=-0.03, toe=0.05, timestep=5e-4, link_mass=0.002, friction=0.9, m=2.0)]
    assert loads == [{"m": 2.0}] * 2


def test_the_leg_loop_marks_the_soles_edges_and_slides_from_x_0():
    """delta_saturated (boolean) marks delta at heel + margin and toe - margin (the prismatic leg's
    phase reaches both); the foot slides from where it was planted, at x = 0."""
    r = zm.simulate("prismatic", contact="stiff")
    low, high = r.options["heel"] + r.options["margin"], r.options["toe"] - r.options["margin"]
    assert r.delta_saturated.dtype == bool and np.array_equal(r.delta_saturated, (r.delta <= low) | (r.delta >= high))
    assert (r.delta == low).any() and (r.delta == high).any()
    assert r.foot_slip[0] == 0.0


def test_the_leg_loop_reads_its_columns_from_the_ankle_wherever_the_foot_stands(monkeypatch):
    """The whole leg started 0.25 m forward (its foot's slide) walks the same phase, translated:
    x and foot 0.25 m on, the height, the CoP from the ankle and the law's outputs the same (measured
    to 1e-13: the contact is a plane's)."""
    at_origin = zm.simulate("articulated", base="stance", contact="stiff")
    put = zm.set_state

    def put_forward(mj, data, leg, q, dq):
        put(mj, data, leg, q, dq)
        data.qpos[mj.joint("foot_x").qposadr[0]] += 0.25
        mujoco.mj_forward(mj, data)
    everywhere(monkeypatch, "set_state", put_forward)
    r = zm.simulate("articulated", base="stance", contact="stiff")
    assert r.event == at_origin.event and len(r.t) == len(at_origin.t)
    for key, by in (("x", 0.25), ("foot", 0.25), ("y", 0), ("cop", 0), ("delta", 0), ("u", 0), ("tau", 0), ("q", 0)):
        assert np.abs(getattr(r, key) - getattr(at_origin, key) - by).max() < 1e-9, key


def test_the_leg_loop_ends_not_finite_where_its_law_is_undefined(monkeypatch):
    """The compiled step not finite at sample 10 ends the phase not_finite there, with the samples
    before kept."""
    _law_changed_at(monkeypatch, _undefined)
    r = zm.simulate("articulated", base="stance", steps=1, contact="stiff")
    assert r.event == ("not_finite", 10 * zm.TIMESTEP) and len(r.t) == 10
    assert np.all(np.isfinite(r.tau)) and np.all(np.diff(r.t) > 0)


def test_a_mujoco_run_that_ends_at_its_first_sample_says_so_in_one_line(monkeypatch):
    """The law failing at sample 0 (the leg: its 2nd call, after the start's) or the state read
    there not finite (the biped) leaves nothing recorded: one line naming the model and the event."""
    with pytest.MonkeyPatch.context() as mp:
        _law_changed_at(mp, _undefined, sample=0)
        with pytest.raises(ValueError) as error:
            zm.simulate("articulated", base="stance")
    assert str(error.value) == ("rollout of articulated ended at its first sample (not_finite at t = 0 s), before "
                                "recording it: no figures")
    read = zm.read_state
    everywhere(monkeypatch, "read_state", lambda *a: (np.full(4, np.nan), read(*a)[1]))
    with pytest.raises(ValueError) as error:
        zm.simulate("articulated_biped", base="stance", steps=1)
    assert str(error.value) == ("rollout of articulated_biped ended at its first sample (not_finite at t = 0 s), "
                                "before recording it: no figures")


@pytest.fixture(scope="module")
def biped_step():
    return zm.simulate("articulated_biped", steps=1)


def _regularity(r):
    plant = runtime.load(r.name)
    return np.array([trunk_regularity(plant, q) for q in r.q])


# event: (what is set, the measure that must pass it: a column or function of the record)
THRESHOLDS = {"tip": ("TIP_PITCH", lambda r: np.abs(r.foot_pitch)), "slip": ("SLIP", lambda r: np.abs(r.foot_slip)),
              "singular": ("singular_min", lambda r: -_regularity(r))}


@pytest.mark.parametrize("event", sorted(THRESHOLDS))
def test_a_biped_threshold_event_ends_the_walk_at_the_first_sample_past_it(biped_step, monkeypatch, event):
    """With the threshold set to the largest value its measure takes in the first 400 samples of the
    unperturbed step, the walk is that step up to the first sample strictly past it, where it ends
    with the event (at a threshold reached, not passed, it goes on)."""
    what, measure = THRESHOLDS[event]
    values = measure(biped_step)
    k0 = int(np.argmax(values[:400]))
    k = int(np.flatnonzero(values > values[k0])[0])
    if what.isupper():
        everywhere(monkeypatch, what, values[k0])
        r = zm.simulate("articulated_biped", steps=1)
    else:
        r = zm.simulate("articulated_biped", steps=1, **{what: -values[k0]})
    assert r.event == (event, k * zm.TIMESTEP) and len(r.t) == k + 1
    assert np.array_equal(r.q, biped_step.q[:k + 1])


def test_the_biped_falls_at_the_first_sample_below_y_min(biped_step):
    y = biped_step.y
    low = int(np.argmin(y))
    assert zm.simulate("articulated_biped", steps=1, y_min=y[low]).event is None  # reached, not passed
    r = zm.simulate("articulated_biped", steps=1, y_min=np.nextafter(y[low], 1.0))
    assert r.event == ("fell", low * zm.TIMESTEP) and len(r.t) == low + 1


def _load_at(monkeypatch, sole, at, load):
    """contact_pressure as it is, but the geom ``sole``'s load read as ``load`` at sample ``at``."""
    pressure, calls = zm.contact_pressure, []

    def spied(mj, data, geom, *body):
        out = pressure(mj, data, geom, *body)
        if geom == mj.geom(sole).id:
            calls.append(1)
            if len(calls) == at + 1:
                return (out[0], load, *out[2:])
        return out
    everywhere(monkeypatch, "contact_pressure", spied)


@pytest.mark.parametrize("event, sole, at, load", [("foot_lift", "sole", 10, 0.0), (None, "sole", 10, 0.5),
                                                    ("scuff", "swing_sole", 500, 1e-9)])
def test_the_biped_lifts_at_no_stance_load_and_scuffs_at_any_swing_load_in_the_air(monkeypatch, event, sole, at, load):
    """The stance sole carrying nothing (its pressure exactly 0) ends the walk foot_lift, carrying
    0.5 N does not; the swing sole touching anything (1 nN) while its path is above the ground ends
    it scuff; at that sample, the one the load is read at (contact_pressure stood in there)."""
    _load_at(monkeypatch, sole, at, load)
    r = zm.simulate("articulated_biped", base="stance", steps=1)
    assert r.event == (None if event is None else (event, at * zm.TIMESTEP))
    assert (len(r.t) == at + 1) is (event is not None)


def test_a_leg_in_mujoco_ends_at_the_plants_events_as_a_biped_does(monkeypatch):
    """The plant's checks of MuJoCo's contact (plant_event) end a leg's phase too: its foot pitching
    or sliding past TIP_PITCH or SLIP (each set to its measure's largest value in the first 400
    samples of the unperturbed phase) ends it tip or slip at the first sample past it; its stance
    sole carrying nothing at sample 10 (contact_pressure stood in there) ends it foot_lift there."""
    free = zm.simulate("articulated", base="stance", margin=FLAT_FOOT_MARGIN, contact="stiff")
    assert free.event is None
    for event, what, measure in (("tip", "TIP_PITCH", free.foot_pitch), ("slip", "SLIP", free.foot_slip)):
        limit = np.abs(measure[:400]).max()
        first = int(np.argmax(np.abs(measure) > limit))
        with pytest.MonkeyPatch.context() as mp:
            everywhere(mp, what, limit)
            ended = zm.simulate("articulated", base="stance", margin=FLAT_FOOT_MARGIN, contact="stiff")
        assert first >= 400 and ended.event == (event, first * zm.TIMESTEP) and len(ended.t) == first + 1
    _load_at(monkeypatch, "sole", 10, 0.0)
    lifted = zm.simulate("articulated", base="stance", margin=FLAT_FOOT_MARGIN, contact="stiff")
    assert lifted.event == ("foot_lift", 10 * zm.TIMESTEP) and len(lifted.t) == 11


def test_the_biped_records_heights_and_the_zmp_from_the_stance_ankle_over_two_steps():
    """y is the trunk's height above the stance ankle, and (swing_x - foot, swing_y) the swing ankle
    from it: the model's trunk(q) and swing_foot(q) to 20 and 10 um (measured 1.6, 4.1 and 0.8 um: the
    contact's sink and the foot's pitch aside); after the first landing the stance ankle is a step on
    and zmp, taken from it, is at delta (measured 4 nm; within 1 um in the median); each new stance
    foot slides from where it landed; the runtime's record columns come first, all of the run's
    length; the options say the engine and substeps, the summary the steps."""
    r = zm.simulate("articulated_biped", steps=2, margin=FLAT_FOOT_MARGIN, contact="stiff")
    plant = runtime.load("articulated_biped")
    landed = np.flatnonzero(r.stepped)
    assert r.event is None and len(landed) == 2
    assert np.abs(r.y - [plant.trunk(q)[1] for q in r.q]).max() < 2e-5
    swing = np.array([plant.swing_foot(q) for q in r.q])
    assert np.abs(r.swing_y - swing[:, 1]).max() < 1e-5 and np.abs(r.swing_x - r.foot - swing[:, 0]).max() < 1e-5
    assert abs(r.foot[landed[0]] - r.options["step_length"]) < 1e-3
    after = slice(landed[0] + 50, len(r.t))
    assert np.median(np.abs(r.zmp - r.delta)[after]) < 1e-6
    assert r.foot_slip[landed].tolist() == [0.0, 0.0]  # each new stance foot's slide from where it landed
    names = runtime.walk.record_names("articulated_biped")
    assert list(r.columns)[:len(names)] == names and all(len(c) == len(r.t) for c in r.columns.values())
    assert (r.options["engine"], r.options["substeps"], r.summary["steps"]) == ("mujoco", 1, 2)


@pytest.mark.parametrize("name", ["articulated", "articulated_biped"])
def test_mujoco_going_unstable_ends_the_walk_not_finite_after_recording_the_sample(monkeypatch, name):
    """MuJoCo's instability warning (read by _unstable, stood in to say so at sample 10) ends either
    loop not_finite there, that sample recorded."""
    calls = []
    everywhere(monkeypatch, "unstable", lambda warned: calls.append(1) or len(calls) == 11)
    r = zm.simulate(name, base="stance", steps=1, contact="stiff")
    assert r.event == ("not_finite", 10 * zm.TIMESTEP) and len(r.t) == 11


@pytest.mark.parametrize("length, out", [(0.41, True), (0.19, True), (0.4, False), (0.2, False)])
def test_a_biped_leg_out_of_its_declared_range_ends_the_walk_out_of_range(monkeypatch, length, out):
    """The prismatic biped's stance leg length read as ``length`` at sample 10 (read_state stood in):
    past its declared range [0.2, 0.4] the walk ends out_of_range there; at an end of it, it goes on."""
    _state_changed_at_sample_10(monkeypatch, lambda q, dq: q.__setitem__(1, length))
    r = zm.simulate("prismatic_biped", base="stance", steps=1, contact="stiff")
    assert (r.event == ("out_of_range", 10 * zm.TIMESTEP)) is out and (len(r.t) == 11) is out


@pytest.mark.parametrize("options", SHARED)
def test_bad_input_gets_the_runtimes_errors(options):
    name = options.pop("name", "articulated")
    with pytest.raises((ValueError, TypeError)) as compiled:
        runtime.simulate(name, **options)
    with pytest.raises(type(compiled.value)) as caught:
        zm.simulate(name, **options)
    assert str(caught.value) == str(compiled.value) and "\n" not in str(caught.value)


def test_cli_simulate_engine_mujoco_prints_and_plots_the_mujoco_runs_cop(tmp_path, monkeypatch, capsys):
    """In process (a mutation tool sees what it reaches): --engine mujoco prints the walk's rows and
    the CoP's, and --plot draws plot_cop of the MuJoCo run, not the compiled rollout's figure."""
    from zmpkit.runtime import cli, plots
    drawn = []
    everywhere(monkeypatch, "plot_cop", lambda r, path: drawn.append(("plot_cop", r)))
    monkeypatch.setattr(plots, "figure9", lambda r, path: drawn.append(("figure9", r)))
    monkeypatch.chdir(tmp_path)
    assert cli.main(["simulate", "articulated", "--engine", "mujoco", "--contact", "stiff", "--plot", "c.png"]) == 0
    [(figure, r)] = drawn
    assert figure == "plot_cop" and r.name == "articulated" and r.options["engine"] == "mujoco"
    out = capsys.readouterr().out
    rows = {**cli.summary_rows(r, True), **zm.summary_rows(r)}
    assert all(f"{value}" in out for value in rows.values()) and "CoP - delta" in out
    assert re.search(r"\noutcome +walked 1 single-support phase, as asked\n", out) and "none" not in out


def test_cli_simulate_engine_mujoco_and_export(tmp_path):
    from zmpkit.runtime import cli
    out = tmp_path / "a.xml"
    assert cli.main(["export-mjcf", "articulated", "-o", str(out)]) == 0
    assert out.read_text() == zm.model("articulated")
    proc = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "simulate", "articulated", "--engine", "mujoco",
                           "--csv", str(tmp_path / "w.csv"), "--plot", str(tmp_path / "w.png")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "CoP - delta" in proc.stdout and (tmp_path / "w.png").stat().st_size > 0
    assert "cop" in (tmp_path / "w.csv").read_text().splitlines()[0].split(",")
    bad = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "export-mjcf", "point_mass"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "not a chain of links" in bad.stderr


# achieved (python benchmarks/mujoco_walk.py; 3 g feet, declared): CoP - delta RMS / p99 without 20 ms
# after each landing 0.092 / 0.178 mm (articulated_biped), 0.072 / 0.201 mm (prismatic_biped); max
# without 2 ms after each contact change 0.17 / 0.10 mm; foot pitch 4.6e-5 / 8.3e-5 rad; slip ~0.03-0.05
# mm. Bounds: the goal (RMS 0.5 mm, p99 1 mm, pitch 0.01 rad), ~3-5x tighter where it allows.
BIPED_BOUNDS = {"cop_error_rms": 0.3e-3, "cop_error_p99": 1e-3, "cop_error_max_settled": 0.5e-3,
                "foot_pitch_max": 2e-3, "foot_slip_max": 0.5e-3}


@pytest.fixture(scope="module", params=["articulated_biped", "prismatic_biped"])
def biped_walks(request):
    """Each biped with the paper's masses (and 3 g feet), 20 steps in MuJoCo, under each controller."""
    return request.param, {law: zm.simulate(request.param, base="stance", controller=law, margin=FLAT_FOOT_MARGIN, contact="stiff")
                           for law in ("mass_aware", "massless")}


@pytest.mark.slow  # 20-step MuJoCo walks of each biped (the module fixture)
def test_the_mass_aware_law_walks_20_steps_in_mujoco_with_the_cop_at_delta(biped_walks):
    """Issue 10's goal: no fall, CoP - delta RMS <= 0.5 mm and p99 <= 1 mm (20 ms after each landing
    left out), foot pitch < 0.01 rad; held to BIPED_BOUNDS."""
    _, walks = biped_walks
    r = walks["mass_aware"]
    s = r.summary
    assert r.event is None and r.steps == 20 and s["controller"] == "mass_aware"
    for key, bound in BIPED_BOUNDS.items():
        assert s[key] <= bound, (key, s[key])
    assert abs(s["mean_speed"] - s["v_ref"]) <= 0.02 * s["v_ref"] and s["rms_height_error"] <= 1e-3
    assert np.flatnonzero(r.landing)[0] == 0 and r.landing.sum() == r.steps + 1  # the start and every landing
    assert np.all(np.diff(r.foot[r.stepped]) > 0.5 * r.options["step_length"])  # each landing a step ahead
    for key in ("cop", "foot_pitch", "foot_slip", "q", "tau", "delta", "x", "y", "zmp", "phase", "swing_y"):
        assert len(getattr(r, key)) == len(r.t)


@pytest.mark.slow  # 20-step MuJoCo walks of each biped (the module fixture)
def test_the_massless_law_falls_in_its_first_step_in_mujoco(biped_walks):
    """The paper's law on the robot with massive legs: it falls before its second step (zmpkit's own
    rollout at the same 0.25 ms step tips in step 1 too), with the CoP far from delta: the articulated
    biped's RMS over 20 x the mass-aware law's; the prismatic biped's ankle torque tips its foot at
    once (in the first millisecond, reached 0.8 ms, where its rollout tips at t = 0)."""
    name, walks = biped_walks
    r, aware = walks["massless"], walks["mass_aware"]
    assert r.event is not None and r.event[0] in ("tip", "foot_lift", "fell") and r.steps == 0
    if name == "prismatic_biped":
        assert r.event[1] <= 1e-3
    else:
        assert r.summary["cop_error_rms"] > 20 * aware.summary["cop_error_rms"]
    compiled = runtime.simulate(name, controller="massless", dt=zm.TIMESTEP, margin=r.options["margin"])
    assert compiled.event[0] == "tip" and compiled.steps == r.steps


def test_a_biped_walk_in_mujoco_ends_singular_where_the_trunk_chain_is():
    """The C rollout's singular test in the MuJoCo loop: the trunk chain's regularity below singular_min
    (the default walk's falls from 0.859 to 0.816 in its first steps) ends both runs singular, the
    MuJoCo one at the first sample whose measured coordinates are below it."""
    SINGULAR_MIN = 0.84
    r = zm.simulate("articulated_biped", singular_min=SINGULAR_MIN, steps=3, contact="stiff")
    compiled = runtime.simulate("articulated_biped", singular_min=SINGULAR_MIN, dt=zm.TIMESTEP,
                                margin=r.options["margin"], steps=3)
    assert r.event[0] == compiled.event[0] == "singular" and r.t[-1] > 0.1
    leg = runtime.load("articulated_biped")
    regularity = [trunk_regularity(leg, q) for q in r.q]
    assert regularity[-1] < SINGULAR_MIN <= min(regularity[:-1])
    assert abs(r.event[1] - compiled.event[1]) <= 10 * zm.TIMESTEP  # measured: the same sample (0.347 s)


@pytest.mark.parametrize("name, q, h", [("articulated_biped", [0.3, -0.45, -0.2, 0.35], 0.0),
                                        ("articulated_biped", [0.3, -0.45, -0.2, 0.35], 0.03),
                                        ("prismatic_biped", [0.2, 0.33, -0.25, 0.3], 0.0)])
def test_support_exchange_keeps_every_body_where_it_is_and_as_it_moves(name, q, h):
    """Rerooting MuJoCo's tree at the swing foot changes coordinates, not the robot: every body origin's
    position and velocity and both feet's pitch and pitch rate are kept (to rounding), and the feet
    swap roles. Both bipeds (the prismatic one's slides move a body off its parent's origin). Also
    with the stance foot's body ``h`` above its root's slide joints (an ankle height: the export puts
    the foot at (0, 0, h); the shipped bipeds have h = 0): the new root goes h below the new stance ankle."""
    mj, data, leg = zm.compile_model(name, base="stance")
    mj.body_pos[mj.body("foot").id][2] = h
    chains = zm.chains.Chains(leg, runtime.walk.model_rollout(name)[1]["constants"])
    rng = np.random.default_rng(3)
    q = np.array(q)
    zm.set_state(mj, data, leg, q, rng.uniform(-1, 1, 4))
    data.qvel[:3] = rng.uniform(-0.1, 0.1, 3)
    data.qvel[-1] = 0.3
    mujoco.mj_forward(mj, data)
    before = _bodies(mj, data)
    feet = [mj.body("foot").id, mj.body("swing_foot").id]
    turns = [(zm.pitch(data, b), _velocity(mj, data, b)[1]) for b in feet]
    assert zm.chains.reroot(mj, data, chains, runtime.walk.walk_options(name)["q_guess"]) is not None
    after = _bodies(mj, data)
    for point, v in zip(*before):  # each point is still some body's origin, moving as before
        k = np.argmin(np.abs(after[0] - point).sum(axis=1))
        assert np.abs(after[0][k] - point).max() < 1e-12 and np.abs(after[1][k] - v).max() < 1e-9
    swapped = [(zm.pitch(data, b), _velocity(mj, data, b)[1]) for b in reversed(feet)]
    assert np.allclose(swapped, turns, rtol=0, atol=1e-9)


def test_support_exchange_out_of_reach_is_none_and_places_no_foot():
    """_reroot returns None when the new stance chain cannot reach the trunk, without placing the
    other foot from a trunk it has not placed."""
    mj, data, leg = zm.compile_model("articulated_biped", base="stance")
    chains = zm.chains.Chains(leg, runtime.walk.model_rollout("articulated_biped")[1]["constants"])
    zm.set_state(mj, data, leg, np.array([0.3, -0.45, -0.2, 0.35]), np.zeros(4))
    placed = []
    chains.place_trunk = lambda q, target: None
    chains.place_foot = lambda q, target: placed.append(q) or q
    assert zm.chains.reroot(mj, data, chains, [0.5, -0.5, -0.5, 0.5]) is None and placed == []


def _velocity(mj, data, body):
    v = np.zeros(6)
    mujoco.mj_objectVelocity(mj, data, mujoco.mjtObj.mjOBJ_XBODY, body, v, 0)  # at the body frame's origin
    return v


def _bodies(mj, data):
    """Every body origin that is a chain point (position, linear velocity)."""
    return data.xpos[1:].copy(), np.array([_velocity(mj, data, b)[3:] for b in range(1, mj.nbody)])


def test_cli_walks_a_biped_in_mujoco_with_its_options(tmp_path):
    from zmpkit.runtime import cli
    csv, png, gif = tmp_path / "b.csv", tmp_path / "b.png", tmp_path / "b.gif"
    proc = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "simulate", "articulated_biped", "--engine",
                           "mujoco", "--steps", "1", "--controller", "mass_aware", "--csv", str(csv), "--plot", str(png),
                           "--animate", str(gif)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "20 ms after each landing" in proc.stdout
    rows = proc.stdout.splitlines()
    assert next(r for r in rows if r.startswith("outcome")).split(None, 1)[1] == "walked the 1 step asked"
    assert "mass_aware" in proc.stdout and png.stat().st_size > 0 and gif.read_bytes()[:6] == b"GIF89a"
    header = csv.read_text().splitlines()[0].split(",")
    assert {"cop", "foot_pitch", "foot_slip", "zmp", "theta4"} <= set(header)
    for argv, says in ((["articulated", "--steps", "3"], "single-support phase"),
                       (["articulated", "--controller", "massless"], "do not apply to articulated"),
                       (["articulated_biped", "--param", "m_link=-1"], "parameter 'm_link'")):
        bad = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "simulate", *argv, "--engine", "mujoco"],
                             capture_output=True, text=True)
        assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and says in bad.stderr, bad.stderr
    assert cli  # imported in-process too: the flags are built from the manifest


def test_the_plants_joint_friction_and_mu_go_into_the_mjcf():
    """viscous/coulomb per coordinate become MuJoCo damping/frictionloss of the k-th derived joint,
    left out where zero; mu is the contact's friction."""
    text = zm.model("articulated_biped", base="stance", damping=[0.002, 0, 0, 0], frictionloss=[0, 0.01, 0, 0], friction=0.6)
    root = ET.fromstring(text)
    joint = {j: root.find(f".//joint[@name='{j}']").attrib for j in ("hinge0", "hinge1", "hinge2")}
    assert joint["hinge0"] == dict(name="hinge0", type="hinge", axis="0 1 0", damping="0.002")
    assert joint["hinge1"] == dict(name="hinge1", type="hinge", axis="0 1 0", frictionloss="0.01")
    assert joint["hinge2"] == dict(name="hinge2", type="hinge", axis="0 1 0")
    assert root.find("default/geom").get("friction") == "0.6 0.005 0.0001"
    mj = mujoco.MjModel.from_xml_string(text)
    assert mj.dof_damping[mj.joint("hinge0").dofadr[0]] == 0.002
    assert mj.dof_frictionloss[mj.joint("hinge1").dofadr[0]] == 0.01


def _at_exactly(value, scale):
    """The float s nearest value / scale with s * scale == value (the product the walk compares)."""
    s = value / scale
    for _ in range(8):
        if s * scale == value:
            return s
        s = np.nextafter(s, np.inf if s * scale < value else -np.inf)
    raise AssertionError(f"no float s with s * {scale!r} == {value!r}")


def test_touchdown_takes_a_phase_and_a_load_reached_not_only_passed(monkeypatch):
    """Support is exchanged at LANDING_PHASE and LANDING_LOAD reached (>=): with either set to the
    very value it has at the landing sample (the load's share to the last bit of the weight the walk
    reads off MuJoCo, which is not the parameters' sum to the last bit), the walk lands at that sample
    as before."""
    loads = _swing_loads(monkeypatch)
    walked = zm.simulate("articulated_biped", base="stance", steps=1)
    landed = int(np.flatnonzero(walked.stepped)[0])  # stepped marks the sample after the touchdown
    mj = zm.compile_model("articulated_biped", base="stance")[0]
    weight = float(mj.body_subtreemass[mj.body("foot").id] * -mj.opt.gravity[2])  # as the walk reads it
    for what, value in (("LANDING_PHASE", walked.phase[landed - 1]),
                        ("LANDING_LOAD", _at_exactly(loads[landed - 1], weight))):
        with monkeypatch.context() as m:
            everywhere(m, what, value)
            r = zm.simulate("articulated_biped", base="stance", steps=1)
        assert len(r.t) > landed and r.stepped[landed] and not r.stepped[:landed].any(), what


def test_a_swing_sole_touching_with_its_path_at_the_ground_tolerance_is_no_scuff(monkeypatch):
    """scuff needs the swing foot's path strictly above ground_tolerance: the swing sole touching
    (1 nN) at sample 500 with the path there exactly at the tolerance goes on; a float above, it
    ends scuff."""
    tolerance = runtime.walk.model_rollout("articulated_biped")[1]["constants"]["ground_tolerance"]
    for height, event in ((tolerance, None), (np.nextafter(tolerance, 1.0), ("scuff", 500 * zm.TIMESTEP))):
        class AtHeight(runtime.controller.Controller):
            def __call__(self, q, dq, t):
                out = super().__call__(q, dq, t)
                return out if t != 500 * zm.TIMESTEP else (*out[:4], np.array([out[4][0], height]))
        with monkeypatch.context() as m:
            _load_at(m, "swing_sole", 500, 1e-9)
            everywhere(m, "Controller", AtHeight)
            r = zm.simulate("articulated_biped", base="stance", steps=1)
        assert r.event == event and (len(r.t) == 501) is (event is not None), height


def test_a_landing_the_biped_cannot_reroot_to_ends_the_walk_unreachable(monkeypatch):
    """Touchdown with no posture rooted at the new stance foot (_reroot stood in to find none) ends
    the walk unreachable at the touchdown sample, the samples up to it kept as they were."""
    rerooted = zm.simulate("articulated_biped", base="stance", steps=1)  # the stance-rooted plant's own step
    landed = int(np.flatnonzero(rerooted.stepped)[0])
    everywhere(monkeypatch, "reroot", lambda *args: None)
    r = zm.simulate("articulated_biped", base="stance", steps=1)
    assert r.event == ("unreachable", (landed - 1) * zm.TIMESTEP) and len(r.t) == landed
    assert np.array_equal(r.q, rerooted.q[:landed])


@pytest.mark.parametrize("name", ["articulated", "articulated_biped"])
def test_the_mujoco_walk_reports_its_own_wall_time(name):
    """The summary's wall time is the loop's: positive and within the call's (the MJCF's build,
    the settle and the summary outside it)."""
    import time

    start = time.perf_counter()
    r = zm.simulate(name, steps=1)
    elapsed = time.perf_counter() - start
    assert 0 < r.summary["wall_time"] < elapsed


def test_the_leg_loop_ends_where_the_rollouts_own_event_check_says():
    """Each MuJoCo sample of a leg is checked by NAME_events, the compiled rollout's check: the printed
    law's phase ends singular at the first sample whose trunk chain's regularity is below
    singular_min (as the compiled rollout would), not later at foot_lift as a loop of its own did."""
    r = zm.simulate("articulated", base="stance", law="printed", contact="stiff")
    leg = runtime.load("articulated")
    regularity = [trunk_regularity(leg, q) for q in r.q]
    assert r.event[0] == "singular" and regularity[-1] < r.options["singular_min"] <= min(regularity[:-1])
    assert np.all(r.u < 0)


@pytest.mark.parametrize("name", WALKING)
def test_a_mujoco_walks_controller_side_events_are_the_compiled_checks(monkeypatch, name):
    """One event check (issue 30): every MuJoCo sample's record row goes to NAME_state_events, the
    rollout's compiled check less the plant reaction MuJoCo measures itself; the event it names at
    sample 10 ends the walk there, with that row recorded as the loop filled it."""
    from zmpkit.runtime.controller import Controller
    real, rows = Controller.state_events, []

    def spied(self, p, row):
        rows.append(row.copy())
        return "fell" if len(rows) == 11 else real(self, p, row)
    monkeypatch.setattr(Controller, "state_events", spied)
    r = zm.simulate(name, base="stance", margin=FLAT_FOOT_MARGIN, contact="stiff")
    assert r.event == ("fell", 10 * zm.TIMESTEP) and len(r.t) == len(rows) == 11
    offset = {slot["name"]: slot["offset"] for slot in runtime.manifest()["models"][name]["rollout"]["record"]}
    assert [row[offset["y"]] for row in rows] == r.y.tolist() and [row[offset["t"]] for row in rows] == r.t.tolist()
