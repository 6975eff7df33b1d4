"""The compiled rollouts of two generated/ trees side by side, in one run: by default the last one
whose rollouts called CasADi's calling convention (git revision f617a28) against the working tree's,
whose rollouts call the typed NAME_FN_eval kernels.

Run: python benchmarks/rollout_kernels.py [REVISION]
Builds each tree's C (every NAME.c and its rollout sources) into a shared library with
-std=c99 -O2, runs every model's rollout at its default options (as runtime.simulate packs them)
alternately, best of 7, and prints both times, their ratio, and whether the runs end alike.
"""
import ctypes
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from zmpkit.runtime import load
from zmpkit.runtime.walk import computed_options, horizon, model_rollout, pack, walk_options

ROOT = Path(__file__).resolve().parents[1]
DOUBLE = ctypes.POINTER(ctypes.c_double)


def library(tree, out):
    """A shared library of every C source in ``tree`` but the CPython binding."""
    sources = [str(p) for p in sorted(Path(tree).glob("*.c")) if p.name != "zmpkit_module.c"]
    subprocess.run(["gcc", "-std=c99", "-O2", "-shared", "-fPIC", "-I", str(tree), "-o", str(out)] + sources + ["-lm"],
                   check=True)
    return ctypes.CDLL(str(out))


def checkout(revision, out):
    """generated/ at ``revision``, written to ``out``."""
    out.mkdir()
    names = subprocess.run(["git", "-C", str(ROOT), "ls-tree", "--name-only", f"{revision}:generated"], check=True,
                           capture_output=True, text=True).stdout.split()
    for name in names:
        Path(out, name).write_bytes(subprocess.run(["git", "-C", str(ROOT), "show", f"{revision}:generated/{name}"],
                                                   check=True, capture_output=True).stdout)
    return out


def main(revision="f617a28"):
    with tempfile.TemporaryDirectory() as tmp:
        old_tree = checkout(revision, Path(tmp, "old"))
        libs = {revision: library(old_tree, Path(tmp, "libold.so")), "working tree": library(ROOT / "generated",
                                                                                            Path(tmp, "libnew.so"))}
        print(f"rollout at the default options, best of 7 [ms]: {revision} (CasADi convention) vs the working tree")
        for name in ("articulated", "prismatic", "point_mass", "articulated_biped", "prismatic_biped"):
            entry, table = model_rollout(name)
            opts = walk_options(name)
            model = load(name)
            opt = pack(table, entry["rollout"], {**opts, **computed_options(entry["rollout"]["kind"], model, opts,
                                                                     table["constants"])})
            p, n = np.array(model.p, dtype=float), horizon(table, opts)
            best, ends = {}, {}
            for _ in range(7):
                for key, lib in libs.items():
                    rec, rows = np.zeros((n, entry["rollout"]["width"])), ctypes.c_longlong(0)
                    start = time.perf_counter()
                    code = getattr(lib, f"{name}_rollout")(p.ctypes.data_as(DOUBLE), opt.ctypes.data_as(DOUBLE),
                                                           rec.ctypes.data_as(DOUBLE), ctypes.c_longlong(n),
                                                           ctypes.byref(rows), None)
                    best[key] = min(best.get(key, np.inf), time.perf_counter() - start)
                    ends[key] = (code, rows.value)
            old, new = (best[k] * 1e3 for k in libs)
            alike = "same event and rows" if len(set(ends.values())) == 1 else f"ends differ: {ends}"
            print(f"  {name:18s} {old:8.2f} {new:8.2f}  new/old {new / old:5.2f}  {alike}")


if __name__ == "__main__":
    main(*sys.argv[1:])
