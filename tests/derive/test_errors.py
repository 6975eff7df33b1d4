"""Every GeometryError and DerivationError path, one case each, the message naming the offending
model, field, symbol or body. (Raise sites: ``grep -n "raise \\(GeometryError\\|DerivationError\\)"
derive/``.) Paths no declaration can reach (its checks come first) are driven by putting a derived
intermediate in the instance's cache, which is where a derivation reads it."""
import dataclasses

import pytest
import sympy as sp

from zmpkit import derive
from zmpkit.derive import Coordinate, Gait, GeometryError, LegGeometry, Parameter
from zmpkit.derive.biped import Biped
from zmpkit.derive.chain import Chain, chain
from zmpkit.derive.geometry import Body
from zmpkit.derive.leg import DerivationError, solve_linear
from zmpkit.derive.models.articulated_biped import GEOMETRY as BIPED
from zmpkit.derive.pointmass import PointMassGeometry

a, b, z = sp.symbols("a b z", real=True)
m, l, g, M = sp.symbols("m l g M", positive=True)
PARAMS = (Parameter(m, "kg", 1.0), Parameter(l, "m", 0.1), Parameter(g, "m/s^2", 9.81))
TWO_LINKS = (l * (sp.sin(a) + sp.sin(b)), l * (sp.cos(a) + sp.cos(b)))
KNEE = ((l * sp.sin(a), l * sp.cos(a)),)


def declare(**overrides):
    spec = dict(name="test_leg", coordinates=(Coordinate(a, "rad", sample=(0.1, 0.9)),
                                              Coordinate(b, "rad", sample=(-0.9, -0.1))),
                parameters=PARAMS, trunk=TWO_LINKS, mass=m, gravity=g, joints=KNEE,
                gait=Gait(v_ref=0.1, y_ref=0.15, step_length=0.05))
    spec.update(overrides)
    return LegGeometry(**spec)


LEG_CASES = [
    (dict(name=None), "geometry: missing required field 'name'"),
    (dict(trunk=None), "test_leg: missing required field 'trunk'"),
    (dict(name="test-leg"), "geometry name 'test-leg' must be a Python identifier"),
    (dict(coordinates=(a, Coordinate(b, "rad"))), "test_leg: coordinates must be Coordinate objects, got a"),
    (dict(parameters=(m, l, g)), "test_leg: parameters must be Parameter objects, got m"),
    (dict(parameters=PARAMS + (Parameter(2 * l, "m", 1.0),)), r"parameters entry .*2\*l.* must wrap a sympy Symbol"),
    (dict(parameters=PARAMS + (Parameter(a, "m", 1.0),)), r"duplicate symbol name\(s\) \['a'\]"),
    (dict(coordinates=(Coordinate(a, "rad"),), trunk=(l * sp.sin(a), l * sp.cos(a))),
     "test_leg: a planar leg with one free input u needs exactly 2 coordinates, got 1"),
    (dict(trunk=TWO_LINKS + (l,)), r"test_leg: trunk kinematics must be \(x, y\), got 3 entries"),
    (dict(trunk=("l*sin(a)", TWO_LINKS[1])), "test_leg: trunk x must be a sympy expression"),
    (dict(trunk=(TWO_LINKS[0], z * sp.cos(b))), r"test_leg: trunk y uses undeclared symbol\(s\) \['z'\]"),
    (dict(joints=((l,),)), r"test_leg: joint 0 must be a point \(x, y\)"),
    (dict(joints=((z, l),)), r"test_leg: joint 0 uses undeclared symbol\(s\) \['z'\]"),
    (dict(joints=(("l*sin(a)", l),)), r"^test_leg: joint 0 must be a sympy expression of the coordinates, got 'l\*sin\(a\)'$"),
    (dict(ankle_height=a), r"test_leg: ankle_height uses undeclared symbol\(s\) \['a'\]"),
    (dict(trunk=(l * sp.sin(a), l * sp.cos(a))), r"test_leg: coordinate\(s\) \['b'\] do not appear"),
    (dict(trunk=(l * sp.sin(a + b), l * sp.cos(a + b))), "test_leg: the trunk kinematics have a singular Jacobian"),
    (dict(mass=M), "test_leg: mass M is not one of the parameters"),
    (dict(gravity=M), "test_leg: gravity M is not one of the parameters"),
    (dict(coordinates=(Coordinate(a, "deg"), Coordinate(b, "rad"))), "test_leg: coordinate a has unit 'deg'; a coordinate is an angle in 'rad' or a length in 'm'"),
    (dict(coordinates=(Coordinate(a, "rad"), Coordinate(b, "m"))),
     r"test_leg: sin\(b\) takes the sin/cos of coordinate\(s\) \['b'\], declared as lengths"),
    (dict(coordinates=(Coordinate(a, "rad"), Coordinate(b, "m")), trunk=(l * sp.sin(a) + b, l * sp.cos(a) + l * sp.cos(b))),
     r"^test_leg: cos\(b\) takes the sin/cos of coordinate\(s\) \['b'\], declared as lengths; declare an angle with "
     r"unit 'rad'$"),
    (dict(coordinates=(Coordinate(a, "rad"), Coordinate(b, "m")), trunk=(l * sp.sin(a) + b, l * sp.cos(a) + l * sp.tan(b))),
     r"^test_leg: tan\(b\) takes the sin/cos of coordinate\(s\) \['b'\], declared as lengths"),
    (dict(coordinates=(Coordinate(a, "rad", limits=(0.5, 0.5)), Coordinate(b, "rad"))),
     r"test_leg: coordinate a limits must be \(low, high\) with low < high, got \(0.5, 0.5\)"),
    (dict(coordinates=(Coordinate(a, "rad", limits=(1.0, 0.0)), Coordinate(b, "rad"))),
     r"test_leg: coordinate a limits must be \(low, high\) with low < high, got \(1.0, 0.0\)"),
    (dict(coordinates=(Coordinate(a, "rad"), Coordinate(b, "rad", sample=(0.5,)))),
     r"test_leg: coordinate b sample must be \(low, high\)"),
    (dict(gait={"v_ref": 0.1}), "test_leg: gait must be a Gait, got {'v_ref': 0.1}"),
    (dict(gait=Gait(v_ref=0.1, y_ref=0.15, step_length=0.05, q_guess=(0.5,))),
     r"test_leg: gait q_guess needs 2 values, got \(0.5,\)"),
]


@pytest.mark.parametrize("overrides,match", LEG_CASES, ids=[m for _, m in LEG_CASES])
def test_leg_declaration_errors_name_the_problem(overrides, match):
    with pytest.raises(GeometryError, match=match):
        declare(**overrides)


def test_parameter_bound_is_named():
    with pytest.raises(GeometryError, match="parameter m: bound must be 'positive', 'nonnegative' or '', got 'big'"):
        Parameter(m, "kg", 1.0, bound="big")


def test_point_mass_declaration_is_checked():
    with pytest.raises(GeometryError, match="geometry name 'point mass' must be a Python identifier"):
        PointMassGeometry(name="point mass", parameters=PARAMS)
    with pytest.raises(GeometryError, match=r"point_mass2: duplicate symbol name\(s\) \['m'\]"):
        PointMassGeometry(name="point_mass2", parameters=PARAMS + (Parameter(sp.Symbol("m"), "kg", 1.0),))


TH = sp.symbols("theta1:6", real=True)
BIPED_CASES = [
    (dict(name="two legs"), "biped name 'two legs' must be a Python identifier"),
    (dict(swing=(TH[2], BIPED.swing[1])), "articulated_biped: swing must be Coordinate objects, got theta3"),
    (dict(bodies=BIPED.bodies + ("foot",)), "articulated_biped: bodies must be Body objects, got 'foot'"),
    (dict(stance=BIPED.stance[:1]), "the stance chain places the trunk .* needs 2 coordinates, got 1"),
    (dict(swing=()), "articulated_biped: a biped needs at least one swing coordinate"),
    (dict(parameters=BIPED.parameters + (Parameter(sp.Symbol("m", positive=True), "kg", 1.0),)),
     r"articulated_biped: duplicate symbol name\(s\) \['m'\] .*'m' is reserved"),
    (dict(trunk=BIPED.trunk[:1]), r"articulated_biped: trunk and swing_foot must be \(x, y\)"),
    (dict(swing_foot=BIPED.swing_foot + (l,)), r"articulated_biped: trunk and swing_foot must be \(x, y\)"),
    (dict(bodies=BIPED.bodies + (Body("bag", M, (0, l)),)),
     r"articulated_biped: body bag mass uses undeclared symbol\(s\) \['M'\]"),
    (dict(trunk=(BIPED.trunk[0] + TH[2] * 0 + l * sp.sin(TH[2]), BIPED.trunk[1])),
     "articulated_biped: the trunk must depend on the stance coordinates only"),
    (dict(trunk=(l * sp.sin(TH[0] + TH[1]), l * sp.cos(TH[0] + TH[1]))),
     "articulated_biped: the trunk kinematics have a singular Jacobian everywhere"),
    (dict(gait="slow"), "articulated_biped: gait must be a Gait, got 'slow'"),
    (dict(swing=BIPED.swing + (Coordinate(TH[4], "rad"),)),
     "articulated_biped: the swing chain places the swing foot .* needs 2 coordinates, got 3"),
    (dict(trunk=(BIPED.trunk[0] + z, BIPED.trunk[1])), r"articulated_biped: trunk x uses undeclared symbol\(s\) \['z'\]"),
    (dict(trunk=(BIPED.trunk[0], BIPED.trunk[1] + z)), r"^articulated_biped: trunk y uses undeclared symbol\(s\) \['z'\]$"),
    (dict(swing_foot=(BIPED.swing_foot[0] + z, BIPED.swing_foot[1])),
     r"^articulated_biped: swing_foot x uses undeclared symbol\(s\) \['z'\]$"),
    (dict(swing_foot=(BIPED.swing_foot[0], BIPED.swing_foot[1] + z)),
     r"^articulated_biped: swing_foot y uses undeclared symbol\(s\) \['z'\]$"),
    (dict(bodies=BIPED.bodies + (Body("bag", BIPED.parameters[0].symbol, (z, 0)),)),
     r"^articulated_biped: body bag x uses undeclared symbol\(s\) \['z'\]$"),
    # a biped's coordinate units are a leg's: an angle in rad (what the trig ring simplifies) or a length
    (dict(stance=(dataclasses.replace(BIPED.stance[0], unit="deg"), BIPED.stance[1])),
     r"^articulated_biped: coordinate theta1 has unit 'deg'; a coordinate is an angle in 'rad' or a length in 'm'$"),
    (dict(swing=(dataclasses.replace(BIPED.swing[0], unit="m"), BIPED.swing[1])),
     r"^articulated_biped: (sin|cos)\(.*theta3.*\) takes the sin/cos of coordinate\(s\) \['theta3'\], declared as "
     r"lengths; declare an angle with unit 'rad'$"),
    (dict(gravity=M), "articulated_biped: gravity M is not one of the parameters"),
    (dict(leg_masses=(M,)), "articulated_biped: leg_masses M is not one of the parameters"),
]


@pytest.mark.parametrize("overrides,match", BIPED_CASES, ids=[m for _, m in BIPED_CASES])
def test_biped_declaration_errors_name_the_problem(overrides, match):
    with pytest.raises(GeometryError, match=match):
        dataclasses.replace(BIPED, **overrides)


# -- DerivationError: leg.py ----------------------------------------------------------------
def test_massive_legs_have_a_torque_free_zmp_term():
    shank = Body("shank", m, (l / 2 * sp.sin(a), l / 2 * sp.cos(a)))
    leg = derive.Leg(declare(bodies=(Body("trunk", m, TWO_LINKS), shank)))
    with pytest.raises(DerivationError, match="test_leg: the ZMP constraint has a torque-free term.*massless legs"):
        leg.zmp_constraint


def cached(leg, **values):
    """``leg`` with derived intermediates set, as if derived so (a cached_property reads __dict__).
    Its results then follow from the fakes, so it gets a store of its own: what it derives must not
    reach the other Legs of the same content that share results (derive/leg.py, _SHARED)."""
    leg._store = {"ring": leg.ring}
    leg.__dict__.update(values)
    return leg


def test_a_vertical_scale_that_changes_sign_is_named():
    leg = derive.Leg(declare())
    # a + b spans (-0.8, 0.8) over the declared samples: sin(a + b) takes both signs
    leg = cached(leg, _reduced_unsigned=sp.Matrix([0, leg.u * sp.sin(a + b)]))
    with pytest.raises(DerivationError, match=r"test_leg: the vertical scale \(-l\*cos\(a\) - l\*cos\(b\)\)/\(sin\(a\)\*cos\(b\) .*\) changes sign over"):
        leg.zmp_constraint


def test_the_sign_of_the_vertical_scale_is_read_on_a_5_by_5_grid_of_the_declared_samples():
    """The postures it is read at: the midpoints of 5 equal parts of each coordinate's sample range
    (a in (0.1, 0.9), b in (-0.9, -0.1)), every pair; a value the expression cannot take is skipped."""
    leg = derive.Leg(declare())
    mids = lambda lo, hi: [lo + (hi - lo) * (k + 0.5) / 5 for k in range(5)]  # noqa: E731
    expected = [pa + 10 * pb for pa in mids(0.1, 0.9) for pb in mids(-0.9, -0.1)]
    assert leg.at_working_postures(a + 10 * b) == pytest.approx(expected, rel=0, abs=1e-15)
    assert len(leg.at_working_postures(1 / (a - 0.18))) == 20  # a = 0.18: a division by zero
    assert len(leg.at_working_postures(sp.sqrt(a - 0.5))) == 15  # a = 0.18, 0.34: no real root (skipped, not NaN)
    # a coordinate declared with neither a sample range nor limits is read over [-1, 1]
    free = derive.Leg(declare(coordinates=(Coordinate(a, "rad"), Coordinate(b, "rad", limits=(-0.5, 0.5)))))
    expected = [pa + 10 * pb for pa in mids(-1.0, 1.0) for pb in mids(-0.5, 0.5)]
    assert free.at_working_postures(a + 10 * b) == pytest.approx(expected, rel=0, abs=1e-15)


def test_reduced_dynamics_that_depend_on_velocities_are_named():
    leg = derive.Leg(declare())
    da = leg.velocities[0]
    leg = cached(leg, _constraint_row=[1 + da, sp.Integer(1)])
    with pytest.raises(DerivationError, match="test_leg: the reduced trunk dynamics depend on the joint velocities"):
        leg.reduced_dynamics


def test_vertical_dynamics_that_depend_on_delta_are_named():
    leg = derive.Leg(declare())
    leg = cached(leg, _reduced_unsigned=sp.Matrix([0, leg.u * leg.delta]))
    with pytest.raises(DerivationError, match=r"test_leg: the vertical dynamics depend on delta: .*delta"):
        leg.vertical_scale


def test_a_horizontal_law_through_u_is_named():
    leg = derive.Leg(declare())
    u, y = leg.u, leg.trunk[1]
    leg = cached(leg, reduced_dynamics=sp.Matrix([u ** 2, -y * u / m - g]))
    with pytest.raises(DerivationError, match=r"test_leg: beta \* xdd depends on u: .*u"):
        leg.control


def test_solving_for_an_unknown_that_is_not_affine_is_named():
    with pytest.raises(DerivationError, match=r"expected an expression affine in a, got a\*\*2 \+ 1"):
        solve_linear(a ** 2 + 1, a)
    with pytest.raises(DerivationError, match="expected an expression affine in b"):
        solve_linear(a + 1, b)


# -- DerivationError: biped.py ----------------------------------------------------------------
def test_a_body_that_does_not_turn_with_the_robot_is_named():
    fixed = Body("anchor", BIPED.bodies[0].mass, (sp.Rational(1, 20), 0))
    biped = Biped(dataclasses.replace(BIPED, bodies=BIPED.bodies + (fixed,)))
    with pytest.raises(DerivationError, match="articulated_biped: body anchor does not follow a rigid rotation"):
        biped.ankle_rotation


def test_the_rigid_rotation_needs_two_swing_coordinates():
    """Not reachable by a declaration (it is checked first): a swing chain cut after the check."""
    geometry = dataclasses.replace(BIPED)
    object.__setattr__(geometry, "swing", BIPED.swing[:1])
    with pytest.raises(DerivationError, match="articulated_biped: the rigid rotation about the ankle needs 2 swing"):
        Biped(geometry).ankle_rotation


# -- DerivationError: chain.py (the MuJoCo chain) ----------------------------------------------
def test_a_segment_along_no_coordinate_angle_is_named():
    leg = derive.Leg(declare(joints=()))  # ankle straight to the trunk: along neither link
    with pytest.raises(DerivationError, match=r"test_leg: segment 0 = .* points along no angle"):
        chain(leg).segments


def test_a_skeleton_with_the_wrong_number_of_joints_is_named():
    """A prismatic leg drawn with a midpoint: hinge + slide, then a second slide: 3 joints for 2."""
    theta, r = sp.symbols("theta r", real=True)
    leg = derive.Leg(LegGeometry(
        name="test_pole", coordinates=(Coordinate(theta, "rad"), Coordinate(r, "m", limits=(0.1, 0.3))),
        parameters=PARAMS, trunk=(r * sp.sin(theta), r * sp.cos(theta)), mass=m, gravity=g,
        joints=((r / 2 * sp.sin(theta), r / 2 * sp.cos(theta)),)))
    with pytest.raises(DerivationError, match=r"test_pole: the skeleton gives 3 MuJoCo joints \(hinge0, slide0, "
                                              r"slide1\) for 2 coordinates"):
        chain(leg).joint_values


def test_a_singular_joint_map_is_named():
    """Not reachable from a valid leg (its trunk Jacobian would be singular too): a chain of two
    hinges that both turn with a alone."""
    up = lambda angle: sp.Matrix([sp.sin(angle), sp.cos(angle)])  # noqa: E731
    points = [(0, 0), tuple(l * up(a)), tuple(l * up(a) + l * up(2 * a))]
    c = Chain("test_chain", (a, b), (a, b), (l,), points, (), [{a: 0.3, b: 0.2, l: 0.1}])
    with pytest.raises(DerivationError, match="test_chain: the joint map of the MuJoCo chain is singular"):
        c.jacobian


def test_a_body_fixed_in_no_link_is_named():
    leg = derive.Leg(declare(bodies=(Body("trunk", m, TWO_LINKS), Body("loose", m, (l * sp.sin(a) * sp.cos(b), l)))))
    with pytest.raises(DerivationError) as raised:
        chain(leg).attachments
    assert str(raised.value) == ("test_leg: body loose moves with no link of the MuJoCo chain (its centre is fixed "
                                 "in no link frame, nor at a fixed share of a telescopic segment)")


def test_a_body_at_a_share_of_a_later_telescopic_segment_is_found_past_the_segments_before_it():
    """The search for the slide that carries a body goes on past a rigid segment, and past a
    telescopic one whose length is no coordinate (l + c: no slide to couple to, nothing found)."""
    th, ph, l, r = sp.symbols("theta phi l r", real=True)
    c, m_ = sp.symbols("c m", positive=True)
    u = lambda angle: sp.Matrix([sp.sin(angle), sp.cos(angle)])  # noqa: E731
    samples = [{th: 0.1, ph: -0.2, l: 0.3, r: 0.25, c: 0.1}]
    share = [{"name": "share1_0", "joint": "slide1", "segment": 1, "ratio": 0.5}]
    for first, q in ((c * u(th), (th, ph, r)),             # a rigid shank, then a telescopic thigh
                     ((l + c) * u(th), (th, l, ph, r))):   # a telescopic shank of length l + c, then one of r
        hip = first + r * u(ph)
        c_ = Chain("mixed", q, (th, ph), (c, m_), [sp.zeros(2, 1), first, hip],
                   [Body("trunk", m_, tuple(hip)), Body("thigh", m_, tuple(first + r / 2 * u(ph)))], samples)
        assert c_.attachments == [(3, 0, 0, 0), (4, 0, 0, 0)] and c_.couplings == share
    alone = Chain("alone", (th, l), (th,), (c, m_), [sp.zeros(2, 1), (l + c) * u(th)],
                  [Body("trunk", m_, tuple((l + c) * u(th))), Body("mid", m_, tuple(l / 2 * u(th)))], samples)
    with pytest.raises(DerivationError, match="alone: body mid moves with no link of the MuJoCo chain"):
        alone.attachments


def test_the_chains_mjcf_angles_are_relative_to_the_parent_and_its_joint_forces_divide_by_the_jacobian():
    """A first segment turned pi/6 at q = 0: the second's angle in the MJCF is relative to it (-pi/6);
    a slide of length 2 r moves twice as far as r: the joint force doing the work of f is f / 2 (J^-T tau)."""
    th, ph, r = sp.symbols("theta phi r", real=True)
    c, m_ = sp.symbols("c m", positive=True)
    u = lambda angle: sp.Matrix([sp.sin(angle), sp.cos(angle)])  # noqa: E731
    samples = [{th: 0.1, ph: -0.2, r: 0.25, c: 0.1}]
    knee = c * u(th + sp.pi / 6)
    hip = knee + r * u(ph)
    turned = Chain("turned", (th, ph, r), (th, ph), (c, m_), [sp.zeros(2, 1), knee, hip],
                   [Body("trunk", m_, tuple(hip))], samples)
    (geometry,) = [s for s in turned.functions("t", sp.symbols("tau1 tau2 f"), sp.Integer(0), sp.Symbol("g"))
                   if s.name == "t_mjcf_geometry"]
    assert {port.name: port.symbols for port in geometry.outputs}["angle"] == (sp.pi / 6, -sp.pi / 6)
    tau, f = sp.symbols("tau f")
    doubled = Chain("doubled", (th, r), (th,), (c, m_), [sp.zeros(2, 1), 2 * r * u(th)],
                    [Body("trunk", m_, tuple(2 * r * u(th)))], samples)
    assert list(doubled.joint_forces([tau, f])) == [tau, f / 2]


def test_a_rigid_body_at_a_share_of_a_telescopic_segment_rides_its_slide_tilted_by_its_angle():
    """prismatic with a shank of inertia I at half the leg's length, turned 0.3 rad off the leg: a
    share slide of ratio 1/2 carries it, tilted 0.3; a body whose angle off the leg varies (2 theta)
    is fixed in no link."""
    from zmpkit.derive.models.prismatic import GEOMETRY as P, l as length, m as mass, theta

    inertia = sp.Symbol("I", positive=True)

    def leg(angle):
        shank = Body("shank", mass, (length / 2 * sp.sin(theta), length / 2 * sp.cos(theta)), angle, inertia)
        return derive.Leg(dataclasses.replace(P, parameters=P.parameters + (Parameter(inertia, "kg*m^2", 1e-3),),
                                              bodies=(Body("trunk", mass, P.trunk), shank)))
    c = chain(leg(theta + sp.Rational(3, 10)))
    assert c.attachments == [(1, 0, 0, 0), (2, 0, 0, sp.Rational(3, 10))]
    assert c.couplings == [{"name": "share0_0", "joint": "slide0", "segment": 0, "ratio": 0.5}]
    with pytest.raises(DerivationError, match="prismatic: body shank moves with no link of the MuJoCo chain"):
        chain(leg(2 * theta)).attachments


def test_the_vertical_scale_is_of_the_trunks_height_above_the_ground_the_ankle_height_included():
    """c (ydd + g) = -(y + h) u (vertical_scale's definition) holds of the derived reduced dynamics
    of the prismatic leg with its ankle h = 0 and h = 2 cm above the sole: y + h is the trunk's
    height above the ground, where the ZMP lies."""
    from zmpkit.derive.models.prismatic import GEOMETRY as P

    for h in (0, sp.Rational(1, 50)):
        leg = derive.Leg(dataclasses.replace(P, ankle_height=h))
        c, ydd = leg.vertical_scale, leg.reduced_dynamics[1]
        assert not c.has(leg.u, leg.delta)
        assert sp.simplify(c * (ydd + leg.g) + (leg.trunk[1] + h) * leg.u) == 0, h


def test_the_mjcf_functions_carry_a_legs_ankle_height_and_a_chain_that_fails_gives_its_error():
    """mjcf_functions: the leg's declared ankle height in NAME_mjcf_geometry (a biped declares none:
    0), and for a leg whose bodies no MuJoCo chain carries, no functions and the reason, which the
    manifest keeps and `zmpkit export-mjcf` shows."""
    from zmpkit.derive.chain import mjcf_functions
    from zmpkit.derive.models.prismatic import GEOMETRY as P, l as length, m as mass, theta

    specs, description = mjcf_functions(derive.Leg(dataclasses.replace(P, ankle_height=sp.Rational(1, 50))))
    geometry = next(f for f in specs if f.name == "prismatic_mjcf_geometry")
    assert {port.name: port.symbols for port in geometry.outputs}["ankle_height"] == (sp.Rational(1, 50),)
    assert "error" not in description
    inertia = sp.Symbol("I", positive=True)
    shank = Body("shank", mass, (length / 2 * sp.sin(theta), length / 2 * sp.cos(theta)), 2 * theta, inertia)
    turning = derive.Leg(dataclasses.replace(P, parameters=P.parameters + (Parameter(inertia, "kg*m^2", 1e-3),),
                                             bodies=(Body("trunk", mass, P.trunk), shank)))
    assert mjcf_functions(turning) == ((), {"error": "prismatic: body shank moves with no link of the MuJoCo chain (its "
                                                     "centre is fixed in no link frame, nor at a fixed share of a "
                                                     "telescopic segment)"})


def test_a_gait_without_q_guess_starts_at_the_middle_of_each_samples_range_and_its_gains_are_read_there():
    """Leg.gait with no q_guess declared: the middle of each coordinate's sample range (limits for
    one without, 0 for one with neither), the vertical gains from the scale at that posture, and
    every number a float (an int declared, v_ref = 1, too)."""
    leg = derive.Leg(declare(gait=Gait(v_ref=1, y_ref=0.15, step_length=0.05)))
    gait = leg.gait()
    assert gait["q_guess"] == [0.5, -0.5] and type(gait["v_ref"]) is float and gait["v_ref"] == 1.0
    values = {p.symbol: p.value for p in leg.geometry.parameters}
    c = float(leg.vertical_scale.xreplace({**values, a: 0.5, b: -0.5}))
    assert gait["k_py"] == pytest.approx(400 * c, rel=1e-12) and gait["k_vy"] == pytest.approx(28 * c, rel=1e-12)
    limited = derive.Leg(declare(coordinates=(Coordinate(a, "rad", limits=(0.2, 0.6)), Coordinate(b, "rad")),
                                 gait=Gait(v_ref=0.1, y_ref=0.15, step_length=0.05)))
    assert limited.gait()["q_guess"] == [0.4, 0.0]


def test_the_chains_signs_are_read_at_three_postures_spanning_each_coordinates_range():
    """working_samples: the midpoints of 3 equal parts of each coordinate's sample range (or limits,
    or [-1, 1]), every coordinate at once, with the declared parameter values."""
    from zmpkit.derive.chain import working_samples

    coordinates = (Coordinate(a, "rad", sample=(0.1, 0.7)), Coordinate(b, "rad", limits=(-0.9, -0.3)),
                   Coordinate(sp.Symbol("z", real=True), "m"))
    z = coordinates[2].symbol
    samples = working_samples(coordinates, PARAMS)
    expected = [(0.2, -0.8, -2 / 3), (0.4, -0.6, 0.0), (0.6, -0.4, 2 / 3)]
    assert len(samples) == 3
    for got, (va, vb, vz) in zip(samples, expected):
        assert got[a] == pytest.approx(va, abs=1e-15) and got[b] == pytest.approx(vb, abs=1e-15)
        assert got[z] == pytest.approx(vz, abs=1e-15) and got[m] == 1.0 and got[l] == 0.1 and got[g] == 9.81
    assert len(working_samples(coordinates, PARAMS, count=5)) == 5


def test_a_segment_needs_a_positive_length_along_an_angle_or_a_fixed_turn_of_it():
    """A fixed vertical post (no trig) is along angle 0; a length zero at a sample is not positive;
    a segment along no angle is refused naming it and what the chain needs."""
    th, r = sp.symbols("theta r", real=True)
    c, m_ = sp.symbols("c m", positive=True)
    u = lambda angle: sp.Matrix([sp.sin(angle), sp.cos(angle)])  # noqa: E731
    top = sp.Matrix([0, c])
    post = Chain("post", (th,), (th,), (c, m_), [sp.zeros(2, 1), top, top + c * u(th)],
                 [Body("trunk", m_, tuple(top + c * u(th)))], [{th: 0.1, c: 0.1}])
    assert [s.phi for s in post.segments] == [0, th] and post.segments[0].length == c
    assert not Chain("zero", (r,), (), (c,), [], [], [{r: 0.0}, {r: 0.1}])._positive(r)
    odd = Chain("odd", (th,), (th,), (c, m_), [sp.zeros(2, 1), sp.Matrix([th, c])], [], [{th: 0.1, c: 0.1}])
    with pytest.raises(DerivationError) as err:
        odd.segments
    assert str(err.value) == ("odd: segment 0 = (theta, c) points along no angle of the coordinates: the MuJoCo chain "
                              "needs each segment along a coordinate's angle (or a fixed turn of it)")
