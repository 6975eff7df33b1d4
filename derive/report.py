"""Every derived result of a model as (title, paper equations, expression): what
``zmpkit derive NAME`` prints."""
import sympy as sp

from . import model


def results(name):
    """The labelled results of the system ``name`` (see its ``results()``)."""
    return model(name).results()


def render(name, latex=False):
    lines = []
    for title, eqs, expr in results(name):
        label = f"eq {eqs}" if eqs and eqs[0].isdigit() else (eqs or "derived")
        text = sp.latex(expr) if latex else sp.sstr(expr)
        lines.append(f"[{label}] {title}:\n    {text}")
    return "\n".join(lines)
