"""The floating-base layout's roles (issue 31) and what the declaration says of each: the joints a
robot file must have, each leg's segment lengths, and the mass and its centre of every rigid part.

A role is a joint of the floating layout: ``root_x``, ``root_z`` (slides along x and z), ``root_pitch``
(the trunk's hinge about y, at the trunk point: the hip), and per leg L, from the hip down, ``{L}_hip``
and ``{L}_{j}`` for each joint j of the derived chain's stance part (the manifest's ``mjcf`` joints of
the segments below its trunk frame, last first: ``{L}_hinge0`` is the ankle). A hinge's value is the
child part's turn from its parent about +y (zmpkit's sign: z turned towards +x), zero with the leg
straight down under an upright trunk and the foot level.

The parts, read from the manifest's chain and ``NAME_mjcf_geometry`` (the bodies' masses and their
offsets in their link frames): the trunk (every declared body at the trunk point), each leg's
segments (those of the stance part: a segment's link frame has its origin at the segment's lower
joint and z along it, up the leg, which for the leg straight down is the world's), and the foot (the
declared body at the swing foot, both feet alike). The right leg is the left's twin."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .catalog import model_entry

ROOT = ("root_x", "root_z", "root_pitch")


@dataclass(frozen=True)
class Segment:
    """A leg segment: its upper and lower joint roles, its length, and its declared mass with the
    mass's centre (x, z) in the segment's link frame (origin at the lower joint, z up the segment)."""
    upper: str
    lower: str
    length: float
    mass: float
    centre: tuple


@dataclass(frozen=True)
class Declared:
    """The declaration's floating layout: ``roles`` (every joint role, the root's first, then each leg's
    from the hip down), ``legs`` (leg -> its segments from the hip down), the trunk's and each foot's
    mass (each centred at its joint: the trunk at the hips, a foot at its ankle), the ankle's height
    above the sole."""
    roles: tuple
    legs: dict
    trunk_mass: float
    foot_mass: float
    ankle_height: float


def stance_joints(chain):
    """The derived chain's joints of its stance part (the segments below the trunk frame), in the
    chain's order (from the ankle up), and the number of those segments: the joints are consumed as
    the export does, a segment's hinge first, then its slide."""
    count = (chain["trunk_frame"] + 1) // 2
    names = iter(chain["joints"])
    joints = [next(names) for seg in chain["segments"][:count] for kind in ("hinge", "slide") if seg[kind]]
    return joints, count


def declared(name, leg):
    """The :class:`Declared` layout of model ``name`` (``leg``: the bound model). A model whose legs
    slide (a telescopic segment) or that declares no foot is refused in one line: attach maps hinged
    legs with declared feet."""
    entry = model_entry(name)
    chain = entry["mjcf"]
    joints, count = stance_joints(chain)
    if chain.get("foot") is None:
        raise ValueError(f"model {name!r}: attach maps a biped that declares its feet; {name} declares none")
    if any(seg["slide"] for seg in chain["segments"][:count]):
        raise ValueError(f"model {name!r}: attach maps hinged legs; {name}'s legs slide (joints {', '.join(joints)})")
    _, length, mass, _, offset, _, ankle_height, _ = (np.asarray(v, float) for v in leg.mjcf_geometry())
    offset = offset.reshape(-1, 2)
    parts = {k: [] for k in range(count)}  # segment -> [(mass, x, z)] in its link frame
    trunk = 0.0
    for b, body in enumerate(chain["bodies"]):
        k = body["frame"] // 2
        if b == chain["foot"] or k >= count:  # the foot, or the swing chain (the right leg is the left's twin)
            continue
        x, z = offset[b][0], offset[b][1] + (length[k] if body["frame"] % 2 else 0.0)
        if k == count - 1 and abs(x) < 1e-12 and abs(z - length[k]) < 1e-12:  # at the trunk point
            trunk += mass[b]
        else:
            parts[k].append((mass[b], x, z))
    segments = []
    for k in reversed(range(count)):  # from the hip down: the upper joint of the top segment is the hip
        m = sum(p[0] for p in parts[k])
        centre = (tuple(float(sum(p[0] * p[i] for p in parts[k]) / m) for i in (1, 2)) if m > 0
                  else (0.0, float(length[k]) / 2))
        upper = "hip" if k == count - 1 else joints[k + 1]
        segments.append((upper, joints[k], float(length[k]), float(m), centre))
    legs = {side: tuple(Segment(f"{side}_{u}", f"{side}_{lo}", *rest) for u, lo, *rest in segments)
            for side in ("left", "right")}
    roles = ROOT + tuple(role for side in legs for role in
                         [legs[side][0].upper] + [seg.lower for seg in legs[side]])
    return Declared(roles, legs, float(trunk), float(mass[chain["foot"]]), float(ankle_height))
