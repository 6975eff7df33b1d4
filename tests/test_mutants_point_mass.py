"""The compiled point-mass rollout (Sections 2-3) sample by sample against an independent route:
the point mass's equations of motion typed here (m xdd = f_x, m ydd = f_y - m g, with the ZMP of
eq 7 giving f_x = f_y (x - delta) / y), integrated by scipy, under the generated laws (eqs 9, 14,
18). A wrong integrator weight, g, mass, initial-state option or record column moves the samples;
the equilibrium alone (test_walk) does not see them."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from zmpkit import runtime
from zmpkit.runtime import walk

# Away from equilibrium, every initial-state option distinct, non-default parameters.
CASES = [
    dict(law="velocity", v_ref=0.4, h_ref=0.75, x0=0.03, y0=0.82, vx0=0.1, vy0=-0.05, duration=2.0,
         params={"m": 2.5, "g": 9.7}),
    dict(law="regulation", x_ref=0.5, h_ref=0.9, x0=-0.02, y0=0.85, vx0=0.2, vy0=0.04, duration=2.0, dt=2e-3),
]


def independent(opts):
    """(t, x, y, vx, vy, delta, f_y) by scipy on the point mass's own equations of motion."""
    pm = runtime.load("point_mass", **opts["params"]) if opts["params"] else runtime.load("point_mass")
    m, g = pm.parameters["m"], pm.parameters["g"]

    def laws(s):
        delta = (pm.velocity_law(s, opts["v_ref"]) if opts["law"] == "velocity"
                 else pm.regulation_law(s, opts["x_ref"]))
        return float(delta), float(pm.vertical_law(s, opts["h_ref"]))

    def rhs(_, s):
        x, y, vx, vy = s
        delta, fy = laws(s)
        return [vx, vy, fy * (x - delta) / (m * y), fy / m - g]

    n = int(round(opts["duration"] / opts["dt"])) + 1
    t = np.arange(n) * opts["dt"]
    sol = solve_ivp(rhs, (0, t[-1]), [opts["x0"], opts["y0"], opts["vx0"], opts["vy0"]], method="DOP853",
                    t_eval=t, rtol=1e-12, atol=1e-12)
    assert sol.success
    delta, fy = np.array([laws(s) for s in sol.y.T]).T
    return np.column_stack([t, *sol.y, delta, fy])


@pytest.mark.parametrize("options", CASES, ids=["velocity", "regulation"])
def test_compiled_point_mass_rollout_is_the_point_mass_integrated_independently(options):
    opts = walk.walk_options("point_mass", **options)
    r = walk.simulate("point_mass", **options)
    assert r.event is None
    ours = np.column_stack([r.t, r.x, r.y, r.vx, r.vy, r.delta, r.f_y])
    theirs = independent(opts)
    assert ours.shape == theirs.shape
    # RK4 reaches 2e-11 (dt = 1 ms) and 2.5e-10 (dt = 2 ms) here, its dt^4 error: 1e-8 is a margin of
    # 40; an O(dt) integrator error or a wrong parameter is 1e-5 or more.
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-8)


@pytest.mark.parametrize("vy0", [9.8, 9.9, 10.0, 10.5])
def test_point_mass_foot_lifts_exactly_when_the_vertical_reaction_would_pull(vy0):
    """Eq 9 at the start, f_y = h_ref - y0 - vy0 + m g (1 N per m/s of vy0 here): the rollout stops with
    foot_lift at the first sample whose f_y <= 0, and only then (the closed loop raises f_y after)."""
    r = walk.simulate("point_mass", y0=0.8, h_ref=0.8, vy0=vy0, duration=1.0)
    pm = runtime.load("point_mass")
    fy0 = 0.8 - 0.8 - vy0 + pm.parameters["m"] * pm.parameters["g"]
    assert r.f_y[0] == pytest.approx(fy0, abs=1e-12)
    if fy0 <= 0:
        assert r.event is not None and r.event[0] == "foot_lift" and len(r.t) == 1
    else:
        assert r.event is None and np.all(r.f_y > 0)


def test_figure_3_ramp_defaults_to_the_declared_point_mass():
    """walk.ramp_point_mass() called bare (as for Figure 3) is Section 2's closed form x(t) for the
    point mass as declared: its gait's height h_ref and its parameter g, alpha = sqrt(y / g) (a default
    height of 1.8 m moves x by 0.32 m in the 1 s, g = 9.8 by 0.9 mm)."""
    import inspect

    import sympy as sp

    from zmpkit.derive import paper
    from zmpkit.derive import pointmass as P

    entry = runtime.manifest()["models"]["point_mass"]
    y, g = entry["gait"]["h_ref"], {p["name"]: p["value"] for p in entry["parameters"]}["g"]
    d = {k: v.default for k, v in inspect.signature(walk.ramp_point_mass).parameters.items()}
    t, x, ramp = walk.ramp_point_mass()
    vals = {P.x0: d["x0"], P.v0: d["v0"], P.delta_lo: d["delta_lo"], P.delta_hi: d["delta_hi"], P.T: d["T"],
            P.alpha: np.sqrt(y / g)}
    closed = sp.lambdify(P.t, paper.SECTION_2_TRAJECTORY.rhs.xreplace(vals), "numpy")(t)
    assert t[-1] == pytest.approx(d["T"]) and ramp[0] == d["delta_lo"] and ramp[-1] == pytest.approx(d["delta_hi"])
    np.testing.assert_allclose(x, closed, rtol=0, atol=1e-10)  # achieved 1.6e-12 m: a margin of 60
