"""The trig normal form (derive/trig.py) on its own: the reduction s**2 -> 1 - c**2, exact zero
tests, exact division in the ring (where cancel cannot see a factor), and what it refuses."""
import pytest
import sympy as sp

from zmpkit.derive.trig import TrigRing

a, b, x, y = sp.symbols("a b x y", real=True)
S = sp.sin(a) * sp.cos(b) - sp.cos(a) * sp.sin(b)  # sin(a - b), spelled with no visible factor
RING = TrigRing([a, b])


def same(p, q):
    return sp.expand(p - q) == 0


@pytest.mark.parametrize("expr,normal", [
    (sp.sin(a) ** 2, 1 - sp.cos(a) ** 2),
    (sp.sin(a) ** 3, sp.sin(a) - sp.sin(a) * sp.cos(a) ** 2),
    (sp.sin(a) ** 4, 1 - 2 * sp.cos(a) ** 2 + sp.cos(a) ** 4),
    (sp.sin(a) ** 2 * sp.sin(b) ** 2, (1 - sp.cos(a) ** 2) * (1 - sp.cos(b) ** 2)),
    (x * sp.sin(a) ** 2 + x * sp.cos(a) ** 2, x),
    (sp.sin(2 * a), 2 * sp.sin(a) * sp.cos(a)),  # multiple angles expanded first
    (sp.cos(a + b), sp.cos(a) * sp.cos(b) - sp.sin(a) * sp.sin(b)),
])
def test_normal_form_has_no_square_of_a_sine(expr, normal):
    out = RING.normal(expr)
    assert same(out, normal), out
    assert all(p.exp < 2 for p in sp.expand(out).atoms(sp.Pow) if p.base in (sp.sin(a), sp.sin(b)))


def test_normal_form_of_a_fraction_reduces_numerator_and_denominator():
    out = RING.normal(sp.sin(a) ** 2 / (x * sp.sin(b) ** 2))
    num, den = sp.fraction(sp.together(out))
    assert same(num * (1 - sp.cos(b) ** 2) * x, den * (1 - sp.cos(a) ** 2))


def test_is_zero_decides_identities_exactly():
    assert RING.is_zero(sp.sin(a - b) - S)
    assert RING.is_zero(sp.sin(a) ** 4 - sp.cos(a) ** 4 + sp.cos(2 * a))
    assert RING.is_zero((sp.sin(a) ** 2 + sp.cos(a) ** 2 - 1) / (x + sp.cos(b)))
    assert not RING.is_zero(sp.sin(a) - sp.cos(a))
    assert not RING.is_zero(sp.sin(a) ** 2 - sp.cos(a) ** 2)
    assert not RING.is_zero(sp.sin(a) * sp.cos(b) - sp.sin(b) * sp.cos(a) + 1e-30 * x)


def test_a_coordinate_not_declared_an_angle_is_left_alone():
    """Only the ring's angles are reduced: with b not among them, sin(b)**2 + cos(b)**2 is not 1."""
    ring = TrigRing([a])
    assert ring.is_zero(sp.sin(a) ** 2 + sp.cos(a) ** 2 - 1)
    assert not ring.is_zero(x * (sp.sin(b) ** 2 + sp.cos(b) ** 2) - x)


@pytest.mark.parametrize("expr", [sp.tan(a), sp.sin(a ** 2), sp.cos(a ** 2), sp.sin(sp.sqrt(a))])
def test_a_function_of_an_angle_that_is_not_a_polynomial_in_sin_cos_is_named(expr):
    with pytest.raises(ValueError, match=r"cannot write .* as a polynomial in sin/cos of \(a, b\)"):
        RING.to_poly(expr)


def test_divide_finds_a_quotient_cancel_cannot_see():
    """S sin a in normal form, (1 - c_a**2) c_b - c_a s_a s_b, shows no factor S = sin(a - b);
    divide finds the quotient sin a exactly; a non-divisor gives None."""
    num, den = RING.to_poly(RING.normal(S * sp.sin(a))), RING.to_poly(S)
    assert sp.denom(sp.cancel(num / den)) != 1  # a plain cancel misses it
    quotient = RING.divide(num, den)
    assert RING.is_zero(RING.from_poly(quotient) - sp.sin(a))
    assert RING.divide(RING.to_poly(sp.sin(a)), RING.to_poly(sp.cos(a))) is None
    assert RING.divide(RING.to_poly(sp.sin(a) ** 2 + sp.cos(a) ** 2 - 1), den) == 0


def test_divide_takes_symbols_of_either_side_as_generators():
    """A symbol only in the numerator stays in the quotient; one only in the denominator makes it
    no ring element (None), not a coercion error."""
    quotient = RING.divide(RING.to_poly(x * sp.sin(a) * sp.cos(a)), RING.to_poly(sp.cos(a)))
    assert RING.is_zero(RING.from_poly(quotient) - x * sp.sin(a))
    assert RING.divide(RING.to_poly(sp.sin(a) * sp.cos(a)), RING.to_poly(x * sp.cos(a))) is None


def test_a_function_of_a_parameter_is_a_symbol_of_its_own():
    """cos(phi) of a parameter phi beside phi itself: no PolynomialError, and it comes back."""
    phi = sp.Symbol("phi", positive=True)
    expr = phi * sp.cos(phi) * sp.sin(a) ** 2 / (phi + sp.cos(phi))
    out = RING.normal(expr)
    assert out.has(sp.cos(phi)) and RING.is_zero(out - phi * sp.cos(phi) * (1 - sp.cos(a) ** 2) / (phi + sp.cos(phi)))
    assert not RING.is_zero(sp.cos(phi) - phi)


def test_cancel_divides_out_candidates_and_trig_factors_of_the_denominator():
    cand = [RING.to_poly(S)]
    out = RING.cancel(sp.expand(S * x * sp.cos(b)) / sp.expand(S * y), cand)
    assert out == x * sp.cos(b) / y
    assert RING.cancel(S / sp.sin(a - b)) == 1  # the denominator's own trig factor
    assert RING.cancel((sp.sin(a) ** 2 + sp.cos(a) ** 2 - 1) / S) == 0


def test_common_divide_removes_a_factor_of_every_entry_only():
    cand = [RING.to_poly(S)]
    row = [RING.to_poly(sp.expand(S * sp.cos(a))), RING.to_poly(sp.expand(S ** 2 * x))]
    out = [RING.from_poly(r) for r in RING.common_divide(row, cand)]
    assert RING.is_zero(out[0] - sp.cos(a)) and RING.is_zero(out[1] - S * x)
    row = [RING.to_poly(sp.expand(S * sp.cos(a))), RING.to_poly(x)]  # S does not divide x
    out = [RING.from_poly(r) for r in RING.common_divide(row, cand)]
    assert RING.is_zero(out[0] - S * sp.cos(a)) and out[1] == x


def test_common_divide_takes_a_candidates_own_symbols_as_generators():
    """A candidate with a symbol the row lacks (a parameter k) divides nothing: it is no factor of a
    row free of k (taken as a number, 1/k would divide everything)."""
    k = sp.Symbol("k", positive=True)
    row = [RING.to_poly(sp.expand(x * sp.cos(a))), RING.to_poly(x)]
    for cand in ([RING.to_poly(k)], [RING.to_poly(k * S)], [RING.to_poly(k * x)]):
        out = [RING.from_poly(r) for r in RING.common_divide(row, cand)]
        assert RING.is_zero(out[0] - x * sp.cos(a)) and out[1] == x, cand


da, db, dda, ddb, k = sp.symbols("da db dda ddb k", real=True)


def _lagranges_equations(L):
    """d/dt dL/d(dq) - dL/dq by expressions, the chain rule for d/dt: the independent route."""
    qs, dqs, ddqs = (a, b), (da, db), (dda, ddb)

    def d_dt(f):
        return sum(sp.diff(f, q) * dq + sp.diff(f, dq) * ddq for q, dq, ddq in zip(qs, dqs, ddqs))
    return [d_dt(sp.diff(L, dq)) - sp.diff(L, q) for q, dq in zip(qs, dqs)]


@pytest.mark.parametrize("L", [
    # a double pendulum: cos(a - b) is no sin/cos of an angle itself, so L is rewritten first
    da**2 + (da**2 + db**2 + 2 * da * db * sp.cos(a - b)) / 2 + 2 * x * sp.cos(a) + x * sp.cos(b),
    # sin/cos of the angles themselves, read as generators; a torsion spring, where an angle
    # occurs outside its sin and cos; the squares of sines that the rows reduce
    (x * da**2 * sp.sin(b)**2 + db**2) / 2 + x * da * db * sp.cos(a) * sp.sin(b) - k * a**2 / 2 - y * sp.sin(a)**3,
])
def test_lagrange_gives_lagranges_equations_in_normal_form(L):
    rows = RING.lagrange(L, [a, b], [da, db], [dda, ddb])
    assert rows is not None and len(rows) == 2
    for row, expected in zip(rows, _lagranges_equations(L)):
        assert RING.is_zero(row - expected), row
        assert row == RING.normal(row)
        assert all(p.exp < 2 for p in sp.expand(row).atoms(sp.Pow) if p.base in (sp.sin(a), sp.sin(b))), row


def test_lagrange_of_a_lagrangian_that_is_no_polynomial_in_sin_cos_is_none():
    assert RING.lagrange(da**2 / 2 + sp.sqrt(1 + sp.cos(a)), [a], [da], [dda]) is None


def test_cancel_divides_out_a_trig_factor_of_the_denominator_that_the_normal_form_hides():
    """No candidates: sin(a - b) is found as a factor of the denominator, and divides the
    numerator, where the normal form hides it (S sin a, its sin(a)**2 reduced: no gcd sees it)."""
    expr = RING.normal(sp.expand(S * sp.sin(a) * x)) / RING.normal(sp.expand(S * y * sp.cos(a)))
    assert RING.cancel(expr) == x * sp.sin(a) / (y * sp.cos(a))


def _refused(*_, **__):
    raise AssertionError("the slower route was taken")


def test_a_rational_function_is_cancelled_in_sympys_field_not_by_sympy_cancel(monkeypatch):
    """cancelled() is sympy.cancel's result, computed in the field of rational functions: for a
    rational function sympy.cancel is never called (it is for anything else, a sqrt here)."""
    from zmpkit.derive import trig

    expr = (x ** 2 - y ** 2) / (x + y) + 1 / (2 * x)
    expected, root = sp.cancel(expr), sp.cancel(sp.sqrt(2) * (x ** 2 - 1) / (x - 1))
    monkeypatch.setattr(trig.sp, "cancel", _refused)
    assert trig.cancelled(expr) == expected
    with pytest.raises(AssertionError, match="slower route"):
        trig.cancelled(sp.sqrt(2) * (x ** 2 - 1) / (x - 1))
    monkeypatch.undo()
    assert trig.cancelled(sp.sqrt(2) * (x ** 2 - 1) / (x - 1)) == root
    field = trig.in_field(expr)
    assert field is not None and field.numer.as_expr() / field.denom.as_expr() == expected
    assert trig.in_field(sp.Integer(3)) is None and trig.in_field(sp.sqrt(x)) is None


def test_a_polynomial_in_sin_cos_is_read_straight_into_the_field(monkeypatch):
    """sin/cos of the angles read as the ring's generators without rewriting the expression
    (to_poly) or falling back to cancelled(), to the same fraction as the field of to_poly's
    polynomial; a function of a parameter is rewritten first, then read into the field."""
    from zmpkit.derive import trig

    ring = TrigRing([a, b])
    s_a, s_b, c_a, c_b = (ring.to_poly(f(angle)) for f in (sp.sin, sp.cos) for angle in (a, b))
    expr = x * sp.sin(a) ** 2 / (sp.cos(b) + y)
    field = trig.in_field(ring.to_poly(expr))  # the slower route, taken by hand
    monkeypatch.setattr(ring, "to_poly", _refused)
    monkeypatch.setattr(trig, "cancelled", _refused)
    num, den, gens = ring.fraction(expr)
    assert gens == (s_a, s_b, c_a, c_b, x, y) and num.gens == gens
    opaque = sp.cos(x) * sp.sin(a) ** 2
    with pytest.raises(AssertionError, match="slower route"):
        ring.fraction(opaque)  # cos(x) is no generator: to_poly rewrites it first
    monkeypatch.undo()
    cross = num.as_expr() * field.denom.as_expr() - den.as_expr() * field.numer.as_expr()
    assert den.as_expr() != 1 and ring.is_zero(ring.from_poly(cross))
    expected = ring.fraction(opaque)
    monkeypatch.setattr(trig, "cancelled", _refused)
    assert ring.fraction(opaque) == expected  # to_poly, then the field


def test_a_fraction_is_on_the_generators_of_both_sides_and_the_extra_ones(monkeypatch):
    """fraction's generators: the ring's s and c, then every other symbol of the numerator, the
    denominator and ``extra``, by name, on either route (the field's, and cancelled's for a Float)."""
    ring = TrigRing([a])
    s, c = ring.to_poly(sp.sin(a)), ring.to_poly(sp.cos(a))
    for expr in (x * sp.cos(a) / y, 0.5 * x * sp.cos(a) / y):
        num, den, gens = ring.fraction(expr, extra=(b ** 2,))
        assert gens == (s, c, b, x, y) and num.gens == den.gens == gens
        assert sp.simplify(num.as_expr() / den.as_expr() - ring.to_poly(expr)) == 0


def test_a_tangent_of_an_angle_is_refused_by_every_route():
    with pytest.raises(ValueError, match=r"cannot write tan\(a\) as a polynomial"):
        RING.normal(sp.tan(a) * x)
    with pytest.raises(ValueError, match=r"cannot write tan\(a\) as a polynomial"):
        RING.cancel(sp.sin(a) / sp.tan(a))


def test_the_generators_are_named_after_their_angles():
    """to_poly's generators s_i, c_i (Dummies: printed with an underscore) carry their angle's name,
    which also sets their order, and so the order of the ring's forms."""
    assert str(RING.to_poly(x * sp.sin(a) * sp.cos(b) + sp.cos(a))) == "_c_a + _c_b*_s_a*x"
