"""Section 4.2: the biped with a prismatic leg (Figures 10-11)."""
import sympy as sp

from ..geometry import Body, Coordinate, Gait, LegGeometry, Parameter, box_inertia

theta, l = sp.symbols("theta l", real=True)
m, g, I_trunk = sp.symbols("m g I_trunk", positive=True)
M, TRUNK = 1.75, (0.1, 0.1)  # kg, the whole robot; m, the trunk's box (issue 31: the paper gives no size)
trunk = (l * sp.sin(theta), l * sp.cos(theta))

GEOMETRY = LegGeometry(
    name="prismatic",
    section="4.2",
    description="a telescopic leg of length l at ankle angle theta from the vertical",
    coordinates=(
        Coordinate(theta, "rad", force="tau", note="ankle angle of the leg, from the vertical", sample=(-0.5, 0.5)),
        Coordinate(l, "m", force="f", limits=(0.2, 0.4),
                   note="leg length: at most the 400 mm of the paper; the stroke (down to 200 mm) is assumed"),
    ),
    parameters=(
        Parameter(m, "kg", M, "whole robot (1.75 kg) lumped at the trunk: the legs are massless"),
        Parameter(g, "m/s^2", 9.81, "gravity"),
        Parameter(I_trunk, "kg m^2", box_inertia(M, *TRUNK),
                  "trunk's central inertia, a 0.1 m x 0.1 m box of mass m (not the paper's: its trunk is a point); "
                  "held upright, it is in none of the dynamics"),
    ),
    trunk=trunk,
    bodies=(Body("trunk", m, trunk, inertia=I_trunk),),  # upright: its angle fixed at 0
    mass=m,
    gravity=g,
    gait=Gait(v_ref=0.20, y_ref=0.36, step_length=0.12, heel=-0.03, toe=0.05,
              k_px=0.33, k_vx=0.22, k_py=700.0, k_vy=49.0, y_min=0.2, q_guess=(0.0, 0.36)),
    equations={"dynamics": "31-32", "zmp": "21", "constraint": "33", "input_map": "25-26 (by analogy)",
               "reduced_dynamics": "27-28 (by analogy)", "control": "29-30 (by analogy)"},
)
