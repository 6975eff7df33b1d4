"""The size of the generated code: no function may grow beyond tests/support/op_counts.json."""
import json
from pathlib import Path

import pytest

from zmpkit import runtime

BASELINE = json.loads((Path(__file__).parents[1] / "support" / "op_counts.json").read_text())["functions"]
FUNCTIONS = {f["symbol"]: f for entry in runtime.manifest()["models"].values() for f in entry["functions"]}
COUNTS = ("operations", "arithmetic", "trig", "trig_calls")


@pytest.mark.parametrize("symbol", sorted(FUNCTIONS))
def test_function_does_not_grow(symbol):
    assert symbol in BASELINE, f"{symbol} has no baseline in tests/support/op_counts.json: add its counts"
    got = {k: FUNCTIONS[symbol][k] for k in COUNTS}
    grown = {k: (BASELINE[symbol][k], got[k]) for k in COUNTS if got[k] > BASELINE[symbol][k]}
    assert not grown, f"{symbol} grew (baseline, now): {grown}"


def test_baseline_names_only_generated_functions():
    assert sorted(BASELINE) == sorted(FUNCTIONS)


def test_goal_figures_of_the_articulated_leg():
    # issue 11: forward dynamics in at most 45 arithmetic operations, the ZMP in at most 3 trig calls
    # (library calls: sin and cos of one argument are one sincos call)
    assert FUNCTIONS["articulated_forward_dynamics"]["arithmetic"] <= 45
    assert FUNCTIONS["articulated_zmp"]["trig_calls"] <= 3


def test_counts_are_what_they_say():
    import casadi as ca
    from zmpkit.derive.codegen.compact import operation_counts
    x = ca.SX.sym("x", 2)
    u = x[0] - x[1]
    f = ca.Function("f", [x], [ca.sin(u) * ca.cos(u) + ca.sin(x[0]) / x[1]])
    # u, *, +, /: 4 arithmetic; sin(u), cos(u), sin(x0): 3 trig, 2 distinct arguments
    assert {k: v for k, v in operation_counts(f).items() if k != "operations"} == {
        "arithmetic": 4, "trig": 3, "trig_calls": 2}
