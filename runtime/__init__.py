"""zmpkit.runtime: the generated C, compiled, called from Python (numpy in, numpy out).

Imports neither sympy, casadi nor jinja2. Every generated function of a model is a method
of :func:`load`'s result, with the parameter vector ``p`` bound:

>>> from zmpkit import runtime
>>> leg = runtime.load("articulated")
>>> leg.zmp([0.3, -0.3], [0.0, 0.0], [0.1, -0.2])
"""
from __future__ import annotations

import hashlib
import json
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent
REBUILD = "pip install -e . (or, in a checkout, zmpkit regenerate)"

try:
    from . import _zmpkit
except ImportError as exc:  # pragma: no cover - exercised only on a broken install
    raise ImportError(f"zmpkit's compiled runtime is missing or broken ({exc}); rebuild it with: {REBUILD}") from exc


class StaleBuildError(RuntimeError):
    """The compiled library was built from another manifest than the one beside it."""


def _manifest_path():
    installed = _HERE / "manifest.json"  # a wheel install carries its own copy
    return installed if installed.is_file() else _HERE.parent / "generated" / "manifest.json"


@lru_cache(maxsize=None)
def _manifest_text():
    path = _manifest_path()
    text = path.read_text()
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    if digest != _zmpkit.DIGEST:
        raise StaleBuildError(
            f"the compiled runtime ({_zmpkit.__file__}) was built from another generated/ than {path} "
            f"(digest {_zmpkit.DIGEST}, manifest {digest}): rebuild it with: {REBUILD}"
        )
    return text


def manifest():
    """The manifest of the generated code, as a dict (a fresh copy)."""
    return json.loads(_manifest_text())


@lru_cache(maxsize=None)
def _models():
    return manifest()["models"]


def models():
    """Names of the compiled models."""
    return sorted(_models())


def library_path():
    """The compiled shared library of every generated function, plain C: load one with
    ``casadi.external(symbol, runtime.library_path())``."""
    found = sorted(_HERE.glob("libzmpkit*.so")) + sorted(_HERE.glob("libzmpkit*.pyd"))
    if not found:
        raise FileNotFoundError(f"no compiled libzmpkit beside {__file__}; rebuild it with: {REBUILD}")
    return str(found[0])


def _index():
    return {name: i for i, name in enumerate(_zmpkit.FUNCTIONS)}


def _bind(index, spec, p):
    """A function with the generated function's argument names, p bound, calling the C."""
    names = [port["name"] for port in spec["inputs"][:-1]]
    args = ", ".join(names)
    source = f"def {spec['name']}({args}):\n    return _call({index}, {args}{', ' if args else ''}_p)\n"
    namespace = {"_call": _zmpkit.call, "_p": p}
    exec(source, namespace)  # noqa: S102 - a fixed template over manifest names (identifiers)
    fn = namespace[spec["name"]]
    shapes = ", ".join(f"{port['name']}[{port['size']}]" for port in spec["inputs"][:-1])
    outs = ", ".join(f"{port['name']}[{port['size']}]" for port in spec["outputs"])
    fn.__doc__ = (f"{spec['doc']} (eq {spec['equations']}): ({shapes}) -> {outs}. "
                  f"Each input is one point (1-D) or a batch with a leading axis of N. C symbol {spec['symbol']}.")
    return fn


class Model:
    """A compiled model with its parameters bound: every generated function is a method."""

    def __init__(self, name, entry, values):
        self.name = name
        self._entry = entry
        self._p = np.ascontiguousarray(values, dtype=float)
        self._p.setflags(write=False)
        index = _index()
        self.functions = []
        for spec in entry["functions"]:
            if spec["symbol"] not in index:
                raise StaleBuildError(f"{spec['symbol']} is in the manifest but not compiled: rebuild with: {REBUILD}")
            setattr(self, spec["name"], _bind(index[spec["symbol"]], spec, self._p))
            self.functions.append(spec["name"])

    @property
    def parameters(self):
        """{name: value} of the bound parameters, in the generated order."""
        return {p["name"]: float(v) for p, v in zip(self._entry["parameters"], self._p)}

    @property
    def p(self):
        """The parameter vector in the generated order (read-only)."""
        return self._p

    @property
    def coordinates(self):
        return [c["name"] for c in self._entry["coordinates"]]

    def __repr__(self):
        params = ", ".join(f"{k}={v:g}" for k, v in self.parameters.items())
        return f"<zmpkit model {self.name} ({params})>"


def load(name, **overrides):
    """The compiled model ``name`` with the paper's parameters, any overridden by name."""
    entries = _models()
    if name not in entries:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(models())}")
    entry = entries[name]
    values = {p["name"]: p["value"] for p in entry["parameters"]}
    for key, value in overrides.items():
        if key not in values:
            raise ValueError(f"{name} has no parameter {key!r}; its parameters: {', '.join(values)}")
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise TypeError(f"parameter {key!r} must be a real number, got {type(value).__name__}")
        try:
            value = float(value)
        except OverflowError:
            raise ValueError(f"parameter {key!r} = {value:.3g} is too large for a float") from None
        if not math.isfinite(value):
            raise ValueError(f"parameter {key!r} must be finite, got {value}")
        values[key] = value
    for spec in entry["parameters"]:
        if spec.get("positive") and not values[spec["name"]] > 0:
            raise ValueError(f"parameter {spec['name']!r} ({spec['unit']}) must be positive, got {values[spec['name']]}")
    return Model(name, entry, [values[p["name"]] for p in entry["parameters"]])


def simulate(name="articulated", **options):
    """Closed-loop walking (or the point mass); see :mod:`zmpkit.runtime.walk`."""
    from .walk import simulate as _simulate
    return _simulate(name, **options)


def sweep(name="articulated", **options):
    """simulate over a grid of options and/or random samples, a summary row per run; see
    :mod:`zmpkit.runtime.sweeps`."""
    from .sweeps import sweep as _sweep
    return _sweep(name, **options)


__all__ = ["load", "models", "manifest", "library_path", "simulate", "sweep", "Model", "StaleBuildError"]
