"""Symbolic results checked at seeded random points of each model's declared working range."""
import numpy as np
import sympy as sp

N_POINTS = 200


def declared_ranges():
    """{coordinate symbol: (low, high)} of every declared model: its sample range, else its limits
    (the working range, away from singular postures such as the articulated leg's straight knee)."""
    from zmpkit import derive
    ranges = {}
    for declaration in derive.geometries().values():
        for c in declaration.coordinates:
            span = c.sample or c.limits
            if span is not None:
                ranges[c.symbol] = tuple(map(float, span))
    return ranges


def sample(symbols, n=N_POINTS, seed=0):
    """Seeded random values for ``symbols``: each coordinate in its declared range, positive symbols
    positive, the rest in [-1, 1]."""
    rng = np.random.default_rng(seed)
    ranges = declared_ranges()
    values = {}
    for s in sorted(symbols, key=str):
        if s in ranges:
            values[s] = rng.uniform(*ranges[s], n)
        elif s.is_positive:
            values[s] = rng.uniform(0.5, 2.0, n)
        else:
            values[s] = rng.uniform(-1.0, 1.0, n)
    return values


def evaluate(expr, values):
    symbols = sorted(values, key=str)
    fn = sp.lambdify(symbols, expr, "numpy")
    out = fn(*(values[s] for s in symbols))
    return np.broadcast_to(np.asarray(out, dtype=float), next(iter(values.values())).shape)


def numeric_difference(a, b, seed=0):
    """max |a - b| / (1 + |b|) over seeded random points."""
    expr = sp.sympify(a) - sp.sympify(b)
    values = sample(expr.free_symbols | sp.sympify(b).free_symbols, seed=seed)
    if not values:
        return abs(float(expr))
    da = evaluate(sp.sympify(a), values)
    db = evaluate(sp.sympify(b), values)
    return float(np.max(np.abs(da - db) / (1 + np.abs(db))))


def assert_same(ring, derived, printed, seed=0):
    """Symbolically equal (difference normalises to zero) and at 200 seeded points."""
    assert ring.is_zero(sp.sympify(derived) - sp.sympify(printed)), f"{derived} != {printed}"
    assert numeric_difference(derived, printed, seed) < 1e-10


def assert_differs(ring, derived, printed, seed=0):
    """The printed form is wrong: not symbolically equal, and off at the random points."""
    assert not ring.is_zero(sp.sympify(derived) - sp.sympify(printed))
    assert numeric_difference(derived, printed, seed) > 1e-3
