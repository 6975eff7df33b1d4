"""runtime/walk.py's helpers on their own: the Newton solve of the trunk's position and its
singularity test (scale-free), the declared limits of a posture, and their messages."""
from types import SimpleNamespace

import numpy as np
import pytest

from zmpkit import runtime
from zmpkit.runtime import options as checks, walk


def _linear(J):
    """A stand-in model whose trunk is J q: Newton's method solves it in one step."""
    J = np.array(J, float)
    return SimpleNamespace(trunk=lambda q: J @ q, trunk_jacobian=lambda q: J.ravel())


@pytest.mark.parametrize("J, det, solved", [
    ([[10, 10], [10, 10 + 5e-12]], 5e-11, False),  # below 1e-12 |J|^2 = 1e-10: singular
    ([[10, 10], [10, 10 + 5e-11]], 5e-10, True),   # above it: solved, however ill-conditioned
    ([[0.5, 0.5], [0.5, 0.5 + 3e-12]], 1.5e-12, True),  # |J| < 1: the bound is 1e-12 itself
    ([[0.5, 0.5], [0.5, 0.5 + 1e-12]], 5e-13, False),
])
def test_the_trunk_solve_refuses_a_jacobian_singular_for_its_size(J, det, solved):
    """|det J| < 1e-12 max(1, max|J_ij|^2) is singular (None): relative to the Jacobian's own
    scale, so a large leg is not refused for its size nor a small one let through."""
    model = _linear(J)
    assert abs(np.linalg.det(np.array(J)) - det) < 1e-3 * det
    q = walk.solve_trunk(model, (0.0, 0.0), model.trunk(np.array([0.1, 0.2])), 1e-9, 10)
    assert (q is not None) == solved


def test_the_trunk_solve_gives_floats_from_any_guess_and_stops_at_its_tolerance():
    """An integer guess that is already the solution comes back as floats; a guess within the
    tolerance (|error|_1 below it) is returned as it is, Newton's iterations counted; a non-finite
    trunk is None."""
    leg = runtime.load("articulated")
    q = walk.solve_trunk(leg, (0, 1), leg.trunk(np.array([0.0, 1.0])), 1e-12, 5)
    assert q.dtype == float and q.tolist() == [0.0, 1.0]
    target = leg.trunk(np.array([0.3, -0.2]))
    assert walk.solve_trunk(leg, (0.2, -0.1), target, 1e-12, 1) is None  # one iteration: not there yet
    assert np.abs(walk.solve_trunk(leg, (0.2, -0.1), target, 1e-12, 20) - [0.3, -0.2]).max() < 1e-12
    assert walk.solve_trunk(_linear([[np.nan, 0], [0, 1]]), (0.0, 0.0), np.zeros(2), 1e-9, 5) is None
    # an error exactly at the tolerance is not within it: one more step, to the target
    assert walk.solve_trunk(_linear(np.eye(2)), (0.0, 0.0), np.array([0.25, 0.25]), 0.5, 5).tolist() == [0.25, 0.25]


def test_a_posture_at_its_limits_is_kept_and_one_past_them_is_named():
    model = SimpleNamespace(limits={"theta": (-1.0, 1.0), "l": (0.2, 0.4)})
    for q in ([0.5, 0.2], [0.5, 0.4], [-1.0, 0.3], [1.0, 0.3]):
        walk._check_within_limits(model, q, "options 'x0', 'y0'", (0.01, 0.3))
    with pytest.raises(ValueError) as error:
        walk._check_within_limits(model, [0.5, 0.41], "options 'x0', 'y0'", (0.01, 0.3))
    assert str(error.value) == "options 'x0', 'y0': the trunk at (0.01, 0.3) needs l = 0.41, outside its range [0.2, 0.4]"
    with pytest.raises(ValueError) as error:
        walk._check_within_limits(model, [-1.25, 0.3], "option 'y_ref'", (0.0, 0.35))
    assert str(error.value) == "option 'y_ref': the trunk at (0, 0.35) needs theta = -1.25, outside its range [-1, 1]"


def test_a_real_option_without_a_bound_is_unbounded_on_that_side_and_its_error_names_the_other():
    """A manifest option may leave low or high out (None): that side is open, and the refusal names
    only the bound there is (the shipped rollouts leave out only high)."""
    assert checks.number("x", -1e300, None, 1.0, False) == -1e300
    assert checks.number("x", 1e300, 0.0, None, True) == 1e300
    assert checks.number("x", -5, None, None, False) == -5.0
    with pytest.raises(ValueError) as error:
        checks.number("x", 2, None, 1.0, True)
    assert str(error.value) == "option 'x' = 2 is out of range (expected <= 1)"
    with pytest.raises(ValueError) as error:
        checks.number("x", 0.0, 0.0, None, True)
    assert str(error.value) == "option 'x' = 0 is out of range (expected > 0)"


@pytest.mark.parametrize("value", ["12", b"12", {1.0: 0, 2.0: 0}, [True, False], [1.0, "2"], np.array([[1.0, 2.0]])])
def test_a_vector_is_real_numbers_not_whatever_iterates_to_them(value):
    """A string, bytes, a dict's keys, bools or nested rows are not a vector of numbers, though
    float() reads each element: refused in one line naming the option."""
    with pytest.raises(ValueError) as error:
        checks.vector("v", value, 2, low=0.0)
    assert str(error.value) == f"option 'v' must be 2 real numbers, got {value!r}"
    assert checks.vector("v", np.array([1, 2], np.int32), 2) == [1.0, 2.0]


def _table(kind):
    return runtime.manifest()["rollouts"][kind]


@pytest.mark.parametrize("kind, opts, rows", [
    ("leg", dict(steps=20, step_length=0.1, v_ref=0.2, dt=1e-3), 32001),  # 3 x 10 s + 2 s
    ("biped", dict(steps=3, step_length=0.12, v_ref=0.3, dt=2.5e-4), 22401),  # 5.6 s / dt = 22399.99...: rounded
    ("leg", dict(steps=250, step_length=0.2, v_ref=0.2, dt=1e-2), 60001),  # 752 s: at most 600 s
    ("leg", dict(steps=1200, step_length=0.125, v_ref=0.25, dt=1e-2), 60001),  # 600 s of walking: the cap, allowed
    ("point_mass", dict(duration=2.0, dt=1e-3), 2001),
    ("point_mass", dict(duration=9999999.5, dt=0.5), 20000000),  # exactly the manifest's max_samples: allowed
])
def test_a_rollout_gets_three_times_its_nominal_walk_and_2_s_at_most_600_s(kind, opts, rows):
    """README: rows for three times the nominal duration of the walk plus 2 s, at most 600 s (a
    walk still going then ends in timeout); the point mass its duration; one more for t = 0."""
    assert walk.horizon(_table(kind), opts) == rows


@pytest.mark.parametrize("kind, opts, says", [
    ("leg", dict(steps=10000, step_length=0.1, v_ref=0.15, dt=1e-3),
     "option 'steps' = 10000 needs 6667 s of walking at step_length 0.1 m and v_ref 0.15 m/s, more than the 600 s a "
     "walk may take: fewer steps, or a faster or longer step"),
    ("leg", dict(steps=20, step_length=0.1, v_ref=0.2, dt=1e-6),
     "the walk needs 3.2e+07 samples at dt = 1e-06 s, more than 20000000: use a larger 'dt'"),
    ("point_mass", dict(duration=1000.0, dt=1e-5),
     "option 'duration' = 1000 s needs 1e+08 samples at dt = 1e-05 s, more than 20000000: use a larger 'dt'"),
    ("point_mass", dict(duration=1e7, dt=0.5),  # one sample more than max_samples
     "option 'duration' = 1e+07 s needs 2e+07 samples at dt = 0.5 s, more than 20000000: use a larger 'dt'"),
])
def test_a_rollout_too_long_for_its_rows_is_refused_naming_what_to_change(kind, opts, says):
    with pytest.raises(ValueError) as error:
        walk.horizon(_table(kind), opts)
    assert str(error.value) == says


@pytest.mark.parametrize("name, options, error, says", [
    ("articulated", dict(bogus=1, speed=2), ValueError, "unknown option(s) ['bogus', 'speed'] for articulated; options: dt, "
     "heel, k_px, k_py, k_vx, k_vy, law, margin, params, q_guess, singular_min, step_length, step_trigger, steps, toe, v_ref, vx0, "
     "vy0, x0, y0, y_min, y_ref"),
    ("articulated", dict(v_ref=0.0), ValueError, "option 'v_ref' = 0 is out of range (expected > 0 and <= 10)"),
    ("articulated", dict(v_ref=10.5), ValueError, "option 'v_ref' = 10.5 is out of range (expected > 0 and <= 10)"),
    ("articulated", dict(dt=1e-7), ValueError, "option 'dt' = 1e-07 is out of range (expected >= 1e-06 and <= 0.05)"),
    ("articulated", dict(y_min=-0.1), ValueError, "option 'y_min' = -0.1 is out of range (expected >= 0)"),
    ("articulated", dict(v_ref=10 ** 400), ValueError, "option 'v_ref' = inf is out of range (expected > 0 and <= 10)"),
    ("articulated", dict(v_ref=float("nan")), ValueError, "option 'v_ref' = nan is out of range (expected > 0 and <= 10)"),
    ("articulated", dict(v_ref="fast"), TypeError, "option 'v_ref' must be a real number, got str"),
    ("articulated", dict(v_ref=True), TypeError, "option 'v_ref' must be a real number, got bool"),
    ("articulated", dict(step_trigger=0.2), ValueError,
     "option 'step_trigger' = 0.2 is out of range (expected >= -0.05 and <= 0.1)"),  # bounds: shares of a step
    ("articulated", dict(steps=0), ValueError, "option 'steps' must be a whole number from 1 to 10000, got 0"),
    ("articulated", dict(steps=2.0), ValueError, "option 'steps' must be a whole number from 1 to 10000, got 2.0"),
    ("articulated", dict(steps=True), ValueError, "option 'steps' must be a whole number from 1 to 10000, got True"),
    ("articulated", dict(steps=10001), ValueError, "option 'steps' must be a whole number from 1 to 10000, got 10001"),
    ("articulated", dict(law="fast"), ValueError, "option 'law' must be one of ('derived', 'printed'), got 'fast'"),
    ("articulated", dict(q_guess=[0.1]), ValueError, "option 'q_guess' must be 2 finite real numbers, got [0.1]"),
    ("articulated", dict(q_guess=0.1), ValueError, "option 'q_guess' must be 2 real numbers, got 0.1"),
    ("articulated", dict(q_guess=["a", "b"]), ValueError, "option 'q_guess' must be 2 real numbers, got ['a', 'b']"),
    ("articulated", dict(q_guess=[0.1, float("inf")]), ValueError,
     "option 'q_guess' must be 2 finite real numbers, got [0.1, inf]"),
    ("articulated_biped", dict(viscous=[0.1, -0.1, 0, 0]), ValueError,
     "option 'viscous' must be 4 numbers >= 0, got [0.1, -0.1, 0, 0]"),
    ("articulated", dict(params=3), TypeError, "option 'params' must be a dict of parameter overrides"),
    ("articulated", dict(heel=0.05, toe=0.01), ValueError, "option 'heel' (0.05) must be less than option 'toe' (0.01)"),
    ("articulated", dict(y_min=0.3, y_ref=0.2), ValueError, "option 'y_min' (0.3) must be less than option 'y_ref' (0.2)"),
    ("articulated", dict(heel=0.01, toe=0.01), ValueError, "option 'heel' (0.01) must be less than option 'toe' (0.01)"),
    ("articulated", dict(y_min=0.2, y_ref=0.2), ValueError, "option 'y_min' (0.2) must be less than option 'y_ref' (0.2)"),
    ("articulated_biped", dict(heel=-0.02, toe=0.02, margin=0.02), ValueError,
     "option 'margin' (0.02) leaves no sole: delta is kept in [heel + margin, toe - margin] = [0, 0]"),
])
def test_each_bad_option_is_one_line_naming_it_and_what_it_must_be(name, options, error, says):
    with pytest.raises(error) as info:
        walk.walk_options(name, **options)
    assert str(info.value) == says


def test_an_option_left_out_or_none_takes_its_default_the_gait_or_another_options_share():
    """The rollout's own default, else the model's gait; y0 is y_ref, step_trigger half a step (both
    read after the option they refer to); None is left out; a bounded vector given one number
    has it for every coordinate; a count may be numpy's; the result in the table's order."""
    gait = runtime.manifest()["models"]["articulated_biped"]["gait"]
    o = walk.walk_options("articulated_biped", y_ref=0.2, step_length=0.08, v_ref=None, viscous=0.01,
                          steps=np.int64(3), coulomb=[0, 0.1, 0, 0], x0=np.float32(0.25))
    assert o["y0"] == 0.2 and o["step_trigger"] == 0.04 and o["v_ref"] == gait["v_ref"] and o["dt"] == 1e-3
    assert o["viscous"] == [0.01] * 4 and o["coulomb"] == [0.0, 0.1, 0.0, 0.0] and o["steps"] == 3
    assert type(o["steps"]) is int and type(o["x0"]) is float and o["x0"] == 0.25
    table = [opt["name"] for opt in walk.option_table("articulated_biped") if not opt["computed"]]
    assert list(o) == table
    assert walk.walk_options("articulated_biped", heel=-0.02, toe=0.02, margin=0.0199)["margin"] == 0.0199


def test_an_option_with_no_default_anywhere_must_be_given(monkeypatch):
    entry, table = walk._kind("articulated")
    gaitless = dict(entry, gait={k: v for k, v in entry["gait"].items() if k != "v_ref"})
    monkeypatch.setattr(walk, "_kind", lambda name: (gaitless, table))
    with pytest.raises(ValueError) as info:
        walk.walk_options("articulated")
    assert str(info.value) == "articulated: option 'v_ref' has no default: give it"
    assert walk.walk_options("articulated", v_ref=0.1)["v_ref"] == 0.1


def test_an_option_referring_to_another_is_read_after_it_whatever_the_tables_order(monkeypatch):
    """y0's default and step_trigger's bounds refer to y_ref and step_length: a table listing them
    first still reads them after (the result in the table's order)."""
    entry, table = walk._kind("articulated")
    reversed_table = dict(table, options=table["options"][::-1])
    monkeypatch.setattr(walk, "_kind", lambda name: (entry, reversed_table))
    o = walk.walk_options("articulated", y_ref=0.21, step_length=0.08)
    assert o["y0"] == 0.21 and o["step_trigger"] == 0.04
    assert list(o) == [opt["name"] for opt in reversed_table["options"] if not opt["computed"]]


def _rollout(**columns):
    return walk.Rollout("articulated", {k: np.asarray(v) for k, v in columns.items()}, ("not_finite", 0.3),
                        {"dt": 0.1})


def test_a_rollouts_finite_part_ends_before_its_first_sample_with_a_non_finite_column():
    """Up to the last sample before any column (1-D, or any entry of an (N, n) one) is not finite;
    the same name, event, options and summary; a finite rollout whole; its columns as attributes."""
    r = _rollout(t=[0.0, 0.1, 0.2, 0.3], x=[1.0, 2.0, 3.0, np.nan], q=[[0, 0], [0, 0], [0, np.inf], [0, 0]],
                 stepped=[False, True, False, False])
    r.summary = {"steps": 1}
    part = r.finite_part()
    assert part.t.tolist() == [0.0, 0.1] and part.q.shape == (2, 2) and part.x.tolist() == [1.0, 2.0]
    assert (part.name, part.event, part.options, part.summary) == (r.name, r.event, r.options, r.summary)
    assert part.steps == 1 and part.step_times.tolist() == [0.1]
    whole = _rollout(t=[0.0, 0.1], x=[1.0, 2.0], stepped=[False, False]).finite_part()
    assert whole.t.tolist() == [0.0, 0.1] and whole.steps == 0 and whole.step_times.tolist() == []
    assert _rollout(t=[np.nan, 0.1], x=[1.0, 2.0]).finite_part().t.tolist() == []
    assert _rollout(t=[0.0]).steps == 0  # a record without landings (the point mass) walks no steps


def test_a_rollout_names_the_columns_it_has_when_asked_for_another():
    r = _rollout(t=[0.0], x=[1.0])
    with pytest.raises(AttributeError) as error:
        r.zmp
    assert str(error.value) == "rollout of articulated has no 'zmp'; columns: t, x"
    assert r.summary == {} and r.x.tolist() == [1.0]
    with pytest.raises(AttributeError, match="rollout of None has no 'x'; columns: $"):
        walk.Rollout.__new__(walk.Rollout).x  # not yet initialised (a copy, an unpickling): no recursion


@pytest.mark.parametrize("name, options, says", [
    ("articulated", dict(x0=0.5), "options 'x0', 'y0': no stance from 'q_guess' (0.5, -0.5) puts the trunk at "
                                  "(0.5, 0.24): out of the reach of the leg with m=1.54, l=0.138, g=9.81, or q_guess is singular"),
    ("articulated", dict(y0=0.2, y_ref=0.3), "option 'y_ref' = 0.3 m: the leg cannot hold the trunk that high above the "
                                             "ankle with m=1.54, l=0.138, g=9.81 (out of its reach)"),
    ("prismatic", dict(y_ref=0.5), "options 'x0', 'y0': the trunk at (0, 0.5) needs l = 0.5, outside its range [0.2, 0.4]"),
    ("prismatic", dict(y0=0.3, y_ref=0.45), "option 'y_ref': the trunk at (0, 0.45) needs l = 0.45, outside its range "
                                            "[0.2, 0.4]"),
])
def test_a_start_the_leg_cannot_take_or_hold_is_named(name, options, says):
    with pytest.raises(ValueError) as error:
        runtime.simulate(name, **options)
    assert str(error.value) == says


class _Halving:
    """trunk(q) = q with its Jacobian given as 2 I: each Newton step halves the error, so where the
    solve stops is seen iterate by iterate."""

    parameter_text = "k=1"
    limits = {"a": (-np.inf, np.inf), "b": (-np.inf, np.inf)}

    def trunk(self, q):
        return np.asarray(q, float)

    def trunk_jacobian(self, q):
        return 2 * np.eye(2).ravel()


def test_the_start_is_solved_to_a_tenth_of_the_rollouts_tolerance_and_no_further():
    """initial_state's stance stops at the first iterate within newton_tolerance / 10: its trunk
    error 0.95e-13 (halved 30 times from the guess), not the 6.1e-12 of a tolerance 10 times
    larger nor the 4.75e-14 of one a tenth tighter; dq from the Jacobian at the stance."""
    e0 = 0.95e-13 * 2 ** 30
    opts = dict(x0=e0 / 2, y0=0.2 + e0 / 2, y_ref=0.2 + e0 / 2, vx0=0.1, vy0=-0.3, q_guess=(0.0, 0.2))
    q, dq = walk.initial_state(_Halving(), opts, {"newton_tolerance": 1e-12, "newton_iterations": 60})
    err = np.abs(q - [opts["x0"], opts["y0"]]).sum()
    assert 0.9e-13 < err < 1e-13 and dq.tolist() == [0.05, -0.15]


def test_simulate_walks_the_articulated_leg_by_default_and_says_a_biped_start_it_cannot_take():
    assert walk.simulate(steps=1).name == "articulated"
    with pytest.raises(ValueError) as error:
        walk.simulate("articulated_biped", x0=0.01, y0=0.5)
    assert str(error.value) == ("options 'x0', 'y0', 'q_guess': unreachable: no posture from q_guess (0.5, -0.5, -0.5, "
                                "0.5) puts the trunk at (0.01, 0.5) with the swing foot a step behind")


def test_a_rollout_takes_ctrl_c_only_in_the_main_thread_and_reports_its_own_wall_time(monkeypatch):
    """The compiled loop polls for Ctrl-C only where Python takes signals, the main thread (a
    sweep's worker threads finish their rollout); the summary's wall time is the loop's, within
    the call's."""
    import threading
    import time

    flags, rollout = [], walk._zmpkit.rollout
    monkeypatch.setattr(walk._zmpkit, "rollout", lambda *a: flags.append(a[-1]) or rollout(*a))
    start = time.perf_counter()
    r = walk.simulate("articulated", steps=1)
    elapsed = time.perf_counter() - start
    worker = threading.Thread(target=walk.simulate, args=("articulated",), kwargs={"steps": 1})
    worker.start()
    worker.join()
    assert flags == [True, False]
    assert 0 < r.summary["wall_time"] < elapsed
