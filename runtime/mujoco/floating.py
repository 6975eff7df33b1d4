"""The floating-base export (issue 31): the robot as one free planar tree, support passing from foot
to foot through contact alone (the layout helpers S and A code against, /work/prompts/floating.md).

- ``trunk``, the tree's root, on a planar root (``root_x`` and ``root_z`` slides, ``root_pitch``
  hinge about y), its origin and site ``trunk`` at the model's trunk point (the hip); its mass the
  declared bodies centred there, its inertia theirs (at least INERTIA_FLOOR);
- per leg L ("left", the stance foot at the start, and for a biped "right") the derived chain's
  stance part (:mod:`legs`), reversed, from the hip down: ``{L}_link{i}`` per segment i (0 the
  lowest) on the hinge ``{L}_hip`` (the top one) or ``{L}_hinge{i+1}`` (the knee above it), a
  telescopic segment's lower end ``{L}_link{i}_lower`` on the slide ``{L}_slide{i}``, a body at a
  share of that slide on a rider slide of its own held there by an equality; then ``{L}_foot`` on
  ``{L}_hinge0`` (the ankle) with its sole box ``{L}_sole``. Every body's frame is the world's with
  the leg straight down under an upright trunk (every hinge at 0); a slide's value is its
  segment's length less its length at q = 0, its ``ref`` the keyframe's (MuJoCo's qpos0: every
  constraint is softened by the inverse inertia there, the prismatic legs at zero length singular);
- the bodies' masses and inertias merged as the stance-rooted export merges them
  (:func:`mjcf.inertial`); a biped's feet of its declared foot's mass, centred at the ankle;
- a motor on each leg joint (``ctrl`` = the joint force), none on the root; joint damping and
  friction as the derived joints' (a biped's hips as its hip joint's); a telescopic leg's range
  where its length is limited; the keyframe ``stance`` at the walk's start, the left foot flat at
  x = 0 and the right level (the joint map, :mod:`floating_map`).
"""
from __future__ import annotations

from functools import lru_cache

import xml.etree.ElementTree as ET

import numpy as np

from .. import load
from .catalog import model_entry
from .engine import import_mujoco
from .floating_map import LEGS, FloatingMap, leg_joints
from .legs import legs as legs_of
from .mjcf import _add, _f, _foot, checked, coordinate_limits, header, inertial
from .mjcf_sensors import add_sensors
from .settings import FILLER_MASS, LIMIT_SOLIMP

ROOT_JOINTS = (("root_x", "slide", "1 0 0"), ("root_z", "slide", "0 0 1"), ("root_pitch", "hinge", "0 1 0"))


def _geometry(leg):
    return [np.atleast_1d(v) for v in leg.mjcf_geometry()]


@lru_cache(maxsize=None)  # default_base asks it before the export builds the same legs
def holds(name):
    """Why the floating layout cannot hold model ``name``'s chain at its declared parameters (the one
    line :func:`legs.legs` refuses it with: a leg segment welded to the one below, a swing part that
    is not the stance part's mirror; or the manifest's reason it has no chain), or None where it can."""
    chain = model_entry(name)["mjcf"]
    if "error" in chain:
        return chain["error"]
    try:
        legs_of(name, chain, _geometry(load(name)))
    except ValueError as error:
        return str(error)
    return None


def document(name, **options):
    """(the <mujoco> element of the floating export, its key ``stance`` empty; the bound model; the
    keyframe's (q, dq)): a pure function of the manifest's entry and the parameters, as
    :func:`mjcf.document`, whose options it takes."""
    o = checked(name, **options)
    geometry = _geometry(o.leg)
    legs = legs_of(name, o.chain, geometry)
    h, joints = float(geometry[6][0]), o.chain["joints"]
    slides = np.zeros(len(joints))
    if o.stance is not None:  # qpos0 of each slide: the keyframe's length
        slides = np.asarray(o.leg.joint_map(o.stance[0]), float)
    ref = {i: float(slides[joints.index(f"slide{i}")]) for i in range(legs.count) if f"slide{i}" in joints}
    ranges, _ = coordinate_limits(o.leg, joints, np.zeros(len(joints)) if o.stance is None else o.stance[0])
    derived = {f"{kind}{i}": joints.index(f"{kind}{i}") for kind in ("hinge", "slide") for i in range(legs.count)
               if f"{kind}{i}" in joints}
    hip = joints.index(f"hinge{legs.count}") if legs.biped else None  # the biped's derived hip joint

    root, world = header(name, o, float(geometry[7][0]), "floating.py")
    height = h + sum(seg.length + ref.get(seg.index, 0.0) for seg in legs.segments)
    trunk = _add(world, "body", name="trunk", pos=_f(0, 0, height))
    for joint, kind, axis in ROOT_JOINTS:
        _add(trunk, "joint", name=joint, type=kind, axis=axis, **({"ref": _f(height)} if joint == "root_z" else {}))
    trunk.append(inertial([(p.mass, 0.0, 0.0, p.inertia) for p in legs.trunk], FILLER_MASS))
    _add(trunk, "site", name="trunk", pos="0 0 0", size="0.005")

    def joint(body, name, kind, derived_index, axis="0 1 0", **extra):
        losses = {key: _f(v[derived_index]) for key, v in (("damping", o.damping), ("frictionloss", o.frictionloss))
                  if v is not None and derived_index is not None and v[derived_index] != 0}
        _add(body, "joint", name=name, type=kind, axis=axis, **extra, **losses)

    equalities = []
    for leg in LEGS[:1 + legs.biped]:
        parent, pos, above = trunk, 0.0, None
        for seg in reversed(legs.segments):
            i, L0, r = seg.index, seg.length, ref.get(seg.index, 0.0)
            link = _add(parent, "body", name=f"{leg}_link{i}", pos=_f(0, 0, pos))
            joint(link, f"{leg}_hip" if above is None else f"{leg}_hinge{above}", "hinge",
                  hip if above is None else derived[f"hinge{above}"])
            upper = [(p.mass, p.x, p.a0 - L0, p.inertia) for p in seg.parts if p.share == 1.0 or not seg.slide]
            link.append(inertial(upper, o.link_mass))
            if not seg.slide:
                _add(link, "geom", type="capsule", fromto=_f(0, 0, 0, 0, 0, -L0), size="0.004", contype="0",
                     conaffinity="0", group="1")
                parent, pos = link, -L0
            else:
                name_, j = f"{leg}_slide{i}", derived[f"slide{i}"]
                for c, p in enumerate(p for p in seg.parts if 0.0 < p.share < 1.0):
                    rider = _add(link, "body", name=f"{leg}_rider{i}_{c}_body", pos=_f(0, 0, p.a0 - L0 - (1 - p.share) * r))
                    joint(rider, f"{leg}_rider{i}_{c}", "slide", None, "0 0 -1", **({"ref": _f((1 - p.share) * r)} if r else {}))
                    rider.append(inertial([(p.mass, p.x, 0.0, p.inertia)], o.link_mass))
                    equalities.append((f"{leg}_rider{i}_{c}", name_, 1 - p.share))
                lower = _add(link, "body", name=f"{leg}_link{i}_lower", pos=_f(0, 0, -(L0 + r)))
                limit = {} if ranges[j] is None else dict(limited="true", range=_f(*ranges[j]),
                                                          solreflimit=_f(*o.solref), solimplimit=_f(*LIMIT_SOLIMP))
                joint(lower, name_, "slide", j, "0 0 -1", **({"ref": _f(r)} if r else {}), **limit)
                lower.append(inertial([(p.mass, p.x, p.a0, p.inertia) for p in seg.parts if p.share == 0.0],
                                      o.link_mass))
                parent, pos = lower, 0.0
            above = i
        foot = _add(parent, "body", name=f"{leg}_foot", pos=_f(0, 0, pos))
        joint(foot, f"{leg}_hinge0", "hinge", derived["hinge0"])
        _foot(foot, f"{leg}_sole", o.heel, o.toe, h, o.foot_mass, o.declared is not None)
    if equalities:  # each rider held at its share of its segment's slide, as stiff as the contact
        equality = _add(root, "equality")
        for rider, slide, ratio in equalities:
            _add(equality, "joint", joint1=rider, joint2=slide, polycoef=f"0 {_f(ratio)} 0 0 0",
                 solref=_f(*o.solref), solimp=_f(*o.solimp))
    actuator = _add(root, "actuator")
    for leg in LEGS[:1 + legs.biped]:
        for name_, kind, *_ in leg_joints(legs, leg):
            if kind != "rider":
                _add(actuator, "motor", name=name_, joint=name_)
    add_sensors(root, {leg: f"{leg}_foot" for leg in LEGS[:1 + legs.biped]})  # the robot's senses
    if o.stance is not None:
        _add(_add(root, "keyframe"), "key", name="stance")
    ET.indent(root, space="  ")
    return root, o.leg, o.stance


def floating_map(mj, leg):
    """The :class:`floating_map.FloatingMap` of the bound model ``leg`` onto its compiled floating tree ``mj``."""
    chain = model_entry(leg.name)["mjcf"]
    geometry = _geometry(leg)
    return FloatingMap(mj, leg, chain, legs_of(leg.name, chain, geometry), geometry[6][0])


def set_state(mj, data, leg, q, dq, stance="left", planted=0.0, mapping=None):
    """MuJoCo's floating state at zmpkit's (q, dq) with leg ``stance`` flat at x = ``planted`` (the
    joint map), the trunk upright and still, the swing foot level."""
    mujoco = import_mujoco()
    mapping = mapping or floating_map(mj, leg)
    data.qpos[:], data.qvel[:], _ = mapping.motion(q, dq, np.zeros(len(q)), stance, planted)
    mujoco.mj_forward(mj, data)

