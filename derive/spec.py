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
        """Hash of the derivation: the exact SymPy expressions and their argument order."""
        text = repr([(p.name, [sp.srepr(s) for s in p.symbols]) for p in self.inputs + self.outputs])
        return hashlib.sha256(text.encode()).hexdigest()[:16]
