"""The joint map between zmpkit's (q, dq), with stance leg L, and the floating tree's qpos/qvel
(issue 31; the layout of runtime/mujoco/floating.py), from the chain's geometry alone.

zmpkit's coordinates are in the stance foot's frame: the derived joint values s = joint_map(q)
(relative angles and lengths from q = 0, derive/chain.py) give each chain segment k its angle
phi_k = phi_parent + angle_k + s_hinge_k from the upward vertical and its length L_k = length_k +
s_slide_k. A floating leg's segment i points up from its lower point at psi_i: the stance part's
phi_i, or the swing part's mirror phi_(2n-1-i) turned half a turn. The floating tree's joints are
relative turns (child from parent about +y) and slides:

    root (x, z) = the hip, ankle + sum_i L_i (sin psi_i, cos psi_i) of the stance leg, the ankle at
    (planted x, ankle height); root_pitch = 0 (the trunk upright);
    {L}_hip = psi_top - pitch;  {L}_hinge_i = psi_(i-1) - psi_i (i >= 1);  {L}_hinge0 = -psi_0 (the
    foot flat, or level);  {L}_slide_i = L_i - length_i;  a rider's slide = (1 - share) {L}_slide_i.

Read back, the angles are taken from the stance foot's own pitch, so q is what zmpkit's model
measures (its trunk pitch is not a coordinate: the floating tree's extra degree of freedom)."""
from __future__ import annotations

import math

import numpy as np

from .. import _zmpkit

LEGS = ("left", "right")
ROOT = ("root_x", "root_z", "root_pitch")


def other(leg):
    return LEGS[1 - LEGS.index(leg)]


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def leg_joints(legs, leg):
    """[(joint name, kind, segment i, share)] of one floating leg, hip first, in the tree's order:
    kind 'hip', 'hinge' (at segment i's lower end), 'slide' (segment i's) or 'rider'."""
    out = [(f"{leg}_hip", "hip", legs.count - 1, None)]
    for seg in reversed(legs.segments):
        if seg.slide:
            out.append((f"{leg}_slide{seg.index}", "slide", seg.index, None))
            out += [(f"{leg}_rider{seg.index}_{j}", "rider", seg.index, p.share)
                    for j, p in enumerate(p for p in seg.parts if 0.0 < p.share < 1.0)]
        if seg.hinge:
            out.append((f"{leg}_hinge{seg.index}", "hinge", seg.index, None))
    return out


class FloatingMap:
    """The map of model ``model`` (bound; its manifest ``chain``, its :class:`legs.Legs` ``legs``,
    ``ankle_height``) onto the compiled floating tree ``mj``."""

    def __init__(self, mj, model, chain, legs, ankle_height):
        self.model, self.legs, self.h = model, legs, float(ankle_height)
        self.n = len(chain["joints"])
        self.parents = [seg["parent"] for seg in chain["segments"]]
        self.lengths = np.array([legs.segments[min(k, 2 * legs.count - 1 - k)].length
                                 for k in range(len(chain["segments"]))])
        self.hinge_of = {k: chain["joints"].index(f"hinge{k}") for k in range(len(chain["segments"]))
                         if f"hinge{k}" in chain["joints"]}
        self.slide_of = {k: chain["joints"].index(f"slide{k}") for k in range(len(chain["segments"]))
                         if f"slide{k}" in chain["joints"]}
        names = [*ROOT, *(j[0] for leg in LEGS[:1 + legs.biped] for j in leg_joints(legs, leg))]
        self.qpos = {j: int(mj.joint(j).qposadr[0]) for j in names}
        self.dof = {j: int(mj.joint(j).dofadr[0]) for j in names}
        self.nq, self.nv = mj.nq, mj.nv

    # the chain's world angles and lengths of its joint values (and their rates, accelerations)
    def _chain(self, s, ds, dds):
        K = len(self.parents)
        phi, dphi, ddphi = np.zeros(K), np.zeros(K), np.zeros(K)
        for k, parent in enumerate(self.parents):
            base = (phi[parent], dphi[parent], ddphi[parent]) if parent >= 0 else (0.0, 0.0, 0.0)
            j = self.hinge_of.get(k)
            phi[k] = base[0] + self.legs.angles[k] + (s[j] if j is not None else 0.0)
            dphi[k] = base[1] + (ds[j] if j is not None else 0.0)
            ddphi[k] = base[2] + (dds[j] if j is not None else 0.0)
        length, dlength, ddlength = self.lengths.copy(), np.zeros(K), np.zeros(K)
        for k, j in self.slide_of.items():
            length[k] += s[j]
            dlength[k], ddlength[k] = ds[j], dds[j]
        return (phi, dphi, ddphi), (length, dlength, ddlength)

    def _legs(self, s, ds, dds):
        """Per leg {segment i: (psi, rate, acc), (length, rate, acc)}: the stance leg's and the swing part's mirror."""
        angles, lengths = self._chain(s, ds, dds)
        out = []
        for side in range(1 + self.legs.biped):
            ks = [seg.index if side == 0 else seg.mirror for seg in self.legs.segments]
            turn = 0.0 if side == 0 else math.pi
            out.append([((_wrap(angles[0][k] + turn), angles[1][k], angles[2][k]),
                         tuple(v[k] for v in lengths)) for k in ks])
        return out

    def _derived(self, q, dq, ddq):
        J = self.model.joint_jacobian(q).reshape(self.n, self.n)
        eps = 1e-6  # dJ/dt dq by central differences along dq (zero for the paper's affine maps)
        dJ = (self.model.joint_jacobian(q + eps * dq).reshape(self.n, self.n)
              - self.model.joint_jacobian(q - eps * dq).reshape(self.n, self.n)) / (2 * eps)
        return (np.asarray(self.model.joint_map(q), float), J @ dq, J @ ddq + dJ @ dq)

    def motion(self, q, dq, ddq, stance, planted=0.0):
        """(qpos, qvel, qacc) of the floating tree at zmpkit's (q, dq, ddq) with stance leg
        ``stance`` flat at x = ``planted``: the stance foot held (its acceleration zero), the trunk
        upright and still, the swing foot level."""
        q, dq, ddq = (np.asarray(v, float) for v in (q, dq, ddq))
        qpos, qvel, qacc = np.zeros(self.nq), np.zeros(self.nv), np.zeros(self.nv)
        legs = self._legs(*self._derived(q, dq, ddq))
        hip = np.array([planted, self.h]), np.zeros(2), np.zeros(2)
        for (psi, dpsi, ddpsi), (L, dL, ddL) in legs[0]:
            u, w = np.array([math.sin(psi), math.cos(psi)]), np.array([math.cos(psi), -math.sin(psi)])
            hip = (hip[0] + L * u, hip[1] + dL * u + L * dpsi * w,
                   hip[2] + (ddL - L * dpsi ** 2) * u + (2 * dL * dpsi + L * ddpsi) * w)
        for name, i in (("root_x", 0), ("root_z", 1)):
            qpos[self.qpos[name]], qvel[self.dof[name]], qacc[self.dof[name]] = (v[i] for v in hip)
        sides = LEGS if LEGS.index(stance) == 0 else LEGS[::-1]
        for leg, segments in zip(sides, legs):
            for name, kind, i, share in leg_joints(self.legs, leg):
                if kind == "hip":
                    value = segments[i][0]
                elif kind == "hinge":
                    below = segments[i - 1][0] if i > 0 else (0.0, 0.0, 0.0)  # the foot flat (level)
                    value = tuple(b - a for a, b in zip(segments[i][0], below))
                    value = (_wrap(value[0]), *value[1:])
                else:
                    L = segments[i][1]
                    value = (L[0] - self.legs.segments[i].length, *L[1:])
                    if kind == "rider":
                        value = tuple((1 - share) * v for v in value)
                qpos[self.qpos[name]], qvel[self.dof[name]], qacc[self.dof[name]] = value
        return qpos, qvel, qacc

    def jacobian(self, q, stance):
        """d qvel / d dq at q (qvel is linear in dq): nv x n."""
        zero = np.zeros(self.n)
        return np.stack([self.motion(q, e, zero, stance)[1] for e in np.eye(self.n)], axis=1)

    def read(self, qpos, qvel, stance, q_guess):
        """zmpkit's (q, dq) with stance leg ``stance`` of the floating tree's qpos/qvel, in the stance
        foot's frame (the compiled NAME_joint_state's Newton from ``q_guess``, as the stance-rooted
        plant reads it); all NaN where it does not converge."""
        psi, foot = {}, None
        sides = LEGS if LEGS.index(stance) == 0 else LEGS[::-1]
        pitch = (qpos[self.qpos["root_pitch"]], qvel[self.dof["root_pitch"]])
        value = lambda j: (qpos[self.qpos[j]], qvel[self.dof[j]])  # noqa: E731
        for side, leg in enumerate(sides[:1 + self.legs.biped]):
            turn = 0.0 if side == 0 else math.pi
            angle = tuple(a + b for a, b in zip(pitch, value(f"{leg}_hip")))
            for seg in reversed(self.legs.segments):  # down the leg: every segment hinged to the one below
                k = seg.index if side == 0 else seg.mirror
                psi[k] = (angle[0] + turn, angle[1])
                if seg.slide:
                    psi[("L", k)] = value(f"{leg}_slide{seg.index}")
                angle = tuple(a + b for a, b in zip(angle, value(f"{leg}_hinge{seg.index}")))
            if side == 0:
                foot = angle  # the stance foot's pitch: zmpkit's frame
        s, ds = np.zeros(self.n), np.zeros(self.n)
        for k, parent in enumerate(self.parents):
            base = (psi[parent][0], psi[parent][1]) if parent >= 0 else foot
            if k in self.hinge_of:
                s[self.hinge_of[k]] = _wrap(psi[k][0] - base[0] - self.legs.angles[k])
                ds[self.hinge_of[k]] = psi[k][1] - base[1]
            if k in self.slide_of:
                s[self.slide_of[k]], ds[self.slide_of[k]] = psi[("L", k)]
        _, q, dq = _zmpkit.joint_state(self.model.name, np.asarray(q_guess, float), s, ds, self.model.p)
        return q, dq
