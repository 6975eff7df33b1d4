"""The one declaration a planar leg geometry needs: coordinates, parameters, trunk kinematics.

Everything else (dynamics, ZMP, constraint, input map, reduced dynamics, feedback law, walking
defaults) is derived from this by :mod:`zmpkit.derive.leg`. Conventions: stance ankle at the
origin, x forward, y up, angles measured from the vertical, SI units. A declaration is checked
when it is made, and every problem is a :class:`GeometryError` that names the field or symbol:

>>> import sympy as sp
>>> a, b = sp.symbols("a b", real=True)
>>> l, m, g = sp.symbols("l m g", positive=True)
>>> leg = LegGeometry(name="demo", coordinates=(Coordinate(a, "rad"), Coordinate(b, "rad")),
...                   parameters=(Parameter(m, "kg", 1.0), Parameter(l, "m", 0.1), Parameter(g, "m/s^2", 9.81)),
...                   trunk=(l * (sp.sin(a) + sp.sin(b)), l * (sp.cos(a) + sp.cos(b))), mass=m, gravity=g,
...                   gait=Gait(v_ref=0.1, y_ref=0.15, step_length=0.05))
>>> [c.force for c in leg.coordinates]          # default force names are resolved here
['tau1', 'tau2']
>>> LegGeometry(name="demo", coordinates=leg.coordinates, parameters=leg.parameters, mass=m, gravity=g,
...             gait=leg.gait)
Traceback (most recent call last):
...
zmpkit.derive.geometry.GeometryError: demo: missing required field 'trunk'
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import sympy as sp


class GeometryError(ValueError):
    """A geometry was declared wrongly (the message names the field or symbol)."""


@dataclass(frozen=True)
class Parameter:
    """A physical parameter with its unit, the paper's value, and where that value comes from.
    ``bound`` is what the runtime accepts: "positive" (> 0; the default for a unit of mass,
    length or acceleration), "nonnegative" (>= 0: a mass that may vanish, as the legs' do in the
    paper's model) or "" (any real)."""

    symbol: sp.Symbol
    unit: str
    value: float
    note: str = ""
    bound: str | None = None

    def __post_init__(self):
        if self.bound is None:
            object.__setattr__(self, "bound", "positive" if self.unit in ("kg", "m", "m/s^2", "kg m^2") else "")
        if self.bound not in ("positive", "nonnegative", ""):
            raise GeometryError(f"parameter {self.symbol}: bound must be 'positive', 'nonnegative' or '', "
                                f"got {self.bound!r}")

    @property
    def name(self):
        return self.symbol.name


ANGLE_UNITS = ("rad",)
COORDINATE_UNITS = ("rad", "m")  # an angle in radians, or a length in metres (SI, as everywhere)


@dataclass(frozen=True)
class Coordinate:
    """A joint coordinate. ``unit`` "rad" makes it an angle (its sin and cos are simplified
    exactly); ``limits`` is the physical range (None: unbounded); ``sample`` the working range
    that tests sample and inverse kinematics starts in (default: ``limits``)."""

    symbol: sp.Symbol
    unit: str
    force: str = ""  # the generalised force conjugate to it (resolved to tau1, tau2, ... if empty)
    limits: tuple | None = None
    note: str = ""
    sample: tuple | None = None

    @property
    def name(self):
        return self.symbol.name

    @property
    def is_angle(self):
        return self.unit in ANGLE_UNITS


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

    def upright(self, coordinates):
        """Its angle is fixed, depending on none of the ``coordinates`` (a point mass's, or a trunk
        held level, as the paper's robots have it): it turns with no link, its inertia enters no
        dynamics (omega = 0)."""
        return not sp.sympify(self.angle).free_symbols & set(coordinates)


def box_inertia(mass, width, height):
    """The central inertia of a uniform box of ``mass`` about the axis across its ``width`` x
    ``height`` face, m (a^2 + b^2) / 12: a declared trunk's rotational inertia (issue 31; the
    paper's trunks are point masses)."""
    return mass * (width ** 2 + height ** 2) / 12


JOINT_LOSSES = ("damping", "frictionloss")  # MJCF's names: viscous (N m s/rad, N s/m) and Coulomb (N m, N)


def validate_losses(name, declaration):
    """The declared joint losses (``damping``, ``frictionloss``: {joint of the derived MuJoCo chain:
    a number >= 0}) are mappings of joint names to finite numbers >= 0; that each names a joint of
    the chain is checked where the chain is derived (derive/chain.py)."""
    for key in JOINT_LOSSES:
        losses = getattr(declaration, key)
        if not isinstance(losses, dict):
            raise GeometryError(f"{name}: {key} must be a mapping {{joint: value}} over the MuJoCo chain's joints, "
                                f"got {losses!r}")
        for joint, value in losses.items():
            if (not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value)
                    or value < 0):
                raise GeometryError(f"{name}: {key} of joint {joint!r} must be a finite number >= 0, got {value!r}")


GAIT_FIELDS = ("v_ref", "y_ref", "step_length", "heel", "toe", "k_px", "k_vx", "k_py", "k_vy", "y_min",
               "singular_min", "q_guess")


@dataclass(frozen=True)
class Gait:
    """What walking needs: the reference speed and height, the step, the sole [heel, toe] (from
    the ankle), gains, the fall height, and a starting guess for inverse kinematics. Any field
    left None is derived by :meth:`zmpkit.derive.leg.Leg.gait` (gains from the derived closed
    loop, see there)."""

    v_ref: float
    y_ref: float
    step_length: float
    heel: float = -0.03
    toe: float = 0.05
    k_px: float | None = None
    k_vx: float | None = None
    k_py: float | None = None
    k_vy: float | None = None
    y_min: float | None = None
    singular_min: float = 0.1
    q_guess: tuple | None = None


class Declaration:
    """What every declaration offers: the coordinates' and parameters' symbols, in order."""

    @property
    def q(self):
        return tuple(c.symbol for c in self.coordinates)

    @property
    def p(self):
        return tuple(p.symbol for p in self.parameters)


REQUIRED = ("name", "coordinates", "parameters", "trunk", "mass", "gravity")


@dataclass(frozen=True)
class LegGeometry(Declaration):
    """A planar leg geometry. ``trunk`` is the forward kinematics p(q) = (x, y) of the trunk
    point in the stance-ankle frame; ``joints`` the points drawn between the ankle and the trunk
    (e.g. the knee), for pictures only. ``bodies`` defaults to the trunk point mass of mass
    ``mass``; ``gravity`` is the parameter that is g. ``ankle_height`` is the ankle's height above
    the ground (the sole), a number or a parameter: the ZMP lies on the ground plane, y = -h.
    ``section`` and ``equations`` (result -> the paper's equation numbers) are optional labels;
    without a ``gait`` the leg derives but every walking option must be given when it walks.
    ``damping`` and ``frictionloss`` are the joint losses the MuJoCo export writes ({joint of the
    derived chain, e.g. "hinge1": value}, MJCF's names and units; :func:`validate_losses`)."""

    name: str | None = None
    coordinates: tuple | None = None
    parameters: tuple | None = None
    trunk: tuple | None = None
    mass: sp.Symbol | None = None
    gravity: sp.Symbol | None = None
    gait: Gait | None = None
    section: str = ""
    equations: dict = field(default_factory=dict)
    description: str = ""
    bodies: tuple | None = None
    joints: tuple = ()
    ankle_height: sp.Expr | float = 0
    damping: dict = field(default_factory=dict)
    frictionloss: dict = field(default_factory=dict)

    def __post_init__(self):
        for key in REQUIRED:
            if getattr(self, key) is None:
                raise GeometryError(f"{self.name or 'geometry'}: missing required field {key!r}")
        coords = tuple(self.coordinates)
        resolved = tuple(c if c.force else dataclasses.replace(c, force=f"tau{i + 1}")
                         for i, c in enumerate(coords) if isinstance(c, Coordinate))
        if len(resolved) == len(coords):
            object.__setattr__(self, "coordinates", resolved)
        object.__setattr__(self, "ankle_height", sp.sympify(self.ankle_height))
        validate(self)
        if self.bodies is None:
            object.__setattr__(self, "bodies", (Body("trunk", self.mass, tuple(self.trunk)),))

    def derive(self):
        """The derived system (:class:`zmpkit.derive.leg.Leg`)."""
        from .leg import Leg
        return Leg(self)

    def missing_parts(self, gait_options=()):
        """:func:`missing_parts` of a leg: its Gait, its joints (ankle to trunk), its samples."""
        return (missing_gait(self.gait) + missing_joints("joints", "ankle to trunk", self.coordinates, self.joints)
                + missing_samples(self.coordinates))

    def limbs(self):
        """The points of the skeleton, (x, y) each, one list per limb: the leg, from the ankle
        through the declared joints to the trunk (drawn, and the MuJoCo chain's segments)."""
        return ([(sp.Integer(0), sp.Integer(0)), *map(tuple, self.joints), tuple(self.trunk)],)


def missing_parts(declaration, gait_options=()):
    """(part, what its absence costs) for each optional part of ``declaration`` left out, for
    ``zmpkit regenerate`` to say: a declaration that derives may still not walk, draw or export.
    ``gait_options``: the options of its rollout whose default only its gait gives
    (layouts.gait_options). Each kind of declaration says what its optional parts are."""
    return tuple(declaration.missing_parts(gait_options))


def missing_gait(gait):
    """A Gait left out (a leg's, a biped's): no default for any walking option."""
    if gait is not None:
        return []
    return [("Gait", "no walk at the defaults: zmpkit simulate needs every walking option given (it names them)")]


def missing_joints(part, limb, coordinates, joints):
    """The joints of one limb left out while its coordinates hold more than one angle: the limb is one
    segment, which can neither be drawn bending nor exported (a MuJoCo segment turns with one angle)."""
    angles = sum(c.unit == "rad" for c in coordinates)
    if joints or angles < 2:  # one segment holds one angle
        return []
    return [(part, f"one segment from {limb} for {angles} angles: the animation is one stick, and there is no "
                   "MuJoCo export")]


def missing_samples(coordinates):
    """Coordinates declared with neither a sample range nor limits."""
    unsampled = [c.name for c in coordinates if c.sample is None and c.limits is None]
    if not unsampled:
        return []
    return [(f"sample or limits of {', '.join(unsampled)}", "the tests sample [-1, 1], through any singular pose "
             "there (a straight knee)")]


def validate_symbols(name, coordinates, parameters, forces):
    """Coordinates and parameters are the declared kinds wrapping Symbols, and no two of
    them, nor a generalised force, share a name."""
    if not isinstance(name, str) or not name.isidentifier():
        raise GeometryError(f"geometry name {name!r} must be a Python identifier (it names C symbols)")
    for group, items, kind in (("coordinates", coordinates, Coordinate), ("parameters", parameters, Parameter)):
        for item in items:
            if not isinstance(item, kind):
                raise GeometryError(f"{name}: {group} must be {kind.__name__} objects, got {item!r}")
            if not isinstance(item.symbol, sp.Symbol):
                raise GeometryError(f"{name}: {group} entry {item!r} must wrap a sympy Symbol")
    names = [c.name for c in coordinates] + [p.name for p in parameters] + list(forces)
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise GeometryError(f"{name}: duplicate symbol name(s) {dupes} among coordinates, forces and parameters")


def _check_expressions(name, what, exprs, known):
    for i, expr in enumerate(exprs):
        if not isinstance(expr, sp.Expr):
            raise GeometryError(f"{name}: {what[i] if isinstance(what, tuple) else what} must be a sympy "
                                f"expression of the coordinates, got {expr!r}")
        unknown = expr.free_symbols - known
        if unknown:
            label = what[i] if isinstance(what, tuple) else what
            raise GeometryError(f"{name}: {label} uses undeclared symbol(s) {sorted(map(str, unknown))}")


def check_units(name, coordinates, exprs):
    """Each coordinate an angle in rad or a length in m, and no sin, cos or tan of a length in
    ``exprs`` (an angle is what the trig ring simplifies: a leg's and a biped's alike).

    >>> a, r = sp.symbols("a r", real=True)
    >>> check_units("hopper", [Coordinate(a, "rad"), Coordinate(r, "m")], [r * sp.sin(a)])
    >>> check_units("hopper", [Coordinate(a, "rad"), Coordinate(r, "m")], [sp.sin(r)])
    Traceback (most recent call last):
    ...
    zmpkit.derive.geometry.GeometryError: hopper: sin(r) takes the sin/cos of coordinate(s) ['r'], ...
    """
    for c in coordinates:
        if c.unit not in COORDINATE_UNITS:
            raise GeometryError(f"{name}: coordinate {c.name} has unit {c.unit!r}; a coordinate is an angle in 'rad' "
                                "or a length in 'm'")
    lengths = {c.symbol for c in coordinates if not c.is_angle}
    for expr in exprs:
        for f in sp.sympify(expr).atoms(sp.sin, sp.cos, sp.tan):
            wrong = sorted(str(s) for s in f.args[0].free_symbols & lengths)
            if wrong:
                raise GeometryError(f"{name}: {f} takes the sin/cos of coordinate(s) {wrong}, declared as lengths; "
                                    "declare an angle with unit 'rad'")


def validate(geometry):
    """Reject a declaration that cannot describe a leg, naming what is wrong."""
    name = geometry.name
    # forces read only from Coordinates: anything else is named by validate_symbols
    validate_symbols(name, geometry.coordinates, geometry.parameters,
                     [c.force for c in geometry.coordinates if isinstance(c, Coordinate)])
    if len(geometry.coordinates) != 2:
        raise GeometryError(
            f"{name}: a planar leg with one free input u needs exactly 2 coordinates, got {len(geometry.coordinates)}"
        )
    if len(geometry.trunk) != 2:
        raise GeometryError(f"{name}: trunk kinematics must be (x, y), got {len(geometry.trunk)} entries")
    q = {c.symbol for c in geometry.coordinates}
    known = q | {p.symbol for p in geometry.parameters}
    _check_expressions(name, ("trunk x", "trunk y"), tuple(geometry.trunk), known)
    for j, point in enumerate(geometry.joints):
        if len(point) != 2:
            raise GeometryError(f"{name}: joint {j} must be a point (x, y), got {point!r}")
        _check_expressions(name, f"joint {j}", tuple(point), known)
    _check_expressions(name, "ankle_height", (geometry.ankle_height,), {p.symbol for p in geometry.parameters})
    validate_losses(name, geometry)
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
    joints = [e for point in geometry.joints for e in point]
    check_units(name, geometry.coordinates, [*geometry.trunk, *joints])
    for c in geometry.coordinates:
        for key in ("limits", "sample"):
            span = getattr(c, key)
            if span is not None and not (len(span) == 2 and float(span[0]) < float(span[1])):
                raise GeometryError(f"{name}: coordinate {c.name} {key} must be (low, high) with low < high, got {span!r}")
    if geometry.gait is None:
        return
    if not isinstance(geometry.gait, Gait):
        raise GeometryError(f"{name}: gait must be a Gait, got {geometry.gait!r}")
    if geometry.gait.q_guess is not None and len(geometry.gait.q_guess) != len(geometry.coordinates):
        raise GeometryError(f"{name}: gait q_guess needs {len(geometry.coordinates)} values, "
                            f"got {geometry.gait.q_guess!r}")
