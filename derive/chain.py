"""The MuJoCo joint chain of a declared skeleton, derived (issue 10).

MuJoCo's joints are relative: a hinge turns a body about y relative to its parent, a slide moves it
along its own z axis. zmpkit's coordinates may be absolute. From the skeleton alone (the points drawn
from the stance ankle to the trunk, and on for a biped to the swing foot) this module derives:

- the segments between consecutive points, each with its direction angle phi (from the upward
  vertical, positive forward: the segment is L (sin phi, cos phi)) and length L. A segment gets a
  hinge where its angle relative to the previous segment depends on q, a slide where its length
  does. Each joint value is that relative angle or length minus its value at q = 0 (the constant
  part is the body's fixed orientation or offset in the model);
- the joint map s(q), its Jacobian J = ds/dq (square: one joint per coordinate) and the joint
  forces by virtual work, tau . dq = tau_s . ds, so tau_s = J^-T tau;
- every body with mass, attached to the first link frame in which its centre (and, for a body
  with inertia that turns, its angle) is constant: its offset (x, z) and tilt in that frame. An
  upright body (its angle fixed: a trunk held level, issue 31) turns with no link: it is attached
  by its centre, flagged ``upright``, its tilt its angle in the world; an export rooted at the
  stance foot carries its mass there, not its inertia, which would turn with the link;
- the declared joint losses (``damping``, ``frictionloss``: {joint: value}), one value a joint;
- a biped's foot: the point mass centred at the chain's free end (the swing foot), which MuJoCo
  carries in a foot body of its own (the stance foot its twin).

Frames: segment k has a base frame at its first point, axis z along the segment (after its hinge),
and an end frame at its second point (after its slide; rigidly L0 further along z without one).
MuJoCo's rotation by a about y takes z = (0, 0, 1) to (sin a, 0, cos a): zmpkit's angle, with
zmpkit's y as MuJoCo's z.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from .geometry import JOINT_LOSSES, GeometryError
from .leg import DerivationError
from .spec import Port, Spec
from .trig import TrigRing

OFFSETS = (sp.Integer(0), sp.pi, -sp.pi / 2, sp.pi / 2)


@dataclass(frozen=True)
class Segment:
    """Between two consecutive skeleton points: absolute angle ``phi``, length ``length``, and
    whether MuJoCo needs a hinge (its relative angle varies) and a slide (its length varies)."""

    phi: sp.Expr
    length: sp.Expr
    hinge: bool
    slide: bool
    parent: int  # the segment whose end frame it hangs from (-1: the stance foot)


class Chain:
    """The joint chain of ``points`` (the skeleton) for coordinates ``q``,
    the stance ankle first."""

    def __init__(self, name, q, angles, parameters, points, bodies, samples, foot=None, losses=None):
        self.name = name
        self.losses = losses or {}  # {"damping": {joint: value}, "frictionloss": ...}, as declared
        self.foot_point = None if foot is None else sp.Matrix(foot)  # a biped's swing foot: the free end
        self.q = tuple(q)
        self.parameters = tuple(parameters)
        self.points = [sp.Matrix(p) for p in points]
        self.bodies = bodies
        self.samples = samples  # [{symbol: value}] postures (and parameter values) to check signs at
        self.ring = TrigRing(angles)
        self._couplings = []

    def _zero(self, expr):
        return self.ring.is_zero(expr)

    def _constant(self, expr):
        return all(self._zero(sp.diff(expr, q)) for q in self.q)

    def _positive(self, expr):
        values = [float(expr.xreplace(s)) for s in self.samples]
        return all(v > 0 for v in values)

    def _direction(self, d, what):
        """phi with d = L (sin phi, cos phi), L > 0: one of the trig arguments in d, or one of them
        turned by a quarter or half turn."""
        args = sorted({f.args[0] for f in sp.sympify(d[0] + d[1]).atoms(sp.sin, sp.cos)}, key=sp.default_sort_key)
        for arg in args + [sp.Integer(0)]:
            for offset in OFFSETS:
                a = arg + offset
                cross = d[0] * sp.cos(a) - d[1] * sp.sin(a)
                length = d[0] * sp.sin(a) + d[1] * sp.cos(a)
                if self._zero(cross) and self._positive(length):
                    return a, self.ring.normal(length)
        raise DerivationError(f"{self.name}: {what} = {tuple(d)} points along no angle of the coordinates: "
                              "the MuJoCo chain needs each segment along a coordinate's angle (or a fixed turn of it)")

    @cached_property
    def segments(self):
        out = []
        for k in range(1, len(self.points)):
            parent = k - 2  # segment k-1 joins points k-1 and k and hangs from segment k-2
            phi, length = self._direction(self.points[k] - self.points[k - 1], f"segment {k - 1}")
            prev = out[parent].phi if parent >= 0 else sp.Integer(0)
            out.append(Segment(phi, length, not self._constant(phi - prev), not self._constant(length), parent))
        return out

    def _at_zero(self, expr):
        return sp.simplify(expr.xreplace({q: 0 for q in self.q}))

    @cached_property
    def joint_values(self):
        """s(q): per segment its relative angle (hinge) then its length (slide), minus their values at q = 0."""
        s, names = [], []
        for k, seg in enumerate(self.segments):
            prev = self.segments[seg.parent].phi if seg.parent >= 0 else sp.Integer(0)
            rel = seg.phi - prev
            if seg.hinge:
                s.append(sp.expand(rel - self._at_zero(rel)))
                names.append(f"hinge{k}")
            if seg.slide:
                s.append(sp.expand(seg.length - self._at_zero(seg.length)))
                names.append(f"slide{k}")
        if len(s) != len(self.q):
            raise DerivationError(f"{self.name}: the skeleton gives {len(s)} MuJoCo joints ({', '.join(names)}) for "
                                  f"{len(self.q)} coordinates: declare the points between which each coordinate acts")
        return sp.Matrix(s), names

    @cached_property
    def jacobian(self):
        J = self.joint_values[0].jacobian(self.q).applyfunc(self.ring.normal)
        if self._zero(J.det()):
            raise DerivationError(f"{self.name}: the joint map of the MuJoCo chain is singular")
        return J

    def joint_forces(self, tau):
        """tau_s = J^-T tau: the joint forces doing the work of the generalised forces tau."""
        J = self.jacobian
        sol = J.T.adjugate() * sp.Matrix(tau) / J.det()
        return sol.applyfunc(lambda e: self.ring.cancel(sp.expand(e)))

    @cached_property
    def frames(self):
        """Per segment, (origin, phi) of its base frame and of its end frame."""
        out = []
        for k, seg in enumerate(self.segments):
            out.append((self.points[k], seg.phi))
            out.append((self.points[k + 1], seg.phi))
        return out

    def _local(self, body, origin, phi):
        """(x, z, tilt) of a body in the frame at ``origin`` turned by ``phi``; an upright body's
        tilt is its angle in the world (it turns with no frame)."""
        r = sp.Matrix(body.position) - origin
        return (r[0] * sp.cos(phi) - r[1] * sp.sin(phi), r[0] * sp.sin(phi) + r[1] * sp.cos(phi),
                sp.sympify(body.angle) - (0 if body.upright(self.q) else phi))

    def _turns(self, body):
        """A rigid body whose angle the frame it rides in must carry."""
        return body.inertia != 0 and not body.upright(self.q)

    @cached_property
    def attachments(self):
        """Per body: (frame index, local x, local z, tilt), constants of the parameters. A body fixed in
        no link frame but sliding along a telescopic segment at a fixed share c of its length (a
        telescopic leg's mass at mid-leg) gets a frame of its own, a slide coupled to the segment's by
        c (:attr:`couplings`); its index follows the links' frames."""
        out = []
        for body in self.bodies:
            for f, (origin, phi) in enumerate(self.frames):
                x, z, tilt = self._local(body, origin, phi)
                checks = (x, z) + ((tilt,) if self._turns(body) else ())
                if all(self._constant(e) for e in checks):
                    out.append((f, self._at_zero(x), self._at_zero(z), self._at_zero(tilt) if body.inertia != 0 else 0))
                    break
            else:
                out.append(self._coupled(body))
        return out

    def _coupled(self, body):
        for k, seg in enumerate(self.segments):
            if not seg.slide:
                continue
            x, z, tilt = self._local(body, self.points[k], seg.phi)
            share = self.ring.cancel(sp.diff(z, self.q[self.q_index(seg.length)])) if self.q_index(seg.length) is not None else None
            if share is None or not self._constant(share):
                continue
            rest = z - share * seg.length
            checks = (x, rest, share) + ((tilt,) if self._turns(body) else ())
            if all(self._constant(e) for e in checks):
                index = 2 * len(self.segments) + len(self._couplings)
                self._couplings.append({"name": f"share{k}_{len(self._couplings)}", "joint": f"slide{k}",
                                        "segment": k, "ratio": float(self._at_zero(share))})
                return (index, self._at_zero(x), self._at_zero(z), self._at_zero(tilt) if body.inertia != 0 else 0)
        raise DerivationError(f"{self.name}: body {body.name} moves with no link of the MuJoCo chain "
                              "(its centre is fixed in no link frame, nor at a fixed share of a telescopic segment)")

    def q_index(self, length):
        """The coordinate a segment's length is (a telescopic leg's), or None."""
        for i, q in enumerate(self.q):
            if self._zero(sp.sympify(length) - q):
                return i
        return None

    @cached_property
    def couplings(self):
        """Per coupled frame (:attr:`attachments`): its slide's name, the segment slide it follows and
        the share: MuJoCo keeps share = ratio * slide by an equality constraint."""
        self.attachments  # noqa: B018 - fills _couplings
        return list(self._couplings)

    @cached_property
    def foot(self):
        """The index of the body that is a biped's foot (a point mass centred at the swing foot), or None."""
        if self.foot_point is None:
            return None
        for k, body in enumerate(self.bodies):
            if body.inertia == 0 and all(self._zero(e) for e in sp.Matrix(body.position) - self.foot_point):
                return k
        return None

    def description(self, trunk_point):
        """What the manifest says of the chain: the segments' joints and parents, the bodies' frames,
        the frames whose origins are the trunk and (a biped's) swing foot, the body that is its foot."""
        _, names = self.joint_values
        return {
            "trunk_frame": 2 * trunk_point - 1,
            "end_frame": 2 * len(self.segments) - 1,
            "segments": [{"hinge": s.hinge, "slide": s.slide, "parent": s.parent} for s in self.segments],
            "joints": names,
            "bodies": [{"name": b.name, "frame": a[0], "upright": b.upright(self.q)}
                       for b, a in zip(self.bodies, self.attachments)],
            "couplings": self.couplings,
            "foot": self.foot,
            **self.joint_losses,
        }

    @cached_property
    def joint_losses(self):
        """{"damping": [...], "frictionloss": [...]}: per joint of the chain its declared loss, 0 where
        none; a loss naming no joint of the chain is a GeometryError naming it and the joints."""
        _, names = self.joint_values
        for key in JOINT_LOSSES:
            unknown = sorted(set(self.losses.get(key, {})) - set(names))
            if unknown:
                raise GeometryError(f"{self.name}: {key} of joint(s) {unknown}: the MuJoCo chain's joints are "
                                    f"{', '.join(names)}")
        return {key: [float(self.losses.get(key, {}).get(j, 0.0)) for j in names] for key in JOINT_LOSSES}

    def functions(self, prefix, tau_symbols, ankle_height, gravity):
        """The generated functions of the chain: joint map, its Jacobian, joint forces, MJCF geometry."""
        q = Port("q", self.q)
        p = Port("p", self.parameters)
        s, _ = self.joint_values
        J = self.jacobian
        n = len(self.q)
        consts = []
        for seg in self.segments:
            prev = self.segments[seg.parent].phi if seg.parent >= 0 else sp.Integer(0)
            consts.append((self._at_zero(seg.phi - prev), self._at_zero(seg.length)))
        att = self.attachments
        geometry = (Port("angle", tuple(c[0] for c in consts)), Port("length", tuple(c[1] for c in consts)),
                    Port("mass", tuple(sp.sympify(b.mass) for b in self.bodies)),
                    Port("inertia", tuple(sp.sympify(b.inertia) for b in self.bodies)),
                    Port("offset", tuple(v for a in att for v in (a[1], a[2]))),
                    Port("tilt", tuple(sp.sympify(a[3]) for a in att)),
                    Port("ankle_height", (sp.sympify(ankle_height),)), Port("gravity", (gravity,)))
        return (
            Spec(f"{prefix}_joint_map", (q, p), (Port("s", tuple(s)),), "MuJoCo chain",
                 "MuJoCo joint values of the coordinates (relative angles and lengths, from q = 0)"),
            Spec(f"{prefix}_joint_jacobian", (q, p), (Port("J", tuple(J)),), "MuJoCo chain",
                 f"ds/dq of the joint map, row-major {n} x {n}"),
            Spec(f"{prefix}_joint_forces", (q, Port("tau", tuple(tau_symbols)), p),
                 (Port("tau_s", tuple(self.joint_forces(tau_symbols))),), "MuJoCo chain",
                 "MuJoCo joint forces of the generalised forces, by virtual work: J^-T tau"),
            Spec(f"{prefix}_mjcf_geometry", (p,), geometry, "MuJoCo chain",
                 "per segment its fixed turn and length at q = 0; per body mass, inertia, offset (x, z) and tilt "
                 "in its link frame; the ankle's height above the sole; gravity"),
        )


def working_samples(coordinates, parameters, count=3):
    """Postures spanning each coordinate's sample range (or limits, or [-1, 1]) at the declared
    parameter values, for deciding a segment's sign."""
    values = {p.symbol: p.value for p in parameters}
    out = []
    for k in range(count):
        posture = {}
        for c in coordinates:
            lo, hi = map(float, c.sample or c.limits or (-1.0, 1.0))
            posture[c.symbol] = lo + (hi - lo) * (k + 0.5) / count
        out.append({**values, **posture})
    return out


def chain(system):
    """The chain of a leg (ankle, declared joints, trunk) or a biped (on from the trunk through its
    swing joints to the swing foot)."""
    geo = system.geometry
    first, *others = geo.limbs()
    points = first + [point for limb in others for point in limb[1:]]  # each further limb starts where one ended
    angles = [c.symbol for c in geo.coordinates if c.is_angle]
    return Chain(system.name, system.coordinates, angles, system.parameters, points, geo.bodies,
                 working_samples(geo.coordinates, geo.parameters), foot=points[-1] if others else None,
                 losses={key: getattr(geo, key) for key in JOINT_LOSSES})


def mjcf_functions(system):
    """(the chain's generated functions, its manifest description), or ((), {"error": why}) when
    this geometry has no MuJoCo chain (the export then says why)."""
    if not hasattr(system.geometry, "joints"):
        return (), {"error": f"{system.name} is not a chain of links"}
    try:
        c = chain(system)
        specs = c.functions(system.name, system.torques, getattr(system.geometry, "ankle_height", 0), system.g)
        return specs, c.description(len(system.geometry.joints) + 1)
    except DerivationError as exc:
        return (), {"error": str(exc)}
