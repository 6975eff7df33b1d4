"""The declared systems: every module in this package that defines ``GEOMETRY`` is one.

Dropping a file here is all it takes to add a model: :func:`geometries` finds it. A module
that fails to import, or declares nothing, is a :class:`GeometryError` naming the file."""
from __future__ import annotations

import importlib
import pkgutil
from functools import lru_cache
from pathlib import Path

from ..geometry import GeometryError


@lru_cache(maxsize=None)
def geometries():
    """{name: declaration} of every module in derive/models/, in file-name order."""
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        path = Path(__path__[0], f"{info.name}.py")
        try:
            module = importlib.import_module(f"{__name__}.{info.name}")
        except GeometryError as exc:
            raise GeometryError(f"{path}: {exc}") from exc
        except SyntaxError as exc:
            raise GeometryError(f"{path}:{exc.lineno}: syntax error: {exc.msg}") from exc
        except Exception as exc:  # any failure of a declaration file is named with the file
            raise GeometryError(f"{path}: {type(exc).__name__}: {exc}") from exc
        declaration = getattr(module, "GEOMETRY", None)
        if declaration is None or not hasattr(declaration, "derive"):
            raise GeometryError(f"{path}: declares no GEOMETRY (a LegGeometry or another declaration)")
        if declaration.name in found:
            raise GeometryError(f"{path}: a model named {declaration.name!r} is declared twice")
        found[declaration.name] = declaration
    return found
