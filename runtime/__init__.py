"""zmpkit.runtime: the generated C, compiled, called from Python (numpy in, numpy out).

Imports neither sympy, casadi nor jinja2. Every generated function of a model is a method
of :func:`load`'s result, with the parameter vector ``p`` bound:

>>> from zmpkit import runtime
>>> leg = runtime.load("articulated")
>>> leg
<zmpkit model articulated (m=1.54, l=0.138, g=9.81, I_trunk=0.00256667)>
>>> round(leg.zmp([0.3, -0.3], [0.0, 0.0], [0.1, -0.2]), 6)     # eq 22 at one point: a float
-0.027188
>>> leg.zmp([[0.3, -0.3]] * 3, [0.0, 0.0], [0.1, -0.2]).shape    # a leading axis of N: a batch
(3,)
"""
from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np

PACKAGE_FOLDER = Path(__file__).resolve().parent  # where the binding, libzmpkit and the manifest are looked for
REBUILD = "zmpkit regenerate (in a checkout installed with pip install -e .), or reinstall: pip install ."
_DIGEST_SYMBOL = "zmpkit_build_digest"  # compiled in by setup.py (BuildExtWithDigest)

from . import sources

try:
    from . import _zmpkit
except ImportError as exc:  # pragma: no cover - exercised only on a broken install
    raise ImportError(f"zmpkit's compiled runtime is missing or broken ({exc}); rebuild it with: {REBUILD}") from exc


class StaleBuildError(RuntimeError):
    """The compiled library was built from another generated/ than the manifest beside it."""


def manifest_path():
    """The manifest in this package: a copy in a wheel, a link to generated/ in an in-place build."""
    return PACKAGE_FOLDER / "manifest.json"


def compiled_digest(binary):
    """The digest of the manifest that ``binary`` was built from (setup.py compiles it in)."""
    import ctypes

    try:
        return ctypes.string_at(ctypes.addressof(ctypes.c_char.in_dll(ctypes.CDLL(str(binary)), _DIGEST_SYMBOL))).decode()
    except (OSError, ValueError) as exc:
        raise StaleBuildError(f"{binary} records no build digest ({exc}): it predates this runtime; "
                              f"rebuild it with: {REBUILD}") from exc


def _digest(text):
    return sources.digest(text.encode())


def check_built_from(binary, text):
    """Raise StaleBuildError unless the compiled ``binary`` (the binding or libzmpkit) was built from
    the manifest whose text is ``text``: the digest setup.py compiled in against ``text``'s own."""
    digest = _digest(text)
    built = compiled_digest(binary)
    if built != digest:
        raise StaleBuildError(
            f"the compiled runtime {binary} was built from another generated/ than {manifest_path()} "
            f"(built {built}, manifest {digest}): rebuild it with: {REBUILD}"
        )


@lru_cache(maxsize=None)
def _read_manifest():
    path = manifest_path()
    try:
        return path.read_text()
    except OSError as exc:
        raise StaleBuildError(f"cannot read the runtime's manifest {path} ({exc.strerror or exc}): "
                              f"rebuild it with: {REBUILD}") from exc


def checkout_generated():
    """The checkout's generated/ that an in-place (editable) build compiled, or None (a wheel): the
    folder the package's manifest links to, else a generated/ beside the package with a manifest."""
    link = manifest_path()
    if link.is_symlink():
        return link.resolve().parent
    folder = PACKAGE_FOLDER.parent / "generated"
    return folder if (folder / sources.MANIFEST).is_file() else None


def check_sources(text, folder):
    """``folder`` (a checkout's generated/) is what the runtime was built from: its manifest is
    ``text`` and every file matches the digest ``text`` records for it. setup.py compiles only a
    generated/ that matches its manifest, and compiles the manifest's digest in (checked by
    check_built_from), so a file that differs now was changed after the build: StaleBuildError names
    the first (and counts the rest)."""
    import json

    folder = Path(folder)
    recorded = json.loads(text).get("sources")
    if recorded is None:
        raise StaleBuildError(f"the runtime's manifest records no file digests (an older zmpkit regenerate wrote it): "
                              f"rebuild it with: {REBUILD}")
    try:
        problems = sources.differences(folder, recorded)
        if (folder / sources.MANIFEST).read_bytes() != text.encode():
            problems.insert(0, f"{sources.MANIFEST} differs from the runtime's manifest")
    except OSError as exc:
        problems = [f"{exc.filename or folder} cannot be read ({exc.strerror or exc})"]
    if problems:
        name, _, what = problems[0].partition(" ")
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise StaleBuildError(f"{folder / name} {what}{more}: generated/ changed after the runtime was built from it "
                              f"(never edit generated/); rebuild it with: {REBUILD}")


@lru_cache(maxsize=None)
def manifest_text():
    """The manifest, once checked to be the one the binding was built from, and, in a checkout,
    generated/ to be what it was built from."""
    text = _read_manifest()
    check_built_from(_zmpkit.__file__, text)
    folder = checkout_generated()
    if folder is not None:
        check_sources(text, folder)
    return text


def manifest():
    """The manifest of the generated code, as a dict (a fresh copy)."""
    import json

    return json.loads(manifest_text())


def digest():
    """The digest of the generated code this runtime runs (its manifest's sha256, 16 hex digits),
    the one compiled into the binding."""
    return _digest(manifest_text())


@lru_cache(maxsize=None)
def model_entries():
    """{name: manifest entry} of the compiled models, read once (cached: read only, never edit it)."""
    return manifest()["models"]


def models():
    """Names of the compiled models."""
    return sorted(model_entries())


def library_path():
    """The compiled shared library of every generated function, plain C: load one with
    ``casadi.external(symbol, runtime.library_path())``. Checked to be built from the manifest."""
    found = sorted(PACKAGE_FOLDER.glob("libzmpkit*.so")) + sorted(PACKAGE_FOLDER.glob("libzmpkit*.pyd"))
    if not found:
        raise FileNotFoundError(f"no compiled libzmpkit beside {__file__}; rebuild it with: {REBUILD}")
    check_built_from(found[0], _read_manifest())
    return str(found[0])


def _index():
    return {name: i for i, name in enumerate(_zmpkit.FUNCTIONS)}


def real_inputs(fn, names, values):
    """Called while handling the TypeError of a compiled call that refused ``values`` (the inputs of
    ``fn``, named ``names``): those values with each real array (or numpy scalar) of a dtype that
    numpy cannot cast to float64 safely, long double, converted to float64; when there is none, the
    compiled call's own error is raised again. The binding
    converts every safe cast itself (generated/zmpkit_module.c, zk_as_array) and refuses the rest
    with numpy's bare cast error; the runtime promises any real dtype (docs/RUNTIME.md). A value
    finite before and not after the conversion (beyond float64's range) is a ValueError naming it."""
    converted, changed = [], False
    for name, value in zip(names, values):
        if isinstance(value, (list, tuple)):  # of long double scalars, say
            try:
                value = np.asarray(value)
            except (TypeError, ValueError):  # ragged: the binding names it
                pass
        dtype = getattr(value, "dtype", None)
        if (dtype is not None and dtype.kind == "f" and not np.can_cast(dtype, np.float64)
                and not isinstance(value, np.ma.MaskedArray)):  # a masked array: the binding refuses it
            wide = np.asarray(value)
            with np.errstate(over="ignore"):
                value = wide.astype(np.float64)
            lost = np.flatnonzero(np.isfinite(wide) & ~np.isfinite(value))
            if len(lost):
                raise ValueError(f"{fn}: argument {name!r} has a value beyond float64's range at flat index "
                                 f"{lost[0]} ({wide.flat[lost[0]]!s})")  # !s: format() goes through float
            changed = True
        converted.append(value)
    if not changed:
        raise  # noqa: PLE0704 - the compiled call's TypeError, being handled by the caller
    return converted


@lru_cache(maxsize=None)
def _binding_code(index, name, args):
    """The compiled definition of a binding (compiled once: every load of a model re-binds its p).
    The C converts its inputs; only when it refuses a type are long doubles converted here (no cost
    to a call that passes)."""
    values = f"({args},)" if args else "()"
    source = (f"def {name}({args}):\n"
              f"    try:\n"
              f"        return _call({index}, {args}{', ' if args else ''}_p)\n"
              f"    except TypeError:\n"
              f"        return _call({index}, *_real({values}), _p)\n")
    return compile(source, f"<zmpkit binding {name}>", "exec")


def _bind(index, spec, p):
    """A function with the generated function's argument names, p bound, calling the C."""
    names = [port["name"] for port in spec["inputs"][:-1]]
    args = ", ".join(names)
    namespace = {"_call": _zmpkit.call, "_p": p, "_real": lambda values: real_inputs(spec["symbol"], names, values)}
    exec(_binding_code(index, spec["name"], args), namespace)  # noqa: S102 - a fixed template over manifest names
    fn = namespace[spec["name"]]
    shapes = ", ".join(f"{port['name']}[{port['size']}]" for port in spec["inputs"][:-1])
    outs = ", ".join(f"{port['name']}[{port['size']}]" for port in spec["outputs"])
    fn.__doc__ = (f"{spec['doc']} (eq {spec['equations']}): ({shapes}) -> {outs}. "
                  f"Each input is one point (1-D) or a batch with a leading axis of N. C symbol {spec['symbol']}.")
    return fn


def frozen(values):
    """``values`` as a float64 array that nothing can change: its memory is an immutable bytes
    object, so numpy refuses ``setflags(write=True)`` (an array owning its memory could be unlocked,
    and the compiled calls, which read this array, would compute with a value never checked)."""
    data = np.ascontiguousarray(values, dtype=float)
    return np.frombuffer(data.tobytes(), dtype=float).reshape(data.shape)


class Model:
    """A compiled model with its parameters bound: every generated function is a method."""

    def __init__(self, name, entry, values):
        self.name = name
        self._entry = entry
        self._p = frozen(values)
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
        """The parameter vector in the generated order (read-only, and it cannot be made writable:
        see :func:`frozen`)."""
        return self._p

    @property
    def coordinates(self):
        return [c["name"] for c in self._entry["coordinates"]]

    @property
    def limits(self):
        """{coordinate: (low, high)} of the declared ranges (infinite where unbounded)."""
        return {c["name"]: tuple(c["limits"]) if c["limits"] else (-math.inf, math.inf)
                for c in self._entry["coordinates"]}

    @property
    def parameter_text(self):
        """The bound parameters as ``m=1.54, l=0.138, g=9.81`` (as its repr and its errors name them)."""
        return ", ".join(f"{k}={v:g}" for k, v in self.parameters.items())

    def __repr__(self):
        return f"<zmpkit model {self.name} ({self.parameter_text})>"


def load(name, **overrides):
    """The compiled model ``name`` with the paper's parameters, any overridden by name."""
    entries = model_entries()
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
            raise ValueError(f"parameter {key!r} is too large for a float ({len(str(value))} digits)") from None
        if not math.isfinite(value):
            raise ValueError(f"parameter {key!r} must be finite, got {value}")
        values[key] = value
    for spec in entry["parameters"]:
        value, bound = values[spec["name"]], spec["bound"]
        if (bound == "positive" and not value > 0) or (bound == "nonnegative" and not value >= 0):
            raise ValueError(f"parameter {spec['name']!r} ({spec['unit']}) must be {bound}, got {value}")
    return Model(name, entry, [values[p["name"]] for p in entry["parameters"]])


DEFAULT_MODEL = "articulated"  # the model every entry point runs when none is named: simulate, sweep, MuJoCo, the CLI


def simulate(name=DEFAULT_MODEL, **options):
    """Closed-loop walking (or the point mass); see :mod:`zmpkit.runtime.walk`."""
    from .walk import simulate as _simulate
    return _simulate(name, **options)


def sweep(name=DEFAULT_MODEL, **options):
    """simulate over a grid of options and/or random samples, a summary row per run; see
    :mod:`zmpkit.runtime.sweeps`."""
    from .sweeps import sweep as _sweep
    return _sweep(name, **options)


def robustness(name, **options):
    """A biped walked in MuJoCo over the robustness grid of perturbed plants, a row a case; see
    :mod:`zmpkit.runtime.robustness_run`."""
    from .robustness_run import robustness as _robustness
    return _robustness(name, **options)


def __getattr__(name):
    """``runtime.mujoco`` and ``runtime.sweeps`` on first use (the mujoco package itself only loads when
    a MuJoCo function runs)."""
    if name in ("mujoco", "sweeps", "plots", "walk", "controller"):
        import importlib
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["load", "models", "model_entries", "manifest", "library_path", "simulate", "sweep", "robustness", "Model", "StaleBuildError",
           "DEFAULT_MODEL"]
