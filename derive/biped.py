"""The whole biped in single support, legs with mass (issue 9), derived from a :class:`BipedGeometry`.

The stance foot is flat on the ground at the origin and massless; every other part is a body of
the declaration. The route is the paper's Section 4.1 without its massless-leg assumption:

- Lagrange's equations over all bodies give tau = M(q) ddq + b(q, dq) (eqs 19-20, 31-32 for n
  coordinates); the forward dynamics solve M by a symbolic LDL^T factorisation (M is symmetric
  positive definite for positive masses), kept as shared subexpressions, never expanded.
- Eq 21 over every body, rotational inertia included, is the ZMP of the motion; it is affine in
  the accelerations, so with the forward dynamics it gives the ZMP of the torques (eq 22) and the
  affine constraint a(q, dq, delta) . tau = c(q, dq, delta) that puts the ZMP at delta (eq 23 with
  massive legs; c vanishes with the leg masses).
- The mass-aware law (eqs 29-30 for the whole robot): the trunk (x, y) and the swing coordinates
  are the outputs; their accelerations are chosen, the ZMP equation (linear in the accelerations)
  gives the delta a desired xdd needs and the xdd a saturated delta allows, and tau = M ddq + b.

Angles of the bodies are the declaration's absolute angles from the upward vertical, positive
forward (clockwise for x forward, y up): the sign of the inertia term of eq 21 follows from that.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property

import sympy as sp

from .differentiate import derivative
from .geometry import (Body, Coordinate, Declaration, Gait, GeometryError, LegGeometry, Parameter, check_units,
                       missing_gait, missing_joints, missing_samples, validate_losses)
from .leg import HEEL, K_PX, K_PY, K_VX, K_VY, TOE, V_REF, X_REF, Y_REF, DerivationError, Leg, _middle
from .leg import dot, time_derivative
from .spec import Port, Spec, equation
from .trig import TrigRing

MARGIN = sp.Symbol("margin", real=True)
K_PS, K_VS = sp.symbols("k_ps k_vs", positive=True)
XDD, YDD = sp.symbols("xdd ydd", real=True)
MASSLESS_MASS = sp.Symbol("m", positive=True)  # the lumped mass of the massless model (all of the robot)
SWING_OMEGA = 20.0  # rad/s: the swing servo's closed loop by default (critically damped), as fast as the vertical


@dataclass(frozen=True)
class BipedGeometry(Declaration):
    """A planar biped in single support. ``stance`` coordinates place the trunk (the hip,
    ``trunk`` = (x, y) of them alone), ``swing`` coordinates place the swing leg; ``swing_foot``
    is (x, y) of the swing foot. ``bodies`` lists every body with mass (the trunk among them);
    ``leg_masses`` are the parameters that vanish for the paper's massless legs. ``gait`` is the
    paper's gait of the massless model (a :class:`Gait`, its ``q_guess`` over the stance chain)."""

    name: str
    section: str
    stance: tuple
    swing: tuple
    parameters: tuple
    trunk: tuple
    swing_foot: tuple
    bodies: tuple
    leg_masses: tuple
    gravity: sp.Symbol
    equations: dict = field(default_factory=dict)
    description: str = ""
    gait: Gait | None = None
    # the skeleton's points between the stance ankle and the trunk, and between the trunk and the swing
    # foot (e.g. the knees): the MuJoCo export derives its joint chain from them (derive/chain.py)
    joints: tuple = ()
    swing_joints: tuple = ()
    # the joint losses the MuJoCo export writes, {joint of the derived chain: value} (geometry.validate_losses)
    damping: dict = field(default_factory=dict)
    frictionloss: dict = field(default_factory=dict)

    def __post_init__(self):
        # default force names tau1, tau2, ... resolved here, as a LegGeometry does
        for group, offset in (("stance", 0), ("swing", len(self.stance))):
            coords = tuple(getattr(self, group))
            if all(isinstance(c, Coordinate) for c in coords):
                object.__setattr__(self, group, tuple(c if c.force else dataclasses.replace(c, force=f"tau{offset + i + 1}")
                                                      for i, c in enumerate(coords)))
        validate(self)

    def derive(self):
        """The derived system (:class:`Biped`)."""
        return Biped(self)

    @property
    def coordinates(self):
        return tuple(self.stance) + tuple(self.swing)

    def missing_parts(self, gait_options=()):
        """:func:`zmpkit.derive.geometry.missing_parts` of a biped: its Gait, the joints of each leg
        (stance ankle to trunk, trunk to swing foot), its samples."""
        return (missing_gait(self.gait)
                + missing_joints("joints", "the stance ankle to the trunk", self.stance, self.joints)
                + missing_joints("swing_joints", "the trunk to the swing foot", self.swing, self.swing_joints)
                + missing_samples(self.coordinates))

    def limbs(self):
        """The points of the skeleton, (x, y) each, one list per limb: the stance leg (ankle,
        declared joints, trunk) and the swing leg (trunk, declared swing joints, swing foot)."""
        return ([(sp.Integer(0), sp.Integer(0)), *map(tuple, self.joints), tuple(self.trunk)],
                [tuple(self.trunk), *map(tuple, self.swing_joints), tuple(self.swing_foot)])


def validate(geometry):
    """Reject a biped declaration that cannot be derived, naming what is wrong."""
    name = geometry.name
    if not name.isidentifier():
        raise GeometryError(f"biped name {name!r} must be a Python identifier (it names C symbols)")
    for group, kind in (("stance", Coordinate), ("swing", Coordinate), ("parameters", Parameter), ("bodies", Body)):
        for item in getattr(geometry, group):
            if not isinstance(item, kind):
                raise GeometryError(f"{name}: {group} must be {kind.__name__} objects, got {item!r}")
    if len(geometry.stance) != 2:
        raise GeometryError(f"{name}: the stance chain places the trunk (x, y): it needs 2 coordinates, "
                            f"got {len(geometry.stance)}")
    if not geometry.swing:
        raise GeometryError(f"{name}: a biped needs at least one swing coordinate")
    forces = [c.force for c in geometry.coordinates if c.force]
    names = ([c.name for c in geometry.coordinates] + [p.name for p in geometry.parameters] + forces
             + [MASSLESS_MASS.name])
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise GeometryError(f"{name}: duplicate symbol name(s) {dupes} among coordinates, forces and "
                            f"parameters ({MASSLESS_MASS.name!r} is reserved for the massless model)")
    params = set(geometry.p)
    known = set(geometry.q) | params
    stance = {c.symbol for c in geometry.stance}
    if len(geometry.trunk) != 2 or len(geometry.swing_foot) != 2:
        raise GeometryError(f"{name}: trunk and swing_foot must be (x, y)")
    exprs = {"trunk x": geometry.trunk[0], "trunk y": geometry.trunk[1],
             "swing_foot x": geometry.swing_foot[0], "swing_foot y": geometry.swing_foot[1]}
    for body in geometry.bodies:
        exprs.update({f"body {body.name} x": body.position[0], f"body {body.name} y": body.position[1],
                      f"body {body.name} angle": body.angle, f"body {body.name} mass": body.mass,
                      f"body {body.name} inertia": body.inertia})
    for what, expr in exprs.items():
        unknown = sp.sympify(expr).free_symbols - known
        if unknown:
            raise GeometryError(f"{name}: {what} uses undeclared symbol(s) {sorted(map(str, unknown))}")
    check_units(name, geometry.coordinates,
                [*exprs.values(), *(e for point in (*geometry.joints, *geometry.swing_joints) for e in point)])
    if set().union(*(e.free_symbols for e in geometry.trunk)) - params - stance:
        raise GeometryError(f"{name}: the trunk must depend on the stance coordinates only")
    if sp.Matrix(geometry.trunk).jacobian([c.symbol for c in geometry.stance]).det() == 0:
        raise GeometryError(f"{name}: the trunk kinematics have a singular Jacobian everywhere")
    if geometry.gait is not None and not isinstance(geometry.gait, Gait):
        raise GeometryError(f"{name}: gait must be a Gait, got {geometry.gait!r}")
    validate_losses(name, geometry)
    if len(geometry.swing) != 2:
        raise GeometryError(f"{name}: the swing chain places the swing foot (x, y): it needs 2 coordinates, "
                            f"got {len(geometry.swing)}")
    for role, symbols in (("gravity", (geometry.gravity,)), ("leg_masses", geometry.leg_masses)):
        for s in symbols:
            if s not in params:
                raise GeometryError(f"{name}: {role} {s} is not one of the parameters")


def _ldl(M):
    """Symbolic LDL^T of a symmetric positive definite matrix: (L, D) with unit lower L."""
    n = M.shape[0]
    L = [[sp.Integer(0)] * n for _ in range(n)]
    D = [sp.Integer(0)] * n
    for j in range(n):
        D[j] = M[j, j] - sp.Add(*(L[j][k] ** 2 * D[k] for k in range(j)))
        for i in range(j + 1, n):
            L[i][j] = (M[i, j] - sp.Add(*(L[i][k] * L[j][k] * D[k] for k in range(j)))) / D[j]
    return L, D


def _ldl_solve(factors, rhs):
    """x with M x = rhs from the factors of :func:`_ldl`: no inverse, no expansion."""
    L, D = factors
    n = len(D)
    z = []
    for i in range(n):
        z.append(rhs[i] - sp.Add(*(L[i][k] * z[k] for k in range(i))))
    x = [sp.Integer(0)] * n
    for i in reversed(range(n)):
        x[i] = z[i] / D[i] - sp.Add(*(L[k][i] * x[k] for k in range(i + 1, n)))
    return sp.Matrix(x)


@dataclass(frozen=True)
class BipedLaw:
    """The mass-aware ZMP-manipulation law as expressions of the state, the references, the
    gains, the sole, the swing references and the parameters. ``delta`` is the commanded ZMP
    (saturated to [heel + margin, toe - margin]), ``delta_free`` the one the desired xdd needs,
    ``ddq`` the commanded accelerations and ``tau = M ddq + b``."""

    tau: sp.Matrix
    delta: sp.Expr
    delta_free: sp.Expr
    ddq: sp.Matrix
    trunk_acceleration: tuple  # (xdd, ydd) commanded
    references: tuple  # (x_ref, v_ref, y_ref)
    gains: tuple  # (k_px, k_vx, k_py, k_vy)
    sole: tuple  # (heel, toe, margin)
    swing_references: tuple  # (q_s_ref..., dq_s_ref..., ddq_s_ref...)
    swing_gains: tuple  # (k_ps, k_vs)
    vertical_scale: sp.Expr  # c in c ydd = -k_py (y - y_ref) - k_vy yd


class Biped:
    """The derived dynamics of one biped declaration. Attribute names follow the paper. A system
    like :class:`zmpkit.derive.leg.Leg`: ``geometry``, ``rollout``, ``gait()``, ``functions()``,
    ``results()``."""

    rollout = "biped"  # derive/codegen/layouts.py: plant and controller apart, the legs swap at landing

    def __init__(self, geometry: BipedGeometry):
        self.geometry = geometry
        self.name = geometry.name
        self.coordinates = geometry.q
        self.n = len(self.coordinates)
        self.k = len(geometry.stance)
        self.velocities = tuple(sp.Symbol(f"d{q.name}", real=True) for q in self.coordinates)
        self.accelerations = tuple(sp.Symbol(f"dd{q.name}", real=True) for q in self.coordinates)
        self.torques = tuple(sp.Symbol(c.force, real=True) for c in geometry.coordinates)  # named by __post_init__
        self.parameters = geometry.p
        self.delta = sp.Symbol("delta", real=True)
        self.g = geometry.gravity
        self.trunk = sp.Matrix(geometry.trunk)
        self.swing_foot = sp.Matrix(geometry.swing_foot)
        self.bodies = geometry.bodies
        self.ring = TrigRing([c.symbol for c in geometry.coordinates if c.is_angle])  # unit rad, as a leg's
        self.stance_coordinates = self.coordinates[:self.k]
        self.swing_coordinates = self.coordinates[self.k:]

    # -- kinematics ---------------------------------------------------------------------
    def _time_derivative(self, expr):
        return time_derivative(expr, self.coordinates, self.velocities, self.accelerations)

    @cached_property
    def trunk_jacobian(self):
        """d(x, y)/d(stance coordinates), 2 x 2."""
        return self.trunk.jacobian(self.stance_coordinates)

    @cached_property
    def trunk_velocity(self):
        return self.trunk_jacobian * sp.Matrix(self.velocities[:self.k])

    @cached_property
    def swing_foot_jacobian(self):
        """d(swing foot)/dq, 2 x n."""
        return self.swing_foot.jacobian(self.coordinates)

    @cached_property
    def _body_accelerations(self):
        """Per body (xdd, ydd, phidd), affine in ddq (left factored: compact, and only ever
        differentiated or evaluated)."""
        out = []
        for body in self.bodies:
            parts = (*body.position, body.angle)
            out.append(tuple(self._time_derivative(self._time_derivative(e)) for e in parts))
        return out

    # -- eqs 19-20, 31-32 for the whole robot --------------------------------------------
    @cached_property
    def potential(self):
        """V = sum m g y over every body."""
        return sp.Add(*(b.mass * self.g * b.position[1] for b in self.bodies))

    @cached_property
    def mass_matrix(self):
        """M(q) of the kinetic energy T = dq' M dq / 2 = sum (m |v|^2 + I omega^2) / 2 over every body."""
        terms = [[[] for _ in range(self.n)] for _ in range(self.n)]
        for body in self.bodies:
            J = sp.Matrix(body.position).jacobian(self.coordinates)
            j_phi = sp.Matrix([body.angle]).jacobian(self.coordinates)
            for i in range(self.n):
                for j in range(self.n):
                    terms[i][j].append(body.mass * dot(J[:, i], J[:, j]) + body.inertia * j_phi[i] * j_phi[j])
        return sp.Matrix([[self.ring.normal(sp.Add(*t)) for t in row] for row in terms])

    @cached_property
    def bias(self):
        """Coriolis, centrifugal and gravity terms of Lagrange's equations for L = T - V:
        b_i = sum_jk (dM_ij/dq_k - dM_jk/dq_i / 2) dq_j dq_k + dV/dq_i, so tau = M ddq + b: the rows
        of Lagrange's equations at ddq = 0, computed in the trig ring's polynomials (where they are)."""
        M, q, dq = self.mass_matrix, self.coordinates, self.velocities
        kinetic = sp.Add(*(dq[i] * M[i, j] * dq[j] for i in range(self.n) for j in range(self.n))) / 2
        rows = self.ring.lagrange(kinetic - self.potential, q, dq, self.accelerations)
        if rows is not None:
            return sp.Matrix(rows).xreplace({a: 0 for a in self.accelerations})
        dM = [M.diff(qk) for qk in q]
        rows = []
        for i in range(self.n):
            quadratic = sp.Add(*(dq[j] * dq[k] * (dM[k][i, j] - dM[i][j, k] / 2)
                                 for j in range(self.n) for k in range(self.n)))
            rows.append(self.ring.normal(quadratic + derivative(self.potential, q[i])))
        return sp.Matrix(rows)

    @cached_property
    def inverse_dynamics(self):
        """tau(q, dq, ddq) = M ddq + b, Lagrange's equations d/dt dL/d(dq) - dL/dq = tau over
        every body; tau is the generalised force conjugate to each coordinate."""
        return self.mass_matrix * sp.Matrix(self.accelerations) + self.bias

    @cached_property
    def _factors(self):
        return _ldl(self.mass_matrix)

    def solve_mass_matrix(self, rhs):
        """M^-1 rhs by the symbolic LDL^T of M (shared subexpressions, no inverse formed)."""
        return _ldl_solve(self._factors, list(rhs))

    @cached_property
    def forward_dynamics(self):
        """ddq(q, dq, tau) = M^-1 (tau - b)."""
        return self.solve_mass_matrix(sp.Matrix(self.torques) - self.bias)

    # -- eq 21 over every body, eq 22 --------------------------------------------------
    @cached_property
    def _zmp_terms(self):
        """(numerator, denominator) of eq 21 over every body, each affine in ddq:
        delta = (sum m (x (ydd + g) - y xdd) - sum I phidd) / sum m (ydd + g).
        The denominator is the vertical ground reaction."""
        num = sp.Integer(0)
        den = sp.Integer(0)
        for body, (xdd, ydd, phidd) in zip(self.bodies, self._body_accelerations):
            x, y = body.position
            num += body.mass * (x * (ydd + self.g) - y * xdd) - body.inertia * phidd
            den += body.mass * (ydd + self.g)
        return num, den

    @cached_property
    def _zmp_affine(self):
        """((coefficients of ddq, free term) of the numerator of eq 21, the same of its denominator)."""
        zero = {a: 0 for a in self.accelerations}
        return tuple(([derivative(e, a) for a in self.accelerations], e.xreplace(zero)) for e in self._zmp_terms)

    @cached_property
    def zmp_motion(self):
        """The ZMP of the motion (eq 21 over every body) as a function of (q, dq, ddq)."""
        num, den = self._zmp_terms
        return num / den

    @cached_property
    def reaction_motion(self):
        """The ground reaction (f_x, f_y) = sum m (xdd, ydd + g) as a function of (q, dq, ddq)."""
        fx = sp.Add(*(b.mass * acc[0] for b, acc in zip(self.bodies, self._body_accelerations)))
        return sp.Matrix([fx, self._zmp_terms[1]])

    @cached_property
    def ankle_rotation(self):
        """r = dq/dphi of a rigid rotation of the whole robot about the ankle (clockwise):
        every point (x, y) moves along (y, -x) and every angle turns at 1. Then r . tau is the
        ankle torque, and by Lagrange's equations r . (M ddq + b) = -(numerator of eq 21)."""
        def turn(p):
            return sp.Matrix([p[1], -p[0]])
        q_st, q_sw = self.stance_coordinates, self.swing_coordinates
        foot = self.swing_foot
        J_sw = foot.jacobian(q_sw)
        if J_sw.shape != (2, 2):
            raise DerivationError(f"{self.name}: the rigid rotation about the ankle needs 2 swing coordinates")
        r_st = self.trunk_jacobian.adjugate() * turn(self.trunk) / self.trunk_jacobian.det()
        r_sw = J_sw.adjugate() * (turn(foot) - foot.jacobian(q_st) * r_st) / J_sw.det()
        r = sp.Matrix([self.ring.cancel(e) for e in list(r_st) + list(r_sw)])
        for body in self.bodies:
            J = sp.Matrix(body.position).jacobian(self.coordinates)
            checks = [dot(J[i, :], r) - t for i, t in enumerate(turn(body.position))]
            # a rigid body turns with the robot; a point mass has no orientation, nor has an upright body
            # (its angle fixed, as a trunk held level: its inertia is in neither side of the identity)
            if body.inertia != 0 and not body.upright(self.coordinates):
                checks.append(dot(sp.Matrix([body.angle]).jacobian(self.coordinates), r) - 1)
            if not all(self.ring.is_zero(e) for e in checks):
                raise DerivationError(f"{self.name}: body {body.name} does not follow a rigid rotation about the ankle")
        return r

    @cached_property
    def _reaction_affine(self):
        """The ground reaction (f_x, f_y) as (M^-1 df/d(ddq), the value at ddq = 0) per
        component: under the dynamics f = u . (tau - b) + f0."""
        zero = {a: 0 for a in self.accelerations}
        out = []
        for f in self.reaction_motion:
            out.append((self.solve_mass_matrix([derivative(f, a) for a in self.accelerations]), f.xreplace(zero)))
        return out

    @cached_property
    def ground_reaction(self):
        """(f_x, f_y)(q, dq, tau): the ground reaction on the stance foot under the forward dynamics."""
        tau_b = sp.Matrix(self.torques) - self.bias
        return sp.Matrix([dot(u, tau_b) + f0 for u, f0 in self._reaction_affine])

    @cached_property
    def zmp(self):
        """The ZMP as a function of the torques, delta(q, dq, tau) (eq 22 for the whole robot):
        eq 21 under the forward dynamics, whose numerator is minus the ankle torque r . tau."""
        return -dot(self.ankle_rotation, self.torques) / self.ground_reaction[1]

    # -- eq 23 with massive legs ---------------------------------------------------------
    @cached_property
    def zmp_constraint(self):
        """(a, c) with a(q, delta) . tau = c(q, dq, delta) exactly when the ZMP is at delta.

        delta f_y + r . tau (the ankle torque) vanishes exactly at ZMP = delta; with
        f_y = v . (tau - b) + f_y0 that is a = r + delta v, c = delta (v . b - f_y0): minus delta
        times the vertical reaction with every joint limp. For massless legs that reaction is
        zero, so c -> 0, and the stance part of a is the paper's row (eq 24) up to a factor."""
        v, fy0 = self._reaction_affine[1]
        a = self.ankle_rotation + self.delta * v
        c = self.delta * (dot(v, self.bias) - fy0)
        return a, c

    # -- the massless model of the same declaration ----------------------------------------
    @cached_property
    def total_mass(self):
        return sp.Add(*(b.mass for b in self.bodies))

    @cached_property
    def massless(self):
        """The paper's model of this biped: the stance chain with the whole mass m at the trunk."""
        geo = self.geometry
        masses = {b.mass for b in self.bodies}
        keep = tuple(p for p in geo.parameters if p.symbol not in masses and p.symbol not in geo.leg_masses)
        total = float(self.total_mass.xreplace({p.symbol: p.value for p in geo.parameters}))
        mass = Parameter(MASSLESS_MASS, "kg", total, "whole robot lumped at the trunk: the legs are massless")
        # the upright bodies' inertia (a trunk held level) stays the trunk's, as in the paper's leg declared
        # alike (the same content, derived once: leg._SHARED); it is in none of the dynamics
        upright = sp.Add(*(b.inertia for b in self.bodies if b.upright(self.coordinates)))
        return Leg(LegGeometry(name=f"{geo.name}_massless", section=geo.section, coordinates=tuple(geo.stance),
                               parameters=(mass,) + keep, trunk=tuple(geo.trunk), mass=MASSLESS_MASS,
                               bodies=(Body("trunk", MASSLESS_MASS, tuple(geo.trunk), inertia=upright),),
                               gravity=geo.gravity, gait=geo.gait))

    @cached_property
    def vertical_scale(self):
        """c of the massless model's vertical law (eq 30: c ydd = -k_py (y - y_ref) - k_vy yd),
        with m the whole robot's mass: the mass-aware law keeps the same vertical closed loop."""
        return self.massless.vertical_scale.xreplace({MASSLESS_MASS: self.total_mass})

    # -- eqs 29-30 for the whole robot -------------------------------------------------------
    @cached_property
    def swing_references(self):
        names = [q.name for q in self.swing_coordinates]
        return tuple(sp.Symbol(f"{prefix}{n}_ref", real=True) for prefix in ("", "d", "dd") for n in names)

    @cached_property
    def _stance_accelerations(self):
        """ddq of the stance chain for a trunk acceleration (xdd, ydd): J^-1 ((xdd, ydd) - Jdot dq)."""
        J = self.trunk_jacobian
        jdot_dq = self.trunk_velocity.jacobian(self.stance_coordinates) * sp.Matrix(self.velocities[:self.k])
        inverse = J.adjugate() / J.det()
        rhs = sp.Matrix([XDD, YDD]) - jdot_dq
        return [self.ring.cancel(sp.Add(*(inverse[i, j] * rhs[j] for j in range(2))))
                for i in range(self.k)]

    @cached_property
    def control(self):
        """The mass-aware ZMP-manipulation law. Outputs: the trunk (x, y) and the swing coordinates.

        - swing: computed torque, ddq_s = ddq_s_ref + k_ps (q_s_ref - q_s) + k_vs (dq_s_ref - dq_s);
        - vertical: c ydd = -k_py (y - y_ref) - k_vy yd, c of the massless model (eq 30's loop);
        - horizontal: beta xdd = -k_px (x - x_ref) - k_vx (xd - v_ref), beta = y / (ydd + g)
          (eq 29's loop); eq 21 over every body, linear in the accelerations, gives the delta it
          needs; delta is saturated to [heel + margin, toe - margin] and xdd solved back from it;
        - stance ddq from the trunk acceleration, tau = M ddq + b: the ZMP is then the delta."""
        x, y = self.trunk
        xd, yd = self.trunk_velocity
        ns = self.n - self.k
        ddq_swing = self._swing_servo
        c = self.vertical_scale
        ydd = (-K_PY * (y - Y_REF) - K_VY * yd) / c
        xdd_desired = (-K_PX * (x - X_REF) - K_VX * (xd - V_REF)) * (ydd + self.g) / y

        # eq 21's numerator and denominator as affine functions of xdd, given ydd and the swing
        ddq_trunk = self._stance_accelerations
        plan = dict(zip(self.accelerations, list(ddq_trunk) + ddq_swing))
        (wn, n0), (wd, d0) = self._zmp_affine
        ddq_x = [derivative(e, XDD) for e in ddq_trunk] + [0] * ns  # d ddq / d xdd
        ddq_0 = [e.xreplace({XDD: 0}) for e in ddq_trunk] + ddq_swing
        n1 = sp.Add(*(w * s for w, s in zip(wn, ddq_x)))
        d1 = sp.Add(*(w * s for w, s in zip(wd, ddq_x)))
        n0 = (n0 + sp.Add(*(w * s for w, s in zip(wn, ddq_0)))).xreplace({YDD: ydd})
        d0 = (d0 + sp.Add(*(w * s for w, s in zip(wd, ddq_0)))).xreplace({YDD: ydd})
        n1, d1 = n1.xreplace({YDD: ydd}), d1.xreplace({YDD: ydd})

        delta_free = (n0 + n1 * xdd_desired) / (d0 + d1 * xdd_desired)
        delta = sp.Min(sp.Max(delta_free, HEEL + MARGIN, evaluate=False), TOE - MARGIN, evaluate=False)
        xdd = (delta * d0 - n0) / (n1 - delta * d1)
        ddq = sp.Matrix([e.xreplace({XDD: xdd, YDD: ydd}) for e in plan.values()])
        tau = self.mass_matrix * ddq + self.bias
        if tau.has(*self.accelerations):
            raise DerivationError(f"{self.name}: the law's torques still depend on the accelerations")
        return BipedLaw(tau, delta, delta_free, ddq, (xdd, ydd), (X_REF, V_REF, Y_REF),
                        (K_PX, K_VX, K_PY, K_VY), (HEEL, TOE, MARGIN), self.swing_references, (K_PS, K_VS), c)

    @cached_property
    def stance_acceleration_estimate(self):
        """Symbols of the stance accelerations that the massless law's swing servo is given (the
        rollout gives it the plant's of the last step: the massless model cannot predict them)."""
        return tuple(sp.Symbol(f"{a.name}_est", real=True) for a in self.accelerations[:self.k])

    @cached_property
    def massless_control(self):
        """The paper's law on this biped (its experiment): the stance torques are the massless
        model's eqs 29-30, tau = b(q, delta) u with m the whole robot's mass and delta saturated
        to the sole; the swing leg follows the same swing references under a servo of its own,
        computed torque on the whole robot's M and b given an estimate of the stance accelerations
        (:attr:`stance_acceleration_estimate`). Returns (tau over all n coordinates, delta, u).
        With zero leg masses the swing torques vanish and the stance torques are the paper's."""
        law = self.massless.control
        lumped = {MASSLESS_MASS: self.total_mass}
        tau_stance = [e.xreplace(lumped) for e in law.tau]
        ddq = sp.Matrix(list(self.stance_acceleration_estimate) + self._swing_servo)
        tau_swing = self.mass_matrix[self.k:, :] * ddq + self.bias[self.k:, :]
        return (sp.Matrix(tau_stance + list(tau_swing)), law.delta_saturated.xreplace(lumped), law.u.xreplace(lumped))

    @property
    def _swing_servo(self):
        """ddq_s = ddq_s_ref + k_ps (q_s_ref - q_s) + k_vs (dq_s_ref - dq_s)."""
        ns = self.n - self.k
        q_ref, dq_ref, ddq_ref = (self.swing_references[i * ns:(i + 1) * ns] for i in range(3))
        q_s, dq_s = self.swing_coordinates, self.velocities[self.k:]
        return [a + K_PS * (r - q) + K_VS * (dr - dq) for a, r, q, dr, dq in zip(ddq_ref, q_ref, q_s, dq_ref, dq_s)]

    @cached_property
    def swing_foot_drift(self):
        """d/dt(J) dq of the swing foot: its acceleration is J ddq + this."""
        zero = {a: 0 for a in self.accelerations}
        return (self.swing_foot_jacobian * sp.Matrix(self.velocities)).applyfunc(
            lambda e: self._time_derivative(e).xreplace(zero))

    # -- the swing foot's path ------------------------------------------------------------------
    @cached_property
    def swing_path_ports(self):
        """The symbols of :attr:`swing_path`: the trunk (x, xd, xdd) from the stance ankle, and the
        step (x_start, trigger, rear, front, clearance, sink)."""
        trunk = sp.symbols("x xd xdd", real=True)
        step = sp.symbols("x_start trigger rear front clearance sink", real=True)
        return trunk, step

    @cached_property
    def swing_path(self):
        """The swing foot's path, driven by the trunk's progress through the step, and its first two
        time derivatives: (sigma, position, velocity, acceleration).

        sigma = (x - x_start) / (trigger - x_start) clamped to [0, 1] (1 for a step begun past the
        trigger); from x = rear on the ground to x = front, x by a smoothstep S = sigma^2 (3 - 2 sigma),
        y = clearance 16 sigma^2 (1 - sigma)^2 - sink S. Both have zero slope at the ends, so the foot
        lifts and lands at rest; ``sink`` ends the path that far below the ground (a contact simulator
        needs the foot pressed in to carry load). Past sigma = 1 the foot is held: no derivatives."""
        (x, xd, xdd), (x_start, trigger, rear, front, clearance, sink) = self.swing_path_ports
        s = sp.Symbol("sigma", real=True)
        smooth = s ** 2 * (3 - 2 * s)
        path = sp.Matrix([rear + (front - rear) * smooth, clearance * 16 * s ** 2 * (1 - s) ** 2 - sink * smooth])
        raw = (x - x_start) / (trigger - x_start)
        # nested, not flat: SymPy merges flat branches of equal value into an Or (no CasADi node)
        sigma = sp.Piecewise((1, trigger <= x_start), (sp.Min(sp.Max(raw, 0), 1), True))
        moving = sp.Piecewise((0, trigger <= x_start), (sp.Piecewise((1, raw < 1), (0, True)), True))
        rate, accel = moving * xd / (trigger - x_start), moving * xdd / (trigger - x_start)
        slope, curve = path.diff(s), path.diff(s, 2)
        at = lambda e: e.xreplace({s: sigma})  # noqa: E731
        return (sigma, path.applyfunc(at), (slope * rate).applyfunc(at),
                (curve * rate ** 2 + slope * accel).applyfunc(at))

    # -- the system interface ---------------------------------------------------------------
    @cached_property
    def skeleton(self):
        """The points drawn, (x, y) each, in the stance-ankle frame: the stance leg (ankle, declared
        joints, trunk) and the swing leg (trunk, declared swing joints, swing foot)."""
        return tuple(tuple(sp.sympify(c) for point in limb for c in point) for limb in self.geometry.limbs())

    def gait(self):
        """The walking defaults: the massless model's gait (:meth:`Leg.gait`: the declared paper
        gait, missing gains derived), the swing servo's gains (k_ps = omega^2, k_vs = 2 omega with
        omega = SWING_OMEGA: critically damped) and the starting guess extended over the swing chain
        (the middle of each swing coordinate's sample range, or limits, or 0)."""
        gait = self.massless.gait()
        if not gait:
            return {}
        gait["q_guess"] = gait["q_guess"] + [_middle(c.sample or c.limits) for c in self.geometry.swing]
        return {**gait, "k_ps": SWING_OMEGA ** 2, "k_vs": 2 * SWING_OMEGA}

    def results(self):
        """Every derived result as (title, paper equations, expression): ``zmpkit derive NAME``."""
        eqs = self.geometry.equations
        tau = sp.Matrix(self.torques)
        a, c = self.zmp_constraint
        return [
            ("trunk (hip) kinematics (x, y)", "", sp.Matrix(self.trunk)),
            ("swing foot (x, y)", "", sp.Matrix(self.swing_foot)),
            ("mass matrix M(q)", eqs.get("dynamics", "derived"), self.mass_matrix),
            ("bias b(q, dq): tau = M ddq + b", eqs.get("dynamics", "derived"), self.bias),
            ("ZMP of the motion, every body", "21", equation(self.delta, self.zmp_motion)),
            ("ZMP constraint a . tau = c", eqs.get("constraint", "derived"), equation(dot(a, tau), c)),
            ("vertical scale c of the massless model", eqs.get("control", "derived"), self.vertical_scale),
        ]

    # -- what is generated ------------------------------------------------------------------
    def functions(self):
        """The generated functions of this biped, p the last input port of each."""
        name, eqs = self.name, self.geometry.equations
        q = Port("q", self.coordinates)
        dq = Port("dq", self.velocities)
        tau = Port("tau", self.torques)
        p = Port("p", self.parameters)
        delta = Port("delta", (self.delta,))
        law = self.control
        massless = self.massless_control
        a, c = self.zmp_constraint
        Jt, Jf = self.trunk_jacobian, self.swing_foot_jacobian
        return (
            Spec(f"{name}_trunk", (q, p), (Port("pos", tuple(self.trunk)),), "kinematics",
                 "trunk (hip) position (x, y) in the stance-foot frame"),
            Spec(f"{name}_trunk_jacobian", (q, p), (Port("J", tuple(Jt)),), "kinematics",
                 "d(x, y)/d(stance coordinates), row-major 2 x 2"),
            Spec(f"{name}_swing_foot", (q, p), (Port("pos", tuple(self.swing_foot)),), "kinematics",
                 "swing foot position (x, y) in the stance-foot frame"),
            Spec(f"{name}_swing_foot_jacobian", (q, p), (Port("J", tuple(Jf)),), "kinematics",
                 f"d(swing foot)/dq, row-major 2 x {self.n}"),
            # each chain's end and Jacobian in one call (the rollout's inverse kinematics needs both:
            # one evaluation of the sines and cosines serves both)
            Spec(f"{name}_trunk_chain", (q, p), (Port("pos", tuple(self.trunk)), Port("J", tuple(Jt))), "kinematics",
                 "trunk position (x, y) and d(x, y)/d(stance coordinates), row-major 2 x 2"),
            Spec(f"{name}_swing_chain", (q, p), (Port("pos", tuple(self.swing_foot)), Port("J", tuple(Jf))),
                 "kinematics", f"swing foot position (x, y) and d(swing foot)/dq, row-major 2 x {self.n}"),
            Spec(f"{name}_inverse_dynamics", (q, dq, Port("ddq", self.accelerations), p),
                 (Port("tau", tuple(self.inverse_dynamics)),), eqs.get("dynamics", ""),
                 "tau(q, dq, ddq) by Lagrange over every body"),
            Spec(f"{name}_forward_dynamics", (q, dq, tau, p), (Port("ddq", tuple(self.forward_dynamics)),),
                 eqs.get("dynamics", ""), "ddq(q, dq, tau) by the LDL^T of M"),
            Spec(f"{name}_zmp", (q, dq, tau, p), (Port("delta", (self.zmp,)),), eqs.get("zmp", ""),
                 "the ZMP of the joint torques, every body's inertia included"),
            Spec(f"{name}_ground_reaction", (q, dq, tau, p), (Port("f", tuple(self.ground_reaction)),),
                 eqs.get("zmp", ""), "ground reaction (f_x, f_y) on the stance foot"),
            # both in one call, as the rollout records them: the ZMP's denominator is f_y
            Spec(f"{name}_zmp_reaction", (q, dq, tau, p),
                 (Port("delta", (self.zmp,)), Port("f", tuple(self.ground_reaction))), eqs.get("zmp", ""),
                 "the ZMP of the joint torques and the ground reaction (f_x, f_y), computed together"),
            Spec(f"{name}_zmp_constraint", (q, dq, delta, p), (Port("a", tuple(a)), Port("c", (c,))),
                 eqs.get("constraint", ""), "a . tau = c exactly when the ZMP is at delta"),
            Spec(f"{name}_control",
                 (q, dq, Port("ref", law.references), Port("gains", law.gains), Port("sole", law.sole),
                  Port("swing_ref", law.swing_references), Port("swing_gains", law.swing_gains), p),
                 (Port("tau", tuple(law.tau)), Port("delta", (law.delta,)), Port("ddq", tuple(law.ddq)),
                  Port("acc", tuple(law.trunk_acceleration))),
                 eqs.get("control", ""),
                 "mass-aware law: ZMP at delta saturated to [heel + margin, toe - margin]"),
            Spec(f"{name}_massless_control",
                 (q, dq, Port("ref", law.references), Port("gains", law.gains), Port("sole", (HEEL, TOE)),
                  Port("swing_ref", law.swing_references), Port("swing_gains", law.swing_gains),
                  Port("ddq_stance", self.stance_acceleration_estimate), p),
                 (Port("tau", tuple(massless[0])), Port("delta", (massless[1],)), Port("u", (massless[2],))),
                 self.massless.geometry.equations.get("control", "29-30"),
                 "the paper's massless law on the stance leg, the swing leg under its own computed-torque servo"),
            Spec(f"{name}_swing_path", (Port("trunk", self.swing_path_ports[0]), Port("step", self.swing_path_ports[1]), p),
                 (Port("sigma", (self.swing_path[0],)), Port("pos", tuple(self.swing_path[1])),
                  Port("vel", tuple(self.swing_path[2])), Port("acc", tuple(self.swing_path[3]))), "swing",
                 "the swing foot's path at the trunk's progress sigma through the step, and its time derivatives"),
            Spec(f"{name}_swing_foot_drift", (q, dq, p), (Port("a", tuple(self.swing_foot_drift)),), "kinematics",
                 "d/dt(swing foot Jacobian) dq: the swing foot's acceleration is J ddq + this"),
            Spec(f"{name}_skeleton", (q, p), (Port("points", self.skeleton[0]), Port("swing_points", self.skeleton[1])),
                 "kinematics", "the points drawn, (x, y) each: the stance leg from the ankle to the trunk, "
                 "the swing leg from the trunk to the swing foot"),
        )
