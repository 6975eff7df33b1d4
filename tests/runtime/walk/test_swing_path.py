"""The swing foot's path (NAME_swing_path, derived in derive/biped.py): the one owner of the path
that the compiled biped rollout and the MuJoCo loop both follow."""
import numpy as np
import pytest

from support import kinds
from zmpkit import runtime

BIPEDS = kinds.compiled("biped")
STEP = dict(x_start=-0.05, trigger=0.05, rear=-0.1, front=0.1, clearance=0.02, sink=3e-5)


def _path(model, x, xd=0.0, xdd=0.0, **step):
    sigma, pos, vel, acc = model.swing_path([x, xd, xdd], list({**STEP, **step}.values()))
    return float(sigma), pos, vel, acc


@pytest.mark.parametrize("name", BIPEDS)
def test_the_path_lifts_and_lands_at_rest_and_ends_below_the_ground(name):
    model = runtime.load(name)
    sigma, pos, vel, acc = _path(model, STEP["x_start"], 0.15, 0.3)
    assert sigma == 0 and np.allclose(pos, [STEP["rear"], 0], atol=1e-15) and np.allclose(vel, 0, atol=1e-15)
    sigma, pos, vel, acc = _path(model, 0.0, 0.15, 0.3, sink=0.0)  # half way: the clearance, at the middle
    assert sigma == 0.5 and np.allclose(pos, [0.0, STEP["clearance"]], atol=1e-15)
    for x in (STEP["trigger"], 0.2):  # done (and past it): held at the front, sink below the ground, no motion
        sigma, pos, vel, acc = _path(model, x, 0.15, 0.3)
        assert sigma == 1 and np.allclose(pos, [STEP["front"], -STEP["sink"]], atol=1e-15)
        assert not np.any(vel) and not np.any(acc)
    assert _path(model, 0.0, trigger=-0.06)[0] == 1  # a step begun past the trigger is over


@pytest.mark.parametrize("name", BIPEDS)
def test_its_velocity_and_acceleration_are_the_time_derivatives_of_its_position(name):
    """Along a trunk motion x(t) = x0 + v t + a t^2 / 2, central differences of the position give
    the velocity, of the velocity the acceleration (to the differences' own truncation, ~1e-9)."""
    model = runtime.load(name)
    x0, v, a, h = -0.03, 0.15, 0.4, 1e-5
    for t in (0.05, 0.2, 0.35, 0.5):
        at = lambda s: _path(model, x0 + v * s + a * s * s / 2, v + a * s, a)  # noqa: E731
        _, _, vel, acc = at(t)
        assert np.allclose((at(t + h)[1] - at(t - h)[1]) / (2 * h), vel, rtol=0, atol=1e-8)
        assert np.allclose((at(t + h)[2] - at(t - h)[2]) / (2 * h), acc, rtol=0, atol=1e-6)


@pytest.mark.parametrize("name", BIPEDS)
def test_the_compiled_rollout_swings_its_foot_along_the_path(name):
    """The rollout's recorded swing foot height is the path's at its recorded phase (sink 0 there):
    0.08 mm for articulated_biped, held to 1 mm."""
    model = runtime.load(name)
    r = runtime.simulate(name, steps=3)
    heights = [_path(model, p * 0.05, sink=0.0, x_start=0.0, trigger=0.05)[1][1] for p in r.phase]
    assert np.abs(np.array(heights) - r.swing_y).max() < 1e-3
