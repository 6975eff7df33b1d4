"""Generated C compiled once per test session: each generated/SOURCE.c to an object per precision
and flags, and the embedded example (examples/embedded, through its Makefile) per model, precision
and flags, each on the first test that asks (tests/c/conftest.py makes them session fixtures).

A biped's NAME.c takes 10-20 s to compile; the tests that link it, inspect its symbols or run the
example share one build instead of compiling it again each (issue 34)."""
import subprocess

from support.paths import GENERATED, ROOT

EXAMPLE = ROOT / "examples" / "embedded"
# the documented flags (docs/EMBEDDED.md, the example's Makefile), strict C99, and float's own
STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]
FLOAT = ["-DZK_REAL=float", "-Wdouble-promotion", "-Wfloat-conversion"]
REAL_FLAGS = {"double": [], "float": FLOAT}
# position independent, so that one object serves an executable and a shared library alike (it
# changes no warning, and under it a table of pointers would show as writable data: never less strict)
PIC = ["-fPIC"]
SANITIZE = ["-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all", "-g"]


def compile_c(flags, out, sources, what):
    """Run gcc; a failure fails the test with gcc's own message."""
    proc = subprocess.run(["gcc", *flags, "-I", str(GENERATED), "-o", str(out), *map(str, sources)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, f"{what}: {proc.stderr[-4000:]}"
    return out


class Objects:
    """``objects(source, real, extra)``: the object of generated/SOURCE.c compiled with the strict
    flags, ``real``'s, PIC and ``extra``, once per distinct (source, real, extra); ``compiles``
    counts the compilations made."""

    def __init__(self, directory):
        self.directory, self.built, self.compiles = directory, {}, 0

    def __call__(self, source, real="double", extra=()):
        key = (source, real, tuple(extra))
        if key not in self.built:
            out = self.directory / f"{source}-{real}-{len(self.built)}.o"
            compile_c([*STRICT, *REAL_FLAGS[real], *PIC, *extra, "-c"], out, [GENERATED / f"{source}.c"],
                      f"generated/{source}.c ({real} {' '.join(extra)})")
            self.compiles += 1
            self.built[key] = out
        return self.built[key]

    def link(self, main, out, objects, real="double", extra=()):
        """``main`` (a C source) compiled with the same flags and linked with ``objects`` and libm."""
        return compile_c([*STRICT, *REAL_FLAGS[real], *extra], out, [main, *objects, "-lm"], f"{main.name}")


class Examples:
    """``examples(model, real, extra)``: the embedded example's executable, built by its Makefile with
    the strict flags, ``real``'s and ``extra`` (EXTRA_CFLAGS), once per distinct (model, real,
    extra); ``builds`` counts the builds made."""

    def __init__(self, factory):
        self.factory, self.built, self.builds = factory, {}, 0

    def __call__(self, model, real="double", extra=()):
        key = (model, real, tuple(extra))
        if key not in self.built:
            out = self.factory.mktemp(f"walk_{model}_{real}")
            proc = subprocess.run(["make", "-s", "-C", str(EXAMPLE), f"MODEL={model}", f"REAL={real}", f"OUT={out}",
                                   f"GENERATED={GENERATED}", f"CFLAGS={' '.join(STRICT)}",  # the Makefile adds real's
                                   f"EXTRA_CFLAGS={' '.join(extra)}"], capture_output=True, text=True)
            assert proc.returncode == 0, proc.stdout + proc.stderr
            self.builds += 1
            self.built[key] = out / f"walk_{model}_{real}"
        return self.built[key]
