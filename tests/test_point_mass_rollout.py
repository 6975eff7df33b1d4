"""The compiled point-mass rollout (Sections 2-3) sample by sample against an RK4 written here from
the paper's equations (eqs 1-6, 9, 14, 18 typed by hand: an independent route), its event, and its
summary figures; Section 2's ramp (runtime/ramp.py, the compiled functions) against eq 8 typed here."""
import numpy as np
import pytest

from reference import compensated_add
from zmpkit import runtime
from zmpkit.runtime import ramp as ramp_module, walk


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
