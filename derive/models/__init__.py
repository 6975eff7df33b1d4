"""The registry of leg geometries: one module per geometry, each declaring ``GEOMETRY``."""
from . import articulated, prismatic

GEOMETRIES = {mod.GEOMETRY.name: mod.GEOMETRY for mod in (articulated, prismatic)}
