"""The compiled functions against their SymPy expressions, the paper's closed forms, and CasADi."""
import ctypes
import functools
import subprocess
import sys
import zlib

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from zmpkit import runtime
from zmpkit.derive.codegen.functions import all_specs

from support.compiled import compile_c
from support.symbolic import sample
from support.paths import GENERATED

# 5 min of lambdified SymPy against the compiled functions per mutant reached; a derivation's
# mutants are caught in process by test_derivation_matches_manifest.py and test_rendering.py.
pytestmark = pytest.mark.no_mutation

N = 1000
# A model whose generated functions count more operations than this (the manifest's figures) is
# derived and lambdified only in the slow tier: the bipeds (~3,000-4,000), not the legs (<= ~320).
FAST_OPERATIONS = 1000
MODELS = runtime.manifest()["models"]


@functools.lru_cache(maxsize=None)
def spec_of(model):
    """The model's derived functions, derived once, when a test first asks (never at collection)."""
    (spec,) = all_specs([model])
    return spec


def function_of(model, name):
    return next(f for f in spec_of(model).functions if f.name == name)


def tier(model):
    """() for a model the fast tier derives, (slow,) for one whose derivation takes long."""
    operations = sum(f["operations"] for f in MODELS[model]["functions"])
    return (pytest.mark.slow,) if operations > FAST_OPERATIONS else ()


def inputs_for(fn, seed, model):
    """Seeded random inputs (N points) for a generated function of ``model``, p excluded. The
    generalised forces ``tau`` are those of a plausible motion, the model's inverse dynamics at
    random accelerations in [-1, 1]: a robot with massive legs then presses on the ground as it does
    when it walks (near zero vertical reaction its ZMP runs off to infinity, ill-conditioned for any
    evaluation, while the massless legs' ZMP, eq 22, does not depend on the forces' scale)."""
    symbols = [s for port in fn.inputs[:-1] for s in port.symbols]
    values = sample(symbols, n=N, seed=seed)
    ports = {port.name: port for port in fn.inputs[:-1]}
    if "tau" in ports and "q" in ports:
        compiled = runtime.load(model)
        column = lambda name: np.column_stack([values[s] for s in ports[name].symbols])  # noqa: E731
        q = column("q")
        dq = column("dq") if "dq" in ports else np.zeros_like(q)
        ddq = np.random.default_rng(seed + 1).uniform(-1.0, 1.0, q.shape)
        tau = compiled.inverse_dynamics(q, dq, ddq)
        values.update({s: tau[:, i] for i, s in enumerate(ports["tau"].symbols)})
    return [np.column_stack([values[s] for s in port.symbols]) for port in fn.inputs[:-1]], values


def sympy_outputs(fn, values, params):
    outs = []
    for port in fn.outputs:
        cols = []
        for expr in port.symbols:
            expr = sp.sympify(expr.xreplace(params))  # a bare parameter becomes a Python float
            syms = sorted(expr.free_symbols, key=str)
            f = sp.lambdify(syms, expr, "numpy")
            cols.append(np.broadcast_to(np.asarray(f(*(values[s] for s in syms)), dtype=float), (N,)))
        outs.append(np.column_stack(cols) if len(cols) > 1 else cols[0])
    return outs


def all_functions():
    """(model, function symbol) of every generated function, from the manifest, each in its model's tier."""
    return [pytest.param(m, f["symbol"], marks=tier(m)) for m, entry in MODELS.items() for f in entry["functions"]]


@pytest.mark.parametrize("model,name", all_functions())
def test_compiled_matches_sympy(model, name):
    fn = function_of(model, name)
    leg = runtime.load(model)
    params = {s: leg.parameters[s.name] for s in fn.inputs[-1].symbols}
    args, values = inputs_for(fn, zlib.crc32(fn.name.encode()), model)
    got = getattr(leg, fn.name[len(model) + 1:])(*args)
    got = got if isinstance(got, tuple) else (got,)
    want = sympy_outputs(fn, values, params)
    for g, w in zip(got, want):
        g = g if args else np.broadcast_to(g, np.shape(w))  # a function of p alone returns one point
        assert_allclose(g, w, rtol=1e-12, atol=1e-12)  # achieved <= 0.11 of this (forward dynamics), ~10x


def test_batch_equals_loop_of_single_calls():
    leg = runtime.load("articulated")
    fn = function_of("articulated", "articulated_control")  # several in and out
    args, _ = inputs_for(fn, 3, "articulated")
    batch = leg.control(*args)
    for k in range(0, N, 97):
        single = leg.control(*(a[k] for a in args))
        assert_allclose(batch[0][k], single[0], rtol=0, atol=0)
        assert batch[1][k] == single[1] and batch[2][k] == single[2]


def test_paper_closed_forms_through_compiled_code():
    rng = np.random.default_rng(7)
    art = runtime.load("articulated")
    m, l, g = (art.parameters[k] for k in ("m", "l", "g"))
    q = np.column_stack([rng.uniform(0.1, 0.9, N), rng.uniform(-0.9, -0.1, N)])
    tau = rng.uniform(-1, 1, (N, 2))
    delta, u = rng.uniform(-0.05, 0.05, N), rng.uniform(-3, -1, N)
    t1, t2 = q.T
    S = np.sin(t1 - t2)
    # eq 22
    eq22 = (tau[:, 0] + tau[:, 1]) * S * l / (np.cos(t2) * tau[:, 0] - np.cos(t1) * tau[:, 1])
    assert_allclose(art.zmp(q, np.zeros(2), tau), eq22, rtol=1e-14)  # achieved 4.8e-16 relative
    # eqs 27-28 as corrected in docs/ERRATA.md
    x, y = l * (np.sin(t1) + np.sin(t2)), l * (np.cos(t1) + np.cos(t2))
    acc = art.reduced_dynamics(q, delta, u)
    # achieved max |difference| 5.6e-17 (eq 27) and 4.4e-16 (eq 28); bounds ~20x
    assert_allclose(m * l * acc[:, 0], -(x - delta) * u, rtol=0, atol=1e-15)
    assert_allclose(m * l * (acc[:, 1] + g), -y * u, rtol=0, atol=1e-14)
    # eq 33
    pri = runtime.load("prismatic")
    qp = np.column_stack([rng.uniform(-0.5, 0.5, N), rng.uniform(0.2, 0.4, N)])
    th, lp = qp.T
    a = pri.zmp_constraint(qp, delta)
    tf = rng.uniform(-1, 1, (N, 2))
    eq33 = delta * lp * tf[:, 1] * np.cos(th) + (lp - delta * np.sin(th)) * tf[:, 0]
    assert_allclose((a * tf).sum(axis=1), eq33, rtol=0, atol=1e-15)  # achieved 5.6e-17


def test_casadi_external_loads_every_function():
    import casadi  # the dev extra installs it: a missing casadi is a failure, not a skip
    for model, entry in runtime.manifest()["models"].items():
        leg = runtime.load(model)
        for spec in entry["functions"]:
            ext = casadi.external(spec["symbol"], runtime.library_path())
            rng = np.random.default_rng(1)
            args = [rng.uniform(0.1, 0.5, port["size"]) for port in spec["inputs"][:-1]]
            got = getattr(leg, spec["name"])(*args)
            got = got if isinstance(got, tuple) else (got,)
            want = ext(*args, leg.p)
            want = want if isinstance(want, tuple) else (want,)
            # casadi.external calls the CasADi-convention shim over the typed function the binding
            # runs (derive/codegen/templates/util.jinja, casadi_shim): the same body, bit for bit
            for g_, w in zip(got, want):
                assert np.array_equal(np.ravel(g_), np.ravel(np.array(w))), spec["symbol"]


C_FILES = sorted(p for p in GENERATED.glob("*.c") if p.name != "zmpkit_module.c")
STRICT = ["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]


@pytest.mark.slow
@pytest.mark.parametrize("real", ["double", "float"])
def test_c_compiles_warning_free(real, tmp_path):
    for c in C_FILES:
        subprocess.run(STRICT + [f"-Dcasadi_real={real}", "-c", str(c), "-o", str(tmp_path / (c.stem + ".o"))],
                       check=True, capture_output=True, text=True)


# Float error, relative to max(1, |value|), against double on the same float-rounded inputs. A solve (the
# mass matrix, the ZMP's denominator f_y) amplifies it where the random postures come near singular:
# achieved 5.8e-5 (articulated forward_dynamics), 2.1e-5, 1.1e-5 (the bipeds' forward_dynamics, control),
# against <= 2.3e-7 for every other function. Bounds ~20x those.
# zmp_reaction is ground_reaction and the ZMP over it in one call: a solve of M too
SOLVES = ("forward_dynamics", "control", "massless_control", "zmp_constraint", "ground_reaction", "zmp_reaction")
FLOAT_TOL = {"solves": 1e-3, "other": 5e-6}


def float_tolerance(function, table=FLOAT_TOL):
    return table["solves" if function in SOLVES else "other"]


@pytest.mark.slow
def test_float_build_matches_double(tmp_path, objects):
    # every model's NAME.c in float, the objects the other compiled-C tests share (position independent)
    lib = compile_c(["-shared"], tmp_path / "libzmpkit_float.so", [*(objects(m, "float") for m in MODELS), "-lm"],
                    "the float library")
    cdll = ctypes.CDLL(str(lib))
    for model in MODELS:
        spec = spec_of(model)
        leg = runtime.load(model)
        for fn in spec.functions:
            args, _ = inputs_for(fn, 11, model)
            # the double reference sees the same float-rounded inputs: only arithmetic is compared
            args = [a.astype(np.float32).astype(float) for a in args]
            want = getattr(leg, fn.name[len(model) + 1:])(*args)
            want = want if isinstance(want, tuple) else (want,)
            ins = [np.ascontiguousarray(a, dtype=np.float32) for a in args] + [leg.p.astype(np.float32)]
            outs = [np.zeros((N, port.size), dtype=np.float32) for port in fn.outputs]
            ptr = ctypes.POINTER(ctypes.c_float)
            arg = (ptr * len(ins))(*[a.ctypes.data_as(ptr) for a in ins])
            res = (ptr * len(outs))(*[o.ctypes.data_as(ptr) for o in outs])
            stride = (ctypes.c_longlong * len(ins))(*([port.size for port in fn.inputs[:-1]] + [0]))
            assert getattr(cdll, fn.name + "_batch")(arg, stride, res, ctypes.c_longlong(N)) == 0
            for o, w in zip(outs, want):
                w = np.broadcast_to(np.asarray(w).reshape(N if args else 1, -1), o.shape)  # p alone: one point
                scale = np.maximum(1.0, np.abs(w))
                assert np.max(np.abs(o - w) / scale) < float_tolerance(fn.name[len(model) + 1:]), fn.name


def test_import_runtime_pulls_in_no_derivation_tools():
    code = "import sys, zmpkit.runtime; print([m for m in ('sympy', 'casadi', 'jinja2') if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert out.strip() == "[]"
