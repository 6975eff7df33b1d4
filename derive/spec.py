"""What a generated function is: named input ports of symbols, named output ports of expressions.

Every system (leg, point mass, biped) describes its generated functions with these; the code
generator, the wrappers and the manifest all follow from them."""
from __future__ import annotations

import hashlib
from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class Port:
    name: str
    symbols: tuple  # inputs: SymPy Symbols; outputs: SymPy expressions

    @property
    def size(self):
        return len(self.symbols)


@dataclass(frozen=True)
class Spec:
    name: str  # the C symbol
    inputs: tuple
    outputs: tuple
    equations: str
    doc: str

    @property
    def digest(self):
        """Hash of the derivation: the exact SymPy expressions and their argument order. Each
        distinct subexpression is hashed once (the derived trees share most of theirs)."""
        memo = {}
        parts = [(p.name, [_node_digest(s, memo) for s in p.symbols]) for p in self.inputs + self.outputs]
        return hashlib.sha256(repr(parts).encode()).hexdigest()[:16]


def _node_digest(expr, memo):
    """sha256 of an expression tree, built from its node types, atoms and children's digests."""
    stack = [expr]
    while stack:
        node = stack[-1]
        if node in memo:
            stack.pop()
            continue
        pending = [a for a in node.args if a not in memo]
        if pending:
            stack.extend(pending)
            continue
        stack.pop()
        head = type(node).__name__ + (sp.srepr(node) if not node.args else "")
        memo[node] = hashlib.sha256((head + "(" + ",".join(memo[a] for a in node.args) + ")").encode()).hexdigest()
    return memo[expr]


def equation(lhs, rhs):
    """``lhs = rhs`` as a result to show (``zmpkit derive``), unevaluated: an evaluated ``Eq`` asks
    SymPy's assumptions whether the two sides are equal, which took longer than deriving them."""
    return sp.Eq(lhs, rhs, evaluate=False)
