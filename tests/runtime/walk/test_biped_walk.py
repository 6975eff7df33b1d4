"""The whole biped walks (issue 9): plant and controller apart, the mass-aware law against the
paper's massless law, zero leg masses against the massless model, each new event, and the recorded
ZMP against the hand Newton-Euler of test_biped_derive (a route the rollout does not compute)."""
import subprocess
import sys

import numpy as np
import pytest

from support import newton_euler_biped as hand
from zmpkit import runtime
from zmpkit.runtime import walk

# the paper's two bipeds by name, not the manifest's kind: the bounds below are their achieved figures,
# and support/newton_euler_biped.py writes their dynamics by hand
BIPEDS = ("articulated_biped", "prismatic_biped")
# achieved at the default gaits: |zmp - delta| 5.6e-17 m; speed error 6.5e-5 (articulated) and
# 9.4e-5 (prismatic) of v_ref; height RMS 2.1e-6 m and 2.4e-7 m. Bounds ~25-200x that.
ZMP_TOL = 1e-14
SPEED_TOL = 1e-3
HEIGHT_TOL = 5e-5


@pytest.fixture(scope="module", params=BIPEDS)
def mass_aware(request):
    return walk.simulate(request.param)


def test_mass_aware_law_walks_with_the_zmp_exactly_at_delta(mass_aware):
    r, s = mass_aware, mass_aware.summary
    o = r.options
    assert o["controller"] == "mass_aware"
    assert r.event is None and r.steps == 20
    assert s["zmp_error_max"] <= ZMP_TOL
    assert np.all((r.zmp >= o["heel"] - ZMP_TOL) & (r.zmp <= o["toe"] + ZMP_TOL))
    assert abs(s["mean_speed"] - o["v_ref"]) <= SPEED_TOL * o["v_ref"]
    assert s["rms_height_error"] <= HEIGHT_TOL
    assert r.delta_saturated.any()  # the ZMP does reach the sole's edges: the exactness matters there
    # the swing foot lifts and lands: it is on the ground at every landing and above it mid-step
    assert np.all(np.abs(r.swing_y[r.stepped]) < 1e-11)  # achieved 4.3e-13 m (articulated), 1.3e-14 m
    assert np.all(r.swing_y[(r.phase > 0.4) & (r.phase < 0.6)] > 0.5 * o["clearance"])


# by name: the step each paper biped tips in is its printed figure
@pytest.mark.parametrize("name, tipped_in_step", [("articulated_biped", 1), ("prismatic_biped", 0)])
def test_massless_law_on_the_real_plant_tips(name, tipped_in_step):
    """The paper's experiment: its law neglects the legs' masses (and the 3 g feet), the actual ZMP
    misses delta by millimetres (RMS 7.9 mm articulated, 4.1 mm prismatic) and leaves the sole."""
    r = walk.simulate(name, controller="massless")
    assert r.event is not None and r.event[0] == "tip"
    assert r.steps == tipped_in_step
    assert r.summary["zmp_error_rms"] > 2e-3


# by name: each paper biped, its paper leg and the masses that vanish in it
@pytest.mark.parametrize("name, paper, masses", [("articulated_biped", "articulated", {"m_link": 4, "m_foot": 1}),
                                                 ("prismatic_biped", "prismatic", {"m_leg": 2, "m_foot": 1})])
def test_vanishing_leg_masses_walk_as_the_massless_model(name, paper, masses):
    """Links (and the swing foot) of 1e-4 kg (zero makes the plant's mass matrix singular), the whole
    mass at the trunk: the biped's trunk follows the massless model's 20 steps (reached: x within
    5.2e-4 m, the feet landing where the swing foot is, within its tracking error of a step ahead;
    y within 2.6e-7 m). ``masses``: each leg mass parameter and how many bodies have it."""
    trunk = runtime.load(paper).parameters["m"]
    light = {key: 1e-4 for key in masses}
    biped = walk.simulate(name, params={**light, "m_trunk": trunk - 1e-4 * sum(masses.values())})
    leg = walk.simulate(paper)
    assert biped.event is None and biped.steps == leg.steps == 20
    n = min(len(biped.t), len(leg.t))
    assert np.max(np.abs(biped.x[:n] - leg.x[:n])) < 5e-3
    assert np.max(np.abs(biped.y[:n] - leg.y[:n])) < 1e-5
    assert biped.summary["zmp_error_max"] < ZMP_TOL


@pytest.mark.parametrize("name, options, event", [
    ("articulated_biped", dict(controller="massless"), "tip"),
    ("articulated_biped", dict(mu=0.05), "slip"),
    # the controller's legs lighter than the plant's: its swing torques do not hold the swing leg up
    ("articulated_biped", dict(controller_params={"m_link": 0.1}), "scuff"),
    # started above y_ref with a short step (so the start is in reach) and ample friction: k_py pulls
    # the trunk down faster than gravity
    ("articulated_biped", dict(y0=0.27, step_length=0.02, mu=100.0), "foot_lift"),
])
def test_each_event_fires(name, options, event):
    r = walk.simulate(name, **options)
    assert r.event is not None and r.event[0] == event, r.event


@pytest.mark.parametrize("name", BIPEDS)
@pytest.mark.parametrize("friction", [0.0, 0.002])
def test_recorded_zmp_equals_newton_euler(monkeypatch, name, friction):
    """The ground reaction of the recorded motion summed by hand Newton-Euler (the forces the plant
    feels: the control minus its viscous friction) puts the ZMP where the rollout recorded it."""
    r = walk.simulate(name, steps=2, viscous=friction)
    model = runtime.load(name)
    forces = r.tau - friction * r.dq
    ddq = model.forward_dynamics(r.q, r.dq, forces)
    tau, force, ankle = hand.NEWTON_EULER[name](r.q.T, r.dq.T, ddq.T, model.p)
    # achieved 4.2e-16 (torques), 3.5e-17 m (ZMP), 8.7e-16 (reaction); bounds ~25x
    assert hand.close(tau, forces.T) < 1e-14
    assert np.max(np.abs(ankle / force[1] - r.zmp)) < 1e-15
    assert hand.close(force, np.array([r.f_x, r.f_y])) < 2e-14


def test_plant_and_controller_parameters_apart():
    """The controller's parameters default to the plant's; a model error moves the ZMP off delta."""
    same = walk.simulate("articulated_biped", steps=1, params={"m_trunk": 1.0})
    assert same.summary["zmp_error_max"] < ZMP_TOL
    apart = walk.simulate("articulated_biped", steps=1, params={"m_trunk": 1.0}, controller_params={"m_trunk": 0.9})
    assert apart.summary["zmp_error_max"] > 1e-5  # reached: 6.3e-5 m


@pytest.mark.parametrize("options, match", [
    (dict(controller="mine"), "'controller'"),
    (dict(viscous=[-1.0]), "'viscous'"),
    (dict(coulomb=[0.0, 0.1]), "'coulomb' must be 4"),
    (dict(controller_params={"m": 1.0}), "no parameter 'm'"),
    (dict(params={"m_link": -0.1}), "'m_link' .* must be nonnegative"),
    (dict(x0=0.5), "'x0', 'y0'"),
    (dict(law="printed"), "unknown option"),
])
def test_bad_options_are_named(options, match):
    with pytest.raises(ValueError, match=match):
        walk.simulate("articulated_biped", **options)


def test_cli_prints_the_zmp_error_and_writes_csv_and_plot(tmp_path):
    csv_path, png = tmp_path / "walk.csv", tmp_path / "walk.png"
    out = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "simulate", "articulated_biped",
                          "--controller", "massless", "--steps", "2", "--csv", str(csv_path), "--plot", str(png),
                          "--controller-param", "m_link=0.16", "--viscous", "0"],
                         capture_output=True, text=True, check=True).stdout
    assert "ZMP error max |zmp - delta| [mm]" in out and "ZMP error RMS [mm]" in out and "stopped in step 2 of 2 at t = " in out and ": tip (" in out
    header = csv_path.read_text().splitlines()[0].split(",")
    assert {"zmp", "delta", "f_x", "f_y", "tau4", "theta4", "dtheta4"} <= set(header)
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("name", BIPEDS)
def test_skeleton_draws_both_legs_as_recorded(name):
    """NAME_skeleton, derived from the declared joints: the stance leg from its ankle to the trunk and
    the swing leg from the trunk to the swing foot, where the rollout records them (reached 5.6e-17 m)."""
    r = walk.simulate(name, steps=2)
    stance, swing = (np.asarray(points).reshape(len(r.t), -1, 2) for points in runtime.load(name).skeleton(r.q))
    origin = np.c_[r.foot, np.zeros_like(r.foot)]
    np.testing.assert_allclose(stance[:, 0], 0, atol=1e-14)
    np.testing.assert_allclose(stance[:, -1] + origin, np.c_[r.x, r.y], atol=1e-14)
    np.testing.assert_allclose(swing[:, 0], stance[:, -1], atol=1e-14)
    np.testing.assert_allclose(swing[:, -1] + origin, np.c_[r.swing_x, r.swing_y], atol=1e-14)
    # at each landing the swing foot, where it was a sample before (it moves by its tracking error:
    # reached 2.4e-6 m), is the new stance ankle, and the old stance ankle the new swing foot (reached
    # 4.2e-13 m): the drawn feet swap
    for k in np.flatnonzero(r.stepped):
        assert abs(swing[k - 1, -1, 0] + r.foot[k - 1] - r.foot[k]) < 1e-4
        np.testing.assert_allclose(swing[k, -1] + origin[k], [r.foot[k - 1], 0], atol=1e-11)


def test_cli_animates_a_biped(tmp_path):
    from PIL import Image
    out = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "simulate", "articulated_biped", "--steps", "1",
                          "--animate", str(tmp_path / "walk.gif")], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    r = walk.simulate("articulated_biped", steps=1)
    with Image.open(tmp_path / "walk.gif") as gif:
        assert gif.n_frames == len(range(0, len(r.t), 40))  # 25 frames a second of 1 ms samples
