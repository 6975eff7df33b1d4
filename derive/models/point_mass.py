"""Sections 2-3: the point mass moved by the ground reaction through its ZMP (eqs 1-18)."""
from ..geometry import Parameter
from ..pointmass import PointMassGeometry, g, m

GEOMETRY = PointMassGeometry(
    name="point_mass",
    section="2-3",
    parameters=(
        Parameter(m, "kg", 1.0, "Sections 2-3 give no value: a 1 kg mass, for illustration"),
        Parameter(g, "m/s^2", 9.81, "gravity"),
    ),
    gait=dict(law="velocity", v_ref=0.3, x_ref=1.0, h_ref=0.8, duration=20.0, y0=0.8),
)
