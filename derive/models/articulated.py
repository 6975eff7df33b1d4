"""Section 4.1: the biped with articulated joints (Figures 5-6)."""
import sympy as sp

from ..geometry import Body, Coordinate, Gait, LegGeometry, Parameter, box_inertia

theta1, theta2 = sp.symbols("theta1 theta2", real=True)
m, l, g, I_trunk = sp.symbols("m l g I_trunk", positive=True)
M, TRUNK = 1.54, (0.1, 0.1)  # kg, the whole robot; m, the trunk's box (issue 31: the paper gives no size)
trunk = (l * (sp.sin(theta1) + sp.sin(theta2)), l * (sp.cos(theta1) + sp.cos(theta2)))

GEOMETRY = LegGeometry(
    name="articulated",
    section="4.1",
    description="two links of length l; theta1, theta2 are the links' absolute angles from the vertical",
    coordinates=(
        Coordinate(theta1, "rad", note="lower link (ankle to knee), from the vertical", sample=(0.1, 0.9)),
        Coordinate(theta2, "rad", note="upper link (knee to trunk), from the vertical", sample=(-0.9, -0.1)),
    ),
    parameters=(
        Parameter(m, "kg", M, "whole robot (1.54 kg) lumped at the trunk: the legs are massless"),
        Parameter(l, "m", 0.138, "link length, 138 mm"),
        Parameter(g, "m/s^2", 9.81, "gravity"),
        Parameter(I_trunk, "kg m^2", box_inertia(M, *TRUNK),
                  "trunk's central inertia, a 0.1 m x 0.1 m box of mass m (not the paper's: its trunk is a point); "
                  "held upright, it is in none of the dynamics"),
    ),
    trunk=trunk,
    bodies=(Body("trunk", m, trunk, inertia=I_trunk),),  # upright: its angle fixed at 0
    joints=((l * sp.sin(theta1), l * sp.cos(theta1)),),  # the knee
    mass=m,
    gravity=g,
    gait=Gait(v_ref=0.15, y_ref=0.24, step_length=0.10, heel=-0.03, toe=0.05,
              k_px=0.22, k_vx=0.15, k_py=85.0, k_vy=6.0, y_min=0.15, q_guess=(0.5, -0.5)),
    equations={"dynamics": "19-20", "zmp": "21-22", "constraint": "23-24", "input_map": "25-26",
               "reduced_dynamics": "27-28", "control": "29-30"},
)
