"""What ``zmpkit derive NAME`` prints: every declared model's results, each a SymPy object that
prints (the biped's constraint a . tau = c once raised ShapeError: a is a column)."""
import pytest
import sympy as sp

from zmpkit import derive


@pytest.mark.parametrize("name", derive.models())
def test_every_result_of_every_model_is_an_expression(name):
    results = derive.model(name).results()
    assert results and len({title for title, _, _ in results}) == len(results)
    for title, _, expr in results:
        assert isinstance(expr, (sp.Basic, sp.MatrixBase)), title


@pytest.mark.parametrize("name", [n for n in derive.models() if derive.model(n).rollout == "biped"])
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
