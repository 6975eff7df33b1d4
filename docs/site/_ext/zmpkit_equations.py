"""The paper's equations, cross-referenced to the code that implements them, read from the docstrings.

``citations()`` scans the docstring of every module of zmpkit.derive and zmpkit.runtime, and of
each class, function, method and property defined in them, for "eq 22", "eqs 19-20, 31-32" or
"eqs 7, 21-22" (a range stands for every number in it). The ``equation-index`` directive (the
site's equations page) lists each equation number with a link to each object citing it: nothing on
that page is typed by hand. A link that does not resolve (an object the API pages do not document)
is a build warning, so ``sphinx -W`` fails rather than print a dead link. An object that the API
pages leave out (a private name, or a public one outside its module's ``__all__``) is linked
through its module, its name beside it.
"""
from __future__ import annotations

import importlib
import inspect
import re
from collections import defaultdict
from functools import cached_property

from docutils import nodes
from sphinx import addnodes
from sphinx.util.docutils import SphinxDirective

from zmpkit_site import modules

# "eq 22", "eqs 19-20, 31-32", "Eqs. 7, 21-22": a number or a range, then more after commas
CITATION = re.compile(r"\beqs?\.?\s+(\d+(?:\s*[-\u2013]\s*\d+)?(?:\s*,\s*\d+(?:\s*[-\u2013]\s*\d+)?)*)\b",
                      re.IGNORECASE)


def numbers(text):
    """The equation numbers ``text`` cites, in order of first citation (ranges expanded)."""
    found = []
    for match in CITATION.finditer(text or ""):
        for part in match.group(1).split(","):
            ends = [int(n) for n in re.split(r"[-\u2013]", part)]
            lo, hi = ends[0], ends[-1]
            for n in range(lo, hi + 1) if lo <= hi else (lo,):
                if n not in found:
                    found.append(n)
    return found


def _documented(module, name):
    """Whether autodoc's ``:members:`` documents ``module.name``: public, and in ``__all__`` if there is one."""
    public = getattr(module, "__all__", None)
    return not name.startswith("_") and (public is None or name in public)


def _members(module):
    """(role, name, docstring) of each class, function, method and property defined in ``module``."""
    for name, obj in vars(module).items():
        if getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(inspect.unwrap(obj)):  # lru_cache'd ones too
            yield "func", name, obj.__doc__, _documented(module, name)
        elif inspect.isclass(obj):
            cls_documented = _documented(module, name)
            yield "class", name, obj.__doc__, cls_documented
            for attr, member in vars(obj).items():
                doc = getattr(member, "__doc__", None)
                if isinstance(member, (property, cached_property)):
                    role = "attr"
                elif inspect.isfunction(inspect.unwrap(member)) or isinstance(member, (staticmethod, classmethod)):
                    role = "meth"
                else:
                    continue
                yield role, f"{name}.{attr}", doc, cls_documented and not attr.startswith("_")


def citations():
    """{equation number: [(role, target, module, documented), ...]}, the module first, then its
    objects in the order they are defined."""
    index = defaultdict(list)
    for modname in modules():
        module = importlib.import_module(modname)
        cited = [("mod", modname, True, module.__doc__)]
        cited += [(role, f"{modname}.{name}", documented, doc) for role, name, doc, documented in _members(module)]
        for role, target, documented, doc in cited:
            for n in numbers(inspect.cleandoc(doc) if doc else ""):
                index[n].append((role, target, modname, documented))
    return dict(sorted(index.items()))


def _xref(role, target):
    """A cross-reference to ``target`` that warns when it does not resolve (``refwarn``), nitpicky or not."""
    literal = nodes.literal(target, target, classes=["xref", "py", f"py-{role}"])
    return addnodes.pending_xref("", literal, refdomain="py", reftype=role, reftarget=target,
                                 refexplicit=False, refwarn=True)


class EquationIndex(SphinxDirective):
    """``equation-index``: a definition list, one item per equation number, linking what cites it."""

    def run(self):
        listing = nodes.definition_list(classes=["zmpkit-equations"])
        for number, cited in citations().items():
            item = nodes.definition_list_item()
            item += nodes.term(f"eq {number}", f"eq {number}", ids=[f"eq-{number}"])
            para = nodes.paragraph()
            for k, (role, target, module, documented) in enumerate(cited):
                if k:
                    para += nodes.Text(", ")
                if documented:
                    para += _xref(role, target)
                else:  # left out of the API pages: its module, and its name
                    shown = target[len(module) + 1:]
                    para += _xref("mod", module)
                    para += nodes.Text(" (")
                    para += nodes.literal(shown, shown)
                    para += nodes.Text(")")
            item += nodes.definition("", para)
            listing += item
        for modname in modules():  # rebuild this page when any docstring may have changed
            self.env.note_dependency(importlib.import_module(modname).__file__)
        return [listing]


def setup(app):
    app.add_directive("equation-index", EquationIndex)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
