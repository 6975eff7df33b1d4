"""Compact forms of the derived expressions, for code generation only.

The derivation keeps every expression in the trig normal form of :mod:`zmpkit.derive.trig`
(polynomials in sin/cos of single angles): it decides zero and cancels exactly. Expanded, that
form is long: the articulated forward dynamics have 126 arithmetic operations in it. The C is
generated from a factored form of the same function instead:

1. each polynomial is split by its non-angle monomials (torques, velocities, parameters);
   each trig coefficient is rewritten as sin/cos of sums (product-to-sum, then sum-to-product,
   e.g. ``sin(theta1)cos(theta2) - sin(theta2)cos(theta1) -> sin(theta1 - theta2)``), multiple
   angles brought back to the single one (``sin(2u) -> 2 sin(u) cos(u)``);
2. the result is factored by a greedy multivariate Horner scheme (common monomials and numeric
   content pulled out first), so ``l**2*m`` and ``sin(theta1 - theta2)`` are multiplied once;
3. ``sympy.cse`` across all outputs of a function shares what they have in common (the
   determinant of the mass matrix, the trig calls).

The form generated is checked to compute the normal form exactly (same_form.py): in the trig ring,
its shared subexpressions substituted back, so a bug in any step here fails the regeneration
rather than the numbers.

Functions too big to expand (the bipeds', shared factors of an LDL^T solve) keep their derived form
and get step 3 alone: ``sympy.cse`` over the graph, which rewrites nothing but where a value is
computed (and the sign a sum is written with); that form is checked exactly too, as the same graph
once both are in a canonical form (a slip in how it is put together fails the regeneration).
"""
from __future__ import annotations

import math
import random

import casadi as ca
import sympy as sp
from sympy.simplify.fu import TR8, TR9

from ..trig import TrigRing
from .same_form import equal_as_graphs, equal_in_ring
from .to_casadi import Translator

_TRIG = (sp.sin, sp.cos)


class CompactionError(AssertionError):
    """A compacted expression differs from the one it replaces (a bug in this module)."""


def compact_function(outputs):
    """``(replacements, outputs)`` as :func:`sympy.cse` returns them, for a list of output
    expressions: the cheapest (by :func:`cost`) of the compact form with sin/cos of angle sums
    (``sin(theta1 - theta2)``), the same with every sum expanded into sin/cos of single angles
    (fewer distinct arguments, each one sincos call), and the normal form as it is."""
    outputs = [sp.sympify(e) for e in outputs]
    return check(min(candidates(outputs).values(), key=lambda form: cost(_function(*form))), outputs)


MAX_NODES = 2000  # tree nodes past which the expanded-polynomial rewriting is not tried


def candidates(outputs):
    """{name: (replacements, outputs)}: the forms :func:`compact_function` chooses from. Functions
    whose expression trees pass MAX_NODES nodes (the bipeds' dynamics, derived already as shared
    factors of an LDL^T solve: small as a graph, huge as a tree) keep their derived form: expanding
    them into polynomials to refactor them would take minutes and undo the sharing."""
    outputs = [sp.sympify(e) for e in outputs]
    if tree_nodes(outputs, MAX_NODES) > MAX_NODES:
        return {"normal form, shared": _cse(outputs), "normal form": ([], outputs)}
    compactor = Compactor(TrigRing(_angles_of(outputs)))
    sums = economise_trig([absorb_sign(compactor(e)) for e in outputs])
    singles = [e.xreplace({f: sp.expand_trig(f) for f in e.atoms(*_TRIG) if f.args[0].is_Add}) for e in sums]
    return {"angle sums": _cse(sums), "single angles": _cse(singles), "normal form": ([], outputs)}


def tree_nodes(exprs, limit):
    """The number of nodes of the trees of ``exprs``, shared subtrees counted every time they occur
    (counting stops past ``limit``)."""
    count, stack = 0, list(exprs)
    while stack and count <= limit:
        count += 1
        stack.extend(stack.pop().args)
    return count


def check(form, outputs):
    """``form``, once it is shown exactly to compute ``outputs`` (same_form.py): in the trig ring,
    or for trees past MAX_NODES (cse of the graph alone) as the same canonical graph; a
    CompactionError naming the first output that differs if not, and a seeded random point where
    the two differ numerically (:func:`_where_they_differ`; issue 35, defect 16)."""
    outputs = [sp.sympify(e) for e in outputs]
    if tree_nodes(outputs, MAX_NODES) > MAX_NODES:
        wrong, where = equal_as_graphs(form, outputs), "as a graph"
    else:
        wrong, where = equal_in_ring(form, outputs, TrigRing(_angles_of(outputs))), "in the trig ring"
    if wrong is not None:
        raise CompactionError(f"compact form of output {wrong} differs from it {where}: "
                              f"{_short(form[1][wrong])} != {_short(outputs[wrong])}; "
                              f"{_where_they_differ(form, outputs, wrong)}")
    return form


WITNESS_POINTS, WITNESS_SEED, WITNESS_RTOL, WITNESS_ATOL = 20, 0, 1e-9, 1e-12


def _where_they_differ(form, outputs, i):
    """For the message of a form the exact check rejects: the first of WITNESS_POINTS seeded
    random points (each symbol in [-2, 2], three decimals) where output ``i`` of ``form`` and of
    ``outputs`` differ numerically (past WITNESS_RTOL relative and WITNESS_ATOL absolute: rounding
    is no difference; NaN on one side only is), or that none of them shows a difference. It never
    decides: the exact check does (a difference of 1e-15 is one); this only tells where to look."""
    replacements, exprs = form
    free = sorted(set(_free(replacements, [exprs[i]])) | outputs[i].free_symbols, key=str)
    try:
        compact = sp.lambdify(free, [exprs[i]], "math", cse=lambda _: (replacements, [exprs[i]]))
        derived = sp.lambdify(free, [outputs[i]], "math", cse=True)  # a graph: its tree may be huge
    except Exception as exc:  # noqa: BLE001 - the message must not hide the CompactionError
        return f"not evaluated numerically ({type(exc).__name__}: {exc})"
    rng = random.Random(WITNESS_SEED)
    for _ in range(WITNESS_POINTS):
        point = [round(rng.uniform(-2, 2), 3) for _ in free]
        a, b = _value(compact, point), _value(derived, point)
        if math.isnan(a) != math.isnan(b) or not (math.isnan(a) or math.isclose(
                a, b, rel_tol=WITNESS_RTOL, abs_tol=WITNESS_ATOL)):
            at = _short(", ".join(f"{s}={v!r}" for s, v in zip(free, point)), 400) or "any point"
            return f"at {at} the compact form gives {a!r} and the derived output {b!r}"
    return (f"they agree to a relative {WITNESS_RTOL:g} at {WITNESS_POINTS} seeded random points "
            "(the difference is smaller, or lies where no point was tried)")


def _value(function, point):
    """``function(*point)[0]`` as a float; NaN where it is undefined (a division by zero, a square
    root of a negative number) or not real."""
    try:
        return float(function(*point)[0])
    except (ArithmeticError, ValueError, TypeError):
        return math.nan


def _short(expr, limit=200):
    text = str(expr)
    return text if len(text) <= limit else text[:limit] + " ..."


def form_counts(form):
    """:func:`operation_counts` of a form."""
    return operation_counts(_function(*form))


def _cse(exprs):
    return sp.cse(exprs, symbols=sp.numbered_symbols("zk_", real=True), order="canonical")


def economise_trig(exprs):
    """sin/cos of a sum by the addition formula wherever sin/cos of its terms are computed
    anyway: two products and a sum cost far less than one more trig call."""
    while True:
        calls = set().union(*(e.atoms(*_TRIG) for e in exprs))
        rules = {}
        for call in calls:
            if call.args[0].is_Add:
                expanded = sp.expand_trig(call)
                if expanded != call and expanded.atoms(*_TRIG) <= calls:
                    rules[call] = expanded
        if not rules:
            return exprs
        exprs = [e.xreplace(rules) for e in exprs]


def absorb_sign(expr):
    """``expr`` with the signs of its products moved into sums, where they cost nothing
    (``-(a*(b - c)) -> a*(c - b)``); bottom up, so at most one negation is left per output."""
    if expr.is_Atom or expr.func in _TRIG:
        return expr
    expr = expr.func(*[absorb_sign(a) for a in expr.args])
    if not isinstance(expr, sp.Mul):
        return expr
    factors = list(expr.args)
    sign = 1
    for i, f in enumerate(factors):  # a sum of negative terms only: its sign goes to the product
        base, exp = f.as_base_exp()
        if isinstance(base, sp.Add) and exp.is_Integer and exp % 2 and all(
                t.could_extract_minus_sign() for t in base.args):
            factors[i] = _negate(base)**exp
            sign = -sign
    coeff = sp.Mul(*[f for f in factors if f.is_Number]) * sign
    factors = [f for f in factors if not f.is_Number]
    if coeff.is_negative:
        for i, f in enumerate(factors):  # a mixed sum takes the sign for free
            base, exp = f.as_base_exp()
            if isinstance(base, sp.Add) and exp.is_Integer and exp % 2:
                factors[i] = _negate(base)**exp
                coeff = -coeff
                break
    return sp.Mul(coeff, *factors)


def _negate(add):
    return sp.Add(*[-t for t in add.args])


def _angles(expr):
    """The symbols that appear inside sin/cos."""
    return set().union(*(f.args[0].free_symbols for f in sp.sympify(expr).atoms(*_TRIG)))


def _angles_of(exprs):
    return sorted(set().union(*(_angles(e) for e in exprs)), key=str)


class Compactor:
    """Steps 1 and 2 of the module doc, called on one expression: every sum in it rewritten as a
    polynomial in its non-angle symbols whose trig coefficients are sin/cos of sums, then put in
    Horner form; equal subexpressions compacted once (memoised). ``ring`` names the angles."""

    def __init__(self, ring):
        self.ring = ring
        self._memo = {}

    def __call__(self, expr):
        if expr not in self._memo:
            self._memo[expr] = self._compact(expr)
        return self._memo[expr]

    def _compact(self, expr):
        if expr.is_Atom or expr.func in _TRIG:
            return expr
        if isinstance(expr, sp.Mul):
            return sp.Mul(*[self(a) for a in expr.args])
        if isinstance(expr, sp.Pow) and expr.exp.is_Integer:
            return sp.Pow(self(expr.base), expr.exp)
        if isinstance(expr, sp.Add):
            return self._sum(expr)
        return expr.func(*[self(a) for a in expr.args])  # Min, Max, sqrt, Piecewise ...

    def _sum(self, expr):
        """A sum: compacted as a polynomial in its atoms, with non-polynomial parts (Min, Max,
        a quotient) made atoms after compacting them on their own."""
        atoms = {}
        poly = self._atomize(expr, atoms)
        num, den = sp.fraction(sp.together(poly))
        out = self._polynomial(num) / (self._polynomial(den) if den != 1 else 1)
        return out.xreplace({d: self(node) for d, node in atoms.items()})

    def _atomize(self, expr, atoms):
        if expr.is_Atom or expr.func in _TRIG:
            return expr
        if isinstance(expr, (sp.Add, sp.Mul)) or (isinstance(expr, sp.Pow) and expr.exp.is_Integer):
            return expr.func(*[self._atomize(a, atoms) for a in expr.args])
        dummy = sp.Dummy("atom")
        atoms[dummy] = expr
        return dummy

    def _polynomial(self, expr):
        """The compact form of a polynomial in sin/cos of the angles and other symbols."""
        expr = sp.expand(expr)
        if expr.is_Atom:
            return expr
        others = sorted(expr.free_symbols - set(self.ring.angles), key=str)
        terms = sp.Poly(expr, *others).terms() if others else [((), expr)]
        trig = {}
        total = sp.Integer(0)
        for monom, coeff in terms:
            mono = sp.Mul(*[s**k for s, k in zip(others, monom)])
            total += mono * self._trig(coeff)  # (Poly.terms() gives its coefficients as expressions)
        # trig calls become generators of one polynomial, factored as a whole
        calls = sorted(total.atoms(*_TRIG), key=sp.default_sort_key)
        for call in calls:
            trig[call] = sp.Dummy(str(call))
        gens = [trig[c] for c in calls] + others
        body = sp.expand(total.xreplace(trig))
        if not gens:
            return body
        out = horner(sp.Poly(body, *gens))
        return out.xreplace({v: k for k, v in trig.items()})

    def _trig(self, coeff):
        """A trig polynomial as few sin/cos of sums as product-to-sum, sum-to-product and the
        double-angle rule give; the normal form if that is no shorter."""
        candidate = sp.factor(_single_angles(TR9(sp.expand(TR8(coeff)))))
        return min((coeff, candidate), key=sp.count_ops)


def _single_angles(expr):
    """sin/cos of an integer multiple k*u (k = 2) written in sin/cos of u."""
    def rule(f):
        content, u = f.args[0].as_content_primitive()
        if content != 2:
            return f
        s, c = sp.sin(u), sp.cos(u)
        return 2 * s * c if f.func is sp.sin else 1 - 2 * s**2
    return expr.replace(lambda e: e.func in _TRIG, rule)


def horner(poly):
    """Greedy multivariate Horner form of a Poly: pull out the monomial gcd and the numeric
    content, then factor the generator that occurs in the most terms out of those terms (none
    that occurs in one term only: a monomial is its own form)."""
    if poly.is_zero:
        return sp.Integer(0)
    gens = poly.gens
    common, poly = poly.terms_gcd()
    content, poly = poly.primitive()
    head = sp.Mul(content, *[g**k for g, k in zip(gens, common)])
    terms = poly.terms()
    counts = [sum(1 for m, _ in terms if m[i]) for i in range(len(gens))]
    best = max(range(len(gens)), key=lambda i: (counts[i], -i))
    if counts[best] <= 1:
        return head * poly.as_expr()
    x = gens[best]
    with_x = {tuple(k - (j == best) for j, k in enumerate(m)): c for m, c in terms if m[best]}
    rest = {m: c for m, c in terms if not m[best]}
    inner = horner(sp.Poly.from_dict(with_x, *gens, domain=poly.domain))
    tail = horner(sp.Poly.from_dict(rest, *gens, domain=poly.domain))  # not empty: no x divides every term now
    return head * (x * inner + tail)


def translate_outputs(translate, ports, form=None):
    """The CasADi SX of each output port, from ``form`` (default :func:`compact_function` of all
    outputs at once); ``translate`` is a :class:`~.to_casadi.Translator` over the inputs."""
    sx = _translate(translate, *(form or compact_function([e for port in ports for e in port.symbols])))
    out, start = [], 0
    for port in ports:
        out.append(ca.vertcat(*sx[start:start + port.size]))
        start += port.size
    return out


def _translate(translate, replacements, exprs):
    for symbol, expr in replacements:
        translate.define(symbol, translate(expr))
    return [translate(e) for e in exprs]


def _free(replacements, exprs):
    """The free symbols of a form, sorted by name: its inputs."""
    return sorted(set().union(*(e.free_symbols for e in exprs), *(e.free_symbols for _, e in replacements))
                  - {s for s, _ in replacements}, key=str)


def _function(replacements, exprs):
    """A CasADi Function of a form, over its free symbols (:func:`_free`), to count its operations."""
    free = _free(replacements, exprs)
    inputs = [ca.SX.sym(s.name) for s in free]
    return ca.Function("cost", inputs, _translate(Translator(dict(zip(free, inputs))), replacements, exprs))


_ARITHMETIC = {ca.OP_ADD, ca.OP_SUB, ca.OP_MUL, ca.OP_DIV, ca.OP_NEG, ca.OP_SQ, ca.OP_TWICE, ca.OP_INV,
               ca.OP_CONSTPOW, ca.OP_POW}
_TRIG_OPS = {ca.OP_SIN, ca.OP_COS, ca.OP_TAN, ca.OP_ASIN, ca.OP_ACOS, ca.OP_ATAN, ca.OP_ATAN2}


def operation_counts(function):
    """Counts of a CasADi SX Function's instructions: ``operations`` all of them (inputs,
    outputs and constants included, as CasADi counts), ``arithmetic`` the +, -, *, /, negation,
    square and integer powers, ``trig`` the sin/cos/tan instructions and their inverses, and
    ``trig_calls`` their distinct arguments: the library calls a C compiler emits, since gcc
    fuses sin(x) and cos(x) into one sincos(x)."""
    ops = [function.instruction_id(k) for k in range(function.n_instructions())]
    writer, arguments = {}, set()
    for k, op in enumerate(ops):
        if op in _TRIG_OPS:
            arguments.add(writer[function.instruction_input(k)[0]])
        if op != ca.OP_OUTPUT:  # an output's "output" is (port, element), not a work index
            for w in function.instruction_output(k):
                writer[w] = k
    return {"operations": len(ops), "arithmetic": sum(op in _ARITHMETIC for op in ops),
            "trig": sum(op in _TRIG_OPS for op in ops), "trig_calls": len(arguments)}


def cost(function):
    """What the generated code minimises: trig library calls first (each costs as much as tens
    of products), then arithmetic, then everything else."""
    counts = operation_counts(function)
    return counts["trig_calls"], counts["arithmetic"], counts["operations"]


def used_inputs(function):
    """For each input of a CasADi SX Function, the indices of its elements the outputs depend
    on: the only ones whose finiteness the runtime needs to check."""
    inputs = function.sx_in()
    outputs = ca.vertcat(*function.call(inputs))
    return [[j for j in range(sx.numel()) if ca.depends_on(outputs, sx[j])] for sx in inputs]
