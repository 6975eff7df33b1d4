"""A sweep's plan before any run (runtime/sweep_plan.py, sweep_samples.py, sweep_command.py): the
--grid, --sample and --set grammar, the seeded draws of each distribution, and every request it
cannot run refused in one line naming it."""
import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from zmpkit.runtime import sweep_plan, sweeps  # noqa: E402
from zmpkit import runtime  # noqa: E402


def test_a_bad_sample_spec_names_the_sample_flag():
    """A --sample without OPTION=SPEC is refused naming the --sample flag."""
    with pytest.raises(ValueError, match=r"^--sample 'v_ref': expected OPTION=SPEC$"):
        sweeps.parse_sample("v_ref")


@pytest.mark.parametrize("spec,says", [
    (("gauss", 0.1, 0.2), "expected (kind, *args) with kind one of uniform, loguniform, normal, integers, choice, "
                          "got ('gauss', 0.1, 0.2)"),
    (("choice", "ab"), "choice takes a non-empty list of values, got ('ab',)"),  # a string is not a list
    (("uniform", True, 2.0), "uniform takes LO, HI with LO < HI, got (True, 2.0)"),  # a bool is not a number
    (("uniform", "0.1", 0.2), "uniform takes LO, HI with LO < HI, got ('0.1', 0.2)"),
    (("uniform", float("nan"), 0.2), "uniform takes LO, HI with LO < HI, got (nan, 0.2)"),
])
def test_a_bad_sample_spec_is_refused_in_one_line_naming_it(spec, says):
    """An unknown distribution, a string for a choice list, or a bool, string or NaN bound is refused in one line
    naming the option."""
    with pytest.raises(ValueError) as info:
        sweeps.sweep("articulated", samples={"v_ref": spec}, n_samples=2)
    assert str(info.value) == f"sample option 'v_ref': {says}"


def test_each_kind_draws_from_its_range_and_the_bounds_are_checked_as_documented():
    """loguniform: exp of a uniform draw between the logs of its bounds (any 0 < LO < HI); uniform:
    any LO < HI, negative ones too; LO = HI is refused."""
    def draw(spec, seed=7):
        return np.asarray(sweeps.draw(np.random.default_rng(seed), "k", spec, 5))
    expected = np.exp(np.random.default_rng(7).uniform(np.log(0.5), np.log(2.0), 5))
    np.testing.assert_allclose(draw(("loguniform", 0.5, 2.0)), expected, rtol=1e-15)
    np.testing.assert_allclose(draw(("uniform", -1.0, -0.5)), np.random.default_rng(7).uniform(-1.0, -0.5, 5), rtol=0)
    with pytest.raises(ValueError, match=r"^sample option 'k': uniform takes LO, HI with LO < HI, got \(0.2, 0.2\)$"):
        draw(("uniform", 0.2, 0.2))


def test_a_grid_spec_of_one_value_or_an_infinite_bound_and_its_one_line():
    """A LO:HI:N grid of one value is LO alone, and an infinite or NaN bound or a missing spec is one line naming the
    --grid flag."""
    assert sweeps.parse_grid("v_ref=0.2:0.3:1") == ("v_ref", [0.2])  # N = 1: LO alone
    assert sweeps.parse_grid("v_ref=0.2:0.3:2") == ("v_ref", [0.2, 0.3])
    for text in ("v_ref=0.1:inf:3", "v_ref=nan:0.2:3"):
        with pytest.raises(ValueError) as info:
            sweeps.parse_grid(text)
        assert str(info.value) == (f"--grid {text!r}: expected OPTION=LO:HI:N (N >= 1 values from LO to HI) "
                                   "or OPTION=A,B,C")
    with pytest.raises(ValueError, match=r"^--grid 'v_ref': expected OPTION=SPEC$"):
        sweeps.parse_grid("v_ref")


def test_an_assignment_splits_at_its_first_equals_and_needs_both_sides():
    """OPTION=SPEC splits at its first equals sign, strips blanks and refuses an empty side."""
    assert sweeps.parse_assignment(" law = a=b ", "--set") == ("law", "a=b")
    for text in ("=0.1", "v_ref=", "v_ref", " = "):
        with pytest.raises(ValueError) as info:
            sweeps.parse_assignment(text, "--set")
        assert str(info.value) == f"--set {text!r}: expected OPTION=SPEC"


def test_a_swept_parameter_joins_the_fixed_overrides_which_must_be_a_dict():
    """A swept params.NAME joins the fixed parameter overrides, which must be a dict."""
    _, runs = sweeps.plan("articulated", grid={"params.m": [1.6]}, params={"l": 0.15})
    assert runs[0]["params"] == {"l": 0.15, "m": 1.6}
    with pytest.raises(ValueError) as info:
        sweeps.plan("articulated", grid={"params.m": [1.6]}, params=3)
    assert str(info.value) == "option 'params' must be a dict of parameter overrides, got 3"


def test_drawn_values_are_plain_python_numbers():
    """Drawn values are plain Python floats and ints, not NumPy scalars."""
    draws = sweeps.plan("articulated", samples={"v_ref": ("uniform", 0.1, 0.2), "steps": ("integers", 2, 5)},
                        n_samples=3)[1].draws
    assert {type(v) for v in draws["v_ref"]} == {float} and {type(v) for v in draws["steps"]} == {int}


@pytest.mark.parametrize("options,says", [
    (dict(samples={}, n_samples=5), "n_samples is given but samples is empty"),
    (dict(n_samples=0), "samples need n_samples, a whole number >= 1, got 0"),
    (dict(n_samples=1, seed=-1), "option 'seed' must be a whole number >= 0, got -1"),
    (dict(n_samples=1, seed="7"), "option 'seed' must be a whole number >= 0, got '7'"),
    (dict(n_samples=1, seed=True), "option 'seed' must be a whole number >= 0, got True"),
])
def test_a_bad_sample_count_or_seed_is_one_line_naming_it(options, says):
    """A sample count with no samples, a count below 1, or a seed that is negative, a string or a bool is one line
    naming it."""
    options = {"samples": {"v_ref": ("uniform", 0.1, 0.2)}, **options}
    with pytest.raises(ValueError) as info:
        sweeps.plan("articulated", **options)
    assert str(info.value) == says


def test_one_sample_is_enough():
    """A single sample is accepted and drawn once."""
    _, runs = sweeps.plan("articulated", samples={"v_ref": ("uniform", 0.1, 0.2)}, n_samples=1)
    assert len(runs.draws["v_ref"]) == 1 and len(runs) == 1


def test_a_sweep_plan_refuses_what_it_cannot_run_in_one_line_naming_it(monkeypatch):
    """A plan with nothing to vary, unknown options or more than MAX_RUNS runs is one line naming it, and its draws are
    seeded 0 unless told."""
    known = ", ".join(sorted(sweeps.sweepable("articulated")))
    cases = [
        (dict(), "sweep needs a grid (option -> values) or samples (option -> distribution)"),
        (dict(grid=[0.1]), "grid must be a dict of option -> values, got list"),
        (dict(grid={"bogus": [1]}), f"unknown grid option 'bogus' for articulated; sweepable: {known}"),
        (dict(grid={"v_ref": [0.1]}, bogus=1), f"unknown option 'bogus' for articulated; sweepable: {known}"),
        (dict(grid={}), "the sweep has nothing to vary: its grid and samples are empty"),
    ]
    for options, says in cases:
        with pytest.raises(ValueError) as info:
            sweeps.plan("articulated", **options)
        assert str(info.value) == says
    # at most MAX_RUNS runs: the grid's points times the draws at each
    monkeypatch.setattr(sweep_plan, "MAX_RUNS", 6)
    assert len(sweeps.plan("articulated", grid={"v_ref": [0.1, 0.2], "k_px": [0.2, 0.3, 0.4]})[1]) == 6
    grid, samples = {"v_ref": [0.1, 0.2]}, {"k_px": ("uniform", 0.2, 0.4)}
    assert len(sweeps.plan("articulated", grid=grid, samples=samples, n_samples=3)[1]) == 6
    with pytest.raises(ValueError) as info:
        sweeps.plan("articulated", grid=grid, samples=samples, n_samples=4)
    assert str(info.value) == "the sweep has 8 runs, more than 6: split it"
    # the draws' seed is 0 unless given
    assert sweeps.plan("articulated", samples=samples, n_samples=3) == \
        sweeps.plan("articulated", samples=samples, n_samples=3, seed=0)
    assert sweeps.plan("articulated", samples=samples, n_samples=3) != \
        sweeps.plan("articulated", samples=samples, n_samples=3, seed=1)


def test_integer_samples_are_drawn_from_low_to_below_high():
    """Integer samples are drawn from LOW up to but not including HIGH."""
    _, runs = sweeps.plan("articulated", samples={"steps": ("integers", 2, 4)}, n_samples=200)
    assert {run["steps"] for run in runs} == {2, 3}


@pytest.mark.parametrize("samples,match", [
    ([("v_ref", "uniform", 0.1, 0.2)], "samples must be a dict of option -> \\(kind, \\*args\\), got list"),
    ({"v_ref": ()}, "v_ref"),
    ({"speed": ("uniform", 0.1, 0.2)}, "unknown sample option 'speed' for articulated; sweepable: "),
])
def test_bad_samples_are_one_line_naming_them(samples, match):
    """Samples that are not a dict, an empty spec, or an unknown option are one line, the last listing the sweepable
    options."""
    with pytest.raises(ValueError, match=match) as info:
        runtime.sweep("articulated", samples=samples, n_samples=2)
    message = str(info.value)
    if "sweepable: " in message:  # the options it lists are the sweepable ones, comma separated
        listed = message.split("sweepable: ", 1)[1].split(", ")
        assert {"v_ref", "step_length", "params.m"} <= set(listed)
