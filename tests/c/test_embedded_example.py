"""examples/embedded: one model's controller and rollout from its generated C alone (MODEL.c,
MODEL_rollout.c and their headers), built by its Makefile with strict C99 in double and float,
run for 10 s, and compared with runtime.simulate of the same model at the same (default) options.

Double is the same code as the runtime's rollout: equal to 1e-12 (measured: bit-identical).
Float (benchmarks/embedded_accuracy.py, docs/EMBEDDED.md; relative to max(1, |value|)): the point
mass 2.1e-7 over all 10 s; the walks 2.1e-6 to 4.5e-6 over their first second. Over 10 s a walk
cannot stay within 1e-4 in float, by any arithmetic: the double build given the float build's
inputs (-DZK_FLOAT_INPUTS: p and opt rounded to float, the "floor") leaves 1e-4 at 2.8-5.1 s too,
its landings up to 3 samples from double's, because the gait amplifies a perturbation of its start
~3-7x a second. Float leaves 1e-4 at 0.91-1.27x the floor's time (2.8-6.3 s): it is at the floor.
Asserted below, each with its margin: the point mass and the first second ~10x, float's 1e-4 time
at least half the floor's, the landings and the trunk as before."""
import subprocess

import numpy as np
import pytest

from support.compiled import REAL_FLAGS, SANITIZE, STRICT, compile_c
from support.paths import GENERATED
from zmpkit import runtime
from zmpkit.runtime import walk

# compiles and runs examples/embedded for every model, each build once a session (the examples fixture)
pytestmark = pytest.mark.slow

MODELS = sorted(name for name, entry in runtime.manifest()["models"].items() if entry["rollout"])
SECONDS = 10.0


def run(exe):
    """(column names, samples) of the example's CSV."""
    proc = subprocess.run([str(exe), str(SECONDS)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    header, *rows = proc.stdout.splitlines()
    return header.split(","), np.array([row.split(",") for row in rows], dtype=float)


def reference(model, names):
    """runtime.simulate of the model at its defaults, as the example's columns (name or name[i])."""
    r = walk.simulate(model)
    columns = {}
    for key, value in r.columns.items():
        value = np.asarray(value, dtype=float).reshape(len(r.t), -1)
        columns.update({key: value[:, 0]} if value.shape[1] == 1 else
                       {f"{key}[{i}]": value[:, i] for i in range(value.shape[1])})
    assert names == list(columns), "the rendered CSV header differs from the runtime's record columns"
    return np.column_stack([columns[n] for n in names])


def error(got, want):
    return np.abs(got - want) / np.maximum(1.0, np.abs(want))


@pytest.mark.parametrize("model", MODELS)
def test_double_example_equals_the_runtime(model, examples):
    names, got = run(examples(model, "double"))
    want = reference(model, names)
    assert len(got) == min(len(want), round(SECONDS / 1e-3) + 1)  # 10 s at the default dt, or the walk's end
    assert np.max(error(got, want[:len(got)])) <= 1e-12  # measured 0: the runtime runs the same C


def within(got, want, real):
    """The time of the first sample whose real columns are 1e-4 or more off (inf: none is)."""
    over = np.flatnonzero(np.max(error(got[:, real], want[:, real]), axis=1) >= 1e-4)
    return got[over[0], 0] if len(over) else np.inf


@pytest.mark.parametrize("model", MODELS)
def test_float_example_against_the_runtime(model, examples):
    names, got = run(examples(model, "float"))
    want = reference(model, names)[:len(got)]
    assert len(got) == round(SECONDS / 1e-3) + 1
    kinds = {c["name"]: c["kind"] for c in runtime.manifest()["rollouts"][
        runtime.manifest()["models"][model]["rollout"]["kind"]]["record"]}
    real = [i for i, n in enumerate(names) if kinds[n.split("[")[0]] == "real"]
    if "stepped" not in names:  # no discrete event: every sample, the whole 10 s (measured 2.1e-7)
        assert np.max(error(got, want)) < 2e-6
        return
    first = got[:, 0] <= 1.0
    assert np.max(error(got[first][:, real], want[first][:, real])) < 5e-5  # measured <= 4.5e-6
    # the floor: double arithmetic on the float build's inputs; float keeps 1e-4 about as long
    # (measured 0.91-1.27x; at the growth of ~3-7x a second, half the time is ~5x the error)
    names_floor, floor = run(examples(model, "double", ["-DZK_FLOAT_INPUTS"]))
    assert names_floor == names and len(floor) == len(got)
    assert within(got, want, real) >= 0.5 * within(floor, want, real)
    s = names.index("stepped")
    landed, landed_double = np.flatnonzero(got[:, s]), np.flatnonzero(want[:, s])
    assert len(landed) == len(landed_double) >= 10
    assert np.max(np.abs(landed - landed_double)) <= 5  # samples; measured <= 2 (the floor's <= 3)
    x, y = names.index("x"), names.index("y")
    assert np.max(np.abs(got[:, x] - want[:, x])) < 5e-3  # m; measured 4.9e-4 (the floor's 5.9e-4)
    assert np.max(np.abs(got[:, y] - want[:, y])) < 2e-6  # m; measured 2.0e-7


def test_example_is_clean_under_the_sanitizers(examples):
    names, got = run(examples("articulated", "double", SANITIZE))  # the build test_embedded_hardening runs
    assert np.isfinite(got).all() and len(got) == round(SECONDS / 1e-3) + 1


@pytest.mark.parametrize("model", MODELS)
def test_rollout_has_no_globals_no_allocation(model, objects):
    obj = objects(f"{model}_rollout", "float")
    symbols = [line.split() for line in subprocess.run(["nm", str(obj)], check=True, capture_output=True,
                                                        text=True).stdout.splitlines()]
    assert [s for s in symbols if len(s) == 3 and s[1] in "BbDdCc"] == [], "writable data (globals)"
    undefined = {s[-1] for s in symbols if s[0] == "U"}
    assert not undefined & {"malloc", "calloc", "realloc", "free"}
    # the rollout calls the model's typed functions, not the CasADi-convention copies
    functions = {f["symbol"] for f in runtime.manifest()["models"][model]["functions"]}
    assert undefined & functions == set() and any(u.endswith("_eval") for u in undefined)


@pytest.mark.parametrize("real", ["double", "float"])
def test_the_docs_control_loop_compiles(real, tmp_path):
    """docs/EMBEDDED.md's control-loop block, as it stands, against the generated headers."""
    import re
    doc = (GENERATED.parent / "docs" / "EMBEDDED.md").read_text()
    block = re.search(r"### The controller in a control loop.*?```c\n(.*?)```", doc, re.S)
    assert block, "docs/EMBEDDED.md shows no control-loop block"
    source = tmp_path / "control_step.c"
    source.write_text(block.group(1))
    compile_c([*STRICT, *REAL_FLAGS[real], "-c"], tmp_path / "control_step.o", [source], "the control-loop block")
