"""Import time of zmpkit.runtime, all from one run (compare ratios, not absolute numbers).

Run: python benchmarks/import_speed.py
- ``import zmpkit.runtime`` in a fresh interpreter, best of 7 (issue 11: at most 150 ms)
- ``import numpy`` alone, the same way: the floor, since the binding is numpy in, numpy out
- the modules zmpkit.runtime imports beyond numpy's (none of sympy, casadi, jinja2, matplotlib, pandas)
"""
import subprocess
import sys

TIMED = "import time; t = time.perf_counter(); c = time.process_time(); import {module}; " \
        "print(time.perf_counter() - t, time.process_time() - c)"
EXTRA = ("import sys; import numpy; before = set(sys.modules); import zmpkit.runtime; "
         "print(' '.join(sorted(m for m in set(sys.modules) - before if not m.startswith('zmpkit'))))")


def import_seconds(module, runs=7):
    """(best wall, best CPU) seconds of ``import module`` in a fresh interpreter."""
    times = [tuple(map(float, subprocess.run([sys.executable, "-c", TIMED.format(module=module)], capture_output=True,
                                             text=True, check=True).stdout.split())) for _ in range(runs)]
    return min(t[0] for t in times), min(t[1] for t in times)


def main():
    ours, floor = import_seconds("zmpkit.runtime"), import_seconds("numpy")
    extra = subprocess.run([sys.executable, "-c", EXTRA], capture_output=True, text=True, check=True).stdout.split()
    print("fresh interpreter, best of 7: wall ms (CPU ms)")
    print(f"  import zmpkit.runtime  {ours[0] * 1e3:7.1f} ({ours[1] * 1e3:6.1f})   goal <= 150 ms")
    print(f"  import numpy alone     {floor[0] * 1e3:7.1f} ({floor[1] * 1e3:6.1f})   "
          f"zmpkit.runtime / numpy wall ratio {ours[0] / floor[0]:4.2f}")
    print(f"  imported beyond numpy: {' '.join(extra) or 'nothing'}")


if __name__ == "__main__":
    main()
