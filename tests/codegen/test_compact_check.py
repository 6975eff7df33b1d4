"""The compact form of every generated function is checked exactly (derive/codegen/same_form.py):
a right form passes, and a wrong one fails, including one wrong by far less than any numeric
comparison at a few points would notice."""
import re

import pytest
import sympy as sp

from zmpkit import derive
from zmpkit.derive.codegen import compact
from zmpkit.derive.codegen.compact import MAX_NODES, CompactionError, check, compact_function, tree_nodes

TINY = sp.Rational(1, 10**15)  # a product changed by 1e-15: rounding, to a numeric check


def outputs(model, name):
    function = next(f for f in derive.model(model).functions() if f.name == f"{model}_{name}")
    return [sp.sympify(e) for port in function.outputs for e in port.symbols]


@pytest.fixture(scope="module")
def small():
    """A function compacted by rewriting (angle sums, Horner), checked in the trig ring."""
    exprs = outputs("articulated", "forward_dynamics")
    assert tree_nodes(exprs, MAX_NODES) <= MAX_NODES
    return exprs, compact_function(exprs)


@pytest.fixture(scope="module")
def saturated():
    """One with Min/Max of compacted arguments (the saturated delta)."""
    exprs = outputs("articulated", "control")
    assert any(e.has(sp.Min) for e in exprs)
    return exprs, compact_function(exprs)


@pytest.fixture(scope="module")
def big():
    """A biped graph past MAX_NODES, compacted by cse alone, checked as a canonical graph."""
    exprs = outputs("prismatic_biped", "forward_dynamics")
    assert tree_nodes(exprs, MAX_NODES) > MAX_NODES
    form = compact_function(exprs)
    assert form[0], "the biped's form shares subexpressions"
    return exprs, form


def mutated(form, change):
    """``form`` with the first replacement (else output) that ``change`` alters replaced."""
    replacements, exprs = form
    for i, (symbol, expr) in enumerate(replacements):
        new = change(expr)
        if new is not None and new != expr:
            return replacements[:i] + [(symbol, new)] + replacements[i + 1:], exprs
    for i, expr in enumerate(exprs):
        new = change(expr)
        if new is not None and new != expr:
            return replacements, exprs[:i] + [new] + exprs[i + 1:]
    raise AssertionError("no part of the form could be changed")


def nudge_product(expr):
    """The first product times 1 + TINY."""
    mul = next((a for a in sp.preorder_traversal(expr) if a.is_Mul), None)
    return None if mul is None else expr.xreplace({mul: mul * (1 + TINY)})


def sin_to_cos(expr):
    calls = sorted(expr.atoms(sp.sin), key=sp.default_sort_key)
    return expr.xreplace({calls[0]: sp.cos(calls[0].args[0])}) if calls else None


def swap_order(expr):
    """a - b -> b - a in the first subtraction (a sign cse never moves alone)."""
    add = next((a for a in sp.preorder_traversal(expr) if a.is_Add and len(a.args) == 2), None)
    return None if add is None else expr.xreplace({add: -add})


def test_right_forms_pass(small, saturated, big):
    for exprs, form in (small, saturated, big):
        assert check(form, exprs) is form


@pytest.mark.parametrize("change", [nudge_product, sin_to_cos, swap_order])
@pytest.mark.parametrize("which", ["small", "saturated", "big"])
def test_a_wrong_form_fails(request, which, change):
    exprs, form = request.getfixturevalue(which)
    with pytest.raises(CompactionError, match="differs from it"):
        check(mutated(form, change), exprs)


def test_a_wrong_argument_of_min_fails(saturated):
    exprs, form = saturated

    def wrong_bound(expr):
        m = next((a for a in sp.preorder_traversal(expr) if isinstance(a, sp.Min)), None)
        return None if m is None else expr.xreplace({m: m.func(*[a + TINY if a.is_Symbol else a for a in m.args])})
    with pytest.raises(CompactionError, match="in the trig ring"):
        check(mutated(form, wrong_bound), exprs)


@pytest.mark.slow  # 4-7 s: the default tier keeps this file's quicker cases of the same behaviour
def test_the_graph_check_accepts_what_cse_does_and_no_other_rewrite():
    a, b, g, m, t = sp.symbols("a b g m t", real=True)
    s = -a**2 * sp.cos(t) - b + g  # cse writes m*(...) as -m*(a**2*cos(t) + b - g)
    exprs = [m * s + sp.sin(-a - b) / (m * s)**2, sp.Min(a, m * s) * (a + b + g), (a + b) * sp.cos(b - a)]
    exprs += [e * sp.Integer(10) ** 40 for e in exprs]  # same sums again: shared, not re-expanded
    padded = [e + sp.Add(*[sp.Symbol(f"x{i}") for i in range(MAX_NODES)]) for e in exprs]  # past MAX_NODES
    form = sp.cse(padded, symbols=sp.numbered_symbols("zk_", real=True), order="canonical")
    assert form[0]
    assert check(form, padded) is form
    expanded = [sp.expand(padded[0])] + padded[1:]  # equal, but a rewrite cse does not make
    with pytest.raises(CompactionError, match="output 0 differs from it as a graph"):
        check(([], expanded), padded)


def test_the_canonical_graph_tells_unequal_functions_apart_and_finds_what_cse_spells_otherwise():
    """equal_as_graphs, form by form: sound (1/a is not a, a**2 not the number 2**2, 1/(2a + 2b) not
    -2/(a + b)) and complete for the spellings cse makes (a shared -(a + b) under sin and cos, at
    any scale; a shared a**2 inverted; a sum that cancels to zero; a zero base inverted: opaque)."""
    from zmpkit.derive.codegen.same_form import equal_as_graphs

    a, b, x0 = sp.symbols("a b x0", real=True)

    def same(replacements, output, expr):
        return equal_as_graphs((replacements, [output]), [expr]) is None

    assert not same([], 1 / a, a) and not same([], a**2, sp.Integer(4)) and not same([], 1 / a**2, 1 / a)
    assert same([], 1 / (2 * a + 2 * b), 1 / (a + b) / 2) and not same([], 1 / (2 * a + 2 * b), -2 / (a + b))
    for negated in (-a - b, -(a + b) / 2, -a / 3 + b / 5):
        assert same([(x0, negated)], sp.sin(x0), sp.sin(negated))  # sympy turns sin(-u) into -sin(u)
        assert same([(x0, negated)], sp.sin(x0), -sp.sin(-negated))
        assert same([(x0, negated)], sp.cos(x0), sp.cos(-negated))
        assert not same([(x0, negated)], sp.sin(x0), sp.sin(-negated))
        assert not same([(x0, negated)], sp.sin(x0), 2 * sp.sin(-negated))
    assert same([(x0, a**2)], 1 / x0, a**-2) and same([(x0, a**2)], x0**3, a**6)
    assert same([(x0, a - b)], x0 - a + b, sp.Integer(0))
    assert same([(x0, a)], x0 + a, 2 * a) and not same([(x0, a)], x0 + a, a)  # like terms of both spellings
    assert same([(x0, a + b)], 2 * x0, 2 * a + 2 * b) and same([(x0, a + b)], x0**2, (a + b)**2)
    assert not same([(x0, a + b)], x0**2, 2 * a + 2 * b)
    # a node that is no polynomial is a factor of its own, told apart by its head and its arguments,
    # in order (a set for min and max)
    assert not same([], sp.Min(a, b), sp.Max(a, b)) and not same([], sp.sqrt(a), sp.sqrt(b))
    assert not same([], sp.atan2(a, b), sp.atan2(b, a))
    assert same([(x0, a)], sp.Min(x0, b), sp.Min(a, b))  # sympy orders Min(x0, b) as (b, x0)
    zero = sp.Pow(x0 - a + b, -1, evaluate=False)  # 1/0, spelled so: a factor of its own, not an error
    assert same([(x0, a - b)], zero, zero) and not same([(x0, a - b)], zero, a)


def test_the_ring_check_keys_a_conditional_by_its_conditions_too():
    from zmpkit.derive.codegen.same_form import equal_in_ring
    from zmpkit.derive.trig import TrigRing

    a, x0 = sp.symbols("a x0", real=True)
    ring = TrigRing([a])
    ramp = lambda v, k: sp.Piecewise((v, v > k), (0, True))  # noqa: E731
    assert equal_in_ring(([(x0, a)], [ramp(x0, 0)]), [ramp(a, 0)], ring) is None
    assert equal_in_ring(([(x0, a)], [ramp(x0, 0)]), [ramp(a, 1)], ring) == 0


def test_a_sum_with_a_quotient_compacts_to_an_equal_sum_its_denominator_kept():
    """The compactor on sums over a denominator (a half, a polynomial) and with atoms (Min, a
    square root) inside: each compacted sum equals the sum it was given, at seeded random points."""
    import random

    from zmpkit.derive.codegen.compact import Compactor
    from zmpkit.derive.trig import TrigRing
    a, x, y = sp.symbols("a x y", real=True)
    sums = [(x + y * sp.sin(a)) / 2 + y, (sp.sin(a) + x) / (x**2 + 1) + y * sp.cos(a),
            sp.Min(x, y) * sp.cos(a) + sp.sqrt(x**2 + 1) / (y + 3) + x]
    compactor = Compactor(TrigRing([a]))
    rng = random.Random(7)
    for expr in sums:
        out = compactor(expr)
        for _ in range(5):
            point = {a: rng.uniform(-3, 3), x: rng.uniform(-2, 2), y: rng.uniform(-2, 2)}
            assert float(out.subs(point)) == pytest.approx(float(expr.subs(point)), rel=1e-13, abs=1e-13), (expr, out)


def test_each_coefficient_of_the_other_symbols_gets_its_own_trig_form():
    """_polynomial compacts the trig polynomial that multiplies each monomial of the other symbols on
    its own: m's coefficient becomes sin(a + b) although the whole polynomial's sum-to-product form
    (l sin(a)**3 with it) is no shorter, so the whole is not rewritten."""
    from zmpkit.derive.codegen.compact import Compactor
    from zmpkit.derive.trig import TrigRing
    a, b, m, l = sp.symbols("a b m l", real=True)
    expr = m * (sp.sin(a) * sp.cos(b) + sp.cos(a) * sp.sin(b)) + l * sp.sin(a)**3
    assert Compactor(TrigRing([a, b]))._polynomial(expr) == l * sp.sin(a)**3 + m * sp.sin(a + b)


def test_horner_pulls_out_the_gcd_and_content_then_the_generator_in_the_most_terms():
    from zmpkit.derive.codegen.compact import horner
    x, y, z, a = sp.symbols("x y z a")
    assert horner(sp.Poly(0, x, y)) == 0
    assert horner(sp.Poly(6 * x**2 * y, x, y)) == 6 * x**2 * y
    w = sp.Symbol("w")  # no generator in two terms: the sum as it is (not x*y + a*(z + w))
    assert horner(sp.Poly(x * y + a * z + a * w, x, y, z, w)) == x * y + a * z + a * w
    assert horner(sp.Poly(2 * x**2 * y + 4 * x * y + 6 * x, x, y)) == 2 * x * (y * (x + 2) + 3)
    assert horner(sp.Poly(x * y + x * z + y * z + z, x, y, z)) == z * (x + y + 1) + x * y  # z is in 3 terms
    for coefficients in ((sp.Rational(1, 2), sp.Rational(1, 3), 5), (a, 2 * a, a**2)):  # over QQ, over ZZ[a]
        c1, c2, c3 = coefficients
        poly = sp.Poly(c1 * x * y + c2 * x * z + c3 * y * z + z, x, y, z)
        assert sp.expand(horner(poly) - poly.as_expr()) == 0


def test_sin_cos_of_a_sum_is_expanded_only_where_the_calls_it_needs_are_made_anyway():
    from zmpkit.derive.codegen.compact import economise_trig
    a, b, x = sp.symbols("a b x", real=True)
    alone = [sp.sin(a + b) * x, sp.sin(a)]  # cos(a), sin(b), cos(b) are not computed: one call is cheaper
    assert economise_trig(alone) == alone
    made = [sp.sin(a + b) * x, sp.sin(a) * sp.cos(b), sp.cos(a) * sp.sin(b) + x]
    assert economise_trig(made) == [(sp.sin(a) * sp.cos(b) + sp.cos(a) * sp.sin(b)) * x, *made[1:]]


def test_the_candidates_are_named_and_cse_names_real_symbols_in_canonical_order():
    """The names benchmarks/compact_forms.py prints; the symbols zk_0, zk_1, ... real (as the values
    they stand for); and exactly MAX_NODES tree nodes is not too big to expand."""
    from zmpkit.derive.codegen import compact
    x, y = sp.symbols("x y", real=True)
    assert sorted(compact.candidates([sp.sin(x) * y])) == ["angle sums", "normal form", "single angles"]
    replacements, _ = compact.candidates([sp.sin(x + y) * (x + y), sp.cos(x + y) * (x + y)])["angle sums"]
    assert [s.name for s, _ in replacements] == ["zk_0"] and all(s.is_real for s, _ in replacements)
    at_limit = [x * y] * ((compact.MAX_NODES - 2) // 3) + [sp.Integer(2)] * 2
    assert compact.tree_nodes(at_limit, compact.MAX_NODES) == compact.MAX_NODES
    assert "angle sums" in compact.candidates(at_limit)


@pytest.mark.parametrize("expr,absorbed", [
    ("-x*(y - z)", "x*(z - y)"),  # a mixed sum takes the product's sign
    ("-x*(-a - b)*(y - z)", "x*(a + b)*(y - z)"),  # a sum of negative terms gives its sign away
    ("-x*(-a - b)**3*(y - z)", "x*(a + b)**3*(y - z)"),  # through an odd power
    ("-x*(-a - b)**2*(y - z)", "x*(-a - b)**2*(z - y)"),  # not through an even one
    ("-x*(a - b)**2*(y - z)", "x*(a - b)**2*(z - y)"),  # the sign goes to an odd power only
    ("-x*(y - z)**2", "-x*(y - z)**2"),  # or stays
    ("3*x*(-a - b)**3*(y - z)**3", "3*x*(a + b)**3*(z - y)**3"),
])
def test_the_sign_of_a_product_moves_into_a_sum_where_it_costs_nothing(expr, absorbed):
    from zmpkit.derive.codegen.compact import absorb_sign
    names = {n: sp.Symbol(n) for n in "abxyz"}
    expr, absorbed = sp.sympify(expr, locals=names), sp.sympify(absorbed, locals=names)
    out = absorb_sign(expr)
    assert out == absorbed and sp.expand(out - expr) == 0


def test_the_ring_check_takes_min_and_max_arguments_as_a_set_and_other_heads_in_order():
    """Min(x*(y + 1), x - z) is Min(x*y + x, x - z), though SymPy orders the two pairs of
    arguments differently; atan2(x, y) is not atan2(y, x)."""
    x, y, z = sp.symbols("x y z", real=True)
    for head in (sp.Min, sp.Max):
        form, output = head(x * (y + 1), x - z), head(x * y + x, x - z)
        assert form.args.index(x - z) != output.args.index(x - z)
        assert check(([], [form]), [output]) == ([], [form])
    with pytest.raises(CompactionError, match=r"^compact form of output 0 differs from it in the trig ring: "
                                              r"atan2\(x, y\) != atan2\(y, x\); at x=1.378, y=1.032 the "
                                              r"compact form gives 0.92799\d+ and the derived output 0.64280\d+$"):
        check(([], [sp.atan2(x, y)]), [sp.atan2(y, x)])


def test_exactly_max_nodes_tree_nodes_are_checked_in_the_ring_where_an_expanded_form_passes():
    from zmpkit.derive.codegen import compact
    x, y = sp.symbols("x y", real=True)
    outputs = [x * y] * ((compact.MAX_NODES - 5) // 3) + [(x + 1) ** 2]  # 3 nodes each, and 5
    assert compact.tree_nodes(outputs, compact.MAX_NODES) == compact.MAX_NODES
    expanded = outputs[:-1] + [x**2 + 2 * x + 1]  # equal in the ring, not as a graph
    assert check(([], expanded), outputs) == ([], expanded)
    with pytest.raises(CompactionError, match="differs from it as a graph"):
        check(([], expanded + [x]), outputs + [x])  # one node more: the graph check


def _swing_like():
    """Outputs shaped like the biped's swing path (derive/biped.py): a clamped sigma, its square,
    and a rate, all behind one Piecewise condition that cse names once for all of them."""
    x, x0, t, xd = sp.symbols("x x_start trigger xd", real=True)
    raw = (x - x0) / (t - x0)
    sigma = sp.Piecewise((1, t <= x0), (sp.Min(sp.Max(raw, 0), 1), True))
    moving = sp.Piecewise((0, t <= x0), (sp.Piecewise((1, raw < 1), (0, True)), True))
    return [sigma, sigma**2 * (3 - 2 * sigma), moving * xd / (t - x0)]


@pytest.mark.slow  # 4-7 s: the default tier keeps this file's quicker cases of the same behaviour
def test_a_condition_named_by_cse_is_the_condition_written_out():
    """Issue 35, defect 16: cse names a condition the Piecewise share (zk_0 = trigger <= x_start);
    both checks take that symbol for the condition, so an equal form passes, in the ring and as a
    graph; one whose condition or branch really differs still fails."""
    exprs = _swing_like()
    form = compact.candidates(exprs)["angle sums"]  # cse of the compacted outputs
    assert any(isinstance(e, sp.core.relational.Relational) for _, e in form[0]), "cse names the condition"
    assert check(form, exprs) is form
    assert compact_function(exprs)  # each candidate (angle sums, single angles) passes its check
    for name, candidate in compact.candidates(exprs).items():
        assert check(candidate, exprs) is candidate, name
    a, b, c, x0 = sp.symbols("a b c x0", real=True)
    shared = ([(x0, a <= b)], [sp.Piecewise((1, x0), (c, True)), sp.Piecewise((1, x0), (c**2, True))])
    written = [sp.Piecewise((1, a <= b), (c, True)), sp.Piecewise((1, a <= b), (c**2, True))]
    assert check(shared, written) is shared
    with pytest.raises(CompactionError, match="output 1 differs from it in the trig ring"):
        check(shared, [written[0], sp.Piecewise((1, a < b), (c**2, True))])
    padding = sp.Add(*[sp.Symbol(f"p{i}") for i in range(MAX_NODES)])  # past MAX_NODES: the graph check
    big = (shared[0], [e + padding for e in shared[1]])
    assert check(big, [e + padding for e in written]) is big
    with pytest.raises(CompactionError, match="output 0 differs from it as a graph"):
        check(big, [sp.Piecewise((1, a < b), (c, True)) + padding, written[1] + padding])


def test_a_real_mismatch_names_a_seeded_point_where_the_forms_differ():
    """The message of a form that differs gives a point where the two differ (they do there, as
    SymPy evaluates them); one that differs by less than rounding says no seeded point shows it."""
    import re

    a, b, c, x0 = sp.symbols("a b c x0", real=True)
    form = ([(x0, a <= b)], [sp.Piecewise((1, x0), (c, True))])
    derived = [sp.Piecewise((1, a <= b), (c**2, True))]
    with pytest.raises(CompactionError) as err:
        check(form, derived)
    found = re.search(r"; at (.*) the compact form gives (\S+) and the derived output (\S+)$", str(err.value))
    assert found, str(err.value)
    point = {sp.Symbol(k, real=True): sp.Rational(v) for k, v in (p.split("=") for p in found[1].split(", "))}
    assert set(point) == {a, b, c}
    compact_value = form[1][0].xreplace({x0: form[0][0][1]}).xreplace(point)
    assert float(compact_value) == pytest.approx(float(found[2]))
    assert float(derived[0].xreplace(point)) == pytest.approx(float(found[3]))
    assert not sp.Eq(compact_value, derived[0].xreplace(point))
    with pytest.raises(CompactionError, match=r"; they agree to a relative 1e-09 at 20 seeded random points "
                                              r"\(the difference is smaller, or lies where no point was tried\)$"):
        check(([], [a * (1 + TINY)]), [a])


def test_a_form_that_differs_is_shown_cut_at_200_characters():
    """A form that differs is shown whole up to 200 characters and cut with ' ...' beyond the limit."""
    long, exact = sp.Symbol("a" * 201), sp.Symbol("b" * 200)
    with pytest.raises(CompactionError) as err:
        check(([], [long]), [exact])
    message = str(err.value)
    assert message.startswith("compact form of output 0 differs from it in the trig ring: "
                              f"{'a' * 200} ... != {'b' * 200}; at ")  # 201 characters cut, 200 shown whole
    # the point where they differ, cut at 400 characters
    at = re.search(r"; at (.*) the compact form gives ", message).group(1)
    assert len(at) == 404 and at.startswith(f"{'a' * 201}=") and at.endswith(" ...")
