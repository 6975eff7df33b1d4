"""The paper's equations as printed in the transcription, under their numbers.

Each entry is ``Eq(lhs, rhs)`` exactly as printed, slips included: this module is data
for the tests, never used by the derivation. ``docs/ERRATA.md`` lists where the print
and the derivation disagree; ``CORRECTED`` holds the derived form for those equations.
Symbols carry the same names and assumptions as the models', so they compare equal.
"""
import sympy as sp

from .leg import HEEL, K_PX, K_PY, K_VX, K_VY, TOE, V_REF, X_REF, Y_REF  # noqa: F401
from .models import articulated as _art
from .models import prismatic as _pri
from .pointmass import T, alpha, delta_hi, delta_lo, g, h_ref, m, t, v0, x0, x, xd, xdd, y, yd, ydd
from .pointmass import v_ref as v_ref_pm
from .pointmass import x_ref as x_ref_pm

delta, u = sp.symbols("delta u", real=True)
sin, cos = sp.sin, sp.cos

# -- Sections 2-3: the point mass --------------------------------------------------------
SECTION_2_TRAJECTORY = sp.Eq(
    sp.Symbol("x(t)"),
    (x0 - delta_lo) * sp.cosh(t / alpha) + alpha * (v0 - (delta_hi - delta_lo) / T) * sp.sinh(t / alpha)
    + (delta_hi - delta_lo) / T * t + delta_lo,
)

POINT_MASS = {
    7: sp.Eq(delta, (x * (ydd + g) - y * xdd) / (ydd + g)),
    8: sp.Eq(delta, (x * g - y * xdd) / g),
    9: sp.Eq(sp.Symbol("f_y"), h_ref - y - yd + m * g),
    10: sp.Eq(m * ydd + yd + y, h_ref),
    12: sp.Eq(sp.Symbol("beta"), m * y / (h_ref - y - yd + m * g)),
    14: sp.Eq(delta, x + xd - v_ref_pm),
    16: sp.Eq(sp.Symbol("Vdot"), -2 / (m * y / (h_ref - y - yd + m * g)) * (xd - v_ref_pm) ** 2),
    18: sp.Eq(delta, 2 * x - x_ref_pm + xd),
}
# eq 13 reads beta xdd - x + delta = 0 with beta of eq 12
POINT_MASS[13] = sp.Eq(POINT_MASS[12].rhs * xdd - x + delta, 0)

# -- Section 4.1: the articulated leg ----------------------------------------------------
th1, th2, l_a, m_a, g_a = _art.theta1, _art.theta2, _art.l, _art.m, _art.g
tau1, tau2 = sp.symbols("tau1 tau2", real=True)
S = sin(th1) * cos(th2) - cos(th1) * sin(th2)
xa = l_a * (sin(th1) + sin(th2))
ya = l_a * (cos(th1) + cos(th2))

ARTICULATED = {
    19: sp.Eq(cos(th1) * xdd - sin(th1) * ydd - sin(th1) * g_a, tau1 / (m_a * l_a)),
    20: sp.Eq(cos(th2) * xdd - sin(th2) * ydd - sin(th2) * g_a, tau2 / (m_a * l_a)),
    21: sp.Eq(sp.Symbol("x_ZMP"), (x * (ydd + g_a) - y * xdd) / (ydd + g_a)),
    22: sp.Eq(sp.Symbol("x_ZMP"), (tau1 + tau2) * S * l_a / (cos(th2) * tau1 - cos(th1) * tau2)),
    # eq 24: (alpha, beta); eq 23 is alpha tau1 + beta tau2 = 0
    24: (S * l_a - delta * cos(th2), S * l_a - delta * cos(th1)),
    # eqs 25-26: tau1 = beta u, tau2 = -alpha u
    27: sp.Eq(m_a * l_a * xdd, -(xa + delta) * u),
    28: sp.Eq(m_a * l_a * ydd, -ya * u),
    29: sp.Eq(delta, x - K_PX * (x - X_REF) + K_VX * xd),
    30: sp.Eq(u, 1 / y * (K_PY * (y - Y_REF) + K_VY * yd - l_a * m_a * g_a)),
}

# -- Section 4.2: the prismatic leg ------------------------------------------------------
th, l_p, m_p, g_p = _pri.theta, _pri.l, _pri.m, _pri.g
tau, f = sp.symbols("tau f", real=True)

PRISMATIC = {
    31: sp.Eq(m_p * l_p * cos(th) * xdd - m_p * l_p * sin(th) * ydd - m_p * g_p * l_p * sin(th), tau),
    32: sp.Eq(m_p * sin(th) * xdd + m_p * cos(th) * ydd + m_p * g_p * cos(th), f),
    33: sp.Eq(delta * l_p * f * cos(th) + (l_p - delta * sin(th)) * tau, 0),
}

# Not in the transcription (it stops at eq 33): the prismatic leg's reduced dynamics as docs/ERRATA.md
# states them (its notes), m xdd = -(x - delta) u and m (ydd + g) = -y u.
PRISMATIC_REDUCED = (sp.Eq(m_p * xdd, -(x - delta) * u), sp.Eq(m_p * (ydd + g_p), -y * u))

PRINTED = {**POINT_MASS, **ARTICULATED, **PRISMATIC}

# The derived forms of the equations whose print slips (docs/ERRATA.md).
CORRECTED = {
    24: (S * l_a - delta * cos(th2), S * l_a + delta * cos(th1)),
    27: sp.Eq(m_a * l_a * xdd, -(xa - delta) * u),
    28: sp.Eq(m_a * l_a * (ydd + g_a), -ya * u),
    29: sp.Eq(delta, x + K_PX * (x - X_REF) + K_VX * (xd - V_REF)),
}
