"""Every derived result of a model as (title, paper equations, expression): what
``zmpkit derive NAME`` prints; each has a short name from its title (:func:`result_name`), which
``--only`` selects.

In LaTeX a time derivative is written as the paper writes it: the derivation's velocity and
acceleration symbols (``dtheta1``, ``ddtheta1`` of leg.py and biped.py, ``xd``, ``xdd`` of the trunk
and the point mass, a ``_ref`` or ``_est`` after them) become ``\\dot{\\theta}_{1}``,
``\\ddot{\\theta}_{1}``, ``\\dot{x}``, ``\\ddot{x}``."""
import re

import sympy as sp

from . import model

TRUNK = ("x", "y")  # the trunk's (and the point mass's) coordinates, whose rates are xd, xdd (leg.py, pointmass.py)


def results(name):
    """The labelled results of the system ``name`` (see its ``results()``)."""
    return model(name).results()


def result_name(title):
    """A result's short name, from its title: lower case, what is in parentheses and after an "="
    dropped, words joined by "_" ("feedback law: delta" -> feedback_law_delta)."""
    return re.sub(r"[^a-z0-9]+", "_", re.sub(r"\([^)]*\)|=.*$", "", title.lower())).strip("_")


def dotted_name(name, bases):
    """The sympy name that LaTeX-prints symbol ``name`` dotted, if it is a rate of one of ``bases``
    (coordinate names): dtheta1 -> thetadot1 (\\dot{\\theta}_{1}), ddtheta1_est -> thetaddot1_est,
    xdd -> xddot; else None."""
    stem, sep, rest = name.partition("_")
    for k, mark in ((2, "ddot"), (1, "dot")):
        d = "d" * k
        base = stem[k:] if stem.startswith(d) and stem[k:] in bases else (
            stem[:-k] if stem.endswith(d) and stem[:-k] in bases else None)
        if base is not None:
            letters = base.rstrip("0123456789")
            return letters + mark + base[len(letters):] + sep + rest
    return None


def _latex(expr, bases):
    names = {}
    for s in getattr(expr, "free_symbols", ()):
        dotted = dotted_name(s.name, bases)
        if dotted is not None:
            names[s] = sp.latex(sp.Symbol(dotted))
    return sp.latex(expr, symbol_names=names)


def render(name, latex=False, only=None):
    """The results of ``name``, each "[eq N] title:" then its expression (plain, or LaTeX with
    dotted derivatives); ``only``: the result of that name alone (or those whose names begin with
    it), a name no result has refused in one line listing the names."""
    labelled = [(result_name(title), title, eqs, expr) for title, eqs, expr in results(name)]
    if only is not None:
        chosen = [r for r in labelled if r[0] == only] or [r for r in labelled if r[0].startswith(only)]
        if not chosen:
            raise ValueError(f"--only {only!r}: {name} has no result of that name; its results: "
                             f"{', '.join(r[0] for r in labelled)}")
        labelled = chosen
    bases = {str(q) for q in getattr(model(name), "coordinates", ())} | set(TRUNK)
    lines = []
    for _, title, eqs, expr in labelled:
        label = f"eq {eqs}" if eqs and eqs[0].isdigit() else (eqs or "derived")
        text = _latex(expr, bases) if latex else sp.sstr(expr)
        lines.append(f"[{label}] {title}:\n    {text}")
    return "\n".join(lines)
