"""Compiles generated/ into the runtime: the CPython binding ``zmpkit.runtime._zmpkit`` and
the plain C library ``zmpkit.runtime.libzmpkit`` (for casadi.external and C users).

Stale builds cannot pass unnoticed. generated/manifest.json records a digest of every other
generated file; before compiling, this checks generated/ against it (refusing a hand-edited or
half-written tree) and compiles the manifest's own digest into both binaries as the C string
``zmpkit_build_digest``. The runtime compares that string with the digest of the manifest it
reads from its own package directory: a copy made here for a wheel (build_py), a link to
generated/manifest.json for an in-place or editable build (build_ext --inplace), so that a
generated/ regenerated but not rebuilt raises StaleBuildError at load. In a checkout, the runtime
also compares generated/ with the manifest's file digests at load (runtime/sources.py: the same
comparison this file makes before compiling), so a generated file edited after the build raises
StaleBuildError naming it.

Build speed: the sources are compiled in parallel (one job per core, the largest first), and each
object is kept in build/ under a digest of everything it is compiled from (the source, the
generated headers it includes, the command line, Python's and numpy's versions): a source that did not change
is not compiled again, neither for the second extension (the library shares the binding's C) nor
by the next ``zmpkit regenerate``.
"""
import importlib.util
import json
import os
import re
import shutil
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

GENERATED = Path("generated")
MANIFEST = GENERATED / "manifest.json"
BINDING = "zmpkit_module.c"
C_SOURCES = sorted(str(p) for p in GENERATED.glob("*.c") if p.name != BINDING)
FLAGS = ["-std=c99", "-O2"]
DIGEST_SYMBOL = "zmpkit_build_digest"  # read by zmpkit.runtime (compiled_digest)


def _load_sources():
    """runtime/sources.py, by its path (the runtime package cannot be imported before it is built):
    the comparison of generated/ with its manifest that the runtime repeats at load in a checkout."""
    spec = importlib.util.spec_from_file_location("zmpkit_setup_sources", Path("runtime", "sources.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


SOURCES = _load_sources()
_digest = SOURCES.digest


def _with_local_headers(source, seen=None):
    """The bytes of ``source`` and of every header it includes from generated/ ("..."), recursively."""
    seen = set() if seen is None else seen
    data = source.read_bytes()
    out = [source.name.encode(), data]
    for name in re.findall(rb'^\s*#\s*include\s+"([^"]+)"', data, re.M):
        header = GENERATED / name.decode()
        if header.is_file() and header not in seen:
            seen.add(header)
            out.append(_with_local_headers(header, seen))
    return b"\0".join(out)


def cached_parallel_compile(compiler, cache, used):
    """``compiler.compile`` with each source compiled on its own (up to one job per core, the
    largest first) and its object reused from ``cache`` when what it is compiled from is
    unchanged; ``used`` collects (source, the name of its cached object)."""
    serial = compiler.compile

    def compile(sources, output_dir=None, macros=None, include_dirs=None, debug=False, extra_preargs=None,
                extra_postargs=None, depends=None):
        objects = compiler.object_filenames(sources, strip_dir=False, output_dir=output_dir)
        command = repr((compiler.compiler_so, macros, include_dirs, debug, extra_preargs, extra_postargs,
                        sys.version, numpy.__version__)).encode()

        def one(source, obj):
            cached = cache / f"{_digest(_with_local_headers(Path(source)) + command)}.o"
            if cached.is_file():
                Path(obj).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(cached, obj)
            else:
                serial([source], output_dir, macros, include_dirs, debug, extra_preargs, extra_postargs, depends)
                partial = cached.with_suffix(f".{os.getpid()}.tmp")
                shutil.copyfile(obj, partial)
                os.replace(partial, cached)
            used.add((source, cached.name))

        jobs = sorted(zip(sources, objects), key=lambda job: -os.path.getsize(job[0]))
        cache.mkdir(parents=True, exist_ok=True)
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
            for future in [pool.submit(one, *job) for job in jobs]:
                future.result()  # a compile error is raised here
        return objects

    return compile


def verified_manifest_digest():
    """The digest of generated/manifest.json, once every file it lists matches it."""
    text = MANIFEST.read_bytes()
    recorded = json.loads(text).get("sources")
    if recorded is None:
        raise SystemExit("error: generated/manifest.json records no file digests (an older zmpkit "
                         "regenerate wrote it): run zmpkit regenerate")
    problems = SOURCES.differences(GENERATED, recorded)
    if problems:
        raise SystemExit(f"error: generated/ does not match generated/manifest.json ({'; '.join(problems)}): "
                         "edited by hand or half-written; run zmpkit regenerate (never edit generated/)")
    return _digest(text)


class BuildExtWithDigest(build_ext):
    """Compiles the manifest's digest into both binaries; in place, links the manifest beside them."""

    def run(self):
        unit = Path(self.build_temp, "zmpkit_build_digest.c")
        code = (f"/* setup.py: the digest of the generated/manifest.json these binaries were built from */\n"
                f'const char {DIGEST_SYMBOL}[] = "{verified_manifest_digest()}";\n')
        unit.parent.mkdir(parents=True, exist_ok=True)
        if not unit.is_file() or unit.read_text() != code:  # unchanged: an up-to-date build is skipped
            unit.write_text(code)
        for ext in self.extensions:
            if str(unit) not in ext.sources:
                ext.sources.append(str(unit))
        super().run()

    def build_extensions(self):
        cache, used = Path(self.build_temp, "object-cache"), set()
        self.compiler.compile = cached_parallel_compile(self.compiler, cache, used)
        super().build_extensions()
        if {source for ext in self.extensions for source in ext.sources} <= {source for source, _ in used}:
            keep = {name for _, name in used}
            for stale in cache.glob("*"):  # every extension was compiled: keep only this build's objects
                if stale.name not in keep:
                    stale.unlink()

    def copy_extensions_to_source(self):
        super().copy_extensions_to_source()
        package = Path(self.get_finalized_command("build_py").get_package_dir("zmpkit.runtime"))
        target, tmp = package / "manifest.json", package / ".manifest.json.tmp"
        if tmp.is_symlink() or tmp.exists():
            tmp.unlink()
        try:
            tmp.symlink_to(os.path.relpath(MANIFEST, package))
        except OSError:  # no symlinks here: a copy (zmpkit regenerate rebuilds after every change)
            shutil.copyfile(MANIFEST, tmp)
        os.replace(tmp, target)


class BuildPyWithManifest(build_py):
    """Installs generated/manifest.json beside the runtime, which reads it at load."""

    def run(self):
        super().run()
        target = Path(self.build_lib, "zmpkit", "runtime", "manifest.json")
        target.parent.mkdir(parents=True, exist_ok=True)
        if target.is_symlink():
            target.unlink()
        shutil.copyfile(MANIFEST, target)


setup(
    ext_modules=[
        Extension("zmpkit.runtime._zmpkit", sources=C_SOURCES + [str(GENERATED / BINDING)],
                  include_dirs=[str(GENERATED), numpy.get_include()], extra_compile_args=FLAGS),
        # the same include path as the binding (numpy's unused here): the same objects, compiled once
        Extension("zmpkit.runtime.libzmpkit", sources=C_SOURCES, include_dirs=[str(GENERATED), numpy.get_include()],
                  extra_compile_args=FLAGS),
    ],
    cmdclass={"build_py": BuildPyWithManifest, "build_ext": BuildExtWithDigest},
)
