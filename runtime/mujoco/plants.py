"""The MuJoCo walk's two plants: what differs between the stance-rooted tree and the floating one
(building it, reading the derived joint values, applying joint forces, touchdown and the support
exchange) behind one face, so the driver (runtime/mujoco/driver.py) is one loop.

- :class:`StanceRooted` (``base="stance"``): the model-exact plant. The tree hangs from the stance
  foot; the joint forces are J^-T tau on the derived joints; a biped's swing ankle (MuJoCo's only
  joint) is servoed level; at touchdown the tree is rerooted at the landing foot (:func:`chains.reroot`).
- :class:`Floating` (``base="floating"``): the robot as one free planar tree (runtime/mujoco/floating.py).
  The derived joint forces tau_s = J^-T tau go to the joints they act across: the stance leg's ankle
  and knees (a relative hinge of the floating tree turns the other way from the derived one: the
  leg is reversed), a biped's swing knees and slides, and its derived hip force f_h, which acts
  between the two thighs, as +f_h on the swing hip and -f_h on the stance hip (no net torque on the
  trunk). The trunk's pitch, which the paper's point-mass trunk does not have, is held by a
  critically damped servo, -I_trunk (w^2 pitch + 2 w rate), applied at the stance hip: its reaction
  turns the stance thigh, an internal torque of the robot above the foot, so the centre of pressure,
  which the ankle torque sets (delta = -tau_ankle / f_y on a foot at rest), changes only through
  the vertical force the motion it causes adds. The swing foot is servoed level by its own ankle.
  Support passes by contact alone: at touchdown the legs swap roles and the controller begins its
  next step from the state it measures; nothing is rerooted or copied. Double support exists
  whenever both soles carry load (counted: ``double_support``). Under the tuned contact
  (``contact="stiff"``, settings.RESTORES_BIAS) each MuJoCo step restores the contacts' Jdot qdot
  (:mod:`contact_bias`); under MuJoCo's default contact it is MuJoCo's own mj_step, as a user has it.
"""
from __future__ import annotations

import math

import numpy as np

from .. import options as checks
from . import contact_bias
from .bridge import contact_pressure, hinges, joints, pitch, read_state, set_state, settle, swing_foot_pitch
from .catalog import model_entry
from .chains import Chains, reroot
from .engine import import_mujoco
from .floating import floating_map, set_state as set_floating_state
from .floating_map import LEGS, leg_joints, other
from .measurement import stance_rooted_feet, stance_rooted_state
from .export import model
from .settings import (DEFAULT_CONTACT, LANDING_LOAD, LANDING_PHASE, LATENCY_PERIODS, RESTORES_BIAS, SERVO_RATE,
                       SWING_FOOT_OMEGA, TRUNK_PITCH_OMEGA)


def _built(name, base, q, dq, export):
    """(MjModel, MjData) of the export ``base`` of ``name`` with its keyframe at the walk's start."""
    mujoco = import_mujoco()
    mj = mujoco.MjModel.from_xml_string(model(name, base=base, stance=(q, dq), **export))
    return mj, mujoco.MjData(mj)


class Measured:
    """One sample's measurement of the plant after its first MuJoCo step (the contact's forces and
    positions are that step's)."""

    __slots__ = ("cop", "fz", "contacts", "fx", "ankle", "trunk", "swing_load", "swing_at", "both", "sensed")


class _Plant:
    """What both plants share: the touchdown test, the MuJoCo step and the measurement of the stance
    and swing soles."""

    restores_bias = False  # MuJoCo's own mj_step unless a plant's contact restores Jdot qdot (RESTORES_BIAS)
    imu_turn = 0.0  # the IMU frame's fixed pitch on the trunk (a user's file's): the trunk's pitch is the IMU's less it

    def __init__(self, mj, data, model, constants):
        self.mj, self.data, self.model = mj, data, model
        self.scratch = (np.zeros((3, mj.nv)), np.zeros((3, mj.nv)))  # contact_bias's Jacobians' derivatives
        self.chains = Chains(model, constants)
        self.ground_tolerance = constants.get("ground_tolerance", 0.0) if constants else 0.0
        self.stance_index = 0  # 0: the left foot (the walk's first stance), 1: the right
        self.mujoco = import_mujoco()
        self.hold_servos_every(mj.opt.timestep)  # reading MuJoCo's state at every step (the driver's default)

    def hold_servos_every(self, period, latency=0):
        """The servos' rates for an update every ``period`` s of a reading ``latency`` samples late:
        ``trunk_omega``, ``foot_omega`` each min(TRUNK_PITCH_OMEGA or SWING_FOOT_OMEGA, SERVO_RATE /
        (period (1 + LATENCY_PERIODS latency))) (settings.py: tuned at the 0.25 ms step, a faster sampled
        servo is unstable)."""
        delay = period * (1 + LATENCY_PERIODS * latency)
        self.trunk_omega, self.foot_omega = (min(omega, SERVO_RATE / delay)
                                             for omega in (TRUNK_PITCH_OMEGA, SWING_FOOT_OMEGA))

    def touchdown(self, outputs, load):
        """The legs swap roles: the path (the step's ``sigma``) is past LANDING_PHASE and the swing sole
        carries LANDING_LOAD of the robot's weight."""
        return outputs["sigma"] >= LANDING_PHASE and load >= LANDING_LOAD * self.weight

    def path(self, outputs):
        """(the swing path's height above the ground, the tolerance it may have there): for plant_event's scuff."""
        return outputs["foot_ref"][1], self.ground_tolerance

    def advance(self):
        """One MuJoCo step: mj_step, or with ``restores_bias`` the step with the contacts' velocity-product
        acceleration restored (:mod:`contact_bias`: on the floating tree the leaf foot's contact would
        otherwise stand shallower by Jdot qdot / (k d) and its loaded heel open)."""
        if self.restores_bias:
            contact_bias.step(self.mj, self.data, self.scratch)
        else:
            self.mujoco.mj_step(self.mj, self.data)

    push = (0.0, 0.0, 0.0)  # (start, end [s], force [N]): none (push_force)

    @property
    def push_body(self):
        """The body a push acts on: the trunk site's."""
        return int(self.mj.site_bodyid[self.trunk_site])

    def step(self, substeps, sense=None, levels=None, t=0.0):
        """``substeps`` MuJoCo steps with the sample's joint forces held, the sample beginning at the
        walk's time ``t``; the measurement of the first, with what ``sense()`` reads then (the stance
        sole's sensor). The servos read ``levels`` (:meth:`servo`), held over the sample, or without
        them MuJoCo's true state at every step; the :attr:`push` acts over the steps begun in it."""
        m = Measured()
        start, end, force = self.push
        body = self.push_body if force else None  # no push: nothing to write at each step
        for sub in range(substeps):
            self.servo(levels)
            if body is not None:
                at = t + sub * self.mj.opt.timestep
                self.data.xfrc_applied[body, 0] = force if start <= at < end else 0.0
            self.advance()
            if sub == 0:
                stance, swing = self.soles()
                m.cop, m.fz, m.contacts, m.fx = contact_pressure(self.mj, self.data, stance[0], stance[1])
                m.ankle, m.trunk = self.ankle_point(stance[1]), self.trunk_point()
                m.swing_load, m.swing_at = ((contact_pressure(self.mj, self.data, swing[0])[1],
                                             self.ankle_point(swing[1])) if swing else (0.0, None))
                m.both = bool(swing) and m.swing_load > 0 and m.fz > 0
                m.sensed = sense() if sense else None
        return m

    def sensor_names(self):
        """The :class:`sensors.SensorNames` of the plant's sensors: None, the exports' (mjcf_sensors.py)."""
        return None

    def ankle_point(self, foot):
        """The ankle of foot body ``foot`` in the world: the body's origin (a user's file: its ankle hinge's anchor)."""
        return self.data.xpos[foot].copy()

    def trunk_point(self):
        """The trunk point (the hip) in the world: the site ``trunk``."""
        return self.data.site_xpos[self.trunk_site].copy()


class StanceRooted(_Plant):
    """The stance-rooted tree (runtime/mujoco/mjcf.py), rerooted at every landing."""

    def __init__(self, name, model, q, dq, export, swings, constants):
        mj, data = _built(name, "stance", q, dq, export)
        super().__init__(mj, data, model, constants)
        set_state(mj, data, model, q, dq)
        self.n, self.swings = len(q), swings
        self.addresses = joints(mj, name)
        self.chain_joints = model_entry(name)["mjcf"]["joints"]
        self.trunk_site = mj.site("trunk").id
        self.sole, self.foot = mj.geom("sole").id, mj.body("foot").id
        if swings:
            self.swing_sole, self.swing_body = mj.geom("swing_sole").id, mj.body("swing_foot").id
            ipos = mj.body_ipos[self.swing_body]
            self.foot_inertia = mj.body_inertia[self.swing_body][1] + mj.body_mass[self.swing_body] * (
                ipos[0] ** 2 + ipos[2] ** 2)
            self.hinges, self.ankle = hinges(mj), mj.joint("swing_ankle").dofadr[0]
        self.weight = float(mj.body_subtreemass[self.foot] * -mj.opt.gravity[2])
        self.planted = 0.0

    def settle(self):
        return settle(self.mj, self.data)

    # the robot's senses (runtime/mujoco/measurement.py): its feet labelled by role, as the bodies are
    renames_joints = True  # rerooted, its joints are the other leg's: the senses begin again
    sole_labels = ("stance", "swing")

    def sensor_feet(self):
        return stance_rooted_feet(self.mj, self.model, self.swings)

    def sensed_state(self, values, rates, pitch, pitch_rate, q_guess):
        return stance_rooted_state(self.model, self.chain_joints, values, rates, q_guess)

    def read(self, q_guess):
        return read_state(self.data, self.model, q_guess, self.addresses)

    def apply(self, q, tau):
        self.data.ctrl[:self.n] = self.model.joint_forces(q, tau)

    def servo(self, levels=None):
        """The swing ankle held level, critically damped on the foot's inertia about it, on ``levels``
        (the measured (trunk pitch, its rate, the swing foot's pitch, its rate)) or the true state."""
        if self.swings:
            turn, rate = (levels if levels is not None else self.true_levels())[2:]
            w = self.foot_omega
            self.data.ctrl[self.n] = -self.foot_inertia * (w ** 2 * turn + 2 * w * rate)

    def true_levels(self):
        """MuJoCo's (trunk pitch, its rate, the swing foot's pitch, its rate) the servos hold without
        sensors (this tree's trunk is the paper's point: its pitch does not enter)."""
        return (0.0, 0.0, *swing_foot_pitch(self.data, self.hinges))

    def soles(self):
        return (self.sole, self.foot), ((self.swing_sole, self.swing_body) if self.swings else None)

    def foot_state(self):
        """(the stance foot's x, its pitch, the trunk's pitch) before the sample's step."""
        return self.data.qpos[0], self.data.qpos[2], 0.0

    def exchange(self, q_guess):
        landed = reroot(self.mj, self.data, self.chains, q_guess, self.addresses)
        if landed is not None:
            self.planted, self.stance_index = self.data.qpos[0], 1 - self.stance_index
        return landed


def push_force(push, timestep):
    """(start, end, force) of the walk option ``push`` = (t [s], impulse [N s], duration [s]): a horizontal
    force impulse / duration on the trunk (world x; negative, backward) over the MuJoCo steps begun in
    [t, t + duration), duration rounded to whole steps of ``timestep`` and at least one (0: one step).
    None: no push. Bad values: one line naming what is wrong."""
    if push is None:
        return (0.0, 0.0, 0.0)
    if not (isinstance(push, (tuple, list)) and len(push) == 3):
        raise ValueError(f"option 'push' must be (t [s], impulse [N s], duration [s]) or None, got {push!r}")
    t, impulse, duration = (checks.number(key, value, low, high) for key, value, low, high in
                            (("push t", push[0], 0.0, 1e4), ("push impulse", push[1], -10.0, 10.0),
                             ("push duration", push[2], 0.0, 1.0)))
    steps = max(1, round(duration / timestep))
    start = math.ceil(t / timestep - 1e-9) * timestep  # the first MuJoCo step begun at or after t
    # half a step of allowance at both ends: a step's time k dt + sub timestep rounds either side of
    # start (at 1 kHz over 0.25 ms steps, 0.25025 against 0.25025000000000003: the push was lost)
    return (start - 0.5 * timestep, start + (steps - 0.5) * timestep, impulse / (steps * timestep))


class Floating(_Plant):
    """The floating tree (runtime/mujoco/floating.py): support exchanged by contact alone."""

    def __init__(self, name, model, q, dq, export, swings, constants):
        mj, data = _built(name, "floating", q, dq, export)
        super().__init__(mj, data, model, constants)
        self.map = floating_map(mj, model)
        set_floating_state(mj, data, model, q, dq, mapping=self.map)
        self.swings, self.trunk_site = swings, mj.site("trunk").id
        self.legs = LEGS[:1 + swings]
        self.body = {leg: mj.body(f"{leg}_foot").id for leg in self.legs}
        self.sole = {leg: mj.geom(f"{leg}_sole").id for leg in self.legs}
        self.motor = {mj.actuator(a).name: a for a in range(mj.nu)}
        self.pitch_adr = (mj.joint("root_pitch").qposadr[0], mj.joint("root_pitch").dofadr[0])
        trunk = mj.body("trunk").id
        self.trunk_inertia = float(mj.body_inertia[trunk][1])
        self.foot_inertia = {leg: float(mj.body_inertia[b][1] + mj.body_mass[b] * (mj.body_ipos[b][0] ** 2 +
                                                                                 mj.body_ipos[b][2] ** 2))
                             for leg, b in self.body.items()}
        self.weight = float(mj.body_subtreemass[trunk] * -mj.opt.gravity[2])
        self.planted = 0.0
        self.derived = {j: k for k, j in enumerate(model_entry(name)["mjcf"]["joints"])}
        self.n_stance = self.map.legs.count
        self.forces = {leg: self.force_map(leg) for leg in self.legs}
        # the tuned contact's restoration of Jdot qdot (the export's named contact; MuJoCo's own otherwise)
        self.restores_bias = export.get("contact", DEFAULT_CONTACT) in RESTORES_BIAS

    @property
    def stance(self):
        return LEGS[self.stance_index]

    def settle(self):
        z = self.mj.joint("root_z").dofadr[0]
        return settle(self.mj, self.data, dofs=[z], eps=[1e-9])

    # the robot's senses (runtime/mujoco/measurement.py): its feet labelled by leg
    renames_joints = False

    @property
    def sole_labels(self):
        return self.stance, other(self.stance)

    def sensor_feet(self):
        return {leg: (f"{leg}_foot", float(self.mj.body_mass[b]), self.map.h) for leg, b in self.body.items()}

    def sensed_state(self, values, rates, pitch, pitch_rate, q_guess):
        """(q, dq) of the encoders' joint values and rates and the IMU's trunk pitch, through the joint map."""
        qpos, qvel = np.zeros(self.mj.nq), np.zeros(self.mj.nv)
        for joint, value in values.items():
            qpos[self.map.qpos[joint]], qvel[self.map.dof[joint]] = value, rates[joint]
        qpos[self.pitch_adr[0]], qvel[self.pitch_adr[1]] = pitch, pitch_rate
        return self.map.read(qpos, qvel, self.stance, q_guess)

    def read(self, q_guess):
        return self.map.read(self.data.qpos, self.data.qvel, self.stance, q_guess)

    def apply(self, q, tau):
        """The derived joint forces on the joints they act across (:meth:`force_map`)."""
        tau_s = np.asarray(self.model.joint_forces(q, tau), float)
        ctrl = np.zeros(self.mj.nu)  # the motors' joint forces (drive writes MuJoCo's ctrl of them)
        for motor, derived, sign in self.forces[self.stance]:
            ctrl[motor] = sign * tau_s[derived]
        self.held = ctrl

    def force_map(self, stance):
        """[(motor, derived joint, sign)] with leg ``stance`` the stance: each motor's force is sign
        times the derived joint force tau_s (the module's docstring): the stance leg's hinges turned
        (the reversed leg turns the other way), a biped's hip force +f_h on the swing hip and -f_h on
        the stance hip, its swing leg's knees and slides as the chain's swing part's."""
        out, n = [], self.n_stance
        for name, kind, i, _ in leg_joints(self.map.legs, stance):
            if kind == "hinge":
                out.append((self.motor[name], self.derived[f"hinge{i}"], -1.0))
            elif kind == "slide":
                out.append((self.motor[name], self.derived[f"slide{i}"], 1.0))
        if self.swings:
            swing, hip = other(stance), self.derived[f"hinge{n}"]
            out += [(self.motor[f"{swing}_hip"], hip, 1.0), (self.motor[f"{stance}_hip"], hip, -1.0)]
            for name, kind, i, _ in leg_joints(self.map.legs, swing):
                if kind == "hinge" and i > 0:
                    out.append((self.motor[name], self.derived[f"hinge{2 * n - i}"], 1.0))
                elif kind == "slide":
                    out.append((self.motor[name], self.derived[f"slide{2 * n - 1 - i}"], 1.0))
        return out

    def servo(self, levels=None):
        """The held joint forces, the trunk's pitch servo at the stance hip and the swing foot's level
        servo at its ankle, on ``levels`` (the measured (trunk pitch, its rate, the swing foot's
        pitch, its rate)) or the true state (:meth:`true_levels`)."""
        ctrl = self.held.copy()
        turn, rate, foot, foot_rate = levels if levels is not None else self.true_levels()
        w = self.trunk_omega
        hold = -self.trunk_inertia * (w ** 2 * turn + 2 * w * rate)
        ctrl[self.motor[f"{self.stance}_hip"]] -= hold  # a hinge's force turns its child, its reaction the trunk
        if self.swings:
            swing = other(self.stance)
            ctrl[self.motor[f"{swing}_hinge0"]] = -self.foot_inertia[swing] * (
                self.foot_omega ** 2 * foot + 2 * self.foot_omega * foot_rate)
        self.drive(ctrl)

    def true_levels(self):
        """MuJoCo's (trunk pitch, its rate, the swing foot's pitch, its angular velocity about y in
        the world) the servos hold without sensors."""
        turn, rate = self.trunk_pitch()
        if not self.swings:
            return turn, rate, 0.0, 0.0
        body = self.body[other(self.stance)]
        return turn, rate, pitch(self.data, body), self.data.cvel[body][1]

    def drive(self, forces):
        """MuJoCo's ctrl of the motors' joint ``forces`` (the export's motors: ctrl = the force)."""
        self.data.ctrl[:] = forces

    def trunk_pitch(self):
        """The trunk's (pitch, pitch rate): its root hinge's."""
        return self.data.qpos[self.pitch_adr[0]], self.data.qvel[self.pitch_adr[1]]

    def soles(self):
        stance = self.stance
        swing = ((self.sole[other(stance)], self.body[other(stance)]) if self.swings else None)
        return (self.sole[stance], self.body[stance]), swing

    def foot_state(self):
        foot = self.body[self.stance]
        return self.ankle_point(foot)[0], pitch(self.data, foot), self.trunk_pitch()[0]

    def exchange(self, q_guess):
        """The legs swap roles; the state read afresh in the new stance foot's frame."""
        self.stance_index = 1 - self.stance_index
        self.planted = self.ankle_point(self.body[self.stance])[0]
        landed = self.read(q_guess)
        return None if not np.all(np.isfinite(landed[0])) else landed


PLANTS = {"floating": Floating, "stance": StanceRooted}  # by base, mjcf.BASES' order
