"""benchmarks/lipm_baseline.py, the textbook LIPM baseline of issue 32 (Kajita's preview control with a
DCM stabiliser) on the same floating plant through the driver's controller_step hook: its CoM is the
declared bodies', its preview servo tracks a ZMP reference ahead of time, and it walks."""
import importlib.util

import numpy as np
import pytest

from support.paths import ROOT

pytest.importorskip("mujoco")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402

_spec = importlib.util.spec_from_file_location("zmpkit_lipm_baseline", ROOT / "benchmarks" / "lipm_baseline.py")
lipm = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lipm)


@pytest.mark.parametrize("name", ["articulated_biped", "prismatic_biped"])
def test_the_bodies_centre_of_mass_is_mujocos_of_the_stance_rooted_export(name):
    """BodyCoM at random states equals MuJoCo's subtree CoM of the export's chain (every declared body;
    the stance foot, MuJoCo's own body, left out) to 1e-6 m (MuJoCo's bodies without declared mass
    carry FILLER_MASS, 1e-6 kg: 1.7e-7 m on the prismatic biped), and its Jacobian the finite difference."""
    import mujoco
    model = runtime.load(name)
    com = lipm.BodyCoM(model)
    mj = mujoco.MjModel.from_xml_string(zm.model(name, base="stance"))
    data = mujoco.MjData(mj)
    rng = np.random.default_rng(3)
    q_guess = np.array(runtime.walk.walk_options(name)["q_guess"])
    for _ in range(5):
        q = q_guess + rng.normal(0, 0.1, len(q_guess))
        zm.set_state(mj, data, model, q, np.zeros(len(q)))
        want = data.subtree_com[mj.body("link0").id][[0, 2]] - data.xpos[mj.body("foot").id][[0, 2]]
        c, J = com(q)
        np.testing.assert_allclose(c, want, rtol=0, atol=1e-6)
        step = 1e-7
        numeric = np.array([(com(q + step * e)[0] - c) / step for e in np.eye(len(q))]).T
        np.testing.assert_allclose(J, numeric, atol=1e-6)


def test_the_preview_servo_tracks_a_zmp_step_and_moves_before_it():
    """Kajita 2003's servo on a 5 cm step of the ZMP reference at 0.5 s: the cart-table's ZMP is a
    quarter of the way there the period before the step (the preview), under 2 % 0.25 s before, and
    within 10 um of it 0.5 s after."""
    servo = lipm.PreviewControl(0.2, 9.81)
    servo.start(0.0)
    at = int(0.5 / servo.T)
    ref = lambda k: 0.05 * (k >= at)  # noqa: E731
    zmp = []
    for k in range(2 * at):
        zmp.append(servo.c @ servo.x)
        servo.advance(np.array([ref(k + j) for j in range(servo.N + 1)]))
    assert zmp[at - 1] > 0.25 * 0.05 and abs(zmp[at // 2]) < 0.02 * 0.05  # 0.25 s before: barely moved
    assert abs(zmp[-1] - 0.05) < 1e-5


def test_a_control_period_that_does_not_divide_the_pattern_period_is_one_line():
    with pytest.raises(ValueError, match=r"^option 'dt' = 0.00075 s: the LIPM baseline's 5 ms pattern period must "
                                         r"be a whole number of control periods$"):
        lipm.walk("articulated_biped", 1, 1e-3, control_dt=7.5e-4, dt=2.5e-4)


@pytest.mark.slow
def test_the_lipm_baseline_walks_a_step_on_the_stiff_floating_plant():
    """One step asked of the baseline on the floating plant (stiff contact, 0.25 ms, the true state):
    it lands it, its commanded ZMP (delta) always inside the sole narrowed by the margin, and the
    plant's CoP within 1 cm of it (the LIPM leaves the legs' inertia out: millimetres, not zmpkit's 0.1 mm)."""
    r = lipm.walk("articulated_biped", 1, 1e-3)
    assert r.options["native"] is False and r.options["base"] == "floating"
    assert r.steps == 1 and r.event is None
    opts = r.options
    assert np.all(r.delta >= opts["heel"] + 1e-3 - 1e-12) and np.all(r.delta <= opts["toe"] - 1e-3 + 1e-12)
    assert r.summary["cop_error_max"] < 0.01 and r.summary["foot_pitch_max"] < 0.02
