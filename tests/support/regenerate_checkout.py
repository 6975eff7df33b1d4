"""Helpers of the regenerate tests: a copy of the checkout's tracked files, and running regenerate."""
import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

from support.paths import ROOT

# What deriving needs; building adds setup.py and runtime/.
DERIVE = ("pyproject.toml", "derive/", "generated/")
BUILD = DERIVE + ("setup.py", "runtime/", "README.md")
MAIN = "import sys; from zmpkit.derive.codegen.regenerate import main; sys.exit(main(sys.argv[1:]))"


def copy_checkout(dest, prefixes=DERIVE):
    """The tracked files of the checkout (as in its working tree) under ``prefixes``, into ``dest``."""
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for name in filter(None, listed.decode().split("\0")):
        source = ROOT / name
        if name.startswith(prefixes) and source.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, dest / name)
    return dest


def environment(**extra):
    """The test's environment without PYTHONHASHSEED (regenerate must set it itself)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONHASHSEED"}
    env.update(extra)
    return env


def regenerate(root, *args, cwd=None, env=None, build=False):
    """Run ``zmpkit regenerate --root ROOT ARGS`` as the console script would (no cwd on sys.path)."""
    cmd = [sys.executable, "-P", "-c", MAIN, "--root", str(root), *([] if build else ["--no-build"]), *args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd or ROOT, env=env or environment())


def load_regenerate_module(root=ROOT):
    """derive/codegen/regenerate.py loaded by path: no zmpkit.derive, no sympy."""
    spec = importlib.util.spec_from_file_location("_regenerate_under_test", root / "derive/codegen/regenerate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def tree(path):
    """{name: bytes} of a directory's entries (a subdirectory as None)."""
    return {p.name: (p.read_bytes() if p.is_file() else None) for p in sorted(Path(path).iterdir())}
