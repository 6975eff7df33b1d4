"""Issue 10: the models exported to MuJoCo and walked against real contact."""
import subprocess
import sys

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402

EXPORTED = ["articulated", "prismatic", "articulated_biped"]


def test_joint_map_of_the_articulated_leg_is_derived():
    """ankle = theta1, knee = theta2 - theta1, so ankle torque = tau1 + tau2, knee torque = tau2."""
    leg = runtime.load("articulated")
    q, tau = np.array([0.4, -0.3]), np.array([0.7, -1.9])
    assert np.allclose(leg.joint_map(q), [q[0], q[1] - q[0]], rtol=0, atol=1e-15)
    assert np.allclose(leg.joint_forces(q, tau), [tau[0] + tau[1], tau[1]], rtol=0, atol=1e-15)


@pytest.mark.parametrize("name", EXPORTED)
def test_joint_forces_do_the_work_of_the_generalised_forces(name):
    leg = runtime.load(name)
    rng = np.random.default_rng(1)
    n = len(leg.coordinates)
    for _ in range(20):
        q, dq, tau = rng.uniform(-1, 1, n) + 0.3, rng.uniform(-1, 1, n), rng.uniform(-2, 2, n)
        ds = leg.joint_jacobian(q).reshape(n, n) @ dq
        assert abs(leg.joint_forces(q, tau) @ ds - tau @ dq) < 1e-13


def test_export_is_deterministic_and_says_what_it_cannot_export():
    assert zm.model("articulated") == zm.model("articulated")
    assert zm.model("articulated", m=2.0) != zm.model("articulated")
    with pytest.raises(ValueError, match="prismatic_biped.*stance_leg"):
        zm.model("prismatic_biped")
    with pytest.raises(ValueError, match="unknown model 'nope'"):
        zm.model("nope")
    with pytest.raises(ValueError, match="parameter 'm'"):
        zm.model("articulated", m=-1.0)
    assert "<mujoco" in zm.model("articulated_biped")  # its sole comes from its gait


def _states(name, n, rng):
    leg = runtime.load(name)
    low = [c["limits"][0] if c["limits"] else -1.0 for c in runtime.manifest()["models"][name]["coordinates"]]
    high = [c["limits"][1] if c["limits"] else 1.0 for c in runtime.manifest()["models"][name]["coordinates"]]
    return [(rng.uniform(low, high), rng.uniform(-2, 2, n)) for _ in range(30)], leg


@pytest.mark.parametrize("name", EXPORTED)
def test_mujoco_kinematics_and_dynamics_equal_zmpkits(name):
    """The trunk site is the runtime's trunk; mj_fullM and qfrc_bias of the chain equal
    J^-T M J^-1 and J^-T (b - M J^-1 Jdot dq) of zmpkit's dynamics (with 1e-12 kg links, so that the
    massless legs are massless; the inertia floor 1e-10 kg m^2 is the remaining difference)."""
    mj = mujoco.MjModel.from_xml_string(zm.model(name, heel=-0.03, toe=0.05, link_mass=1e-12))
    data = mujoco.MjData(mj)
    n = mj.nv - len(zm.BASE)
    states, leg = _states(name, n, np.random.default_rng(2))
    zero = np.zeros(n)
    for q, dq in states:
        zm.set_state(mj, data, leg, q, dq)
        site = data.site_xpos[mj.site("trunk").id]
        assert np.abs([site[0], site[2]] - leg.trunk(q)).max() < 1e-14
        M = np.zeros((mj.nv, mj.nv))
        mujoco.mj_fullM(mj, data, M)
        J = leg.joint_jacobian(q).reshape(n, n)
        Ji = np.linalg.inv(J)
        Mq = np.array([leg.inverse_dynamics(q, zero, e) - leg.inverse_dynamics(q, zero, zero) for e in np.eye(n)]).T
        eps = 1e-6
        Jdot = (leg.joint_jacobian(q + eps * dq) - leg.joint_jacobian(q - eps * dq)).reshape(n, n) / (2 * eps)
        bias = Ji.T @ (leg.inverse_dynamics(q, dq, zero) - Mq @ Ji @ Jdot @ dq)
        expected = Ji.T @ Mq @ Ji
        assert np.abs(M[3:, 3:] - expected).max() < 1e-7 * np.abs(expected).max()
        assert np.abs(data.qfrc_bias[3:] - bias).max() < 1e-12 * max(1.0, np.abs(bias).max())


@pytest.fixture(scope="module", params=["articulated", "prismatic"])
def walked(request):
    name = request.param
    r = zm.simulate(name)
    ref = runtime.simulate(name, dt=zm.TIMESTEP, heel=r.options["heel"] + zm.MARGIN,
                           toe=r.options["toe"] - zm.MARGIN, steps=1)
    return r, ref


def test_single_support_in_mujoco_puts_the_cop_at_delta(walked):
    """CoP within 0.1 mm of delta except within 5 ms of a change of saturation (the start counts);
    the trunk within 0.5 mm of runtime.simulate; the foot flat and still."""
    r, ref = walked
    assert r.event is None and r.x[-1] - r.foot[-1] >= r.options["step_trigger"]
    near = zm.after_changes(r.t, zm.saturation_changes(r), 5e-3)
    assert near.mean() < 0.1
    assert np.abs(r.cop - r.delta)[~near].max() < 1e-4
    m = min(len(ref.t), len(r.t))
    assert max(np.abs(ref.x[:m] - r.x[:m]).max(), np.abs(ref.y[:m] - r.y[:m]).max()) < 5e-4
    assert r.summary["foot_pitch_max"] < 2e-4 and r.summary["foot_slip_max"] < 1e-6
    assert r.summary["cop_error_rms"] < 1e-4 and r.summary["cop_error_p99_settled"] < 1e-4
    for key in ("cop", "foot_pitch", "foot_slip", "q", "tau", "delta", "x", "y"):
        assert len(getattr(r, key)) == len(r.t)


@pytest.mark.parametrize("options,says", [
    (dict(name="nope"), "unknown model 'nope'"),
    (dict(name="point_mass"), "no MuJoCo export"),
    (dict(name="articulated_biped"), "has none compiled"),
    (dict(steps=1.5), "option 'steps'"),
    (dict(v_ref=-1.0), "option 'v_ref'"),
    (dict(bogus=1), "unknown option"),
    (dict(params={"m": 0.0}), "parameter 'm'"),
    (dict(margin=0.05), "leaves no sole"),
    (dict(controller="mass_aware"), "option 'controller'"),
])
def test_bad_input_gets_the_runtimes_errors(options, says):
    name = options.pop("name", "articulated")
    with pytest.raises((ValueError, TypeError), match=says):
        zm.simulate(name, **options)


def test_cli_simulate_engine_mujoco_and_export(tmp_path):
    from zmpkit.runtime import cli
    out = tmp_path / "a.xml"
    assert cli.main(["export-mjcf", "articulated", "-o", str(out)]) == 0
    assert out.read_text() == zm.model("articulated")
    proc = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "simulate", "articulated", "--engine", "mujoco",
                           "--csv", str(tmp_path / "w.csv"), "--plot", str(tmp_path / "w.png")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "CoP - delta" in proc.stdout and (tmp_path / "w.png").stat().st_size > 0
    assert "cop" in (tmp_path / "w.csv").read_text().splitlines()[0].split(",")
    bad = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "export-mjcf", "prismatic_biped"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "stance_leg" in bad.stderr
