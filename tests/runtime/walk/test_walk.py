"""Closed-loop walking of both robots: the default walks, the physics of the samples, the printed
law, every event, the compiled rollout against the Python reference, the CLI."""
import csv
import re
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from support import kinds, reference
from zmpkit import runtime
from zmpkit.runtime import walk

MANIFEST = runtime.manifest()
ROBOTS = kinds.compiled("leg")


@pytest.fixture(scope="module", params=ROBOTS)
def default_walk(request):
    return walk.simulate(request.param)


# The height loop is exact but for the control held over each step: its RMS error is first order in
# dt, halving with dt (achieved ratio 2.00 for every leg: articulated 2.38e-6 -> 1.19e-6 m,
# prismatic 1.44e-7 -> 7.23e-8 m), whatever the model; a fixed table of figures was one per name.
FIRST_ORDER = (1.9, 2.1)


def test_default_walk(default_walk):
    r, s = default_walk, default_walk.summary
    assert r.event is None and r.steps >= 20
    heel, toe = r.options["heel"], r.options["toe"]
    assert np.all((r.delta >= heel) & (r.delta <= toe))
    # achieved |mean speed - v_ref| / v_ref: articulated 1.2e-4, prismatic 3.0e-4 (25x, 10x margin)
    assert abs(s["mean_speed"] - r.options["v_ref"]) <= 3e-3 * r.options["v_ref"]
    finer = walk.simulate(r.name, dt=r.options["dt"] / 2).summary["rms_height_error"]
    assert FIRST_ORDER[0] < s["rms_height_error"] / finer < FIRST_ORDER[1], (s["rms_height_error"], finer)
    # dynamic walking: the step is longer than the sole, and the ZMP does saturate
    assert r.options["step_length"] > toe - heel
    assert r.delta_saturated.any()


def test_applied_torques_put_the_zmp_at_the_saturated_delta(default_walk):
    """The compiled ZMP of the recorded torques (eq 22), not the reported delta, is on the sole:
    at delta everywhere, at heel or toe wherever saturated (achieved max |zmp - delta| 2.8e-17 m)."""
    r = default_walk
    zmp = runtime.load(r.name).zmp(r.q, r.dq, r.tau)
    np.testing.assert_allclose(zmp, r.delta, rtol=0, atol=1e-15)
    heel, toe = r.options["heel"], r.options["toe"]
    edge = np.minimum(np.abs(zmp - heel), np.abs(zmp - toe))
    assert r.delta_saturated.mean() > 0.3 and np.max(edge[r.delta_saturated]) < 1e-15


def test_acceleration_points_along_the_zmp_line(default_walk):
    """Eqs 27-28: (xdd, ydd + g) is parallel to (x - delta, y + h) relative to the stance ankle, h the
    ankle's height above the sole (the line runs from the ZMP on the ground)."""
    r = default_walk
    leg = runtime.load(r.name)
    g = leg.parameters["g"]
    # h as the model has it: eqs 27-28 at a posture with the trunk off the ankle, (y + h) / x = (ydd + g) / xdd at delta = 0
    far = r.q[np.argmax(np.abs(r.x - r.foot))]
    x0, y0 = leg.trunk(far)
    xdd0, ydd0 = leg.reduced_dynamics(far, 0.0, -1.0)
    h = x0 * (ydd0 + g) / xdd0 - y0
    ddq = leg.forward_dynamics(r.q, r.dq, r.tau)
    J = leg.trunk_jacobian(r.q).reshape(-1, 2, 2)
    # trunk acceleration J ddq + dJ/dt dq by central differences of the velocity is noisy; use the
    # exact kinematics instead: p'' = J ddq + (d/dt J) dq, (d/dt J) dq from a small step along dq
    eps = 1e-6
    Jp = leg.trunk_jacobian(r.q + eps * r.dq).reshape(-1, 2, 2)
    acc = np.einsum("nij,nj->ni", J, ddq) + np.einsum("nij,nj->ni", (Jp - J) / eps, r.dq)
    rel = np.column_stack([r.x - r.foot - r.delta, r.y + h])
    cross = acc[:, 0] * rel[:, 1] - (acc[:, 1] + g) * rel[:, 0]
    scale = np.hypot(acc[:, 0], acc[:, 1] + g) * np.hypot(rel[:, 0], rel[:, 1])
    away = ~(r.stepped | np.roll(r.stepped, -1))
    assert np.max(np.abs(cross[away]) / scale[away]) < 1e-7  # achieved 7.3e-9 (finite-difference dJ/dt)


def test_printed_law_is_the_derived_law_with_k_px_negated_and_no_v_ref():
    from zmpkit import derive
    from zmpkit.derive import paper
    leg = derive.model("articulated")
    law = leg.control.delta
    x, xd = leg.trunk[0], leg.trunk_velocity[0]
    printed = paper.PRINTED[29].rhs.xreplace({sp.Symbol("x", real=True): x, sp.Symbol("xd", real=True): xd})
    mapped = law.xreplace({paper.K_PX: -paper.K_PX}).xreplace({paper.V_REF: 0})
    assert leg.ring.is_zero(mapped - printed)


@pytest.mark.parametrize("name", ROBOTS)
def test_printed_law_fails_where_the_derived_law_walks(name):
    derived = walk.simulate(name)
    printed = walk.simulate(name, law="printed")
    assert derived.event is None and derived.steps == 20
    assert printed.event is not None and printed.steps < 2


@pytest.mark.parametrize("name,options,event", [
    ("articulated", dict(y0=0.27), "foot_lift"),
    ("articulated", dict(y_ref=0.274), "singular"),
    ("articulated", dict(step_length=0.3), "singular"),
    ("prismatic", dict(y_ref=0.39, step_length=0.3), "out_of_range"),
    # an underdamped vertical loop overshoots the reference by more than the 5 mm to y_min
    ("articulated", dict(y_ref=0.22, y0=0.23, k_py=85.0, k_vy=0.3, y_min=0.215), "fell"),
    ("articulated", dict(params={"m": 1e-320}), "not_finite"),
    ("articulated", dict(k_px=1e-9, k_vx=1e-9, steps=1), "timeout"),
    # landing with the trunk directly above the old ankle puts it a whole step (0.14 m) behind the new
    # one, at y = 0.24: sqrt(0.14**2 + 0.24**2) = 0.278 m > 2 l = 0.276 m, out of reach
    ("articulated", dict(step_length=0.14, step_trigger=0.0), "unreachable"),
])
def test_each_event_fires(name, options, event):
    r = walk.simulate(name, **options)
    assert r.event is not None and r.event[0] == event
    assert np.isfinite(r.t).all()


REFERENCE_CASES = [
    ("articulated", dict(steps=3)),
    ("prismatic", dict(steps=3)),
    ("articulated", dict(steps=4, v_ref=0.2, y_ref=0.23, step_length=0.08, k_px=0.3, x0=0.01, vx0=0.05, vy0=-0.01)),
    ("prismatic", dict(steps=3, heel=-0.02, toe=0.04, k_py=500.0, k_vy=40.0, step_trigger=0.05, dt=2e-3)),
    ("articulated", dict(law="printed")),
    ("prismatic", dict(steps=2, params={"m": 2.0}, singular_min=0.2, y_min=0.25, q_guess=[0.1, 0.3], vx0=0.02)),
    ("articulated", dict(y0=0.27)),
    ("articulated", dict(y_ref=0.274)),
    ("articulated", dict(step_length=0.14, step_trigger=0.0)),
    ("prismatic", dict(y_ref=0.39, step_length=0.3)),
    ("articulated", dict(y_ref=0.22, y0=0.23, k_py=85.0, k_vy=0.3, y_min=0.215)),
]


@pytest.mark.parametrize("name,options", REFERENCE_CASES, ids=lambda v: v if isinstance(v, str) else
                         ",".join(f"{k}={x}" for k, x in v.items()))
def test_compiled_rollout_equals_python_reference(name, options):
    """Every sample and the event, for default and non-default options and runs ending in events."""
    opts = reference.options(MANIFEST, name, **options)
    compiled = walk.simulate(name, **options)
    assert {k: v for k, v in compiled.options.items() if k != "params"} == {k: v for k, v in opts.items() if k != "params"}
    limits = [tuple(c["limits"]) if c["limits"] else (-np.inf, np.inf) for c in MANIFEST["models"][name]["coordinates"]]
    rows, event = reference.rollout(runtime.load(name, **opts["params"]), opts, limits, reference.horizon(opts))
    assert event == (compiled.event[0] if compiled.event else "none")
    assert len(rows) == len(compiled.t)
    ours = np.column_stack([compiled.t, compiled.x, compiled.y, compiled.vx, compiled.vy, compiled.foot,
                            compiled.delta, compiled.u, compiled.delta_saturated, compiled.stepped,
                            compiled.tau, compiled.q, compiled.dq])
    # achieved max |difference| / (1 + |value|) over the cases: 3.4e-15 (~30x margin; both solve 2 x 2
    # systems by Cramer's rule in the same order and add the RK4 increments compensated)
    np.testing.assert_allclose(ours, rows, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("options,match", [
    (dict(v_ref=-1.0), "'v_ref'"),
    (dict(steps=0), "'steps'"),
    (dict(dt=1.0), "'dt'"),
    (dict(heel=0.1, toe=0.05), "'heel'"),
    (dict(speed=1.0), "unknown option"),
    (dict(q_guess=(0.5,)), "'q_guess' must be 2"),
    (dict(params={"m": -1.0}), "'m' .* must be positive"),
    (dict(law="mine"), "'law'"),
    (dict(x0=0.5), "'x0', 'y0'"),
    (dict(k_px=float("nan")), "'k_px'"),
    (dict(step_trigger=0.5), "'step_trigger'"),
    (dict(dt=1e-9), "'dt' = 1e-09 is out of range"),
])
def test_bad_options_fail_before_the_rollout(options, match):
    with pytest.raises(ValueError, match=match):
        walk.simulate("articulated", **options)


def test_point_mass_refuses_a_run_too_long_for_memory():
    with pytest.raises(ValueError, match="option 'duration'.*larger 'dt'"):
        walk.simulate("point_mass", duration=1e4, dt=1e-6)


def test_point_mass_laws_converge():
    r = walk.simulate("point_mass", law="velocity", v_ref=0.3)
    # eq 17, eq 10; achieved |vx - v_ref| 2.1e-15, |y - h_ref| 0 after 20 s (~50x margin)
    assert r.event is None and abs(r.vx[-1] - 0.3) < 1e-13 and abs(r.y[-1] - 0.8) < 1e-13
    r = walk.simulate("point_mass", law="regulation", x_ref=1.0)
    # achieved |x - x_ref| 3.2e-10, |vx| 3.5e-10 after 20 s (~30x margin)
    assert r.event is None and abs(r.x[-1] - 1.0) < 1e-8 and abs(r.vx[-1]) < 1e-8


def test_cli_simulate_writes_table_csv_and_plot(tmp_path):
    csv_path, png = tmp_path / "walk.csv", tmp_path / "walk.png"
    proc = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "simulate", "prismatic", "--steps", "4",
                           "--csv", str(csv_path), "--plot", str(png)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert re.search(r"\noutcome +walked the 4 steps asked\n", proc.stdout)
    with open(csv_path) as fh:
        header = next(csv.reader(fh))
    assert header == ["t", "x", "y", "vx", "vy", "foot", "delta", "u", "delta_saturated", "stepped", "tau", "f",
                      "theta", "l", "dtheta", "dl"]
    assert png.stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "simulate", "--v-ref", "-1"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "'v_ref'" in bad.stderr


@pytest.mark.parametrize("x0,v0,lo,hi,T,y,g", [
    (0.01, 0.02, -0.05, 0.05, 1.0, 0.8, 9.81),  # Figure 3's
    (-0.01, 0.05, -0.02, 0.04, 0.6, 0.5, 9.0),  # every argument another value
])
def test_section_2_closed_form_matches_the_simulated_point_mass(tmp_path, x0, v0, lo, hi, T, y, g):
    """Figure 3: the closed-form x(t) of Section 2 against RK4 on eq 8 with the ZMP ramp."""
    from zmpkit.derive import paper
    from zmpkit.derive import pointmass as P
    from zmpkit.runtime import plots
    t, x, ramp = walk.ramp_point_mass(x0=x0, v0=v0, delta_lo=lo, delta_hi=hi, T=T, y=y, g=g)
    vals = {P.x0: x0, P.v0: v0, P.delta_lo: lo, P.delta_hi: hi, P.T: T, P.alpha: np.sqrt(y / g)}
    closed = sp.lambdify(P.t, paper.SECTION_2_TRAJECTORY.rhs.xreplace(vals), "numpy")(t)
    assert t[-1] == pytest.approx(T) and ramp[[0, -1]] == pytest.approx([lo, hi])
    np.testing.assert_allclose(x, closed, rtol=0, atol=1e-10)  # achieved 2.7e-12 and 8.4e-14 m (RK4 at dt 1 ms)
    plots.figure3((t, closed, ramp), (t, x), tmp_path / "fig3.png")
    assert (tmp_path / "fig3.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv,match", [
    (["simulate", "--plot", "/nonexistent-dir/walk.png"], "does not exist"),
    (["simulate", "point_mass", "--animate", "pm.gif"], "--animate is not available for this model"),
    (["simulate", "point_mass", "--steps", "3"], "--steps do not apply to point_mass"),
    (["simulate", "--steps", "0"], "'steps'"),
])
def test_cli_rejects_bad_requests_without_writing(argv, match, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", *argv], capture_output=True, text=True,
                          cwd=tmp_path)
    assert proc.returncode == 2 and match in proc.stderr and "Traceback" not in proc.stderr
    assert list(tmp_path.iterdir()) == []
