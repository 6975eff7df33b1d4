"""Issue 9: the articulated biped of Section 4.1 as a whole robot with massive links, in single support."""
import sympy as sp

from ..biped import BipedGeometry
from ..geometry import Body, Coordinate, Parameter, box_inertia
from .articulated import GEOMETRY as PAPER  # the paper's robot: its gait

theta1, theta2, theta3, theta4 = sp.symbols("theta1 theta2 theta3 theta4", real=True)
l, m_link, m_foot, m_trunk, g, I_trunk = sp.symbols("l m_link m_foot m_trunk g I_trunk", positive=True)
M_TRUNK, TRUNK = 0.90, (0.1, 0.1)  # kg; m, the trunk's box (issue 31: the paper gives no size)


def _up(angle):
    """Unit vector of a link's axis from its foot end to its hip end, at ``angle`` from the vertical."""
    return sp.Matrix([sp.sin(angle), sp.cos(angle)])


knee = l * _up(theta1)
hip = knee + l * _up(theta2)
swing_knee = hip - l * _up(theta3)
swing_foot = swing_knee - l * _up(theta4)
rod = m_link * l**2 / 12  # uniform rod about its centre


def _link(name, lower, angle):
    return Body(name, m_link, tuple(lower + l / 2 * _up(angle)), angle, rod)


GEOMETRY = BipedGeometry(
    name="articulated_biped",
    section="4.1 (legs with mass)",
    description="two legs of two uniform links of length l; theta1..theta4 the links' absolute angles "
                "from the vertical, each link's axis pointing up the leg; each foot a point mass at its ankle",
    stance=(
        Coordinate(theta1, "rad", note="stance shank (ankle to knee), from the vertical", sample=(0.1, 0.9)),
        Coordinate(theta2, "rad", note="stance thigh (knee to hip), from the vertical", sample=(-0.9, -0.1)),
    ),
    swing=(
        Coordinate(theta3, "rad", note="swing thigh (swing knee to hip), from the vertical", sample=(-0.9, -0.1)),
        Coordinate(theta4, "rad", note="swing shank (swing foot to swing knee), from the vertical", sample=(0.1, 0.9)),
    ),
    parameters=(
        Parameter(l, "m", 0.138, "link length, 138 mm"),
        Parameter(m_link, "kg", 0.16, "each link, a uniform rod (0.32 kg a leg)", bound="nonnegative"),
        # the feet are the export's (runtime/mujoco/mjcf.py): the stance foot's weight goes straight to the
        # ground; the swing foot's moves the ZMP, so the law must know it; 3 g, as the MuJoCo
        # contact of a 1 g foot flickers and lets it flip under the ankle torque, and 5 g feet already
        # topple the paper's massless law at every sole margin (notebook 05)
        Parameter(m_foot, "kg", 0.003, "each foot, a point at its ankle (3 g)", bound="nonnegative"),
        Parameter(m_trunk, "kg", M_TRUNK, "trunk, a point mass at the hip (1.54 kg in all, feet aside)"),
        Parameter(g, "m/s^2", 9.81, "gravity"),
        Parameter(I_trunk, "kg m^2", box_inertia(M_TRUNK, *TRUNK),
                  "trunk's central inertia, a 0.1 m x 0.1 m box of mass m_trunk (not the paper's: its trunk is a "
                  "point); held upright, it is in none of the dynamics"),
    ),
    trunk=tuple(hip),
    swing_foot=tuple(swing_foot),
    joints=(tuple(knee),),
    swing_joints=(tuple(swing_knee),),
    bodies=(
        _link("stance_shank", sp.zeros(2, 1), theta1),
        _link("stance_thigh", knee, theta2),
        Body("trunk", m_trunk, tuple(hip), inertia=I_trunk),  # upright: its angle fixed at 0
        _link("swing_thigh", swing_knee, theta3),
        _link("swing_shank", swing_foot, theta4),
        Body("swing_foot", m_foot, tuple(swing_foot)),
    ),
    leg_masses=(m_link, m_foot),
    gravity=g,
    gait=PAPER.gait,
    equations={"dynamics": "19-20 (all bodies)", "zmp": "21-22 (all bodies)", "constraint": "23 (affine)",
               "control": "29-30 (mass-aware)"},
)
