"""Exact checks that a compact form (``(replacements, outputs)`` as :func:`sympy.cse` returns
them, see compact.py) computes the expressions it was made from. Both are exact: equal means
equal as functions, never "equal at some points".

- :func:`equal_in_ring`: the form, its shared subexpressions substituted back, minus the
  expression is zero in the trig ring (derive/trig.py). Decides equality for every rewrite
  compact.py makes (angle sums, Horner, sign moves, cse). Anything that is not a polynomial in
  sin/cos (Min, Max, Piecewise, sqrt ...) is one opaque generator per distinct node, nodes
  matched by their head and their arguments' normal forms (compacted arguments differ in
  spelling, not in value); a condition is such a node too, so one written out and one named
  by a shared symbol are the same generator.
- :func:`equal_as_graphs`: for graphs whose trees are too big to expand (the bipeds' LDL^T
  solves), which compact.py rewrites by cse alone. Both sides are put in a canonical form of
  the graph, computed once per node: sums and products flattened, their arguments as multisets,
  integer powers merged, a numeric factor times one sum distributed, each sum used as a factor
  scaled to a leading coefficient 1 (the sign cse moves between a sum and its product), sin/cos
  of a negated argument by their parity. Every step is an identity, so equal canonical forms
  are equal functions; cse changes nothing else, so its form always passes.
"""
from __future__ import annotations

import sympy as sp

_PARITY = {sp.sin: -1, sp.cos: 1}  # f(-x) = parity * f(x)
_SETS = (sp.Min, sp.Max)  # heads whose arguments are a set


def equal_in_ring(form, outputs, ring):
    """Index of the first output of ``form`` that differs from ``outputs`` in ``ring`` (a
    :class:`~zmpkit.derive.trig.TrigRing` over their angles), or None when all are equal."""
    opaque = _Opaque(ring)
    for symbol, expr in form[0]:
        opaque.define(symbol, expr)
    for i, (a, b) in enumerate(zip(form[1], outputs)):
        if not ring.is_zero(opaque(a) - opaque(b)):
            return i
    return None


class _Opaque:
    """An expression with its shared subexpressions substituted back and every node that is not
    a polynomial in sin/cos and symbols replaced by a Dummy: the same one for nodes of the same
    head whose arguments have the same normal form in the ring."""

    def __init__(self, ring):
        self.ring = ring
        self._dummies = {}
        self._memo = {}

    def define(self, symbol, expr):
        self._memo[symbol] = self(expr)

    def __call__(self, e):
        out = self._memo.get(e)
        if out is None:
            out = self._memo[e] = self._node(e)
        return out

    def _node(self, e):
        if e.is_Atom:
            return e
        if e.is_Add or e.is_Mul or (e.is_Pow and e.exp.is_Integer) or e.func in _PARITY:
            return e.func(*[self(a) for a in e.args])
        keys = [self._key(a) for a in e.args]
        key = (e.func, frozenset(keys) if e.func in _SETS else tuple(keys))
        if key not in self._dummies:
            self._dummies[key] = sp.Dummy(f"opaque{len(self._dummies)}")
        return self._dummies[key]

    def _key(self, a):
        """An argument's normal form if it is an expression; a condition or a (value, condition)
        pair is opaque too, its generator keyed by its head and its arguments' keys. A condition
        gets the same generator whether it is written out or named by a shared symbol (cse names
        ``trigger <= x_start`` once for all the Piecewise that test it): the symbol stands for that
        generator (issue 35, defect 16)."""
        if isinstance(a, sp.Expr):
            return self.ring.normal(self(a))
        if a.is_Atom:
            return a
        return self(a)


def equal_as_graphs(form, outputs):
    """Index of the first output of ``form`` whose canonical graph (module docstring) differs from
    that of ``outputs``, or None when all are the same."""
    canon = _Canonical()
    for symbol, expr in form[0]:
        canon.define(symbol, expr)
    for i, (a, b) in enumerate(zip(form[1], outputs)):
        if canon.value(a) != canon.value(b):
            return i
    return None


class _Canonical:
    """Canonical values of the nodes of a graph, memoised per node. A value is a sum: a sorted
    tuple of (monomial, rational coefficient), a monomial a sorted tuple of (factor id,
    nonzero integer exponent); a factor is an atom, a non-polynomial node or a sum scaled to
    leading coefficient 1, interned as an int."""

    def __init__(self):
        self._ids = {}
        self._memo = {}
        self._sums = {}  # factor id -> the sum (leading coefficient 1) it stands for

    def define(self, symbol, expr):
        self._memo[symbol] = self.value(expr)

    def _id(self, key):
        return self._ids.setdefault(key, len(self._ids))

    def value(self, e):
        out = self._memo.get(e)
        if out is None:
            stack = [e]  # post-order without recursion: the graphs are deep
            while stack:
                node = stack[-1]
                pending = [a for a in node.args if a not in self._memo] if not node.is_Atom else []
                if pending:
                    stack.extend(pending)
                    continue
                stack.pop()
                if node not in self._memo:
                    self._memo[node] = self._node(node)
            out = self._memo[e]
        return out

    def _node(self, e):
        if e.is_Rational:
            return (((), e),) if e else ()
        if e.is_Atom:
            return _monomial({self._id(("atom", e)): 1})
        args = [self._memo[a] for a in e.args]
        if e.is_Add:
            return _add(args)
        if e.is_Mul:
            return self._mul(args)
        if e.is_Pow and e.exp.is_Integer and args[0]:
            return self._mul([args[0]] * abs(int(e.exp))) if e.exp > 0 else self._inverse(args[0], int(e.exp))
        if e.func in _PARITY:
            arg, sign = args[0], 1
            if arg and arg[0][1] < 0:
                arg, sign = _scale(arg, -1), _PARITY[e.func]
            return _scale(_monomial({self._id((e.func, arg)): 1}), sign)
        # any other node (Min, sqrt, a condition, Piecewise ...): a factor of its own
        return _monomial({self._id((e.func, frozenset(args) if e.func in _SETS else tuple(args))): 1})

    def _factor(self, value):
        """(coefficient, monomial) of a value as one factor of a product."""
        if len(value) == 1:
            return value[0][1], dict(value[0][0])
        lead = value[0][1]
        unit = _scale(value, 1 / lead)
        f = self._id(("sum", unit))
        self._sums[f] = unit
        return lead, {f: 1}

    def _mul(self, values):
        if any(not v for v in values):
            return ()
        coeff, mono = sp.Integer(1), {}
        for v in values:
            c, m = self._factor(v)
            coeff *= c
            for f, k in m.items():
                mono[f] = mono.get(f, 0) + k
        mono = {f: k for f, k in mono.items() if k}
        if len(mono) == 1:
            ((f, k),) = mono.items()
            if k == 1 and f in self._sums:
                return _scale(self._sums[f], coeff)  # c * (a + b) is the sum c*a + c*b
        return _scale(_monomial(mono), coeff)

    def _inverse(self, value, exponent):
        c, m = self._factor(value)
        return _scale(_monomial({f: k * exponent for f, k in m.items()}), c**exponent)


def _monomial(mono):
    return ((tuple(sorted(mono.items())), sp.Integer(1)),)


def _scale(value, c):
    return tuple((m, k * c) for m, k in value)


def _add(values):
    terms = {}
    for v in values:
        for m, c in v:
            terms[m] = terms.get(m, 0) + c
    return tuple(sorted((m, c) for m, c in terms.items() if c))
