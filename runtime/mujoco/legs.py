"""The legs of the floating-base export (issue 31), read off the derived chain: the chain's stance
part (its segments below the trunk frame, the manifest's ``mjcf.trunk_frame``) is one leg, from the
stance ankle up to the hip; a biped's swing part (on from the hip to the swing foot) must be its
mirror, and both legs of the floating tree are built from the stance part.

Every declared body is placed in *leg coordinates*: on leg segment i (0 the lowest, at the ankle),
at (x, a0 + share * s) from the segment's lower point, z up along the segment and x across it, s the
segment's slide (its length less its length at q = 0; 0 for a segment of fixed length, whose share
is then 0). A body at the hip is the trunk's; the declared foot (``mjcf.foot``) is each foot's."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIRROR_TOLERANCE = 1e-12  # the swing part's lengths, masses, inertias and places against the stance part's


@dataclass(frozen=True)
class Part:
    """A declared body in leg coordinates: mass, inertia about its centre, x, a0, share."""

    mass: float
    inertia: float
    x: float
    a0: float
    share: float

    def key(self):
        return (self.mass, self.inertia, self.x, self.a0, self.share)


@dataclass(frozen=True)
class Segment:
    """Leg segment i: its chain index (stance part) and its mirror's (swing part, or None), its
    length at q = 0, whether a hinge joins it to the segment below (the knee; the ankle for i = 0),
    whether it slides, and its parts."""

    index: int
    mirror: int | None
    length: float
    hinge: bool
    slide: bool
    parts: tuple


@dataclass(frozen=True)
class Legs:
    """The floating tree's leg (shared by both legs of a biped), the trunk's parts and the feet's mass."""

    segments: tuple  # bottom (ankle) first
    trunk: tuple  # Parts at the hip (x = a0 = 0 about the hip)
    foot_mass: float | None  # the declared foot's, None where the model declares none
    angles: np.ndarray  # the derived chain's fixed turn of each segment from its parent at q = 0
    biped: bool

    @property
    def count(self):
        return len(self.segments)


def _parts_by_segment(chain, geometry):
    """{chain segment: [Part]} of every declared body but the foot, in each segment's own leg frame
    (the stance part's pointing up from its lower point, the swing part's reversed)."""
    angle, length, mass, inertia, offset, *_ = geometry
    n_stance = (chain["trunk_frame"] + 1) // 2
    segments = len(chain["segments"])
    out = {k: [] for k in range(segments)}
    for b, body in enumerate(chain["bodies"]):
        if b == chain.get("foot"):
            continue
        frame, x, z = body["frame"], float(offset[2 * b]), float(offset[2 * b + 1])
        share = None
        if frame >= 2 * segments:  # a rider at a share of a telescopic segment's slide, from its base
            coupling = chain["couplings"][frame - 2 * segments]
            k, share, end = coupling["segment"], coupling["ratio"], False
        else:
            k, end = frame // 2, frame % 2 == 1
        L0 = float(length[k])
        if k < n_stance:  # up from the lower point (the base frame), the end frame L0 + s further
            part = (x, z + L0 if end else z, 1.0 if end else (share or 0.0))
        else:  # the swing part points down from the hip: its base is the leg's upper point, turned half a turn
            part = (-x, -z if end else L0 - z, 0.0 if end else 1.0 - (share or 0.0))
        fixed = not chain["segments"][k]["slide"]
        out[k].append(Part(float(mass[b]), float(inertia[b]), part[0], part[1], 0.0 if fixed else part[2]))
    return out


def _at_hip(part, segment):
    """A part at the segment's upper point: the hip, for the top segment."""
    return abs(part.x) <= MIRROR_TOLERANCE and abs(part.a0 - segment.length) <= MIRROR_TOLERANCE and \
        (part.share == 1.0 or not segment.slide)


def _same(a, b):
    return len(a) == len(b) and all(np.allclose(p.key(), r.key(), rtol=0, atol=MIRROR_TOLERANCE)
                                    for p, r in zip(sorted(a, key=Part.key), sorted(b, key=Part.key)))


def legs(name, chain, geometry):
    """The :class:`Legs` of model ``name`` (its manifest ``mjcf`` entry ``chain``, its
    NAME_mjcf_geometry outputs ``geometry``). A ValueError, one line naming the segment, where a
    biped's swing part is not the stance part's mirror."""
    angle, length = np.atleast_1d(geometry[0]), np.atleast_1d(geometry[1])
    n_stance = (chain["trunk_frame"] + 1) // 2
    total = len(chain["segments"])
    biped = total > n_stance
    if biped and total != 2 * n_stance:
        raise ValueError(f"model {name!r}: its swing part has {total - n_stance} segments, its stance part "
                         f"{n_stance}: the floating export needs the two legs alike")
    parts = _parts_by_segment(chain, geometry)
    flags = chain["segments"]
    segments, trunk = [], []
    for i in range(n_stance):
        mirror = 2 * n_stance - 1 - i if biped else None
        seg = Segment(i, mirror, float(length[i]), bool(flags[i]["hinge"]), bool(flags[i]["slide"]), ())
        if not seg.hinge:
            raise ValueError(f"model {name!r}: stance segment {i} has no hinge below it: the floating export "
                             "needs every segment of a leg hinged to the one below (the ankle, the knees)")
        top = i == n_stance - 1
        own = [p for p in parts[i] if not (top and _at_hip(p, seg))]
        trunk += [p for p in parts[i] if top and _at_hip(p, seg)]
        if biped:
            swing = Segment(mirror, i, float(length[mirror]), False, bool(flags[mirror]["slide"]), ())
            theirs = [p for p in parts[mirror] if not (top and _at_hip(p, swing))]
            trunk += [p for p in parts[mirror] if top and _at_hip(p, swing)]
            # the joint at this segment's lower end is the swing part's joint at its mirror's far end
            knee = True if i == 0 else bool(flags[mirror + 1]["hinge"])
            if abs(swing.length - seg.length) > MIRROR_TOLERANCE or swing.slide != seg.slide or knee != seg.hinge \
                    or not _same(own, theirs):
                raise ValueError(f"model {name!r}: swing segment {mirror} is not the mirror of stance segment {i} "
                                 "(length, joints, masses, inertias or their places differ): the floating export "
                                 "builds both legs from the stance part")
        segments.append(Segment(i, mirror, seg.length, seg.hinge, seg.slide, tuple(own)))
    foot = chain.get("foot")
    return Legs(tuple(segments), tuple(Part(p.mass, p.inertia, 0.0, 0.0, 0.0) for p in trunk),
                None if foot is None else float(np.atleast_1d(geometry[2])[foot]), angle.astype(float), biped)
