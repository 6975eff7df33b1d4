"""The articulated leg (Section 4.1) set up in sympy.physics.mechanics' KanesMethod, the way a
researcher would without zmpkit: an independent route to the same dynamics, used as a peer
by benchmarks/peers.py (pydy's generated ODE) and benchmarks/derive_speed.py (derivation time).

theta1, theta2 are the links' absolute angles from the vertical, x forward, y up; the legs are
massless and the whole mass m sits at the trunk; tau1, tau2 are the generalised forces
conjugate to theta1, theta2 (a torque -tau_i about z on link i: the links turn by -theta_i).
"""
import sympy as sp
import sympy.physics.mechanics as me


def articulated_kane():
    """(KanesMethod after kanes_equations, coordinates, speeds, constants (m, l, g), torques)."""
    th1, th2 = me.dynamicsymbols("theta1 theta2")
    w1, w2 = me.dynamicsymbols("dtheta1 dtheta2")
    m, l, g = sp.symbols("m l g", positive=True)
    tau1, tau2 = me.dynamicsymbols("tau1 tau2")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (-th1, N.z))
    B = N.orientnew("B", "Axis", (-th2, N.z))
    A.set_ang_vel(N, -w1 * N.z)
    B.set_ang_vel(N, -w2 * N.z)
    ankle = me.Point("O")
    ankle.set_vel(N, 0)
    knee = ankle.locatenew("K", l * A.y)
    knee.v2pt_theory(ankle, N, A)
    trunk = knee.locatenew("T", l * B.y)
    trunk.v2pt_theory(knee, N, B)
    loads = [(trunk, -m * g * N.y), (A, -tau1 * N.z), (B, -tau2 * N.z)]
    kane = me.KanesMethod(N, q_ind=[th1, th2], u_ind=[w1, w2], kd_eqs=[th1.diff() - w1, th2.diff() - w2])
    kane.kanes_equations([me.Particle("P", trunk, m)], loads)
    return kane, [th1, th2], [w1, w2], [m, l, g], [tau1, tau2]
