"""generated/NAME.c: one body per function (the typed C), CasADi's calling convention a shim over
it, each kernel carrying the manifest's operation counts, the files marked generated for GitHub."""
import ctypes
import re
import subprocess

import numpy as np

from zmpkit import runtime

from test_generated import GENERATED

MODELS = runtime.manifest()["models"]
REAL = ctypes.POINTER(ctypes.c_double)


def test_every_casadi_symbol_is_a_shim_over_its_typed_function():
    """NAME_FN (CasADi's convention) calls NAME_FN_eval; no other body (CasADi's casadi_fN) is left."""
    for model, entry in MODELS.items():
        c = (GENERATED / f"{model}.c").read_text()
        assert not re.search(r"\bcasadi_f\d+\b", c), f"{model}.c holds CasADi's own function bodies"
        for fn in entry["functions"]:
            body = re.search(rf"^int {fn['symbol']}\(const casadi_real\*\* arg, .*?\{{\n(.*?)\n\}}", c, re.S | re.M)
            assert body, f"{model}.c defines no {fn['symbol']}(arg, res, iw, w, mem)"
            assert f"{fn['symbol']}_eval(" in body.group(1), fn["symbol"]


def test_every_kernel_states_its_operation_counts():
    for model, entry in MODELS.items():
        c = (GENERATED / f"{model}.c").read_text()
        for fn in entry["functions"]:
            comment = re.search(rf"\n \* ([^\n]*) \*/\nZK_KERNEL void {fn['symbol']}_kernel\(", c)
            assert comment, f"no comment above {fn['symbol']}_kernel"
            assert comment.group(1) == (f"{fn['operations']} operations: {fn['arithmetic']} arithmetic, {fn['trig']} "
                                        f"sin/cos ({fn['trig_calls']} library calls)"), fn["symbol"]


def _call(lib, symbol, args, sizes_out, missing_out=()):
    """CasADi's convention by hand: ``args`` (None: a missing input), outputs of ``sizes_out``
    (those in ``missing_out`` not asked for, NULL); returns (flag, outputs)."""
    ins = [None if a is None else np.ascontiguousarray(a, dtype=float) for a in args]
    outs = [np.full(n, 7.0) for n in sizes_out]  # 7: what a skipped output keeps
    arg = (REAL * len(ins))(*[None if a is None else a.ctypes.data_as(REAL) for a in ins])
    res = (REAL * len(outs))(*[None if i in missing_out else o.ctypes.data_as(REAL) for i, o in enumerate(outs)])
    flag = getattr(lib, symbol)(arg, res, None, None, 0)
    return flag, outs


def test_the_shim_reads_a_missing_input_as_zeros_and_writes_no_missing_output():
    lib = ctypes.CDLL(str(runtime.library_path()))
    leg = runtime.load("articulated")
    q, tau = np.array([0.3, -0.4]), np.array([0.1, -0.2])
    flag, (delta,) = _call(lib, "articulated_zmp", [q, None, tau, leg.p], [1])
    assert flag == 0 and delta[0] == leg.zmp(q, np.zeros(2), tau)  # dq missing: zeros
    spec = next(f for f in MODELS["articulated"]["functions"] if f["symbol"] == "articulated_control")
    sizes = [o["size"] for o in spec["outputs"]]
    args = [np.full(p["size"], 0.25) for p in spec["inputs"][:-1]] + [leg.p]
    _, full = _call(lib, "articulated_control", args, sizes)
    flag, partial = _call(lib, "articulated_control", args, sizes, missing_out={0})
    assert flag == 0 and np.all(partial[0] == 7.0)
    assert all(np.array_equal(a, b) for a, b in zip(full[1:], partial[1:]))


def test_the_shim_answers_a_non_finite_used_input_with_nan_outputs():
    """NAME_FN_eval writes nothing then; CasADi's convention has no such code: NaN, and flag 0."""
    import casadi
    for model, entry in MODELS.items():
        leg = runtime.load(model)
        for fn in entry["functions"]:
            port = next((i for i, p in enumerate(fn["inputs"][:-1]) if p["used"]), None)
            if port is None:
                continue  # a function of p alone
            args = [np.full(p["size"], 0.25) for p in fn["inputs"][:-1]] + [leg.p]
            args[port][fn["inputs"][port]["used"][0]] = np.nan
            got = casadi.external(fn["symbol"], runtime.library_path())(*args)
            got = got if isinstance(got, tuple) else (got,)
            assert all(np.all(np.isnan(np.array(g))) for g in got), fn["symbol"]


def test_generated_c_is_marked_generated_for_github():
    files = [str(p.relative_to(GENERATED.parent)) for p in sorted(GENERATED.glob("*.[ch]"))]
    out = subprocess.run(["git", "check-attr", "linguist-generated", "--", *files], cwd=GENERATED.parent,
                         check=True, capture_output=True, text=True).stdout.splitlines()
    assert out == [f"{f}: linguist-generated: true" for f in files]
