"""Exact simplification of expressions polynomial in sin/cos of the angle coordinates.

Leg kinematics are polynomials in ``sin(q_i)``, ``cos(q_i)`` and other symbols. Writing
``s_i = sin(q_i)``, ``c_i = cos(q_i)`` turns every derived quantity into a rational function
over ``R = Q[s, c, ...] / (s_i**2 + c_i**2 - 1)``. The normal form of that ideal
(``s_i**2 -> 1 - c_i**2``) decides equality exactly and quickly: this replaces whole-matrix
``simplify()`` in the derivation.

``R`` is not a unique factorisation domain, so ``cancel`` can miss a common factor such as
``sin(theta1 - theta2)`` that the normal form spells with no visible factor.
:meth:`TrigRing.divide` finds such quotients exactly: multiplying by the conjugate in each
``s_k`` (``d(s_k) * d(-s_k)`` is free of ``s_k``) leaves a division by a polynomial in the
``c_i`` alone, which is exact in an ordinary polynomial ring.

>>> import sympy as sp
>>> a, b = sp.symbols("a b", real=True)
>>> ring = TrigRing([a, b])
>>> ring.is_zero(sp.sin(a)**2 + sp.cos(a)**2 - 1)
True
>>> ring.is_zero(sp.sin(a - b) - (sp.sin(a) * sp.cos(b) - sp.cos(a) * sp.sin(b)))
True
>>> ring.cancel((sp.sin(a) * sp.cos(b) - sp.cos(a) * sp.sin(b)) / sp.sin(a - b))
1
"""
from __future__ import annotations

from math import comb

import sympy as sp
from sympy.polys.domains import ZZ
from sympy.polys.fields import FracField
from sympy.polys.polyerrors import CoercionFailed
from sympy.polys.polyutils import _sort_gens
from sympy.polys.rings import PolyRing


class _NotRational(Exception):
    """An expression that is not a rational function of its symbols over the rationals."""


def cancelled(expr):
    """``sympy.cancel(expr)``, the same expression, for a rational function of its symbols:
    computed in sympy's field of rational functions (one gcd per operation, shared subtrees
    converted once) instead of on the expression tree, several times faster. The result is
    cancel's own canonical form: numerator and denominator coprime over ZZ, the denominator's
    leading coefficient positive in the generator order cancel uses (``_sort_gens``). Anything
    else (a Float, sqrt, Min ...) goes to ``sympy.cancel`` itself."""
    expr = sp.sympify(expr)
    f = in_field(expr)
    if f is not None:
        return f.numer.as_expr() / f.denom.as_expr()
    return sp.cancel(sp.together(expr))


def in_field(expr, symbols=None, atoms=None):
    """``expr`` as an element of sympy's field of rational functions over ZZ in ``symbols`` (its
    free symbols by default; in ``_sort_gens`` order), cancelled, with each of ``atoms`` (a
    subexpression: the symbol standing for it) read as that symbol; None when it is no rational
    function of them or there is no symbol."""
    symbols = expr.free_symbols if symbols is None else symbols
    if not symbols:
        return None
    field = FracField(_sort_gens(symbols), ZZ)
    try:
        return _to_field(expr, field, atoms or {})
    except (_NotRational, CoercionFailed):
        return None


def _to_field(expr, field, atoms):
    """``expr`` built in ``field`` (a FracField, or a PolyRing where no negative power occurs), each
    of ``atoms`` read as the generator of its symbol."""
    gens = dict(zip(field.symbols, field.gens))
    memo = {atom: gens[symbol] for atom, symbol in atoms.items()}

    def convert(e):
        out = memo.get(e)
        if out is not None:
            return out
        if e.is_Add:
            out = field.zero
            for a in e.args:
                out += convert(a)
        elif e.is_Mul:
            out = field.one
            for a in e.args:
                out *= convert(a)
        elif e.is_Pow and e.exp.is_Integer:
            out = convert(e.base) ** int(e.exp)
        elif e.is_Symbol:
            out = gens[e]
        elif e.is_Rational:
            out = field(e)
        else:
            raise _NotRational(e)
        memo[e] = out
        return out

    return convert(expr)


class TrigRing:
    """Polynomials in sin/cos of ``angles`` modulo ``sin**2 + cos**2 = 1``."""

    def __init__(self, angles):
        self.angles = tuple(angles)
        self._s = tuple(sp.Dummy(f"s_{a.name}") for a in self.angles)
        self._c = tuple(sp.Dummy(f"c_{a.name}") for a in self.angles)
        self._to = {}
        for a, s, c in zip(self.angles, self._s, self._c):
            self._to[sp.sin(a)] = s
            self._to[sp.cos(a)] = c
        self._back = {v: k for k, v in self._to.items()}
        self._angle_set = frozenset(self.angles)

    # -- conversion ---------------------------------------------------------------------
    def to_poly(self, expr):
        """``expr`` with sin/cos of the angles replaced by the generators s_i, c_i, and any other
        function (e.g. cos of a parameter) by a symbol of its own, so it is a polynomial."""
        out = sp.expand_trig(sp.sympify(expr)).xreplace(self._to)
        for f in out.atoms(sp.sin, sp.cos, sp.tan):
            if f.args[0].free_symbols & set(self.angles):
                raise ValueError(f"cannot write {f} as a polynomial in sin/cos of {self.angles}")
        opaque = {f: self._opaque(f) for f in out.atoms(sp.Function)}
        return out.xreplace(opaque) if opaque else out

    def _generators_of(self, expr):
        """(the free symbols of ``to_poly(expr)``, {each sin/cos in expr: its generator}), read off
        ``expr`` itself, so that it can be converted with its sin/cos taken as generators and no
        substituted copy of the tree is built. None for an expression with any other function (to_poly
        rewrites those first)."""
        functions = expr.atoms(sp.Function)
        if not all(f in self._to and f.args[0] in self._angle_set for f in functions):
            return None
        symbols, seen = set(), set()
        stack = [expr]
        while stack:  # the symbols outside sin/cos, as to_poly leaves them
            e = stack.pop()
            if e in seen or e in functions:
                continue
            seen.add(e)
            if e.is_Symbol:
                symbols.add(e)
            else:
                stack.extend(e.args)
        atoms = {f: self._to[f] for f in functions}
        return symbols | set(atoms.values()), atoms

    def _in_field_directly(self, expr):
        """The field element of ``to_poly(expr)`` (see :func:`in_field`), or None (:meth:`_generators_of`)."""
        direct = self._generators_of(expr)
        return None if direct is None else in_field(expr, *direct)

    def _opaque(self, f):
        """The symbol standing for the function ``f`` of no angle (the same one every time)."""
        if f not in self._to:
            self._to[f] = sp.Dummy(f"f_{len(self._to)}", real=f.is_real)
            self._back[self._to[f]] = f
        return self._to[f]

    def from_poly(self, expr):
        return expr.xreplace(self._back)

    def _gens(self, *exprs):
        others = set().union(*(sp.sympify(e).free_symbols for e in exprs)) - set(self._s) - set(self._c)
        gens = self._s + self._c + tuple(sorted(others, key=str))
        return gens or (sp.Dummy("constant"),)

    def _as_poly(self, expr, gens):
        return sp.Poly(expr, *gens)

    # -- normal form --------------------------------------------------------------------
    def _reduce(self, poly):
        """Normal form of a Poly whose first generators are (s..., c...)."""
        out = self._reduced_terms(poly.terms())
        if out is None:
            return poly
        return sp.Poly.from_dict(out or {(0,) * len(poly.gens): 0}, *poly.gens, domain=poly.domain)

    def _reduced_terms(self, terms):
        """{monomial: coefficient} of the normal form of the polynomial with ``terms`` (monomials over
        (s..., c..., others)): every s_i**2 written 1 - c_i**2. None when it is in normal form already."""
        k = len(self._s)
        if all(m[i] < 2 for m, _ in terms for i in range(k)):
            return None
        out = {}
        for monom, coeff in terms:
            expansions = [(list(monom), coeff)]
            for i in range(k):
                half = monom[i] // 2
                if not half:
                    continue
                nxt = []
                for mono, cf in expansions:
                    for j in range(half + 1):
                        m2 = list(mono)
                        m2[i] = monom[i] % 2
                        m2[k + i] = mono[k + i] + 2 * j
                        nxt.append((m2, cf * comb(half, j) * (-1) ** j))
                expansions = nxt
            for mono, cf in expansions:
                key = tuple(mono)
                out[key] = out.get(key, 0) + cf
        return {m: c for m, c in out.items() if c != 0}

    def lagrange(self, lagrangian, coordinates, velocities, accelerations):
        """The rows d/dt dL/d(dq_i) - dL/dq_i of Lagrange's equations, each as :meth:`normal` gives
        it, computed in the sparse polynomial ring QQ[s, c, velocities, ...]: L is converted once and
        differentiated there (d s_i/d q_i = c_i, d c_i/d q_i = -s_i), no expression tree expanded.
        None when L is not a polynomial in sin/cos of the angles and its other symbols."""
        direct = self._generators_of(sp.sympify(lagrangian))
        expr = sp.expand(self.to_poly(lagrangian)) if direct is None else lagrangian
        symbols = expr.free_symbols if direct is None else direct[0]
        others = sorted((symbols | set(coordinates) | set(velocities) | set(accelerations))
                        - set(self._s) - set(self._c), key=str)
        R = PolyRing(self._s + self._c + tuple(others), sp.QQ)
        try:  # the ring's arithmetic expands: no expanded expression is built
            L = R.from_expr(expr) if direct is None else _to_field(expr, R, direct[1])
        except (ValueError, _NotRational, sp.polys.polyerrors.CoercionFailed):
            return None
        gen = dict(zip(R.symbols, R.gens))
        trig = {a: (gen[s], gen[c]) for a, s, c in zip(self.angles, self._s, self._c)}

        def d_dq(f, q):
            out = f.diff(gen[q])
            if q in trig:
                s, c = trig[q]
                out += c * f.diff(s) - s * f.diff(c)
            return out

        def d_dt(f):
            return sum((d_dq(f, q) * gen[dq] + f.diff(gen[dq]) * gen[ddq]
                        for q, dq, ddq in zip(coordinates, velocities, accelerations)), R.zero)

        rows = []
        for q, dq in zip(coordinates, velocities):
            row = d_dt(L.diff(gen[dq])) - d_dq(L, q)
            reduced = self._reduced_terms(row.terms())
            rows.append(self.from_poly((row if reduced is None else R.from_dict(reduced)).as_expr()))
        return rows

    def _sparse(self, f):
        """The Poly ``f`` as an element of the sparse polynomial ring over QQ on its generators."""
        return PolyRing(f.gens, sp.QQ).from_dict(dict(f.terms()))

    def _reduce_sparse(self, f):
        reduced = self._reduced_terms(f.terms())
        return f if reduced is None else f.ring.from_dict(reduced)

    def _divide_polys(self, num, den):
        """Exact quotient num/den in the ring (Polys on the same generators), or None. The arithmetic
        is sparse (the dense recursive Polys are slow with a dozen generators); division is over QQ,
        as sympy.div does it, and exact division has one quotient."""
        num, den = self._reduce(num), self._reduce(den)
        if num.is_zero:
            return num
        n, d = self._sparse(num), self._sparse(den)
        for i in range(len(self._s)):
            if d.degree(i) > 0:
                conj = d.ring.from_dict({m: (-c if m[i] % 2 else c) for m, c in d.terms()})  # s_i -> -s_i
                n, d = self._reduce_sparse(n * conj), self._reduce_sparse(d * conj)
        quotient, rem = n.div(d)
        if rem:
            return None
        terms = dict(self._reduce_sparse(quotient).terms())
        return sp.Poly.from_dict(terms or {(0,) * len(num.gens): 0}, *num.gens, domain=sp.QQ)

    def fraction(self, expr, extra=()):
        """Numerator and denominator of ``expr`` as cancelled coprime Polys in normal form, on the
        generators :meth:`_gens` gives them and ``extra``."""
        f = self._in_field_directly(sp.sympify(expr))
        if f is None:
            expr = sp.sympify(self.to_poly(expr))
            f = in_field(expr)
        if f is None:
            num, den = sp.fraction(cancelled(expr))
            gens = self._gens(num, den, *extra)
            return self._reduce(self._as_poly(num, gens)), self._reduce(self._as_poly(den, gens)), gens
        # the field's numerator and denominator carried over to the ring's generators as they are:
        # the same Polys as converting them to expressions and back, without the expression trees
        numer, denom = f.numer, f.denom
        symbols = f.field.symbols
        used = {symbols[i] for p in (numer, denom) for m in p.keys() for i, e in enumerate(m) if e}
        gens = self._gens(*used, *extra)
        where = [gens.index(s) if s in used else None for s in symbols]

        def carried(p):
            terms = {}
            for monom, coeff in p.terms():
                key = [0] * len(gens)
                for i, e in enumerate(monom):
                    if e:
                        key[where[i]] = e
                terms[tuple(key)] = coeff
            return self._reduce(sp.Poly.from_dict(terms or {(0,) * len(gens): 0}, *gens, domain=ZZ))

        return carried(numer), carried(denom), gens

    # -- public -------------------------------------------------------------------------
    def normal(self, expr):
        """The normal form of a polynomial expression, in sin/cos."""
        num, den, _ = self.fraction(expr)
        return self.from_poly(num.as_expr() / den.as_expr())

    def divide(self, num, den):
        """The ring element ``num / den`` (both in generator form), or ``None`` when ``den``
        does not divide ``num``."""
        gens = self._gens(num, den)
        q = self._divide_polys(self._as_poly(num, gens), self._as_poly(den, gens))
        return None if q is None else q.as_expr()

    def cancel(self, expr, candidates=()):
        """``expr`` as num/den in normal form with common trig factors divided out of both:
        the trig factors of the denominator, and each of ``candidates`` (generator form)
        that divides both. Returns an expression in sin/cos."""
        num, den, gens = self.fraction(expr, candidates)
        if num.is_zero:
            return sp.Integer(0)
        trig = set(self._s) | set(self._c)
        _, factors = den.factor_list()
        trial = [f for f, _ in factors if set(f.free_symbols) & trig]
        trial += [self._as_poly(c, gens) for c in candidates]
        for factor in trial:
            num, den = self._divide_out([num, den], factor)
        return self.from_poly(cancelled(num.as_expr() / den.as_expr()))

    def _divide_out(self, polys, factor):
        """``polys`` divided by ``factor`` as often as it divides every one of them."""
        while True:
            quotients = [self._divide_polys(p, factor) for p in polys]
            if any(q is None for q in quotients) or all(q.is_zero for q in quotients):
                return polys
            polys = quotients

    def is_zero(self, expr):
        """Exact test that ``expr`` vanishes identically (given sin**2 + cos**2 = 1)."""
        num, _, _ = self.fraction(expr)
        return num.is_zero

    def common_divide(self, row, candidates):
        """Divide every entry of ``row`` (generator form) by each candidate while it divides
        them all: makes a constraint row free of hidden common factors."""
        gens = self._gens(*row, *candidates)
        polys = [self._reduce(self._as_poly(r, gens)) for r in row]
        for cand in candidates:
            polys = self._divide_out(polys, self._as_poly(cand, gens))
        return [p.as_expr() for p in polys]
