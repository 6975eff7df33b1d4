"""The figures a rollout reports, each against a computation by hand from its record; step_times;
every batch function given an empty batch (N = 0); the inertia term of eq 21 for a rigid body."""
import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
import sympy as sp

from zmpkit import derive, runtime
from zmpkit.runtime import walk


@pytest.fixture(scope="module")
def twelve_steps():
    return walk.simulate("prismatic", steps=12)


def test_step_times_are_the_landings(twelve_steps):
    r = twelve_steps
    landed = np.flatnonzero(np.diff(r.foot) != 0) + 1  # the samples where the stance foot moved
    np.testing.assert_array_equal(r.step_times, r.t[landed])
    assert len(r.step_times) == r.steps == 12
    np.testing.assert_allclose(np.diff(r.foot[landed]), r.options["step_length"], rtol=0, atol=1e-15)
    # landings come once the trunk is step_trigger past the ankle: the world x of the trunk then
    assert np.all(r.x[landed] - r.foot[landed - 1] >= r.options["step_trigger"])


def test_walk_summary_figures_by_hand(twelve_steps):
    r, s, o = twelve_steps, twelve_steps.summary, twelve_steps.options
    assert s["steps"] == 12 and s["speed_steps"] == 10 and s["event"] is None
    # 10 steps of step_length between the 2nd and the 12th landing, each landing at most one sample
    # (v dt = 0.2 mm) late: achieved relative difference 1.6e-5; 4e-4 (25x) is the 2 v dt / (10 S) bound
    t = r.step_times
    assert s["mean_speed"] == pytest.approx(10 * o["step_length"] / (t[-1] - t[1]), rel=4e-4)
    first = int(np.argmax(r.stepped))
    after = [(y - o["y_ref"]) ** 2 for y in r.y[first:]]
    assert s["rms_height_error"] == pytest.approx((sum(after) / len(after)) ** 0.5, rel=1e-12)
    assert (s["delta_min"], s["delta_max"]) == (min(r.delta), max(r.delta))
    at_edge = [d <= o["heel"] or d >= o["toe"] for d in r.delta]
    assert s["time_saturated"] == pytest.approx(sum(at_edge) / len(at_edge), rel=1e-12)
    assert (s["v_ref"], s["heel"], s["toe"]) == (o["v_ref"], o["heel"], o["toe"])
    assert s["wall_time"] > 0


def test_a_walk_too_short_for_two_landings_reports_its_whole_run():
    r = walk.simulate("articulated", y0=0.27)  # foot_lift at once
    s = r.summary
    assert s["steps"] == 0 and s["speed_steps"] == 0
    assert s["mean_speed"] == pytest.approx((r.x[-1] - r.x[0]) / max(r.t[-1] - r.t[0], 1e-12))
    assert s["event"] == f"foot_lift at t = {r.t[-1]:.3f} s"
    assert s["rms_height_error"] == pytest.approx(np.sqrt(np.mean((r.y - r.options["y_ref"]) ** 2)), rel=1e-12)


def test_biped_summary_figures_by_hand():
    r = walk.simulate("articulated_biped", controller="massless")  # tips: the ZMP error is large
    s = r.summary
    error = [abs(z - d) for z, d in zip(r.zmp, r.delta)]
    assert s["zmp_error_max"] == max(error) > 1e-3
    assert s["zmp_error_rms"] == pytest.approx((sum(e * e for e in error) / len(error)) ** 0.5, rel=1e-12)
    assert (s["zmp_min"], s["zmp_max"]) == (min(r.zmp), max(r.zmp))
    assert s["friction_used"] == max(abs(fx) / fy for fx, fy in zip(r.f_x, r.f_y))
    assert s["controller"] == "massless" and s["event"].startswith("tip at t = ")


def test_friction_use_is_over_the_samples_whose_sole_carries_load():
    """|f_x| / f_y of a sample with no load (f_y <= 0: the foot lifts) is no friction use: it is left
    out, without a divide-by-zero warning; with no loaded sample at all the figure is NaN."""
    import warnings
    r = walk.simulate("articulated_biped", controller="massless")
    r.f_y[-1], r.f_y[-2] = 0.0, -1.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = walk.summarize_biped(r, 1.0)
        assert s["friction_used"] == max(abs(fx) / fy for fx, fy in zip(r.f_x[:-2], r.f_y[:-2]))
        r.f_y[:] = 0.0
        assert math.isnan(walk.summarize_biped(r, 1.0)["friction_used"])


def test_any_load_counts_for_friction_use_and_the_wall_time_is_the_one_given():
    """A sole carrying less than 1 N is loaded all the same (f_y > 0); the biped's wall_time is
    the run's, as handed to it."""
    r = walk.simulate("articulated_biped", controller="massless")
    r.f_y[-1], r.f_x[-1] = 0.5, -128.0  # |f_x| / f_y = 256, far above any sample's own
    s = walk.summarize_biped(r, 1.25)
    assert s["friction_used"] == 256.0 and s["wall_time"] == 1.25


BATCH = [(name, spec) for name in runtime.models() for spec in runtime.manifest()["models"][name]["functions"]
         if len(spec["inputs"]) > 1]  # every function with an input besides p


@pytest.mark.parametrize("name,spec", BATCH, ids=[f"{n}.{s['name']}" for n, s in BATCH])
def test_an_empty_batch_gives_empty_outputs(name, spec):
    """N = 0 for every input, or for one beside single points: each output has N = 0 rows."""
    fn = getattr(runtime.load(name), spec["name"])
    sizes = [port["size"] for port in spec["inputs"][:-1]]
    expected = [(0,) if port["size"] == 1 else (0, port["size"]) for port in spec["outputs"]]
    for inputs in ([np.zeros((0, n)) for n in sizes], [np.zeros((0, sizes[0]))] + [np.zeros(n) for n in sizes[1:]]):
        out = fn(*inputs)
        out = out if isinstance(out, tuple) else (out,)
        assert [o.shape for o in out] == expected


def _up(angle):
    return sp.Matrix([sp.sin(angle), sp.cos(angle)])


def test_the_inertia_term_of_a_rigid_body_is_that_of_its_mass_distribution():
    """Eq 21 with a rigid link: a rod of mass m_r and inertia m_r d**2 about its centre moves the ZMP
    as two point masses m_r / 2 at +-d along it do (point masses need no inertia term). The sign of
    -I phidd in eq 21 follows; here for the leg (derive/leg.py) and the biped (derive/biped.py)."""
    from zmpkit.derive.biped import Biped
    from zmpkit.derive.geometry import Body
    from zmpkit.derive.models import articulated_biped as art_b
    rod = art_b.GEOMETRY.bodies[0]  # the stance shank, m_link l**2 / 12 about its centre
    centre, d = sp.Matrix(rod.position), art_b.l / (2 * sp.sqrt(3))
    ends = tuple(Body(f"end{k}", rod.mass / 2, tuple(centre + sign * d * _up(rod.angle)))
                 for k, sign in enumerate((1, -1)))
    rigid, points = (Biped(dataclasses.replace(art_b.GEOMETRY, bodies=bodies + art_b.GEOMETRY.bodies[1:]))
                     for bodies in ((rod,), ends))
    assert rod.inertia != 0 and rigid.ring.is_zero(rigid.zmp_motion - points.zmp_motion)

    geometry = derive.model("articulated").geometry
    theta1, theta2 = geometry.q
    m, l = geometry.mass, geometry.p[1]
    centre = l / 2 * _up(theta1)
    rod = Body("shank", m, tuple(centre), theta1, m * l**2 / 12)
    trunk = Body("trunk", m, tuple(geometry.trunk))
    ends = tuple(Body(f"end{k}", m / 2, tuple(centre + sign * l / (2 * sp.sqrt(3)) * _up(theta1)))
                 for k, sign in enumerate((1, -1)))
    rigid, points = (derive.Leg(dataclasses.replace(geometry, bodies=(trunk,) + bodies)) for bodies in ((rod,), ends))
    assert rigid.ring.is_zero(rigid.zmp_motion - points.zmp_motion)


def test_a_point_mass_summary_names_the_event_that_ended_the_run():
    from types import SimpleNamespace
    r = SimpleNamespace(x=np.array([0.0, 0.5]), vx=np.array([0.0, 0.1]), y=np.array([0.5, 0.49]),
                        options={"law": "eq14"}, event=("not_finite", 1.25))
    assert walk.summarize_point_mass(r, wall=0.5) == {"final_x": 0.5, "final_vx": 0.1, "final_y": 0.49,
                                                      "law": "eq14", "event": "not_finite", "wall_time": 0.5}
    r.event = None
    assert walk.summarize_point_mass(r, wall=0.5)["event"] is None


def _walk_record(t, x, landings, y=None):
    n = len(t)
    stepped = np.zeros(n, bool)
    stepped[list(landings)] = True
    y = np.full(n, 0.2) if y is None else np.asarray(y, float)
    columns = dict(t=np.asarray(t, float), x=np.asarray(x, float), y=y, stepped=stepped,
                   delta=np.linspace(-0.01, 0.02, n), delta_saturated=np.arange(n) % 4 == 0)
    return walk.Rollout("articulated", columns, None, dict(v_ref=0.2, y_ref=0.19, heel=-0.03, toe=0.05))


@pytest.mark.parametrize("landings, speed, speed_steps, rms_from", [
    ((), 2.0, 0, 0),  # no landing: over the whole run, the height error too
    ((3,), 2.0, 0, 3),  # one: still the whole run's speed; the height error from the landing on
    ((2, 5), 3.0, 1, 2),  # two: between them, one step
    (tuple(range(1, 14)), 2.5, 10, 1),  # thirteen: the last 10 steps, from the 3rd landing to the 13th
])
def test_a_walks_speed_is_over_its_last_10_steps_or_its_whole_run(landings, speed, speed_steps, rms_from):
    """By hand, on a record made to tell the spans apart: x = 2 t except x = 3 t from t = 0.2 s on
    to the 2nd landing (0.5 s) in the two-landing walk, or 2.5 t over the last ten of thirteen."""
    t = np.arange(16) * 0.1
    x = 2 * t
    if len(landings) == 2:
        x[2:6] = 3 * t[2:6]
    if len(landings) == 13:
        x[3:14] = 2.5 * t[3:14] + 1
    y = 0.19 + 0.001 * np.arange(16)
    s = walk.summarize_walk(_walk_record(t, x, landings, y), 0.5)
    assert s["mean_speed"] == pytest.approx(speed, rel=1e-12) and s["speed_steps"] == speed_steps
    assert s["rms_height_error"] == pytest.approx(np.sqrt(np.mean((y[rms_from:] - 0.19) ** 2)), rel=1e-12)
    assert s["steps"] == len(landings) and s["wall_time"] == 0.5


def test_a_walk_of_one_sample_has_no_speed_and_a_short_one_its_own():
    s = walk.summarize_walk(_walk_record([0.0], [0.3], ()), 0.1)
    assert s["mean_speed"] == 0.0 and s["speed_steps"] == 0 and s["time_saturated"] == 1.0
    s = walk.summarize_walk(_walk_record([0.0, 0.1, 0.2], [0.0, 0.2, 0.4], ()), 0.1)  # under a second
    assert s["mean_speed"] == pytest.approx(2.0, rel=1e-12)
    s = walk.summarize_walk(_walk_record([1.0, 1.1, 1.2], [2.0, 2.2, 2.4], ()), 0.1)  # a part of a run, from 1 s
    assert s["mean_speed"] == pytest.approx(2.0, rel=1e-12)


def test_a_run_that_recorded_no_sample_has_no_figures_and_says_so_in_one_line():
    r = walk.Rollout("articulated", {"t": np.zeros(0), "x": np.zeros(0), "stepped": np.zeros(0, bool)},
                     ("not_finite", 0.0), {})
    with pytest.raises(ValueError) as error:
        walk.summarize_walk(r, 1.0)
    assert str(error.value) == ("rollout of articulated ended at its first sample (not_finite at t = 0 s), before "
                                "recording it: no figures")
    r.event = None
    with pytest.raises(ValueError) as error:
        walk.summarize_walk(r, 1.0)
    assert str(error.value) == "rollout of articulated ended at its first sample, before recording it: no figures"


def test_the_biped_summary_is_computed_from_its_record():
    """The biped summary names its controller and takes the friction used as the record's peak |f_x|/f_y."""
    r = walk.simulate("articulated_biped", steps=2)
    s = r.summary
    assert s["controller"] == r.options["controller"]
    assert s["friction_used"] == pytest.approx(np.max(np.abs(r.f_x) / r.f_y), rel=1e-12)


def test_the_walk_summary_reports_the_record_extremes():
    """The walk summary's delta_min and delta_max are the record's extremes."""
    r = walk.simulate("articulated", steps=3)
    assert (r.summary["delta_min"], r.summary["delta_max"]) == (r.delta.min(), r.delta.max())


def test_mean_speed_of_a_walk_that_never_stepped_is_its_displacement_over_time():
    """Fewer than two steps: (x[-1] - x[0]) / (t[-1] - t[0]), also when x starts away from 0."""
    t = np.linspace(0.0, 2.0, 5)
    r = SimpleNamespace(options={"v_ref": 0.2, "y_ref": 0.5, "heel": -0.05, "toe": 0.1}, steps=0,
                        stepped=np.zeros(5, bool), t=t, x=1.0 + 0.3 * t, y=np.full(5, 0.5),
                        delta=np.zeros(5), delta_saturated=np.zeros(5, bool), event=None)
    summary = walk.summarize_walk(r, wall=0.0)
    assert summary["mean_speed"] == pytest.approx(0.3, rel=1e-12)
    assert summary["speed_steps"] == 0
