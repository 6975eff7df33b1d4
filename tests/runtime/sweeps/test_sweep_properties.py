"""Property tests of the sweep grammar (issue 35): any --grid / --sample text, and any grid or
samples given to plan(), either parses to the plan its counts say (the product of the grid's
value counts times n_samples) or is refused with a one-line ValueError; never another exception."""
import math

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from zmpkit.runtime import sweeps

# Hypothesis draws other examples each run: a mutant's verdict would not be reproducible.
pytestmark = pytest.mark.no_mutation

SETTINGS = settings(max_examples=80, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
OPTIONS = ["v_ref", "steps", "k_px", "law", "params.m", "heel", "speed", "params.mass", ""]
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10 ** 30, 10 ** 30),
                    st.sampled_from([0, 1, -1, 0.1, 0.2, 1e308, -1e308, 5e-324, 2 ** 63]))
TEXT_NUMBERS = st.one_of(NUMBERS.map(repr), st.sampled_from(["", "x", "nan", "inf", "1e400", "0x10", " 2 ", "1_000"]))
VALUES = st.one_of(NUMBERS, st.booleans(), st.none(), st.text(max_size=5), st.sampled_from(["derived", "printed"]))
KINDS = st.sampled_from([*sweeps.DISTRIBUTIONS, "gauss", ""])


def refused_in_one_line(error):
    assert isinstance(error, ValueError), f"{type(error).__name__}: {error}"
    assert "\n" not in str(error) and str(error)


def planned_or_refused(grid=None, samples=None, n_samples=None, seed=0):
    """The plan's length is its count, or the refusal is one line."""
    try:
        swept, runs = sweeps.plan("articulated", grid=grid, samples=samples, n_samples=n_samples, seed=seed,
                                  progress=False)
    except Exception as error:  # noqa: BLE001 - the property: only a one-line ValueError
        refused_in_one_line(error)
        return None
    count = math.prod(len(v) for v in (grid or {}).values()) * (n_samples if samples else 1)
    assert len(runs) == count and all(len(column) == count for column in swept.values())
    assert list(swept) == [*(grid or {}), *(samples or {})]
    return runs


@SETTINGS
@given(option=st.sampled_from(OPTIONS), lo=TEXT_NUMBERS, hi=TEXT_NUMBERS,
       n=st.one_of(st.integers(-2, 6), st.integers(sweeps.MAX_RUNS + 1, 10 ** 30)).map(str) | st.sampled_from(["", "2.5", "x"]),
       extra=st.sampled_from(["", ":", ":3", "=", ",,"]))
def test_any_grid_range_text_parses_to_its_count_or_is_one_line(option, lo, hi, n, extra):
    text = f"{option}={lo}:{hi}:{n}{extra}"
    try:
        key, values = sweeps.parse_grid(text)
    except Exception as error:  # noqa: BLE001
        refused_in_one_line(error)
        return
    assert len(values) == int(n) >= 1 and key == option.strip()
    if len(values) <= 6:
        import numpy as np
        with np.errstate(all="ignore"):
            expected = np.linspace(float(lo), float(hi), int(n))
        if np.all(np.isfinite(expected)):  # numpy's own floats wherever numpy has them
            assert values[:] == expected.tolist()
        assert all(math.isfinite(v) for v in values)
    planned_or_refused(grid={key: values})


@SETTINGS
@given(option=st.sampled_from(OPTIONS), items=st.lists(TEXT_NUMBERS | st.sampled_from(["derived", "printed"]),
                                                        min_size=0, max_size=4))
def test_any_grid_list_text_parses_or_is_one_line(option, items):
    try:
        key, values = sweeps.parse_grid(f"{option}={','.join(items)}")
    except Exception as error:  # noqa: BLE001
        refused_in_one_line(error)
        return
    planned_or_refused(grid={key: values})


@SETTINGS
@given(option=st.sampled_from(OPTIONS), kind=KINDS, args=st.lists(TEXT_NUMBERS, max_size=3),
       n_samples=st.one_of(st.integers(-1, 4), st.integers(sweeps.MAX_RUNS + 1, 10 ** 20), st.none()), seed=st.integers(-1, 3))
def test_any_sample_text_draws_its_count_or_is_one_line(option, kind, args, n_samples, seed):
    separator = "," if kind == "choice" else ":"
    try:
        key, spec = sweeps.parse_sample(f"{option}={kind}:{separator.join(args)}")
    except Exception as error:  # noqa: BLE001
        refused_in_one_line(error)
        return
    planned_or_refused(samples={key: spec}, n_samples=n_samples, seed=seed)


@SETTINGS
@given(grid=st.dictionaries(st.sampled_from(OPTIONS), st.lists(VALUES, max_size=3), max_size=2),
       samples=st.one_of(st.none(), st.dictionaries(
           st.sampled_from(OPTIONS), st.tuples(KINDS, NUMBERS, NUMBERS) | st.tuples(KINDS, NUMBERS)
           | st.tuples(st.just("choice"), st.lists(VALUES, max_size=3)) | VALUES, max_size=2)),
       n_samples=st.one_of(st.none(), st.integers(-1, 3), st.booleans(), st.floats(0, 3)))
def test_any_grid_and_samples_given_to_plan_plan_their_count_or_are_one_line(grid, samples, n_samples):
    planned_or_refused(grid=grid, samples=samples, n_samples=n_samples)
