"""Issue 9: the prismatic biped of Section 4.2 as a whole robot with massive legs, in single support."""
import sympy as sp

from ..biped import BipedGeometry
from ..geometry import Body, Coordinate, Parameter, box_inertia
from .prismatic import GEOMETRY as PAPER  # the paper's robot: its gait

theta, l, theta_s, l_s = sp.symbols("theta l theta_s l_s", real=True)
m_leg, m_foot, m_trunk, g, I_trunk = sp.symbols("m_leg m_foot m_trunk g I_trunk", positive=True)
M_TRUNK, TRUNK = 1.43, (0.1, 0.1)  # kg; m, the trunk's box (issue 31: the paper gives no size)


def _up(angle):
    """Unit vector of a leg's axis from its foot end to its hip end, at ``angle`` from the vertical."""
    return sp.Matrix([sp.sin(angle), sp.cos(angle)])


hip = l * _up(theta)
swing_foot = hip - l_s * _up(theta_s)

GEOMETRY = BipedGeometry(
    name="prismatic_biped",
    section="4.2 (legs with mass)",
    description="two telescopic legs, (theta, l) stance and (theta_s, l_s) swing, each axis from the foot "
                "end to the hip end; each leg's mass a point at mid-leg, each foot's a point at its ankle",
    stance=(
        Coordinate(theta, "rad", force="tau", note="stance leg angle, from the vertical", sample=(-0.5, 0.5)),
        Coordinate(l, "m", force="f", limits=(0.2, 0.4), note="stance leg length"),
    ),
    swing=(
        Coordinate(theta_s, "rad", force="tau_s", note="swing leg angle, from the vertical", sample=(-0.5, 0.5)),
        Coordinate(l_s, "m", force="f_s", limits=(0.2, 0.4), note="swing leg length"),
    ),
    parameters=(
        Parameter(m_leg, "kg", 0.16, "each leg, a point at mid-leg", bound="nonnegative"),
        # the feet are the export's (runtime/mujoco/mjcf.py): the stance foot's weight goes straight to the
        # ground; the swing foot's moves the ZMP (0.65 mm at 10 g), so the law must know it; 3 g, as the
        # MuJoCo contact of a 1 g foot flickers and lets it flip under the ankle torque, and 5 g feet
        # already topple the paper's massless law at every sole margin
        Parameter(m_foot, "kg", 0.003, "each foot, a point at its ankle (3 g)", bound="nonnegative"),
        Parameter(m_trunk, "kg", M_TRUNK, "trunk, a point mass at the hip (1.75 kg in all, feet aside)"),
        Parameter(g, "m/s^2", 9.81, "gravity"),
        Parameter(I_trunk, "kg m^2", box_inertia(M_TRUNK, *TRUNK),
                  "trunk's central inertia, a 0.1 m x 0.1 m box of mass m_trunk (not the paper's: its trunk is a "
                  "point); held upright, it is in none of the dynamics"),
    ),
    trunk=tuple(hip),
    swing_foot=tuple(swing_foot),
    bodies=(
        Body("stance_leg", m_leg, tuple(l / 2 * _up(theta))),
        Body("trunk", m_trunk, tuple(hip), inertia=I_trunk),  # upright: its angle fixed at 0
        Body("swing_leg", m_leg, tuple(hip - l_s / 2 * _up(theta_s))),
        Body("swing_foot", m_foot, tuple(swing_foot)),
    ),
    leg_masses=(m_leg, m_foot),
    gravity=g,
    gait=PAPER.gait,
    equations={"dynamics": "31-32 (all bodies)", "zmp": "21 (all bodies)", "constraint": "33 (affine)",
               "control": "29-30 (mass-aware, by analogy)"},
)
