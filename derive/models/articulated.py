"""Section 4.1: the biped with articulated joints (Figures 5-6)."""
import sympy as sp

from ..geometry import Coordinate, LegGeometry, Parameter

theta1, theta2 = sp.symbols("theta1 theta2", real=True)
m, l, g = sp.symbols("m l g", positive=True)

GEOMETRY = LegGeometry(
    name="articulated",
    section="4.1",
    description="two links of length l; theta1, theta2 are the links' absolute angles from the vertical",
    coordinates=(
        Coordinate(theta1, "rad", note="lower link (ankle to knee), from the vertical"),
        Coordinate(theta2, "rad", note="upper link (knee to trunk), from the vertical"),
    ),
    parameters=(
        Parameter(m, "kg", 1.54, "whole robot (1.54 kg) lumped at the trunk: the legs are massless"),
        Parameter(l, "m", 0.138, "link length, 138 mm"),
        Parameter(g, "m/s^2", 9.81, "gravity"),
    ),
    trunk=(l * (sp.sin(theta1) + sp.sin(theta2)), l * (sp.cos(theta1) + sp.cos(theta2))),
    mass=m,
    gravity=g,
    equations={"dynamics": "19-20", "zmp": "21-22", "constraint": "23-24", "input_map": "25-26",
               "reduced_dynamics": "27-28", "control": "29-30"},
)
