"""Time to derive all three systems from scratch (issue: at most 5 s on two cores).

Run: python benchmarks/derive_speed.py
"""
import time

import sympy  # noqa: F401  (import time is not derivation time)

start = time.perf_counter()
from zmpkit.derive import report  # noqa: E402

for name in ("articulated", "prismatic", "point_mass"):
    t0 = time.perf_counter()
    results = report.results(name)
    print(f"{name:12s} {len(results):2d} results  {time.perf_counter() - t0:6.2f} s")
print(f"{'all':12s}             {time.perf_counter() - start:6.2f} s  (goal <= 5 s)")
