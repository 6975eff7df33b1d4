"""A sweep's seeded random samples: each sample option's ``n_samples`` draws from one seeded
generator, by its distribution (:data:`DISTRIBUTIONS`), the arguments checked first."""
from __future__ import annotations

import math

import numpy as np

from . import options as checks
from .sweep_options import plain_scalar

# kind -> (number of arguments, what they are): each sample spec is (kind, *arguments)
DISTRIBUTIONS = {
    "uniform": (2, "LO, HI with LO < HI"),
    "loguniform": (2, "LO, HI with 0 < LO < HI"),
    "normal": (2, "MEAN, SIGMA with SIGMA > 0"),
    "integers": (2, "LO, HI whole numbers with LO < HI (HI excluded)"),
    "choice": (1, "a non-empty list of values"),
}


def sample_count(samples, n_samples):
    """The draws at each grid point: ``n_samples`` if there are samples (checked), else 1."""
    if not isinstance(samples, dict):
        raise ValueError(f"samples must be a dict of option -> (kind, *args), got {type(samples).__name__}")
    if not samples:
        if n_samples is not None:
            raise ValueError("n_samples is given but samples is empty")
        return 1
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 1:
        raise ValueError(f"samples need n_samples, a whole number >= 1, got {n_samples!r}")
    return int(n_samples)


def seeded_draws(name, samples, n_samples, seed, known):
    """{option: n_samples values}, drawn in the order of ``samples`` from one seeded generator."""
    sample_count(samples, n_samples)
    if not samples:
        return {}
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"option 'seed' must be a whole number >= 0, got {seed!r}")
    rng = np.random.default_rng(seed)
    draws = {}
    for key, spec in samples.items():
        if key not in known:
            raise ValueError(f"unknown sample option {key!r} for {name}; sweepable: {', '.join(sorted(known))}")
        draws[key] = [plain_scalar(v) for v in draw(rng, key, spec, int(n_samples))]
    return draws


def draw(rng, key, spec, n):
    """``n`` values of sample option ``key`` drawn from ``rng`` by ``spec`` ((kind, *args), kind one
    of DISTRIBUTIONS), its arguments checked: a ValueError naming ``key`` and ``spec`` if not."""
    if not isinstance(spec, (tuple, list)) or not spec or spec[0] not in DISTRIBUTIONS:
        raise ValueError(f"sample option {key!r}: expected (kind, *args) with kind one of "
                         f"{', '.join(DISTRIBUTIONS)}, got {spec!r}")
    kind, args = spec[0], tuple(spec[1:])
    arity, expected = DISTRIBUTIONS[kind]
    bad = ValueError(f"sample option {key!r}: {kind} takes {expected}, got {args!r}")
    if len(args) != arity:
        raise bad
    if kind == "choice":
        values = list(args[0]) if isinstance(args[0], (list, tuple)) else []
        if not values:
            raise bad
        return [values[i] for i in rng.integers(0, len(values), n)]
    try:
        a, b = (checks.number(key, v) for v in args)  # finite reals
    except (TypeError, ValueError):
        raise bad from None
    if kind == "normal":
        if b <= 0:
            raise bad
        return rng.normal(a, b, n)
    if a >= b or (kind == "loguniform" and a <= 0) or (kind == "integers" and not (a.is_integer() and b.is_integer())):
        raise bad
    if kind == "integers":
        if not -2 ** 63 <= a < b <= 2 ** 63 - 1:
            raise ValueError(f"sample option {key!r}: integers takes LO, HI within 64-bit integers, got {args!r}")
        return rng.integers(int(a), int(b), n)
    if kind == "loguniform":
        return np.exp(rng.uniform(math.log(a), math.log(b), n))
    u = rng.random(n)  # the stream rng.uniform(a, b, n) reads: the same draws
    if math.isfinite(b - a):
        return a + (b - a) * u  # rng.uniform's arithmetic, to the bit
    return np.minimum(a * (1 - u) + b * u, np.nextafter(b, a))  # HI - LO overflows: weights; HI excluded
