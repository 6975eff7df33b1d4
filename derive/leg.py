"""Everything the paper derives for a leg, derived from a :class:`LegGeometry` alone.

Each result is computed once, on first access. The route is the paper's Section 4.1,
applied to any geometry: Lagrange's equations give the dynamics (eqs 19-20, 31-32); the
ZMP of the ground reaction (eq 21) with the forward dynamics substituted gives the ZMP
of the torques (eq 22); its numerator gives the constraint row (eqs 23-24, 33), whose
null space is the input map (eqs 25-26); the trunk acceleration under the constraint is
the reduced dynamics (eqs 27-28); the feedback law (eqs 29-30) is solved from it.
"""
from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from .differentiate import derivative
from .spec import Port, Spec, equation
from .trig import TrigRing


def time_derivative(expr, coordinates, velocities, accelerations):
    """d/dt of an expression of (q, dq) by the chain rule (one Add: summing term by term
    re-flattens the growing sum at every term)."""
    return sp.Add(*(derivative(expr, q) * dq + derivative(expr, dq) * ddq
                    for q, dq, ddq in zip(coordinates, velocities, accelerations)))


def dot(a, b):
    """sum a_i b_i as one Add: a Matrix product of a row and a column asks SymPy's assumptions about
    every term, thousands of times slower on the bipeds' long entries."""
    return sp.Add(*(x * y for x, y in zip(a, b)))


class DerivationError(ValueError):
    """The geometry does not fit an assumption of the derivation (named in the message)."""


@dataclass(frozen=True)
class ControlLaw:
    """The ZMP-manipulation feedback law (eqs 29-30) as expressions of the state
    (coordinates, velocities), the references, the gains, the sole and the parameters.

    ``delta`` is the law before saturation, ``delta_saturated`` clamps it to the sole
    ``[heel, toe]`` (a real robot's ZMP cannot leave it), ``u`` the vertical law and
    ``tau = b(q, delta_saturated) u`` the joint torques (eqs 25-26)."""

    delta: sp.Expr
    delta_saturated: sp.Expr
    u: sp.Expr
    tau: sp.Matrix
    references: tuple  # (x_ref, v_ref, y_ref)
    gains: tuple  # (k_px, k_vx, k_py, k_vy)
    sole: tuple  # (heel, toe)
    vertical_scale: sp.Expr  # c in  c*(ydd + g) = -(y + h)*u


X_REF, V_REF, Y_REF = sp.symbols("x_ref v_ref y_ref", real=True)
K_PX, K_VX, K_PY, K_VY = sp.symbols("k_px k_vx k_py k_vy", positive=True)
HEEL, TOE = sp.symbols("heel toe", real=True)

# The results of every Leg derived in this process that are canonical (in the trig ring's normal or
# cancelled form), by what they are derived from (Leg._content: the symbols, and the kinematics and
# bodies as polynomials in sin/cos): a biped's massless model is a paper leg again, derived once.
_SHARED = {}


def _polynomial(expr):
    """``expr`` expanded, sin/cos of sums too: equal for two spellings of one polynomial in sin/cos."""
    return sp.expand(sp.expand_trig(sp.sympify(expr)))


def _shared(by_sign=False):
    """A cached property whose value every Leg with the same content shares (and, with
    ``by_sign``, the same sign of the constraint row, which the declared values decide). Only for
    results in canonical form, which do not depend on how the declaration spells its expressions."""
    def decorate(method):
        @functools.wraps(method)
        def get(self):
            key = (method.__name__, self._sign) if by_sign else method.__name__
            if key not in self._store:
                self._store[key] = method(self)
            value = self._store[key]
            return value.copy() if isinstance(value, sp.MatrixBase) else value  # a Leg's own to change
        return cached_property(get)
    return decorate


class Leg:
    """The derived dynamics of one leg geometry. Attribute names follow the paper.

    Like every system (:class:`zmpkit.derive.pointmass.PointMass` too) it has ``name``,
    ``geometry`` (the declaration: parameters, coordinates, section), ``rollout`` (the kind of
    compiled rollout that walks it), :meth:`gait` (walking defaults), :meth:`functions` (what is
    generated) and :meth:`results` (what ``zmpkit derive`` prints).
    """

    rollout = "leg"

    def __init__(self, geometry):  # a zmpkit.derive.geometry.LegGeometry (whose derive() builds this)
        self.geometry = geometry
        self.name = geometry.name
        self.coordinates = geometry.q
        self.velocities = tuple(sp.Symbol(f"d{q.name}", real=True) for q in self.coordinates)
        self.accelerations = tuple(sp.Symbol(f"dd{q.name}", real=True) for q in self.coordinates)
        self.torques = tuple(sp.Symbol(c.force, real=True) for c in geometry.coordinates)
        self.parameters = geometry.p
        self.delta = sp.Symbol("delta", real=True)
        self.u = sp.Symbol("u", real=True)
        self.g = geometry.gravity
        self.trunk = sp.Matrix(geometry.trunk)
        self.ankle_height = geometry.ankle_height
        angles = tuple(c.symbol for c in geometry.coordinates if c.is_angle)
        self._content = (self.coordinates, angles, self.torques, self.parameters, self.g, self.ankle_height,
                         *map(_polynomial, self.trunk),
                         *(_polynomial(e) for b in geometry.bodies for e in (b.mass, *b.position, b.angle, b.inertia)))
        self._store = _SHARED.setdefault(self._content, {"ring": TrigRing(angles)})
        self.ring = self._store["ring"]

    # -- kinematics ---------------------------------------------------------------------
    @cached_property
    def jacobian(self):
        """d(x, y)/dq of the trunk."""
        return self.trunk.jacobian(self.coordinates)

    @cached_property
    def trunk_velocity(self):
        return self.jacobian * sp.Matrix(self.velocities)

    def _time_derivative(self, expr):
        return time_derivative(expr, self.coordinates, self.velocities, self.accelerations)

    @_shared()
    def _jacobian_factors(self):
        """Trig factors of det J: the candidates for common factors that the normal form
        hides (e.g. sin(theta1 - theta2) in the articulated leg)."""
        num, _, _ = self.ring.fraction(self.jacobian.det())
        _, factors = num.factor_list()
        return [f.as_expr() for f, _ in factors if f.as_expr().free_symbols - set(self.parameters)]

    def simplify(self, expr):
        """``expr`` in the form every derived result of this leg takes: cancelled in the trig ring,
        det J's factors divided out where they divide both numerator and denominator (sin**2 + cos**2
        = 1 can hide them from the denominator's factors). For expressions built from the results."""
        return self.ring.cancel(expr, self._jacobian_factors)

    # -- eqs 19-20, 31-32 ----------------------------------------------------------------
    @cached_property
    def lagrangian(self):
        """L = T - V summed over the bodies (the legs are massless: one body, the trunk)."""
        T = sp.Integer(0)
        V = sp.Integer(0)
        for body in self.geometry.bodies:
            pos = sp.Matrix(body.position)
            vel = pos.jacobian(self.coordinates) * sp.Matrix(self.velocities)
            omega = self._time_derivative(body.angle)
            T += body.mass * (vel.T * vel)[0] / 2 + body.inertia * omega**2 / 2
            V += body.mass * self.g * pos[1]
        return T - V

    @_shared()
    def inverse_dynamics(self):
        """tau(q, dq, ddq) by Lagrange's equations, d/dt dL/d(dq) - dL/dq = tau (eqs 19-20, 31-32).
        tau is the generalised force conjugate to each coordinate."""
        L = self.lagrangian
        rows = self.ring.lagrange(L, self.coordinates, self.velocities, self.accelerations)
        if rows is None:  # L is no polynomial in sin/cos and the other symbols: by expressions
            rows = [self.ring.normal(self._time_derivative(sp.diff(L, dq)) - sp.diff(L, q))
                    for q, dq in zip(self.coordinates, self.velocities)]
        return sp.Matrix(rows)

    @_shared()
    def mass_matrix(self):
        return self.inverse_dynamics.jacobian(self.accelerations)

    @_shared()
    def bias(self):
        """Coriolis, centrifugal and gravity terms: tau = M ddq + bias."""
        return self.inverse_dynamics.xreplace({a: 0 for a in self.accelerations})

    @_shared()
    def forward_dynamics(self):
        """ddq(q, dq, tau) = M(q)^-1 (tau - bias) (eqs 19-20, 31-32 solved for ddq)."""
        M = self.mass_matrix
        rhs = sp.Matrix(self.torques) - self.bias
        sol = M.adjugate() * rhs / M.det()
        return sol.applyfunc(self.simplify)

    # -- eqs 7, 21-22 --------------------------------------------------------------------
    @cached_property
    def zmp_motion(self):
        """The ZMP of the ground reaction from the motion, eq 21 (eq 7 for one point mass):
        delta = (sum m (x (ydd + g) - (y + h) xdd) - sum I phidd) / sum m (ydd + g), where the
        ground is h (the declared ankle height) below the ankle: the ZMP lies on the ground."""
        num = sp.Integer(0)
        den = sp.Integer(0)
        for body in self.geometry.bodies:
            x, y = body.position
            xdd = self._time_derivative(self._time_derivative(x))
            ydd = self._time_derivative(self._time_derivative(y))
            phidd = self._time_derivative(self._time_derivative(body.angle))
            num += body.mass * (x * (ydd + self.g) - (y + self.ankle_height) * xdd) - body.inertia * phidd
            den += body.mass * (ydd + self.g)
        return num / den

    def _substitute_dynamics(self, expr, tau):
        ddq = self.forward_dynamics.xreplace(dict(zip(self.torques, tau)))
        return expr.xreplace(dict(zip(self.accelerations, ddq)))

    @_shared()
    def zmp(self):
        """The ZMP as a function of the joint torques, delta(q, dq, tau) (eq 22)."""
        return self.simplify(self._substitute_dynamics(self.zmp_motion, self.torques))

    # -- eqs 23-26, 33 -------------------------------------------------------------------
    @_shared()
    def _constraint_row(self):
        """Primitive row a(q, delta), up to sign: a . tau = 0 exactly when the ZMP is at delta."""
        num, den = sp.fraction(sp.together(self.zmp - self.delta))
        num = sp.expand(self.ring.to_poly(num))
        free = num.xreplace({t: 0 for t in self.torques})
        if not self.ring.is_zero(self.ring.from_poly(free)):
            raise DerivationError(
                f"{self.name}: the ZMP constraint has a torque-free term; a(q, delta) . tau = 0 "
                "holds only for massless legs"
            )
        row = [derivative(num, t) for t in self.torques]
        row = self.ring.common_divide(row, self._jacobian_factors)
        content = sp.gcd_list(row) if len(row) > 1 else row[0]
        row = [sp.cancel(r / content) for r in row]
        return [self.ring.normal(self.ring.from_poly(r)) for r in row]

    @cached_property
    def _sign(self):
        """+1 or -1, chosen so that the vertical reaction is -(y + h) u / c with c > 0: u < 0
        pushes the trunk up, as in the paper's eq 30 (u = (... - l m g) / y). Decided exactly
        where SymPy can, else at a grid of postures over the declared working ranges (the sign
        must be the same at every one)."""
        scale = self._vertical_scale(self._reduced_unsigned)
        if scale.is_positive:
            return 1
        if (-scale).is_positive:
            return -1
        values = [v for v in self.at_working_postures(scale) if math.isfinite(v)]
        if values and all(v > 0 for v in values):
            return 1
        if values and all(v < 0 for v in values):
            return -1
        raise DerivationError(f"{self.name}: the vertical scale {scale} changes sign over the declared ranges")

    def at_working_postures(self, expr, per_axis=5):
        """``expr`` at the declared parameter values and a grid of postures spanning each
        coordinate's sample range (or limits, or [-1, 1]): the midpoints of ``per_axis`` equal parts
        of each, every combination, a posture where ``expr`` is no real number skipped. The grid the
        sign of the vertical scale (eq 30's y / c) is read on where SymPy cannot decide it."""
        params = {p.symbol: p.value for p in self.geometry.parameters}
        axes = []
        for c in self.geometry.coordinates:
            lo, hi = map(float, c.sample or c.limits or (-1.0, 1.0))
            axes.append([lo + (hi - lo) * (k + 0.5) / per_axis for k in range(per_axis)])
        fn = sp.lambdify(self.coordinates, expr.xreplace(params), "math")
        out = []
        for point in itertools.product(*axes):
            try:
                out.append(float(fn(*point)))
            except (ZeroDivisionError, ValueError, OverflowError):
                continue
        return out

    @cached_property
    def zmp_constraint(self):
        """Row a(q, delta), 1 x n, with a . tau = 0 exactly when the ZMP is at delta (eqs 23-24, 33)."""
        return sp.Matrix([self._sign * r for r in self._constraint_row]).T

    @cached_property
    def input_map(self):
        """b(q, delta), n x 1, spanning the null space of the constraint: tau = b u (eqs 25-26).
        For a row (alpha, beta) it is (beta, -alpha), which makes u the paper's u."""
        a = self.zmp_constraint
        return sp.Matrix([a[1], -a[0]])

    # -- eqs 27-28 -----------------------------------------------------------------------
    @cached_property
    def trunk_acceleration(self):
        """(xdd, ydd) of the trunk as a function of (q, dq, ddq): J ddq + (dJ/dt) dq."""
        return self.jacobian * sp.Matrix(self.accelerations) + self.trunk_velocity.jacobian(
            self.coordinates) * sp.Matrix(self.velocities)

    @_shared()
    def _reduced_unsigned(self):
        """The trunk acceleration for tau = (a2, -a1) u with the row a before its sign is chosen;
        the other sign is the same with u -> -u, since tau is linear in u."""
        a = self._constraint_row
        tau = [a[1] * self.u, -a[0] * self.u]
        acc = sp.Matrix([self.simplify(self._substitute_dynamics(e, tau)) for e in self.trunk_acceleration])
        if acc.free_symbols & set(self.velocities):
            raise DerivationError(f"{self.name}: the reduced trunk dynamics depend on the joint velocities")
        return acc

    @cached_property
    def reduced_dynamics(self):
        """(xdd, ydd) of the trunk under the constraint, as a function of (q, delta, u) (eqs 27-28)."""
        return self._reduced_unsigned.xreplace({self.u: self._sign * self.u})

    def _vertical_scale(self, acc):
        y = self.trunk[1] + self.ankle_height  # the trunk's height above the ground
        dydd_du = derivative(acc[1], self.u)
        scale = self.simplify(-y / dydd_du)
        if scale.has(self.delta, self.u):
            raise DerivationError(f"{self.name}: the vertical dynamics depend on delta: {scale}")
        return scale

    @_shared(by_sign=True)
    def vertical_scale(self):
        """c in the reduced vertical dynamics c (ydd + g) = -(y + h) u, h the ankle height (m l for
        the articulated leg)."""
        return self._vertical_scale(self.reduced_dynamics)

    # -- eqs 29-30 -----------------------------------------------------------------------
    @_shared(by_sign=True)
    def control(self):
        """The feedback law with the ZMP as the actuating signal (eqs 29-30), derived as in
        Section 3: delta makes beta xdd = -k_px (x - x_ref) - k_vx (xd - v_ref) (eq 13 with
        beta = (y + h) / (ydd + g), h the ankle height: the trunk's height above the ground), u makes
        c ydd = -k_py (y - y_ref) - k_vy yd."""
        x, y = self.trunk
        xd, yd = self.trunk_velocity
        xdd, ydd = self.reduced_dynamics
        c = self.vertical_scale
        vertical = sp.expand(c * ydd + K_PY * (y - Y_REF) + K_VY * yd)
        u_law = self.simplify(solve_linear(vertical, self.u))
        beta_xdd = self.simplify((y + self.ankle_height) * xdd / (ydd + self.g))
        if beta_xdd.has(self.u):
            raise DerivationError(f"{self.name}: beta * xdd depends on u: {beta_xdd}")
        horizontal = beta_xdd + K_PX * (x - X_REF) + K_VX * (xd - V_REF)
        delta_law = self.simplify(solve_linear(sp.numer(sp.together(horizontal)), self.delta))
        # unevaluated: SymPy would ask its assumptions for an order of the arguments
        delta_sat = sp.Min(sp.Max(delta_law, HEEL, evaluate=False), TOE, evaluate=False)
        tau = self.input_map.xreplace({self.delta: delta_sat}) * u_law
        return ControlLaw(delta_law, delta_sat, u_law, tau, (X_REF, V_REF, Y_REF),
                          (K_PX, K_VX, K_PY, K_VY), (HEEL, TOE), c)


    # -- the system interface ---------------------------------------------------------------
    def _label(self, key):
        return self.geometry.equations.get(key, "derived")

    @cached_property
    def skeleton(self):
        """The points drawn from the ankle to the trunk: ankle, declared joints, trunk."""
        (points,) = self.geometry.limbs()
        return tuple(sp.sympify(c) for point in points for c in point)

    def gait(self):
        """The walking defaults: the declaration's gait, with every field it leaves out derived.
        Gains: the closed loops beta xdd = -k_px (x - x_ref) - k_vx (xd - v_ref) with
        beta = y_ref / g, and c ydd = -k_py (y - y_ref) - k_vy yd with c the derived vertical
        scale at the declared parameters, get the paper robots' dynamics: k_px / beta = 9,
        k_vx / beta = 6 (omega 3 rad/s, critically damped), k_py / c = 400, k_vy / c = 28
        (omega 20 rad/s, damping 0.7). The fall height is 0.6 y_ref; the inverse kinematics starts
        at the middle of each coordinate's sample range (or limits, or 0)."""
        declared = self.geometry.gait
        if declared is None:
            return {}
        values = {p.symbol: p.value for p in self.geometry.parameters}
        beta = declared.y_ref / float(self.g.xreplace(values))
        q_guess = declared.q_guess or [_middle(c.sample or c.limits) for c in self.geometry.coordinates]
        posture = dict(zip(self.coordinates, q_guess))
        c = float(self.vertical_scale.xreplace({**values, **posture}))
        derived = dict(k_px=9.0 * beta, k_vx=6.0 * beta, k_py=400.0 * c, k_vy=28.0 * c, y_min=0.6 * declared.y_ref)
        gait = {}
        for key, value in vars(declared).items():
            gait[key] = derived.get(key) if value is None and key in derived else value
        gait["q_guess"] = [float(v) for v in q_guess]
        return {k: (float(v) if isinstance(v, (int, float)) else v) for k, v in gait.items()}

    def functions(self):
        """The generated functions, each a :class:`Spec` (parameters ``p`` last)."""
        name = self.name
        q = Port("q", self.coordinates)
        dq = Port("dq", self.velocities)
        p = Port("p", self.parameters)
        delta = Port("delta", (self.delta,))
        law = self.control
        J = self.jacobian
        label = self._label
        return (
            Spec(f"{name}_trunk", (q, p), (Port("pos", tuple(self.trunk)),), "kinematics",
                 "trunk position (x, y) in the stance-foot frame"),
            Spec(f"{name}_trunk_jacobian", (q, p), (Port("J", tuple(J[i, j] for i in range(2) for j in range(2))),),
                 "kinematics", "d(x, y)/dq, row-major"),
            Spec(f"{name}_skeleton", (q, p), (Port("points", self.skeleton),), "kinematics",
                 "the points drawn from the ankle to the trunk, (x, y) each"),
            Spec(f"{name}_inverse_dynamics", (q, dq, Port("ddq", self.accelerations), p),
                 (Port("tau", tuple(self.inverse_dynamics)),), label("dynamics"), "tau(q, dq, ddq) by Lagrange"),
            Spec(f"{name}_forward_dynamics", (q, dq, Port("tau", self.torques), p),
                 (Port("ddq", tuple(self.forward_dynamics)),), label("dynamics"), "ddq(q, dq, tau)"),
            Spec(f"{name}_zmp", (q, dq, Port("tau", self.torques), p), (Port("delta", (self.zmp,)),),
                 label("zmp"), "the ZMP of the joint torques"),
            Spec(f"{name}_zmp_constraint", (q, delta, p), (Port("a", tuple(self.zmp_constraint)),),
                 label("constraint"), "row a with a . tau = 0 iff the ZMP is at delta"),
            Spec(f"{name}_input_map", (q, delta, p), (Port("b", tuple(self.input_map)),),
                 label("input_map"), "tau = b u"),
            Spec(f"{name}_reduced_dynamics", (q, delta, Port("u", (self.u,)), p),
                 (Port("acc", tuple(self.reduced_dynamics)),), label("reduced_dynamics"),
                 "trunk acceleration under the ZMP constraint"),
            Spec(f"{name}_control", (q, dq, Port("ref", law.references), Port("gains", law.gains),
                                     Port("sole", law.sole), p),
                 (Port("tau", tuple(law.tau)), Port("delta", (law.delta_saturated,)), Port("u", (law.u,))),
                 label("control"), "feedback law, delta saturated to the sole [heel, toe]"),
        )

    def results(self):
        """Every derived result as (title, paper equations, expression): ``zmpkit derive NAME``."""
        label = self._label
        tau = sp.Matrix(self.torques)
        acc = sp.Matrix(sp.symbols("xdd ydd", real=True))
        law = self.control
        return [
            ("trunk kinematics (x, y)", "", self.trunk),
            ("Lagrangian L = T - V", "", self.lagrangian),
            ("inverse dynamics tau(q, dq, ddq)", label("dynamics"), equation(tau, self.inverse_dynamics)),
            ("forward dynamics ddq(q, dq, tau)", label("dynamics"),
             equation(sp.Matrix(self.accelerations), self.forward_dynamics)),
            ("ZMP of the motion", "21", equation(self.delta, self.zmp_motion)),
            ("ZMP of the torques", label("zmp"), equation(self.delta, self.zmp)),
            ("ZMP constraint a(q, delta) . tau = 0", label("constraint"), equation((self.zmp_constraint * tau)[0], 0)),
            ("input map tau = b(q, delta) u", label("input_map"), equation(tau, self.input_map * self.u)),
            ("reduced trunk dynamics (xdd, ydd)(q, delta, u)", label("reduced_dynamics"),
             equation(acc, self.reduced_dynamics)),
            ("vertical scale c in c (ydd + g) = -(y + h) u", label("reduced_dynamics"), self.vertical_scale),
            ("feedback law: delta", label("control"), equation(self.delta, law.delta)),
            ("feedback law: u", label("control"), equation(self.u, law.u)),
        ]


def _middle(span):
    return 0.0 if span is None else (float(span[0]) + float(span[1])) / 2


def solve_linear(expr, unknown):
    """The root of ``expr``, which must be affine in ``unknown``."""
    expr = sp.expand(expr)
    slope = derivative(expr, unknown)
    if slope == 0 or slope.has(unknown):
        raise DerivationError(f"expected an expression affine in {unknown}, got {expr}")
    return -expr.xreplace({unknown: 0}) / slope
