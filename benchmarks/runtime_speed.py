"""Runtime speed figures, all from one run (compare ratios, not absolute numbers).

Run: python benchmarks/runtime_speed.py
- one leg.zmp call from Python vs casadi.external vs sympy.lambdify (math module)
- batched leg.zmp over 10^6 points vs a plain C loop over the same generated function
- import zmpkit.runtime
- zmpkit regenerate for all models, compile included (in a temporary copy of the repo), then again
"""
import shutil
import subprocess
import sys
import tempfile
import textwrap
import time
import timeit
from pathlib import Path

import numpy as np

from import_speed import import_seconds

ROOT = Path(__file__).resolve().parents[1]


def per_call(fn, number):
    return min(timeit.repeat(fn, number=number, repeat=5)) / number


def main():
    import casadi
    import sympy as sp
    from zmpkit import derive, runtime

    leg = runtime.load("articulated")
    q, dq, tau = np.array([0.3, -0.3]), np.zeros(2), np.array([0.1, -0.2])
    ext = casadi.external("articulated_zmp", runtime.library_path())
    sym = derive.model("articulated")
    params = dict(zip(sym.parameters, leg.p))
    lam = sp.lambdify(sym.coordinates + sym.velocities + sym.torques, sym.zmp.xreplace(params), "math")

    t_rt = per_call(lambda: leg.zmp(q, dq, tau), 200_000)
    t_ext = per_call(lambda: ext(q, dq, tau, leg.p), 5_000)
    t_lam = per_call(lambda: lam(0.3, -0.3, 0.0, 0.0, 0.1, -0.2), 200_000)
    print("one call of articulated zmp")
    print(f"  zmpkit runtime       {t_rt * 1e6:8.3f} us   (goal <= 1 us)")
    print(f"  casadi.external      {t_ext * 1e6:8.3f} us   ratio {t_ext / t_rt:6.1f}x (goal >= 30x)")
    print(f"  sympy.lambdify(math) {t_lam * 1e6:8.3f} us   ratio {t_lam / t_rt:6.1f}x (goal > 1x)")

    n = 1_000_000
    rng = np.random.default_rng(0)
    Q = np.column_stack([rng.uniform(0.1, 0.9, n), rng.uniform(-0.9, -0.1, n)])
    DQ, TAU = np.zeros((n, 2)), rng.uniform(-1, 1, (n, 2))
    t_batch = min(timeit.repeat(lambda: leg.zmp(Q, DQ, TAU), number=1, repeat=5))
    t_c = plain_c_loop(n)
    print(f"batched zmp over {n} points")
    print(f"  zmpkit runtime       {n / t_batch / 1e6:8.1f} M points/s (goal >= 20)")
    print(f"  plain C loop         {n / t_c / 1e6:8.1f} M points/s  runtime/C time ratio {t_batch / t_c:5.2f} (goal <= 1.5)")

    wall, cpu = import_seconds("zmpkit.runtime")
    print(f"import zmpkit.runtime  {wall * 1e3:8.1f} ms ({cpu * 1e3:.1f} ms CPU; best of 7; goal <= 150 ms; "
          "benchmarks/import_speed.py has it beside numpy's)")

    cold, again = regenerate_seconds()
    print(f"zmpkit regenerate      {cold:8.1f} s  (all models, every source compiled; goal <= 20 s)")
    print(f"  and again            {again:8.1f} s  (rederived, nothing changed: no source recompiled)")


def plain_c_loop(n):
    """Seconds for a C loop calling the generated articulated_zmp n times (gcc -O2, as setup.py)."""
    src = textwrap.dedent(f"""
        #define _POSIX_C_SOURCE 199309L
        #include <stdio.h>
        #include <stdlib.h>
        #include <time.h>
        #include "articulated.h"
        int main(void) {{
          long n = {n}, k; int rep; double best = 1e9;
          double *q = malloc(2 * n * sizeof(double)), *tau = malloc(2 * n * sizeof(double));
          double *out = malloc(n * sizeof(double)), dq[2] = {{0, 0}}, p[3] = {{1.54, 0.138, 9.81}};
          casadi_int iw[articulated_zmp_SZ_IW + 1]; double w[articulated_zmp_SZ_W + 1];
          const double* arg[articulated_zmp_SZ_ARG]; double* res[articulated_zmp_SZ_RES];
          srand(0);
          for (k = 0; k < 2 * n; ++k) {{ q[k] = (k % 2 ? -0.1 : 0.1) + 0.8 * rand() / RAND_MAX * (k % 2 ? -1 : 1);
                                         tau[k] = 2.0 * rand() / RAND_MAX - 1.0; }}
          for (rep = 0; rep < 5; ++rep) {{
            struct timespec a, b; clock_gettime(CLOCK_MONOTONIC, &a);
            for (k = 0; k < n; ++k) {{
              arg[0] = q + 2 * k; arg[1] = dq; arg[2] = tau + 2 * k; arg[3] = p; res[0] = out + k;
              articulated_zmp(arg, res, iw, w, 0);
            }}
            clock_gettime(CLOCK_MONOTONIC, &b);
            double s = (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
            if (s < best) best = s;
          }}
          printf("%.9f %f\\n", best, out[n - 1]);
          return 0;
        }}
    """)
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "bench.c").write_text(src)
        exe = Path(tmp, "bench")
        subprocess.run(["gcc", "-std=c99", "-O2", "-I", str(ROOT / "generated"), "-o", str(exe),
                        str(Path(tmp, "bench.c")), str(ROOT / "generated" / "articulated.c"), "-lm"], check=True)
        return float(subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()[0])


def regenerate_seconds():
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("pyproject.toml", "setup.py", "README.md"):
            shutil.copy(ROOT / name, tmp)
        for name in ("derive", "runtime", "generated"):
            shutil.copytree(ROOT / name, Path(tmp, name), ignore=shutil.ignore_patterns("__pycache__", "*.so"))
        seconds = []
        for _ in range(2):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "zmpkit.derive.codegen.regenerate", "--root", tmp],
                           check=True, capture_output=True)
            seconds.append(time.perf_counter() - start)
        return seconds


if __name__ == "__main__":
    main()
