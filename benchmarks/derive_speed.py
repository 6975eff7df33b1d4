"""Derivation speed, all from one run (compare ratios, not absolute numbers).

Run: python benchmarks/derive_speed.py
- every result of all models derived from scratch (issue 11: at most 2 s on two cores)
- the articulated leg's dynamics, zmpkit's derivation (Lagrange, then the trig normal form)
  side by side with sympy.physics.mechanics' KanesMethod for the same system
  (benchmarks/kane_articulated.py), each in a fresh interpreter, best of 3
"""
import subprocess
import sys
import time
from pathlib import Path

import sympy  # noqa: F401  (import time is not derivation time)

HERE = Path(__file__).resolve().parent

ZMPKIT = """
from zmpkit import derive
leg = derive.model("articulated")
t = time.perf_counter()
leg.forward_dynamics, leg.inverse_dynamics
"""
KANE = """
from kane_articulated import articulated_kane
t = time.perf_counter()
kane = articulated_kane()[0]
"""
KANE_SOLVED = KANE + "kane.mass_matrix.LUsolve(kane.forcing)\n"


def fresh(body):
    """Seconds a snippet takes after its imports, in a fresh interpreter (no SymPy cache)."""
    code = "import time, sympy\n" + body + "print(time.perf_counter() - t)\n"
    runs = [float(subprocess.run([sys.executable, "-c", code], cwd=HERE, capture_output=True, text=True,
                                 check=True).stdout) for _ in range(3)]
    return min(runs)


def main():
    start = time.perf_counter()
    from zmpkit.derive import report

    for name in ("articulated", "prismatic", "point_mass"):
        t0 = time.perf_counter()
        results = report.results(name)
        print(f"{name:12s} {len(results):2d} results  {time.perf_counter() - t0:6.2f} s")
    print(f"{'all':12s}             {time.perf_counter() - start:6.2f} s  (goal <= 2 s)")

    ours, kane, solved = fresh(ZMPKIT), fresh(KANE), fresh(KANE_SOLVED)
    print("articulated dynamics, fresh interpreter, best of 3")
    print(f"  zmpkit (M, bias, ddq simplified, tau)     {ours:6.3f} s")
    print(f"  KanesMethod (M, forcing)                  {kane:6.3f} s  ratio {kane / ours:5.2f}")
    print(f"  KanesMethod + M.LUsolve(forcing) (ddq)    {solved:6.3f} s  ratio {solved / ours:5.2f}"
          "  (goal: ratio >= 1)")


if __name__ == "__main__":
    main()
