"""A walking model's start in MuJoCo and a biped's two chains through its compiled kinematics:
placing the trunk and the swing foot by Newton's method, and the support exchange at a landing."""
from __future__ import annotations

import math

import numpy as np

from .. import walk
from .bridge import hinges, pitch, read_state, set_joints, swing_foot_pitch
from .engine import import_mujoco
from .settings import BASE, SWING_ANKLE


def start_state(name, plant, opts):
    """The MuJoCo driver's initial (q, dq) of ``name`` (``plant``: the bound model) at the walk
    options ``opts`` (walk.walk_options): a leg's stance is :func:`zmpkit.runtime.walk.initial_state`'s,
    a biped's single support begins with the trunk at (x0, y0) moving at (vx0, vy0) and the swing foot
    at rest on the ground a step behind (:meth:`Chains.support`). The start of both loops and the
    export's keyframe (:func:`model`); an unreachable start is a ValueError naming the options."""
    entry, table = walk.model_rollout(name)
    if entry["rollout"]["kind"] == "leg":
        return walk.initial_state(plant, opts, table["constants"])
    found = Chains(plant, table["constants"]).support([opts["x0"], opts["y0"]], [opts["vx0"], opts["vy0"]],
                                                       -opts["step_length"], opts["q_guess"])
    if found is None:
        raise ValueError(f"options 'x0', 'y0', 'q_guess': unreachable: no posture from q_guess {tuple(opts['q_guess'])} "
                         f"puts the trunk at ({opts['x0']}, {opts['y0']}) with the swing foot a step behind")
    return found


def solve(A, b):
    """A^-1 b; a 2 x 2 by Cramer's rule (numpy's solve costs more than a MuJoCo step at this size)."""
    if A.shape != (2, 2):
        return np.linalg.solve(A, b)
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    if not (math.isfinite(det) and det != 0):
        raise np.linalg.LinAlgError("singular matrix")
    return np.array([A[1, 1] * b[0] - A[0, 1] * b[1], A[0, 0] * b[1] - A[1, 0] * b[0]]) / det


def newton(f, jac, q, cols, target, constants):
    """q with f(q) = target by Newton's method over the coordinates ``cols`` of q (the others held),
    to the rollout's tolerance (the manifest's Newton constants); None if it fails."""
    q = np.array(q, float)
    for _ in range(constants["newton_iterations"]):
        err = np.atleast_1d(f(q)) - target
        if not np.all(np.isfinite(err)):
            return None
        if np.sum(np.abs(err)) < constants["newton_tolerance"]:
            return q
        try:
            q[cols] -= solve(jac(q)[:, cols], err)
        except np.linalg.LinAlgError:
            return None
    return None


class Chains:
    """A biped's two chains through its compiled kinematics (as the C rollout has them): the stance
    coordinates place the trunk, the swing coordinates the swing foot."""

    def __init__(self, model, constants):
        self.model, self.constants = model, constants
        self.n = len(model.coordinates)
        self.k = int(round(math.sqrt(len(model.trunk_jacobian(np.zeros(self.n))))))  # the stance chain's size
        self.stance, self.swing = list(range(self.k)), list(range(self.k, self.n))

    def trunk(self, q, dq):
        J = self.model.trunk_jacobian(q).reshape(2, self.k)
        return self.model.trunk(q), J @ dq[:self.k]

    def foot_jacobian(self, q):
        return self.model.swing_foot_jacobian(q).reshape(2, self.n)

    def place_trunk(self, q, target):
        pad = lambda J: np.hstack([J.reshape(2, self.k), np.zeros((2, self.n - self.k))])  # noqa: E731
        return newton(self.model.trunk, lambda x: pad(self.model.trunk_jacobian(x)), q, self.stance, target,
                       self.constants)

    def place_foot(self, q, target):
        return newton(self.model.swing_foot, self.foot_jacobian, q, self.swing, target, self.constants)

    def swing_rates(self, q, stance_rates, foot_rates):
        """The swing coordinates' rates (or accelerations) that give the swing foot ``foot_rates``
        given the stance's: J_swing r = foot_rates - J_stance stance_rates."""
        J = self.foot_jacobian(q)
        return solve(J[:, self.swing], foot_rates - J[:, self.stance] @ stance_rates)

    def support(self, trunk, trunk_v, rear, q_guess):
        """Single support begins: the trunk at ``trunk`` moving at ``trunk_v``, the swing foot at rest
        on the ground at x = ``rear``; (q, dq) or None if out of reach."""
        q = self.place_trunk(q_guess, trunk)
        q = None if q is None else self.place_foot(q, [rear, 0.0])
        if q is None:
            return None
        dq = np.zeros(self.n)
        dq[self.stance] = solve(self.model.trunk_jacobian(q).reshape(2, self.k), np.asarray(trunk_v, float))
        dq[self.swing] = self.swing_rates(q, dq[self.stance], np.zeros(2))
        return q, dq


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
