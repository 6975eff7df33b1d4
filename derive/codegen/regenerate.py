"""``zmpkit regenerate``: rederive, rewrite generated/ atomically, rebuild the runtime in place.

``--check`` writes nothing and exits 1 naming every file that differs. Runs with
PYTHONHASHSEED=0 (re-executing itself if needed) so that nothing in the derivation can
depend on set order: two runs write byte-identical files.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


class RootError(ValueError):
    pass


def find_root(root=None):
    root = Path(root or os.getcwd()).resolve()
    pyproject = root / "pyproject.toml"
    if not (pyproject.is_file() and 'name = "zmpkit"' in pyproject.read_text()
            and (root / "derive").is_dir()):
        raise RootError(f"{root} is not the zmpkit repository root (no pyproject.toml naming zmpkit "
                        "beside derive/): run from the repository root or pass --root DIR")
    return root


def _existing(generated):
    if not generated.is_dir():
        return {}
    return {p.name: p.read_text() for p in sorted(generated.iterdir()) if p.is_file()}


def differences(current, wanted):
    """Names of files that would change: differing, missing, or not generated any more."""
    names = sorted(set(current) | set(wanted))
    return [n for n in names if current.get(n) != wanted.get(n)]


def swap_in(generated, files):
    """Write ``files`` into a sibling temporary directory, then swap it in whole."""
    tmp = Path(tempfile.mkdtemp(prefix=".generated-", dir=generated.parent))
    try:
        for name, text in files.items():
            (tmp / name).write_text(text)
        old = generated.with_name(".generated-old")
        if old.exists():
            shutil.rmtree(old)
        if generated.exists():
            generated.rename(old)
        tmp.rename(generated)
        if old.exists():
            shutil.rmtree(old)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)


def rebuild(root):
    """Compile generated/ into the runtime package in place (what pip install -e . builds)."""
    cmd = [sys.executable, "setup.py", "-q", "build_ext", "--inplace"]
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    if proc.returncode:
        raise RuntimeError(f"building the runtime failed:\n{proc.stdout}\n{proc.stderr}")


def run(model=None, check=False, root=None, build=True, out=print):
    if os.environ.get("PYTHONHASHSEED") != "0":
        env = dict(os.environ, PYTHONHASHSEED="0")
        argv = [sys.executable, "-m", "zmpkit.derive.codegen.regenerate"]
        argv += (["--model", model] if model else []) + (["--check"] if check else [])
        argv += ["--root", str(find_root(root))] + ([] if build else ["--no-build"])
        return subprocess.run(argv, env=env).returncode
    from .generate import render

    root = find_root(root)
    generated = root / "generated"
    current = _existing(generated)
    previous = json.loads(current["manifest.json"]) if model and "manifest.json" in current else None
    if model and previous is None:
        raise RootError("--model needs an existing generated/manifest.json; run zmpkit regenerate first")
    start = time.perf_counter()
    out(f"zmpkit regenerate: {root}")
    files = render([model] if model else None, previous=previous, progress=out)
    if model:
        files = {**current, **files}
    changed = differences(current, files)
    if check:
        if changed:
            out("generated/ is out of date; these files differ from what zmpkit regenerate writes:")
            for name in changed:
                out(f"  generated/{name}")
            return 1
        out(f"generated/ is up to date ({len(files)} files, {time.perf_counter() - start:.2f} s)")
        return 0
    swap_in(generated, files)
    out(f"  wrote generated/ ({len(files)} files, {len(changed)} changed)  {time.perf_counter() - start:5.2f} s")
    if build:
        t0 = time.perf_counter()
        rebuild(root)
        out(f"  rebuilt the runtime in place  {time.perf_counter() - t0:5.2f} s")
    out(f"done in {time.perf_counter() - start:.2f} s")
    return 0


def main(argv=None):
    import argparse
    parser = argparse.ArgumentParser(prog="zmpkit regenerate", description=__doc__)
    add_arguments(parser)
    args = parser.parse_args(argv)
    return command(args)


def add_arguments(parser):
    parser.add_argument("--model", help="rederive only this model (the others keep their manifest entries)")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 naming files that differ")
    parser.add_argument("--root", help="the repository root (default: the current directory)")
    parser.add_argument("--no-build", action="store_true", help="do not rebuild the compiled runtime")


def command(args):
    try:
        return run(args.model, args.check, args.root, build=not args.no_build)
    except (RootError, ValueError) as exc:
        print(f"zmpkit regenerate: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
