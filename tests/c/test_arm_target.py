"""The generated C on a Cortex-M4F (single-precision FPU): every model's float build compiled for
it by arm-none-eabi-gcc with the strict flags, and the closed-loop example run under QEMU
(mps2-an386) against the host's float build.

The flags are examples/embedded/Makefile's (`make -s TARGET=arm flags`), the one place they are
written. Skipped, with the reason, only where the toolchain is not installed; .ci/run installs it."""
import importlib.util
import re
import shutil
import subprocess

import pytest

from support.paths import GENERATED
from zmpkit import runtime

pytestmark = pytest.mark.slow  # cross-compiles every model's C and runs each walk in QEMU

EXAMPLE = GENERATED.parent / "examples" / "embedded"
SAME_TRIG = GENERATED.parent / "tests" / "support" / "fixtures" / "same_trig.c"
MODELS = sorted(runtime.manifest()["models"])
WALKS = sorted(name for name, entry in runtime.manifest()["models"].items() if entry["rollout"])
TOOLS = ("arm-none-eabi-gcc", "arm-none-eabi-nm", "qemu-system-arm")
MISSING = [tool for tool in TOOLS if shutil.which(tool) is None]
if MISSING:
    pytestmark = [pytestmark, pytest.mark.skip(
        reason=f"{', '.join(MISSING)} not installed (Debian: apt-get install gcc-arm-none-eabi "
               "libnewlib-arm-none-eabi qemu-system-arm)")]
# a soft-float double routine of libgcc (__aeabi_dadd, __aeabi_f2d, __aeabi_d2f, __aeabi_i2d ...)
SOFT_DOUBLE = re.compile(r"__aeabi_(d\w*|\w*2d)$")


def make(*args):
    proc = subprocess.run(["make", "-s", "-C", str(EXAMPLE), f"GENERATED={GENERATED}", *args],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def double_math(header):
    """The double names of the libm functions the header's float build calls as float ones
    (ZK_SIN sinf -> sin, ...): read from its rendered prelude, the list the generator writes."""
    return {name[:-1] for name in re.findall(r"#define ZK_[A-Z]+ (\w+f)\b", header.read_text())}


def doubles(symbols, header):
    """The symbols that are a double routine: soft double arithmetic or a double libm function."""
    math = double_math(header)
    return sorted(s for s in symbols if SOFT_DOUBLE.match(s) or s in math)


def undefined(obj):
    out = subprocess.run(["arm-none-eabi-nm", "-u", str(obj)], capture_output=True, text=True, check=True).stdout
    return [line.split()[-1] for line in out.splitlines() if line.strip()]


@pytest.mark.parametrize("model", MODELS)
def test_float_build_calls_no_double_routine(model, tmp_path):
    """NAME.c and NAME_rollout.c compile for the Cortex-M4F with -Werror -pedantic -Wdouble-promotion
    and call only float routines: no __aeabi_d* (soft double), no sin/cos/fmin/fmax (sinf ...)."""
    flags = make("TARGET=arm", "flags").split()
    header = GENERATED / f"{model}.h"
    sources = [GENERATED / f"{model}.c"] + ([GENERATED / f"{model}_rollout.c"] if (
        GENERATED / f"{model}_rollout.c").exists() else [])
    assert double_math(header) >= {"sin", "cos", "sqrt", "fmin", "fmax"}
    for source in sources:
        obj = tmp_path / (source.stem + ".o")
        proc = subprocess.run([*flags, f"-I{GENERATED}", "-c", str(source), "-o", str(obj)],
                              capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        assert doubles(undefined(obj), header) == [], source.name


def run_csv(target, model, out):
    """The example's CSV for 10 s, built for the target with the same float trig on both sides."""
    return make(f"TARGET={target}", f"MODEL={model}", "REAL=float", f"OUT={out}",
                f"EXTRA_SOURCES={SAME_TRIG}", "SECONDS=10", "run")


@pytest.mark.parametrize("model", WALKS)
def test_qemu_walk_equals_the_host_float_build(model, tmp_path):
    """The closed-loop example on the Cortex-M4F (QEMU) prints the host's float CSV byte for byte,
    10 s of samples, when both call the same sinf/cosf (tests/support/fixtures/same_trig.c): the generated
    C computes the same float arithmetic on both. Each libm's own sinf differs by an ulp at some
    angles, and a walk amplifies an ulp (docs/EMBEDDED.md)."""
    host = run_csv("host", model, tmp_path)
    arm = run_csv("arm", model, tmp_path)
    elf = (tmp_path / f"walk_{model}_float_arm.elf").read_bytes()
    assert elf[:4] == b"\x7fELF" and int.from_bytes(elf[18:20], "little") == 40  # e_machine EM_ARM
    assert len(host.splitlines()) == 10_002  # the header and t = 0, 1 ms, ..., 10 s
    assert arm == host


_spec = importlib.util.spec_from_file_location("zmpkit_embedded_arm", GENERATED.parent / "benchmarks" / "embedded_arm.py")
embedded_arm = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(embedded_arm)


def defined(elf):
    out = subprocess.run(["arm-none-eabi-nm", "--defined-only", str(elf)], capture_output=True, text=True,
                         check=True).stdout
    return [line.split()[-1] for line in out.splitlines() if line.strip()]


@pytest.mark.parametrize("model", WALKS)
def test_linked_step_and_rollout_hold_no_double_routine(model, tmp_path):
    """A minimal image linking only the controller step (where the model has one) or only the rollout
    (examples/embedded/arm/measure.c, as benchmarks/embedded_arm.py sizes them), newlib's libm and
    start included: no soft double routine and no double libm function in it, only sinf, cosf ..."""
    layout = runtime.manifest()["models"][model]["rollout"]
    header = GENERATED / f"{model}.h"
    for only in ([1, 2] if "controller" in layout else [2]):
        symbols = defined(embedded_arm.build(model, layout, tmp_path, only))
        assert {"sinf", "cosf"} & set(symbols) or model == "point_mass"
        assert doubles(symbols, header) == [], only
