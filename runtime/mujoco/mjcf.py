"""The stance-rooted MJCF of a model (base="stance", the model-exact plant): a pure function of its
manifest entry and parameters (see the package's docstring for what it holds); and what both bases
share: the export's options checked (:func:`checked`), the document's header and the bodies'
helpers. runtime/mujoco/export.py writes and compiles either base."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from types import SimpleNamespace

import numpy as np

from .. import load, options as checks, walk
from .catalog import has_swing_foot, model_entry, walks
from .chains import start_state
from .inputs import contact_options, per_joint, sole_bounds
from .mjcf_sensors import add_sensors
from .settings import (CONES, CONTACT, DEFAULT_CONTACT, FILLER_MASS, FOOT_MASS, INERTIA_FLOOR, LIMIT_SOLIMP, LINK_MASS, SOLE_HALF_WIDTH,
                       SOLE_THICKNESS, SWING_ANKLE, TIMESTEP)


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


def coordinate_limits(leg, joints, q):
    """How MuJoCo keeps every declared coordinate within its limits (``leg.limits``, the manifest's
    ``coordinates``): (per derived joint its range (low, high) or None; fixed tendons [(coordinate,
    {joint: coefficient}, (low, high))]). MuJoCo limits joints and tendons, zmpkit declares
    coordinates. Where the joint map s(q) is affine (derive/chain.py: relative angles and lengths
    minus their values at q = 0), each coordinate is affine in the joint values, q_i = row i of
    J^-1 (s - s0) with s0 = s(q) - J q: a coordinate that is one joint's value (row i one entry:
    an absolute shank angle, a relative knee, a telescopic leg's length) is limited by that joint's
    range; any other (an absolute thigh angle, the sum of two hinges) by a fixed tendon of
    coefficients J^-1[i] over the joints, its range shifted by J^-1[i] s0. So each limited
    coordinate is bounded itself, absolute or relative; not the image of the limits' box in the
    joints, which keeps no coordinate in its own limits. A coordinate whose row is not the same at
    ``q`` and at every corner of the limits' box (a map not affine) gets neither."""
    n = len(q)
    limits = np.array(list(leg.limits.values()), float)
    limited = np.flatnonzero(np.isfinite(limits).all(axis=1))
    if not limited.size:
        return [None] * len(joints), []

    def inverse(at):
        inv = np.linalg.inv(leg.joint_jacobian(at).reshape(n, n))
        snapped = np.round(inv)  # the sums of angles a chain of relative hinges makes read back exactly
        return np.where(np.abs(inv - snapped) < 1e-12, snapped, inv)

    Jinv = inverse(q)
    s0 = np.asarray(leg.joint_map(q), float) - leg.joint_jacobian(q).reshape(n, n) @ q
    corners = [q.copy() for _ in range(2 ** len(limited))]
    for c, corner in enumerate(corners):
        corner[limited] = [limits[i][(c >> b) & 1] for b, i in enumerate(limited)]
    rows = [inverse(c) for c in corners]
    ranges, tendons = [None] * len(joints), []
    for i in limited:
        if any(np.abs(r[i] - Jinv[i]).max() > 1e-12 for r in rows):
            continue
        row, shift = Jinv[i], float(Jinv[i] @ s0)
        used = np.flatnonzero(row)
        if len(used) == 1:  # the joint's value s_k = q_i / c + s0_k
            (k,) = used
            ranges[k] = tuple(sorted(float(v / row[k] + s0[k]) for v in limits[i]))
        else:
            tendons.append((list(leg.limits)[i], {joints[k]: float(row[k]) for k in used},
                            (float(limits[i][0] + shift), float(limits[i][1] + shift))))
    return ranges, tendons


def checked(name, *, heel=None, toe=None, link_mass=None, foot_mass=None, timestep=TIMESTEP, contact=DEFAULT_CONTACT,
            cone=CONES[0], solref=None, solimp=None, noslip_iterations=None, friction=None, damping=None,
            frictionloss=None, stance=None, **params):
    """The export's options of model ``name`` checked, both bases' (:func:`model`): a namespace of
    them, with the manifest's ``entry``, its ``chain``, the bound model ``leg``, the ``contact``
    (:func:`contact_options`: None where MuJoCo's own default is meant), the ``solref`` and
    ``solimp`` of the declaration's own constraints and the keyframe's checked (q, dq) ``stance``
    (None for a model that does not walk and has none given)."""
    entry = model_entry(name)
    heel, toe = sole_bounds(entry, heel, toe)
    chain = entry["mjcf"]
    contact = contact_options(contact, cone, solref, solimp, noslip_iterations, friction)
    # the declaration's own constraints (limits, couplings) as stiff as the tuned contact where it is MuJoCo's
    solref, solimp = (CONTACT[k] if contact[k] is None else contact[k] for k in ("solref", "solimp"))
    damping, frictionloss = (chain[key] if v is None else per_joint(key, v, chain["joints"]) for key, v in
                             (("damping", damping), ("frictionloss", frictionloss)))  # the declared by default
    declared = chain.get("foot")
    if declared is not None and foot_mass is not None:
        raise ValueError(f"option 'foot_mass': {name} declares its feet's mass, a parameter of the model: set that")
    if link_mass is None:
        link_mass = FILLER_MASS if has_swing_foot(entry) else LINK_MASS
    for key, value in (("link_mass", link_mass), ("foot_mass", FOOT_MASS if foot_mass is None else foot_mass),
                       ("timestep", timestep)):
        checks.number(key, value, 0.0, 1.0, True)
    leg = load(name, **params)
    if declared is not None:  # MuJoCo refuses a massless moving body: a declared 0 gets the filler
        foot_mass = max(float(np.atleast_1d(leg.mjcf_geometry()[2])[declared]), FILLER_MASS)
    elif foot_mass is None:
        foot_mass = FOOT_MASS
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
    return SimpleNamespace(entry=entry, heel=heel, toe=toe, chain=chain, contact=contact, solref=solref, solimp=solimp,
                           damping=damping,
                           frictionloss=frictionloss, declared=declared, link_mass=link_mass, foot_mass=foot_mass,
                           timestep=timestep, leg=leg, stance=stance)


def header(name, o, gravity, module="mjcf.py"):
    """(the <mujoco> element, its <worldbody>) of either base: the compiler, the step, the contact's
    defaults (``o``: :func:`checked`'s options) and the ground plane."""
    root = ET.Element("mujoco", model=name)
    root.append(ET.Comment(" DO NOT EDIT: written by zmpkit export-mjcf from the manifest's derived chain "
                           f"(runtime/mujoco/{module}) "))
    _add(root, "compiler", angle="radian", inertiafromgeom="false")
    written = {k: v for k, v in o.contact.items() if v is not None}  # MuJoCo's own defaults where None
    _add(root, "option", timestep=_f(o.timestep), integrator="Euler", cone=written["cone"],
         **({"noslip_iterations": str(written["noslip_iterations"])} if "noslip_iterations" in written else {}),
         gravity=_f(0, 0, -gravity))
    default = _add(root, "default")
    geom = {**{k: _f(*v) for k, v in written.items() if k in ("solref", "solimp")},
            **({"friction": _f(written["friction"], 0.005, 0.0001)} if "friction" in written else {})}
    if geom:
        _add(default, "geom", **geom)
    _add(default, "motor", ctrllimited="false")
    world = _add(root, "worldbody")
    _add(world, "geom", name="ground", type="plane", size="10 1 0.1")
    return root, world


def document(name, **options):
    """(the <mujoco> element of :func:`model`, its key ``stance`` without a state yet; the bound
    model; the keyframe's checked (q, dq), None for a model that does not walk and has none given):
    a pure function of the manifest's entry and the parameters."""
    o = checked(name, **options)
    entry, heel, toe, chain, solref, solimp, damping, frictionloss, declared, link_mass, foot_mass, leg, stance = (
        o.entry, o.heel, o.toe, o.chain, o.solref, o.solimp, o.damping, o.frictionloss, o.declared, o.link_mass,
        o.foot_mass, o.leg, o.stance)
    q0 = np.zeros(len(entry["coordinates"])) if stance is None else stance[0]
    ranges, tendons = coordinate_limits(leg, chain["joints"], q0)
    # MuJoCo's qpos0 (each joint's ref, the bodies placed there) is the keyframe's pose where a limit
    # acts on a hinge: MuJoCo softens every constraint by the inverse inertia at qpos0, which a chain
    # of almost massless links straight up (qpos = 0, singular) has huge (the articulated leg's hinges
    # 5e9 and 2e10, 1.6e6 at its stance), and a hinge's limit then gives way by radians. A slide's
    # holds at qpos = 0 (the prismatic leg's 2 mm); elsewhere qpos0 stays 0, so the contact, also
    # softened at qpos0, and every shipped walk are unchanged
    hinged = [j for j, r in zip(chain["joints"], ranges) if r is not None] + [j for t in tendons for j in t[1]]
    ref = np.asarray(leg.joint_map(q0), float) if stance is not None and any(j.startswith("hinge") for j in hinged) \
        else np.zeros(len(chain["joints"]))
    angle, length, mass, inertia, offset, tilt, ankle_height, gravity = (
        np.atleast_1d(v) for v in leg.mjcf_geometry())
    h = float(ankle_height[0])
    frames = {}
    for k, body in enumerate(chain["bodies"]):
        if k == declared:  # carried by MuJoCo's swing foot body, below
            continue
        turning = 0.0 if body["upright"] else float(inertia[k])  # an upright body's would turn with the link here
        frames.setdefault(body["frame"], []).append(
            (float(mass[k]), float(offset[2 * k]), float(offset[2 * k + 1]), turning))
    sites = {chain["trunk_frame"]: "trunk"}
    joint_names = iter(chain["joints"])

    root, world = header(name, o, gravity[0])
    foot = _add(world, "body", name="foot", pos=_f(0, 0, h))
    for joint, kind, axis in (("foot_x", "slide", "1 0 0"), ("foot_z", "slide", "0 0 1"),
                              ("foot_pitch", "hinge", "0 1 0")):
        _add(foot, "joint", name=joint, type=kind, axis=axis)
    _foot(foot, "sole", heel, toe, h, foot_mass, declared is not None)

    def body(parent, frame, pos, euler, joint):
        """Frame ``frame``'s body in ``parent``: link{k} at segment k's start (even), end{k} at its end."""
        jname = next(joint_names) if joint else None
        k = chain["joints"].index(jname) if joint else None
        hinge = joint and jname.startswith("hinge")
        turn = float(ref[k]) if hinge else 0.0  # the body placed as at its joint's qpos0 = ref
        lift = float(ref[k]) if joint and not hinge else 0.0
        element = _add(parent, "body", name=f"{'link' if frame % 2 == 0 else 'end'}{frame // 2}",
                       pos=_f(pos[0], pos[1], pos[2] + lift), euler=_f(0, euler + turn, 0))
        if joint:
            kind, axis = ("hinge", "0 1 0") if hinge else ("slide", "0 0 1")
            friction_of = {key: _f(v[k]) for key, v in (("damping", damping), ("frictionloss", frictionloss))
                           if v is not None and v[k] != 0}
            limit = {} if ranges[k] is None else dict(  # the contact's timeconst, MuJoCo's hardest impedance
                limited="true", range=_f(*ranges[k]), solreflimit=_f(*solref), solimplimit=_f(*LIMIT_SOLIMP))
            _add(element, "joint", name=jname, type=kind, axis=axis, **({"ref": _f(ref[k])} if ref[k] else {}),
                 **friction_of, **limit)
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
                at = share["ratio"] * float(ref[chain["joints"].index(share["joint"])])  # its share of qpos0
                rider = _add(link, "body", name=share["name"], pos=_f(0, 0, at))
                _add(rider, "joint", name=share["name"], type="slide", axis="0 0 1", **({"ref": _f(at)} if at else {}))
                rider.append(inertial(frames[2 * len(chain["segments"]) + j], link_mass))
        parent = body(link, 2 * k + 1, (0.0, 0.0, float(length[k])), 0.0, seg["slide"])
    actuated = list(chain["joints"])
    if has_swing_foot(entry):  # its swing foot: the stance foot's twin on a hinge at the end of the chain, level at q = 0
        swing = _add(parent, "body", name="swing_foot", pos="0 0 0", euler=_f(0, -sum(float(a) for a in angle), 0))
        _add(swing, "joint", name=SWING_ANKLE, type="hinge", axis="0 1 0")
        _foot(swing, "swing_sole", heel, toe, h, foot_mass, declared is not None)
        actuated.append(SWING_ANKLE)
    if chain["couplings"]:  # each share slide held at its ratio of the segment's slide, as stiff as the contact
        equality = _add(root, "equality")
        for c in chain["couplings"]:
            _add(equality, "joint", joint1=c["name"], joint2=c["joint"], polycoef=f"0 {_f(c['ratio'])} 0 0 0",
                 solref=_f(*solref), solimp=_f(*solimp))
    if tendons:  # a coordinate no joint's value is: a fixed tendon, limited as the joints are
        tendon = _add(root, "tendon")
        for coordinate, coefficients, bounds in tendons:
            fixed = _add(tendon, "fixed", name=f"limit_{coordinate}", limited="true", range=_f(*bounds),
                         solreflimit=_f(*solref), solimplimit=_f(*LIMIT_SOLIMP))
            for joint, coefficient in coefficients.items():
                _add(fixed, "joint", joint=joint, coef=_f(coefficient))
    actuator = _add(root, "actuator")
    for j in actuated:
        _add(actuator, "motor", name=j, joint=j)
    # the robot's senses: the body ``foot`` is always the stance foot (rerooted at each landing)
    add_sensors(root, {"stance": "foot", **({"swing": "swing_foot"} if has_swing_foot(entry) else {})})
    if stance is not None:  # its state is MuJoCo's, written by _compiled
        _add(_add(root, "keyframe"), "key", name="stance")
    ET.indent(root, space="  ")
    return root, leg, stance
