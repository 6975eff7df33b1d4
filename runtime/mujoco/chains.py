"""A walking model's start in MuJoCo and a biped's two chains through its compiled kinematics:
placing the trunk and the swing foot by the rollout's own Newton (NAME_place, through the binding),
and the support exchange at a landing."""
from __future__ import annotations

import numpy as np

from .. import _zmpkit, walk
from .bridge import hinges, pitch, read_state, set_joints, swing_foot_pitch
from .engine import import_mujoco
from .settings import BASE, SWING_ANKLE


def start_state(name, plant, opts):
    """The MuJoCo driver's initial (q, dq) of ``name`` (``plant``: the bound model) at the walk
    options ``opts`` (walk.walk_options): the compiled rollout's own start (NAME_initial_state, through
    :func:`zmpkit.runtime.walk.initial_state`: a leg's stance; a biped's single support with the swing
    foot at rest on the ground a step behind). The start of both loops and the export's keyframe
    (:func:`model`); an unreachable start is a ValueError naming the options."""
    return walk.initial_state(plant, opts)


def trunk_velocity(model, q, dq):
    """The trunk's velocity J dq in the stance foot's frame, J the bound ``model``'s trunk Jacobian
    (2 rows, a column per stance-chain coordinate: a leg's every coordinate, a biped's first two)."""
    J = model.trunk_jacobian(q)
    return J.reshape(2, -1) @ np.asarray(dq)[:J.size // 2]


class Chains:
    """A biped's two chains through its compiled kinematics (as the C rollout has them): the stance
    coordinates place the trunk, the swing coordinates the swing foot, by the rollout's Newton."""

    def __init__(self, model, constants=None):
        del constants  # the compiled Newton's own
        self.model = model
        self.n = len(model.coordinates)

    def trunk(self, q, dq):
        return self.model.trunk(q), trunk_velocity(self.model, q, dq)

    def _place(self, chain, q, target):
        code, placed = _zmpkit.place(self.model.name, chain, np.asarray(q, float), np.asarray(target, float),
                                     self.model.p)
        return None if code else placed

    def place_trunk(self, q, target):
        """q with the trunk at ``target`` over the stance coordinates (the others held); None if out of reach."""
        return self._place(0, q, target)

    def place_foot(self, q, target):
        """q with the swing foot at ``target`` over the swing coordinates (the others held); None if out of reach."""
        return self._place(1, q, target)


def reroot(mj, data, chains, q_guess, addresses=None):
    """Support exchange: the same robot, in the same configuration and motion, with MuJoCo's tree
    rooted at the other foot (the export's tree always hangs from the stance foot): the new stance
    foot takes the swing foot's pose, the coordinates are solved for the trunk and the old stance foot
    (now the swing foot) in its frame, the swing ankle keeps that foot's pitch, and the velocities
    give every body origin and both feet the velocity they had. Returns (q, dq), or None if out of reach."""
    mujoco = import_mujoco()
    mujoco.mj_forward(mj, data)
    n = chains.n
    old, new = mj.body("foot").id, mj.body("swing_foot").id
    points = data.xpos[1:].copy()
    velocity = np.zeros((mj.nbody, 6))
    for b in range(1, mj.nbody):
        mujoco.mj_objectVelocity(mj, data, mujoco.mjtObj.mjOBJ_XBODY, b, velocity[b], 0)
    R, ankle = data.xmat[new].reshape(3, 3).copy(), data.xpos[new].copy()
    local = lambda w: (R.T @ (w - ankle))[[0, 2]]  # noqa: E731
    trunk = local(data.site_xpos[mj.site("trunk").id])
    rear = local(data.xpos[old])
    q = chains.place_trunk(q_guess, trunk)
    q = None if q is None else chains.place_foot(q, rear)
    if q is None:
        return None
    old_pitch = pitch(data, old)
    data.qpos[:] = 0
    data.qpos[:len(BASE)] = [ankle[0], ankle[2] - mj.body_pos[old][2], pitch(data, new)]
    set_joints(mj, data, chains.model.name, chains.model.joint_map(q), np.zeros(n))
    data.qpos[mj.joint(SWING_ANKLE).qposadr[0]] = old_pitch - swing_foot_pitch(data, hinges(mj))[0]
    mujoco.mj_kinematics(mj, data)
    mujoco.mj_comPos(mj, data)
    rows, rhs = [], []
    jacp, jacr = np.zeros((3, mj.nv)), np.zeros((3, mj.nv))
    for point, v in zip(points, velocity[1:]):
        owner = int(np.argmin(np.abs(data.xpos[1:] - point).sum(axis=1))) + 1  # a body of the new tree there
        mujoco.mj_jac(mj, data, jacp, jacr, point, owner)
        rows += [jacp[0].copy(), jacp[2].copy()]
        rhs += [v[3], v[5]]
    for body, turning in ((new, velocity[old][1]), (old, velocity[new][1])):  # the feet have swapped bodies
        mujoco.mj_jacBody(mj, data, jacp, jacr, body)
        rows.append(jacr[1].copy())
        rhs.append(turning)
    data.qvel[:] = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
    mujoco.mj_forward(mj, data)
    return read_state(data, chains.model, q, addresses)
