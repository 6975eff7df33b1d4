"""zmpkit.derive: the paper's systems derived with SymPy from one declaration per leg geometry.

>>> from zmpkit import derive
>>> leg = derive.model("articulated")
>>> leg.zmp_constraint        # eqs 23-24
"""
from functools import lru_cache

from .geometry import Body, Coordinate, GeometryError, LegGeometry, Parameter
from .leg import ControlLaw, DerivationError, Leg
from .models import GEOMETRIES
from .pointmass import PointMass, point_mass

__all__ = ["models", "model", "point_mass", "Leg", "LegGeometry", "Coordinate", "Parameter", "Body",
           "GeometryError", "DerivationError", "ControlLaw", "PointMass", "GEOMETRIES"]


def models():
    """Names of the declared leg geometries."""
    return sorted(GEOMETRIES)


@lru_cache(maxsize=None)
def model(name):
    """The derived :class:`Leg` of a declared geometry (results computed on first use)."""
    if name not in GEOMETRIES:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(models())}")
    return Leg(GEOMETRIES[name])
