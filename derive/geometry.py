"""The one declaration a planar leg geometry needs: coordinates, parameters, trunk kinematics.

Everything else (dynamics, ZMP, constraint, input map, reduced dynamics, feedback law) is
derived from this by :mod:`zmpkit.derive.leg`. Conventions: stance ankle at the origin,
x forward, y up, angles measured from the vertical, SI units.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp


@dataclass(frozen=True)
class Parameter:
    """A physical parameter with its unit, the paper's value, and where that value comes from."""

    symbol: sp.Symbol
    unit: str
    value: float
    note: str = ""

    @property
    def name(self):
        return self.symbol.name


@dataclass(frozen=True)
class Coordinate:
    """A joint coordinate; ``limits`` is the physical range (None: unbounded)."""

    symbol: sp.Symbol
    unit: str
    force: str = ""  # name of the generalised force conjugate to it (default tau1, tau2, ...)
    limits: tuple | None = None
    note: str = ""

    @property
    def name(self):
        return self.symbol.name


@dataclass(frozen=True)
class Body:
    """A body with mass: its centre ``position`` (x, y) in the coordinates and, for a rigid
    body, its ``angle`` and central ``inertia``. The paper's legs are massless, so its robots
    have one body, the trunk point mass; legs with mass are more bodies in this list."""

    name: str
    mass: sp.Expr
    position: tuple
    angle: sp.Expr = sp.Integer(0)
    inertia: sp.Expr = sp.Integer(0)


class GeometryError(ValueError):
    """A leg geometry was declared wrongly."""


@dataclass(frozen=True)
class LegGeometry:
    """A planar leg geometry. ``trunk`` is the forward kinematics p(q) = (x, y) of the trunk
    point mass in the stance-foot frame. ``bodies`` defaults to that point mass, of mass
    ``mass``; ``gravity`` is the parameter that is g."""

    name: str
    section: str
    coordinates: tuple
    parameters: tuple
    trunk: tuple
    mass: sp.Symbol
    gravity: sp.Symbol
    equations: dict = field(default_factory=dict)
    description: str = ""
    bodies: tuple | None = None

    def __post_init__(self):
        validate(self)
        if self.bodies is None:
            object.__setattr__(self, "bodies", (Body("trunk", self.mass, tuple(self.trunk)),))

    @property
    def q(self):
        return tuple(c.symbol for c in self.coordinates)

    @property
    def p(self):
        return tuple(p.symbol for p in self.parameters)


def validate(geometry):
    """Reject a declaration that cannot describe a leg, naming what is wrong."""
    name = geometry.name
    if not name.isidentifier():
        raise GeometryError(f"geometry name {name!r} must be a Python identifier (it names C symbols)")
    for group in ("coordinates", "parameters"):
        items = getattr(geometry, group)
        kind = Coordinate if group == "coordinates" else Parameter
        for item in items:
            if not isinstance(item, kind):
                raise GeometryError(f"{name}: {group} must be {kind.__name__} objects, got {item!r}")
            if not isinstance(item.symbol, sp.Symbol):
                raise GeometryError(f"{name}: {group} entry {item!r} must wrap a sympy Symbol")
    forces = [c.force for c in geometry.coordinates if c.force]
    names = [c.name for c in geometry.coordinates] + [p.name for p in geometry.parameters] + forces
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise GeometryError(f"{name}: duplicate symbol name(s) {dupes} among coordinates, forces and parameters")
    if len(geometry.coordinates) != 2:
        raise GeometryError(
            f"{name}: a planar leg with one free input u needs exactly 2 coordinates, got {len(geometry.coordinates)}"
        )
    if len(geometry.trunk) != 2:
        raise GeometryError(f"{name}: trunk kinematics must be (x, y), got {len(geometry.trunk)} entries")
    q = {c.symbol for c in geometry.coordinates}
    known = q | {p.symbol for p in geometry.parameters}
    for axis, expr in zip("xy", geometry.trunk):
        if not isinstance(expr, sp.Expr):
            raise GeometryError(f"{name}: trunk {axis} must be a sympy expression of the coordinates, got {expr!r}")
        unknown = expr.free_symbols - known
        if unknown:
            raise GeometryError(f"{name}: trunk {axis} uses undeclared symbol(s) {sorted(map(str, unknown))}")
    used = set().union(*(e.free_symbols for e in geometry.trunk))
    missing = [c.name for c in geometry.coordinates if c.symbol not in used]
    if missing:
        raise GeometryError(f"{name}: coordinate(s) {missing} do not appear in the trunk kinematics")
    jac = sp.Matrix(geometry.trunk).jacobian(sp.Matrix(list(c.symbol for c in geometry.coordinates)))
    if jac.det() == 0:
        raise GeometryError(f"{name}: the trunk kinematics have a singular Jacobian everywhere")
    for role in ("mass", "gravity"):
        if getattr(geometry, role) not in {p.symbol for p in geometry.parameters}:
            raise GeometryError(f"{name}: {role} {getattr(geometry, role)} is not one of the parameters")
