"""The walk on the floating-base plant (issue 31): support exchanged through contact alone, the
massless single-support check, the first step against the stance-rooted plant's at the trunk's
inertia floor, and today's mass-aware controller's figures on it (results, not defects)."""
import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit.runtime import mujoco as zm  # noqa: E402
from zmpkit.runtime.mujoco import chains, contact_bias, plants  # noqa: E402


def _first_step(r):
    """The samples before the first landing (all of them if none)."""
    landed = np.flatnonzero(r.columns["stepped"])
    return slice(0, landed[0] if landed.size else len(r.t))


@pytest.mark.slow
def test_support_passes_from_foot_to_foot_through_contact_alone(monkeypatch):
    """prismatic_biped, 2 steps on the floating plant: the stance column changes at each landing,
    the tree is never rerooted, and both soles carry load together for some samples."""
    def no_reroot(*args, **kwargs):
        raise AssertionError("the floating plant rerooted")
    monkeypatch.setattr(chains, "reroot", no_reroot)
    monkeypatch.setattr(plants, "reroot", no_reroot)
    r = zm.simulate("prismatic_biped", base="floating", steps=2, contact="stiff")
    assert r.event is None and r.summary["steps"] == 2
    stance = r.columns["stance"]
    assert stance[0] == 0 and set(np.unique(stance)) == {0, 1}
    assert np.count_nonzero(np.diff(stance)) == 2  # one swap per landing
    assert r.options["base"] == "floating" and r.options["double_support"] > 0
    assert np.abs(r.columns["trunk_pitch"]).max() < 1e-6  # the hips hold the trunk upright


@pytest.mark.slow
def test_the_massless_legs_single_support_cop_is_delta_on_the_floating_plant():
    """articulated, one single-support phase: the CoP and delta of the same sample within 0.1 mm
    once the contact has settled after each change of the contact set (as on the stance-rooted plant,
    on the tuned contact: under MuJoCo's default one it slips at 19.75 ms)."""
    r = zm.simulate("articulated", base="floating", contact="stiff")
    assert r.event is None and r.options["base"] == "floating"
    assert r.summary["cop_error_max_settled"] < 1e-4 and r.summary["cop_error_rms"] < 2e-5


@pytest.mark.slow
def test_at_the_trunk_inertia_floor_the_first_step_is_the_stance_rooted_plants():
    """The zero-inertia limit: the floating plant's first step (prismatic_biped, to its landing) with
    the trunk's declared inertia (I_trunk, a 0.1 m box) is the same walk as with I_trunk at 1e-10 kg m^2
    (within 1e-12 m: the hips' forces pass through the trunk's centre, so the pitch servo has almost
    nothing to hold; measured 7.8e-14 m), and that limit puts the trunk where the stance-rooted plant
    (the paper's point-mass trunk) does, within 0.15 mm, and within 50 um by the landing (measured
    0.109 mm at 17 ms, the start's transient: the floating robot also stands on its resting swing foot,
    the stance-rooted one's sole carries all its weight; 44 um at the landing)."""
    stance, declared, limit = (zm.simulate("prismatic_biped", base=base, steps=1, contact="stiff", **extra)
                               for base, extra in (("stance", {}), ("floating", {}),
                                                   ("floating", {"params": {"I_trunk": 1e-10}})))
    assert declared.options["params"].get("I_trunk") is None and limit.options["params"]["I_trunk"] == 1e-10
    m = min(_first_step(r).stop for r in (stance, declared, limit))
    assert m > 1000
    for k in ("x", "y", "delta"):
        assert np.abs(declared.columns[k][:m] - limit.columns[k][:m]).max() < 1e-12, k
    gap = np.max([np.abs(stance.columns[k][:m] - limit.columns[k][:m]) for k in ("x", "y")], axis=0)
    assert gap.max() < 1.5e-4 and gap[-1] < 5e-5, (gap.max(), gap[-1])


@pytest.mark.slow
def test_the_mass_aware_articulated_biped_walks_20_steps_on_the_floating_plant_with_the_stiff_contact():
    """Today's controller, 20 steps asked, delta kept 1 mm inside the sole: it walks them, as on the
    stance-rooted plant (its figures there: CoP - delta 1.7e-4 m max settled, foot pitch 4.6e-5 rad).
    Before the contacts' Jdot qdot was restored (runtime/mujoco/contact_bias.py) every stance contact
    of the leaf foot stood 2.7e-7 m shallower than its load needs: at 0.237 s the loaded heel reached
    zero depth, MuJoCo dropped it and the foot lifted (0 steps). Measured: CoP - delta 6.3e-5 m max
    settled, foot pitch 3.2e-5 rad; figures printed."""
    r = zm.simulate("articulated_biped", base="floating", steps=20, controller="mass_aware", margin=0.001,
                    contact="stiff")
    assert r.options["restores_bias"]
    s = r.summary
    print({k: s[k] for k in ("steps", "cop_error_rms", "cop_error_p99", "cop_error_max", "cop_error_rms_settled",
                             "cop_error_p99_settled", "cop_error_max_settled", "foot_pitch_max")}, r.event)
    assert r.event is None and s["steps"] == 20
    assert s["cop_error_max_settled"] < 2e-4 and s["foot_pitch_max"] < 1e-4


class _Enough(Exception):
    """Ends a walk once its first MuJoCo steps are recorded."""


def _recorded_steps(monkeypatch, count, **options):
    """(MjModel, [(state before, state after)]) of the first ``count`` MuJoCo steps of a Python-loop
    walk of articulated_biped on the floating plant (MuJoCo's integration state: qpos, qvel, the
    warm start, time and the ctrl the servos wrote), and the walk's ``restores_bias``."""
    mujoco_state = mujoco.mjtState.mjSTATE_INTEGRATION
    steps, seen = [], {}
    advance = plants.Floating.advance

    def state(plant):
        out = np.empty(mujoco.mj_stateSize(plant.mj, mujoco_state))
        mujoco.mj_getState(plant.mj, plant.data, out, mujoco_state)
        return out

    def recorded(plant):
        before = state(plant)
        advance(plant)
        steps.append((before, state(plant)))
        seen.update(mj=plant.mj, restores=getattr(plant, "restores_bias", None))
        if len(steps) == count:
            raise _Enough
    monkeypatch.setattr(plants.Floating, "advance", recorded)
    with pytest.raises(_Enough):
        zm.simulate("articulated_biped", base="floating", native=False, steps=1, **options)
    return seen["mj"], steps, seen["restores"]


def _replayed(mj, steps, step):
    """The states after each of ``steps`` replayed by ``step`` from the first one's start, each step
    under the ctrl the walk's servos wrote (its state before)."""
    mujoco_state = mujoco.mjtState.mjSTATE_INTEGRATION
    data, ctrl, out = mujoco.MjData(mj), mujoco.MjData(mj), []
    mujoco.mj_setState(mj, data, steps[0][0], mujoco_state)
    for before, _ in steps:
        mujoco.mj_setState(mj, ctrl, before, mujoco_state)
        data.ctrl[:] = ctrl.ctrl
        step(mj, data)
        after = np.empty(mujoco.mj_stateSize(mj, mujoco_state))
        mujoco.mj_getState(mj, data, after, mujoco_state)
        out.append(after)
    return out


def test_under_mujocos_default_contact_the_floating_walk_steps_as_mujocos_own_mj_step(monkeypatch):
    """contact="default" (what a user has): the walk's first 40 MuJoCo steps are a plain mj_step
    replay's, bit for bit (the tuned contact's Jdot qdot restoration is not applied)."""
    mj, steps, restores = _recorded_steps(monkeypatch, 40)
    assert not restores
    for k, (got, (_, want)) in enumerate(zip(_replayed(mj, steps, mujoco.mj_step), steps)):
        np.testing.assert_array_equal(got, want, err_msg=f"step {k}")


def test_under_the_stiff_contact_the_floating_walk_restores_the_contacts_bias(monkeypatch):
    """contact="stiff" (also with a setting of its own given over it): the walk's steps are
    contact_bias.step's, bit for bit, and not mj_step's."""
    for options in (dict(contact="stiff"), dict(contact="stiff", friction=0.8)):
        mj, steps, restores = _recorded_steps(monkeypatch, 40, **options)
        assert restores
        for k, (got, (_, want)) in enumerate(zip(_replayed(mj, steps, contact_bias.step), steps)):
            np.testing.assert_array_equal(got, want, err_msg=f"step {k}")
        plain = _replayed(mj, steps, mujoco.mj_step)
        assert np.abs(plain[-1] - steps[-1][1]).max() > 0
        monkeypatch.undo()


def test_the_servos_rates_follow_the_interval_they_are_updated_at():
    """Each servo's omega is min(its tuned 1000 rad/s, SERVO_RATE / (period (1 + LATENCY_PERIODS
    latency))): on a sensing walk at 1 kHz (the servos hold the senses' reading over the 1 ms sample)
    100 rad/s with the default sample of latency, 250 without, and the massless leg's single-support
    phase, stiff contact, 1 mm margin, the default senses, walks to its end (at 1000 rad/s its foot
    lifted at 0.089 s); reading MuJoCo's state at every 0.25 ms step they stay 1000 rad/s (the walks
    tuned there unchanged), at every 1 ms step 250."""
    sensed = zm.simulate("articulated", base="floating", contact="stiff", margin=0.001, sensors=zm.Sensors(),
                         control_dt=1e-3)
    assert sensed.options["servo_omegas"] == (100.0, 100.0)
    assert sensed.event is None and sensed.summary["cop_error_max"] < 2e-4, (sensed.event, sensed.summary)
    prompt = zm.simulate("articulated", base="floating", contact="stiff", margin=0.001,
                         sensors=zm.Sensors(latency=0), control_dt=1e-3)
    assert prompt.options["servo_omegas"] == (250.0, 250.0) and prompt.event is None
    fine = zm.simulate("articulated", base="floating", contact="stiff", step_trigger=-0.01)
    assert fine.options["servo_omegas"] == (1000.0, 1000.0) == (zm.settings.TRUNK_PITCH_OMEGA, zm.SWING_FOOT_OMEGA)
    coarse = zm.simulate("articulated", base="floating", contact="stiff", control_dt=1e-3, dt=1e-3, step_trigger=-0.01)
    assert coarse.options["servo_omegas"] == (250.0, 250.0)


def test_a_plant_lighter_than_the_controllers_model_starts_in_contact():
    """The legs 20 % lighter than the controller's model: under the model's first torques the plant has
    no contact equilibrium (its trunk is pushed up even in the air, 1.18 m/s^2), and settle keeps its
    best point in contact, not in the air: the walk begins with its stance sole loaded and walks into
    its first step (before: the robot 30 um above the ground, foot_lift at t = 0, no figures)."""
    r = zm.simulate("articulated_biped", steps=1, contact="stiff", params=dict(m_link=0.128),
                     controller_params=dict(m_link=0.16), native=False)
    assert r.f_y[0] > 0.5 * 15.1 and r.t[-1] > 0.1, (r.f_y[0], r.event)
