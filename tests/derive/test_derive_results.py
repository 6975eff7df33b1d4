"""What ``zmpkit derive NAME`` prints: every declared model's results, each a SymPy object that
prints (the biped's constraint a . tau = c once raised ShapeError: a is a column)."""
import pytest
import sympy as sp

from support import kinds
from zmpkit import derive


@pytest.mark.parametrize("name", derive.models())
def test_every_result_of_every_model_is_an_expression(name):
    results = derive.model(name).results()
    assert results and len({title for title, _, _ in results}) == len(results)
    for title, _, expr in results:
        assert isinstance(expr, (sp.Basic, sp.MatrixBase)), title


@pytest.mark.parametrize("name", kinds.declared("biped"))
def test_biped_constraint_result_is_a_dot_tau_equals_c(name):
    system = derive.model(name)
    a, c = system.zmp_constraint
    eq = dict((title, expr) for title, _, expr in system.results())["ZMP constraint a . tau = c"]
    assert eq.rhs == c
    assert [sp.expand(eq.lhs.diff(t) - a[i]) for i, t in enumerate(system.torques)] == [0] * len(system.torques)


def test_each_result_is_printed_under_its_equations_or_as_derived():
    """``[eq N]`` for the paper's equations, a section as it is named, ``[derived]`` for a result the
    paper has no equation for; SymPy's plain text by default, LaTeX on request."""
    import re

    from zmpkit.derive import report
    assert re.findall(r"^\[([^\]]*)\] ", report.render("point_mass"), re.M) == [
        "eq 7", "eq 8", "Section 2", "eq 9", "eq 10", "eq 12", "eq 13", "eq 14", "eq 15", "eq 16", "eq 18"]
    text = report.render("articulated")
    assert text.startswith("[derived] trunk kinematics (x, y):\n    Matrix([\n[l*(sin(theta1) + sin(theta2))],")
    assert "\n[eq 19-20] inverse dynamics tau(q, dq, ddq):\n    Eq(Matrix([" in text
    latex = report.render("articulated", latex=True)
    assert latex.startswith("[derived] trunk kinematics (x, y):\n    \\left[\\begin{matrix}l \\left(\\sin{")


def test_a_result_is_shown_as_an_unevaluated_equation_even_when_its_sides_are_equal():
    """``equation`` never asks SymPy whether the sides are equal (slow on the bipeds' long entries,
    and an identity would print as True)."""
    from zmpkit.derive.spec import equation

    a = sp.Symbol("a")
    shown = equation(a, a)
    assert isinstance(shown, sp.Equality) and shown.args == (a, a)


# What `zmpkit derive NAME` prints for a leg: each title, and under it the paper's equations as the
# declaration labels them (eqs 19-26 for the articulated leg, 31-33 for the prismatic one).
LEG_TITLES = [
    "trunk kinematics (x, y)", "Lagrangian L = T - V", "inverse dynamics tau(q, dq, ddq)",
    "forward dynamics ddq(q, dq, tau)", "ZMP of the motion", "ZMP of the torques",
    "ZMP constraint a(q, delta) . tau = 0", "input map tau = b(q, delta) u",
    "reduced trunk dynamics (xdd, ydd)(q, delta, u)", "vertical scale c in c (ydd + g) = -(y + h) u",
    "feedback law: delta", "feedback law: u",
]


KEYS = {"inverse dynamics tau(q, dq, ddq)": "dynamics", "forward dynamics ddq(q, dq, tau)": "dynamics",
        "ZMP of the torques": "zmp", "ZMP constraint a(q, delta) . tau = 0": "constraint",
        "input map tau = b(q, delta) u": "input_map", "reduced trunk dynamics (xdd, ydd)(q, delta, u)":
        "reduced_dynamics", "vertical scale c in c (ydd + g) = -(y + h) u": "reduced_dynamics",
        "feedback law: delta": "control", "feedback law: u": "control"}


@pytest.mark.parametrize("name", kinds.declared("leg"))
def test_derive_prints_each_leg_result_under_its_title_and_equations(name):
    """Each leg result is printed under its own title with the equation label its declaration gives ("derived"
    where it gives none, as a new geometry's file may) and the matching expression."""
    leg = derive.model(name)
    results = leg.results()
    assert [title for title, _, _ in results] == LEG_TITLES
    labels = {title: label for title, label, _ in results}
    for title, key in KEYS.items():
        assert labels[title] == leg.geometry.equations.get(key, "derived"), title
    assert labels["ZMP of the motion"] == "21"
    # every equation the declaration labels is printed under some result
    assert set(leg.geometry.equations) <= set(KEYS.values())
    exprs = {title: expr for title, _, expr in results}
    tau = sp.Matrix(leg.torques)
    assert exprs["input map tau = b(q, delta) u"] == sp.Eq(tau, leg.input_map * leg.u)
    assert exprs["feedback law: delta"] == sp.Eq(leg.delta, leg.control.delta)
    # the trunk's accelerations printed as the real symbols xdd, ydd
    xdd, ydd = sp.symbols("xdd ydd", real=True)
    assert exprs["reduced trunk dynamics (xdd, ydd)(q, delta, u)"] == sp.Eq(sp.Matrix([xdd, ydd]), leg.reduced_dynamics)
    assert exprs["ZMP constraint a(q, delta) . tau = 0"] == sp.Eq((leg.zmp_constraint * tau)[0], 0)


BIPED_TITLES = [
    "trunk (hip) kinematics (x, y)", "swing foot (x, y)", "mass matrix M(q)", "bias b(q, dq): tau = M ddq + b",
    "ZMP of the motion, every body", "ZMP constraint a . tau = c", "vertical scale c of the massless model",
]


BIPED_KEYS = {"mass matrix M(q)": "dynamics", "bias b(q, dq): tau = M ddq + b": "dynamics",
              "ZMP constraint a . tau = c": "constraint", "vertical scale c of the massless model": "control"}


@pytest.mark.parametrize("name", kinds.declared("biped"))
def test_derive_prints_each_biped_result_under_its_title_and_equations(name):
    """Each result under its title, labelled by the equations its declaration names ("derived"
    where it names none), the ZMP of the motion by eq 21, the kinematics by none."""
    import dataclasses

    from zmpkit.derive.biped import Biped

    biped = derive.model(name)
    results = biped.results()
    assert [title for title, _, _ in results] == BIPED_TITLES
    expected = {title: biped.geometry.equations[key] for title, key in BIPED_KEYS.items()}
    labels = {title: label for title, label, _ in results}
    assert labels == {**expected, BIPED_TITLES[0]: "", BIPED_TITLES[1]: "", "ZMP of the motion, every body": "21"}
    exprs = {title: expr for title, _, expr in results}
    assert exprs[BIPED_TITLES[0]] == sp.Matrix(biped.trunk) and exprs[BIPED_TITLES[1]] == sp.Matrix(biped.swing_foot)
    assert exprs["mass matrix M(q)"] == biped.mass_matrix and exprs["bias b(q, dq): tau = M ddq + b"] == biped.bias
    assert exprs["ZMP of the motion, every body"] == sp.Eq(biped.delta, biped.zmp_motion, evaluate=False)
    assert exprs["vertical scale c of the massless model"] == biped.vertical_scale
    unlabelled = Biped(dataclasses.replace(biped.geometry, equations={})).results()
    assert {title: label for title, label, _ in unlabelled} == {**{t: "derived" for t in BIPED_KEYS}, BIPED_TITLES[0]: "",
                                                               BIPED_TITLES[1]: "", "ZMP of the motion, every body": "21"}


def test_derive_prints_each_point_mass_result_under_its_title_and_equation():
    """Each point-mass result is printed under its own title and the paper's equation number, in the paper's order."""
    results = derive.model("point_mass").results()
    assert [(title, eqs) for title, eqs, _ in results] == [
        ("ZMP of the point mass", "7"), ("ZMP at constant height", "8"),
        ("x(t) for a ZMP ramp, alpha = sqrt(y/g)", "Section 2"), ("vertical law f_y", "9"),
        ("vertical closed loop (= 0)", "10"), ("beta", "12"), ("horizontal dynamics (= 0)", "13"),
        ("velocity law delta", "14"), ("Lyapunov function V", "15"), ("dV/dt along eqs 13-14", "16"),
        ("regulation law delta", "18")]
    trajectory = results[2][2]
    assert str(trajectory.lhs) == "x(t)"  # the unknown function of Section 2 is x
