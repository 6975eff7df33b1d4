"""The generated rollouts and examples/embedded at the edges of their arguments (issue 35, defects 6, 7).

Every model of the manifest with a rollout, none named here, built with AddressSanitizer and
UndefinedBehaviorSanitizer (float-cast-overflow named too: GCC's -fsanitize=undefined leaves it out,
and the float-to-integer casts of SECONDS are what it catches), every report fatal:

- NAME_rollout given no room (n_max <= 0) writes *n_out = 0 and touches no row, as NAME_rollout.h says;
- the example either runs (exit 0, the CSV of t = 0, dt, ..., SECONDS) or refuses its argument with one
  line on stderr, nothing on stdout and exit 2: SECONDS must be a number > 0 whose samples, SECONDS / dt
  + 1, are at most the manifest's max_samples, the cap the runtime's rollouts enforce
  (runtime.walk.horizon); the same on random strings and floats (Hypothesis).

All slow: each compiles C."""
import ctypes
import math
import re
import subprocess

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from support.compiled import SANITIZE
from zmpkit import runtime

pytestmark = pytest.mark.slow

MANIFEST = runtime.manifest()
MODELS = sorted(name for name, entry in MANIFEST["models"].items() if entry["rollout"])
MAX_SAMPLES = MANIFEST["max_samples"]
POISON = -12345


def kind(model):
    return MANIFEST["rollouts"][MANIFEST["models"][model]["rollout"]["kind"]]


def default_dt(model):
    """The rollout's default dt [s], as the manifest's option table gives it (the example runs at it)."""
    return next(o["default"] for o in kind(model)["options"] if o["name"] == "dt")


def header(model):
    """The CSV header the example prints: the record's columns, a column of k values as name[i]."""
    return ",".join(c["name"] if c["size"] == 1 else f"{c['name']}[{i}]"
                    for c in MANIFEST["models"][model]["rollout"]["record"] for i in range(c["size"]))


def accepted(seconds, dt):
    """Whether SECONDS is a duration the example runs: the runtime's rule (runtime.walk.horizon)."""
    return math.isfinite(seconds) and seconds > 0 and seconds / dt + 1 <= MAX_SAMPLES


@pytest.fixture(scope="session")
def example(examples):
    """example(model) -> examples/embedded built under the sanitizers (once a session: conftest.py)."""
    return lambda model: examples(model, "double", SANITIZE)


def run(exe, *args):
    return subprocess.run([str(exe), *args], capture_output=True, text=True, errors="replace", timeout=300)


def assert_refused(proc, what):
    assert proc.returncode == 2, f"{what}: exit {proc.returncode}, stderr {proc.stderr[-2000:]!r}"
    assert proc.stdout == "", f"{what}: refused but printed {proc.stdout[:200]!r}"
    assert proc.stderr.endswith("\n") and proc.stderr.count("\n") == 1, f"{what}: not one line: {proc.stderr!r}"


def assert_ran(proc, model, seconds, what):
    """Exit 0, the header, finite samples at t = k dt, as many as the runtime counts for SECONDS (fewer
    only when a walk completed its steps first), and the one event line on stderr saying so."""
    dt = default_dt(model)
    assert proc.returncode == 0, f"{what}: exit {proc.returncode}, stderr {proc.stderr[-2000:]!r}"
    first, *rows = proc.stdout.splitlines()
    assert first == header(model)
    asked = re.escape(f"{seconds:g}")  # main.c's %g
    line = re.fullmatch(rf"{model}: (ran the {asked} s asked|walked the steps asked): (\d+) samples to t = \S+ s "
                        r"\(event (none|timeout)\)\n", proc.stderr)
    assert line, f"{what}: stderr {proc.stderr!r}"
    wanted = int(round(seconds / dt)) + 1  # runtime.walk.horizon's count
    assert int(line.group(2)) == len(rows) >= 1
    assert (line.group(3) == "timeout") <= line.group(1).startswith("ran")  # a timeout here is the time asked
    if line.group(1).startswith("ran"):  # ran all of SECONDS
        assert len(rows) == wanted, f"{what}: {len(rows)} samples, the runtime's count is {wanted}"
    else:  # the walk completed its steps first
        assert len(rows) < wanted, f"{what}: {len(rows)} samples and event none, for {wanted}"
    for k in sorted({0, len(rows) - 1}):
        values = [float(v) for v in rows[k].split(",")]
        assert len(values) == first.count(",") + 1 and all(map(math.isfinite, values))
        assert values[0] == pytest.approx(k * dt, abs=1e-9)


def no_room_source(model):
    """A main calling MODEL_rollout at its defaults with no room (n_max 0, -1, the most negative) and
    rec NULL, so that any row written is a fault; *n_out poisoned before each call, printed after."""
    upper = model.upper()
    return "\n".join([
        "#include <stdio.h>", f'#include "{model}_rollout.h"', "int main(void) {",
        f"  zk_real p[ZK_{upper}_N_P], opt[ZK_{upper}_N_OPT];",
        "  const zk_index none[3] = {0, -1, -0x7fffffffffffffffLL - 1};",
        "  zk_index n_out;",
        "  int i;",
        f"  if ({model}_defaults(p, opt)) return 3;",
        "  for (i = 0; i < 3; ++i) {",
        f"    n_out = {POISON};",
        f"    (void){model}_rollout(p, opt, NULL, none[i], &n_out, NULL);",
        '    printf("%lld\\n", (long long)n_out);',
        "  }",
        "  return 0;", "}"]) + "\n"


@pytest.mark.parametrize("model", MODELS)
def test_rollout_with_no_room_writes_zero_rows(model, tmp_path, objects):
    """n_max <= 0: *n_out = 0 (not left as it was) and no row touched, for every model's rollout."""
    main = tmp_path / "no_room.c"
    main.write_text(no_room_source(model))
    sanitized = [objects(model, "double", SANITIZE), objects(f"{model}_rollout", "double", SANITIZE)]
    exe = objects.link(main, tmp_path / "no_room", sanitized, extra=SANITIZE)
    proc = run(exe)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["0", "0", "0"], \
        f"{model}_rollout with n_max 0, -1, LLONG_MIN left *n_out = {proc.stdout.split()}"


REFUSED = ["0", "-0", "-1", "-1e-300", "nan", "-nan", "NAN(12)", "inf", "-inf", "infinity", "1e30", "1e309",
           "144115188075855.88", "9.3e18", "abc", "5x", "1,5", "10 s", "", " ", "0x", "--", "\x7f", "1\n2"]
RAN = ["1e-300", "5e-324", "0.0004", "0.0006", "0.0025", "0x1p-3", "1"]  # 0.0025 s: 2.5 samples, a tie to even


@pytest.mark.parametrize("model", MODELS)
def test_example_at_extreme_arguments(model, example):
    """Zero, negative, tiny, huge, NaN, infinite, non-numeric, too many: each runs or is refused,
    never a sanitizer report, a wrapped size or an undefined cast."""
    exe, dt = example(model), default_dt(model)
    for arg in REFUSED:
        assert_refused(run(exe, arg), f"{model} {arg!r}")
    for args in (["1", "2"], ["abc", "1"], ["1", ""]):
        assert_refused(run(exe, *args), f"{model} {args}")
    for arg in RAN:
        assert_ran(run(exe, arg), model, float.fromhex(arg) if arg.startswith("0x") else float(arg), f"{model} {arg}")
    # the cap itself: the next float past the largest SECONDS the runtime's rule accepts is refused; that
    # largest one runs for a walk, which ends at its steps (the point mass would print all 2e7 rows)
    most = (MAX_SAMPLES - 1) * dt
    while not accepted(most, dt):
        most = math.nextafter(most, 0)
    while accepted(math.nextafter(most, math.inf), dt):
        most = math.nextafter(most, math.inf)
    assert_refused(run(exe, repr(math.nextafter(most, math.inf))), f"{model} just past the cap")
    if kind(model)["horizon"]["rule"] == "walk":
        assert_ran(run(exe, repr(most)), model, most, f"{model} at the cap")


WALK = next(m for m in MODELS if kind(m)["horizon"]["rule"] == "walk")  # any duration is a short run
NUMBERS = st.floats(allow_nan=True, allow_infinity=True) | st.floats(-1e3, 1e3) | st.floats(0, 1e-2)


@settings(max_examples=40, deadline=None)
@given(value=NUMBERS, style=st.sampled_from(["{!r}", "{:g}", "{:.3e}", "{:.17g}", "{:+f}"]))
def test_example_on_random_numbers(value, style, example):
    """A number as text either runs (exactly when the runtime's rule accepts it) or is refused."""
    text = style.format(value)
    proc = run(example(WALK), text)
    if accepted(float(text), default_dt(WALK)):
        assert_ran(proc, WALK, float(text), text)
    else:
        assert_refused(proc, text)


LIBC = ctypes.CDLL(None)
LIBC.strtod.restype, LIBC.strtod.argtypes = ctypes.c_double, [ctypes.c_char_p, ctypes.POINTER(ctypes.c_char_p)]


def strtod(text):
    """C's strtod of the whole argument, as the example reads SECONDS: the number, or None when it reads
    none or stops before the end."""
    data, end = text.encode(), ctypes.c_char_p()
    value = LIBC.strtod(data, ctypes.byref(end))
    return value if data and end.value == b"" else None  # no conversion leaves end at the start


@settings(max_examples=40, deadline=None)
@given(text=st.text(st.characters(codec="utf-8", exclude_characters="\x00"), max_size=12)
       | st.from_regex(r"\A[ +-]?[0-9.eExXpP]{0,8}[a-z%]?\Z"))
def test_example_on_random_strings(text, example):
    """Any argument: the whole of it a number the runtime's rule accepts, and the run's output is sane;
    anything else, one line on stderr and exit 2."""
    proc, seconds = run(example(WALK), text), strtod(text)
    if seconds is not None and accepted(seconds, default_dt(WALK)):
        assert_ran(proc, WALK, seconds, repr(text))
    else:
        assert_refused(proc, repr(text))
