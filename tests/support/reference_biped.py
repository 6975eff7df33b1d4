"""An independent Python rollout of a whole biped (issue 9), over the compiled functions.

Written from issue 9's specification and the manifest, importing nothing of runtime/walk.py: the
oracle of the compiled rollout (tests/runtime/walk/test_biped_reference.py) and the Python side of the speed
comparison (benchmarks/biped_walk.py). Where the issue leaves a choice open (the order the events
are checked in, how a 2 x 2 system is solved, how the swing path's polynomials are written) it makes
the compiled rollout's documented one, so that the two differ by rounding only. Per sample:

- the controller, with the controller's parameters: the trunk's progress sigma through the step
  drives the swing foot's path (rear -> one step ahead, clearance 16 sigma^2 (1 - sigma)^2, zero
  slope at both ends); the swing coordinates follow by Newton inverse kinematics of the swing chain,
  their rates and accelerations from the foot Jacobian; then the compiled law (mass-aware: solved
  twice, the second time with the stance and trunk accelerations it commanded the first; massless:
  the paper's law, given the plant's stance accelerations of the last step);
- the plant, with the plant's parameters: joint friction (viscous, Coulomb), its actual ZMP and
  ground reaction, the record, the events (not_finite, foot_lift, tip, slip, singular, out_of_range,
  fell, scuff, none), RK4 of the forward dynamics with the control held over the step;
- landing: once the trunk is step_trigger past the stance ankle moving forward, the swing foot
  becomes the stance foot; the robot is relabelled: the new stance chain puts the trunk where it is
  (velocity carried over), the new swing foot is at rest where the old stance foot was.

Everything a rollout shares with C (option names, record columns, events, constants, the sample
cap) is read from the manifest; ``options`` is every option as used (a Rollout's ``options``).
"""
from __future__ import annotations

import math

import numpy as np

from support.reference import compensated_add
from zmpkit import runtime


def _solve2(A, b):
    """x with A x = b for a 2 x 2 A by Cramer's rule, None if det A is zero or not finite. (The C's
    method and order of operations, so that rounding does not part the two rollouts where the walk
    amplifies it: the massless law's, for one.)"""
    (a, b_), (c, d) = A
    x, y = b
    det = a * d - b_ * c
    if det == 0 or not math.isfinite(det):
        return None
    return np.array([(d * x - b_ * y) / det, (a * y - c * x) / det])


def swing_path(sigma, rear, front, clearance):
    """The swing foot's (position, d/dsigma, d2/dsigma2) at phase sigma: x by a smoothstep from rear
    to front, y = clearance 16 sigma^2 (1 - sigma)^2 (zero slope at both ends: no impact)."""
    span, a = front - rear, sigma * (1 - sigma)
    at = np.array([rear + span * sigma * sigma * (3 - 2 * sigma), clearance * 16 * a * a])
    slope = np.array([span * 6 * a, clearance * 32 * a * (1 - 2 * sigma)])
    curve = np.array([span * (6 - 12 * sigma), clearance * 32 * (1 - 6 * a)])
    return at, slope, curve


class _Chains:
    """The compiled kinematics of one parameter set: chain 0 places the trunk by the stance
    coordinates (0, 1), chain 1 the swing foot by the swing coordinates (2, 3)."""

    def __init__(self, model, constants):
        self.model = model
        self.tol, self.iterations = constants["newton_tolerance"], constants["newton_iterations"]

    def trunk(self, q):
        """Trunk (x, y), its 2 x 2 Jacobian over the stance coordinates."""
        return self.model.trunk(q), self.model.trunk_jacobian(q).reshape(2, 2)

    def foot_jacobian(self, q):
        return self.model.swing_foot_jacobian(q).reshape(2, -1)

    def place(self, chain, q, target):
        """q with chain's end at target by Newton's method over that chain's coordinates, or None."""
        q = q.copy()
        cols = slice(2 * chain, 2 * chain + 2)
        for _ in range(self.iterations):
            if chain == 0:
                pos, J = self.trunk(q)
            else:
                pos, J = self.model.swing_foot(q), self.foot_jacobian(q)[:, cols]
            e = pos - target
            err = abs(e[0]) + abs(e[1])
            if not math.isfinite(err):
                return None
            if err < self.tol:
                return q
            step = _solve2(J, e)
            if step is None:
                return None
            q[cols] -= step
        return None

    def swing_rates(self, q, rates, foot):
        """The swing coordinates' rates that give the swing foot the rate ``foot`` (velocity, or the
        acceleration less the drift) given the stance coordinates' ``rates``."""
        Jf = self.foot_jacobian(q)
        return _solve2(Jf[:, 2:], foot - Jf[:, 0] * rates[0] - Jf[:, 1] * rates[1])

    def support(self, trunk, trunk_v, rear, q_guess):
        """The state at the start of single support: the trunk at ``trunk`` moving at ``trunk_v``,
        the swing foot at rest on the ground at x = rear; None if out of reach or singular."""
        q = self.place(0, np.asarray(q_guess, dtype=float), trunk)
        q = None if q is None else self.place(1, q, np.array([rear, 0.0]))
        if q is None:
            return None
        dq_stance = _solve2(self.trunk(q)[1], trunk_v)
        if dq_stance is None:
            return None
        dq = np.concatenate([dq_stance, np.zeros(2)])
        dq_swing = self.swing_rates(q, dq, np.zeros(2))
        if dq_swing is None:
            return None
        dq[2:] = dq_swing
        return q, dq


def _regularity(J):
    """|det J| / (|J1| |J2|), the columns' norms: 0 singular, 1 orthogonal."""
    return abs(J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]) / math.sqrt(
        (J[0, 0] ** 2 + J[1, 0] ** 2) * (J[0, 1] ** 2 + J[1, 1] ** 2))


def _n_max(options, rule):
    """The samples a walk may take (the manifest's horizon rule)."""
    nominal = options["steps"] * options["step_length"] / options["v_ref"]
    return int(round(min(rule["factor"] * nominal + rule["margin"], rule["cap"]) / options["dt"])) + 1


class Controller:
    """The controller of one sample (its own parameters), with the memory it keeps between samples
    (the last sample's velocities and trunk speed, the support phase): the oracle of the compiled
    NAME_controller_step. ``options`` as :func:`rollout` takes them."""

    def __init__(self, name, options, constants):
        o = self.o = options
        if o.get("sink", 0.0) != 0.0:
            raise ValueError("the reference's swing path ends on the ground: option 'sink' must be 0")
        self.model = runtime.load(name, **{**o["params"], **o["controller_params"]})
        self.chains = _Chains(self.model, constants)
        self.massless = o["controller"] == "massless"
        self.gains = np.array([o["k_px"], o["k_vx"], o["k_py"], o["k_vy"]])
        self.swing_gains = np.array([o["k_ps"], o["k_vs"]])
        low, high = o["heel"] + o["margin"], o["toe"] - o["margin"]
        self.sole = np.array([low, high]) if self.massless else np.array([o["heel"], o["toe"], o["margin"]])
        self.begin(0.0, -o["step_length"], o["x0"])

    def begin(self, foot, rear, x_start):
        """A single support phase begins: its first sample has no last one to difference."""
        self.foot, self.rear, self.x_start, self.fresh = foot, rear, x_start, True

    def step(self, q, dq, t):
        """(event, tau, delta, sigma, foot_ref): event None, "unreachable" or "singular"."""
        o, ctl, ctl_model = self.o, self.chains, self.model
        dt, step, trigger = o["dt"], o["step_length"], o["step_trigger"]
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
            return "unreachable", None, None, None, None  # no swing posture is solved from a state not finite
        pos, J = ctl.trunk(q)
        vx = J[0, 0] * dq[0] + J[0, 1] * dq[1]
        rate = 1 / (trigger - self.x_start) if trigger > self.x_start else 0.0  # a step begun past the trigger is over
        sigma = min(max((pos[0] - self.x_start) * rate, 0.0), 1.0) if rate > 0 else 1.0
        foot_ref, slope, curve = swing_path(sigma, self.rear, step, o["clearance"])
        q_ref = ctl.place(1, q, foot_ref)
        if q_ref is None:
            return "unreachable", None, None, sigma, foot_ref
        dq_ref, dq_swing = dq.copy(), ctl.swing_rates(q_ref, dq, slope * vx * rate)
        if dq_swing is None:
            return "singular", None, None, sigma, foot_ref
        dq_ref[2:] = dq_swing
        drift = ctl_model.swing_foot_drift(q_ref, dq_ref)
        ddq = np.zeros(4) if self.fresh else (dq - self.dq_prev) / dt
        xdd = 0.0 if self.fresh else (vx - self.vx_prev) / dt
        ref = np.array([o["x0"] + o["v_ref"] * t - self.foot, o["v_ref"], o["y_ref"]])
        for _ in range(1 if self.massless else 2):
            foot_acc = curve * (vx * rate) * (vx * rate) + slope * xdd * rate - drift
            ddq_swing = ctl.swing_rates(q_ref, ddq, foot_acc)
            if ddq_swing is None:
                return "singular", None, None, sigma, foot_ref
            swing_ref = np.concatenate([q_ref[2:], dq_ref[2:], ddq_swing])
            if self.massless:
                tau, delta, _ = ctl_model.massless_control(q, dq, ref, self.gains, self.sole, swing_ref,
                                                           self.swing_gains, ddq[:2])
            else:
                tau, delta, ddq, acc = ctl_model.control(q, dq, ref, self.gains, self.sole, swing_ref, self.swing_gains)
                xdd = acc[0]
        self.dq_prev, self.vx_prev, self.fresh = np.array(dq, float), vx, False
        return None, tau, delta, sigma, foot_ref


def rollout(name, options):
    """(record columns {name: array}, event name, event time or None) of ``name``'s walk with
    ``options``; the event "none" when the steps were walked."""
    man = runtime.manifest()
    table = man["rollouts"]["biped"]
    constants, events = table["constants"], [e["name"] for e in man["events"]]
    o = options
    plant_model = runtime.load(name, **o["params"])
    plant, controller = _Chains(plant_model, constants), Controller(name, o, constants)
    limits = list(plant_model.limits.values())
    dt, step, trigger = o["dt"], o["step_length"], o["step_trigger"]
    low, high = o["heel"] + o["margin"], o["toe"] - o["margin"]
    viscous, coulomb = np.array(o["viscous"]), np.array(o["coulomb"])

    def forces(tau, dq):
        return tau - viscous * dq - coulomb * np.sign(dq)

    foot, steps, stepped = 0.0, 0, False
    start = plant.support(np.array([o["x0"], o["y0"]]), np.array([o["vx0"], o["vy0"]]), -step, o["q_guess"])
    if start is None:
        raise ValueError(f"{name}: no initial support posture from q_guess {o['q_guess']}")
    q, dq = start
    carry_q, carry_dq = np.zeros_like(q), np.zeros_like(dq)  # the state set anew: no rounding pending
    rows, event = [], "timeout"
    for k in range(_n_max(o, table["horizon"])):
        t = k * dt
        # -- the controller (its own parameters) ----------------------------------------------
        failed, tau, delta, sigma, _ = controller.step(q, dq, t)
        if failed:
            event = failed
            break
        # -- the plant (its own parameters): what it does under the control ----------------------
        f = forces(tau, dq)
        zmp = plant_model.zmp(q, dq, f)
        f_x, f_y = plant_model.ground_reaction(q, dq, f)
        pos, J = plant.trunk(q)
        vel = J[:, 0] * dq[0] + J[:, 1] * dq[1]
        sw = plant_model.swing_foot(q)
        rows.append(np.concatenate([[t, foot + pos[0], pos[1], vel[0], vel[1], foot, delta,
                                     delta <= low or delta >= high, stepped, zmp, f_x, f_y, sigma,
                                     foot + sw[0], sw[1]], tau, q, dq]))
        # -- the events: the first that holds ends the walk (not_finite first, then the plant's own) --
        if not np.all(np.isfinite(rows[-1])):
            event = "not_finite"
        elif f_y <= 0:
            event = "foot_lift"
        elif not o["heel"] - constants["zmp_tolerance"] <= zmp <= o["toe"] + constants["zmp_tolerance"]:
            event = "tip"
        elif abs(f_x) > o["mu"] * f_y:
            event = "slip"
        elif _regularity(J) < o["singular_min"]:
            event = "singular"
        elif any(not lo <= v <= hi for v, (lo, hi) in zip(q, limits)):
            event = "out_of_range"
        elif pos[1] < o["y_min"]:
            event = "fell"
        elif sw[1] < -constants["ground_tolerance"]:
            event = "scuff"
        elif steps >= o["steps"]:
            event = "none"
        if event != "timeout":
            break
        # RK4 of the plant, the control held, the friction of each stage's velocities
        def deriv(q_, dq_):
            return dq_, plant_model.forward_dynamics(q_, dq_, forces(tau, dq_))
        k1 = deriv(q, dq)
        k2 = deriv(q + 0.5 * dt * k1[0], dq + 0.5 * dt * k1[1])
        k3 = deriv(q + 0.5 * dt * k2[0], dq + 0.5 * dt * k2[1])
        k4 = deriv(q + dt * k3[0], dq + dt * k3[1])
        q, carry_q = compensated_add(q, dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]), carry_q)
        dq, carry_dq = compensated_add(dq, dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]), carry_dq)
        # -- landing: the swing foot becomes the stance foot, the robot relabelled ---------------
        stepped = False
        pos, J = plant.trunk(q)
        vel = J[:, 0] * dq[0] + J[:, 1] * dq[1]
        if pos[0] >= trigger and vel[0] > 0:
            sw = plant_model.swing_foot(q)
            trunk = np.array([pos[0] - sw[0], pos[1]])
            state = plant.support(trunk, vel, -sw[0], o["q_guess"])
            if state is None:
                event = "unreachable"
                break
            q, dq = state
            carry_q, carry_dq = np.zeros_like(q), np.zeros_like(dq)
            foot = foot + sw[0]
            controller.begin(foot, -sw[0], trunk[0])
            steps, stepped = steps + 1, True
    n = len(plant_model.coordinates)
    rec = np.array(rows).reshape(len(rows), -1)
    columns, at = {}, 0
    for c in table["record"]:
        size = n if c["size"] == "n" else c["size"]
        block = rec[:, at:at + size]
        columns[c["name"]] = block[:, 0] if size == 1 and c["size"] == 1 else block
        at += size
    assert event in events
    return columns, event, (None if event == "none" or not rows else float(rec[-1, 0]))
