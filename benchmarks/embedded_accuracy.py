"""Float vs double accuracy of the typed C (docs/EMBEDDED.md), from one run.

Run: python benchmarks/embedded_accuracy.py
Builds every model's NAME.c with -DZK_REAL=float, evaluates each function's batch loop at
10^4 seeded points whose inputs are exact in float (so only the arithmetic differs) and
prints the largest error against the double runtime, relative to max(1, |value|).
"""
import ctypes
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from zmpkit import runtime

ROOT = Path(__file__).resolve().parents[1]
N = 10_000


def inputs(entry, fn, rng):
    out = []
    for port in fn["inputs"][:-1]:
        if port["name"] == "q":
            cols = [rng.uniform(*(c["limits"] or (-0.5, 0.5)), N) for c in entry["coordinates"]]
        else:
            cols = [rng.uniform(-1, 1, N) for _ in range(port["size"])]
        out.append(np.column_stack(cols).astype(np.float32).astype(float))
    return out


def main():
    rng = np.random.default_rng(0)
    print(f"float build vs double runtime, {N} points per function: max |float - double| / max(1, |double|)")
    with tempfile.TemporaryDirectory() as tmp:
        for model, entry in sorted(runtime.manifest()["models"].items()):
            lib = Path(tmp, f"lib{model}.so")
            subprocess.run(["gcc", "-std=c99", "-O2", "-shared", "-fPIC", "-DZK_REAL=float", "-o", str(lib),
                            str(ROOT / "generated" / f"{model}.c"), "-lm"], check=True)
            cdll, leg = ctypes.CDLL(str(lib)), runtime.load(model)
            for fn in entry["functions"]:
                args = inputs(entry, fn, rng)
                want = getattr(leg, fn["name"])(*args)
                want = want if isinstance(want, tuple) else (want,)
                ins = [np.ascontiguousarray(a, dtype=np.float32) for a in args] + [leg.p.astype(np.float32)]
                outs = [np.zeros((N, port["size"]), dtype=np.float32) for port in fn["outputs"]]
                ptr = ctypes.POINTER(ctypes.c_float)
                arg = (ptr * len(ins))(*[a.ctypes.data_as(ptr) for a in ins])
                res = (ptr * len(outs))(*[o.ctypes.data_as(ptr) for o in outs])
                stride = (ctypes.c_longlong * len(ins))(*([p["size"] for p in fn["inputs"][:-1]] + [0]))
                assert getattr(cdll, fn["symbol"] + "_batch")(arg, stride, res, ctypes.c_longlong(N)) == 0
                err = max(float(np.max(np.abs(o - np.asarray(w).reshape(N, -1)) / np.maximum(1, np.abs(w).reshape(N, -1))))
                          for o, w in zip(outs, want))
                print(f"  {fn['symbol']:32s} {err:9.2e}")


if __name__ == "__main__":
    main()
