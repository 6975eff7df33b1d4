"""A user's robot file (runtime/mujoco/attach.py) as the MuJoCo walk's plant: the floating plant
(:class:`plants.Floating`: the derived joint forces on the joints they act across, the trunk's
pitch servo at the stance hip, the swing foot held level, support exchanged by contact alone) read
and driven through the file's joint map. The floating export of the same model is compiled for its
joint map between zmpkit's (q, dq) and the roles' values (floating_map); the user's qpos and qvel
are the roles' through the attached :class:`attach.JointMap`, its motors' ctrl the roles' forces
times its signs and gains. The file's own timestep, contact and friction are the plant's, stepped by
MuJoCo's own mj_step (the tuned contact's Jdot qdot restoration is the export's, not the user's)."""
from __future__ import annotations

import numpy as np

from .bridge import settle
from .catalog import model_entry
from .engine import import_mujoco
from .floating import floating_map
from .floating_map import LEGS
from .mjcf_sensors import sensor_roles
from .export import compile_model
from .plants import Floating, _Plant
from .sensors import SensorNames

SINK = 1e-4  # m: the settling's first guess is this far into the ground (bridge.settle's)


class _ThroughMap:
    """The floating export's joint map (``export``, floating_map.FloatingMap) read through a user's
    :class:`attach.JointMap` (``joint_map``): the roles' values are the export's qpos."""

    def __init__(self, export, joint_map):
        self.export, self.joint_map, self.legs = export, joint_map, export.legs
        self.qpos = np.array([export.qpos[r] for r in joint_map.roles])
        self.dofs = np.array([export.dof[r] for r in joint_map.roles])

    def read(self, qpos, qvel, stance, q_guess):
        """zmpkit's (q, dq) with stance leg ``stance`` of the user's ``qpos``, ``qvel``."""
        return self.read_roles(self.joint_map.values(qpos), self.joint_map.rates(qvel), stance, q_guess)

    def read_roles(self, values, rates, stance, q_guess):
        """zmpkit's (q, dq) with stance leg ``stance`` of the roles' ``values`` and ``rates``."""
        qpos, qvel = np.zeros(self.export.nq), np.zeros(self.export.nv)
        qpos[self.qpos], qvel[self.dofs] = values, rates
        return self.export.read(qpos, qvel, stance, q_guess)

    def roles(self, q, dq, stance=LEGS[0], planted=0.0):
        """The roles' (values, rates) at zmpkit's (q, dq), leg ``stance`` flat at x = ``planted``."""
        qpos, qvel, _ = self.export.motion(q, dq, np.zeros(len(q)), stance, planted)
        return qpos[self.qpos], qvel[self.dofs]


class AttachedPlant(Floating):
    """:class:`plants.Floating` on a user's file (``attached``, :func:`attach.attach`)."""

    restores_bias = False  # the user's file steps as MuJoCo's own mj_step, whatever its contact

    def __init__(self, attached, name, model, q, dq, export, swings, constants):
        if attached.name != name:
            raise ValueError(f"option 'plant': the file {attached.path.name} is attached as {attached.name}, "
                             f"the walk is {name}'s")
        if not np.array_equal(attached.leg.p, model.p):
            raise ValueError(f"option 'plant': the file {attached.path.name} was checked against {attached.leg!r}, "
                             f"the walk's parameters are {model!r}")
        mujoco = import_mujoco()
        mj = attached.mj
        data = mujoco.MjData(mj)  # each walk its own, from MuJoCo's reset
        if abs(mj.opt.timestep - export["timestep"]) > 1e-15:
            raise ValueError(f"option 'plant': the file {attached.path.name} steps {mj.opt.timestep:g} s, the walk "
                             f"dt / substeps = {export['timestep']:g} s: give dt and substeps to match")
        reference, _, _ = compile_model(name, base="floating", stance=(q, dq), **export)  # its joint map's addresses
        _Plant.__init__(self, mj, data, model, constants)
        self.attached, jmap = attached, attached.map
        self.map = _ThroughMap(floating_map(reference, model), jmap)
        jmap.set(data, *self.map.roles(q, dq))
        mujoco.mj_forward(mj, data)
        self.swings, self.legs = swings, LEGS
        self.body = {leg: int(attached.feet[leg][0]) for leg in LEGS}
        self.sole = {leg: int(attached.feet[leg][1]) for leg in LEGS}
        self.ankle_of = {self.body[leg]: attached.ankles[leg] for leg in LEGS}
        self.motor = dict(zip(jmap.roles[3:], jmap.actuators.tolist()))
        self.scale = np.zeros(mj.nu)
        self.scale[jmap.actuators] = jmap.ctrl_scale
        self.pitch_role = jmap.roles.index("root_pitch")
        self.trunk_inertia, self.imu_turn = attached.trunk_inertia, attached.imu_turn
        self.foot_inertia = {leg: attached.foot_inertia[leg] for leg in LEGS}
        self.weight = float(mj.body_subtreemass[attached.trunk] * -mj.opt.gravity[2])
        self.planted = 0.0
        self.derived = {j: k for k, j in enumerate(model_entry(name)["mjcf"]["joints"])}
        self.n_stance = self.map.legs.count
        self.forces = {leg: self.force_map(leg) for leg in LEGS}

    @property
    def push_body(self):
        """The body a push acts on: the file's trunk."""
        return int(self.attached.trunk)

    # the robot's senses (runtime/mujoco/measurement.py): the file's own sensors, mapped by role
    def sensor_feet(self):
        """Each foot as its sensor reads it: the file's foot body, its mass, the ankle's height above the sole."""
        a = self.attached
        return {leg: (int(a.feet[leg][0]), a.foot_mass[leg], a.ankle_height) for leg in LEGS}

    def sensor_names(self):
        """The file's sensors of the senses' roles (attach's ``sensors``): a role the map lacks is one line."""
        a, mj = self.attached, self.mj
        roles = sensor_roles(self.map.joint_map.roles, LEGS)
        missing = [role for role in roles if role not in a.sensor_names]
        if missing:
            raise ValueError(f"option 'sensors': the file {a.path.name}'s sensor map lacks role {missing[0]!r} "
                             f"(attach its sensors={{role: sensor}}: {', '.join(roles)})")
        role_of = {joint: role for role, joint in a.joints.items()}
        motors = [mj.joint(int(mj.actuator_trnid[k][0])).name for k in range(mj.nu)]  # Senses' encoders
        return SensorNames({j: a.sensor_names[f"{role_of[j]}_pos"] for j in motors},
                           (a.sensor_names["imu_quat"], a.sensor_names["imu_gyro"]),
                           {leg: (a.sensor_names[f"{leg}_force"], a.sensor_names[f"{leg}_torque"]) for leg in LEGS})

    def sensed_state(self, values, rates, pitch, pitch_rate, q_guess):
        """(q, dq) of the encoders' readings of the file's joints (``values``, ``rates`` {joint: value}),
        each role's value sign x reading + offset (the joint map's), and the trunk's ``pitch``: root_pitch's value."""
        mj, jmap = self.mj, self.map.joint_map
        qpos, qvel = np.zeros(mj.nq), np.zeros(mj.nv)
        for joint, value in values.items():
            j = mj.joint(joint)
            qpos[j.qposadr[0]], qvel[j.dofadr[0]] = value, rates[joint]
        roles, role_rates = jmap.values(qpos), jmap.rates(qvel)
        roles[:self.pitch_role] = role_rates[:self.pitch_role] = 0.0  # the root's slides: no sensor, not read
        roles[self.pitch_role], role_rates[self.pitch_role] = pitch, pitch_rate
        return self.map.read_roles(roles, role_rates, self.stance, q_guess)

    def settle(self):
        """bridge.settle on the file's root_z (its first guess SINK into the ground, whichever way the slide points)."""
        jmap, i = self.map.joint_map, self.map.joint_map.roles.index("root_z")
        dof = int(jmap.dofs[i])
        self.data.qpos[jmap.qpos[i]] += (1.0 - jmap.sign[i]) * SINK  # settle sinks qpos by SINK: down along -z
        return settle(self.mj, self.data, dofs=[dof], eps=[1e-9 * jmap.sign[i]])

    def drive(self, forces):
        self.data.ctrl[:] = self.scale * forces

    def trunk_pitch(self):
        jmap, i = self.map.joint_map, self.pitch_role
        return (jmap.sign[i] * self.data.qpos[jmap.qpos[i]] + jmap.offset[i],
                jmap.sign[i] * self.data.qvel[jmap.dofs[i]])

    def ankle_point(self, foot):
        return self.data.xanchor[self.ankle_of[foot]].copy()

    def trunk_point(self):
        return self.data.xanchor[self.attached.hip].copy()
