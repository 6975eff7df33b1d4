"""The size of the generated code: no function of a model may grow beyond that model's baseline in
tests/support/op_counts.json. A model with no baseline (a new one) is reported, not failed."""
import json
import warnings
from pathlib import Path

import pytest

from zmpkit import runtime

BASELINE = json.loads((Path(__file__).parents[1] / "support" / "op_counts.json").read_text())["models"]
MODELS = runtime.manifest()["models"]
COUNTS = ("operations", "arithmetic", "trig", "trig_calls")


class NoBaseline(UserWarning):
    """A model whose generated functions have no op-count baseline yet."""


def grown(model, functions, baseline):
    """{symbol: {count: (baseline, now)}} of the functions of ``model`` (manifest entries) that grew
    beyond ``baseline`` ({model: {symbol: counts}}); a model absent from it is warned of, by name
    with the command that adds it, and nothing is compared."""
    if model not in baseline:
        warnings.warn(NoBaseline(f"{model} has no op-count baseline in tests/support/op_counts.json, so its function "
                                 f"sizes are not compared: add it with python benchmarks/op_counts.py --write {model}"))
        return {}
    ours = baseline[model]
    assert sorted(ours) == sorted(f["symbol"] for f in functions), \
        f"{model}'s baseline names other functions than it generates: rewrite it (benchmarks/op_counts.py --write {model})"
    changes = {f["symbol"]: {k: (ours[f["symbol"]][k], f[k]) for k in COUNTS if f[k] > ours[f["symbol"]][k]}
               for f in functions}
    return {symbol: change for symbol, change in changes.items() if change}


@pytest.mark.parametrize("model", sorted(MODELS))
def test_no_function_grows_beyond_its_models_baseline(model):
    assert not grown(model, MODELS[model]["functions"], BASELINE), f"{model}: grew (baseline, now)"


def test_every_baseline_is_a_declared_models():
    assert set(BASELINE) <= set(MODELS), f"baselines of no declared model: {sorted(set(BASELINE) - set(MODELS))}"


def test_a_model_without_a_baseline_is_reported_by_name_not_failed_and_one_with_it_compared():
    model = sorted(MODELS)[0]
    functions = [dict(f, arithmetic=f["arithmetic"] + 1) for f in MODELS[model]["functions"]]
    with pytest.warns(NoBaseline, match=r"^new_leg has no op-count baseline .* --write new_leg$"):
        assert grown("new_leg", functions, BASELINE) == {}
    bigger = grown(model, functions, BASELINE)
    assert sorted(bigger) == sorted(f["symbol"] for f in functions)
    assert all(list(change) == ["arithmetic"] for change in bigger.values())


def test_goal_figures_of_the_articulated_leg():
    # issue 11: forward dynamics in at most 45 arithmetic operations, the ZMP in at most 3 trig calls
    # (library calls: sin and cos of one argument are one sincos call)
    functions = {f["symbol"]: f for f in MODELS["articulated"]["functions"]}
    assert functions["articulated_forward_dynamics"]["arithmetic"] <= 45
    assert functions["articulated_zmp"]["trig_calls"] <= 3


def test_counts_are_what_they_say():
    import casadi as ca
    from zmpkit.derive.codegen.compact import operation_counts
    x = ca.SX.sym("x", 2)
    u = x[0] - x[1]
    f = ca.Function("f", [x], [ca.sin(u) * ca.cos(u) + ca.sin(x[0]) / x[1]])
    # u, *, +, /: 4 arithmetic; sin(u), cos(u), sin(x0): 3 trig, 2 distinct arguments
    assert {k: v for k, v in operation_counts(f).items() if k != "operations"} == {
        "arithmetic": 4, "trig": 3, "trig_calls": 2}
