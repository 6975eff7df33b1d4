"""The MJCF of a model: a pure function of its manifest entry and parameters (see the package's
docstring for what it holds), and the model compiled by MuJoCo."""
from __future__ import annotations

import numpy as np

from .. import load, options as checks, walk
from .bridge import set_state
from .catalog import is_biped, model_entry, walks
from .chains import start_state
from .engine import import_mujoco
from .inputs import contact_options, per_joint, sole_bounds
from .settings import (CONTACT, FILLER_MASS, FOOT_MASS, INERTIA_FLOOR, LINK_MASS, SOLE_HALF_WIDTH, SOLE_THICKNESS,
                       SWING_ANKLE, TIMESTEP)


def _f(*values):
    return " ".join(repr(float(v)) for v in values)  # shortest text that reads back exactly


def inertial(parts, extra_mass=None):
    """The <inertial> of point masses and rods [(m, x, z, I)] merged about their common centre, with
    ``extra_mass`` at the origin if they weigh nothing (a moving body must weigh something)."""
    parts = [p for p in parts if p[0] > 0] or [(extra_mass, 0.0, 0.0, 0.0)]
    mass = sum(p[0] for p in parts)
    cx = sum(p[0] * p[1] for p in parts) / mass
    cz = sum(p[0] * p[2] for p in parts) / mass
    inertia = sum(p[3] + p[0] * ((p[1] - cx) ** 2 + (p[2] - cz) ** 2) for p in parts)
    inertia = max(inertia, INERTIA_FLOOR)
    return f'<inertial pos="{_f(cx, 0, cz)}" mass="{_f(mass)}" diaginertia="{_f(inertia, inertia, inertia)}"/>'


def _foot(heel, toe, h, mass, at_ankle):
    """The lines of a foot body's inertia and sole box (the frame at the ankle, the sole h below it):
    its centre of mass at the box's centre, or ``at_ankle`` (a declared foot, a point at its ankle)."""
    centre = _f((heel + toe) / 2, 0, -h + SOLE_THICKNESS / 2)
    inertia = max(mass * ((toe - heel) ** 2 + SOLE_THICKNESS ** 2) / 12, INERTIA_FLOOR)
    com = _f(0, 0, 0) if at_ankle else centre
    return lambda geom: [f'<inertial pos="{com}" mass="{_f(mass)}" diaginertia="{_f(inertia, inertia, inertia)}"/>',
                         f'<geom name="{geom}" type="box" pos="{centre}" contype="2" conaffinity="1" '
                         f'size="{_f((toe - heel) / 2, SOLE_HALF_WIDTH, SOLE_THICKNESS / 2)}"/>']


def joint_ranges(leg, joints, q):
    """Per derived joint its (low, high) from the declared coordinate limits (``leg.limits``, the
    manifest's ``coordinates``), or None. MuJoCo limits a joint, not zmpkit's coordinates: a joint
    value affine in the coordinates (derive/chain.py: a relative angle, or a length minus its value
    at q = 0, so a telescopic leg's slide is its length coordinate in metres) ranges over the image
    of the limits' box, between its values at the box's corners (the coordinates it moves with at
    their limits, from ``q``); a joint moving with an unlimited coordinate, or not affine (its row of
    the Jacobian not the same at every corner), has none."""
    n = len(q)
    limits = np.array(list(leg.limits.values()), float)
    J = leg.joint_jacobian(q).reshape(n, n)
    out = []
    for k, _ in enumerate(joints):
        used = np.flatnonzero(J[k])
        if not used.size or not np.all(np.isfinite(limits[used])):
            out.append(None)
            continue
        corners = [q.copy() for _ in range(2 ** len(used))]
        for c, corner in enumerate(corners):
            corner[used] = [limits[i][(c >> b) & 1] for b, i in enumerate(used)]
        if any(np.abs(leg.joint_jacobian(c).reshape(n, n)[k] - J[k]).max() > 1e-12 for c in corners):
            out.append(None)
            continue
        values = [float(leg.joint_map(c)[k]) for c in corners]
        out.append((min(values), max(values)))
    return out


def model(name, *, heel=None, toe=None, link_mass=None, foot_mass=None, timestep=TIMESTEP,
          solref=CONTACT["solref"], solimp=CONTACT["solimp"], noslip_iterations=CONTACT["noslip_iterations"],
          friction=CONTACT["friction"], damping=None, frictionloss=None, stance=None, **params):
    """The MJCF text of model ``name`` with its parameters (any overridden by name, as
    :func:`zmpkit.runtime.load`), deterministic. See the module's docstring for what it holds.
    ``damping`` and ``frictionloss`` (one number >= 0 per derived joint, or one for all: MuJoCo's
    viscous and Coulomb joint friction) are left out where zero. ``foot_mass`` is the feet's mass
    where the declaration has none (default FOOT_MASS); a biped that declares its foot (a body
    centred at the swing foot) has both feet of its mass (they swap roles at every landing),
    centred at the ankle. Every option is checked first (runtime.options; the contact's against
    MuJoCo's ranges, :func:`contact_options`): a value out of range is a ValueError naming it.

    A walking model's MJCF holds the keyframe ``stance``: ``stance`` = (q, dq) as MuJoCo's state
    (:func:`set_state`), by default the driver's start at the rollout's default options
    (:func:`start_state`); so MuJoCo's viewer (or mj_resetDataKeyframe) begins where the walk does, not
    straight up at qpos = 0. Joints get MuJoCo's limits (range, as stiff as the contact) from the
    declared coordinate limits (:func:`joint_ranges`)."""
    entry = model_entry(name)
    heel, toe = sole_bounds(entry, heel, toe)
    chain = entry["mjcf"]
    solref, solimp, noslip_iterations, friction = contact_options(solref, solimp, noslip_iterations, friction)
    damping, frictionloss = (per_joint(key, v, chain["joints"]) for key, v in
                             (("damping", damping), ("frictionloss", frictionloss)))
    declared = chain.get("foot")
    if declared is not None and foot_mass is not None:
        raise ValueError(f"option 'foot_mass': {name} declares its feet's mass, a parameter of the model: set that")
    if link_mass is None:
        link_mass = FILLER_MASS if is_biped(entry) else LINK_MASS
    for key, value in (("link_mass", link_mass), ("foot_mass", FOOT_MASS if foot_mass is None else foot_mass),
                       ("timestep", timestep)):
        checks.number(key, value, 0.0, 1.0, True)
    leg = load(name, **params)
    if stance is None and walks(entry):
        try:
            stance = start_state(name, leg, walk.walk_options(name, params=params))
        except ValueError as error:
            raise ValueError(f"model {name!r}: no keyframe at the walk's default start ({error}): give stance=(q, dq)") \
                from None
    if stance is not None:
        n = len(entry["coordinates"])
        if isinstance(stance, (str, bytes, dict)) or not hasattr(stance, "__len__") or len(stance) != 2:
            raise ValueError(f"option 'stance' must be (q, dq), {n} real numbers each, got {stance!r}")
        stance = (np.array(checks.vector("stance q", stance[0], n)), np.array(checks.vector("stance dq", stance[1], n)))
    ranges = joint_ranges(leg, chain["joints"], np.zeros(len(entry["coordinates"])) if stance is None else stance[0])
    angle, length, mass, inertia, offset, tilt, ankle_height, gravity = (
        np.atleast_1d(v) for v in leg.mjcf_geometry())
    h = float(ankle_height[0])
    if declared is not None:  # MuJoCo refuses a massless moving body: a declared 0 gets the filler
        foot_mass = max(float(mass[declared]), FILLER_MASS)
    elif foot_mass is None:
        foot_mass = FOOT_MASS
    frames = {}
    for k, body in enumerate(chain["bodies"]):
        if k == declared:  # carried by MuJoCo's swing foot body, below
            continue
        frames.setdefault(body["frame"], []).append(
            (float(mass[k]), float(offset[2 * k]), float(offset[2 * k + 1]), float(inertia[k])))
    sites = {chain["trunk_frame"]: "trunk"}
    joint_names = iter(chain["joints"])
    lines = []

    def body(frame, depth, pos, euler, joint):
        pad = "  " * depth
        lines.append(f'{pad}<body name="{"link" if frame % 2 == 0 else "end"}{frame // 2}" pos="{_f(*pos)}" '
                     f'euler="{_f(0, euler, 0)}">')
        if joint:
            jname = next(joint_names)
            kind, axis = ("hinge", "0 1 0") if jname.startswith("hinge") else ("slide", "0 0 1")
            k = chain["joints"].index(jname)
            loss = "".join(f' {key}="{_f(v[k])}"' for key, v in (("damping", damping), ("frictionloss", frictionloss))
                           if v is not None and v[k] != 0)
            if ranges[k] is not None:  # the joint's limit as stiff as the contact: the declared range holds
                loss += (f' limited="true" range="{_f(*ranges[k])}" solreflimit="{_f(*solref)}" '
                         f'solimplimit="{_f(*solimp)}"')
            lines.append(f'{pad}  <joint name="{jname}" type="{kind}" axis="{axis}"{loss}/>')
            lines.append(f"{pad}  {inertial(frames.get(frame, []), link_mass)}")
        elif any(p[0] > 0 for p in frames.get(frame, [])):  # welded to its parent: massless, it needs none
            lines.append(f"{pad}  {inertial(frames[frame])}")
        if frame in sites:
            lines.append(f'{pad}  <site name="{sites[frame]}" pos="0 0 0" size="0.005"/>')
        return pad

    closers = []
    depth = 3
    for k, seg in enumerate(chain["segments"]):
        start = (0.0, 0.0, 0.0)
        pad = body(2 * k, depth, start, float(angle[k]), seg["hinge"])
        if not seg["slide"]:
            lines.append(f'{pad}  <geom type="capsule" fromto="{_f(0, 0, 0, 0, 0, length[k])}" size="0.004" '
                         'contype="0" conaffinity="0" group="1"/>')
        for j, share in enumerate(chain["couplings"]):  # a body at a share of this telescopic segment
            if share["segment"] == k:
                frame = 2 * len(chain["segments"]) + j
                lines += [f'{pad}  <body name="{share["name"]}" pos="0 0 0">',
                          f'{pad}    <joint name="{share["name"]}" type="slide" axis="0 0 1"/>',
                          f"{pad}    {inertial(frames[frame], link_mass)}", f"{pad}  </body>"]
        body(2 * k + 1, depth + 1, (0.0, 0.0, float(length[k])), 0.0, seg["slide"])
        closers += ["  " * depth + "</body>", "  " * (depth + 1) + "</body>"]
        depth += 2
    foot = _foot(heel, toe, h, foot_mass, declared is not None)
    actuated = list(chain["joints"])
    if is_biped(entry):  # its swing foot: the stance foot's twin on a hinge at the end of the chain, level at q = 0
        pad = "  " * depth
        lines += [f'{pad}<body name="swing_foot" pos="0 0 0" euler="{_f(0, -sum(float(a) for a in angle), 0)}">',
                  f'{pad}  <joint name="{SWING_ANKLE}" type="hinge" axis="0 1 0"/>',
                  *(f"{pad}  {line}" for line in foot("swing_sole")), f"{pad}</body>"]
        actuated.append(SWING_ANKLE)
    lines += list(reversed(closers))
    head = f"""<mujoco model="{name}">
  <!-- DO NOT EDIT: written by zmpkit export-mjcf from the manifest's derived chain (runtime/mujoco/mjcf.py) -->
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{_f(timestep)}" integrator="Euler" noslip_iterations="{int(noslip_iterations)}" gravity="{_f(0, 0, -gravity[0])}"/>
  <default>
    <geom solref="{_f(*solref)}" solimp="{_f(*solimp)}" friction="{_f(friction, 0.005, 0.0001)}"/>
    <motor ctrllimited="false"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="10 1 0.1"/>
    <body name="foot" pos="{_f(0, 0, h)}">
      <joint name="foot_x" type="slide" axis="1 0 0"/>
      <joint name="foot_z" type="slide" axis="0 0 1"/>
      <joint name="foot_pitch" type="hinge" axis="0 1 0"/>
""" + "".join(f"      {line}\n" for line in foot("sole"))
    # each share slide held at its ratio of the segment's slide, as stiff as the contact
    equality = "".join(f'    <joint joint1="{c["name"]}" joint2="{c["joint"]}" polycoef="0 {_f(c["ratio"])} 0 0 0" '
                       f'solref="{_f(*solref)}" solimp="{_f(*solimp)}"/>\n' for c in chain["couplings"])
    tail = "    </body>\n  </worldbody>\n" + (f"  <equality>\n{equality}  </equality>\n" if equality else "") + \
        "  <actuator>\n" + "".join(
        f'    <motor name="{j}" joint="{j}"/>\n' for j in actuated) + "  </actuator>\n"
    text = head + "\n".join(lines) + "\n" + tail
    return text + ("" if stance is None else _keyframe(text, leg, *stance)) + "</mujoco>\n"


def _keyframe(text, leg, q, dq):
    """The <keyframe> of MuJoCo's state at zmpkit's (q, dq) (:func:`set_state`) in the MJCF ``text``
    (without its closing tag): the key ``stance``."""
    mujoco = import_mujoco()
    mj = mujoco.MjModel.from_xml_string(text + "</mujoco>\n")
    data = mujoco.MjData(mj)
    set_state(mj, data, leg, q, dq)
    return (f'  <keyframe>\n    <key name="stance" qpos="{_f(*data.qpos)}" qvel="{_f(*data.qvel)}"/>\n'
            "  </keyframe>\n")


def compile_model(name, **options):
    """(mujoco.MjModel, mujoco.MjData, the bound zmpkit model) of :func:`model`'s MJCF."""
    mujoco = import_mujoco()
    params = {k: v for k, v in options.items() if k in {p["name"] for p in model_entry(name)["parameters"]}}
    mj = mujoco.MjModel.from_xml_string(model(name, **options))
    return mj, mujoco.MjData(mj), load(name, **params)
