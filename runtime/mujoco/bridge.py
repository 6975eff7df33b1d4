"""The bridge between zmpkit's coordinates and MuJoCo's state: set and read (q, dq), the feet's
pitch and the hinges, settling the stance foot into contact, and the contact's centre of pressure."""
from __future__ import annotations

import math

import numpy as np

from .. import _zmpkit
from .catalog import has_swing_foot, model_entry
from .engine import import_mujoco
from .settings import SWING_ANKLE


def joints(mj, name):
    """(qpos addresses, dof addresses) of the derived chain's joints of model ``name`` in ``mj``, in
    the manifest's order, and the couplings [(qpos, dof, followed chain index, ratio)] of its share
    slides."""
    chain = model_entry(name)["mjcf"]
    ids = [mj.joint(j).id for j in chain["joints"]]
    shares = [(mj.jnt_qposadr[mj.joint(c["name"]).id], mj.jnt_dofadr[mj.joint(c["name"]).id],
               chain["joints"].index(c["joint"]), c["ratio"]) for c in chain["couplings"]]
    return np.array([mj.jnt_qposadr[i] for i in ids]), np.array([mj.jnt_dofadr[i] for i in ids]), shares


def set_joints(mj, data, name, s, ds):
    """MuJoCo's joint values of the chain's ``s`` and rates ``ds``, the share slides at their ratio."""
    qpos, dofs, shares = joints(mj, name)
    data.qpos[qpos], data.qvel[dofs] = s, ds
    for adr, dof, follows, ratio in shares:
        data.qpos[adr], data.qvel[dof] = ratio * s[follows], ratio * ds[follows]


def set_state(mj, data, leg, q, dq):
    """MuJoCo's state for zmpkit's (q, dq), the stance foot flat at the origin: s = joint_map(q),
    ds = J dq."""
    mujoco = import_mujoco()
    n = len(q)
    data.qpos[:] = 0
    data.qvel[:] = 0
    set_joints(mj, data, leg.name, leg.joint_map(q), leg.joint_jacobian(q).reshape(n, n) @ np.asarray(dq, float))
    if has_swing_foot(model_entry(leg.name)):  # its swing foot: level, at rest
        turn, rate = swing_foot_pitch(data, hinges(mj))
        ankle = mj.joint(SWING_ANKLE)
        data.qpos[ankle.qposadr[0]] -= turn
        data.qvel[ankle.dofadr[0]] -= rate
    mujoco.mj_forward(mj, data)


def hinges(mj):
    """(qpos addresses, dof addresses) of every hinge of the model."""
    mujoco = import_mujoco()
    joints = [j for j in range(mj.njnt) if mj.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    return np.array([mj.jnt_qposadr[j] for j in joints]), np.array([mj.jnt_dofadr[j] for j in joints])


def swing_foot_pitch(data, hinge_addresses):
    """A biped's swing foot's (pitch, pitch rate) in the world: the sum of the turns of every hinge
    (:func:`hinges`) from the stance foot's on (the export makes it level with every joint at zero)."""
    return float(data.qpos[hinge_addresses[0]].sum()), float(data.qvel[hinge_addresses[1]].sum())


def pitch(data, body):
    """A body's turn about y in the world (zmpkit's angle sign: z turned towards +x)."""
    R = data.xmat[body].reshape(3, 3)
    return math.atan2(R[0, 2], R[0, 0])


def settle(mj, data, iterations=30, dofs=(1, 2), eps=(1e-9, 1e-8)):
    """Sink and pitch the stance foot into the ground until, under the forces in ``data.ctrl``, it
    does not accelerate (Newton's method on ``dofs``, by default foot_z, foot_pitch, probed ``eps``
    apart; the floating tree's root_z): the walk then starts in contact
    equilibrium instead of dropping the robot onto an unloaded contact. Where the contact set
    changes on the way (delta at the sole's edge) Newton may not converge: the best point found in
    contact is kept, and the start counts as a change of the contact set in the CoP figures. (A plant
    whose masses are not the controller's may have no equilibrium under its torques: lighter legs
    under the model's push the trunk up even in the air, issue 32's grid. Its best point in the air
    would start the walk with no load on its sole.) Returns the residual foot acceleration."""
    mujoco = import_mujoco()
    dofs = list(dofs)

    def residual(x):
        data.qpos[dofs] = x
        mujoco.mj_forward(mj, data)
        return data.qacc[dofs].copy()

    x = data.qpos[dofs] + [-1e-4, 0.0][:len(dofs)]  # in contact: an unloaded contact has no stiffness to solve with
    r = residual(x)
    best = (np.abs(r).max(), x)
    for _ in range(iterations):
        if best[0] < 1e-9:
            break
        J = np.empty((len(dofs), len(dofs)))
        for j, h in enumerate(eps):
            probe = x.copy()
            probe[j] += h
            J[:, j] = (residual(probe) - r) / h
        try:
            step = np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            break
        x = x - step * min(1.0, 0.5 * abs(x[0]) / max(abs(step[0]), 1e-300))  # at most halfway out of the ground
        r = residual(x)
        if data.ncon:  # a point in the air is no start
            best = min(best, (np.abs(r).max(), x), key=lambda b: b[0])
    residual(best[1])
    return best[0]


def read_state(data, leg, q_guess, addresses=None):
    """zmpkit's (q, dq) of MuJoCo's joint values: the compiled NAME_joint_state, the rollouts' Newton
    (zk_newton) on the joint map from ``q_guess`` to the kind's newton_tolerance in newton_iterations
    (one step is exact for the linear maps of the paper's models), then dq by the joint Jacobian. No
    state (q and dq all NaN, which the loops end as not_finite) when it does not converge, the joint
    values are not finite or the Jacobian is singular. ``addresses``: :func:`joints`' of the model, if
    known."""
    qpos, dofs, _ = joints(data.model, leg.name) if addresses is None else addresses
    _, q, dq = _zmpkit.joint_state(leg.name, np.asarray(q_guess, float), data.qpos[qpos], data.qvel[dofs], leg.p)
    return q, dq


def contact_pressure(mj, data, geom, body=None):
    """(centre of pressure x in the world, vertical force, contact set, horizontal force) of the contacts of ``geom``
    with the ground: the point on the ground about which the contact forces have no moment. With
    ``body`` (the stance foot, at rest on the ground) its own weight is taken off: what is left is
    the pressure of the robot the controller knows, which stands on the foot."""
    mujoco = import_mujoco()
    force = np.zeros(6)
    fz = fx = moment = 0.0
    points = []
    for i in range(data.ncon):
        c = data.contact[i]
        if geom not in (c.geom1, c.geom2):
            continue
        mujoco.mj_contactForce(mj, data, i, force)
        f = c.frame.reshape(3, 3).T @ force[:3]
        if c.geom1 == geom:  # the force on geom2: the foot must receive it
            f = -f
        fz += f[2]
        fx += f[0]
        moment += c.pos[0] * f[2] - c.pos[2] * f[0]
        points.append(round(float(c.pos[0]) * 1e4))
    if body is not None:
        weight = mj.body_mass[body] * -mj.opt.gravity[2]
        fz -= weight
        moment -= weight * data.xipos[body][0]
    return (moment / fz if fz > 0 else math.nan), fz, tuple(sorted(points)), fx
