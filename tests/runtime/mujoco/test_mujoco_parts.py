"""The MuJoCo module's parts on their own, without a walk: the contact pressure against a block's
statics, the state written and read back, the start's settling, and the CoP figures, rows and
figure of a record made by hand."""
import copy
import math
import os
import re
import sys
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402
from support.mujoco_patch import everywhere  # noqa: E402

G = 9.81
EXPORTED = [name for name, entry in runtime.manifest()["models"].items() if "error" not in entry["mjcf"]]  # every model with a skeleton
BLOCK = """<mujoco>
  <option timestep="0.001" gravity="0 0 -9.81" noslip_iterations="10"/>
  <worldbody>
    <geom name="ground" type="{ground}" size="1 1 0.1" pos="0 0 {ground_z}"/>
    <body name="block" pos="{x} 0 {z}">
      <freejoint/>
      <geom name="block" type="{shape}" size="{size}" mass="{mass}"/>
    </body>
  </worldbody>
</mujoco>"""


def _at_rest(shape, push=(0.0, 0.0, 0.0), at=(0.0, 0.0, 0.0), x=0.1, mass=2.0):
    """A block (a box on a plane: the ground is contact's geom1) or a ball (on a box: the ball is
    geom1) of ``mass`` at x, pushed by the world force ``push`` at ``at`` from its centre, after 3 s
    of MuJoCo (long past its contact's settling; noslip holds it against the push)."""
    box = shape == "box"
    mj = mujoco.MjModel.from_xml_string(BLOCK.format(
        ground="plane" if box else "box", ground_z=0.0 if box else -0.1, shape=shape,
        size="0.05 0.02 0.02" if box else "0.02", x=x, z=0.02, mass=mass))
    data = mujoco.MjData(mj)
    body = mj.body("block").id
    data.xfrc_applied[body] = np.concatenate([push, np.cross(at, push)])
    for _ in range(3000):
        mujoco.mj_step(mj, data)
    mujoco.mj_forward(mj, data)
    return mj, data, mj.geom("block").id, body


def test_contact_pressure_is_the_blocks_statics():
    """A 2 kg box pressed down by 5 N at 3 cm ahead of its centre: the ground's force on it is
    m g + 5 N, about the point where its moment vanishes, (m g x_c + 5 N x_F) / (m g + 5 N); with the
    block as the body its weight is taken off: 5 N at x_F. Its four corners are its contact set in
    0.1 mm. Pushed forward by 0.3 of its weight at its centre, z_c up, the ground holds it with
    -push and the CoP moves z_c push / (m g) ahead. (Measured: forces within 1e-7 N, the CoP within
    2e-9 m of the statics; asserted 1e-6 N and 1e-8 m.)"""
    m, F, push = 2.0, 5.0, 0.3 * 2.0 * G
    mj, data, geom, body = _at_rest("box", push=(0.0, 0.0, -F), at=(0.03, 0.0, 0.0))
    assert data.contact[0].geom2 == geom  # the ground is geom1: the force read is the block's
    x_c = data.xipos[body][0]
    cop, fz, points, fx = zm.contact_pressure(mj, data, geom)
    assert abs(fz - (m * G + F)) < 1e-6 and abs(fx) < 1e-6
    assert abs(cop - (m * G * x_c + F * (x_c + 0.03)) / (m * G + F)) < 1e-8
    assert points == tuple(sorted(round(float(data.contact[i].pos[0]) * 1e4) for i in range(data.ncon)))
    assert points == (500, 500, 1500, 1500)  # the corners, 5 cm either side of x = 0.1
    cop, fz, _, _ = zm.contact_pressure(mj, data, geom, body)
    assert abs(fz - F) < 1e-6 and abs(cop - (x_c + 0.03)) < 1e-8

    mj, data, geom, body = _at_rest("box", push=(push, 0.0, 0.0))
    x_c, z_c = data.xipos[body][0], data.xipos[body][2]
    cop, fz, _, fx = zm.contact_pressure(mj, data, geom)
    assert abs(fx + push) < 1e-6 and abs(fz - m * G) < 1e-6
    assert abs(cop - (x_c + z_c * push / (m * G))) < 1e-8 and z_c * push / (m * G) > 5e-3

    # 50 g at x = 1 m: under 1 N, its CoP is still read; its corners are still on the 0.1 mm grid
    mj, data, geom, body = _at_rest("box", x=1.0, mass=0.05)
    cop, fz, points, _ = zm.contact_pressure(mj, data, geom)
    assert abs(fz - 0.05 * G) < 1e-6 and abs(cop - data.xipos[body][0]) < 1e-8
    assert points == (9500, 9500, 10500, 10500)


OFFSET_BLOCK = """<mujoco>
  <option timestep="0.001" gravity="0 0 -9.81" noslip_iterations="10"/>
  <worldbody>
    <geom name="ground" type="plane" size="1 1 0.1"/>
    <body name="block" pos="0.1 0 0.02">
      <freejoint/>
      <inertial pos="{offset} 0 0" mass="{mass}" diaginertia="1e-3 1e-3 1e-3"/>
      <geom name="block" type="box" size="0.05 0.02 0.02" mass="0"/>
    </body>
  </worldbody>
</mujoco>"""


def test_contact_pressure_takes_the_bodys_weight_off_at_its_centre_of_mass_not_its_frame():
    """Issue 35 #17: a 2 kg box whose centre of mass is 3 cm ahead of its frame (its geometry's
    centre, x = 0.1), pressed down by 5 N at 1 cm behind its frame, at rest: the ground holds
    m g + 5 N about (m g 0.13 + 5 N 0.09) / (m g + 5 N); with its own weight taken off, 5 N at
    x = 0.09, where the push is. Taking the weight off at the frame (xpos) instead puts it
    m g 0.03 / 5 N = 12 cm off. (Measured: the CoP within 4e-11 m of the statics, the forces
    within 4e-9 N; asserted 1e-8 m and 1e-6 N.)"""
    m, F, offset, at = 2.0, 5.0, 0.03, -0.01
    mj = mujoco.MjModel.from_xml_string(OFFSET_BLOCK.format(offset=offset, mass=m))
    data = mujoco.MjData(mj)
    body, geom = mj.body("block").id, mj.geom("block").id
    # xfrc_applied acts at the centre of mass: the push 4 cm behind it is the force and its moment
    data.xfrc_applied[body] = np.concatenate([[0.0, 0.0, -F], np.cross([at - offset, 0.0, 0.0], [0.0, 0.0, -F])])
    for _ in range(3000):
        mujoco.mj_step(mj, data)
    mujoco.mj_forward(mj, data)
    x_c = data.xipos[body][0]  # the block settles 0.06 mm forward, tilted 1 mrad onto its heavier front
    assert abs(x_c - data.xpos[body][0] - offset) < 1e-7 and abs(x_c - offset - 0.1) < 1e-4
    cop, fz, _, _ = zm.contact_pressure(mj, data, geom)
    assert abs(fz - (m * G + F)) < 1e-6
    assert abs(cop - (m * G * x_c + F * (x_c + at - offset)) / (m * G + F)) < 1e-8
    cop, fz, _, _ = zm.contact_pressure(mj, data, geom, body)
    assert abs(fz - F) < 1e-6 and abs(cop - (x_c + at - offset)) < 1e-8


def test_the_inertial_of_parts_is_their_mass_about_their_common_centre():
    """Point masses and rods (m, x, z, I) off the frame's axis merged by hand: 1 kg at (0.1, 0.2)
    and 3 kg at (-0.1, 0.4) weigh 4 kg at (-0.05, 0.35); their inertia is their own 0.03 and the
    parallel axes', 1 (0.15^2 + 0.15^2) + 3 (0.05^2 + 0.05^2) = 0.06."""
    element = zm.mjcf.inertial([(1.0, 0.1, 0.2, 0.01), (3.0, -0.1, 0.4, 0.02), (0.0, 5.0, 5.0, 1.0)])
    got = element.attrib
    assert element.tag == "inertial" and list(got) == ["pos", "mass", "diaginertia"]
    assert got["mass"] == "4.0"
    np.testing.assert_allclose([float(v) for v in got["pos"].split()], [-0.05, 0.0, 0.35], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose([float(v) for v in got["diaginertia"].split()], [0.09] * 3, rtol=1e-12)


def test_contact_pressure_reads_the_force_on_its_geom_when_it_is_contacts_geom1():
    """A ball on a box ground: the ball is geom1, so the force MuJoCo reports (on geom2, the ground)
    is turned round; 1 kg pressing down at its one contact point, under its centre. Another geom's
    contacts are not its, and no load gives no CoP (NaN)."""
    mj, data, geom, body = _at_rest("sphere", x=0.07, mass=1.0)
    assert data.ncon == 1 and data.contact[0].geom1 == geom
    cop, fz, points, fx = zm.contact_pressure(mj, data, geom)
    assert abs(fz - G) < 1e-6 and abs(cop - 0.07) < 1e-8 and points == (700,) and abs(fx) < 1e-6
    cop, fz, points, fx = zm.contact_pressure(mj, data, mj.geom("ground").id + 100)
    assert math.isnan(cop) and (fz, points, fx) == (0.0, (), 0.0)
    cop, fz, _, _ = zm.contact_pressure(mj, data, geom, body)  # its own weight off: nothing left
    assert math.isnan(cop) and abs(fz) < 1e-6


def _posture(name, rng):
    """A random (q, dq) of model ``name``: each coordinate 0.05 to 0.1 above its lower limit (-0.5
    where it has none), each rate within +-1."""
    low = np.array([c["limits"][0] if c["limits"] else -0.5 for c in runtime.manifest()["models"][name]["coordinates"]])
    return low + rng.uniform(0.05, 0.1, len(low)), rng.uniform(-1, 1, len(low))


@pytest.mark.parametrize("name", EXPORTED)
def test_a_state_written_to_mujoco_reads_back_whatever_was_there_before(name):
    """set_state over a MuJoCo state left anywhere puts the stance foot at the origin and the chain at
    (q, dq) (a biped's swing foot level and at rest); read_state gives (q, dq) back from a guess
    0.2 off (within 1e-12), whether or not it is handed joints()'s addresses."""
    mj, data, leg = zm.compile_model(name, base="stance", heel=-0.03, toe=0.05)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, dq = _posture(name, rng)
        data.qpos[:], data.qvel[:] = rng.uniform(-1, 1, mj.nq), rng.uniform(-1, 1, mj.nv)
        zm.set_state(mj, data, leg, q, dq)
        assert np.abs(data.qpos[:3]).max() == 0 and np.abs(data.qvel[:3]).max() == 0
        h = float(np.atleast_1d(leg.mjcf_geometry()[6])[0])  # MuJoCo's z is from the ground: the ankle is h up
        assert np.abs([data.site_xpos[mj.site("trunk").id][[0, 2]] - [0, h] - leg.trunk(q)]).max() < 1e-14
        if name.endswith("biped"):
            assert np.abs(zm.swing_foot_pitch(data, zm.hinges(mj))).max() < 1e-14
        for addresses in (None, zm.joints(mj, name)):
            got_q, got_dq = zm.read_state(data, leg, q + 0.2, addresses)
            assert np.abs(got_q - q).max() < 1e-12 and np.abs(got_dq - dq).max() < 1e-12


def _read(name, values, rates, guess):
    """read_state of model ``name``'s compiled joint map, MuJoCo's joint values ``values`` and rates
    ``rates`` (its data stood in: the joints at addresses 0, 1, ...)."""
    data = SimpleNamespace(qpos=np.asarray(values, float), qvel=np.asarray(rates, float))
    joints = list(range(len(data.qpos)))
    return zm.read_state(data, runtime.load(name), guess, (joints, joints, []))


def _newton_tolerance(name):
    """The newton_tolerance of model ``name``'s rollout kind: the manifest's, which read_state's Newton uses."""
    kind = runtime.manifest()["models"][name]["rollout"]["kind"]
    return runtime.manifest()["rollouts"][kind]["constants"]["newton_tolerance"]


@pytest.mark.parametrize("name", EXPORTED)
def test_read_state_stops_at_the_rollouts_newton_tolerance(name):
    """read_state is the rollouts' Newton (NAME_joint_state): converged when the errors of the joint
    values sum to under the kind's newton_tolerance (1e-12), not before. A guess off by 0.4 of the
    tolerance in its first coordinate (its errors sum to under 1e-12 even where the first coordinate
    moves every joint after it by as much) is read back as it is; off by 1.2 tolerances, Newton steps
    to the solution, exact for these linear maps."""
    leg = runtime.load(name)
    n, tol = len(leg.coordinates), _newton_tolerance(name)
    q, dq = np.linspace(0.1, 0.3, n), np.linspace(-1.0, 1.0, n)
    s, ds = leg.joint_map(q), leg.joint_jacobian(q).reshape(n, n) @ dq
    off = np.zeros(n)
    off[0] = 0.4 * tol / np.abs(leg.joint_jacobian(q).reshape(n, n)[:, 0]).sum()
    got_q, got_dq = _read(name, s, ds, q + off)
    assert np.array_equal(got_q, q + off) and np.abs(got_dq - dq).max() < 1e-12
    got_q, _ = _read(name, s, ds, q + 3 * off)
    assert np.abs(got_q - q).max() < 1e-15


@pytest.mark.parametrize("name", EXPORTED)
def test_read_state_gives_no_state_when_the_joint_values_are_not_finite(name):
    """No state (q and dq all NaN, which the loops end as not_finite) when a joint value or a rate is
    NaN or infinite: a measurement, not an error."""
    n = len(runtime.load(name).coordinates)
    assert np.isfinite(np.concatenate(_read(name, np.zeros(n), np.zeros(n), np.zeros(n)))).all()
    for bad in (math.nan, math.inf):
        for values, rates in ((np.r_[bad, np.zeros(n - 1)], np.zeros(n)), (np.zeros(n), np.r_[np.zeros(n - 1), bad])):
            got_q, got_dq = _read(name, values, rates, np.zeros(n))
            assert np.isnan(got_q).all() and np.isnan(got_dq).all(), (values, rates)


def test_read_state_gives_no_state_when_newton_does_not_converge():
    """Every coupled joint map (one joint value of two coordinates) read at joint values 1e20 apart: no
    q reproduces them in double (the small one is lost in the large one's rounding), so the error stays
    about 1 in all newton_iterations: no state (NaN)."""
    legs = [runtime.load(name) for name in EXPORTED]
    coupled = [leg.name for leg in legs if np.count_nonzero(leg.joint_jacobian(np.zeros(len(leg.coordinates)))) >
               len(leg.coordinates)]
    assert coupled
    for name in coupled:
        n = len(runtime.load(name).coordinates)
        got_q, got_dq = _read(name, np.r_[1e20, np.ones(n - 1)], np.zeros(n), np.zeros(n))
        assert np.isnan(got_q).all() and np.isnan(got_dq).all(), name


def _standing_leg():
    """The articulated leg's MuJoCo model (its sole [-0.03, 0.05]) and ``stand(held=False)``, which
    puts it at rest at q = (0.1, -0.2), ``held``: under the joint forces of the torques that hold it
    there (its inverse dynamics at rest), on the stiff contact (on MuJoCo's default one the 1 g foot
    under 1.54 kg has no rest near the surface: Newton ends 19 mm in, pitched 0.12 rad)."""
    mj, data, leg = zm.compile_model("articulated", base="stance", heel=-0.03, toe=0.05, contact="stiff")
    q, rest = np.array([0.1, -0.2]), np.zeros(2)

    def stand(held=False):
        zm.set_state(mj, data, leg, q, rest)
        if held:
            data.ctrl[:] = leg.joint_forces(q, leg.inverse_dynamics(q, rest, rest))
    return mj, data, stand


def test_settle_keeps_the_best_point_not_the_last(monkeypatch):
    """A Newton step that makes the residual worse (its step turned round, stood in) is not where the
    foot is left: settle returns to the best point found, here the first guess, 0.1 mm in."""
    mj, data, stand = _standing_leg()
    stand()
    solve = np.linalg.solve
    monkeypatch.setattr(np.linalg, "solve", lambda A, b: -solve(A, b))
    first = zm.settle(mj, data, 0)
    stand()
    assert zm.settle(mj, data, 1) == first and data.qpos[1] == -1e-4 and data.qpos[2] == 0


def test_settle_stops_under_1e_9_and_gives_up_after_its_default_30_newton_steps(monkeypatch):
    """Each Newton step turned round (stood in), settle cannot converge: it gives up after its
    default 30 steps. A residual of exactly 1e-9 (MuJoCo's forward pass stood in) is not under it:
    settle goes on to a step, which finds no Jacobian to solve with and stops there."""
    mj, data, stand = _standing_leg()
    stand()
    solve, steps = np.linalg.solve, []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(np.linalg, "solve", lambda A, b: steps.append(1) or -solve(A, b))
        zm.settle(mj, data)
    assert len(steps) == 30
    forward = []
    everywhere(monkeypatch, "import_mujoco", lambda: SimpleNamespace(
        mj_forward=lambda mj, data: forward.append(1) or data.qacc.__setitem__(slice(None), 1e-9)))
    assert zm.settle(mj, data) == 1e-9 and len(forward) == 4  # the guess, the Jacobian's 2, the best point


def test_settle_brings_the_stance_foot_to_rest_in_the_ground_under_the_torques():
    """Under the controller's torques at a standing posture the foot settles into the ground (its
    residual acceleration under 1e-9, the state it is left in); no iteration leaves the first
    guess's, 0.1 mm in, which is far from rest."""
    mj, data, stand = _standing_leg()
    for iterations, settled in ((30, True), (0, False)):
        stand(held=True)
        residual = zm.settle(mj, data, iterations)
        assert residual == pytest.approx(np.abs(data.qacc[[1, 2]]).max(), rel=1e-12, abs=1e-300)
        assert (residual < 1e-9) == settled and -1e-3 < data.qpos[1] < 0
        if not settled:
            assert data.qpos[1] == pytest.approx(-1e-4, abs=1e-16) and data.qpos[2] == 0 and residual > 1e-3


def test_settle_steps_the_foot_at_most_halfway_out_of_the_ground(monkeypatch):
    """Newton's steps from the first guess (0.1 mm in) towards rest (3.8 um in, measured) are cut to
    half the foot's depth at most, so that no step lifts it out onto an unloaded contact: the depth
    halves from one forward pass to the next, never more, until it is near rest."""
    mj, data, stand = _standing_leg()
    stand(held=True)
    depth, forward = [], mujoco.mj_forward
    everywhere(monkeypatch, "import_mujoco", lambda: SimpleNamespace(
        mj_forward=lambda mj, data: depth.append(-data.qpos[1]) or forward(mj, data)))
    assert zm.settle(mj, data) < 1e-9
    ratio = np.array(depth[1:]) / depth[:-1]
    assert ratio.min() >= 0.5 - 1e-4 and depth[3] == pytest.approx(depth[0] / 2, rel=1e-12)  # the first: cut
    assert 3e-6 < depth[-1] < 5e-6


def _record(**columns):
    n = len(columns["t"])
    base = dict(cop=np.zeros(n), delta=np.zeros(n), contacts=np.full(n, 4), foot_pitch=np.zeros(n),
                foot_slip=np.zeros(n), delta_saturated=np.zeros(n, bool))
    base.update(columns)
    landing = base.pop("landing", None)
    return SimpleNamespace(**base, columns={} if landing is None else {"landing": landing})


def test_the_cop_figures_of_a_record_by_hand():
    """t = 0..9 ms by 1 ms, errors |cop - delta| of 1..10 um with one NaN: the figures of every
    sample, without LANDING_SETTLE (20 ms: here, everything after the landing at 3 ms) after a
    landing, and without CONTACT_SETTLE (2 ms) after the start and a change of contact set at 6 ms;
    foot pitch and slip their largest magnitudes."""
    t = np.arange(10) * 1e-3
    err = np.arange(1, 11) * 1e-6
    err[4] = np.nan
    r = _record(t=t, cop=0.01 + err, delta=np.full(10, 0.01), contacts=np.array([4] * 6 + [2] * 4),
                foot_pitch=np.linspace(0.1, -0.3, 10), foot_slip=np.linspace(-2e-4, 1e-4, 10))
    s = zm.cop_summary(r)
    finite = err[np.isfinite(err)]
    settled = err[[3, 5, 9]]  # after 2 ms of the start and of the change at 6 ms (both ends in)
    assert s["cop_error_max_all"] == pytest.approx(10e-6, rel=1e-9)
    assert s["cop_error_max"] == pytest.approx(10e-6, rel=1e-9)
    assert s["cop_error_rms"] == pytest.approx(np.sqrt(np.mean(finite ** 2)), rel=1e-9)
    assert s["cop_error_p99"] == pytest.approx(np.percentile(finite, 99), rel=1e-9)
    assert s["cop_error_max_settled"] == pytest.approx(10e-6, rel=1e-9)
    assert s["cop_error_rms_settled"] == pytest.approx(np.sqrt(np.mean(settled ** 2)), rel=1e-9)
    assert s["cop_error_p99_settled"] == pytest.approx(np.percentile(settled, 99), rel=1e-9)
    assert s["foot_pitch_max"] == pytest.approx(0.3) and s["foot_slip_max"] == pytest.approx(2e-4)
    assert set(s) == {"cop_error_max_all", "foot_pitch_max", "foot_slip_max"} | {
        f"cop_error_{k}{label}" for k in ("max", "rms", "p99") for label in ("", "_settled")}

    landed = np.zeros(10, bool)
    landed[3] = True
    s = zm.cop_summary(_record(t=t, cop=0.01 + err, delta=np.full(10, 0.01), landing=landed))
    assert s["cop_error_max"] == pytest.approx(3e-6) and s["cop_error_max_all"] == pytest.approx(10e-6)
    assert s["cop_error_rms"] == pytest.approx(np.sqrt(np.mean(err[:3] ** 2)), rel=1e-9)
    assert math.isnan(s["cop_error_max_settled"])  # samples 0-2 are the start's 2 ms: none is left
    assert all(math.isnan(v) for v in zm.figures.error_figures(np.array([np.nan, np.inf])))


def test_the_change_masks_mark_changes_and_windows_hold_their_ends():
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    r = _record(t=t, contacts=np.array([2, 2, 4, 4, 2]), delta_saturated=np.array([0, 1, 1, 0, 0], bool))
    assert zm.contact_changes(r).tolist() == [True, False, True, False, True]
    assert zm.saturation_changes(r).tolist() == [True, True, False, True, False]
    assert zm.after_changes(t, np.array([False, True, False, False, False]), 0.2).tolist() == [
        False, True, True, True, False]
    end = 0.5 + 1e-12  # the window's end, 1e-12 s on for the sample times' rounding: in; past it: out
    assert zm.after_changes(np.array([0.0, end, np.nextafter(end, 1.0)]), np.array([True, False, False]),
                            0.5).tolist() == [True, True, False]
    assert zm.cop_errors(_record(t=t, cop=np.arange(5.0)), np.array([1, 0, 0, 1, 0], bool)).tolist() == [1, 2, 4]


@pytest.mark.parametrize("landing", [False, True])
def test_the_cop_rows_print_the_figures_in_millimetres(landing):
    """Each figure in mm (values whose last printed digit a scale of 1001 for 1e3 would move)."""
    s = dict(cop_error_max_all=6.7891e-4, cop_error_max=5.6789e-4, cop_error_rms=3.4567e-4, cop_error_p99=4.5654e-4,
             cop_error_max_settled=3.4566e-4, cop_error_rms_settled=1.2344e-4, cop_error_p99_settled=2.3456e-4,
             foot_pitch_max=8.765e-5, foot_slip_max=9.1e-7)
    r = SimpleNamespace(summary=s, columns={"landing": None} if landing else {})
    rows = zm.summary_rows(r)
    label = " (without 20 ms after each landing)" if landing else ""
    assert rows == {"CoP - delta max, every sample [mm]": "0.6789",
                    f"CoP - delta max / RMS / p99{label} [mm]": "0.5679 / 0.3457 / 0.4565",
                    "  without 2 ms after contact changes [mm]": "0.3457 / 0.1234 / 0.2346",
                    "foot pitch max [rad]": "8.77e-05", "foot slip max [mm]": "9.10e-04"}


def test_the_cop_figure_is_the_compiled_engines_with_the_cop_on_the_zmp_panel(tmp_path, monkeypatch):
    """plot_cop: the compiled engine's figure of the run (plots.figure: its panels and labels) with
    the CoP dashed on the ZMP panel and in its legend, written through runtime/outputs.py at 100 dpi
    and closed."""
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    from zmpkit.runtime import plots, walk
    compiled = walk.simulate("articulated", steps=1)
    r = walk.Rollout("articulated", {**compiled.columns, "cop": compiled.delta + 1e-4}, None,
                     {**compiled.options, "engine": "mujoco"})
    saved, closed, close = [], [], plt.close
    monkeypatch.setattr(Figure, "savefig", lambda fig, path, **kw: saved.append((fig, path, kw)))
    monkeypatch.setattr(plt, "close", lambda fig=None: closed.append(fig) or close(fig))
    zm.plot_cop(r, tmp_path / "cop.png")
    (fig, path, kw), = saved
    # through runtime/outputs.py: saved to its temporary file beside cop.png, then renamed to it
    assert os.path.dirname(path) == str(tmp_path) and os.path.basename(path).startswith(".cop.png.")
    assert path.endswith(".png") and os.listdir(tmp_path) == ["cop.png"]
    assert kw == {"dpi": 100} and closed == [fig]
    same = plots.figure(r)
    assert [ax.get_ylabel() for ax in fig.axes] == [ax.get_ylabel() for ax in same.axes]
    assert fig._suptitle.get_text() == same._suptitle.get_text()
    zmp = fig.axes[2]
    lines = {line.get_label(): line for line in zmp.get_lines()}
    cop = lines["CoP measured (MuJoCo contact forces)"]
    np.testing.assert_allclose(cop.get_xydata(), np.column_stack([r.t, r.cop * 1e3]))
    assert cop.get_linestyle() == "--" and cop.get_linewidth() == 0.8
    assert [t.get_text() for t in zmp.get_legend().get_texts()] == [
        *[t.get_text() for t in same.axes[2].get_legend().get_texts()], "CoP measured (MuJoCo contact forces)"]
    assert zmp.get_legend()._loc == 2
    assert tuple(fig.get_size_inches()) == tuple(same.get_size_inches())
    plt.close(same)


def _chain(name):
    return runtime.manifest()["models"][name]["mjcf"]


@pytest.mark.parametrize("name", EXPORTED)
def test_the_mjcf_is_indented_by_its_nesting_and_holds_nothing_but_elements(name):
    """Two spaces per level of nesting on every line (the file is for reading: export-mjcf), no
    text outside the elements, and an <equality> only where there are share slides to hold."""
    text = zm.model(name, damping=[0.1] * len(_chain(name)["joints"]))
    root = ET.fromstring(text)
    for element in root.iter():
        assert not (element.text or "").strip() and not (element.tail or "").strip(), element.tag
    assert (root.find("equality") is None) == (not _chain(name)["couplings"])
    depth = 0
    for line in text.splitlines():
        stripped = line.lstrip(" ")
        closing = stripped.startswith("</")
        depth -= closing
        assert line == "  " * depth + stripped, (depth, line)
        opens = stripped.startswith("<") and not (closing or stripped.startswith("<!--") or stripped.endswith("/>"))
        depth += opens
    assert depth == 0 and text.endswith("</mujoco>\n")


@pytest.mark.parametrize("name", EXPORTED)
def test_the_mjcf_bodies_are_named_by_segment_and_lie_in_the_plane(name):
    """The bodies: foot, then per segment k link{k} (at its joint), its share bodies, end{k} (at its
    end), a biped's swing_foot last. At any state every body, site and joint axis stays in MuJoCo's
    x-z plane (gravity along -z); each link's capsule (seen, not colliding) runs from link{k} to
    end{k}."""
    mj, data, leg = zm.compile_model(name, base="stance")
    chain = _chain(name)
    expected = ["world", "foot"]
    for k, _ in enumerate(chain["segments"]):
        expected += [f"link{k}"] + [c["name"] for c in chain["couplings"] if c["segment"] == k] + [f"end{k}"]
    expected += ["swing_foot"] if name.endswith("biped") else []
    assert [mj.body(i).name for i in range(mj.nbody)] == expected
    assert mj.opt.gravity.tolist() == [0.0, 0.0, -leg.parameters.get("g", 9.81)]
    rng = np.random.default_rng(4)
    capsules = [g for g in range(mj.ngeom) if mj.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE]
    assert len(capsules) == sum(not s["slide"] for s in chain["segments"])
    for _ in range(3):
        zm.set_state(mj, data, leg, *_posture(name, rng))
        hinges = mj.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
        assert np.abs(data.xpos[:, 1]).max() == 0 and np.abs(data.site_xpos[:, 1]).max() == 0
        assert np.abs(data.xanchor[:, 1]).max() == 0 and np.abs(np.abs(data.xaxis[hinges, 1]) - 1).max() == 0
        for g in capsules:
            k = int(mj.body(mj.geom_bodyid[g]).name[len("link"):])
            start, end = data.xpos[mj.body(f"link{k}").id], data.xpos[mj.body(f"end{k}").id]
            assert np.abs(data.geom_xpos[g] - (start + end) / 2).max() < 1e-15
            assert mj.geom_size[g][1] == pytest.approx(np.linalg.norm(end - start) / 2, abs=1e-15)
            assert (mj.geom_contype[g], mj.geom_conaffinity[g], mj.geom_group[g]) == (0, 0, 1)


def test_the_share_slides_are_held_at_their_ratio_of_the_segments_slide():
    """The prismatic biped's mid-leg bodies ride slides of their own, each held by an equality at
    the manifest's ratio of its segment's slide, as stiff as the contact: under random joint forces
    for 50 ms, the legs' slides moving by decimetres, they stay there within 0.1 mm (measured 5 um)."""
    mj, data, leg = zm.compile_model("prismatic_biped", base="stance")
    couplings = _chain("prismatic_biped")["couplings"]
    assert mj.neq == len(couplings) == 2
    for i, c in enumerate(couplings):
        assert mj.eq_type[i] == mujoco.mjtEq.mjEQ_JOINT
        assert (mj.eq_obj1id[i], mj.eq_obj2id[i]) == (mj.joint(c["name"]).id, mj.joint(c["joint"]).id)
        assert mj.eq_data[i][:5].tolist() == [0.0, c["ratio"], 0.0, 0.0, 0.0]
        assert mj.eq_solref[i].tolist() == list(zm.CONTACT["solref"])
    zm.set_state(mj, data, leg, np.array([0.3, 0.5, -0.3, 0.4]), np.zeros(4))
    rng = np.random.default_rng(5)
    for _ in range(200):
        data.ctrl[:] = rng.uniform(-5, 5, mj.nu)
        mujoco.mj_step(mj, data)
    for c in couplings:
        share, slide = data.qpos[mj.joint(c["name"]).qposadr[0]], data.qpos[mj.joint(c["joint"]).qposadr[0]]
        assert abs(share - c["ratio"] * slide) < 1e-4 and abs(slide - 0.5) > 0.1  # the legs moved


def test_the_mjcf_takes_its_sole_joint_friction_and_filler_masses_as_given():
    """The soles span [heel, toe] as given (the stance and the swing sole), SOLE_THICKNESS thick;
    a joint may have both damping and Coulomb friction; a link with no declared mass weighs
    link_mass (default LINK_MASS for a leg, FILLER_MASS for a biped), a share body too when its
    mass is set to 0."""
    mj = mujoco.MjModel.from_xml_string(zm.model("articulated_biped", base="stance", heel=-0.02, toe=0.07))
    for sole in ("sole", "swing_sole"):
        assert mj.geom_size[mj.geom(sole).id].tolist() == pytest.approx([0.045, zm.SOLE_HALF_WIDTH, 0.005])
        assert mj.geom_pos[mj.geom(sole).id][0] == pytest.approx(0.025)
    text = zm.model("articulated", base="stance", damping=[0.1, 0.0], frictionloss=[0.3, 0.0])
    assert ET.fromstring(text).find(".//joint[@name='hinge0']").attrib == dict(
        name="hinge0", type="hinge", axis="0 1 0", damping="0.1", frictionloss="0.3")
    assert mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance")).body("link0").mass[0] == zm.LINK_MASS
    assert mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance", link_mass=0.002)).body("link0").mass[0] == 0.002
    biped = mujoco.MjModel.from_xml_string(zm.model("prismatic_biped", base="stance"))
    assert biped.body("link0").mass[0] == zm.FILLER_MASS and biped.body("share0_0").mass[0] == 0.16
    light = mujoco.MjModel.from_xml_string(zm.model("prismatic_biped", base="stance", m_leg=0.0, link_mass=0.002))
    assert light.body("share0_0").mass[0] == 0.002 and light.body("link0").mass[0] == 0.002


@pytest.mark.parametrize("options, says", [
    (dict(link_mass=-1), "option 'link_mass' = -1 is out of range (expected > 0 and <= 1)"),
    (dict(link_mass=0), "option 'link_mass' = 0 is out of range (expected > 0 and <= 1)"),
    (dict(link_mass=1.5), "option 'link_mass' = 1.5 is out of range (expected > 0 and <= 1)"),
    (dict(foot_mass=-1), "option 'foot_mass' = -1 is out of range (expected > 0 and <= 1)"),
    (dict(timestep=0), "option 'timestep' = 0 is out of range (expected > 0 and <= 1)"),
    (dict(heel=0.05, toe=0.01), "option 'heel' (0.05) must be less than option 'toe' (0.01)"),
    (dict(heel=0.01, toe=0.01), "option 'heel' (0.01) must be less than option 'toe' (0.01)"),
    (dict(heel=-1.5), "option 'heel' = -1.5 is out of range (expected >= -1 and <= 1)"),
    (dict(toe=1.5), "option 'toe' = 1.5 is out of range (expected >= -1 and <= 1)"),
    (dict(heel=True), "option 'heel' must be a real number, got bool"),
    # issue 35 #11: each contact and joint option against MuJoCo's range, the repros first
    (dict(damping=[-5, 0]), "option 'damping' must be 2 numbers >= 0, got [-5, 0]"),
    (dict(solref=(math.nan, 1)), "option 'solref' must be 2 finite real numbers, got (nan, 1)"),
    (dict(noslip_iterations=-1), "option 'noslip_iterations' must be a whole number from 0 to 2147483647, got -1"),
    (dict(friction=-1.0), "option 'friction' = -1 is out of range (expected >= 1e-05)"),
    (dict(friction=0.0), "option 'friction' = 0 is out of range (expected >= 1e-05)"),  # MuJoCo would run 1e-5
    (dict(friction=math.inf), "option 'friction' = inf is out of range (expected >= 1e-05)"),
    (dict(damping=[1.0, 2.0, 3.0]), "option 'damping' must be 2 finite real numbers, got [1.0, 2.0, 3.0]"),
    (dict(damping=[]), "option 'damping' must be 2 finite real numbers, got []"),
    (dict(frictionloss=[0.1, -1e-9]), "option 'frictionloss' must be 2 numbers >= 0, got [0.1, -1e-09]"),
    (dict(frictionloss="12"), "option 'frictionloss' must be 2 real numbers, got '12'"),
    (dict(damping=[True, 0.0]), "option 'damping' must be 2 real numbers, got [True, 0.0]"),
    (dict(solref=0.002), "option 'solref' must be 2 real numbers, got 0.002"),
    (dict(solref=(0.002, 1.0, 3.0)), "option 'solref' must be 2 finite real numbers, got (0.002, 1.0, 3.0)"),
    (dict(solref=(0.002, -1.0)), "option 'solref' must be (timeconst, dampratio) both > 0 or (-stiffness, -damping) "
                                 "both < 0, got (0.002, -1.0)"),
    (dict(solref=(0.0, 1.0)), "option 'solref' must be (timeconst, dampratio) both > 0 or (-stiffness, -damping) "
                              "both < 0, got (0.0, 1.0)"),
    (dict(solref=(-100.0, 0.0)), "option 'solref' must be (timeconst, dampratio) both > 0 or (-stiffness, -damping) "
                                 "both < 0, got (-100.0, 0.0)"),
    (dict(solimp=(0.99, 0.999)), "option 'solimp' must be 3 finite real numbers, got (0.99, 0.999)"),
    (dict(solimp=(0.0, 0.999, 1e-6)), "option 'solimp dmin' = 0 is out of range (expected >= 0.0001 and <= 0.9999)"),
    (dict(solimp=(0.99, 1.0, 1e-6)), "option 'solimp dmax' = 1 is out of range (expected >= 0.99 and <= 0.9999)"),
    (dict(solimp=(0.99, 0.9, 1e-6)), "option 'solimp dmax' = 0.9 is out of range (expected >= 0.99 and <= 0.9999)"),
    (dict(solimp=(0.9, 0.95, 0.0)), "option 'solimp width' = 0 is out of range (expected > 0)"),
    (dict(solimp=(0.9, 0.95, 1e-3, 1.0, 2.0)),
     "option 'solimp midpoint' = 1 is out of range (expected >= 0.0001 and <= 0.9999)"),
    (dict(solimp=(0.9, 0.95, 1e-3, 0.5, 0.5)), "option 'solimp power' = 0.5 is out of range (expected >= 1)"),
    (dict(noslip_iterations=2.0), "option 'noslip_iterations' must be a whole number from 0 to 2147483647, got 2.0"),
    (dict(noslip_iterations=2 ** 31), "option 'noslip_iterations' must be a whole number from 0 to 2147483647, "
                                      "got 2147483648"),
])
def test_bad_mjcf_options_are_one_line_naming_them(options, says):
    with pytest.raises((ValueError, TypeError)) as error:
        zm.model("articulated", **options)
    assert str(error.value) == says


def test_the_contact_limits_are_mujocos_own():
    """MuJoCo clamps solimp's dmin, dmax and midpoint to [mjMINIMP, mjMAXIMP] and raises friction to
    mjMINMU: the export refuses what lies outside at MuJoCo's own figures."""
    assert (zm.MIN_IMPEDANCE, zm.MAX_IMPEDANCE, zm.MIN_FRICTION) == (mujoco.mjMINIMP, mujoco.mjMAXIMP, mujoco.mjMINMU)


def test_the_contact_and_joint_options_at_their_bounds_reach_mujoco_as_given():
    """Each option at the edge of its range builds, and MuJoCo's model holds the value given: the
    direct form of solref, a five-value solimp at its bounds, the least friction, no noslip, and
    one damping for every joint (a number, or a list of one: the runtime's viscous, and the CLI's)."""
    solimp = (zm.MIN_IMPEDANCE, zm.MIN_IMPEDANCE, 1e-300, zm.MAX_IMPEDANCE, 1.0)
    mj = mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance", solref=(-1e4, -10), solimp=solimp,
                                                 friction=zm.MIN_FRICTION, noslip_iterations=0, damping=0.5,
                                                 frictionloss=[0.25]))
    sole = mj.geom("sole").id
    assert mj.geom_solref[sole].tolist() == [-1e4, -10.0] and mj.geom_solimp[sole].tolist() == list(solimp)
    assert mj.geom_friction[sole][0] == zm.MIN_FRICTION and mj.opt.noslip_iterations == 0
    dofs = [mj.joint(j).dofadr[0] for j in ("hinge0", "hinge1")]
    assert mj.dof_damping[dofs].tolist() == [0.5, 0.5] and mj.dof_frictionloss[dofs].tolist() == [0.25, 0.25]
    mj = mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance", solimp=np.array([0.9, 0.9, 1e-3]),
                                                 noslip_iterations=np.int64(3)))
    assert mj.geom_solimp[sole].tolist() == [0.9, 0.9, 1e-3, *zm.SOLIMP_TAIL] and mj.opt.noslip_iterations == 3


def test_the_sole_reaches_its_bounds_and_a_model_without_one_needs_heel_and_toe(monkeypatch):
    """heel and toe may be -1 and 1 m (the bounds are inclusive), given as integers; a model whose
    gait declares no sole exports only with both given, and says which it lacks."""
    wide = mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance", heel=-1, toe=1))
    assert wide.geom("sole").size[0] == 1.0
    entry, shipped = copy.deepcopy(zm.catalog.model_entry("articulated")), zm.model("articulated", base="stance")
    assert (entry["gait"]["heel"], entry["gait"]["toe"]) == (-0.03, 0.05)
    for key in ("heel", "toe"):
        soleless = copy.deepcopy(entry)
        del soleless["gait"][key]
        everywhere(monkeypatch, "model_entry", lambda _, e=soleless: e)
        with pytest.raises(ValueError) as error:
            zm.model("articulated", base="stance")
        assert str(error.value) == f"{key!r}: the model declares no sole; give heel and toe"
        assert zm.model("articulated", base="stance", heel=-0.03, toe=0.05) == shipped


def test_a_biped_that_declares_its_feet_refuses_foot_mass():
    with pytest.raises(ValueError) as error:
        zm.model("prismatic_biped", foot_mass=0.02)
    assert str(error.value) == ("option 'foot_mass': prismatic_biped declares its feet's mass, a parameter of the "
                                "model: set that")


class _Geometry:
    """The bound model ``leg`` with its mjcf_geometry replaced by ``values`` (the rest, its joint map and
    kinematics for the keyframe's stance, its own)."""

    def __init__(self, leg, values):
        self._leg, self._values = leg, values

    def mjcf_geometry(self):
        return self._values

    def __getattr__(self, key):
        return getattr(self._leg, key)


def _declared(monkeypatch, name, change_chain, change_geometry, walks=True):
    """model(name)'s inputs changed as a declaration could have them: its manifest chain
    (``change_chain(chain)``, in place) and its mjcf_geometry (``change_geometry(values)``);
    ``walks=False``: a declaration without a walking rollout, hence without a keyframe."""
    entry = copy.deepcopy(zm.catalog.model_entry(name))
    change_chain(entry["mjcf"])
    if not walks:
        entry["rollout"] = None
    leg = runtime.load(name)
    values = change_geometry([np.atleast_1d(v).copy() for v in leg.mjcf_geometry()])
    everywhere(monkeypatch, "model_entry", lambda _: entry)
    everywhere(monkeypatch, "load", lambda *_, **__: _Geometry(leg, values))


@pytest.mark.parametrize("name, turns", [("articulated_biped", [0.0, 0.3, 0.0, -0.1]), ("prismatic_biped", [0.2, 0.0])])
def test_the_swing_foot_is_level_with_every_joint_at_zero_whatever_the_segments_tilts(name, turns, monkeypatch):
    """The shipped bipeds' segments turn by pi in all (a swing foot turned by -pi or +pi is the same);
    with their fixed tilts turned by ``turns`` too, the swing foot is still level at qpos = 0."""
    _declared(monkeypatch, name, lambda c: None, lambda v: [v[0] + turns, *v[1:]])
    mj = mujoco.MjModel.from_xml_string(zm.model(name, base="stance"))
    data = mujoco.MjData(mj)
    mujoco.mj_forward(mj, data)
    tilted = data.xmat[mj.body("link1").id].reshape(3, 3)
    assert np.abs(tilted - np.eye(3)).max() > 0.1  # the turns took effect
    assert np.abs(data.xmat[mj.body("swing_foot").id] - np.eye(3).ravel()).max() < 1e-12


def test_the_export_does_not_depend_on_where_the_foot_is_declared(monkeypatch):
    """The prismatic biped with its swing foot declared first instead of last (each body's mass,
    inertia, offset and tilt moved with it): the same MJCF, every other body still in its frame."""
    text = zm.model("prismatic_biped")
    order = [3, 0, 1, 2]

    def chain(c):
        c["bodies"], c["foot"] = [c["bodies"][k] for k in order], 0

    def geometry(v):
        offset = v[4].reshape(-1, 2)[order].ravel()
        return [v[0], v[1], v[2][order], v[3][order], offset, v[5][order], v[6], v[7]]

    _declared(monkeypatch, "prismatic_biped", chain, geometry)
    assert zm.model("prismatic_biped") == text


def test_a_segment_without_a_hinge_carries_its_bodies_without_a_joint(monkeypatch):
    """The articulated leg as if its first segment were rigid on the foot and the trunk fixed in it
    (frame 0, no joint there): link0 gets the trunk's inertia and no joint, MuJoCo welds it to the
    foot; a massless body there weighs nothing (it does not move, so MuJoCo takes it). (Declared
    without a walking rollout: one joint for two coordinates has no stance to key.)"""
    def chain(c):
        c["segments"][0]["hinge"], c["joints"], c["bodies"][0]["frame"] = False, ["hinge1"], 0

    _declared(monkeypatch, "articulated", chain, lambda v: v, walks=False)
    mj = mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance"))
    link0 = mj.body("link0")
    assert mj.nkey == 0  # declared without a walking rollout: no start, no keyframe
    assert link0.jntnum[0] == 0 and link0.mass[0] == 1.54 and mj.body_ipos[link0.id].tolist() == [0.0, 0.0, 0.138]
    assert mj.body("link1").mass[0] == zm.LINK_MASS and mj.nu == 1
    _declared(monkeypatch, "articulated", chain, lambda v: [*v[:2], 0.25 * v[2], *v[3:]], walks=False)  # under 1 kg too
    assert mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance")).body("link0").mass[0] == 0.385
    _declared(monkeypatch, "articulated", chain, lambda v: [*v[:2], 0 * v[2], *v[3:]], walks=False)
    assert mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance")).body("link0").mass[0] == 0.0


def test_the_closed_loop_is_the_one_driver_for_every_walking_model_and_hears_mujocos_warnings_only_while_it_runs(
        monkeypatch):
    """zm.simulate runs the one driver, walk_in_mujoco (name, entry, the list MuJoCo's warnings go to,
    the options), for a leg and a biped alike; refuses in one line a model whose compiled controller
    does not read the joints' state (no rollout, or the point mass's step of x, y, vx, vy); and puts
    back the warning handler it found."""
    def stood_in(name, entry, warned, **options):
        m = mujoco.MjModel.from_xml_string(
            '<mujoco><worldbody><body><joint type="slide"/><geom size="0.1"/></body></worldbody></mujoco>')
        d = mujoco.MjData(m)
        d.qvel[0] = np.nan
        mujoco.mj_step(m, d)  # MuJoCo warns: unstable
        return name, entry, list(warned), options
    everywhere(monkeypatch, "walk_in_mujoco", stood_in)
    previous = []
    mujoco.set_mju_user_warning(previous.append)
    try:
        name, entry, warned, options = zm.simulate("prismatic", v_ref=0.1)
        assert (name, entry, options) == ("prismatic", zm.catalog.model_entry("prismatic"), {"v_ref": 0.1})
        assert [w.split(".")[0] for w in warned] == ["Nan, Inf or huge value in QVEL at DOF 0"]
        assert zm.simulate("articulated_biped")[0] == "articulated_biped"
        assert mujoco.get_mju_user_warning() == previous.append and previous == []
    finally:
        mujoco.set_mju_user_warning(None)
    assert zm.simulate()[0] == "articulated"  # the default model
    point_mass = runtime.manifest()["models"]["point_mass"]["rollout"]
    for rollout in (None, point_mass):
        entry = dict(copy.deepcopy(zm.catalog.model_entry("articulated")), rollout=rollout)
        everywhere(monkeypatch, "model_entry", lambda _, e=entry: e)
        with pytest.raises(ValueError) as error:
            zm.simulate("articulated")
        assert str(error.value) == ("model 'articulated': the MuJoCo closed loop runs the walking models' "
                                    "controllers; articulated has none compiled")


def _foot_and_sole(mj, foot="foot", sole="sole"):
    body, geom = mj.body(foot).id, mj.geom(sole).id
    return (mj.body_mass[body], mj.body_ipos[body].tolist(), mj.body_inertia[body].tolist(),
            mj.geom_pos[geom].tolist(), mj.geom_bodyid[geom] == body, mj.geom_contype[geom], mj.geom_conaffinity[geom])


def test_the_foot_is_a_sole_box_under_the_ankle_weighing_at_its_centre_or_as_declared_at_the_ankle(monkeypatch):
    """A leg's foot: foot_mass (default FOOT_MASS) at the centre of the sole box, which spans
    [heel, toe] SOLE_THICKNESS thick with its bottom the ankle height h below the ankle, with the
    box's moment about y, m (length^2 + thickness^2) / 12, in all three axes (at least INERTIA_FLOOR);
    the soles collide with the floor only (contype 2, conaffinity 1). A biped's declared feet weigh
    their parameter at the ankle."""
    t = zm.SOLE_THICKNESS
    box = lambda m: [max(m * (0.08 ** 2 + t ** 2) / 12, zm.INERTIA_FLOOR)] * 3  # noqa: E731
    for kw, m in ((dict(foot_mass=0.05), 0.05), ({}, zm.FOOT_MASS), (dict(foot_mass=1e-9), 1e-9)):
        mass, com, inertia, centre, on_foot, contype, conaffinity = _foot_and_sole(
            mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance", heel=-0.03, toe=0.05, **kw)))
        assert (mass, on_foot, contype, conaffinity) == (pytest.approx(m, rel=1e-15), True, 2, 1)
        assert com == centre == pytest.approx([0.01, 0.0, t / 2], abs=1e-15)
        assert inertia == pytest.approx(box(m), rel=1e-12)
    assert box(1e-9)[0] == zm.INERTIA_FLOOR
    mj = mujoco.MjModel.from_xml_string(zm.model("prismatic_biped", base="stance", m_foot=0.004))
    for foot, sole in (("foot", "sole"), ("swing_foot", "swing_sole")):
        mass, com, inertia, centre, on_foot, contype, conaffinity = _foot_and_sole(mj, foot, sole)
        assert (mass, com, on_foot, contype, conaffinity) == (pytest.approx(0.004, rel=1e-15), [0.0, 0.0, 0.0], True, 2, 1)
        assert centre == pytest.approx([0.01, 0.0, t / 2], abs=1e-15) and inertia == pytest.approx(box(0.004), rel=1e-12)
    _declared(monkeypatch, "articulated", lambda chain: None, lambda v: [*v[:6], v[6] + 0.02, *v[7:]])
    mass, com, inertia, centre, *_ = _foot_and_sole(mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance")))
    assert com == centre == pytest.approx([0.01, 0.0, -0.02 + t / 2], abs=1e-15)


def test_without_mujoco_the_export_names_the_extra_to_install(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    with pytest.raises(ImportError) as error:
        zm.engine.import_mujoco()
    assert str(error.value) == "zmpkit's MuJoCo export needs the mujoco extra: pip install 'zmpkit[mujoco]'"
    assert error.value.__cause__ is None and error.value.__suppress_context__


@pytest.mark.parametrize("warned, unstable", [
    ([], False),
    (["Too many contacts. Time = 0.1000."], False),
    (["Nan, Inf or huge value in QACC at DOF 3. The simulation is unstable. Time = 0.1000."], True),
    (["Too many contacts.", "The simulation is UNSTABLE"], True),
    (["NaN in qpos"], True),
])
def test_a_warning_of_an_unstable_or_nan_simulation_ends_the_run(warned, unstable):
    assert zm.engine.unstable(warned) is unstable


def test_the_export_options_are_taken_out_of_the_walks_options():
    options = dict(link_mass=1, foot_mass=2, solref=3, solimp=4, noslip_iterations=5, friction=6, v_ref=0.1)
    assert zm.inputs.export_options(options) == dict(link_mass=1, foot_mass=2, solref=3, solimp=4, noslip_iterations=5,
                                               friction=6)
    assert options == {"v_ref": 0.1} and zm.inputs.export_options(options) == {}


def test_an_unknown_model_is_named_with_the_known_ones():
    with pytest.raises(ValueError) as error:
        zm.model("nope")
    assert str(error.value) == f"unknown model 'nope'; known models: {', '.join(sorted(runtime.models()))}"
    assert zm.catalog.model_entry("articulated") == runtime.manifest()["models"]["articulated"]


def test_runtime_mujoco_loads_on_first_use(monkeypatch):
    """``zmpkit.runtime.mujoco`` with the submodule not yet imported goes through the package's
    __getattr__ (which must not import the mujoco package itself)."""
    monkeypatch.delitem(sys.modules, "zmpkit.runtime.mujoco", raising=False)
    monkeypatch.delattr(runtime, "mujoco", raising=False)
    module = runtime.mujoco
    assert module.__name__ == "zmpkit.runtime.mujoco" and callable(module.model)
    with pytest.raises(AttributeError, match="module 'zmpkit.runtime' has no attribute 'mujocoo'"):
        runtime.mujocoo  # noqa: B018
