"""The figures of issue 35 (hardening, second pass), measured: how fast a huge sweep is refused, what
planning costs per run beside what a run costs, what the stale-build check adds to the first load,
and what the one output writer adds to writing a file.

Run: python benchmarks/hardening.py [--runs 2000] [--repeat 3]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

from zmpkit import runtime
from zmpkit.runtime import outputs, sweeps

NAME = "articulated"


def best(fn, repeat):
    """The best of ``repeat`` wall times of ``fn()``, in s."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def refusal(repeat):
    """Defect 5: the 10^11-run grid of the issue, refused by its count (before: MemoryError, 745 GiB)."""
    def refuse():
        try:
            sweeps.plan(NAME, grid=dict([sweeps.parse_grid("v_ref=0.1:0.2:100000000000")]))
        except ValueError:
            return
        raise AssertionError("the 10^11-run grid was not refused")
    tracemalloc.start()
    seconds = best(refuse, repeat)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(f"10^11-run grid refused in {seconds * 1e3:.2f} ms, peak Python memory {peak / 1024:.0f} KiB")


def planning(runs, repeat):
    """Planning (every run's options checked) per run, beside one run of the sweep."""
    grid = dict([sweeps.parse_grid(f"v_ref=0.1:0.3:{runs}")])
    plan_s = best(lambda: sweeps.plan(NAME, grid=grid, progress=False), repeat)
    tracemalloc.start()
    sweeps.plan(NAME, grid=grid, progress=False)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    _, planned = sweeps.plan(NAME, grid={"v_ref": [0.2]})
    run_s = best(lambda: sweeps.run(NAME, planned[0]), repeat)
    per_run = plan_s / runs
    print(f"planning {runs} runs: {plan_s:.3f} s, {per_run * 1e6:.1f} us a run, peak Python memory {peak / 1024:.0f} KiB; "
          f"one run of the sweep {run_s * 1e3:.2f} ms: planning is {per_run / run_s * 100:.2f} % of running; "
          f"at the {sweeps.MAX_RUNS:,}-run limit planning takes {per_run * sweeps.MAX_RUNS / 60:.1f} min "
          f"(the runs {run_s * sweeps.MAX_RUNS / 3600:.1f} h on one core)")


def first_load(repeat):
    """Defect 2: a fresh interpreter's first load, with the stale-build check (in this checkout) and the
    check's own cost, timed alone."""
    code = "import time; t = time.perf_counter(); from zmpkit import runtime; runtime.load('articulated'); " \
           "print(time.perf_counter() - t)"
    total = min(float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                     text=True).stdout) for _ in range(repeat))
    folder = runtime.checkout_generated()
    if folder is None:
        print(f"first load {total * 1e3:.1f} ms (an installed wheel: no checkout to compare)")
        return
    text = runtime.manifest_text()
    check = best(lambda: runtime.check_sources(text, folder), repeat)
    print(f"first load in a fresh interpreter {total * 1e3:.1f} ms, of which comparing {folder} with the "
          f"manifest's digests {check * 1e3:.1f} ms ({check / total * 100:.1f} %)")


def writer(repeat):
    """The one output writer (temporary file, mode, backup, rename) against a plain write, 1 MB."""
    data = b"x" * (1 << 20)
    with tempfile.TemporaryDirectory() as folder:
        target = Path(folder) / "out.csv"
        target.write_bytes(b"old")
        plain = best(lambda: target.write_bytes(data), repeat)
        atomic = best(lambda: outputs.write_all([(target, lambda tmp: Path(tmp).write_bytes(data))],
                                                say=lambda _: None), repeat)
    print(f"writing 1 MB: plain {plain * 1e3:.2f} ms, through runtime.outputs {atomic * 1e3:.2f} ms "
          f"({atomic / plain:.1f}x)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=2000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"{os.cpu_count()} cores, load average before {os.getloadavg()[0]:.2f}")
    refusal(args.repeat)
    planning(args.runs, args.repeat)
    first_load(args.repeat)
    writer(args.repeat)


if __name__ == "__main__":
    main()
