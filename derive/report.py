"""Every derived result of a model as (title, paper equations, expression): what
``zmpkit derive NAME`` prints."""
import sympy as sp

from . import model, models, point_mass


def _leg_results(leg):
    eqs = leg.geometry.equations
    tau = sp.Matrix(leg.torques)
    acc = sp.Matrix(sp.symbols("xdd ydd", real=True))
    law = leg.control
    return [
        ("trunk kinematics (x, y)", "", leg.trunk),
        ("Lagrangian L = T - V", "", leg.lagrangian),
        ("inverse dynamics tau(q, dq, ddq)", eqs["dynamics"], sp.Eq(tau, leg.inverse_dynamics)),
        ("forward dynamics ddq(q, dq, tau)", eqs["dynamics"], sp.Eq(sp.Matrix(leg.accelerations), leg.forward_dynamics)),
        ("ZMP of the motion", "21", sp.Eq(leg.delta, leg.zmp_motion)),
        ("ZMP of the torques", eqs["zmp"], sp.Eq(leg.delta, leg.zmp)),
        ("ZMP constraint a(q, delta) . tau = 0", eqs["constraint"], sp.Eq((leg.zmp_constraint * tau)[0], 0)),
        ("input map tau = b(q, delta) u", eqs["input_map"], sp.Eq(tau, leg.input_map * leg.u)),
        ("reduced trunk dynamics (xdd, ydd)(q, delta, u)", eqs["reduced_dynamics"], sp.Eq(acc, leg.reduced_dynamics)),
        ("vertical scale c in c (ydd + g) = -y u", eqs["reduced_dynamics"], leg.vertical_scale),
        ("feedback law: delta", eqs["control"], sp.Eq(leg.delta, law.delta)),
        ("feedback law: u", eqs["control"], sp.Eq(leg.u, law.u)),
    ]


def _point_mass_results(pm):
    from .pointmass import delta, t
    return [
        ("ZMP of the point mass", "7", sp.Eq(delta, pm.zmp)),
        ("ZMP at constant height", "8", sp.Eq(delta, pm.zmp_constant_height)),
        ("x(t) for a ZMP ramp, alpha = sqrt(y/g)", "Section 2", sp.Eq(sp.Function("x")(t), pm.trajectory)),
        ("vertical law f_y", "9", pm.vertical_law),
        ("vertical closed loop (= 0)", "10", pm.vertical_closed_loop),
        ("beta", "12", pm.beta),
        ("horizontal dynamics (= 0)", "13", pm.horizontal_dynamics),
        ("velocity law delta", "14", pm.velocity_law),
        ("Lyapunov function V", "15", pm.lyapunov),
        ("dV/dt along eqs 13-14", "16", pm.lyapunov_rate),
        ("regulation law delta", "18", pm.regulation_law),
    ]


def results(name):
    """The labelled results of ``name`` (a leg geometry or ``point_mass``)."""
    if name == "point_mass":
        return _point_mass_results(point_mass())
    if name not in models():
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(models() + ['point_mass'])}")
    return _leg_results(model(name))


def render(name, latex=False):
    lines = []
    for title, eqs, expr in results(name):
        label = f"eq {eqs}" if eqs and eqs[0].isdigit() else (eqs or "derived")
        text = sp.latex(expr) if latex else sp.sstr(expr)
        lines.append(f"[{label}] {title}:\n    {text}")
    return "\n".join(lines)
