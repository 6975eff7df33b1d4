"""A wrongly declared geometry fails at declaration, naming the problem."""
import pytest
import sympy as sp

from zmpkit import derive
from zmpkit.derive import Coordinate, GeometryError, LegGeometry, Parameter

a, b = sp.symbols("a b", real=True)
m, l, g = sp.symbols("m l g", positive=True)
PARAMS = (Parameter(m, "kg", 1.0), Parameter(l, "m", 0.1), Parameter(g, "m/s^2", 9.81))


def declare(**overrides):
    spec = dict(name="test_leg", section="-", coordinates=(Coordinate(a, "rad"), Coordinate(b, "rad")),
                parameters=PARAMS, trunk=(l * (sp.sin(a) + sp.sin(b)), l * (sp.cos(a) + sp.cos(b))),
                mass=m, gravity=g)
    spec.update(overrides)
    return LegGeometry(**spec)


def test_valid_declaration_derives():
    leg = derive.Leg(declare())
    assert leg.zmp_constraint.shape == (1, 2)


def test_missing_coordinate():
    with pytest.raises(GeometryError, match=r"coordinate\(s\) \['b'\] do not appear"):
        declare(trunk=(l * sp.sin(a), l * sp.cos(a)))


def test_duplicate_name():
    with pytest.raises(GeometryError, match="duplicate symbol name"):
        declare(parameters=PARAMS + (Parameter(sp.Symbol("a"), "m", 1.0),))


def test_force_named_like_a_parameter():
    with pytest.raises(GeometryError, match=r"duplicate symbol name\(s\) \['m'\]"):
        declare(coordinates=(Coordinate(a, "rad", force="m"), Coordinate(b, "rad")))


def test_kinematics_not_expressions():
    with pytest.raises(GeometryError, match="trunk x must be a sympy expression"):
        declare(trunk=("l*sin(a)", l * sp.cos(b)))


def test_kinematics_with_undeclared_symbol():
    with pytest.raises(GeometryError, match=r"undeclared symbol\(s\) \['z'\]"):
        declare(trunk=(sp.Symbol("z") * sp.sin(a), l * sp.cos(b)))


def test_wrong_number_of_coordinates():
    with pytest.raises(GeometryError, match="exactly 2 coordinates"):
        declare(coordinates=(Coordinate(a, "rad"),), trunk=(l * sp.sin(a), l * sp.cos(a)))


def test_singular_kinematics():
    with pytest.raises(GeometryError, match="singular Jacobian"):
        declare(trunk=(l * sp.sin(a + b), l * sp.cos(a + b)))


def test_mass_must_be_a_parameter():
    with pytest.raises(GeometryError, match="mass"):
        declare(mass=sp.Symbol("M", positive=True))


def test_unknown_model_lists_known():
    with pytest.raises(ValueError, match="known models: articulated, prismatic"):
        derive.model("hopper")
