"""The walk on the floating-base plant (issue 31): support exchanged through contact alone, the
massless single-support check, the first step against the stance-rooted plant's at the trunk's
inertia floor, and today's mass-aware controller's figures on it (results, not defects)."""
import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit.runtime import mujoco as zm  # noqa: E402
from zmpkit.runtime.mujoco import chains, plants  # noqa: E402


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
    r = zm.simulate("prismatic_biped", base="floating", steps=2)
    assert r.event is None and r.summary["steps"] == 2
    stance = r.columns["stance"]
    assert stance[0] == 0 and set(np.unique(stance)) == {0, 1}
    assert np.count_nonzero(np.diff(stance)) == 2  # one swap per landing
    assert r.options["base"] == "floating" and r.options["double_support"] > 0
    assert np.abs(r.columns["trunk_pitch"]).max() < 1e-6  # the hips hold the trunk upright


@pytest.mark.slow
def test_the_massless_legs_single_support_cop_is_delta_on_the_floating_plant():
    """articulated, one single-support phase: the CoP and delta of the same sample within 0.1 mm
    once the contact has settled after each change of the contact set (as on the stance-rooted plant)."""
    r = zm.simulate("articulated", base="floating")
    assert r.event is None and r.options["base"] == "floating"
    assert r.summary["cop_error_max_settled"] < 1e-4 and r.summary["cop_error_rms"] < 2e-5


@pytest.mark.slow
def test_at_the_trunk_inertia_floor_the_first_step_is_the_stance_rooted_plants():
    """The zero-inertia limit: with the trunk's inertia at INERTIA_FLOOR the floating plant's first
    step (prismatic_biped, to its landing) puts the trunk where the stance-rooted plant does, within
    0.15 mm, and within 50 um by the landing (measured 0.109 mm at 17 ms, the start's transient: the
    floating robot also stands on its resting swing foot, the stance-rooted one's sole carries all
    its weight; 39 um at 0.39 s)."""
    paths = [zm.simulate("prismatic_biped", base=base, steps=1) for base in ("stance", "floating")]
    m = min(_first_step(r).stop for r in paths)
    assert m > 1000
    gap = np.max([np.abs(paths[0].columns[k][:m] - paths[1].columns[k][:m]) for k in ("x", "y")], axis=0)
    assert gap.max() < 1.5e-4 and gap[-1] < 5e-5, (gap.max(), gap[-1])


@pytest.mark.slow
def test_the_mass_aware_articulated_biped_walks_20_steps_on_the_floating_plant_with_the_stiff_contact():
    """Today's controller, 20 steps asked, delta kept 1 mm inside the sole: it walks them, as on the
    stance-rooted plant (its figures there: CoP - delta 1.7e-4 m max settled, foot pitch 4.6e-5 rad).
    Before the contacts' Jdot qdot was restored (runtime/mujoco/contact_bias.py) every stance contact
    of the leaf foot stood 2.7e-7 m shallower than its load needs: at 0.237 s the loaded heel reached
    zero depth, MuJoCo dropped it and the foot lifted (0 steps). Measured: CoP - delta 6.3e-5 m max
    settled, foot pitch 3.2e-5 rad; figures printed."""
    r = zm.simulate("articulated_biped", base="floating", steps=20, controller="mass_aware", margin=0.001)
    s = r.summary
    print({k: s[k] for k in ("steps", "cop_error_rms", "cop_error_p99", "cop_error_max", "cop_error_rms_settled",
                             "cop_error_p99_settled", "cop_error_max_settled", "foot_pitch_max")}, r.event)
    assert r.event is None and s["steps"] == 20
    assert s["cop_error_max_settled"] < 2e-4 and s["foot_pitch_max"] < 1e-4
