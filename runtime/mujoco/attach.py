"""Any user's MJCF (issue 31): a robot file the user wrote, driven as model NAME's floating-base plant.

``attach(path, model=NAME, joints={role: joint}, feet={leg: sole geom}, sensors={role: sensor})``
reads the file with MuJoCo, maps its names onto the floating layout's roles (the joints of the
floating export, runtime/mujoco/floating.py: ``root_x``, ``root_z``, ``root_pitch`` and per leg its
joints from the hip down, :func:`floating_map.leg_joints`) and checks it against the declaration
(the legs the floating export is built from, :func:`legs.legs`), each disagreement one ValueError
naming the file, the role and the user's name:

- every role mapped to a joint of the file of the role's kind (the root's x and z slides, every
  other a hinge), no other moving joint in the file, and the layout's tree: the root's three joints
  on one body (the trunk), its slides before its hinge, each leg joint's body hung from the previous
  role's (bodies without joints welded to their parent count as the parent's);
- every axis along the role's at qpos0 (a hinge's +-y, the slides' +-x and +-z, within
  AXIS_TOLERANCE): the sign is the role's value's;
- the tree planar at qpos0 (every moving body turned about y alone), the root's hinge at the hips;
- each leg segment's length (the distance in the x-z plane between its joints' anchors at qpos0)
  within LENGTH_TOLERANCE of the declaration's, and each part's mass within MASS_TOLERANCE, its
  centre within LENGTH_TOLERANCE of the declared (a segment's in its link frame, the trunk's at the
  hips, a foot's at its ankle); rotational inertia is not checked: the declaration's point masses
  have none, which no user's body has (the dynamics agreement test compares it with the export's);
- each sole a box on its foot, not turned in the foot body's frame (the foot's pitch is the sole's),
  its underside the declared ankle height below the ankle, both soles alike: their heel and toe
  (from the ankle, in the sole's frame) are the plant's sole;
- one motor (ctrl = gain x gear x the joint force, no bias or dynamics) on each leg joint, none on the root;
- with ``sensors``, every sensor role of the floating layout (the export's sensors, issue 31):
  ``{role}_pos`` a jointpos on each
  leg joint, ``imu_quat`` a framequat and ``imu_gyro`` a gyro on the trunk, their frames turned
  about y alone, ``{leg}_force`` and ``{leg}_torque`` at a site at each ankle on the foot's body
  (the senses read them by role: attached_plant.py).

The user's joint zero need not be the layout's (legs straight down under an upright trunk, the feet
level): each role's value is sign x qpos + offset, the offset the constant that makes it the layout's
value at qpos0 (:class:`JointMap`, computed once)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import load
from .attached_plant import AttachedPlant
from .bridge import pitch
from .catalog import model_entry
from .engine import import_mujoco
from .floating_map import LEGS, ROOT, leg_joints
from .legs import legs as legs_of
from .mjcf_sensors import sensor_roles

LENGTH_TOLERANCE = 1e-6  # m: a segment's length, a part's centre, the sole's height
MASS_TOLERANCE = 1e-6  # kg: a part's mass
AXIS_TOLERANCE = 1e-9  # a joint's unit axis in the world from the role's


@dataclass(frozen=True)
class JointMap:
    """The map between the user's MuJoCo state and the roles' (the floating export's joint values),
    data computed once: per role (``roles``' order) its joint's qpos and dof addresses, ``sign`` (+-1, the user's axis
    along the role's or against it) and ``offset``: value = sign * qpos + offset, rate = sign * qvel;
    per leg role (``roles[3:]``) its motor ``actuators`` and ``ctrl_scale``: ctrl = scale * the force."""
    roles: tuple
    qpos: np.ndarray
    dofs: np.ndarray
    sign: np.ndarray
    offset: np.ndarray
    actuators: np.ndarray
    ctrl_scale: np.ndarray

    def values(self, qpos):
        """The roles' values of the user's ``qpos``."""
        return self.sign * qpos[self.qpos] + self.offset

    def rates(self, qvel):
        return self.sign * qvel[self.dofs]

    def set(self, data, values, rates):
        """The user's qpos and qvel of the roles' ``values`` and ``rates`` (every other joint untouched)."""
        data.qpos[self.qpos] = self.sign * (np.asarray(values, float) - self.offset)
        data.qvel[self.dofs] = self.sign * np.asarray(rates, float)

    def apply(self, data, forces):
        """``data.ctrl`` of the leg roles' joint ``forces``."""
        data.ctrl[self.actuators] = self.ctrl_scale * np.asarray(forces, float)

    def matrix(self, M):
        """A user's nv x nv matrix (mj_fullM's) over the roles."""
        return np.outer(self.sign, self.sign) * M[np.ix_(self.dofs, self.dofs)]

    def vector(self, f):
        """A user's generalised force (qfrc_bias, say) over the roles."""
        return self.sign * f[self.dofs]


@dataclass
class Attached:
    """A user's robot file attached as model ``name``'s plant: the compiled ``mj`` and its ``data``,
    the bound model ``leg``, the :class:`JointMap`, per leg its foot body and sole geom ids
    (``feet``) and ankle joint id (``ankles``), the trunk body and a hip joint (the trunk point is
    its anchor), the sole (``heel``, ``toe`` from the ankle), per sensor role (sensor address,
    dimension), and the inertias about y the servos hold (plants.Floating): the trunk's about its
    centre, each foot's about its ankle. For the senses (attached_plant): ``joints`` {role: the
    file's joint}, ``sensor_names`` {sensor role: the file's sensor}, each foot's mass (its rigid
    part's), the ankle's height above the soles, and ``imu_turn``, the IMU frame's fixed pitch on the
    trunk (the trunk's pitch, root_pitch's value, is the IMU's less it)."""
    name: str
    path: Path
    mj: object
    data: object
    leg: object
    map: JointMap
    feet: dict
    ankles: dict
    trunk: int
    hip: int
    heel: float
    toe: float
    sensors: dict
    trunk_inertia: float
    foot_inertia: dict
    joints: dict
    sensor_names: dict
    foot_mass: dict
    ankle_height: float
    imu_turn: float

    def plant(self, name, model, q, dq, export, swings, constants):
        """The MuJoCo walk's plant of this file (the driver's, plants.PLANTS' signature)."""
        return AttachedPlant(self, name, model, q, dq, export, swings, constants)


def attach(mjcf_path, model, joints, feet, sensors=None, **params):
    """The user's robot file ``mjcf_path`` as model ``model``'s floating-base plant (see the module's
    docstring for what is mapped and checked): ``joints`` {role: the file's joint}, ``feet`` {leg: the
    file's sole geom}, ``sensors`` {sensor role: the file's sensor} or None; ``params`` override the
    model's parameters (:func:`zmpkit.runtime.load`), which the file is checked against."""
    mujoco = import_mujoco()
    path = Path(mjcf_path)
    if not path.is_file():
        raise ValueError(f"attach: no MJCF file {str(path)!r}")
    try:
        mj = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as error:
        raise ValueError(f"{path.name}: MuJoCo cannot read it: {str(error).strip().splitlines()[0]}") from None
    leg = load(model, **params)
    layout = _layout(model, leg)
    file = _File(mujoco, mj, path.name)
    ids = file.joints(layout.roles, joints)
    data = mujoco.MjData(mj)
    data.qpos[:] = mj.qpos0
    mujoco.mj_kinematics(mj, data)
    sign = file.signs(layout.roles, ids, data)
    file.tree(layout, ids, data)
    soles = file.soles(layout, ids, feet, data)
    zero = file.geometry(layout, ids, soles, data)
    qpos = np.array([mj.jnt_qposadr[j] for j in ids])
    actuators, scale = file.motors(layout.roles, ids)
    mapping = JointMap(layout.roles, qpos, np.array([mj.jnt_dofadr[j] for j in ids]), sign,
                       zero - sign * mj.qpos0[qpos], actuators, sign[len(ROOT):] * scale)
    heel, toe, height = soles[LEGS[0]][2:]  # both soles alike (checked)
    role_of = dict(zip(layout.roles, ids))
    ankles = {side: role_of[segments[-1].lower] for side, segments in layout.legs.items()}
    trunk = int(mj.jnt_bodyid[role_of["root_pitch"]])
    found, turn = ({}, 0.0) if sensors is None else file.sensors(layout, ids, soles, sensors)
    return Attached(model, path, mj, mujoco.MjData(mj), leg, mapping, {side: soles[side][:2] for side in soles},
                    ankles, trunk, role_of[layout.legs[LEGS[0]][0].upper], heel, toe, found,
                    file.inertia(trunk, data), {side: file.inertia(soles[side][0], data, data.xanchor[ankles[side]])
                                                for side in soles},
                    {role: mj.joint(j).name for role, j in role_of.items()}, dict(sensors or {}),
                    {side: float(file._part(soles[side][0], data)[0]) for side in soles}, height, turn)


@dataclass(frozen=True)
class _Segment:
    """A leg segment from the hip down: its upper and lower joint roles, its length, and its
    declared mass and the mass's centre (x, z) from its lower joint, z up the segment."""
    upper: str
    lower: str
    length: float
    mass: float
    centre: tuple


@dataclass(frozen=True)
class _Layout:
    roles: tuple
    legs: dict  # leg -> its _Segments from the hip down
    trunk_mass: float
    foot_mass: float
    ankle_height: float


def _layout(name, leg):
    """The floating layout of model ``name`` (``leg``: the bound model) as attach checks a file
    against it, from :func:`legs.legs` (the export's own reading of the declaration). A model
    whose legs slide or that declares no feet is refused in one line: attach maps hinged bipeds."""
    chain = model_entry(name)["mjcf"]
    geometry = [np.atleast_1d(np.asarray(v, float)) for v in leg.mjcf_geometry()]
    legs = legs_of(name, chain, geometry)
    if not legs.biped or legs.foot_mass is None:
        raise ValueError(f"model {name!r}: attach maps a biped that declares its feet; {name} is none")
    if any(seg.slide for seg in legs.segments):
        raise ValueError(f"model {name!r}: attach maps hinged legs; {name}'s legs slide")
    by_side, roles = {}, list(ROOT)
    for side in LEGS:
        joints = [j[0] for j in leg_joints(legs, side)]  # the hip, then each segment's lower hinge
        roles += joints
        segments = []
        for upper, lower, seg in zip(joints, joints[1:], reversed(legs.segments)):
            m = sum(p.mass for p in seg.parts)
            centre = ((sum(p.mass * p.x for p in seg.parts) / m, sum(p.mass * p.a0 for p in seg.parts) / m)
                      if m > 0 else (0.0, seg.length / 2))
            segments.append(_Segment(upper, lower, seg.length, m, centre))
        by_side[side] = tuple(segments)
    return _Layout(tuple(roles), by_side, sum(p.mass for p in legs.trunk), legs.foot_mass, float(geometry[6][0]))


class _File:
    """The checks of one compiled user file ``mj`` (named ``file`` in every error line)."""

    def __init__(self, mujoco, mj, file):
        self.mujoco, self.mj, self.file = mujoco, mj, file
        self.owner = [self._owner(b) for b in range(mj.nbody)]  # each body's rigid part: the nearest jointed body

    def _owner(self, b):
        while b and not self.mj.body_jntnum[b]:
            b = self.mj.body_parentid[b]
        return b

    def _fail(self, what):
        raise ValueError(f"{self.file}: {what}")

    def joints(self, roles, given):
        """The file's joint id of each role: every role mapped, each to a joint of the role's kind, no
        moving joint of the file left out."""
        if not isinstance(given, dict):
            self._fail(f"joints must be a dict {{role: joint name}}, got {type(given).__name__}")
        unknown = sorted(set(given) - set(roles))
        if unknown:
            self._fail(f"joints: no role {unknown[0]!r} in the floating layout (roles: {', '.join(roles)})")
        missing = [r for r in roles if r not in given]
        if missing:
            self._fail(f"joints: role {missing[0]!r} is not mapped (roles: {', '.join(roles)})")
        mj, kinds = self.mj, self.mujoco.mjtJoint
        ids = []
        for role in roles:
            try:
                j = mj.joint(given[role]).id
            except (KeyError, TypeError):
                self._fail(f"joints: role {role!r} -> {given[role]!r}: no joint of that name in the file")
            want = kinds.mjJNT_SLIDE if role in ROOT[:2] else kinds.mjJNT_HINGE
            if mj.jnt_type[j] != want:
                self._fail(f"joint {given[role]!r} (role {role}) is a {_kind(mj.jnt_type[j])}, "
                           f"the role a {_kind(want)}")
            ids.append(j)
        if len(set(ids)) < len(ids):
            twice = next(given[r] for r in roles if [given[s] for s in roles].count(given[r]) > 1)
            self._fail(f"joints: joint {twice!r} is mapped to two roles")
        left = [mj.joint(j).name or f"#{j}" for j in range(mj.njnt) if j not in ids]
        if left:
            self._fail(f"joint {left[0]!r} is in no role: the floating layout has only the roles' joints")
        return ids

    def signs(self, roles, ids, data):
        """+-1 per role: its joint's world axis at qpos0 along the role's (x, z, else y) or against it."""
        signs = []
        for role, j in zip(roles, ids):
            want = {"root_x": 0, "root_z": 2}.get(role, 1)
            axis = data.xaxis[j]
            s = math.copysign(1.0, axis[want])
            if np.abs(axis - s * np.eye(3)[want]).max() > AXIS_TOLERANCE:
                self._fail(f"joint {self.mj.joint(j).name!r} (role {role}): its axis at qpos0 is "
                           f"({', '.join(f'{a:.6g}' for a in axis)}), not +-{'xyz'[want]}")
            signs.append(s)
        return np.array(signs)

    def tree(self, layout, ids, data):
        """The layout's tree: the root's joints on the trunk, slides first; each leg joint's body
        hung from its upper role's; every moving body turned about y alone at qpos0."""
        mj = self.mj
        role_of = dict(zip(layout.roles, ids))
        name = {r: mj.joint(j).name for r, j in role_of.items()}
        trunk = mj.jnt_bodyid[role_of["root_x"]]
        for role in ROOT:
            if mj.jnt_bodyid[role_of[role]] != trunk:
                self._fail(f"joint {name[role]!r} (role {role}) is not on the body of {name['root_x']!r}: the "
                           "root's three joints move the trunk")
        if not role_of["root_x"] < role_of["root_pitch"] > role_of["root_z"]:
            self._fail(f"joint {name['root_pitch']!r} (role root_pitch) comes before a root slide: the slides "
                       "would move along the turned trunk")
        for side, segments in layout.legs.items():
            above = ["root_pitch"] + [seg.upper for seg in segments]
            for role, parent in zip([seg.upper for seg in segments] + [segments[-1].lower], above):
                body = mj.jnt_bodyid[role_of[role]]
                if mj.body_jntnum[body] != 1:
                    self._fail(f"joint {name[role]!r} (role {role}) shares its body with another joint")
                if self.owner[mj.body_parentid[body]] != mj.jnt_bodyid[role_of[parent]]:
                    self._fail(f"joint {name[role]!r} (role {role}) does not hang from the body of "
                               f"{name[parent]!r} (role {parent})")
        for b in range(1, mj.nbody):
            R = data.xmat[b].reshape(3, 3)
            if abs(R[1, 1] - 1.0) > AXIS_TOLERANCE:
                self._fail(f"body {mj.body(b).name or b!r} is turned out of the x-z plane at qpos0: "
                           "the layout is planar")

    def soles(self, layout, ids, feet, data):
        """Per leg (foot body, sole geom, heel, toe, the ankle's height above the underside): the sole a
        box on the ankle's body, its underside the declared ankle height below the ankle, both soles alike."""
        mj, types = self.mj, self.mujoco.mjtGeom
        if not isinstance(feet, dict) or sorted(feet) != sorted(layout.legs):
            self._fail(f"feet must be {{leg: sole geom}} for the legs {', '.join(layout.legs)}, got {feet!r}")
        role_of = dict(zip(layout.roles, ids))
        soles = {}
        for side, segments in layout.legs.items():
            try:
                g = mj.geom(feet[side]).id
            except (KeyError, TypeError):
                self._fail(f"feet: {side} -> {feet[side]!r}: no geom of that name in the file")
            ankle = role_of[segments[-1].lower]
            foot = mj.jnt_bodyid[ankle]
            if self.owner[mj.geom_bodyid[g]] != foot:
                self._fail(f"sole {feet[side]!r} ({side}) is not on the body of the ankle {mj.joint(ankle).name!r}")
            if mj.geom_type[g] != types.mjGEOM_BOX:
                self._fail(f"sole {feet[side]!r} ({side}) is not a box")
            if abs(pitch(data, foot) - math.atan2(*data.geom_xmat[g].reshape(3, 3)[0, [2, 0]])) > AXIS_TOLERANCE:
                self._fail(f"sole {feet[side]!r} ({side}) is turned in its foot's frame: the foot body's frame "
                           "must be the sole's (the foot's pitch is the sole's)")
            R = data.geom_xmat[g].reshape(3, 3)
            a = R.T @ (data.xanchor[ankle] - data.geom_xpos[g])  # the ankle in the sole's frame
            half = mj.geom_size[g]
            height = a[2] + half[2]
            if abs(height - layout.ankle_height) > LENGTH_TOLERANCE:
                self._fail(f"sole {feet[side]!r} ({side}): the ankle is {height:.6g} m above its underside, the "
                           f"declaration's {layout.ankle_height:.6g} m (tolerance {LENGTH_TOLERANCE:g} m)")
            soles[side] = (foot, g, float(-half[0] - a[0]), float(half[0] - a[0]), float(height))
        first, *others = soles.values()
        for side, sole in zip(list(soles)[1:], others):
            if max(abs(sole[k] - first[k]) for k in (2, 3, 4)) > LENGTH_TOLERANCE:
                self._fail(f"soles {feet['left']!r} and {feet[side]!r} differ: heel and toe {first[2]:.6g}, "
                           f"{first[3]:.6g} and {sole[2]:.6g}, {sole[3]:.6g} m from the ankle")
        return soles

    def _part(self, body, data):
        """(mass, centre in the world) of the rigid part of jointed ``body``: it and its welded bodies."""
        members = [b for b in range(self.mj.nbody) if self.owner[b] == body]
        m = sum(self.mj.body_mass[b] for b in members)
        return m, sum(self.mj.body_mass[b] * data.xipos[b] for b in members) / m

    def inertia(self, body, data, about=None):
        """The rotational inertia about y of the rigid part of jointed ``body`` (it and its welded
        bodies) about the point ``about`` (default its centre of mass), from the world frames at qpos0."""
        members = [b for b in range(self.mj.nbody) if self.owner[b] == body]
        about = self._part(body, data)[1] if about is None else about
        total = 0.0
        for b in members:
            R = data.ximat[b].reshape(3, 3)
            offset = (data.xipos[b] - about)[[0, 2]]
            total += (R @ np.diag(self.mj.body_inertia[b]) @ R.T)[1, 1] + self.mj.body_mass[b] * offset @ offset
        return float(total)

    def _mass(self, what, mass, want):
        if abs(mass - want) > MASS_TOLERANCE:
            self._fail(f"{what} weighs {mass:.6g} kg, the declaration's {want:.6g} kg "
                       f"(tolerance {MASS_TOLERANCE:g} kg)")

    def _centre(self, what, at, want, where):
        if math.dist(at, want) > LENGTH_TOLERANCE:
            self._fail(f"{what} has its centre of mass {math.dist(at, want):.6g} m from {where} (tolerance "
                       f"{LENGTH_TOLERANCE:g} m)")

    def geometry(self, layout, ids, soles, data):
        """Each segment's length and every part's mass and centre against the declaration; returns
        each role's value at qpos0 (the root's the hips' position and the trunk's pitch; a hinge's its
        child's turn from its parent, a segment's turn the direction from its lower anchor to its upper)."""
        mj = self.mj
        role_of = dict(zip(layout.roles, ids))
        name = {r: mj.joint(j).name for r, j in role_of.items()}
        xz = lambda role: data.xanchor[role_of[role]][[0, 2]]  # noqa: E731
        hip = xz(layout.legs[LEGS[0]][0].upper)  # the trunk point: the hips (checked together below)
        trunk = mj.jnt_bodyid[role_of["root_pitch"]]
        for side, segments in layout.legs.items():
            away = math.dist(xz(segments[0].upper), xz("root_pitch"))
            if away > LENGTH_TOLERANCE:
                self._fail(f"joint {name['root_pitch']!r} (role root_pitch) is not at the hip "
                           f"{name[segments[0].upper]!r} ({away:.6g} m away): root_x and root_z would not be the "
                           "trunk point's")
        mass, at = self._part(trunk, data)
        self._mass(f"the trunk (body {mj.body(trunk).name!r})", mass, layout.trunk_mass)
        self._centre(f"the trunk (body {mj.body(trunk).name!r})", at[[0, 2]], hip, "the hips")
        trunk_pitch = pitch(data, trunk)
        zero = {"root_x": hip[0], "root_z": hip[1], "root_pitch": trunk_pitch}
        for side, segments in layout.legs.items():
            above = trunk_pitch
            for seg in segments:
                upper, lower = xz(seg.upper), xz(seg.lower)
                length = math.dist(upper, lower)
                what = f"the {side} leg's segment {name[seg.upper]!r} -> {name[seg.lower]!r}"
                if abs(length - seg.length) > LENGTH_TOLERANCE:
                    self._fail(f"{what} is {length:.6g} m long, the declaration's {seg.length:.6g} m (tolerance "
                               f"{LENGTH_TOLERANCE:g} m)")
                up = (upper - lower) / length  # the link frame's z: up the segment
                mass, at = self._part(mj.jnt_bodyid[role_of[seg.upper]], data)
                self._mass(what, mass, seg.mass)
                r = at[[0, 2]] - lower
                self._centre(what, (r @ [up[1], -up[0]], r @ up), seg.centre, "the declared")
                turn = math.atan2(up[0], up[1])
                zero[seg.upper] = turn - above
                above = turn
            foot, sole = soles[side][:2]
            mass, at = self._part(foot, data)
            what = f"the {side} foot (body {mj.body(foot).name!r})"
            self._mass(what, mass, layout.foot_mass)
            self._centre(what, at[[0, 2]], xz(segments[-1].lower), "its ankle")
            R = data.geom_xmat[sole].reshape(3, 3)
            zero[segments[-1].lower] = math.atan2(R[0, 2], R[0, 0]) - above
        return np.array([zero[r] for r in layout.roles])

    def motors(self, roles, ids):
        """Per leg role its motor's id and 1 / (gain x gear); no actuator on the root."""
        mj, m = self.mj, self.mujoco
        on = {}
        for a in range(mj.nu):
            if mj.actuator_trntype[a] == m.mjtTrn.mjTRN_JOINT:
                on.setdefault(int(mj.actuator_trnid[a][0]), []).append(a)
        actuators, scale = [], []
        for role, j in zip(roles, ids):
            found = on.get(j, [])
            jname = mj.joint(j).name
            if role in ROOT:
                if found:
                    self._fail(f"actuator {mj.actuator(found[0]).name!r} drives the root joint {jname!r} "
                               f"(role {role}): the floating base is not driven")
                continue
            if len(found) != 1:
                self._fail(f"joint {jname!r} (role {role}) has {len(found)} actuators: a leg joint has one motor")
            a = found[0]
            gain = mj.actuator_gainprm[a][0] * mj.actuator_gear[a][0]
            if (mj.actuator_dyntype[a] != m.mjtDyn.mjDYN_NONE or mj.actuator_gaintype[a] != m.mjtGain.mjGAIN_FIXED
                    or mj.actuator_biastype[a] != m.mjtBias.mjBIAS_NONE or gain == 0):
                self._fail(f"actuator {mj.actuator(a).name!r} on joint {jname!r} (role {role}) is not a motor "
                           "(ctrl a joint force: no bias, no dynamics)")
            actuators.append(a)
            scale.append(1.0 / gain)
        return np.array(actuators, int), np.array(scale)

    def sensors(self, layout, ids, soles, given):
        """(per sensor role (sensor_roles) its (address, dimension), the IMU's fixed pitch on the
        trunk): each sensor of the role's type on the role's object (an encoder its joint, the IMU
        the trunk, turned about y alone, a 6-axis sensor at its ankle, on the foot's body: MuJoCo's
        force sensor reads the site's body's from its parent)."""
        mj, kinds, objs = self.mj, self.mujoco.mjtSensor, self.mujoco.mjtObj
        roles = sensor_roles(layout.roles, layout.legs)
        if not isinstance(given, dict):
            self._fail(f"sensors must be a dict {{sensor role: sensor name}}, got {type(given).__name__}")
        unknown = sorted(set(given) - set(roles))
        if unknown:
            self._fail(f"sensors: no sensor role {unknown[0]!r} in the floating layout (roles: {', '.join(roles)})")
        role_of = dict(zip(layout.roles, ids))
        trunk = mj.jnt_bodyid[role_of["root_x"]]
        self._data = self.mujoco.MjData(mj)  # at qpos0, its sensors evaluated
        self.mujoco.mj_forward(mj, self._data)
        found = {}
        for role in roles:
            if role not in given:
                self._fail(f"sensors: role {role!r} is not mapped (roles: {', '.join(roles)})")
            try:
                s = mj.sensor(given[role]).id
            except (KeyError, TypeError):
                self._fail(f"sensors: role {role!r} -> {given[role]!r}: no sensor of that name in the file")
            if role.endswith("_pos"):
                kind, on = kinds.mjSENS_JOINTPOS, (int(objs.mjOBJ_JOINT), int(role_of[role[:-4]]))
            elif role.startswith("imu"):
                kind, on = (kinds.mjSENS_FRAMEQUAT if role == "imu_quat" else kinds.mjSENS_GYRO), trunk
            else:
                side, what = role.split("_")
                kind, on = (kinds.mjSENS_FORCE if what == "force" else kinds.mjSENS_TORQUE), soles[side][0]
            where = (int(mj.sensor_objtype[s]), int(mj.sensor_objid[s]))
            if mj.sensor_type[s] != kind or (where != on if isinstance(on, tuple) else self._body(*where) != on):
                target = (f"joint {mj.joint(on[1]).name!r}" if isinstance(on, tuple) else f"body {mj.body(on).name!r}")
                self._fail(f"sensor {given[role]!r} (role {role}) is not a {kind.name[7:].lower()} on {target}")
            if not role.startswith("imu") and not role.endswith("_pos"):
                site, ankle = int(mj.sensor_objid[s]), role_of[layout.legs[side][-1].lower]
                if mj.site_bodyid[site] != on:
                    self._fail(f"sensor {given[role]!r} (role {role}) is at site {mj.site(site).name!r} on a body "
                               f"welded to {mj.body(on).name!r}, not on it: its force would be that body's")
                away = math.dist(self._data.site_xpos[site], self._data.xanchor[ankle])
                if away > LENGTH_TOLERANCE:
                    self._fail(f"sensor {given[role]!r} (role {role}) is {away:.6g} m from the ankle "
                               f"{mj.joint(ankle).name!r} (tolerance {LENGTH_TOLERANCE:g} m): the sole's wrench is "
                               "read at the ankle")
            found[role] = (int(mj.sensor_adr[s]), int(mj.sensor_dim[s]))
        return found, self._imu_turn(given, trunk)

    def _imu_turn(self, given, trunk):
        """The IMU frame's pitch on the trunk at qpos0; its frames (the framequat's, the gyro's site)
        turned about y alone, or the IMU's pitch and rate would not be the trunk's."""
        data, mj = self._data, self.mj
        quat = data.sensordata[mj.sensor(given["imu_quat"]).adr[0]:][:4]
        R = np.zeros(9)
        self.mujoco.mju_quat2Mat(R, quat)
        for role, y in (("imu_quat", R.reshape(3, 3)[1, 1]),
                        ("imu_gyro", data.site_xmat[mj.sensor(given["imu_gyro"]).objid[0]].reshape(3, 3)[1, 1])):
            if abs(y - 1.0) > AXIS_TOLERANCE:
                self._fail(f"sensor {given[role]!r} (role {role}) is turned out of the x-z plane at qpos0: its "
                           "pitch would not be the trunk's")
        R = R.reshape(3, 3)
        return float(math.remainder(math.atan2(R[0, 2], R[0, 0]) - pitch(data, trunk), 2 * math.pi))

    def _body(self, objtype, objid):
        """The rigid part (its jointed body) an object of a sensor is on."""
        objs, mj = self.mujoco.mjtObj, self.mj
        body = {objs.mjOBJ_SITE: lambda: mj.site_bodyid[objid], objs.mjOBJ_GEOM: lambda: mj.geom_bodyid[objid],
                objs.mjOBJ_BODY: lambda: objid, objs.mjOBJ_XBODY: lambda: objid}.get(objtype, lambda: -1)()
        return self.owner[body] if body >= 0 else -1


def _kind(jtype):
    return {0: "free joint", 1: "ball joint", 2: "slide", 3: "hinge"}[int(jtype)]
