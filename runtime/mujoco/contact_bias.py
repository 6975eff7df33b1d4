"""The floating plant's MuJoCo step with each contact's velocity-product acceleration restored.

MuJoCo's soft contact acts on the constraint acceleration J qacc, without the term Jdot qdot: its
force law f = D (aref - J qacc), aref = -b v - k d r, holds a contact point at rest only where
Jdot qdot = 0. A stance foot that is the tree's root on its own slides (the stance-rooted plant)
has it 0 (measured 1e-16 m/s^2); the floating tree's stance foot is a leaf at the end of the
trunk, hip, knee and ankle, and its contact points' Jdot qdot is the chain's centripetal
acceleration (the articulated biped: 0.007 m/s^2 at 50 ms, 0.067 at 0.225 s, upward). The solver
then holds J qacc = -Jdot qdot, and for the same force every contact stands shallower by
Jdot qdot / (k d) (2.7e-7 m in the stiff contact, whose depths are 1e-7 to 4e-7 m): the loaded heel
reaches zero depth, MuJoCo drops it and the foot lifts. A real foot's contact has no such offset.

:func:`step` is MuJoCo's step (mj_step1, mj_step2: the same as mj_step for every integrator but
RK4) with each contact row's aref less the row's share of Jdot qdot (the relative acceleration of
the two geoms' points at the contact, in the contact's frame), so the soft constraint acts on the
contact point's true acceleration J qacc + Jdot qdot. runtime/mujoco/native/loop.c (restore_bias)
does the same sum for sum. It is part of the tuned contact (settings.RESTORES_BIAS: the floating
plant under ``contact="stiff"``), not of MuJoCo as users have it: under MuJoCo's default contact and
on an attached user's file the plant steps by MuJoCo's own mj_step."""
from __future__ import annotations

import numpy as np

from .engine import import_mujoco


def restore_bias(mj, data, scratch=None):
    """Subtract from each contact row's ``efc_aref`` its share of Jdot qdot (after mj_step1)."""
    mujoco = import_mujoco()
    jacp, jacr = scratch if scratch is not None else (np.zeros((3, mj.nv)), np.zeros((3, mj.nv)))
    pyramidal = mj.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    for i in range(data.ncon):
        c = data.contact[i]
        if c.efc_address < 0:  # excluded or beyond the margin: no rows
            continue
        acc = np.zeros(6)  # the point of geom2 relative to geom1's: (linear, angular) in the world
        for geom, sign in ((c.geom2, 1.0), (c.geom1, -1.0)):
            body = mj.geom_bodyid[geom]
            if body:
                mujoco.mj_jacDot(mj, data, jacp, jacr, c.pos, body)
                acc[:3] += sign * (jacp @ data.qvel)
                acc[3:] += sign * (jacr @ data.qvel)
        frame = c.frame.reshape(3, 3)
        v = np.concatenate([frame @ acc[:3], frame @ acc[3:]])  # normal, tangents; torsion, rolling
        a = c.efc_address
        if pyramidal:  # rows n + mu_j v_j, n - mu_j v_j per friction direction j
            for j in range(1, c.dim):
                data.efc_aref[a + 2 * (j - 1)] -= v[0] + c.friction[j - 1] * v[j]
                data.efc_aref[a + 2 * (j - 1) + 1] -= v[0] - c.friction[j - 1] * v[j]
        else:  # elliptic: one row per dimension
            data.efc_aref[a:a + c.dim] -= v[:c.dim]


def step(mj, data, scratch=None):
    """One MuJoCo step with every contact's Jdot qdot restored (:func:`restore_bias`)."""
    mujoco = import_mujoco()
    mujoco.mj_step1(mj, data)
    restore_bias(mj, data, scratch)
    mujoco.mj_step2(mj, data)
