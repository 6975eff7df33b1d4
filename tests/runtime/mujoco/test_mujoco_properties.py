"""Property tests (Hypothesis) of the MuJoCo bridge's options (issue 35): random values of every
option of mujoco.model() and mujoco.simulate() either build and step, or are refused with one line
naming the option; never another exception, never a NaN in the state."""
import math
import re

import numpy as np
import pytest

# Hypothesis draws other examples each run: a mutant's verdict would not be reproducible.
pytestmark = pytest.mark.no_mutation

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from hypothesis import HealthCheck, event, given, settings, strategies as st  # noqa: E402

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402

EXPORTED = [name for name, entry in runtime.manifest()["models"].items() if "error" not in entry["mjcf"]]  # every model with a skeleton
ODD = st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -0.0, True, None, "1", b"12", {}, [[0.5]]])
REAL = st.one_of(st.floats(-2.0, 2.0), st.integers(-3, 3), ODD)


def _mostly(good):
    """Seven in eight values from ``good`` (valid or near it), the rest anything."""
    anything = st.one_of(st.lists(REAL, max_size=6), REAL)
    return st.integers(0, 7).flatmap(lambda draw: good if draw else anything)


CONTACT = {
    "contact": _mostly(st.sampled_from(["default", "stiff"])),
    "cone": _mostly(st.sampled_from(["pyramidal", "elliptic"])),
    "solref": _mostly(st.tuples(st.floats(1e-4, 0.1), st.floats(0.1, 2.0))
                      | st.tuples(st.floats(-1e5, -1.0), st.floats(-100.0, 0.0))),
    "solimp": _mostly(st.tuples(st.floats(0.5, 0.9), st.floats(0.9, 0.9999), st.floats(1e-7, 1e-2))
                      | st.tuples(st.floats(0.5, 0.9), st.floats(0.9, 0.9999), st.floats(1e-7, 1e-2),
                                  st.floats(0.0, 1.0), st.floats(0.5, 4.0))),
    "noslip_iterations": _mostly(st.integers(0, 50)),
    "friction": _mostly(st.floats(0.0, 2.0)),
    "link_mass": _mostly(st.floats(1e-4, 1.1)),
}
JOINT = _mostly(st.floats(-0.01, 1.0) | st.lists(st.floats(-0.01, 1.0), min_size=1, max_size=5))
MJCF = {**CONTACT, "timestep": _mostly(st.floats(1e-5, 1e-3)), "damping": JOINT, "frictionloss": JOINT}


def _one_line_naming_one_of(error, keys):
    """zmpkit's refusal: one line that begins by naming an option given (not Python's TypeError
    about a call, which may quote a keyword too)."""
    message = str(error)
    assert "\n" not in message and re.match(r"(unknown )?option(s|\(s\))? \[?'", message), message
    assert any(f"'{key}" in message for key in keys), message


def _finite(*arrays):
    return all(np.all(np.isfinite(a)) for a in arrays)


@settings(max_examples=30, deadline=None)
@given(name=st.sampled_from(EXPORTED), options=st.fixed_dictionaries({}, optional=MJCF))
def test_random_mjcf_options_build_and_step_as_given_or_are_refused_in_one_line(name, options):
    """What model() accepts MuJoCo compiles and steps to a finite state, holding the values as given
    (within its own limits: nothing it would clamp); the rest is a ValueError (TypeError for a
    value of the wrong type) naming the option."""
    try:
        text = zm.model(name, **options)
    except (ValueError, TypeError) as error:
        _one_line_naming_one_of(error, options)
        event("refused")
        return
    event("built")
    mj = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(mj)
    with zm.engine.warnings_kept([]):
        for _ in range(20):
            mujoco.mj_step(mj, data)
    assert _finite(data.qpos, data.qvel)
    sole = mj.geom("left_sole").id  # the default plant's (the floating robot's) stance sole
    dmin, dmax, width, mid, power = mj.geom_solimp[sole]
    assert mujoco.mjMINIMP <= dmin <= dmax <= mujoco.mjMAXIMP and mujoco.mjMINIMP <= mid <= mujoco.mjMAXIMP
    assert width > 0 and power >= 1 and mj.geom_friction[sole][0] >= mujoco.mjMINMU
    assert mj.geom_solref[sole].min() > 0 or mj.geom_solref[sole].max() < 0
    assert np.all(mj.dof_damping >= 0) and np.all(mj.dof_frictionloss >= 0)
    if "friction" in options:
        assert mj.geom_friction[sole][0] == options["friction"]
    cones = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
    assert mj.opt.cone == cones[options.get("cone", "pyramidal")]


WALK = {**CONTACT,
        "margin": _mostly(st.floats(0.0, 0.03)),
        "dt": _mostly(st.sampled_from([2.5e-4, 5e-4, 1e-3])),
        "substeps": _mostly(st.integers(0, 3)),
        "sink": _mostly(st.floats(0.0, 1e-4)),
        "mu": _mostly(st.floats(0.1, 1.0))}


@pytest.mark.slow
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(["articulated", "articulated_biped"]), options=st.fixed_dictionaries({}, optional=WALK))
def test_random_mujoco_walk_options_run_finite_or_are_refused_in_one_line(name, options):
    """mujoco.simulate with random MJCF and walk options (its first 400 samples, walk.horizon's
    own refusals kept): a run whose state is finite but for the last sample of a run that ends
    not_finite, or one line naming an option (the leg refuses the biped's own as unknown)."""
    real = runtime.walk.horizon
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(runtime.walk, "horizon", lambda table, opts: min(real(table, opts), 400))
        try:
            r = zm.simulate(name, steps=1, **options)
        except (ValueError, TypeError) as error:
            if str(error).startswith("rollout of "):  # the run ended at its first sample: said so, one line
                assert "\n" not in str(error)
            else:
                _one_line_naming_one_of(error, options)
            event("refused")
            return
    event(f"ran: {r.event[0] if r.event else 'completed'}")
    finite = np.isfinite(r.q).all(axis=1) & np.isfinite(r.dq).all(axis=1)
    assert finite[:-1].all() and (finite[-1] or r.event[0] == "not_finite")
    assert r.options["engine"] == "mujoco" and len(r.t) <= 400


def test_a_link_mass_mujoco_refuses_is_one_line_naming_it():
    """Hypothesis's find: link_mass 3.9e-63 kg passes zmpkit's range (> 0) and MuJoCo refuses a moving
    body below its mjMINVAL in two lines; the export says so in one, naming the option given."""
    with pytest.raises(ValueError) as error:
        zm.compile_model("articulated", link_mass=3.923654355126816e-63)
    _one_line_naming_one_of(error.value, ["link_mass"])
    assert "MuJoCo refuses the model of articulated" in str(error.value)
