"""What the user reads, pinned to what it should say (issue 14's survivors of the mutation sample):
a parameter's default bound per unit, ``zmpkit derive``'s titles and equation labels for the legs,
the run-able models listed in an error, a generated function's doc, ``runtime.mujoco`` on first
use, a walk's mean speed away from x = 0, and the help of the CLI's output files."""
import sys
from types import SimpleNamespace

import numpy as np
import pytest
import sympy as sp

from zmpkit import derive, runtime
from zmpkit.derive import Parameter
from zmpkit.runtime import cli, rollout_options, walk

k = sp.Symbol("k", positive=True)


@pytest.mark.parametrize("unit", ["kg", "m", "m/s^2", "kg m^2"])
def test_a_mass_length_acceleration_or_inertia_is_positive_by_default(unit):
    assert Parameter(k, unit, 1.0).bound == "positive"


@pytest.mark.parametrize("unit", ["N m/rad", "", "rad"])
def test_other_units_take_any_real_by_default(unit):
    assert Parameter(k, unit, 1.0).bound == ""


# What `zmpkit derive NAME` prints for a leg: each title, and under it the paper's equations as the
# declaration labels them (eqs 19-26 for the articulated leg, 31-33 for the prismatic one).
LEG_TITLES = [
    "trunk kinematics (x, y)", "Lagrangian L = T - V", "inverse dynamics tau(q, dq, ddq)",
    "forward dynamics ddq(q, dq, tau)", "ZMP of the motion", "ZMP of the torques",
    "ZMP constraint a(q, delta) . tau = 0", "input map tau = b(q, delta) u",
    "reduced trunk dynamics (xdd, ydd)(q, delta, u)", "vertical scale c in c (ydd + g) = -(y + h) u",
    "feedback law: delta", "feedback law: u",
]
KEYS = {"inverse dynamics tau(q, dq, ddq)": "dynamics", "forward dynamics ddq(q, dq, tau)": "dynamics",
        "ZMP of the torques": "zmp", "ZMP constraint a(q, delta) . tau = 0": "constraint",
        "input map tau = b(q, delta) u": "input_map", "reduced trunk dynamics (xdd, ydd)(q, delta, u)":
        "reduced_dynamics", "vertical scale c in c (ydd + g) = -(y + h) u": "reduced_dynamics",
        "feedback law: delta": "control", "feedback law: u": "control"}


@pytest.mark.parametrize("name", ["articulated", "prismatic"])
def test_derive_prints_each_leg_result_under_its_title_and_equations(name):
    leg = derive.model(name)
    results = leg.results()
    assert [title for title, _, _ in results] == LEG_TITLES
    labels = {title: label for title, label, _ in results}
    for title, key in KEYS.items():
        assert labels[title] == leg.geometry.equations[key], title
    assert labels["ZMP of the motion"] == "21"
    # every equation the declaration labels is printed under some result
    assert set(leg.geometry.equations) <= set(KEYS.values())
    exprs = {title: expr for title, _, expr in results}
    tau = sp.Matrix(leg.torques)
    assert exprs["input map tau = b(q, delta) u"] == sp.Eq(tau, leg.input_map * leg.u)
    assert exprs["feedback law: delta"] == sp.Eq(leg.delta, leg.control.delta)
    # the trunk's accelerations printed as the real symbols xdd, ydd
    xdd, ydd = sp.symbols("xdd ydd", real=True)
    assert exprs["reduced trunk dynamics (xdd, ydd)(q, delta, u)"] == sp.Eq(sp.Matrix([xdd, ydd]), leg.reduced_dynamics)
    assert exprs["ZMP constraint a(q, delta) . tau = 0"] == sp.Eq((leg.zmp_constraint * tau)[0], 0)


BIPED_TITLES = [
    "trunk (hip) kinematics (x, y)", "swing foot (x, y)", "mass matrix M(q)", "bias b(q, dq): tau = M ddq + b",
    "ZMP of the motion, every body", "ZMP constraint a . tau = c", "vertical scale c of the massless model",
]
BIPED_KEYS = {"mass matrix M(q)": "dynamics", "bias b(q, dq): tau = M ddq + b": "dynamics",
              "ZMP constraint a . tau = c": "constraint", "vertical scale c of the massless model": "control"}


@pytest.mark.parametrize("name", ["articulated_biped", "prismatic_biped"])
def test_derive_prints_each_biped_result_under_its_title_and_equations(name):
    """Each result under its title, labelled by the equations its declaration names ("derived"
    where it names none), the ZMP of the motion by eq 21, the kinematics by none."""
    import dataclasses

    from zmpkit.derive.biped import Biped

    biped = derive.model(name)
    results = biped.results()
    assert [title for title, _, _ in results] == BIPED_TITLES
    expected = {title: biped.geometry.equations[key] for title, key in BIPED_KEYS.items()}
    labels = {title: label for title, label, _ in results}
    assert labels == {**expected, BIPED_TITLES[0]: "", BIPED_TITLES[1]: "", "ZMP of the motion, every body": "21"}
    exprs = {title: expr for title, _, expr in results}
    assert exprs[BIPED_TITLES[0]] == sp.Matrix(biped.trunk) and exprs[BIPED_TITLES[1]] == sp.Matrix(biped.swing_foot)
    assert exprs["mass matrix M(q)"] == biped.mass_matrix and exprs["bias b(q, dq): tau = M ddq + b"] == biped.bias
    assert exprs["ZMP of the motion, every body"] == sp.Eq(biped.delta, biped.zmp_motion, evaluate=False)
    assert exprs["vertical scale c of the massless model"] == biped.vertical_scale
    unlabelled = Biped(dataclasses.replace(biped.geometry, equations={})).results()
    assert {title: label for title, label, _ in unlabelled} == {**{t: "derived" for t in BIPED_KEYS}, BIPED_TITLES[0]: "",
                                                               BIPED_TITLES[1]: "", "ZMP of the motion, every body": "21"}


BIPED_FUNCTION_KEYS = {"inverse_dynamics": "dynamics", "forward_dynamics": "dynamics", "zmp": "zmp",
                       "ground_reaction": "zmp", "zmp_reaction": "zmp", "zmp_constraint": "constraint",
                       "control": "control"}
BIPED_FIXED_LABELS = {"massless_control": "29-30", "swing_path": "swing"}  # the rest: "kinematics"


@pytest.mark.parametrize("name", ["articulated_biped", "prismatic_biped"])
def test_each_generated_biped_function_names_the_equations_its_declaration_labels_or_none(name):
    import dataclasses

    from zmpkit.derive.biped import Biped

    biped = derive.model(name)

    def labels(system):
        return {spec.name.removeprefix(f"{name}_"): spec.equations for spec in system.functions()}
    fixed = {f: BIPED_FIXED_LABELS.get(f, "kinematics") for f in labels(biped) if f not in BIPED_FUNCTION_KEYS}
    assert labels(biped) == {**fixed, **{f: biped.geometry.equations[k] for f, k in BIPED_FUNCTION_KEYS.items()}}
    unlabelled = Biped(dataclasses.replace(biped.geometry, equations={}))
    assert labels(unlabelled) == {**fixed, **{f: "" for f in BIPED_FUNCTION_KEYS}}


def test_a_model_without_a_rollout_is_refused_listing_those_that_run(monkeypatch):
    models = {"a": {"rollout": {"kind": "leg"}}, "b": {"rollout": {"kind": "leg"}}, "still": {"rollout": None}}
    monkeypatch.setattr(rollout_options, "_models", lambda: models)
    with pytest.raises(ValueError) as err:
        walk.model_rollout("still")
    assert str(err.value) == "model 'still' has no compiled rollout; models that run: a, b"


def test_a_generated_functions_doc_names_its_equations_and_ports():
    m = runtime.load("articulated")
    for spec in runtime.manifest()["models"]["articulated"]["functions"]:
        doc = getattr(m, spec["name"]).__doc__
        ports = lambda group: ", ".join(f"{p['name']}[{p['size']}]" for p in group)  # noqa: E731
        assert doc.startswith(f"{spec['doc']} (eq {spec['equations']}): ({ports(spec['inputs'][:-1])}) -> "
                              f"{ports(spec['outputs'])}. "), spec["name"]
        assert f"{spec['inputs'][-1]['name']}[" not in doc  # p is bound, not an argument


def test_runtime_mujoco_loads_on_first_use(monkeypatch):
    """``zmpkit.runtime.mujoco`` with the submodule not yet imported goes through the package's
    __getattr__ (which must not import the mujoco package itself)."""
    monkeypatch.delitem(sys.modules, "zmpkit.runtime.mujoco", raising=False)
    monkeypatch.delattr(runtime, "mujoco", raising=False)
    module = runtime.mujoco
    assert module.__name__ == "zmpkit.runtime.mujoco" and callable(module.model)
    with pytest.raises(AttributeError, match="module 'zmpkit.runtime' has no attribute 'mujocoo'"):
        runtime.mujocoo  # noqa: B018


def test_mean_speed_of_a_walk_that_never_stepped_is_its_displacement_over_time():
    """Fewer than two steps: (x[-1] - x[0]) / (t[-1] - t[0]), also when x starts away from 0."""
    t = np.linspace(0.0, 2.0, 5)
    r = SimpleNamespace(options={"v_ref": 0.2, "y_ref": 0.5, "heel": -0.05, "toe": 0.1}, steps=0,
                        stepped=np.zeros(5, bool), t=t, x=1.0 + 0.3 * t, y=np.full(5, 0.5),
                        delta=np.zeros(5), delta_saturated=np.zeros(5, bool), event=None)
    summary = walk.summarize_walk(r, wall=0.0)
    assert summary["mean_speed"] == pytest.approx(0.3, rel=1e-12)
    assert summary["speed_steps"] == 0


@pytest.mark.parametrize("flag, fmt", [("--csv", "CSV"), ("--plot", "PNG"), ("--animate", "GIF")])
def test_an_output_files_help_names_its_format_as_the_readme_does(flag, fmt):
    simulate = cli.build_parser()._subparsers._group_actions[0].choices["simulate"]
    (action,) = [a for a in simulate._actions if flag in a.option_strings]
    assert f"this {fmt} file" in action.help


def test_every_help_is_a_phrase_in_lower_case():
    """argparse's own style ("show this help message and exit"), kept by every option of every command."""
    for name, command in cli.build_parser()._subparsers._group_actions[0].choices.items():
        for action in command._actions:
            assert action.help and action.help[0].islower(), (name, action.option_strings, action.help)


def test_derive_prints_each_point_mass_result_under_its_title_and_equation():
    results = derive.model("point_mass").results()
    assert [(title, eqs) for title, eqs, _ in results] == [
        ("ZMP of the point mass", "7"), ("ZMP at constant height", "8"),
        ("x(t) for a ZMP ramp, alpha = sqrt(y/g)", "Section 2"), ("vertical law f_y", "9"),
        ("vertical closed loop (= 0)", "10"), ("beta", "12"), ("horizontal dynamics (= 0)", "13"),
        ("velocity law delta", "14"), ("Lyapunov function V", "15"), ("dV/dt along eqs 13-14", "16"),
        ("regulation law delta", "18")]
    trajectory = results[2][2]
    assert str(trajectory.lhs) == "x(t)"  # the unknown function of Section 2 is x
