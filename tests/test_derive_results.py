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
