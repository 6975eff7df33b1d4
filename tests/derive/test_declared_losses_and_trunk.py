"""Issue 31, the declaration's plant: the joint losses it may give the MuJoCo chain (damping,
frictionloss, MJCF's names) and the paper's robots' trunk inertia, upright (in none of the dynamics)."""
import dataclasses

import pytest
import sympy as sp

from zmpkit import derive
from zmpkit.derive import GeometryError
from zmpkit.derive.chain import mjcf_functions
from zmpkit.derive.geometry import box_inertia
from zmpkit.derive.models import geometries

SHIPPED_CHAINS = ("articulated", "prismatic", "articulated_biped", "prismatic_biped")


def _declared(model, **changes):
    return dataclasses.replace(geometries()[model], **changes)


def test_declared_joint_losses_are_the_chains_one_value_a_joint_zero_where_none():
    geometry = _declared("articulated", damping={"hinge1": 0.01}, frictionloss={"hinge0": 0.02, "hinge1": 0})
    _, chain = mjcf_functions(geometry.derive())
    assert chain["joints"] == ["hinge0", "hinge1"]
    assert chain["damping"] == [0.0, 0.01] and chain["frictionloss"] == [0.02, 0.0]
    _, biped = mjcf_functions(_declared("prismatic_biped", damping={"slide1": 2.5}).derive())
    assert biped["damping"] == [0.0, 0.0, 0.0, 2.5] and biped["frictionloss"] == [0.0] * 4
    _, shipped = mjcf_functions(derive.model("articulated_biped"))
    assert shipped["damping"] == shipped["frictionloss"] == [0.0] * 4  # the shipped models declare none


def test_a_loss_of_a_joint_the_chain_has_not_is_named_with_the_chains_joints():
    geometry = _declared("articulated", damping={"knee": 0.1, "hinge1": 0.1})
    with pytest.raises(GeometryError) as error:
        mjcf_functions(geometry.derive())
    assert str(error.value) == "articulated: damping of joint(s) ['knee']: the MuJoCo chain's joints are hinge0, hinge1"


@pytest.mark.parametrize("name", ["articulated", "articulated_biped"])
@pytest.mark.parametrize("changes, says", [
    (dict(damping={"hinge0": -0.1}), "damping of joint 'hinge0' must be a finite number >= 0, got -0.1"),
    (dict(frictionloss={"hinge1": float("nan")}), "frictionloss of joint 'hinge1' must be a finite number >= 0, got nan"),
    (dict(frictionloss={"hinge1": True}), "frictionloss of joint 'hinge1' must be a finite number >= 0, got True"),
    (dict(damping=[0.1, 0.0]), "damping must be a mapping {joint: value} over the MuJoCo chain's joints, got [0.1, 0.0]"),
])
def test_a_joint_loss_that_is_not_a_number_at_least_0_is_refused_at_declaration(name, changes, says):
    with pytest.raises(GeometryError) as error:
        _declared(name, **changes)
    assert str(error.value) == f"{name}: {says}"


@pytest.mark.parametrize("name", SHIPPED_CHAINS)
def test_each_chain_models_trunk_is_upright_with_the_inertia_of_its_declared_box(name):
    """I_trunk: a 0.1 m x 0.1 m box of the trunk body's mass; the trunk's angle fixed at 0, so it
    turns with no link (the manifest's upright) and its inertia is in none of the dynamics."""
    geometry = geometries()[name]
    values = {p.symbol: p.value for p in geometry.parameters}
    [trunk] = [b for b in geometry.bodies if b.name == "trunk"]
    I_trunk = sp.Symbol("I_trunk", positive=True)
    assert trunk.inertia == I_trunk and trunk.angle == 0 and trunk.upright(geometry.q)
    assert values[I_trunk] == box_inertia(values[trunk.mass], 0.1, 0.1)
    assert values[I_trunk] == pytest.approx(values[trunk.mass] * 0.02 / 12, rel=1e-15)
    _, chain = mjcf_functions(geometry.derive())
    assert [b["upright"] for b in chain["bodies"] if b["name"] == "trunk"] == [True]


def test_an_upright_body_with_inertia_is_in_none_of_the_dynamics():
    """The articulated leg's mass matrix and ZMP with the trunk's inertia are those of the point
    mass trunk (omega = 0), and a biped's rigid rotation about the ankle holds with it."""
    point = _declared("articulated", name="articulated_point", bodies=None).derive()
    held = derive.model("articulated")
    assert sp.simplify(held.mass_matrix - point.mass_matrix) == sp.zeros(2, 2)
    biped = derive.model("articulated_biped")
    assert biped.ankle_rotation.shape == (4, 1)  # the check of every body's turn passes with the upright trunk
