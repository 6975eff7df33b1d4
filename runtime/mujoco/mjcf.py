"""The MJCF of a model: a pure function of its manifest entry and parameters (see the package's
docstring for what it holds), and the model compiled by MuJoCo."""
from __future__ import annotations

import xml.etree.ElementTree as ET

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


def _add(parent, tag, **attributes):
    """A child element of ``parent`` with ``attributes`` in the order given (as MJCF is read)."""
    return ET.SubElement(parent, tag, attributes)


def inertial(parts, extra_mass=None):
    """The <inertial> element of point masses and rods [(m, x, z, I)] merged about their common
    centre, with ``extra_mass`` at the origin if they weigh nothing (a moving body must weigh something)."""
    parts = [p for p in parts if p[0] > 0] or [(extra_mass, 0.0, 0.0, 0.0)]
    mass = sum(p[0] for p in parts)
    cx = sum(p[0] * p[1] for p in parts) / mass
    cz = sum(p[0] * p[2] for p in parts) / mass
    inertia = sum(p[3] + p[0] * ((p[1] - cx) ** 2 + (p[2] - cz) ** 2) for p in parts)
    inertia = max(inertia, INERTIA_FLOOR)
    return ET.Element("inertial", pos=_f(cx, 0, cz), mass=_f(mass), diaginertia=_f(inertia, inertia, inertia))


def _foot(body, geom, heel, toe, h, mass, at_ankle):
    """A foot ``body``'s inertia and sole box ``geom`` (the frame at the ankle, the sole h below it):
    its centre of mass at the box's centre, or ``at_ankle`` (a declared foot, a point at its ankle)."""
    centre = _f((heel + toe) / 2, 0, -h + SOLE_THICKNESS / 2)
    inertia = max(mass * ((toe - heel) ** 2 + SOLE_THICKNESS ** 2) / 12, INERTIA_FLOOR)
    _add(body, "inertial", pos=_f(0, 0, 0) if at_ankle else centre, mass=_f(mass),
         diaginertia=_f(inertia, inertia, inertia))
    _add(body, "geom", name=geom, type="box", pos=centre, contype="2", conaffinity="1",
         size=_f((toe - heel) / 2, SOLE_HALF_WIDTH, SOLE_THICKNESS / 2))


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


def model(name, **options):
    """The MJCF text of model ``name`` with its parameters (any overridden by name, as
    :func:`zmpkit.runtime.load`), deterministic. See the package's docstring for what it holds.
    Options (each checked first, runtime.options; the contact's against MuJoCo's ranges,
    :func:`contact_options`: a value out of range is a ValueError naming it): ``heel`` and ``toe``
    (the sole, default the gait's), ``link_mass``, ``foot_mass``, ``timestep``, the contact's
    ``solref``, ``solimp``, ``noslip_iterations`` and ``friction`` (default CONTACT), ``damping``
    and ``frictionloss`` (one number >= 0 per derived joint, or one for all: MuJoCo's viscous and
    Coulomb joint friction; left out where zero) and ``stance``. ``foot_mass`` is the feet's mass
    where the declaration has none (default FOOT_MASS); a biped that declares its foot (a body
    centred at the swing foot) has both feet of its mass (they swap roles at every landing),
    centred at the ankle.

    A walking model's MJCF holds the keyframe ``stance``: ``stance`` = (q, dq) as MuJoCo's state
    (:func:`set_state`), by default the driver's start at the rollout's default options
    (:func:`start_state`); so MuJoCo's viewer (or mj_resetDataKeyframe) begins where the walk does, not
    straight up at qpos = 0. Joints get MuJoCo's limits (range, as stiff as the contact) from the
    declared coordinate limits (:func:`joint_ranges`)."""
    root, leg, stance = document(name, **options)
    if stance is not None:
        _compiled(root, leg, stance)  # MuJoCo's state at the stance, written into the key
    return _text(root)


def compile_model(name, **options):
    """(mujoco.MjModel, mujoco.MjData, the bound zmpkit model) of :func:`model`'s MJCF, compiled
    once: the keyframe's state is written into the compiled model as into the text."""
    mujoco = import_mujoco()
    root, leg, stance = document(name, **options)
    mj = mujoco.MjModel.from_xml_string(_text(root)) if stance is None else _compiled(root, leg, stance)
    return mj, mujoco.MjData(mj), leg


def _text(root):
    return ET.tostring(root, encoding="unicode") + "\n"


def _compiled(root, leg, stance):
    """The MuJoCo model of ``root``, whose key ``stance`` is still empty, with that key set to
    MuJoCo's state at zmpkit's (q, dq) = ``stance`` (:func:`set_state`, on this compiled model), in
    the compiled model and in ``root``'s <key> (shortest decimals: the text reads back the same)."""
    mujoco = import_mujoco()
    mj = mujoco.MjModel.from_xml_string(_text(root))
    data = mujoco.MjData(mj)
    set_state(mj, data, leg, *stance)
    key = mj.key("stance").id
    mj.key_qpos[key], mj.key_qvel[key] = data.qpos, data.qvel
    element = root.find("keyframe/key")
    element.set("qpos", _f(*data.qpos))
    element.set("qvel", _f(*data.qvel))
    return mj


def document(name, *, heel=None, toe=None, link_mass=None, foot_mass=None, timestep=TIMESTEP,
             solref=CONTACT["solref"], solimp=CONTACT["solimp"], noslip_iterations=CONTACT["noslip_iterations"],
             friction=CONTACT["friction"], damping=None, frictionloss=None, stance=None, **params):
    """(the <mujoco> element of :func:`model`, its key ``stance`` without a state yet; the bound
    model; the keyframe's checked (q, dq), None for a model that does not walk and has none given):
    a pure function of the manifest's entry and the parameters."""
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

    root = ET.Element("mujoco", model=name)
    root.append(ET.Comment(" DO NOT EDIT: written by zmpkit export-mjcf from the manifest's derived chain "
                           "(runtime/mujoco/mjcf.py) "))
    _add(root, "compiler", angle="radian", inertiafromgeom="false")
    _add(root, "option", timestep=_f(timestep), integrator="Euler", noslip_iterations=str(int(noslip_iterations)),
         gravity=_f(0, 0, -gravity[0]))
    default = _add(root, "default")
    _add(default, "geom", solref=_f(*solref), solimp=_f(*solimp), friction=_f(friction, 0.005, 0.0001))
    _add(default, "motor", ctrllimited="false")
    world = _add(root, "worldbody")
    _add(world, "geom", name="ground", type="plane", size="10 1 0.1")
    foot = _add(world, "body", name="foot", pos=_f(0, 0, h))
    for joint, kind, axis in (("foot_x", "slide", "1 0 0"), ("foot_z", "slide", "0 0 1"),
                              ("foot_pitch", "hinge", "0 1 0")):
        _add(foot, "joint", name=joint, type=kind, axis=axis)
    _foot(foot, "sole", heel, toe, h, foot_mass, declared is not None)

    def body(parent, frame, pos, euler, joint):
        """Frame ``frame``'s body in ``parent``: link{k} at segment k's start (even), end{k} at its end."""
        element = _add(parent, "body", name=f"{'link' if frame % 2 == 0 else 'end'}{frame // 2}", pos=_f(*pos),
                       euler=_f(0, euler, 0))
        if joint:
            jname = next(joint_names)
            kind, axis = ("hinge", "0 1 0") if jname.startswith("hinge") else ("slide", "0 0 1")
            k = chain["joints"].index(jname)
            friction_of = {key: _f(v[k]) for key, v in (("damping", damping), ("frictionloss", frictionloss))
                           if v is not None and v[k] != 0}
            limit = {} if ranges[k] is None else dict(  # the joint's limit as stiff as the contact: the declared range holds
                limited="true", range=_f(*ranges[k]), solreflimit=_f(*solref), solimplimit=_f(*solimp))
            _add(element, "joint", name=jname, type=kind, axis=axis, **friction_of, **limit)
            element.append(inertial(frames.get(frame, []), link_mass))
        elif any(p[0] > 0 for p in frames.get(frame, [])):  # welded to its parent: massless, it needs none
            element.append(inertial(frames[frame]))
        if frame in sites:
            _add(element, "site", name=sites[frame], pos="0 0 0", size="0.005")
        return element

    parent = foot
    for k, seg in enumerate(chain["segments"]):
        link = body(parent, 2 * k, (0.0, 0.0, 0.0), float(angle[k]), seg["hinge"])
        if not seg["slide"]:
            _add(link, "geom", type="capsule", fromto=_f(0, 0, 0, 0, 0, length[k]), size="0.004", contype="0",
                 conaffinity="0", group="1")
        for j, share in enumerate(chain["couplings"]):  # a body at a share of this telescopic segment
            if share["segment"] == k:
                rider = _add(link, "body", name=share["name"], pos="0 0 0")
                _add(rider, "joint", name=share["name"], type="slide", axis="0 0 1")
                rider.append(inertial(frames[2 * len(chain["segments"]) + j], link_mass))
        parent = body(link, 2 * k + 1, (0.0, 0.0, float(length[k])), 0.0, seg["slide"])
    actuated = list(chain["joints"])
    if is_biped(entry):  # its swing foot: the stance foot's twin on a hinge at the end of the chain, level at q = 0
        swing = _add(parent, "body", name="swing_foot", pos="0 0 0", euler=_f(0, -sum(float(a) for a in angle), 0))
        _add(swing, "joint", name=SWING_ANKLE, type="hinge", axis="0 1 0")
        _foot(swing, "swing_sole", heel, toe, h, foot_mass, declared is not None)
        actuated.append(SWING_ANKLE)
    if chain["couplings"]:  # each share slide held at its ratio of the segment's slide, as stiff as the contact
        equality = _add(root, "equality")
        for c in chain["couplings"]:
            _add(equality, "joint", joint1=c["name"], joint2=c["joint"], polycoef=f"0 {_f(c['ratio'])} 0 0 0",
                 solref=_f(*solref), solimp=_f(*solimp))
    actuator = _add(root, "actuator")
    for j in actuated:
        _add(actuator, "motor", name=j, joint=j)
    if stance is not None:  # its state is MuJoCo's, written by _compiled
        _add(_add(root, "keyframe"), "key", name="stance")
    ET.indent(root, space="  ")
    return root, leg, stance
