"""The site's API pages and how it reads the docstrings.

``modules()`` is the one list of documented modules (the API pages, the equations page). The API
pages, one ``automodule`` per module, are written at ``builder-inited`` into ``_api/`` (not in
git), from that list: autosummary's recursion would miss ``zmpkit.derive.models``, which
``zmpkit.derive.models()`` (a function) shadows as an attribute; its page is unindexed.

The docstrings are plain text with ````literals```` and ``>>>`` examples, not reST: their ``*``
and ``|`` are products, unpacking, globs and absolute values (``|det J|``), never emphasis or
substitutions (no docstring uses either). ``plain_text`` escapes them before docutils reads them,
so that ``sphinx -W`` does not fail on a docstring's ``|v|^2``, and no docstring needs editing.
"""
from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path

PACKAGES = ("zmpkit.runtime", "zmpkit.derive")
SKIPPED = ("zmpkit.runtime._", "zmpkit.runtime.libzmpkit")  # the compiled binding, as tests/docs/test_docs.py
API = "_api"


def modules():
    """Every module of the two packages (tests/docs/test_docs.py walks the same), sorted."""
    names = []
    for name in PACKAGES:
        package = importlib.import_module(name)
        names.append(name)
        names += [info.name for info in pkgutil.walk_packages(package.__path__, name + ".")
                  if not info.name.startswith(SKIPPED)]
    return sorted(set(names))


def _shadowed(name):
    """Whether the package above module ``name`` has an attribute of that name that is not the
    module (``zmpkit.derive.models``, the function, over the package of declarations): one of the
    two must go unindexed, and the function is the one the README and the parent's page describe."""
    parent, _, leaf = name.rpartition(".")
    module = importlib.import_module(name)
    return bool(parent) and getattr(importlib.import_module(parent), leaf, module) is not module


def write_api_pages(app):
    """``_api/MODULE.rst`` for each module (rewritten only when it changes, so rebuilds stay
    incremental), and stale pages of modules that are gone removed."""
    folder = Path(app.srcdir) / API
    folder.mkdir(exist_ok=True)
    wanted = {}
    for name in modules():
        options = "   :members:\n"
        if _shadowed(name):  # the parent's page documents the attribute under this name already
            options += "   :no-index:\n"
        wanted[f"{name}.rst"] = f"{name}\n{'=' * len(name)}\n\n.. automodule:: {name}\n{options}"
    for path in folder.glob("*.rst"):
        if path.name not in wanted:
            path.unlink()
    for filename, text in wanted.items():
        path = folder / filename
        if not path.exists() or path.read_text() != text:
            path.write_text(text)


def _escaped(line, in_literal):
    """``line`` with ``*`` and ``|`` escaped outside ````literals```` (which may span lines: a
    literal open at the line's start is ``in_literal``), and whether one is open at its end."""
    parts = line.split("``")
    for k in range(len(parts)):
        inside = in_literal if k % 2 == 0 else not in_literal
        if not inside:
            parts[k] = re.sub(r"([*|])", r"\\\1", parts[k])
    return "``".join(parts), in_literal if len(parts) % 2 else not in_literal


def plain_text(app, what, name, obj, options, lines):
    """autodoc-process-docstring: escape ``*`` and ``|`` in prose lines, not in ``>>>`` examples
    (doctest blocks run to the next blank line) nor in ``::`` literal blocks."""
    doctest = in_literal = False
    literal_indent = None  # the indent of the line ending "::" while its literal block lasts
    for i, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if not stripped:
            doctest = in_literal = False  # an inline literal ends with its paragraph
            continue
        if literal_indent is not None:
            if indent > literal_indent:
                continue
            literal_indent = None
        if stripped.startswith(">>>"):
            doctest = True
        if doctest:
            continue
        lines[i], in_literal = _escaped(line, in_literal)
        if stripped.endswith("::"):
            literal_indent = indent


def setup(app):
    app.connect("builder-inited", write_api_pages)
    app.connect("autodoc-process-docstring", plain_text)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
