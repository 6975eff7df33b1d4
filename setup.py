"""Compiles generated/ into the runtime: the CPython binding ``zmpkit.runtime._zmpkit`` and
the plain C library ``zmpkit.runtime.libzmpkit`` (for casadi.external and C users)."""
import shutil
from pathlib import Path

import numpy
from setuptools import Extension, setup
from setuptools.command.build_py import build_py

GENERATED = Path("generated")
BINDING = "zmpkit_module.c"
C_SOURCES = sorted(str(p) for p in GENERATED.glob("*.c") if p.name != BINDING)
FLAGS = ["-std=c99", "-O2"]


class BuildPyWithManifest(build_py):
    """Installs generated/manifest.json beside the runtime, which reads it at load."""

    def run(self):
        super().run()
        target = Path(self.build_lib, "zmpkit", "runtime", "manifest.json")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(GENERATED / "manifest.json", target)


setup(
    ext_modules=[
        Extension("zmpkit.runtime._zmpkit", sources=C_SOURCES + [str(GENERATED / BINDING)],
                  include_dirs=[str(GENERATED), numpy.get_include()], extra_compile_args=FLAGS),
        Extension("zmpkit.runtime.libzmpkit", sources=C_SOURCES, include_dirs=[str(GENERATED)],
                  extra_compile_args=FLAGS),
    ],
    cmdclass={"build_py": BuildPyWithManifest},
)
