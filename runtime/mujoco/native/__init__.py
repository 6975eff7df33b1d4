"""The MuJoCo closed loop in C (issue 31, "Speed"): loop.c, the driver's sample over MuJoCo's C API,
and senses.c, the robot's sensor models both loops run (runtime/mujoco/sensors.py calls them),
built on first use against the mujoco wheel's own headers and library.

:func:`library` compiles loop.c once per (source, compiler, flags, MuJoCo) into ``_native/`` beside the
compiled runtime (``zmpkit.runtime._zmpkit``) and loads it; :mod:`.walk` runs a walk through it. The
Python loop (runtime/mujoco/driver.py, ``native=False``) is the reference it equals sample for sample.
A missing compiler, header or MuJoCo library, or a compile error, is one line naming it."""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
from functools import lru_cache
from pathlib import Path

from ... import _zmpkit, sources
from ..engine import import_mujoco

HERE = Path(__file__).parent
SOURCES = (HERE / "loop.c", HERE / "senses.c")
HEADERS = (HERE / "senses.h",)
# -ffp-contract=off: no fused multiply-add, so the arithmetic is the Python loop's, rounding for rounding
FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror")
NO_NATIVE = "or give native=False (the Python loop)"


def cache_dir():
    """Where the built loop is kept: ``_native/`` beside the compiled runtime."""
    return Path(_zmpkit.__file__).resolve().parent / "_native"


def _mujoco_parts():
    """(MuJoCo's version, its include folder, its shared library) from the installed wheel."""
    mujoco = import_mujoco()
    root = Path(mujoco.__file__).resolve().parent
    header = root / "include" / "mujoco" / "mujoco.h"
    if not header.is_file():
        raise RuntimeError(f"the native MuJoCo loop needs MuJoCo's C header {header}, which is missing: "
                           f"reinstall mujoco, {NO_NATIVE}")
    found = sorted(root.glob("libmujoco.so*"))
    if not found:
        raise RuntimeError(f"the native MuJoCo loop needs MuJoCo's shared library libmujoco.so* in {root}, which "
                           f"has none (the native loop is built on Linux): {NO_NATIVE}")
    return mujoco.__version__, root / "include", found[0]


@lru_cache(maxsize=None)
def library():
    """The built loop (ctypes.PyDLL: the GIL held, so MuJoCo's warnings reach the Python handler that
    :func:`engine.warnings_kept` installs), compiled first if it is not in :func:`cache_dir`."""
    version, include, mujoco_lib = _mujoco_parts()
    compiler = os.environ.get("CC", "gcc")
    command = [compiler, *FLAGS, f"-I{include}", "-o", None, *map(str, SOURCES), f"-L{mujoco_lib.parent}",
               f"-l:{mujoco_lib.name}", f"-Wl,-rpath,{mujoco_lib.parent}", "-lm"]
    key = sources.digest(b"".join(f.read_bytes() for f in (*SOURCES, *HEADERS)) + repr((command, version)).encode())
    target = cache_dir() / f"zk_native_{key}.so"
    if not target.is_file():
        if shutil.which(compiler) is None:
            raise RuntimeError(f"the native MuJoCo loop is built on first use with a C compiler: {compiler!r} is not "
                               f"on PATH (install gcc, or set CC), {NO_NATIVE}")
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RuntimeError(f"the native MuJoCo loop cannot be built into {target.parent} ({exc.strerror or exc}): "
                               f"{NO_NATIVE}") from None
        partial = target.with_suffix(f".{os.getpid()}.tmp")
        command[command.index(None)] = str(partial)
        built = subprocess.run(command, capture_output=True, text=True)
        if built.returncode:
            first = next((line for line in built.stderr.splitlines() if "error" in line), built.stderr.strip())
            raise RuntimeError(f"the native MuJoCo loop did not compile ({compiler}): {first}")
        os.replace(partial, target)
    lib = ctypes.PyDLL(str(target))
    lib.zk_native_walk.restype = ctypes.c_int
    lib.zk_native_walk.argtypes = [ctypes.c_void_p] * 18  # the model, its data, the 15 arrays of walk.run, the senses
    lib.zk_native_bare.restype = None
    lib.zk_native_bare.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int64]
    lib.zk_native_replay.restype = None
    lib.zk_native_replay.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int64, ctypes.c_int64]
    p, i64, f64 = ctypes.c_void_p, ctypes.c_int64, ctypes.c_double
    for fn, result, args in (("zk_senses_bytes", i64, []), ("zk_senses_init", None, [p, p, p, ctypes.c_uint64]),
                             ("zk_senses_width", i64, [p]), ("zk_senses_start", None, [p, p, p]),
                             ("zk_senses_read", None, [p, p, p, p]), ("zk_senses_record", None, [p, p, i64, p]),
                             ("zk_senses_levels", None, [p, p, i64, p]), ("zk_seed", None, [p, ctypes.c_uint64, i64]),
                             ("zk_normal", f64, [p]), ("zk_quantise", f64, [f64, f64]),
                             ("zk_quaternion_pitch", f64, [p]), ("zk_sole", None, [f64] * 6 + [p]),
                             ("zk_rate_filter", None, [i64, f64, f64, p, p, p]),
                             ("zk_delay", None, [p, i64, i64, p, p, p])):
        getattr(lib, fn).restype, getattr(lib, fn).argtypes = result, args
    return lib


def names(lib, what):
    """The names loop.c lists for ``what`` (real, int, function, sample), in its order."""
    text = ctypes.string_at(ctypes.addressof(ctypes.c_char.in_dll(lib, f"zk_native_{what}_names"))).decode()
    return [name for name in text.split(",") if name]
