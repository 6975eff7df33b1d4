"""When and why each walking event fires: at the first sample whose recorded state crosses the
event's threshold (the README's event table), and not when the threshold is moved just past the
run's extreme. The initial-state options land where they say."""
import numpy as np
import pytest

from zmpkit import runtime
from zmpkit.runtime import walk


def regularity(name, q):
    """|det J| / (|J1| |J2|) per sample, J1, J2 the Jacobian's columns (the singular event's measure)."""
    J = runtime.load(name).trunk_jacobian(q).reshape(-1, 2, 2)
    return np.abs(np.linalg.det(J)) / np.prod(np.linalg.norm(J, axis=1), axis=1)


def first(mask):
    assert mask.any()
    return int(np.argmax(mask))


def test_singular_fires_at_the_first_sample_below_singular_min():
    base = walk.simulate("articulated", steps=3)
    measure = regularity("articulated", base.q)
    assert base.event is None and measure.min() > 0.5
    below = walk.simulate("articulated", steps=3, singular_min=measure.min() - 1e-6)
    assert below.event is None and len(below.t) == len(base.t)
    threshold = measure.min() + 1e-6
    hit = walk.simulate("articulated", steps=3, singular_min=threshold)
    k = first(measure < threshold)
    assert hit.event == ("singular", base.t[k]) and len(hit.t) == k + 1
    np.testing.assert_array_equal(hit.q, base.q[:k + 1])  # the threshold changes nothing else


FALL = dict(y_ref=0.22, y0=0.23, k_py=85.0, k_vy=0.3)  # an underdamped vertical loop dips to ~0.2109 m


def test_fell_fires_at_the_first_sample_below_y_min():
    base = walk.simulate("articulated", **FALL, y_min=0.1)
    assert base.event is None
    low = base.y.min()
    assert walk.simulate("articulated", **FALL, y_min=low - 1e-5).event is None
    hit = walk.simulate("articulated", **FALL, y_min=low + 1e-5)
    k = first(base.y < low + 1e-5)
    assert hit.event == ("fell", base.t[k]) and len(hit.t) == k + 1
    assert hit.y[-1] < low + 1e-5 <= hit.y[:-1].min()


def test_out_of_range_fires_when_the_prismatic_leg_is_shorter_than_its_declared_200_mm():
    """The README and the declaration: l in [0.2, 0.4] m. A trunk pushed down at the start shortens
    the leg below 0.2 m; the event comes at the first such sample."""
    limits = {c["name"]: tuple(c["limits"]) for c in runtime.manifest()["models"]["prismatic"]["coordinates"]
              if c["limits"]}
    assert limits == {"l": (0.2, 0.4)}
    r = walk.simulate("prismatic", y_ref=0.21, y0=0.21, y_min=0.05, k_vy=1.0, vy0=-0.3, steps=3)
    length = r.q[:, 1]
    k = first(length < 0.2)
    assert r.event == ("out_of_range", r.t[k]) and len(r.t) == k + 1
    assert length[:-1].min() >= 0.2 and length[-1] < 0.2


def test_foot_lift_fires_at_the_first_sample_with_u_not_negative():
    r = walk.simulate("articulated", y0=0.27)
    assert r.event[0] == "foot_lift" and r.u[-1] >= 0 and np.all(r.u[:-1] < 0)


def test_initial_state_options_land_where_they_say():
    """x0, y0, vx0, vy0 are the first sample's trunk state, each its own; q_guess picks the branch."""
    r = walk.simulate("articulated", steps=1, x0=0.01, y0=0.235, vx0=0.05, vy0=-0.02)
    assert (r.x[0], r.y[0], r.vx[0], r.vy[0]) == pytest.approx((0.01, 0.235, 0.05, -0.02), abs=1e-12)
    assert r.foot[0] == 0.0
    knee_back = walk.simulate("articulated", steps=1, q_guess=(0.5, -0.5))
    knee_front = walk.simulate("articulated", steps=1, q_guess=(-0.5, 0.5))
    assert knee_back.q[0, 0] > 0 > knee_back.q[0, 1] and knee_front.q[0, 0] < 0 < knee_front.q[0, 1]
    np.testing.assert_allclose(knee_back.q[0], -knee_front.q[0], atol=1e-12)  # the mirrored posture
