"""zmpkit.derive: the paper's systems derived with SymPy, one declaration file per system.

>>> from zmpkit import derive
>>> "articulated" in derive.models()  # the name of every declaration in derive/models/
True
>>> leg = derive.model("articulated")
>>> leg.zmp_constraint.shape        # eqs 23-24: one row a(q, delta)
(1, 2)
"""
from functools import lru_cache

from .geometry import Body, Coordinate, Gait, GeometryError, LegGeometry, Parameter
from .leg import ControlLaw, DerivationError, Leg
from .models import geometries
from .pointmass import PointMass, PointMassGeometry

__all__ = ["models", "model", "point_mass", "geometries", "Leg", "LegGeometry", "Coordinate", "Parameter",
           "Body", "Gait", "GeometryError", "DerivationError", "ControlLaw", "PointMass", "PointMassGeometry"]


def models():
    """Names of the declared systems (every ``GEOMETRY`` in derive/models/)."""
    return sorted(geometries())


@lru_cache(maxsize=None)
def model(name):
    """The derived system of a declaration (results computed on first use)."""
    declared = geometries()
    if name not in declared:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(models())}")
    return declared[name].derive()


def point_mass():
    """The point mass of Sections 2-3 (eqs 1-18)."""
    return model("point_mass")
