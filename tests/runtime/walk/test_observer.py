"""A biped's state observer in its compiled controller step (options observer, latency; issue 32): the
law reads the state predicted through the controller's model and corrected by the measured angles,
carried forward over the torques applied since a late measurement.

Measured on a compiled walk's first support phase (1 ms samples, observer 100 rad/s), fed its recorded
states ``latency`` samples late: the observer's angles are within 2.0e-5 rad (articulated_biped) and
6.7e-6 rad (prismatic_biped) of the state they estimate, and the torques within 5.0e-4 and 6.8e-5 of
the largest torque of the walk's own, at every latency 0-2; the bounds are 5e-5 rad and 1e-3. Fed
angles quantised to 4096 counts a revolution, its rates are within 0.05 rad/s RMS of the true ones,
where differences of the quantised angles are off by about 1 rad/s."""
import numpy as np
import pytest

from support import kinds
from zmpkit import runtime
from zmpkit.runtime import walk
from zmpkit.runtime.controller import Controller

BIPEDS = kinds.compiled("biped")
SETTLE = 5  # samples the estimate takes from its start at the measurement


def phase_of(name):
    """(name, a compiled walk of one step, its first support phase's sample count)."""
    r = walk.simulate(name, steps=1, margin=0.001)
    assert r.event is None, r.event
    return name, r, int(np.flatnonzero(r.stepped)[0])


def offset(name, option):
    """The packed option's offset in a rollout's opt (the manifest's)."""
    return next(o["offset"] for o in walk.model_rollout(name)[0]["rollout"]["options"] if o["name"] == option)


@pytest.fixture(scope="module", params=BIPEDS)
def phase(request):
    return phase_of(request.param)


def test_the_observer_is_off_by_default_and_its_memory_the_manifests(phase):
    name, r, _ = phase
    assert r.options["observer"] == 0 and r.options["latency"] == 0
    state = Controller(name).state
    assert state["q_hat"].shape == state["dq_hat"].shape == (len(r.q[0]),)
    assert state["tau_past"].shape == (3 * len(r.q[0]),) and state["held"] == 0


@pytest.mark.parametrize("late", [0, 1, 2])
def test_a_late_measurement_is_carried_forward_to_the_walks_own_torques(phase, late):
    name, r, first = phase
    c = Controller(name, **{**r.options, "observer": 100.0, "latency": late})
    scale = np.abs(r.tau[:first]).max()
    for k in range(late, first):
        event, tau, *_ = c(r.q[k - late], r.dq[k - late], r.t[k])
        assert event is None, (k, event)
        if k >= late + SETTLE:
            assert np.abs(c.state["q_hat"] - r.q[k - late]).max() <= 5e-5, k
            assert np.abs(tau - r.tau[k]).max() <= 1e-3 * scale, k
    assert c.state["held"] == 3


def test_quantised_angles_give_rates_far_closer_than_their_differences(phase):
    name, r, first = phase
    quantum = 2 * np.pi / 4096
    c = Controller(name, **{**r.options, "observer": 100.0})
    rates, differences = [], []
    q = np.round(r.q[:first] / quantum) * quantum
    for k in range(first):
        assert c(q[k], r.dq[k] if k == 0 else np.zeros_like(r.dq[k]), r.t[k])[0] is None  # the rates are not read
        if k > SETTLE:
            rates.append(c.state["dq_hat"] - r.dq[k])
            differences.append((q[k] - q[k - 1]) / r.options["dt"] - r.dq[k])
    assert np.sqrt(np.mean(np.square(rates))) <= 0.05
    assert np.sqrt(np.mean(np.square(differences))) >= 10 * np.sqrt(np.mean(np.square(rates)))


def test_a_landing_begins_the_estimate_again_from_the_measurement(phase):
    """A support phase's first sample is the measurement itself (a landing's frame is the new stance
    foot's); its second predicts it a sample on through the model under the phase's first torque,
    standing for the late one it does not hold, and corrects it by the measured angles (NAME_observe's
    gains), to rounding."""
    name, r, first = phase
    w, dt = 100.0, r.options["dt"]
    c = Controller(name, **{**r.options, "observer": w, "latency": 1})
    for k in range(3):
        c(r.q[k], r.dq[k], r.t[k])
    assert c.state["held"] == 3
    c.begin(foot=0.1, rear=-0.1, x_start=-0.05)
    assert c.state["held"] == 0
    _, tau, *_ = c(r.q[5], r.dq[5], r.t[5])
    assert np.array_equal(c.state["q_hat"], r.q[5]) and np.array_equal(c.state["dq_hat"], r.dq[5])
    c(r.q[6], r.dq[6], r.t[6])
    model = runtime.load(name)
    acc = model.forward_dynamics(r.q[5], r.dq[5], tau)
    q, dq = r.q[5] + dt * r.dq[5] + 0.5 * dt ** 2 * acc, r.dq[5] + dt * acc
    e = r.q[6] - q
    np.testing.assert_allclose(c.state["q_hat"], q + np.sqrt(2) * w * dt * e, rtol=0, atol=1e-12)
    np.testing.assert_allclose(c.state["dq_hat"], dq + (w * dt) ** 2 / dt * e, rtol=0, atol=1e-9)
    assert c.state["held"] == 2


def test_a_latency_out_of_range_in_the_opt_is_clamped_by_the_step():
    """An embedded caller's opt is not checked as Python's options are: NAME_observe clamps its latency
    to [0, latency_max], so a latency of 7 reads no memory past tau_past (the step is the one of 2),
    and a negative one is 0 (a NaN one too, in C: the binding refuses a non-finite opt first)."""
    name, r, first = phase_of(BIPEDS[0])
    outputs = {}
    for latency in (2.0, 7.0, 0.0, -3.0):
        c = Controller(name, **{**r.options, "observer": 100.0, "latency": 2})
        opt = c.opt.copy()
        opt[offset(name, "latency")] = latency
        c.opt = opt
        out = [c(r.q[k], r.dq[k], r.t[k])[1] for k in range(8)]
        outputs[latency] = np.array(out)
    assert np.array_equal(outputs[7.0], outputs[2.0])
    assert np.array_equal(outputs[-3.0], outputs[0.0])
    assert not np.array_equal(outputs[2.0], outputs[0.0])


def test_an_observer_too_fast_for_the_period_is_one_line():
    name = BIPEDS[0]
    with pytest.raises(ValueError, match=r"option 'observer' \(600 rad/s\) must be at most observer_max / dt = 500 rad/s"):
        walk.walk_options(name, observer=600.0, dt=1e-3)
    with pytest.raises(ValueError, match="option 'latency'"):
        walk.walk_options(name, latency=3)
