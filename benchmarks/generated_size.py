"""The size of generated/ and the build time of ``pip install .``, two commits side by side, one run.

Run: python benchmarks/generated_size.py [BEFORE [AFTER]]   (defaults: 970a560, the last commit
whose NAME.c held every function twice, CasADi's CodeGenerator C and the typed C; and HEAD)
- the C lines (generated/*.c and *.h) of each commit, per file and in total (git show, no checkout)
- the CPU seconds of ``gcc -std=c99 -O2 -fPIC -c`` of each generated C file but the binding (which
  needs Python's headers), one at a time: less sensitive than wall time to a busy machine
- the wall time of ``pip install --no-deps --no-build-isolation .`` of each commit, from a fresh
  ``git worktree`` (no build/ object cache), into one throwaway venv made first with the build
  dependencies (setuptools, numpy), so that neither the network nor the venv is timed; ccache off
  (CCACHE_DISABLE=1, CC=gcc). The two commits alternate, ``--repeat`` times each; the best is shown.
"""
import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BEFORE = "970a560"
BUILD_DEPS = ["setuptools>=69", "numpy>=1.26"]  # pyproject.toml's [build-system] requires


def git(*args, cwd=ROOT):
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True, text=True).stdout


def c_lines(rev):
    """{file name: line count} of generated/*.c and *.h at ``rev``."""
    names = [n for n in git("ls-tree", "--name-only", f"{rev}:generated").split() if n.endswith((".c", ".h"))]
    return {n: git("show", f"{rev}:generated/{n}").count("\n") for n in names}


def compile_seconds(rev, work):
    """{C file: CPU seconds of gcc -O2 -c} of generated/ at ``rev`` (zmpkit_module.c aside)."""
    tree = work / f"generated-{rev}"
    tree.mkdir()
    archive = subprocess.run(["git", "archive", rev, "generated"], cwd=ROOT, check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    generated = tree / "generated"
    seconds = {}
    for c in sorted(generated.glob("*.c")):
        if c.name == "zmpkit_module.c":
            continue
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(["gcc", "-std=c99", "-O2", "-fPIC", "-I", str(generated), "-c", str(c), "-o", str(tree / "x.o")],
                       check=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        seconds[c.name] = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return seconds


def install_seconds(venv, rev, work):
    """Wall seconds of pip install of ``rev`` from a fresh worktree (removed after)."""
    tree = work / f"tree-{rev}"
    git("worktree", "add", "--detach", str(tree), rev)
    env = {**os.environ, "CCACHE_DISABLE": "1", "CC": "gcc", "PIP_NO_CACHE_DIR": "1"}
    try:
        start = time.perf_counter()
        subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "--no-deps", "--no-build-isolation", str(tree)],
                       check=True, env=env, capture_output=True, text=True)
        return time.perf_counter() - start
    finally:
        subprocess.run([str(venv / "bin" / "pip"), "uninstall", "-q", "-y", "zmpkit"], check=True, capture_output=True)
        git("worktree", "remove", "--force", str(tree))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", nargs="?", default=BEFORE)
    parser.add_argument("after", nargs="?", default="HEAD")
    parser.add_argument("--repeat", type=int, default=1, help="installs of each commit (default 1)")
    parser.add_argument("--no-install", action="store_true", help="line counts and compile times only")
    args = parser.parse_args()
    revs = [git("rev-parse", "--short", r).strip() for r in (args.before, args.after)]

    lines = [c_lines(r) for r in revs]
    print(f"C lines of generated/ (*.c, *.h)   {revs[0]:>9} {revs[1]:>9}   change")
    for name in sorted(set(lines[0]) | set(lines[1])):
        a, b = (n.get(name, 0) for n in lines)
        print(f"  {name:32s} {a:9d} {b:9d}   {b - a:+7d}")
    a, b = (sum(n.values()) for n in lines)
    print(f"  {'total':32s} {a:9d} {b:9d}   {b - a:+7d} ({(b - a) / a:+.0%})")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        cpu = [compile_seconds(r, work) for r in revs]
        print(f"gcc -O2 -c, CPU s                  {revs[0]:>9} {revs[1]:>9}")
        for name in sorted(set(cpu[0]) | set(cpu[1])):
            a, b = (s.get(name, 0.0) for s in cpu)
            print(f"  {name:32s} {a:9.2f} {b:9.2f}")
        a, b = (sum(s.values()) for s in cpu)
        print(f"  {'total':32s} {a:9.2f} {b:9.2f}   ratio {b / a:.2f}")
        if args.no_install:
            return
        venv = work / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(venv / "bin" / "pip"), "install", "-q", *BUILD_DEPS], check=True)  # not timed
        seconds = {r: [] for r in revs}
        for _ in range(args.repeat):
            for r in revs:
                seconds[r].append(install_seconds(venv, r, work))
    cores = os.cpu_count()
    print(f"pip install --no-deps --no-build-isolation . (wall s, best of {args.repeat}; {cores} cores, "
          f"shared with whatever else runs)")
    best = [min(seconds[r]) for r in revs]
    print(f"  {revs[0]}: {best[0]:7.1f}   {revs[1]}: {best[1]:7.1f}   ratio {best[1] / best[0]:.2f}"
          f"   (all: {', '.join(f'{r} {s:.1f}' for r in revs for s in seconds[r])})")


if __name__ == "__main__":
    main()
