"""A push on the walking robot (the MuJoCo walk's option ``push``, issue 32's grid): a horizontal force
on the trunk over the MuJoCo steps from its time, the same in the Python and the native loop."""
import numpy as np
import pytest

from zmpkit.runtime import mujoco as zm
from zmpkit.runtime.mujoco import plants

pytest.importorskip("mujoco")
WALK = dict(name="articulated_biped", steps=1, contact="stiff")
TS = 2.5e-4  # MuJoCo's step


def test_a_push_is_its_impulse_over_whole_mujoco_steps_from_the_first_at_or_after_its_time():
    assert plants.push_force(None, TS) == (0.0, 0.0, 0.0)
    # (start, end): half a step either side of the steps pushed, a step's rounded time inside
    start, end, force = plants.push_force((0.1001, 0.2, 0.0), TS)  # one step: the one begun at 0.10025 s
    assert start == pytest.approx(0.10025 - 0.5 * TS) and end - start == pytest.approx(TS)
    assert force == pytest.approx(800.0)
    start, end, force = plants.push_force((0.1, -0.3, 0.02), TS)  # spread: 80 steps of 0.25 ms
    assert start == pytest.approx(0.1 - 0.5 * TS) and end - start == pytest.approx(80 * TS)
    assert force == pytest.approx(-15.0)


@pytest.mark.parametrize("push, says", [
    ((0.1, 0.2), "option 'push' must be (t [s], impulse [N s], duration [s]) or None, got (0.1, 0.2)"),
    ((-0.1, 0.2, 0.0), "option 'push t' = -0.1 is out of range"),
    ((0.1, 20.0, 0.0), "option 'push impulse' = 20 is out of range"),
    ((0.1, 0.2, 2.0), "option 'push duration' = 2 is out of range"),
])
def test_a_bad_push_is_one_line(push, says):
    with pytest.raises(ValueError) as error:
        zm.simulate(**WALK, push=push)
    assert "\n" not in str(error.value) and str(error.value).startswith(says), str(error.value)


def pushed_walk(monkeypatch, **options):
    """(the Python loop's walk, the force on the trunk at each of its MuJoCo steps: the spatial force
    MuJoCo applied, the settling before the walk left out)."""
    applied = []
    advance = plants.Floating.advance

    def spy(self):
        applied.append(self.data.xfrc_applied[self.push_body].copy())
        advance(self)

    monkeypatch.setattr(plants.Floating, "advance", spy)
    walk = zm.simulate(**options, native=False)
    monkeypatch.undo()
    return walk, np.array(applied)[-walk.options["substeps"] * len(walk.t):]


def test_the_push_acts_on_the_trunk_over_its_steps_only(monkeypatch):
    """The Python loop's MuJoCo steps: the trunk's applied force is the push's over exactly its 80
    steps (20 ms spread) and zero at every other; the walk is the unpushed one to the bit until the
    push, and differs after it."""
    pushed, forces = pushed_walk(monkeypatch, **WALK, push=(0.2, 0.1, 0.02))
    on = np.flatnonzero(forces[:, 0])
    assert len(on) == 80 and np.all(forces[on, 0] == pytest.approx(5.0)) and not forces[:, 1:].any()
    assert on[0] == round(0.2 / TS) and np.all(np.diff(on) == 1)
    plain = zm.simulate(**WALK, native=False)
    before = int(round(0.2 / TS))
    assert np.array_equal(pushed.x[:before + 1], plain.x[:before + 1])
    assert np.abs(pushed.vx[before + 100] - plain.vx[before + 100]) > 1e-3


def test_a_push_inside_a_control_sample_is_not_lost(monkeypatch):
    """At 1 kHz over 0.25 ms steps a push may begin at a sample's second step: 0.25025 s is step 1 of
    sample 250, whose time k dt + timestep rounds below the push's start (before: the push was lost,
    the walk the unpushed one). It acts on exactly that one step, in both loops alike."""
    options = dict(WALK, control_dt=1e-3, push=(0.25025, 0.1, 0.0))
    pushed, forces = pushed_walk(monkeypatch, **options)
    assert np.flatnonzero(forces[:, 0]).tolist() == [1001] and forces[1001, 0] == pytest.approx(0.1 / TS)
    native = zm.simulate(**options)
    np.testing.assert_allclose(native.x, pushed.x, rtol=0, atol=1e-12)
    assert not np.array_equal(pushed.x, zm.simulate(**dict(WALK, control_dt=1e-3)).x)


@pytest.mark.slow
@pytest.mark.parametrize("push", [(0.2, 0.1, 0.0), (0.15, -0.2, 0.02)])
def test_the_native_loop_pushes_as_the_python_loop_sample_for_sample(push):
    """Every column to 1e-12 (the native loop's own bound, test_native: the velocities are summed in C
    there, in numpy here)."""
    native = zm.simulate(**WALK, push=push)
    python = zm.simulate(**WALK, push=push, native=False)
    assert native.options["native"] and native.event == python.event and len(native.t) == len(python.t)
    for key, column in python.columns.items():
        np.testing.assert_allclose(np.asarray(native.columns[key], float), np.asarray(column, float), rtol=0,
                                   atol=1e-12, err_msg=key)
