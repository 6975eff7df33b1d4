"""The whole biped with massive legs (issue 9) against independent routes.

Newton-Euler on each chain, written here by hand in numpy (relative-motion kinematics link by
link, then forces and moments from the free end inward), checks the Lagrangian dynamics, the ZMP
of the torques and the ground reaction. The mass-aware law is checked on the derived model (the
ZMP lands on the commanded delta, the outputs follow their targets) and, with the leg masses at
zero, against the paper's massless law."""
import numpy as np
import pytest
import sympy as sp

from zmpkit import derive
from zmpkit.derive.biped import Biped, BipedGeometry, MASSLESS_MASS
from zmpkit.derive.geometry import Coordinate, GeometryError
from zmpkit.derive.models import articulated_biped, prismatic_biped

from support import kinds
from support.newton_euler_biped import NEWTON_EULER, close

N = 200
TOL = 1e-10  # reached: 4e-16 (dynamics) to 1.3e-12 (the ZMP, a ratio over f_y, small at some random torques)


@pytest.fixture(scope="module")
def bipeds():
    return {mod.GEOMETRY.name: Biped(mod.GEOMETRY) for mod in (articulated_biped, prismatic_biped)}


def compile_(exprs, symbols):
    """Vectorised numpy evaluation of ``exprs`` (with common subexpressions shared)."""
    fn = sp.lambdify(list(symbols), list(exprs), "numpy", cse=True)

    def call(values):
        out = fn(*(values[s] for s in symbols))
        return np.array([np.broadcast_to(np.asarray(o, dtype=float), (N,)) for o in out])
    return call


def states(biped, seed, masses=True):
    """Seeded random states, accelerations, torques and parameters (paper masses x [0.5, 2])."""
    rng = np.random.default_rng(seed)
    q = biped.coordinates
    ranges = {"theta1": (0.1, 0.9), "theta2": (-0.9, -0.1), "l": (0.2, 0.4), "l_s": (0.2, 0.4)}
    v = {s: rng.uniform(*ranges.get(s.name, (-0.6, 0.6)), N) for s in q}
    for group in (biped.velocities, biped.torques):
        v.update({s: rng.uniform(-1.0, 1.0, N) for s in group})
    v.update({s: rng.uniform(-3.0, 3.0, N) for s in biped.accelerations})
    for p in biped.geometry.parameters:
        scale = rng.uniform(0.5, 2.0, N) if p.unit == "kg" else np.ones(N)
        v[p.symbol] = p.value * scale
        if not masses and p.symbol in biped.geometry.leg_masses:
            v[p.symbol] = np.zeros(N)
    return v


def arrays(v, symbols):
    return np.array([v[s] for s in symbols])




def newton_euler(biped, v, ddq):
    return NEWTON_EULER[biped.name](arrays(v, biped.coordinates), arrays(v, biped.velocities), ddq,
                                    arrays(v, biped.parameters))


# -- dynamics ----------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(NEWTON_EULER))
def test_inverse_dynamics_equal_newton_euler(bipeds, name):
    b = bipeds[name]
    v = states(b, seed=1)
    tau = compile_(b.inverse_dynamics, sorted(v, key=str))(v)
    expected, _, _ = newton_euler(b, v, arrays(v, b.accelerations))
    assert close(tau, expected) < TOL


@pytest.mark.parametrize("name", sorted(NEWTON_EULER))
def test_zmp_equals_ground_reaction_of_forward_dynamics(bipeds, name):
    """The derived ZMP and reaction of the torques equal those of the Newton-Euler ground
    reaction under the derived forward dynamics, which Newton-Euler inverts back to tau."""
    b = bipeds[name]
    v = states(b, seed=2)
    symbols = sorted(v, key=str)
    ddq = compile_(b.forward_dynamics, symbols)(v)
    tau, force, ankle = newton_euler(b, v, ddq)
    assert close(tau, arrays(v, b.torques)) < TOL
    assert close(compile_([b.zmp], symbols)(v)[0], ankle / force[1]) < TOL
    assert close(compile_(b.ground_reaction, symbols)(v), force) < TOL


@pytest.mark.parametrize("name", sorted(NEWTON_EULER))
def test_zmp_constraint_holds_exactly_at_the_zmp(bipeds, name):
    """a . tau = c at delta = ZMP(tau) and not 1 cm away; a . tau - c is delta f_y minus the
    ankle moment of the ground reaction, so at delta = 0 the row sums the torques into it."""
    b = bipeds[name]
    v = states(b, seed=3)
    symbols = sorted(v, key=str)
    a, c = b.zmp_constraint
    residual = compile_([(a.T * sp.Matrix(b.torques))[0] - c], symbols + [b.delta])
    zmp = compile_([b.zmp], symbols)(v)[0]
    _, force, ankle = newton_euler(b, v, compile_(b.forward_dynamics, symbols)(v))
    assert np.max(np.abs(residual({**v, b.delta: zmp})[0])) < TOL
    assert close(residual({**v, b.delta: zmp + 0.01})[0], 0.01 * force[1]) < TOL
    assert close(residual({**v, b.delta: np.zeros(N)})[0], -ankle) < TOL


def massless_substitution(biped):
    masses = {s: 0 for s in biped.geometry.leg_masses}
    trunk = next(body.mass for body in biped.bodies if body.name == "trunk")
    return {**masses, trunk: MASSLESS_MASS}


# by name: each of the paper's bipeds against the paper's own leg it is built on (Section 4)
@pytest.mark.parametrize("name, paper", [("articulated_biped", "articulated"), ("prismatic_biped", "prismatic")])
def test_zero_leg_mass_recovers_massless_dynamics(bipeds, name, paper):
    b, leg = bipeds[name], derive.model(paper)
    zero = massless_substitution(b)
    assert b.stance_coordinates == leg.coordinates
    for i in range(b.n):
        expected = leg.inverse_dynamics[i] if i < b.k else 0
        assert b.ring.is_zero(b.inverse_dynamics[i].xreplace(zero) - expected)
    assert leg.ring.is_zero(b.zmp_motion.xreplace(zero) - leg.zmp_motion)
    assert b.vertical_scale.xreplace(zero) == leg.vertical_scale
    assert b.massless.vertical_scale == leg.vertical_scale


@pytest.mark.parametrize("name", sorted(NEWTON_EULER))
def test_constraint_tends_to_the_massless_row(bipeds, name):
    """As the leg masses vanish, c vanishes linearly and the stance part of a turns parallel
    to the massless row of eqs 23-24 (33)."""
    b = bipeds[name]
    leg = b.massless
    v = states(b, seed=4)
    v[b.delta] = np.random.default_rng(4).uniform(-0.05, 0.1, N)
    a, c = b.zmp_constraint
    symbols = sorted(v, key=str)
    evaluate = compile_(list(a) + [c], symbols)
    row = compile_(leg.zmp_constraint, sorted(set(leg.coordinates) | set(leg.parameters) | {b.delta}, key=str))
    values = []
    for eps in (1e-4, 1e-6, 1e-8):
        w = {**v, **{s: v[s] * eps for s in b.geometry.leg_masses}}
        values.append(evaluate(w))
    ratio = values[1][-1] / values[0][-1]
    assert np.max(np.abs(ratio - 1e-2)) < 3e-5  # c = O(mass): shrinks with it (achieved 1.3e-6)
    w = {**v, MASSLESS_MASS: v[next(body.mass for body in b.bodies if body.name == "trunk")]}
    massless = row(w)
    # a's stance part x the massless row (2-D cross product), at masses 1e-6 and 1e-8 of the paper's
    parallel = [value[0] * massless[1] - value[1] * massless[0] for value in (values[1][:b.k], values[2][:b.k])]
    relative = np.abs(parallel[1]) / (np.abs(values[2][0] * massless[1]) + 1e-300)
    assert np.max(relative) < 1e-5  # achieved 3.5e-7 (articulated_biped; 1.2e-9 prismatic_biped): 30x
    # ... and it vanishes linearly with the mass (the -> parallel of eq 33, not a fixed small angle)
    assert np.max(np.abs(parallel[1] / parallel[0] - 1e-2)) < 1e-4  # achieved 9.8e-7: 100x


# -- the mass-aware law ------------------------------------------------------------------
def law_values(biped, seed, masses=True):
    rng = np.random.default_rng(seed)
    v = states(biped, seed, masses)
    law = biped.control
    x_ref, v_ref, y_ref = law.references
    y = compile_([biped.trunk[1]], sorted(v, key=str))(v)[0]
    v.update({x_ref: rng.uniform(-0.05, 0.05, N), v_ref: rng.uniform(0.0, 0.3, N),
              y_ref: y + rng.uniform(-0.02, 0.02, N)})
    k_px, k_vx, k_py, k_vy = law.gains
    v.update({k_px: rng.uniform(0.5, 2.0, N), k_vx: rng.uniform(0.1, 1.0, N),
              k_py: rng.uniform(1.0, 5.0, N), k_vy: rng.uniform(0.1, 1.0, N)})
    heel, toe, margin = law.sole
    v.update({heel: np.full(N, -0.05), toe: np.full(N, 0.1), margin: np.full(N, 0.005 if masses else 0.0)})
    v.update({s: rng.uniform(-0.6, 0.6, N) for s in law.swing_references[:b_swing(biped)]})
    v.update({s: rng.uniform(-1.0, 1.0, N) for s in law.swing_references[b_swing(biped):]})
    v.update({s: rng.uniform(1.0, 20.0, N) for s in law.swing_gains})
    return v


def b_swing(biped):
    return biped.n - biped.k


@pytest.mark.parametrize("name", sorted(NEWTON_EULER))
def test_law_puts_the_zmp_at_the_commanded_delta(bipeds, name):
    """Under the law's torques the model's ZMP is the commanded delta, the swing coordinates and
    ydd follow their targets, and xdd is the desired one wherever delta is not saturated."""
    b = bipeds[name]
    law = b.control
    v = law_values(b, seed=5)
    symbols = sorted(v, key=str)
    out = compile_(list(law.tau) + [law.delta, law.delta_free], symbols)(v)
    tau, delta, delta_free = out[:b.n], out[b.n], out[b.n + 1]
    v_tau = {**v, **dict(zip(b.torques, tau))}
    zmp = compile_([b.zmp], symbols)(v_tau)[0]
    assert np.max(np.abs(zmp - delta)) < TOL
    ddq = compile_(b.forward_dynamics, symbols)(v_tau)
    _, force, ankle = newton_euler(b, v, ddq)
    assert np.max(np.abs(ankle / force[1] - delta)) < TOL

    heel, toe, margin = (v[s] for s in law.sole)
    free = (delta_free > heel + margin) & (delta_free < toe - margin)
    assert 10 < free.sum() < N - 10  # both branches are exercised
    assert np.max(np.abs(delta - np.clip(delta_free, heel + margin, toe - margin))) < TOL

    # the outputs' accelerations, from the plant's ddq
    x, y, xd, yd = compile_([*b.trunk, *b.trunk_velocity], symbols)(v)
    acc_expr = b.trunk_jacobian * sp.Matrix(b.accelerations[:b.k]) + b.trunk_velocity.jacobian(
        b.stance_coordinates) * sp.Matrix(b.velocities[:b.k])
    xdd, ydd = compile_(acc_expr, symbols)({**v, **dict(zip(b.accelerations, ddq))})
    x_ref, v_ref, y_ref = (v[s] for s in law.references)
    k_px, k_vx, k_py, k_vy = (v[s] for s in law.gains)
    c = compile_([law.vertical_scale], symbols)(v)[0]
    assert close(c * ydd, -k_py * (y - y_ref) - k_vy * yd) < TOL
    beta = y / (ydd + v[b.g])
    assert close((beta * xdd)[free], (-k_px * (x - x_ref) - k_vx * (xd - v_ref))[free]) < TOL
    ns = b_swing(b)
    q_ref, dq_ref, ddq_ref = (arrays(v, law.swing_references[i * ns:(i + 1) * ns]) for i in range(3))
    k_ps, k_vs = (v[s] for s in law.swing_gains)
    target = ddq_ref + k_ps * (q_ref - arrays(v, b.swing_coordinates)) + k_vs * (dq_ref - arrays(v, b.velocities[b.k:]))
    assert close(ddq[b.k:], target) < TOL


# by name, as above: the paper's law of each paper leg
@pytest.mark.parametrize("name, paper", [("articulated_biped", "articulated"), ("prismatic_biped", "prismatic")])
def test_zero_leg_mass_law_is_the_paper_law(bipeds, name, paper):
    """With massless legs (m = m_trunk, margin 0) the stance torques and delta are those of the
    massless law (eqs 29-30 and their saturation), and the swing torques vanish."""
    b, leg = bipeds[name], derive.model(paper)
    law = b.control
    v = law_values(b, seed=6, masses=False)
    v[MASSLESS_MASS] = v[next(body.mass for body in b.bodies if body.name == "trunk")]
    out = compile_(list(law.tau) + [law.delta], sorted(v, key=str))(v)
    paper_law = leg.control
    expected = compile_(list(paper_law.tau) + [paper_law.delta_saturated], sorted(v, key=str))(v)
    assert close(out[:b.k], expected[:b.k]) < 1e-12
    assert close(out[b.n], expected[b.k]) < 1e-12
    assert np.max(np.abs(out[b.k:b.n])) < 1e-12


# -- what is generated ---------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(NEWTON_EULER))
def test_functions_are_closed_over_their_inputs(bipeds, name):
    b = bipeds[name]
    specs = b.functions()
    names = [s.name for s in specs]
    for suffix in ("trunk", "swing_foot", "swing_foot_jacobian", "inverse_dynamics", "forward_dynamics",
                   "zmp", "zmp_constraint", "control"):
        assert f"{name}_{suffix}" in names
    for spec in specs:
        assert spec.inputs[-1].name == "p" and spec.inputs[-1].symbols == b.parameters
        inputs = set().union(*(set(port.symbols) for port in spec.inputs))
        for port in spec.outputs:
            for expr in port.symbols:
                assert sp.sympify(expr).free_symbols <= inputs, f"{spec.name}.{port.name}"


def test_swing_foot_of_the_declaration(bipeds):
    """The swing foot is hip - l (sin theta3 + sin theta4, cos theta3 + cos theta4)."""
    b = bipeds["articulated_biped"]
    t1, t2, t3, t4 = b.coordinates
    l = articulated_biped.l
    expected = sp.Matrix([l * (sp.sin(t1) + sp.sin(t2) - sp.sin(t3) - sp.sin(t4)),
                          l * (sp.cos(t1) + sp.cos(t2) - sp.cos(t3) - sp.cos(t4))])
    assert (b.swing_foot - expected).expand() == sp.zeros(2, 1)


def test_bad_declaration_is_named():
    geo = articulated_biped.GEOMETRY
    theta3 = articulated_biped.theta3
    with pytest.raises(GeometryError, match="stance coordinates only"):
        BipedGeometry(**{**vars(geo), "trunk": (geo.trunk[0] + theta3, geo.trunk[1])})
    with pytest.raises(GeometryError, match="undeclared symbol"):
        BipedGeometry(**{**vars(geo), "swing_foot": (sp.Symbol("z"), geo.swing_foot[1])})
    with pytest.raises(GeometryError, match="duplicate"):
        BipedGeometry(**{**vars(geo), "swing": geo.swing + (Coordinate(theta3, "rad"),)})


@pytest.mark.parametrize("name", kinds.declared("biped"))
def test_the_derived_gait_is_the_manifests(name):
    """Biped.gait (the massless leg's gait, the swing servo's gains, the swing chain's guess) is what
    the runtime walks with by default."""
    from zmpkit import runtime
    assert derive.model(name).gait() == runtime.manifest()["models"][name]["gait"]
