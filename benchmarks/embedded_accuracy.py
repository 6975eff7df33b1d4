"""Float vs double accuracy of the typed C (docs/EMBEDDED.md), from one run.

Run: python benchmarks/embedded_accuracy.py
1. Functions: builds every model's NAME.c with -DZK_REAL=float, evaluates each function's batch
   loop at 10^4 seeded points whose inputs are exact in float (so only the arithmetic differs) and
   prints the largest error against the double runtime, relative to max(1, |value|).
2. Rollouts: builds examples/embedded (NAME.c + NAME_rollout.c alone) in double and float for every
   model with a rollout, runs 10 s at the default options and compares with runtime.simulate: the
   largest error (relative to max(1, |value|)) over all samples and over the first second, how long
   it stays within 1e-4, the landings and how many samples apart float's are from double's, and the
   trunk's largest x and y error in m over the 10 s. A third row, "floor", is the double build given
   the float build's inputs (-DZK_FLOAT_INPUTS: parameters and options rounded to float): double
   arithmetic on exactly what float starts from, the closest any float arithmetic can come.
"""
import ctypes
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from zmpkit import runtime
from zmpkit.runtime import walk

ROOT = Path(__file__).resolve().parents[1]
N = 10_000
SECONDS = 10.0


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
                if len(fn["inputs"]) == 1:  # of the parameters alone (mjcf_geometry): no points to vary
                    continue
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


def example(model, real, out, extra=""):
    """(column names, samples) of examples/embedded run for SECONDS in ``real`` (built with ``extra``)."""
    out = Path(out, real + extra.replace(" ", ""))
    subprocess.run(["make", "-s", "-C", str(ROOT / "examples" / "embedded"), f"MODEL={model}", f"REAL={real}",
                    f"OUT={out}", f"EXTRA_CFLAGS={extra}"], check=True, capture_output=True)
    lines = subprocess.run([str(Path(out, f"walk_{model}_{real}")), str(SECONDS)], check=True, capture_output=True,
                           text=True).stdout.splitlines()
    return lines[0].split(","), np.loadtxt(lines[1:], delimiter=",", ndmin=2)


def rollouts():
    print(f"\nexamples/embedded, {SECONDS:g} s at the default options, against runtime.simulate "
          "(error: |C - runtime| / max(1, |runtime|), real columns)")
    print(f"  {'model':18s} {'real':6s} {'all':>9s} {'t <= 1 s':>9s} {'1e-4 to':>8s} {'landings':>9s} {'shift':>6s} "
          f"{'x [m]':>9s} {'y [m]':>9s}")
    with tempfile.TemporaryDirectory() as tmp:
        for model, entry in sorted(runtime.manifest()["models"].items()):
            if not entry["rollout"]:
                continue
            r = walk.simulate(model)
            record = runtime.manifest()["rollouts"][entry["rollout"]["kind"]]["record"]
            kinds = {c["name"]: c["kind"] for c in record}
            want = np.column_stack([np.asarray(r.columns[c["name"]], dtype=float).reshape(len(r.t), -1)
                                    for c in record])
            for real, extra in (("double", ""), ("float", ""), ("floor", "-DZK_FLOAT_INPUTS")):
                names, got = example(model, "double" if real == "floor" else real, tmp, extra)
                w = want[:len(got)]
                cols = [i for i, n in enumerate(names) if kinds[n.split("[")[0]] == "real"]
                err = np.abs(got - w)[:, cols] / np.maximum(1, np.abs(w[:, cols]))
                over = np.flatnonzero(err.max(axis=1) >= 1e-4)  # the first sample off by 1e-4 or more
                until = f"{got[over[0], 0]:.3f}" if len(over) else "all"
                steps, shift = "-", "-"
                if "stepped" in names:
                    a, b = np.flatnonzero(got[:, names.index("stepped")]), np.flatnonzero(w[:, names.index("stepped")])
                    steps = f"{len(a)}/{len(b)}"
                    shift = str(int(np.max(np.abs(a - b)))) if len(a) == len(b) else "n/a"
                dx, dy = (float(np.max(np.abs(got[:, names.index(c)] - w[:, names.index(c)]))) for c in ("x", "y"))
                print(f"  {model:18s} {real:6s} {err.max():9.2e} {err[got[:, 0] <= 1].max():9.2e} {until:>8s} {steps:>9s} "
                      f"{shift:>6s} {dx:9.2e} {dy:9.2e}")


if __name__ == "__main__":
    main()
    rollouts()
