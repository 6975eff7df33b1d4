"""The declared systems: every module in this package that defines ``GEOMETRY`` is one.

Dropping a file here is all it takes to add a model: :func:`geometries` finds it. A module
that fails to import, or declares nothing, is a :class:`GeometryError` naming the file."""
from __future__ import annotations

import importlib
import pkgutil
import traceback
from functools import lru_cache
from pathlib import Path

from ..geometry import GeometryError


def _located(path, exc):
    """A GeometryError "path:line: problem" for ``exc`` raised by the declaration file ``path``; it
    keeps ``filename``, ``lineno`` and ``msg`` (the problem alone) for tools that say where."""
    if isinstance(exc, SyntaxError):
        line, problem = exc.lineno, f"syntax error: {exc.msg}"
    else:
        frames = [f for f in traceback.extract_tb(exc.__traceback__) if Path(f.filename) == path]
        line = frames[-1].lineno if frames else 1
        problem = str(exc) if isinstance(exc, GeometryError) else f"{type(exc).__name__}: {exc}"
    error = GeometryError(f"{path}:{line}: {problem}")
    error.filename, error.lineno, error.msg = str(path), line, problem
    return error


@lru_cache(maxsize=None)
def geometries():
    """{name: declaration} of every module in derive/models/, in file-name order."""
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        path = Path(__path__[0], f"{info.name}.py")
        try:
            module = importlib.import_module(f"{__name__}.{info.name}")
        except Exception as exc:  # any failure of a declaration file is named with the file and line
            raise _located(path, exc) from exc
        declaration = getattr(module, "GEOMETRY", None)
        if declaration is None or not hasattr(declaration, "derive"):
            raise _located(path, GeometryError("declares no GEOMETRY (a LegGeometry or another declaration)"))
        if declaration.name in found:
            raise _located(path, GeometryError(f"a model named {declaration.name!r} is declared twice"))
        found[declaration.name] = declaration
    return found
