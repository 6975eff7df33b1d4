"""A textbook LIPM walking controller on zmpkit's MuJoCo robot plant: the baseline of the robust-walking
issue (32), written from its papers, driving the same floating plant through the same joint interface
as zmpkit's controller (the driver's ``controller_step`` hook), with no zmpkit ZMP law.

- Footsteps from the model's manifest gait: one ``step_length`` a step, a step lasting
  T_s = step_length / v_ref (the gait's mean speed), the first from the robot's start (at rest, the
  swing foot a step behind); each step re-timed at the touchdown the plant measures.
- The ZMP reference: within each stance sole a ramp from its heel side to its toe side (ZMP_RAMP, the
  share of the sole [heel, toe]; the first step's from the CoM at the start), jumping to the next sole
  at the exchange (the plant exchanges support at once: its double support is a few samples).
- Kajita et al. 2003, "Biped walking pattern generation by using preview control of zero-moment
  point" (ICRA): the cart-table model (eqs 4-5: x = (c, c', c''), jerk the input, p = c - z_c/g c''),
  the preview servo of its eqs 8-9 (Katayama's augmented form: the ZMP error's sum, the state, the
  reference N samples ahead), Q_e = 1, R = 1e-6 and a 1.6 s horizon as in the paper, at its 5 ms
  period (PATTERN_PERIOD), the Riccati equation by scipy's solve_discrete_are; z_c the CoM's height
  at the start (the trunk at the gait's y_ref, the leg masses where the declared bodies put them).
- Englsberger, Ott, Albu-Schaeffer 2015, "Three-dimensional bipedal walking control based on divergent
  component of motion" (IEEE T-RO 31(2)), eqs 9-10 (also Takenaka et al. 2009; Morisawa et al. 2012):
  the DCM xi = c + c'/omega, omega = sqrt(g / z_c), of the CoM measured (from the measured joints
  through the declared bodies, :class:`BodyCoM`), the commanded ZMP
  p = p_ref + (1 + K_DCM / omega) (xi - xi_ref), so that the DCM's error decays at K_DCM; p saturated
  to the stance sole narrowed by the walk's margin (the commanded ZMP, the record's ``delta``), then
  the LIPM's CoM acceleration c'' = omega^2 (c - p) (eq 4 of Kajita).
- The joint interface, as in Caron's lipm_walking_controller (the stabiliser's CoM acceleration to a
  whole-body task, the swing foot to its own): the joint accelerations that give the commanded CoM
  acceleration, the trunk's height held at y_ref and the swing foot its path (a minimum-jerk stride,
  ``clearance`` high, ending ``sink`` into the ground), through the CoM's, the trunk's and the swing
  foot's Jacobians; the posture's joint PD (JOINT_OMEGA, critically damped: about the inverse
  kinematics of the trunk at y_ref over its measured x and the swing foot on its path, the rollout's
  compiled Newton) added to them; the torques the bound model's inverse_dynamics (gravity, Coriolis and
  inertia of every declared body). The plant applies them as it applies zmpkit's (runtime/mujoco/plants.py).

    python benchmarks/lipm_baseline.py [--model articulated_biped] [--steps 20] [--margin 0.001]

prints, for the LIPM baseline and zmpkit's mass-aware controller on the same plant (floating base,
the stiff contact, the Python loop, 0.25 ms, the true state): steps walked, the event, CoP - delta in
mm (RMS / p99 / max outside 20 ms after each landing; delta each controller's commanded ZMP) and the
stance foot's largest pitch.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.linalg import solve_discrete_are

from zmpkit import runtime
from zmpkit.runtime import _zmpkit
from zmpkit.runtime.controller import Controller
from zmpkit.runtime.rollout_options import narrowed_sole

sys.path.insert(0, str(Path(__file__).resolve().parent))  # walk_row, beside this script wherever it is loaded from
from walk_row import ending, millimetres  # noqa: E402

PATTERN_PERIOD = 5e-3  # s: Kajita 2003's preview period
PREVIEW = 1.6  # s: its horizon
Q_ERROR, R_JERK = 1.0, 1e-6  # its weights on the ZMP error and the jerk
K_DCM = 10.0  # 1/s: the DCM error's decay rate (p = p_ref + (1 + K_DCM / omega) (xi - xi_ref))
JOINT_OMEGA = 20.0  # rad/s: the posture's joint PD, critically damped (Kp = omega^2, Kd = 2 omega)
HEIGHT_OMEGA = 20.0  # rad/s: the trunk's height held at y_ref (critically damped)
ZMP_RAMP = (0.25, 0.75)  # the ZMP's path across a stance sole: from this share of [heel, toe] to this
OUTPUTS = ("tau", "delta", "sigma", "foot_ref")  # the compiled step's ports, in its order


def cart_table(T, z_c, g):
    """(A, b, c) of Kajita 2003 eq 5 at period T: x(k+1) = A x(k) + b u(k), p(k) = c x(k)."""
    A = np.array([[1.0, T, T * T / 2], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    return A, np.array([T ** 3 / 6, T * T / 2, T]), np.array([1.0, 0.0, -z_c / g])


class PreviewControl:
    """Kajita 2003 eq 9: u(k) = -G_i sum e(i) - G_x x(k) - sum_{j=1..N} G_p(j) p_ref(k + j), from the
    augmented (the ZMP error's sum and the state's increment) Riccati solution (Katayama et al. 1985)."""

    def __init__(self, z_c, g, T=PATTERN_PERIOD, horizon=PREVIEW, q_e=Q_ERROR, r=R_JERK):
        A, b, c = cart_table(T, z_c, g)
        self.A, self.b, self.c, self.T = A, b, c, T
        self.N = int(round(horizon / T))
        At = np.block([[np.ones((1, 1)), (c @ A)[None]], [np.zeros((3, 1)), A]])
        bt = np.concatenate([[c @ b], b])[:, None]
        Q = np.zeros((4, 4))
        Q[0, 0] = q_e
        P = solve_discrete_are(At, bt, Q, np.array([[r]]))
        gain = 1.0 / (r + float((bt.T @ P @ bt)[0, 0]))
        K = gain * (bt.T @ P @ At)[0]
        self.G_i, self.G_x = K[0], K[1:]
        closed = At - bt @ K[None]
        X = -closed.T @ P @ np.array([1.0, 0, 0, 0])
        self.G_p = np.empty(self.N)
        self.G_p[0] = -self.G_i
        for j in range(1, self.N):
            self.G_p[j] = gain * float(bt[:, 0] @ X)
            X = closed.T @ X

    def start(self, c0):
        """The cart at rest at c0, no error summed."""
        self.x, self.summed = np.array([c0, 0.0, 0.0]), 0.0

    def advance(self, ahead):
        """One period: ``ahead`` the references p_ref(k .. k + N); returns the jerk u(k) and steps x."""
        self.summed += self.c @ self.x - ahead[0]
        u = -self.G_i * self.summed - self.G_x @ self.x - self.G_p @ ahead[1:]
        self.u, self.x = u, self.A @ self.x + self.b * u
        return u

    def at(self, x, u, tau):
        """The cart's state tau after a period's start x under the jerk u (the same constant-jerk motion)."""
        A, b, _ = cart_table(tau, 0.0, 1.0)
        return A @ x + b * u


class BodyCoM:
    """The centre of mass of the declared bodies (the manifest's ``mjcf.bodies`` on its segments, their
    masses and offsets NAME_mjcf_geometry's) in the stance ankle's frame (x forward, y up), and its
    Jacobian over the coordinates, from the joint values NAME_joint_map gives (planar forward
    kinematics as the MJCF export builds its bodies: a hinge turns z towards +x)."""

    def __init__(self, model):
        chain = runtime.model_entries()[model.name]["mjcf"]
        angle, length, mass, _inertia, offset, _tilt, _h, _g = (np.atleast_1d(v) for v in model.mjcf_geometry())
        self.model, self.segments, self.couplings = model, chain["segments"], chain["couplings"]
        self.angle, self.length = angle.astype(float), length.astype(float)
        self.joint = {name: k for k, name in enumerate(chain["joints"])}
        bodies = [(b["frame"], float(mass[k]), offset[2 * k:2 * k + 2].astype(float))
                  for k, b in enumerate(chain["bodies"])]
        self.bodies = [b for b in bodies if b[1] > 0]
        self.mass = sum(b[1] for b in self.bodies)

    def frames(self, s):
        """Every frame's (origin, turn, [(joint, pivot or None, direction)]): the hinges and slides it rides."""
        out, at, turn, upstream, joints = {}, np.zeros(2), 0.0, [], iter(range(len(s)))
        for k, seg in enumerate(self.segments):
            if seg["hinge"]:
                j = next(joints)
                turn += self.angle[k] + s[j]
                upstream = upstream + [(j, at.copy(), None)]
            else:
                turn += self.angle[k]
            out[2 * k] = (at.copy(), turn, list(upstream))
            along = np.array([math.sin(turn), math.cos(turn)])
            extent = self.length[k]
            if seg["slide"]:
                j = next(joints)
                extent += s[j]
                rider = upstream + [(j, None, along)]
                for c, share in enumerate(self.couplings):  # a body at a share of this segment's slide
                    if share["segment"] == k:
                        out[2 * len(self.segments) + c] = (at + share["ratio"] * s[j] * along, turn,
                                                           upstream + [(j, None, share["ratio"] * along)])
                upstream = rider
            at = at + extent * along
            out[2 * k + 1] = (at.copy(), turn, list(upstream))
        return out

    def __call__(self, q):
        """(CoM (x, y), its Jacobian 2 x n over q) at q."""
        q = np.asarray(q, float)
        n = len(q)
        s = np.asarray(self.model.joint_map(q), float)
        frames = self.frames(s)
        com, ds = np.zeros(2), np.zeros((2, n))
        for frame, m, (ox, oz) in self.bodies:
            origin, turn, upstream = frames[frame]
            cos, sin = math.cos(turn), math.sin(turn)
            point = origin + np.array([ox * cos + oz * sin, -ox * sin + oz * cos])
            com += m * point
            for j, pivot, direction in upstream:
                r = None if pivot is None else point - pivot
                ds[:, j] += m * (direction if pivot is None else np.array([r[1], -r[0]]))
        S = np.asarray(self.model.joint_jacobian(q), float).reshape(n, n)
        return com / self.mass, ds @ S / self.mass


def minimum_jerk(phase):
    """(s, s', s'') of the quintic 10 x^3 - 15 x^4 + 6 x^5 at ``phase`` in [0, 1] (held past 1)."""
    x = min(max(phase, 0.0), 1.0)
    moving = 0.0 <= phase <= 1.0
    return (10 * x ** 3 - 15 * x ** 4 + 6 * x ** 5, moving * (30 * x ** 2 - 60 * x ** 3 + 30 * x ** 4),
            moving * (60 * x - 180 * x ** 2 + 120 * x ** 3))


class LipmController:
    """Kajita's preview control with Englsberger's DCM stabiliser, built as the driver builds the
    compiled step's Controller (``make(name, **options)``, the walk's checked options) and with its
    face: ``start``, ``begin(foot, rear, x_start)``, the call (q, dq, t) -> (event, tau, delta, sigma,
    foot_ref) and ``state_events`` (the rollout's own check of the state, which reads no law)."""

    output_names = OUTPUTS

    def __init__(self, name, **options):
        self.checks = Controller(name, **options)  # the rollout's state check only (state_events)
        self.opts = o = self.checks.options
        self.model = runtime.load(name, **o["params"])
        self.n = len(self.model.coordinates)
        self.com = BodyCoM(self.model)
        self.g = self.model.parameters["g"]
        self.dt, self.L, self.T_step = o["dt"], o["step_length"], o["step_length"] / o["v_ref"]
        self.sub = int(round(PATTERN_PERIOD / self.dt))
        if self.sub < 1 or abs(self.sub * self.dt - PATTERN_PERIOD) > 1e-9:
            raise ValueError(f"option 'dt' = {self.dt:g} s: the LIPM baseline's {PATTERN_PERIOD * 1e3:g} ms pattern "
                             "period must be a whole number of control periods")
        q0, _ = runtime.walk.initial_state(self.model, o)
        self.c_start = self.com(q0)[0]
        self.z_c = float(self.c_start[1])  # the CoM's height with the trunk at y_ref (y0)
        self.omega = math.sqrt(self.g / self.z_c)
        self.preview = PreviewControl(self.z_c, self.g)
        low, high = narrowed_sole(o)
        self.sole = (low, high)  # the commanded ZMP's range in the stance ankle's frame
        self.state_events = self.checks.state_events
        self.start()

    def start(self):
        """The first step, from the robot's start: stance ankle at 0, the swing foot a step behind."""
        self.steps, self.foot, self.rear, self.t_begun = 0, 0.0, -self.L, 0.0
        self.from_x = float(self.c_start[0])  # the first sole's ZMP path begins under the CoM
        self.preview.start(float(self.c_start[0]))
        self.k = 0  # control samples since the start
        self.fresh = None

    def begin(self, foot, rear, x_start):
        """A support phase begins at the touchdown the plant measured: stance ankle at x = ``foot``
        (world), the swing foot lifting at ``rear`` from it; its clock starts at the next sample."""
        del x_start  # the trunk's start: the LIPM's plan is the CoM's, measured each sample
        self.steps, self.foot, self.rear, self.fresh = self.steps + 1, float(foot), float(rear), True
        self.from_x = None

    def zmp_reference(self, times):
        """p_ref at the step clock's ``times`` (s since the present step began, the step stretched
        while its touchdown is late): each sole's ramp ZMP_RAMP across [heel, toe], a step_length on."""
        heel, toe = self.opts["heel"], self.opts["toe"]
        a, b = (heel + share * (toe - heel) for share in ZMP_RAMP)
        step = np.floor(times / self.T_step)
        phase = times / self.T_step - step
        start = np.where(step == 0, (self.from_x - self.foot) if self.from_x is not None else a, a)
        return self.foot + step * self.L + start + (b - start) * phase

    def __call__(self, q, dq, t):
        if self.fresh:
            self.t_begun, self.fresh = t, False
        q, dq = np.asarray(q, float), np.asarray(dq, float)
        elapsed = min(t - self.t_begun, self.T_step * (1 - 1e-9))  # a late touchdown holds the plan's step end
        if self.k % self.sub == 0:  # the pattern: one preview period
            ahead = self.zmp_reference(elapsed + PATTERN_PERIOD * np.arange(self.preview.N + 1))
            self.x_period = self.preview.x.copy()
            self.preview.advance(ahead)
            self.u_period = self.preview.u
        plan = self.preview.at(self.x_period, self.u_period, (self.k % self.sub) * self.dt)
        self.k += 1
        # the DCM stabiliser (Englsberger 2015 eqs 9-10) on the measured CoM, in the world's x
        com, Jc = self.com(q)
        vc = Jc @ dq
        c, v = self.foot + com[0], vc[0]
        xi, xi_ref = c + v / self.omega, plan[0] + plan[1] / self.omega
        p_ref = plan[0] - plan[2] / self.omega ** 2
        p = p_ref + (1 + K_DCM / self.omega) * (xi - xi_ref)
        delta = min(max(p - self.foot, self.sole[0]), self.sole[1])
        acc_x = self.omega ** 2 * (com[0] - delta)
        return self.joint_torques(q, dq, com, Jc, acc_x, delta, elapsed)

    def swing_path(self, elapsed):
        """The swing foot's (position, velocity, acceleration) from ``rear`` to a step on, in the stance
        ankle's frame: minimum jerk along, clearance (1 - cos 2 pi phase) / 2 high, sinking ``sink``."""
        o = self.opts
        phase = elapsed / self.T_step
        s, ds, dds = minimum_jerk(phase)
        span, rate = self.L - self.rear, 1.0 / self.T_step
        inside = 0.0 <= phase <= 1.0
        w = 2 * math.pi * min(phase, 1.0)
        y = o["clearance"] * (1 - math.cos(w)) / 2 - o["sink"] * s
        vy = inside * (o["clearance"] * math.pi * math.sin(w) - o["sink"] * ds) * rate
        ay = inside * (o["clearance"] * 2 * math.pi ** 2 * math.cos(w) - o["sink"] * dds) * rate ** 2
        return (np.array([self.rear + span * s, y]), np.array([span * ds * rate, vy]),
                np.array([span * dds * rate ** 2, ay]), min(phase, 1.0))

    def joint_torques(self, q, dq, com, Jc, acc_x, delta, elapsed):
        """tau = inverse_dynamics(q, dq, ddq): ddq gives the CoM's commanded acceleration, the trunk's
        height held and the swing foot's path (the tasks' Jacobians, their drift by a difference along
        dq), plus the joint PD about the posture's inverse kinematics."""
        m, n, o = self.model, self.n, self.opts
        pos_f, vel_f, acc_f, sigma = self.swing_path(elapsed)
        trunk = np.asarray(m.trunk(q), float)
        Jt = np.zeros((2, n))
        Jt[:, :2] = np.asarray(m.trunk_jacobian(q), float).reshape(2, 2)
        Jf = np.asarray(m.swing_foot_jacobian(q), float).reshape(2, n)
        vt = Jt @ dq
        eps = 1e-6  # the tasks' Jdot dq: their Jacobians' change along dq
        q_ahead = q + eps * dq
        Jt_ahead = np.zeros((2, n))
        Jt_ahead[:, :2] = np.asarray(m.trunk_jacobian(q_ahead), float).reshape(2, 2)
        drift_c = (self.com(q_ahead)[1][0] - Jc[0]) @ dq / eps
        drift_t = (Jt_ahead[1] - Jt[1]) @ dq / eps
        drift_f = np.asarray(m.swing_foot_drift(q, dq), float)
        acc_y = HEIGHT_OMEGA ** 2 * (o["y_ref"] - trunk[1]) - 2 * HEIGHT_OMEGA * vt[1]
        tasks = np.vstack([Jc[0], Jt[1], Jf])
        wanted = np.array([acc_x - drift_c, acc_y - drift_t, *(acc_f - drift_f)])
        if abs(np.linalg.det(tasks)) < 1e-12:
            return ("singular", *self.nothing())
        ddq = np.linalg.solve(tasks, wanted)
        # the posture: the trunk at y_ref over its measured x, the swing foot on its path (the compiled Newton)
        code, posture = _zmpkit.place(m.name, 0, q.copy(), np.array([trunk[0], o["y_ref"]]), m.p)
        if not code:
            code, posture = _zmpkit.place(m.name, 1, posture, pos_f, m.p)
        if code:
            return ("unreachable", *self.nothing())
        rates = np.linalg.solve(np.vstack([Jt, Jf]), np.array([vt[0], 0.0, *vel_f]))
        ddq += JOINT_OMEGA ** 2 * (posture - q) + 2 * JOINT_OMEGA * (rates - dq)
        tau = np.asarray(m.inverse_dynamics(q, dq, ddq), float)
        if not (np.all(np.isfinite(tau)) and math.isfinite(delta)):
            return ("not_finite", *self.nothing())
        return None, tau, delta, sigma, pos_f

    def nothing(self):
        return np.full(self.n, np.nan), math.nan, math.nan, np.full(2, np.nan)


PLANT = dict(base="floating", contact="stiff", cone="pyramidal", native=False)  # the Python loop for both


def walk(name, steps, margin, baseline=True, **changed):
    """One walk of ``name`` on PLANT (with ``changed``): the LIPM baseline, or zmpkit's mass-aware
    controller (``baseline`` False), ``steps`` asked, the sole's ``margin``."""
    options = dict(controller="mass_aware", steps=steps, margin=margin, **{**PLANT, **changed})
    if baseline:
        options["controller_step"] = LipmController
    from zmpkit.runtime import mujoco as zm
    return zm.simulate(name, **options)


HEADER = (f"{'controller':22s} {'steps':>7s}  {'event':26s} {'RMS':>7s} {'p99':>7s} {'max':>7s} {'pitch':>9s} "
          f"{'wall s':>7s}")


def row(label, r, asked, wall):
    figures = millimetres(r, "cop_error_rms", "cop_error_p99", "cop_error_max")
    return (f"{label:22s} {f'{r.steps}/{asked}':>7s}  {ending(r):26s} {figures} {r.summary['foot_pitch_max']:9.2e} "
            f"{wall:7.2f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="articulated_biped", choices=("articulated_biped", "prismatic_biped"))
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--margin", type=float, default=1e-3, help="the sole's margin [m] (default 1 mm)")
    args = parser.parse_args(argv)
    print(f"{args.model}, {args.steps} steps asked, margin {args.margin * 1e3:g} mm, plant {PLANT}, 0.25 ms, true "
          "state\n(CoP - delta in mm outside 20 ms after each landing, delta each controller's commanded ZMP; "
          f"stance foot pitch max in rad)\n{HEADER}")
    for label, baseline in (("LIPM preview + DCM", True), ("zmpkit mass-aware", False)):
        begun = time.perf_counter()
        r = walk(args.model, args.steps, args.margin, baseline)
        print(row(label, r, args.steps, time.perf_counter() - begun), flush=True)


if __name__ == "__main__":
    main()
