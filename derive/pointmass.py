"""Sections 2-3: the point mass driven by the ground reaction through the ZMP (eqs 1-18).

The point mass has no joints, so it has its own shape: :class:`PointMass` holds the
derived results as attributes named after the paper's quantities. The feedback laws of
Section 3 are the paper's choices (eqs 9, 14, 18); what follows from them (eqs 10, 12-13,
16) is derived here.
"""
from __future__ import annotations

from functools import cached_property

import sympy as sp

from .geometry import Parameter

t = sp.Symbol("t", real=True)
x, y, xd, yd, xdd, ydd = sp.symbols("x y xd yd xdd ydd", real=True)
m, g = sp.symbols("m g", positive=True)
delta = sp.Symbol("delta", real=True)
h_ref, v_ref, x_ref = sp.symbols("h_ref v_ref x_ref", real=True)
x0, v0 = sp.symbols("x_0 nu_0", real=True)
delta_lo, delta_hi, T = sp.symbols("delta_lo delta_hi T", real=True)
alpha = sp.Symbol("alpha", positive=True)

PARAMETERS = (
    Parameter(m, "kg", 1.0, "Sections 2-3 give no value: a 1 kg mass, for illustration"),
    Parameter(g, "m/s^2", 9.81, "gravity"),
)


class PointMass:
    """Derived results of Sections 2-3 for the point mass at (x, y) with ZMP delta."""

    name = "point_mass"
    parameters = tuple(p.symbol for p in PARAMETERS)
    state = (x, y, xd, yd)

    @cached_property
    def reaction(self):
        """(f_x, f_y) = m (xdd, ydd + g), eqs 1-2 solved for the reaction."""
        return sp.Matrix([m * xdd, m * (ydd + g)])

    @cached_property
    def zmp(self):
        """Eq 7: where the line of the reaction force, through the mass, meets the ground.
        The force points from (delta, 0) to (x, y) (eqs 3-6): f_x / f_y = (x - delta) / y."""
        fx, fy = self.reaction
        return sp.cancel(sp.solve(sp.Eq(fx * y, fy * (x - delta)), delta)[0])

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
        ode = sp.Eq(self.zmp_constant_height.xreplace({x: X(t), xdd: X(t).diff(t, 2)}), self.ramp)
        sol = sp.dsolve(ode, X(t), ics={X(0): x0, X(t).diff(t).subs(t, 0): v0}).rhs
        return sp.expand(sol.xreplace({y: alpha**2 * g}))

    # -- Section 3: the laws and what follows from them --------------------------------
    @cached_property
    def vertical_law(self):
        """Eq 9 (the paper's law): f_y = h_ref - y - yd + m g."""
        return h_ref - y - yd + m * g

    @cached_property
    def vertical_closed_loop(self):
        """Eq 10: eq 2 under eq 9, as m ydd + yd + y - h_ref (= 0)."""
        return sp.expand(m * ydd - (self.vertical_law - m * g))

    @cached_property
    def beta(self):
        """Eq 12: beta = m y / f_y with f_y from eq 9, the coefficient in eq 13."""
        return m * y / self.vertical_law

    @cached_property
    def horizontal_dynamics(self):
        """Eq 13: eq 11 (eq 1 with eqs 3-6 and f_y of eq 9) times y / f_y, as
        beta xdd - x + delta (= 0)."""
        fy = self.vertical_law
        eq11 = m * xdd - (x - delta) / y * fy
        parts = sp.collect(sp.expand(eq11 * y / fy), xdd, evaluate=False)
        return sp.cancel(parts[xdd]) * xdd + sp.cancel(parts[sp.S.One])

    @cached_property
    def velocity_law(self):
        """Eq 14 (the paper's law): delta = x + xd - v_ref."""
        return x + xd - v_ref

    @cached_property
    def regulation_law(self):
        """Eq 18 (the paper's law): delta = 2 x - x_ref + xd."""
        return 2 * x - x_ref + xd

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


def point_mass():
    return PointMass()
