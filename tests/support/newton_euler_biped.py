"""Newton-Euler on each chain of the two shipped bipeds, by hand in numpy (issue 9): relative-motion
kinematics link by link, then forces and moments from the free end inward. An independent route
to the derivation's Lagrangian dynamics, its ZMP of the torques and its ground reaction, read by
tests/derive/test_biped_derive.py and tests/runtime/walk/test_biped_walk.py."""
import numpy as np

E_Y = np.array([0.0, 1.0])


def close(a, b):
    return float(np.max(np.abs(a - b) / (1 + np.abs(b))))


def up(angle):
    return np.array([np.sin(angle), np.cos(angle)])


def cross(r, f):
    return r[0] * f[1] - r[1] * f[0]


def turn(w, r):
    """w x r for a counter-clockwise rate w."""
    return w * np.array([-r[1], r[0]])


def point_on(base, w, al, r, rd=0.0, rdd=0.0):
    """Position and acceleration of base + r on a frame turning at (w, al) counter-clockwise,
    r growing along itself at rates (rd, rdd) relative to its length (relative motion)."""
    pos, acc = base
    return pos + r, acc + rdd * r + 2 * rd * turn(w, r) + turn(al, r) - w**2 * r


def newton_euler_articulated(q, dq, ddq, p):
    """(generalised forces, ground force, ankle moment) of the articulated biped."""
    l, m_link, m_foot, m_trunk, g, _ = p  # the last, I_trunk: the trunk is held upright, it never turns
    N = np.shape(q)[-1]  # points
    w, al = -dq, -ddq  # the angles are clockwise; the recursion turns counter-clockwise
    inertia = m_link * l**2 / 12
    joint = (np.zeros((2, N)), np.zeros((2, N)))
    links = []
    for i, sign in enumerate((1, 1, -1, -1)):  # the swing links run down from the hip
        r = sign * l * up(q[i])
        links.append((joint, point_on(joint, w[i], al[i], r / 2), point_on(joint, w[i], al[i], r)))
        joint = links[-1][2]
    hip = links[1][2]
    # what each link gets from its parent; the swing shank's far end carries the swing foot, a point mass
    force, torque = m_foot * (links[3][2][1] + g * E_Y[:, None]), np.zeros(N)
    torques = [None] * 4
    for i in reversed(range(4)):
        (j_pos, _), (c_pos, c_acc), (f_pos, _) = links[i]
        out = force + (m_trunk * (hip[1] + g * E_Y[:, None]) if i == 1 else 0)  # on what it carries
        force = m_link * (c_acc + g * E_Y[:, None]) + out
        torque = inertia * al[i] - cross(j_pos - c_pos, force) + cross(f_pos - c_pos, out) + torque
        torques[i] = -torque  # clockwise joint torque
    tau = np.array([torques[i] - (torques[i + 1] if i < 3 else 0) for i in range(4)])
    return tau, force, -torques[0]


def newton_euler_prismatic(q, dq, ddq, p):
    """(generalised forces, ground force, ankle moment) of the prismatic biped."""
    m_leg, m_foot, m_trunk, g, _ = p  # the last, I_trunk: the trunk is held upright, it never turns
    N = np.shape(q)[-1]  # points
    th, l, th_s, l_s = q
    w, w_s = -dq[0], -dq[2]
    al, al_s = -ddq[0], -ddq[2]
    origin = (np.zeros((2, N)), np.zeros((2, N)))
    u, u_s = up(th), up(th_s)
    rate, rate_s = (dq[1] / l, ddq[1] / l), (dq[3] / l_s, ddq[3] / l_s)
    mid = point_on(origin, w, al, l / 2 * u, *rate)
    hip = point_on(origin, w, al, l * u, *rate)
    swing_mid = point_on(hip, w_s, al_s, -l_s / 2 * u_s, *rate_s)
    foot = point_on(hip, w_s, al_s, -l_s * u_s, *rate_s)
    gravity = g * E_Y[:, None]
    f_leg, f_trunk, f_swing, f_foot = (m * (acc + gravity) for m, (_, acc) in
                                       ((m_leg, mid), (m_trunk, hip), (m_leg, swing_mid), (m_foot, foot)))
    # counter-clockwise, on the swing leg (its mid-leg mass and its foot)
    hip_torque = cross(swing_mid[0] - hip[0], f_swing) + cross(foot[0] - hip[0], f_foot)
    ankle_torque = hip_torque + cross(hip[0], f_trunk + f_swing + f_foot) + cross(mid[0], f_leg)
    # axial forces: each mid-leg mass moves along its leg at half the extension rate, the foot at all of it
    f = np.sum((f_trunk + f_swing + f_foot + f_leg / 2) * u, axis=0)
    f_s = -np.sum((f_swing / 2 + f_foot) * u_s, axis=0)
    tau = np.array([-ankle_torque + hip_torque, f, -hip_torque, f_s])
    return tau, f_leg + f_trunk + f_swing + f_foot, ankle_torque


NEWTON_EULER = {"articulated_biped": newton_euler_articulated, "prismatic_biped": newton_euler_prismatic}
