"""One model's C alone: NAME.c and NAME.h with a tiny main, strict C99, double and float.

The main (written here from the manifest) calls every typed NAME_FN_eval at one point and
prints the outputs; they are compared with the runtime at the same point. The point's values
are multiples of 1/64, exact in float, so the float build is compared on arithmetic alone."""
import subprocess

import numpy as np
import pytest
from numpy.testing import assert_allclose

from support.paths import GENERATED
from test_generated import float_tolerance
from zmpkit import runtime

# compiles every model's C, the bipeds' in 10-20 s each: once per precision (the objects fixture)
pytestmark = pytest.mark.slow

MODELS = sorted(runtime.manifest()["models"])
# libm's double routines (util.jinja's real_prelude maps each to its float twin, NAMEf, in float)
DOUBLE_MATH = {"sin", "cos", "sincos", "tan", "asin", "acos", "atan", "exp", "log", "sqrt", "fabs", "sinh", "cosh",
               "tanh", "fmin", "fmax"}


# achieved: 4.5e-6 (articulated forward_dynamics), 3.5e-6 (articulated_biped zmp_constraint), 3.4e-6
# (prismatic_biped zmp_reaction, since its 3 g swing foot) where a solve amplifies (test_generated.SOLVES),
# <= 1.1e-7 for every other function; bounds ~20x those
EMBEDDED_FLOAT_TOL = {"solves": 1e-4, "other": 2e-6}


def point(entry, fn):
    """Values for every input port of fn but p: q in the leg's working range, the rest small."""
    rng = np.random.default_rng(len(fn["symbol"]))
    values = []
    for port in fn["inputs"][:-1]:
        limits = [c["limits"] for c in entry["coordinates"]] if port["name"] == "q" else [None] * port["size"]
        v = [rng.uniform(*(lim if lim else (0.1, 0.5))) for lim in limits]
        values.append(np.round(np.array(v) * 64) / 64)
    return values


def main_source(model, entry, nan_input=False):
    lines = ['#include <stdio.h>', f'#include "{model}.h"', "int main(void) {", "  int code;"]
    p = ", ".join(f"(zk_real){float(x['value'])!r}" for x in entry["parameters"])
    lines.append(f"  const zk_real p[{len(entry['parameters'])}] = {{{p}}};")
    for fn in entry["functions"]:
        lines.append("  {")
        for port, v in zip(fn["inputs"][:-1], point(entry, fn)):
            v = np.full_like(v, np.nan) if nan_input else v
            values = ", ".join("NAN" if np.isnan(x) else f"(zk_real){float(x)!r}" for x in v)
            lines.append(f"    const zk_real {port['name']}[{port['size']}] = {{{values}}};")
        for port in fn["outputs"]:
            lines.append(f"    zk_real {port['name']}[{port['size']}];")
        args = ", ".join(port["name"] for port in fn["inputs"] + fn["outputs"])
        lines.append(f"    code = {fn['symbol']}_eval({args});")
        lines.append(f'    printf("{fn["symbol"]} %d", code);')
        for port in fn["outputs"]:
            for j in range(port["size"]):
                lines.append(f'    printf(" %.17g", (double){port["name"]}[{j}]);')
        lines.append('    printf("\\n");')
        lines.append("  }")
    lines += ["  return 0;", "}"]
    return "\n".join(lines) + "\n"


def build_and_run(model, tmp_path, objects, real, nan_input=False):
    entry = runtime.manifest()["models"][model]
    main = tmp_path / "main.c"
    main.write_text(main_source(model, entry, nan_input))
    # NAME.c alone: linking needs nothing but libm
    exe = objects.link(main, tmp_path / model, [objects(model, real)], real)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return entry, {line.split()[0]: (int(line.split()[1]), np.array(line.split()[2:], dtype=float))
                   for line in out.splitlines()}


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("model", MODELS)
def test_one_model_alone_matches_runtime(model, real, tmp_path, objects):
    entry, got = build_and_run(model, tmp_path, objects, real)
    leg = runtime.load(model)
    for fn in entry["functions"]:
        want = getattr(leg, fn["name"])(*point(entry, fn))
        want = np.concatenate([np.ravel(w) for w in (want if isinstance(want, tuple) else (want,))])
        code, values = got[fn["symbol"]]
        assert code == 0, fn["symbol"]
        if real == "double":  # the same C and flags as the runtime's: achieved bit-identical; 2 ulp allowed
            assert_allclose(values, want, rtol=4.5e-16, atol=0, err_msg=fn["symbol"])
        else:  # float, relative to max(1, |value|), at this one point
            error = np.max(np.abs(values - want) / np.maximum(1.0, np.abs(want)))
            assert error < float_tolerance(fn["name"], EMBEDDED_FLOAT_TOL), fn["symbol"]


def state_port(entry, fn):
    """The name of fn's port that holds the coordinates (its first input of their number), or None."""
    return next((p["name"] for p in fn["inputs"][:-1] if p["size"] == len(entry["coordinates"])), None)


def with_eval_at(model, entry):
    """The functions of a model that NAME.h declares a NAME_FN_eval_at for: every one with a port
    holding the coordinates."""
    header = (GENERATED / f"{model}.h").read_text()
    at = [fn for fn in entry["functions"] if f"int {fn['symbol']}_eval_at(const zk_real* sc, " in header]
    assert at == [fn for fn in entry["functions"] if state_port(entry, fn)]
    return at


def eval_at_source(model, entry):
    """A main printing, for every function with an eval_at, its outputs by NAME_FN_eval and by
    NAME_FN_eval_at(NAME_state_trig(q)) as hex floats (exact), at point() and with q[0] NaN (q: the
    port holding the coordinates)."""
    p = ", ".join(f"(zk_real){float(x['value'])!r}" for x in entry["parameters"])
    lines = ['#include <stdio.h>', f'#include "{model}.h"', "int main(void) {", "  int code, j;",
             f"  const zk_real p[{len(entry['parameters'])}] = {{{p}}};", f"  zk_real sc[ZK_{model.upper()}_N_SC];"]
    for fn in with_eval_at(model, entry):
        q = state_port(entry, fn)
        args = ", ".join(port["name"] for port in fn["inputs"] + fn["outputs"])
        for nan in (0, 1):
            for how, call in (("eval", f"{fn['symbol']}_eval({args})"), ("at", f"{fn['symbol']}_eval_at(sc, {args})")):
                lines.append("  {")
                for port, v in zip(fn["inputs"][:-1], point(entry, fn)):
                    values = ", ".join("NAN" if nan and port["name"] == q and j == 0 else f"(zk_real){float(x)!r}"
                                       for j, x in enumerate(v))
                    lines.append(f"    const zk_real {port['name']}[{port['size']}] = {{{values}}};")
                lines += [f"    zk_real {port['name']}[{port['size']}] = {{0}};" for port in fn["outputs"]]
                lines += [f"    {model}_state_trig({q}, sc);", f"    code = {call};",
                          f'    printf("{fn["symbol"]} {nan} {how} %d", code);']
                lines += [f'    for (j = 0; j < {port["size"]}; ++j) printf(" %a", (double){port["name"]}[j]);'
                          for port in fn["outputs"]]
                lines += ['    printf("\\n");', "  }"]
    lines += ["  return 0;", "}"]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("model", MODELS)
def test_eval_at_the_state_trig_is_eval_bit_for_bit(model, real, tmp_path, objects):
    """The rollouts evaluate the functions at one state from one sin/cos table (NAME_state_trig): that
    gives NAME_FN_eval's outputs and codes exactly, and a NaN in q is refused alike."""
    entry = runtime.manifest()["models"][model]
    main = tmp_path / "main.c"
    main.write_text(eval_at_source(model, entry))
    exe = objects.link(main, tmp_path / model, [objects(model, real)], real)
    out = {}
    for line in subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.splitlines():
        symbol, nan, how, rest = line.split(" ", 3)
        out.setdefault((symbol, nan), {})[how] = rest
    functions = with_eval_at(model, entry)
    assert len(out) == 2 * len(functions)
    for fn in functions:
        q_used = 0 in next(p for p in fn["inputs"] if p["name"] == state_port(entry, fn))["used"]
        for nan in ("0", "1"):
            got = out[fn["symbol"], nan]
            assert got["at"] == got["eval"], (fn["symbol"], nan)
            assert got["eval"].split()[0] == ("-1" if nan == "1" and q_used else "0"), (fn["symbol"], nan, got["eval"])


@pytest.mark.parametrize("model", MODELS)
def test_non_finite_input_is_refused(model, tmp_path, objects):
    entry, got = build_and_run(model, tmp_path, objects, "double", nan_input=True)
    for fn in entry["functions"]:
        uses = any(port["used"] for port in fn["inputs"][:-1])
        assert got[fn["symbol"]][0] == (-1 if uses else 0), fn["symbol"]


def test_non_finite_output_is_reported(tmp_path, objects):
    # the articulated leg stretched straight (theta1 = theta2) is singular: ddq is not finite
    main = tmp_path / "main.c"
    main.write_text('#include <stdio.h>\n#include "articulated.h"\nint main(void) {\n'
                    "  const zk_real q[2] = {0.2, 0.2}, dq[2] = {0, 0}, tau[2] = {0.1, 0.0}, p[3] = {1.54, 0.138, 9.81};\n"
                    "  zk_real ddq[2];\n  printf(\"%d\\n\", articulated_forward_dynamics_eval(q, dq, tau, p, ddq));\n"
                    "  return 0;\n}\n")
    exe = objects.link(main, tmp_path / "singular", [objects("articulated")])
    assert subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.strip() == "-2"


@pytest.mark.parametrize("model", MODELS)
def test_no_globals_no_allocation_float_math(model, objects):
    obj = objects(model, "float")
    symbols = [line.split() for line in subprocess.run(["nm", str(obj)], check=True, capture_output=True,
                                                        text=True).stdout.splitlines()]
    writable = [s for s in symbols if len(s) == 3 and s[1] in "BbDdCc"]
    assert writable == [], f"writable data (globals) in {model}.c: {writable}"
    undefined = {s[-1] for s in symbols if s[0] == "U"}
    assert not undefined & {"malloc", "calloc", "realloc", "free"}
    if any(f["trig"] for f in runtime.manifest()["models"][model]["functions"]):  # it computes sin/cos:
        # in float; gcc makes sinf(x) and cosf(x) of one x a single sincosf(x) call
        assert {"sinf", "cosf"} <= undefined | ({"sinf", "cosf"} if "sincosf" in undefined else set())
    # no double math at all (the CasADi-convention shim, which copies to and from double, is left out)
    assert not undefined & DOUBLE_MATH, f"{model}.c in float calls {sorted(undefined & DOUBLE_MATH)}"
    defined = {s[-1] for s in symbols if s[0] != "U"}
    assert not defined & {f["symbol"] for f in runtime.manifest()["models"][model]["functions"]}


def test_the_docs_example_is_the_header():
    """docs/EMBEDDED.md shows one header comment block; it must be the generated one, word for word."""
    import re
    doc = (GENERATED.parent / "docs" / "EMBEDDED.md").read_text()
    block = re.search(r"```c\n(/\* .*?\nint (\w+?)_zmp_eval\(.*?;)\n```", doc, re.S)
    assert block, "docs/EMBEDDED.md shows no header block"
    assert block.group(1) in (GENERATED / f"{block.group(2)}.h").read_text()
