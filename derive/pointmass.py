"""Sections 2-3: the point mass driven by the ground reaction through the ZMP (eqs 1-18).

The point mass has no joints, so it has its own shape: :class:`PointMass` holds the
derived results as attributes named after the paper's quantities. The feedback laws of
Section 3 are derived as the legs' laws are (:mod:`zmpkit.derive.leg`): each is solved from the
point mass's dynamics (eqs 1-6) for the closed loop the paper asks of it, with its unit gains
(eq 10 for f_y, beta xdd = -(xd - v_ref) for eq 14, beta xdd = -(x - x_ref) - xd for eq 18);
beta (eq 12) is read off eq 11.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import sympy as sp
from sympy.solvers.ode.single import NthLinearConstantCoeffUndeterminedCoefficients, SingleODEProblem

from .geometry import Coordinate, Parameter, validate_symbols
from .leg import solve_linear
from .spec import Port, Spec, equation

t = sp.Symbol("t", real=True)
x, y, xd, yd, xdd, ydd = sp.symbols("x y xd yd xdd ydd", real=True)
m, g = sp.symbols("m g", positive=True)
delta = sp.Symbol("delta", real=True)
h_ref, v_ref, x_ref = sp.symbols("h_ref v_ref x_ref", real=True)
x0, v0 = sp.symbols("x_0 nu_0", real=True)
delta_lo, delta_hi, T = sp.symbols("delta_lo delta_hi T", real=True)
alpha = sp.Symbol("alpha", positive=True)
f_y = sp.Symbol("f_y", real=True)

STATE = (Coordinate(x, "m", note="horizontal position"), Coordinate(y, "m", note="height"),
         Coordinate(xd, "m/s", note="horizontal velocity"), Coordinate(yd, "m/s", note="vertical velocity"))


@dataclass(frozen=True)
class PointMassGeometry:
    """The declaration of the point mass of Sections 2-3: its parameters (a mass ``m`` and the
    gravity ``g``), and its defaults (``gait``: law, references, duration, initial height)."""

    name: str
    parameters: tuple
    gait: dict = field(default_factory=dict)
    section: str = ""
    coordinates: tuple = STATE

    def __post_init__(self):
        validate_symbols(self.name, self.coordinates, self.parameters, ())

    def derive(self):
        return PointMass(self)

    def missing_parts(self, gait_options=()):
        """:func:`zmpkit.derive.geometry.missing_parts` of the point mass: the entries of its gait
        that its rollout's options need (it has no joints, and its coordinates are no angles)."""
        lacking = [name for name in gait_options if name not in self.gait]
        if not lacking:
            return []
        return [(f"gait entries {', '.join(lacking)}", "no run at the defaults: zmpkit simulate needs each given "
                 "(it names them)")]


class PointMass:
    """Derived results of Sections 2-3 for the point mass at (x, y) with ZMP delta. A system
    like :class:`zmpkit.derive.leg.Leg`: ``geometry``, ``rollout``, ``gait()``, ``functions()``,
    ``results()``."""

    rollout = "point_mass"
    state = (x, y, xd, yd)

    def __init__(self, geometry):
        self.geometry = geometry
        self.name = geometry.name
        self.parameters = tuple(p.symbol for p in geometry.parameters)

    @cached_property
    def reaction(self):
        """(f_x, f_y) = m (xdd, ydd + g), eqs 1-2 solved for the reaction."""
        return sp.Matrix([m * xdd, m * (ydd + g)])

    @cached_property
    def zmp(self):
        """Eq 7: where the line of the reaction force, through the mass, meets the ground.
        The force points from (delta, 0) to (x, y) (eqs 3-6): f_x / f_y = (x - delta) / y."""
        fx, fy = self.reaction
        return sp.cancel(solve_linear(fx * y - fy * (x - delta), delta))  # affine in delta: no sp.solve

    @cached_property
    def zmp_constant_height(self):
        """Eq 8: eq 7 with y held constant (ydd = 0)."""
        return sp.cancel(self.zmp.xreplace({ydd: 0}))

    @cached_property
    def ramp(self):
        """delta(t) moving from delta_lo to delta_hi at constant velocity over T."""
        return delta_lo + (delta_hi - delta_lo) / T * t

    @cached_property
    def trajectory(self):
        """Section 2's x(t): eq 8 solved for x with delta(t) the ramp, x(0) = x_0,
        xd(0) = nu_0, written with alpha = sqrt(y / g)."""
        X = sp.Function("X")
        ode = self.zmp_constant_height.xreplace({y: alpha**2 * g, x: X(t), xdd: X(t).diff(t, 2)}) - self.ramp
        # linear, constant coefficients, polynomial forcing: SymPy's solver for that class, called
        # directly (dsolve would first try every other class, three times the whole derivation of x(t));
        # the constants then from the initial conditions
        solver = NthLinearConstantCoeffUndeterminedCoefficients(SingleODEProblem(ode, X(t), t))
        solver.matches()  # reads off the coefficients it solves with (eq 8's always match)
        general = solver.get_general_solution(simplify=False)[0].rhs
        constants = sorted(general.free_symbols - ode.free_symbols - {t}, key=str)
        conditions, values = sp.linear_eq_to_matrix([general.subs(t, 0) - x0, general.diff(t).subs(t, 0) - v0], constants)
        return sp.expand(general.xreplace(dict(zip(constants, conditions.LUsolve(values)))))

    # -- Section 3: the laws, solved from the dynamics for the closed loops asked of them -----
    @cached_property
    def newton(self):
        """Eqs 1-6 (= 0): m xdd = f_x, m ydd = f_y - m g, with the reaction along the line from the
        ZMP (delta, 0) to the mass, f_x = (x - delta) f_y / y."""
        return sp.Matrix([m * xdd - (x - delta) / y * f_y, m * ydd - (f_y - m * g)])

    @cached_property
    def dynamics(self):
        """(xdd, ydd) for a ZMP delta and a vertical reaction f_y: eqs 1-6 solved (eq 11)."""
        xdd_, ydd_ = (solve_linear(row, a) for row, a in zip(self.newton, (xdd, ydd)))
        return sp.Matrix([sp.factor(xdd_), sp.expand(ydd_)])

    @cached_property
    def vertical_law(self):
        """Eq 9: f_y solved from eq 2 for the closed loop m ydd = -(y - h_ref) - yd (eq 10)."""
        return sp.expand(solve_linear(self.newton[1].xreplace({ydd: (-(y - h_ref) - yd) / m}), f_y))

    @cached_property
    def vertical_closed_loop(self):
        """Eq 10: eq 2 under eq 9, as m ydd + yd + y - h_ref (= 0)."""
        return sp.expand(self.newton[1].xreplace({f_y: self.vertical_law}))

    @cached_property
    def beta(self):
        """Eq 12: eq 11 (eq 1 with f_y of eq 9) divided by the coefficient of delta reads
        beta xdd - x + delta = 0: beta = m y / f_y, the coefficient of xdd."""
        eq11 = self.newton[0].xreplace({f_y: self.vertical_law})
        return sp.cancel(sp.diff(eq11, xdd) / sp.diff(eq11, delta))

    @cached_property
    def horizontal_dynamics(self):
        """Eq 13: eq 11 divided by the coefficient of delta, as beta xdd - x + delta (= 0)."""
        eq11 = self.newton[0].xreplace({f_y: self.vertical_law})
        rest = sp.cancel(sp.expand(eq11 - sp.diff(eq11, xdd) * xdd) / sp.diff(eq11, delta))
        return self.beta * xdd + rest

    def _zmp_law(self, closed_loop):
        """delta solved from eq 13 for the closed loop beta xdd = ``closed_loop``."""
        return sp.expand(solve_linear(self.horizontal_dynamics.xreplace({xdd: closed_loop / self.beta}), delta))

    @cached_property
    def velocity_law(self):
        """Eq 14: delta for the closed loop beta xdd = -(xd - v_ref), whose V (eq 15) decays (eq 16)."""
        return self._zmp_law(-(xd - v_ref))

    @cached_property
    def regulation_law(self):
        """Eq 18: delta for the closed loop beta xdd = -(x - x_ref) - xd."""
        return self._zmp_law(-(x - x_ref) - xd)

    def acceleration(self, law):
        """xdd from eq 13 with delta given by ``law``."""
        return (x - law) / self.beta

    @cached_property
    def lyapunov(self):
        """Eq 15, V = (xd - v_ref)**2."""
        return (xd - v_ref) ** 2

    @cached_property
    def lyapunov_rate(self):
        """Eq 16: dV/dt along eqs 13-14, = -2 V / beta."""
        return sp.factor(sp.diff(self.lyapunov, xd) * self.acceleration(self.velocity_law))


    # -- the system interface ---------------------------------------------------------------
    def gait(self):
        return dict(self.geometry.gait)

    def functions(self):
        """The generated functions (parameters ``p`` last)."""
        name = self.name
        state = Port("state", self.state)
        p = Port("p", self.parameters)
        fy = f_y
        accel = self.dynamics
        return (
            Spec(f"{name}_zmp", (Port("pos", (x, y)), Port("acc", (xdd, ydd)), p),
                 (Port("delta", (self.zmp,)),), "7", "the ZMP of the point mass"),
            Spec(f"{name}_dynamics", (state, Port("delta", (delta,)), Port("f_y", (fy,)), p),
                 (Port("acc", tuple(accel)),), "1-6, 11", "acceleration for a ZMP and a vertical reaction"),
            Spec(f"{name}_vertical_law", (state, Port("h_ref", (h_ref,)), p),
                 (Port("f_y", (self.vertical_law,)),), "9", "vertical reaction law"),
            Spec(f"{name}_velocity_law", (state, Port("v_ref", (v_ref,)), p),
                 (Port("delta", (self.velocity_law,)),), "14", "ZMP law for a velocity reference"),
            Spec(f"{name}_regulation_law", (state, Port("x_ref", (x_ref,)), p),
                 (Port("delta", (self.regulation_law,)),), "18", "ZMP law for a position reference"),
        )

    def results(self):
        """Every derived result as (title, paper equations, expression): ``zmpkit derive NAME``."""
        return [
            ("ZMP of the point mass", "7", equation(delta, self.zmp)),
            ("ZMP at constant height", "8", equation(delta, self.zmp_constant_height)),
            ("x(t) for a ZMP ramp, alpha = sqrt(y/g)", "Section 2", equation(sp.Function("x")(t), self.trajectory)),
            ("vertical law f_y", "9", self.vertical_law),
            ("vertical closed loop (= 0)", "10", self.vertical_closed_loop),
            ("beta", "12", self.beta),
            ("horizontal dynamics (= 0)", "13", self.horizontal_dynamics),
            ("velocity law delta", "14", self.velocity_law),
            ("Lyapunov function V", "15", self.lyapunov),
            ("dV/dt along eqs 13-14", "16", self.lyapunov_rate),
            ("regulation law delta", "18", self.regulation_law),
        ]
