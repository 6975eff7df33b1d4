"""Translate SymPy expressions into CasADi SX, node by node.

Every node kind the models use has a rule; any other fails with an error naming it. A
memo keyed on the SymPy node makes each shared subexpression one SX node, so CasADi's
code generator computes it once.
"""
from __future__ import annotations

import casadi as ca
import sympy as sp
from sympy.functions.elementary.piecewise import ExprCondPair

_UNARY = {
    sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan,
    sp.asin: ca.asin, sp.acos: ca.acos, sp.atan: ca.atan,
    sp.sinh: ca.sinh, sp.cosh: ca.cosh, sp.tanh: ca.tanh,
    sp.exp: ca.exp, sp.log: ca.log, sp.Abs: ca.fabs, sp.sign: ca.sign,
}


class UnsupportedNode(TypeError):
    """A SymPy node with no CasADi translation."""


class Translator:
    def __init__(self, symbols):
        """``symbols``: mapping from SymPy Symbol to the CasADi SX that stands for it."""
        self._memo = dict(symbols)

    def define(self, symbol, sx):
        """Let ``symbol`` stand for ``sx`` from now on (a shared subexpression)."""
        self._memo[symbol] = sx

    def __call__(self, expr):
        expr = sp.sympify(expr)
        stack = [expr]
        while stack:  # iterative post-order: deep expressions do not hit the recursion limit
            node = stack[-1]
            if node in self._memo:
                stack.pop()
                continue
            pending = [a for a in node.args if a not in self._memo]
            if pending and not node.is_Atom:
                stack.extend(pending)
                continue
            stack.pop()
            self._memo[node] = self._node(node)
        return self._memo[expr]

    def _node(self, node):
        args = [self._memo[a] for a in node.args] if not node.is_Atom else []
        if node.is_Integer or node.is_Rational or node.is_Float:
            return ca.SX(float(node))
        if node.is_Symbol:
            raise UnsupportedNode(f"free symbol {node} has no CasADi input")
        if isinstance(node, sp.NumberSymbol):  # pi, E, ...
            return ca.SX(float(node))
        if isinstance(node, sp.Add):
            out = args[0]
            for a in args[1:]:
                out = out + a
            return out
        if isinstance(node, sp.Mul):
            out = args[0]
            for a in args[1:]:
                out = out * a
            return out
        if isinstance(node, sp.Pow):
            base, exponent = node.args
            if exponent == sp.Rational(1, 2):
                return ca.sqrt(args[0])
            if exponent == -1:
                return 1 / args[0]
            if exponent.is_Integer and exponent > 0:
                return ca.constpow(args[0], int(exponent))
            if exponent.is_Integer:
                return 1 / ca.constpow(args[0], int(-exponent))
            return ca.power(args[0], args[1])
        if node.func in _UNARY:
            return _UNARY[node.func](args[0])
        if isinstance(node, sp.Min):
            return _fold(ca.fmin, args)
        if isinstance(node, sp.Max):
            return _fold(ca.fmax, args)
        if node == sp.true:
            return ca.SX(1)
        if isinstance(node, ExprCondPair):
            return tuple(args)
        if isinstance(node, sp.Piecewise):
            out = None
            for pair, (v_sx, c_sx) in zip(reversed(node.args), reversed(args)):
                if out is None and pair.cond != sp.true:
                    raise UnsupportedNode(f"Piecewise without an otherwise branch: {node}")
                out = v_sx if pair.cond == sp.true else ca.if_else(c_sx, v_sx, out)
            return out
        if isinstance(node, sp.core.relational.Relational):
            ops = {"<": ca.lt, "<=": ca.le, ">": ca.gt, ">=": ca.ge}
            if node.rel_op in ops:
                return ops[node.rel_op](args[0], args[1])
        raise UnsupportedNode(f"no CasADi translation for SymPy node {type(node).__name__}: {node}")


def _fold(fn, args):
    out = args[0]
    for a in args[1:]:
        out = fn(out, a)
    return out

