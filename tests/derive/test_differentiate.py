"""derive/differentiate.py: the very expression sympy.diff gives (structurally equal, not only
equal in value), on the derivation's own expressions and on seeded random ones."""
import random

import pytest
import sympy as sp

from support import kinds
from zmpkit import derive
from zmpkit.derive.differentiate import derivative

x, y, z = sp.symbols("x y z", real=True)


def _random_expr(rng, depth):
    if depth == 0:
        return rng.choice([x, y, z, sp.Integer(rng.randint(1, 3)), sp.Rational(rng.randint(1, 5), 7)])  # no 0, no negative: no zoo or I
    kind = rng.choice(["add", "mul", "pow", "sin", "cos", "other"])
    a, b = _random_expr(rng, depth - 1), _random_expr(rng, depth - 1)
    if kind == "add":
        return a + b
    if kind == "mul":
        return a * b
    if kind == "pow":
        return a ** rng.choice([2, 3, -1, -2, sp.Rational(1, 2), y])  # y: an exponent with the symbol
    if kind == "sin":
        return sp.sin(a)
    if kind == "cos":
        return sp.cos(a)
    return rng.choice([sp.exp(a), sp.Abs(a), sp.Piecewise((a, x > 0), (b, True))])  # sympy.diff itself


def test_random_expressions_differentiate_as_sympy_does():
    rng = random.Random(7)
    for _ in range(200):
        e = _random_expr(rng, 4)
        for s in (x, y):
            assert derivative(e, s) == sp.diff(e, s), e


@pytest.mark.parametrize("name", kinds.declared("biped"))
def test_the_bipeds_expressions_differentiate_as_sympy_does(name):
    m = derive.model(name)
    exprs = [m.zmp_motion] + list(m.reaction_motion) + [e for b in m.bodies for e in (*b.position, b.angle)]
    for e in exprs:
        for s in m.coordinates + m.velocities + m.accelerations:
            assert derivative(e, s) == sp.diff(e, s)


def test_a_symbol_absent_gives_zero_and_the_symbol_itself_one():
    assert derivative(sp.sin(x) * y, z) is sp.S.Zero
    assert derivative(x, x) is sp.S.One


def test_sums_products_powers_sin_and_cos_are_differentiated_without_sympy_diff(monkeypatch):
    """The classes derivative() has rules for never reach sympy.diff (its whole point: sympy.diff
    is the slow route), at any depth; anything else does: a function without a rule, a power whose
    exponent holds the symbol."""
    from zmpkit.derive import differentiate

    e = (sp.sin(x * y) ** 2 / (1 + x) + sp.cos(x ** 3 - y) * y) * sp.sin(sp.cos(z) + x) ** sp.Rational(1, 2)
    expected = {s: sp.diff(e, s) for s in (x, y, z)}
    calls, diff = [], sp.diff
    monkeypatch.setattr(differentiate.sp, "diff", lambda *a: calls.append(a) or diff(*a))
    for s in (x, y, z):
        assert derivative(e, s) == expected[s]
    assert calls == []
    assert derivative(sp.exp(x * y) + sp.sin(y), x) == y * sp.exp(x * y) and calls == [(sp.exp(x * y), x)]
    calls.clear()
    assert derivative(y ** x, x) == diff(y ** x, x) and calls == [(y ** x, x)]


def test_a_shared_subexpression_is_differentiated_once(monkeypatch):
    """The memo (the module's "shared subexpressions differentiated once"): exp(x) appears three
    times, under sin, under cos and alone, and reaches sympy.diff (it has no rule) once."""
    from zmpkit.derive import differentiate

    e = sp.sin(sp.exp(x)) + sp.cos(sp.exp(x)) * y + sp.exp(x)
    calls, diff = [], sp.diff
    monkeypatch.setattr(differentiate.sp, "diff", lambda *a: calls.append(a) or diff(*a))
    assert derivative(e, x) == diff(e, x)
    assert calls == [(sp.exp(x), x)]
