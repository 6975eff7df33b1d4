"""Sections 2-3 (eqs 7-18) derived against the printed forms."""
import sympy as sp

from zmpkit.derive import paper
from zmpkit.derive import pointmass as P
from zmpkit.derive.trig import TrigRing
from support.symbolic import assert_same, numeric_difference

RING = TrigRing(())


def test_eq_7_zmp(pm):
    assert_same(RING, pm.zmp, paper.PRINTED[7].rhs)


def test_eq_8_constant_height(pm):
    assert_same(RING, pm.zmp_constant_height, paper.PRINTED[8].rhs)


def test_section_2_trajectory_is_the_printed_one(pm):
    printed = paper.SECTION_2_TRAJECTORY.rhs
    assert sp.simplify((pm.trajectory - printed).rewrite(sp.exp)) == 0
    assert numeric_difference(pm.trajectory, printed) < 1e-10


def test_section_2_trajectory_solves_eq_8(pm):
    """x(t) puts the ZMP of eq 8 on the ramp at every t, with x(0) = x_0, xd(0) = nu_0."""
    x_t = paper.SECTION_2_TRAJECTORY.rhs
    zmp = pm.zmp_constant_height.xreplace({P.x: x_t, P.xdd: sp.diff(x_t, P.t, 2)})
    zmp = zmp.xreplace({P.y: P.alpha**2 * P.g})
    assert sp.simplify((zmp - pm.ramp).rewrite(sp.exp)) == 0
    assert sp.simplify(x_t.subs(P.t, 0) - P.x0) == 0
    assert sp.simplify(sp.diff(x_t, P.t).subs(P.t, 0) - P.v0) == 0


def test_eq_9_10_vertical(pm):
    assert_same(RING, pm.vertical_law, paper.PRINTED[9].rhs)
    eq10 = paper.PRINTED[10]
    assert_same(RING, pm.vertical_closed_loop, eq10.lhs - eq10.rhs)


def test_eq_12_13_beta(pm):
    assert_same(RING, pm.beta, paper.PRINTED[12].rhs)
    assert_same(RING, pm.horizontal_dynamics, paper.PRINTED[13].lhs)


def test_eq_14_16_velocity_law_and_lyapunov(pm):
    assert_same(RING, pm.velocity_law, paper.PRINTED[14].rhs)
    assert_same(RING, pm.lyapunov_rate, paper.PRINTED[16].rhs)
    # eq 16 second line: Vdot = -2 V / beta
    assert_same(RING, pm.lyapunov_rate, -2 * pm.lyapunov / pm.beta)


def test_eq_18_regulation(pm):
    assert_same(RING, pm.regulation_law, paper.PRINTED[18].rhs)
    # closed loop of eqs 13 and 18: beta xdd = -(x - x_ref) - xd
    assert_same(RING, pm.beta * pm.acceleration(pm.regulation_law), -(P.x - P.x_ref) - P.xd)
