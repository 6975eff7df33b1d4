"""The compiled point-mass rollout (Sections 2-3) sample by sample against an RK4 written here from
the paper's equations (eqs 1-6, 9, 14, 18 typed by hand: an independent route), its event, and its
summary figures; Section 2's ramp (runtime/ramp.py, the compiled functions) against eq 8 typed here."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from zmpkit.runtime import ramp as ramp_module, walk
from zmpkit import runtime

from support.reference import compensated_add


def laws(state, o, m, g):
    """(delta, f_y): eq 14 or eq 18, and eq 9."""
    x, y, xd, yd = state
    delta = x + xd - o["v_ref"] if o["law"] == "velocity" else 2 * x - o["x_ref"] + xd
    return delta, o["h_ref"] - y - yd + m * g


def deriv(state, o, m, g):
    """Eqs 1-2 with the reaction along the line from (delta, 0) to the mass (eqs 3-6)."""
    x, y, xd, yd = state
    delta, f_y = laws(state, o, m, g)
    return np.array([xd, yd, (x - delta) / y * f_y / m, f_y / m - g])


def independent_rollout(o, m, g):
    """Rows (t, x, y, vx, vy, delta, f_y) and the event: foot_lift when f_y <= 0, else none."""
    dt, n = o["dt"], int(round(o["duration"] / o["dt"])) + 1
    s = np.array([o["x0"], o["y0"], o["vx0"], o["vy0"]], dtype=float)
    carry = np.zeros(4)
    rows = []
    for k in range(n):
        delta, f_y = laws(s, o, m, g)
        rows.append([k * dt, *s, delta, f_y])
        if f_y <= 0:
            return np.array(rows), "foot_lift"
        k1 = deriv(s, o, m, g)
        k2 = deriv(s + dt / 2 * k1, o, m, g)
        k3 = deriv(s + dt / 2 * k2, o, m, g)
        k4 = deriv(s + dt * k3, o, m, g)
        s, carry = compensated_add(s, dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), carry)  # as the C adds it
    return np.array(rows), "none"


TOL = 5e-15


def record(r):
    return np.column_stack([r.t, r.x, r.y, r.vx, r.vy, r.delta, r.f_y])


CASES = [
    dict(law="velocity", duration=0.5),
    dict(law="velocity", duration=0.5, v_ref=-0.2, h_ref=0.7, x0=0.1, y0=0.75, vx0=0.4, vy0=-0.3, dt=2e-3,
         params={"m": 1.3, "g": 9.0}),
    dict(law="regulation", duration=0.5, x_ref=0.3, h_ref=0.9, x0=-0.05, y0=0.85, vx0=0.1, vy0=0.2,
         params={"g": 3.7}),
]


@pytest.mark.parametrize("options", CASES, ids=["default", "velocity-nondefault", "regulation-nondefault"])
def test_compiled_point_mass_equals_an_independent_rk4(options):
    r = walk.simulate("point_mass", **options)
    o = r.options
    m, g = o["params"].get("m", 1.0), o["params"].get("g", 9.81)
    rows, event = independent_rollout(o, m, g)
    assert event == "none" and r.event is None
    assert record(r).shape == rows.shape
    # achieved: max |difference| / max(1, |value|) 2.5e-16 over the three cases (rounding only: 1.8e-15
    # of f_y ~ 12); tolerance ~20x that. A g off by 1e-6 or a wrong RK4 weight moves the samples by
    # > 1e-8 within 0.5 s.
    np.testing.assert_allclose(record(r), rows, rtol=TOL, atol=TOL)


@pytest.mark.parametrize("side", [-1, 1])
def test_foot_lift_fires_when_f_y_is_not_positive(side):
    """Eq 9 at the start: f_y = h_ref - y0 - vy0 + m g; just below 0 the rollout ends at its first
    sample (foot_lift), just above it runs past it. When it fires (and its samples) match the
    independent RK4's."""
    h_ref, y0, m, g = 0.8, 0.8, 1.0, 9.81
    vy0 = h_ref - y0 + m * g - side * 1e-6  # side +1: f_y = +1e-6 at t = 0
    r = walk.simulate("point_mass", vy0=vy0, duration=2.0)
    rows, event = independent_rollout(r.options, m, g)
    if side == -1:
        assert r.event == ("foot_lift", 0.0) and len(r.t) == 1 and r.f_y[0] <= 0
    else:
        assert len(r.t) > 1 and r.f_y[0] == pytest.approx(1e-6, abs=1e-12)
    assert (r.event[0] if r.event else "none") == event and len(r.t) == len(rows)
    np.testing.assert_allclose(record(r), rows, rtol=TOL, atol=TOL)
    if event == "foot_lift":
        assert r.f_y[-1] <= 0 < r.f_y[:-1].min(initial=np.inf)


def test_point_mass_summary_is_its_last_sample():
    r = walk.simulate("point_mass", **CASES[2])
    s = r.summary
    assert (s["final_x"], s["final_vx"], s["final_y"]) == (r.x[-1], r.vx[-1], r.y[-1])
    assert s["law"] == "regulation" and s["event"] is None and s["wall_time"] > 0


# Away from equilibrium, every initial-state option distinct, non-default parameters.
AWAY_CASES = [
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


@pytest.mark.parametrize("options", AWAY_CASES, ids=["velocity", "regulation"])
def test_compiled_point_mass_rollout_is_the_point_mass_integrated_independently(options):
    """The compiled point-mass rollout matches a tight scipy integration of the point mass's equations of motion under
    both laws to 1e-8, catching an O(dt) integrator or a wrong parameter."""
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


def independent_ramp(x0, v0, delta_lo, delta_hi, T, y, g, dt):
    """Section 2's ramp by RK4 of eq 8 typed here, xdd = g (x - delta(t)) / y: (t, x, delta). (The
    runtime's own until it ran on the compiled functions.)"""
    n = int(round(T / dt)) + 1
    t = np.arange(n) * dt
    ramp = lambda s: delta_lo + (delta_hi - delta_lo) / T * s  # noqa: E731
    f = lambda s, z: np.array([z[1], g * (z[0] - ramp(s)) / y])  # noqa: E731
    z = np.array([x0, v0], dtype=float)
    xs = np.empty(n)
    for k in range(n):
        xs[k] = z[0]
        k1 = f(t[k], z)
        k2 = f(t[k] + dt / 2, z + dt / 2 * k1)
        k3 = f(t[k] + dt / 2, z + dt / 2 * k2)
        k4 = f(t[k] + dt, z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return t, xs, ramp(t)


RAMPS = [dict(), dict(x0=0.02, v0=-0.1, y=0.5), dict(g=9.8, y=1.8),
         dict(delta_lo=0.1, delta_hi=-0.2, T=2.0, dt=5e-4), dict(y=0.3, T=3.0)]


@pytest.mark.parametrize("options", RAMPS, ids=["defaults", "start", "g", "falling", "low"])
def test_the_ramp_on_the_compiled_point_mass_is_eq_8_by_rk4(options):
    """ramp_point_mass (the compiled dynamics under the compiled vertical law holding y) equals eq 8
    integrated here by the same RK4, to 1e-12 relative (achieved: bit for bit, 0.0, in all five
    cases, x growing to 6e5 m in the low one); t and the ramp exactly."""
    entry = runtime.manifest()["models"]["point_mass"]
    given = dict(x0=0.0, v0=0.0, delta_lo=-0.05, delta_hi=0.05, T=1.0, y=entry["gait"]["h_ref"],
                 g=runtime.load("point_mass").parameters["g"], dt=1e-3)
    t, x, delta = walk.ramp_point_mass(**options)
    t_ref, x_ref, delta_ref = independent_ramp(**{**given, **options})
    assert t.tolist() == t_ref.tolist() and delta.tolist() == delta_ref.tolist()
    np.testing.assert_allclose(x, x_ref, rtol=1e-12, atol=1e-12)


def test_the_ramp_runs_on_the_compiled_point_mass(monkeypatch):
    """No eq 8 typed in the runtime: every RK4 stage calls the compiled dynamics and vertical law
    of the point mass loaded with the g given (4 calls of each per step)."""
    calls, real = [], runtime.load

    class Counted:
        def __init__(self, model):
            self.model = model

        def dynamics(self, *args):
            calls.append("dynamics")
            return self.model.dynamics(*args)

        def vertical_law(self, *args):
            calls.append("vertical_law")
            return self.model.vertical_law(*args)

    loaded = []
    monkeypatch.setattr(ramp_module, "load", lambda *a, **k: loaded.append((a, k)) or Counted(real(*a, **k)))
    t, _, _ = walk.ramp_point_mass(g=9.5, T=0.01, dt=1e-3)
    assert loaded == [(("point_mass",), {"g": 9.5})]
    assert calls.count("dynamics") == calls.count("vertical_law") == 4 * len(t)
