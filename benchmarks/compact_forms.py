"""Why the generated C takes the form it does: each candidate form of derive/codegen/compact.py,
its counts and its time per point in C, side by side in one run.

Run: python benchmarks/compact_forms.py [MODEL]
For every function of the model, each candidate (sin/cos of angle sums, the same expanded into
single angles, the normal form as derived) is written as typed C (derive/codegen/c_emit.py),
compiled with gcc -O2 and timed over 10^6 seeded points (best of 7); the form the generator
picks (fewest trig library calls, then arithmetic) is marked. Every candidate is checked exactly
against the normal form first (compact.check).
"""
import ctypes
import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

import numpy as np

from zmpkit.derive.codegen.c_emit import function_body
from zmpkit.derive.codegen.compact import candidates, check, compact_function, form_counts
from zmpkit.derive.codegen.functions import all_specs

N = 1_000_000


def c_source(spec, form, name):
    body = function_body(spec, form)
    params = ", ".join([f"const double* {p.name}" for p in spec.inputs] + [f"double* {p.name}" for p in spec.outputs])
    calls = ", ".join([f"in{i} + k * {p.size if i < len(spec.inputs) - 1 else 0}" for i, p in enumerate(spec.inputs)]
                      + [f"out{j} + k * {p.size}" for j, p in enumerate(spec.outputs)])
    loop_params = ", ".join([f"const double* in{i}" for i in range(len(spec.inputs))]
                            + [f"double* out{j}" for j in range(len(spec.outputs))])
    trig = [f"zk_real zk_t[{max(1, len(body['trig']))}];"] + [f"zk_t[{j}] = {c};" for j, c in enumerate(body["trig"])]
    lines = [f"static void {name}_kernel({params}) {{"] + [f"  {s}" for s in trig + body["locals"] + body["assignments"]]
    lines += ["}", f"void {name}(long n, {loop_params}) {{ long k; for (k = 0; k < n; ++k) {name}_kernel({calls}); }}"]
    return "\n".join(lines)


def main(model="articulated"):
    prelude = ("#include <math.h>\ntypedef double zk_real;\n#define ZK_C(x) ((zk_real)(x))\n"
               + "".join(f"#define ZK_{f.upper()} {f}\n" for f in ("sin", "cos", "tan", "sqrt", "fmin", "fmax", "fabs")))
    rng = np.random.default_rng(0)
    for spec in next(all_specs([model])).functions:
        flat = [e for port in spec.outputs for e in port.symbols]
        forms = {label: check(form, flat) for label, form in candidates(flat).items()}  # each exact
        chosen = compact_function(flat)
        with tempfile.TemporaryDirectory() as tmp:
            src = prelude + "\n".join(c_source(spec, form, f"f{i}") for i, form in enumerate(forms.values()))
            Path(tmp, "forms.c").write_text(src)
            lib = Path(tmp, "libforms.so")
            subprocess.run(["gcc", "-std=c99", "-O2", "-shared", "-fPIC", "-o", str(lib), str(Path(tmp, "forms.c")), "-lm"],
                           check=True)
            cdll = ctypes.CDLL(str(lib))
            ins = [rng.uniform(-0.9, 0.9, (N, p.size)) for p in spec.inputs[:-1]] + [rng.uniform(0.5, 2.0, spec.inputs[-1].size)]
            outs = [np.empty((N, p.size)) for p in spec.outputs]
            ptrs = [a.ctypes.data_as(ctypes.c_void_p) for a in ins + outs]
            print(f"{spec.name}")
            for i, (label, form) in enumerate(forms.items()):
                fn = getattr(cdll, f"f{i}")
                t = min(timeit.repeat(lambda: fn(ctypes.c_long(N), *ptrs), number=1, repeat=7)) / N
                c = form_counts(form)
                mark = "  <- generated" if form == chosen else ""
                print(f"  {label:14s} {t * 1e9:6.1f} ns  arithmetic {c['arithmetic']:3d}  trig {c['trig']}  "
                      f"trig calls {c['trig_calls']}{mark}")


if __name__ == "__main__":
    main(*sys.argv[1:])
