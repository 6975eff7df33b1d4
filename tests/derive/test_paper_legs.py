"""Every derived leg result against the paper's printed closed form (eqs 19-33).

Where the print slips (docs/ERRATA.md) the test asserts both facts: the printed form
fails and the corrected form holds."""
import sympy as sp

from zmpkit.derive import paper
from support.symbolic import assert_differs, assert_same

XDD, YDD, X, Y, XD, YD = sp.symbols("xdd ydd x y xd yd", real=True)


def trunk_motion(leg):
    """Substitution of the paper's trunk symbols (x, y, their rates) by the leg's kinematics."""
    acc = leg.jacobian * sp.Matrix(leg.accelerations) + leg.trunk_velocity.jacobian(
        leg.coordinates) * sp.Matrix(leg.velocities)
    return {X: leg.trunk[0], Y: leg.trunk[1], XD: leg.trunk_velocity[0], YD: leg.trunk_velocity[1],
            XDD: acc[0], YDD: acc[1]}


def test_eqs_19_20_inverse_dynamics(articulated):
    leg, sub = articulated, trunk_motion(articulated)
    m, l = paper.m_a, paper.l_a
    for i, number in enumerate((19, 20)):
        eq = paper.PRINTED[number]
        assert_same(leg.ring, leg.inverse_dynamics[i], (eq.lhs * m * l).xreplace(sub))
        assert eq.rhs * m * l == leg.torques[i]


def test_eqs_31_32_inverse_dynamics(prismatic):
    leg, sub = prismatic, trunk_motion(prismatic)
    for i, number in enumerate((31, 32)):
        eq = paper.PRINTED[number]
        assert eq.rhs == leg.torques[i]
        assert_same(leg.ring, leg.inverse_dynamics[i], eq.lhs.xreplace(sub))


def test_eq_21_zmp_of_motion(articulated):
    sub = trunk_motion(articulated)
    assert_same(articulated.ring, articulated.zmp_motion, paper.PRINTED[21].rhs.xreplace(sub))


def test_eq_22_zmp_of_torques(articulated):
    assert_same(articulated.ring, articulated.zmp, paper.PRINTED[22].rhs)


def test_eq_22_is_eq_21_under_the_dynamics(articulated):
    """The ZMP of the torques is the ZMP of the motion that the torques cause."""
    leg = articulated
    motion = leg.zmp_motion.xreplace(dict(zip(leg.accelerations, leg.forward_dynamics)))
    assert_same(leg.ring, leg.zmp, motion)


def test_eq_24_constraint_row(articulated):
    a = articulated.zmp_constraint
    alpha_p, beta_p = paper.PRINTED[24]
    alpha_c, beta_c = paper.CORRECTED[24]
    assert_same(articulated.ring, a[0], alpha_p)
    assert_differs(articulated.ring, a[1], beta_p)
    assert_same(articulated.ring, a[1], beta_c)


def test_eq_23_constraint_puts_zmp_at_delta(articulated, prismatic):
    """a . tau = 0 exactly when the ZMP is at delta: tau = b u has its ZMP at delta."""
    for leg in (articulated, prismatic):
        tau = leg.input_map * leg.u
        assert leg.ring.is_zero((leg.zmp_constraint * leg.input_map)[0])
        zmp = leg.zmp.xreplace(dict(zip(leg.torques, tau)))
        assert_same(leg.ring, zmp, leg.delta)


def test_eqs_25_26_input_map(articulated):
    alpha_c, beta_c = paper.CORRECTED[24]
    b = articulated.input_map
    assert_same(articulated.ring, b[0], beta_c)
    assert_same(articulated.ring, b[1], -alpha_c)


def test_eq_27_reduced_horizontal(articulated):
    leg = articulated
    m, l = paper.m_a, paper.l_a
    derived = m * l * leg.reduced_dynamics[0]
    assert_differs(leg.ring, derived, paper.PRINTED[27].rhs)
    assert_same(leg.ring, derived, paper.CORRECTED[27].rhs)


def test_eq_28_reduced_vertical(articulated):
    leg = articulated
    m, l, g = paper.m_a, paper.l_a, paper.g_a
    ydd = leg.reduced_dynamics[1]
    assert_differs(leg.ring, m * l * ydd, paper.PRINTED[28].rhs)
    assert_same(leg.ring, m * l * (ydd + g), paper.CORRECTED[28].rhs)
    assert_same(leg.ring, leg.vertical_scale, m * l)


def test_eq_29_horizontal_law(articulated):
    leg, sub = articulated, trunk_motion(articulated)
    derived = leg.control.delta
    assert_differs(leg.ring, derived, paper.PRINTED[29].rhs.xreplace(sub))
    assert_same(leg.ring, derived, paper.CORRECTED[29].rhs.xreplace(sub))


def test_eq_30_vertical_law(articulated):
    leg, sub = articulated, trunk_motion(articulated)
    assert_same(leg.ring, leg.control.u, paper.PRINTED[30].rhs.xreplace(sub))


def test_eq_33_prismatic_constraint(prismatic):
    leg = prismatic
    lhs = (leg.zmp_constraint * sp.Matrix(leg.torques))[0]
    assert_same(leg.ring, lhs, paper.PRINTED[33].lhs)


def test_prismatic_reduced_dynamics_are_the_errata_form(prismatic):
    """docs/ERRATA.md: m xdd = -(x - delta) u and m (ydd + g) = -y u, with the trunk's (x, y)."""
    leg, sub = prismatic, trunk_motion(prismatic)
    xdd, ydd = leg.reduced_dynamics
    horizontal, vertical = (e.rhs.xreplace(sub) for e in paper.PRISMATIC_REDUCED)
    assert_same(leg.ring, paper.m_p * xdd, horizontal)
    assert_same(leg.ring, paper.m_p * (ydd + paper.g_p), vertical)


def test_prismatic_law_by_the_same_route(prismatic):
    """The law the paper's text does not reach: the same closed loop as eqs 29-30,
    beta xdd = -k_px (x - x_ref) - k_vx (xd - v_ref) and m ydd = -k_py (y - y_ref) - k_vy yd."""
    leg, sub = prismatic, trunk_motion(prismatic)
    law = leg.control
    assert_same(leg.ring, law.delta, paper.CORRECTED[29].rhs.xreplace(sub))
    m, g = paper.m_p, paper.g_p
    k_py, k_vy, y_ref = paper.K_PY, paper.K_VY, paper.Y_REF
    expected_u = (k_py * (Y - y_ref) + k_vy * YD - m * g) / Y
    assert_same(leg.ring, law.u, expected_u.xreplace(sub))
    assert_same(leg.ring, leg.vertical_scale, m)


def test_closed_loop_of_the_law(articulated, prismatic):
    """Under the law, the reduced dynamics are the intended linear closed loop."""
    for leg in (articulated, prismatic):
        law = leg.control
        x, y = leg.trunk
        xd, yd = leg.trunk_velocity
        acc = leg.reduced_dynamics.xreplace({leg.delta: law.delta, leg.u: law.u})
        k_px, k_vx, k_py, k_vy = law.gains
        x_ref, v_ref, y_ref = law.references
        c = leg.vertical_scale
        assert_same(leg.ring, c * acc[1], -k_py * (y - y_ref) - k_vy * yd)
        beta = y / (acc[1] + leg.g)
        assert_same(leg.ring, beta * acc[0], -k_px * (x - x_ref) - k_vx * (xd - v_ref))


def test_independent_route_massless_legs(articulated, prismatic):
    """For massless legs, tau = J(q)^T m (p'' + g e_y): the Lagrange route agrees."""
    for leg in (articulated, prismatic):
        sub = trunk_motion(leg)
        m = leg.geometry.mass
        force = m * sp.Matrix([sub[XDD], sub[YDD] + leg.g])
        expected = leg.jacobian.T * force
        for i in range(2):
            assert_same(leg.ring, leg.inverse_dynamics[i], expected[i])


def test_forward_dynamics_inverts_inverse_dynamics(articulated, prismatic):
    for leg in (articulated, prismatic):
        tau = leg.inverse_dynamics.xreplace(dict(zip(leg.accelerations, leg.forward_dynamics)))
        for i in range(2):
            assert_same(leg.ring, tau[i], leg.torques[i])


def test_the_legs_simplification_divides_out_a_jacobian_factor_the_normal_form_hides(articulated):
    """sin(theta1 - theta2) divides cos(theta2)**2 - cos(theta1)**2 (= sin(theta1 - theta2) sin(theta1 +
    theta2)), but the denominator's factors in the ring are cos(theta2) -+ cos(theta1): only a
    candidate from det J finds it. The ring's cancel without candidates leaves the quotient as it is."""
    t1, t2 = articulated.coordinates
    s1, c1, s2, c2 = sp.sin(t1), sp.cos(t1), sp.sin(t2), sp.cos(t2)
    quotient = (s1 * c2 - c1 * s2) / (c2**2 - c1**2)
    assert articulated.simplify(quotient) == 1 / (s1 * c2 + s2 * c1)
    assert sp.simplify(articulated.ring.cancel(quotient) - quotient) == 0
    assert articulated.ring.cancel(quotient).has(c1**2)  # not divided out
