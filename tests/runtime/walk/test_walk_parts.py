"""runtime/walk.py's helpers on their own: the start and the defaults read from the compiled
NAME_initial_state, NAME_defaults and NAME_resolve, the declared limits of a posture, and their
messages."""
from types import SimpleNamespace

import numpy as np
import pytest

from zmpkit import runtime
from zmpkit.runtime import options as checks, rollout_options, walk


def test_a_posture_at_its_limits_is_kept_and_one_past_them_is_named():
    model = SimpleNamespace(limits={"theta": (-1.0, 1.0), "l": (0.2, 0.4)})
    for q in ([0.5, 0.2], [0.5, 0.4], [-1.0, 0.3], [1.0, 0.3]):
        walk.check_within_limits(model, q, "options 'x0', 'y0'", (0.01, 0.3))
    with pytest.raises(ValueError) as error:
        walk.check_within_limits(model, [0.5, 0.41], "options 'x0', 'y0'", (0.01, 0.3))
    assert str(error.value) == "options 'x0', 'y0': the trunk at (0.01, 0.3) needs l = 0.41, outside its range [0.2, 0.4]"
    with pytest.raises(ValueError) as error:
        walk.check_within_limits(model, [-1.25, 0.3], "option 'y_ref'", (0.0, 0.35))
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
    """NAME_defaults gives NaN for an option of a gait the model does not declare: rollout_options.defaults
    reads it as None, and walk_options asks for it."""
    _, opt = rollout_options.compiled_defaults("articulated")
    at = next(s["offset"] for s in walk.model_rollout("articulated")[0]["rollout"]["options"] if s["name"] == "v_ref")
    opt = opt.copy()
    opt[at] = np.nan
    monkeypatch.setattr(rollout_options, "compiled_defaults", lambda name: (None, opt))
    assert walk.defaults("articulated")["v_ref"] is None
    with pytest.raises(ValueError) as info:
        walk.walk_options("articulated")
    assert str(info.value) == "articulated: option 'v_ref' has no default: give it"
    assert walk.walk_options("articulated", v_ref=0.1)["v_ref"] == 0.1


def test_an_option_referring_to_another_is_read_after_it_whatever_the_tables_order(monkeypatch):
    """y0's default and step_trigger's bounds refer to y_ref and step_length: a table listing them
    first still reads them after (the result in the table's order)."""
    entry, table = walk.model_rollout("articulated")
    reversed_table = dict(table, options=table["options"][::-1])
    monkeypatch.setattr(rollout_options, "model_rollout", lambda name: (entry, reversed_table))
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
                                  "(0.5, 0.24): out of the reach of the leg with m=1.54, l=0.138, g=9.81, I_trunk=0.00256667, or q_guess is singular"),
    ("articulated", dict(y0=0.2, y_ref=0.3), "option 'y_ref' = 0.3 m: the leg cannot hold the trunk that high above the "
                                             "ankle with m=1.54, l=0.138, g=9.81, I_trunk=0.00256667 (out of its reach)"),
    ("prismatic", dict(y_ref=0.5), "options 'x0', 'y0': the trunk at (0, 0.5) needs l = 0.5, outside its range [0.2, 0.4]"),
    ("prismatic", dict(y0=0.3, y_ref=0.45), "option 'y_ref': the trunk at (0, 0.45) needs l = 0.45, outside its range "
                                            "[0.2, 0.4]"),
])
def test_a_start_the_leg_cannot_take_or_hold_is_named(name, options, says):
    with pytest.raises(ValueError) as error:
        runtime.simulate(name, **options)
    assert str(error.value) == says


def _walking_models():
    """The models whose rollout walks (a record of coordinates q), from the manifest."""
    return [n for n, e in sorted(runtime.manifest()["models"].items())
            if e["rollout"] and any(c["name"] == "q" for c in e["rollout"]["record"])]


@pytest.mark.parametrize("name", _walking_models())
def test_the_start_is_the_compiled_rollouts_own_solved_to_a_tenth_of_its_tolerance(name):
    """walk.initial_state reads NAME_initial_state, the solver the rollout starts with: its (q, dq) is
    the walk's first sample bit for bit, the trunk within newton_tolerance / 10 of (x0, y0) (a leg's
    stance; a biped's, with its swing foot a step behind) and moving at (vx0, vy0)."""
    opts = walk.walk_options(name, x0=0.01, vx0=0.1, vy0=-0.02, steps=1)
    model = runtime.load(name)
    q, dq = walk.initial_state(model, opts)
    r = walk.simulate(name, **opts)
    assert np.array_equal(q, r.q[0]) and np.array_equal(dq, r.dq[0])
    tolerance = runtime.manifest()["rollouts"][runtime.manifest()["models"][name]["rollout"]["kind"]]["constants"][
        "newton_tolerance"]
    assert np.abs(model.trunk(q) - [0.01, opts["y0"]]).sum() < tolerance / 10
    assert np.abs([r.vx[0] - 0.1, r.vy[0] + 0.02]).max() < 1e-12


@pytest.mark.parametrize("name", sorted(n for n, e in runtime.manifest()["models"].items() if e["rollout"]))
def test_the_defaults_are_the_compiled_ones_and_a_factor_of_another_option_follows_it(name):
    """walk_options' defaults are NAME_defaults' (walk.defaults reads them through the binding), and
    an option that defaults to another's value times a factor is NAME_resolve's from the value given
    (step_trigger: half the step length; y0: y_ref)."""
    given = walk.walk_options(name)
    assert {k: v for k, v in given.items() if k in walk.defaults(name)} == {
        k: (v if not isinstance(v, list) else v) for k, v in walk.defaults(name).items()}
    table = {o["name"]: o for o in walk.option_table(name)}
    for key, o in table.items():
        if isinstance(o["default"], list) and not o["computed"]:
            other, factor = o["default"]
            value = given[other] * 1.25
            assert walk.walk_options(name, **{other: value})[key] == value * factor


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
