"""The models in MuJoCo (issue 10): the MJCF export, and the compiled controller walking against real contact.

Needs the ``mujoco`` extra (``pip install 'zmpkit[mujoco]'``); the rest of the runtime never imports
it. Everything the export knows of a model comes from the manifest (its ``mjcf`` entry: the joint
chain derived from the declared skeleton, derive/chain.py) and the generated functions
``NAME_joint_map``, ``NAME_joint_jacobian``, ``NAME_joint_forces`` and ``NAME_mjcf_geometry``.

The MJCF model, planar in MuJoCo's x-z plane (zmpkit's y is MuJoCo's z):

- the ground is a plane; the stance foot is a box spanning the sole [heel, toe] from the ankle, its
  underside ``ankle_height`` below the ankle hinge, free to slide in x and z and to pitch (three
  planar joints ``foot_x``, ``foot_z``, ``foot_pitch``) so that MuJoCo measures whether it holds;
- two bodies per segment k of the chain, ``link{k}`` at its start and ``end{k}`` at its end: a hinge
  about y where a segment's relative angle varies, a slide along the link where its length does,
  each driven by a motor (``ctrl`` = the joint force), and, where the length is fixed, a capsule
  between them to see (it collides with nothing);
- each declared body with mass is merged into the inertia of the link that carries it; a body at a
  fixed share of a telescopic segment (the prismatic biped's mid-leg masses) rides a slide of its
  own, held at that share of the segment's slide by an equality constraint (``couplings``, derived);
- MuJoCo refuses a moving body without mass: a link carrying no declared mass gets ``link_mass`` at
  its joint (default 1 g for the massless legs, the issue's "1 g links"; ``FILLER_MASS`` 1e-6 kg for
  a biped, whose declared bodies carry its mass), and every inertia is at least ``INERTIA_FLOOR``;
- a massless leg's stance foot has ``foot_mass`` (1 g: its weight goes straight to the ground and is
  taken off the CoP; lighter, MuJoCo's contact softens, its regularisation growing with the inverse
  inertia), its centre of mass at the sole box's centre;
- a biped's swing foot is the stance foot's twin on a hinge (``swing_ankle``, MuJoCo's only joint,
  servoed level) at the end of its swing chain. Its mass is the declaration's: the body centred at
  the swing foot (the manifest's ``mjcf.foot``; ``m_foot`` = 3 g in both bipeds), so the
  controller's model holds it; the stance foot, its twin, has the same (their roles swap at each
  landing), both centred at the ankle as declared. (With 1 g feet MuJoCo's contact flickers at the
  sole's lightly loaded end and the foot, light against the ankle torque, flips: foot_lift.) At
  each landing the tree is rerooted at the landing foot (:func:`_reroot`), so the
  stance foot is always the body ``foot``.

Contact defaults (the issue's prototype figures, verified by the tests): ``solref`` (0.002, 1),
``solimp`` (0.99, 0.999, width 1e-6), ``noslip_iterations`` 10, friction 1, timestep 0.25 ms, Euler.
The impedance width is ours: the issue's prototype did not say it, and MuJoCo's default (1 mm, far
more than the micrometre penetrations here) leaves the articulated foot pitching 8e-4 rad and the
prismatic CoP 1 mm off; 1e-6 gives 7e-5 rad and 0.1 mm (see tests/test_mujoco.py).
"""
from __future__ import annotations

import contextlib
import math
import time

import numpy as np

from . import _models, load, options as checks
from .controller import Controller, trunk_regularity
from . import walk

LINK_MASS = 1e-3  # kg: a massless leg's link (the 1 g links; MuJoCo needs mass on every moving body)
FOOT_MASS = 1e-3  # kg: the stance foot (its weight is taken off the CoP; MuJoCo's contact softness grows as it lightens)
FILLER_MASS = 1e-6  # kg: a biped's body without declared mass: negligible against its legs
INERTIA_FLOOR = 1e-10  # kg m^2: the least rotational inertia of a moving body (MuJoCo's check)
SOLE_THICKNESS = 0.01  # m
SOLE_HALF_WIDTH = 0.02  # m, across the plane of motion
CONTACT = dict(solref=(0.002, 1.0), solimp=(0.99, 0.999, 1e-6), noslip_iterations=10, friction=1.0)
# MuJoCo's own limits (mjMINIMP, mjMAXIMP, mjMINMU in mjmodel.h; checked against the module by the
# tests): it clamps solimp's dmin, dmax and midpoint into [MIN_IMPEDANCE, MAX_IMPEDANCE] and raises a
# contact's friction to MIN_FRICTION, so a value outside would run as another, silently: refused
MIN_IMPEDANCE, MAX_IMPEDANCE, MIN_FRICTION = 1e-4, 0.9999, 1e-5
SOLIMP_TAIL = (0.5, 2.0)  # MuJoCo's midpoint and power where solimp gives three values
INT_MAX = 2 ** 31 - 1  # noslip_iterations is a C int in MuJoCo
TIMESTEP = 2.5e-4  # s: MuJoCo's step, and the controller's period
MARGIN = 1e-3  # m: the controller keeps delta this far inside the sole (at the edge the foot rocks)
CONTACT_SETTLE = 2e-3  # s: the CoP figures are also given without this long after a change of contact set
BASE = ("foot_x", "foot_z", "foot_pitch")
SWING_ANKLE = "swing_ankle"  # a biped's MuJoCo-only joint: the swing foot's hinge, servoed level
SWING_FOOT_OMEGA = 1000.0  # rad/s: the swing ankle's level-holding servo (critically damped)
SINK = 3e-5  # m: the swing path ends this far below the ground, so that the landing foot takes load
LANDING_PHASE = 0.9  # support is exchanged once the path is this far through the step ...
LANDING_LOAD = 0.01  # ... and the swing sole carries this share of the robot's weight
LANDING_SETTLE = 0.02  # s: the CoP's RMS and 99th percentile leave out this long after each landing
TIP_PITCH = 0.02  # rad: the stance foot pitching further has tipped (event tip)
SLIP = 1e-3  # m: the stance foot sliding further in one step has slipped (event slip)


def _mujoco():
    try:
        import mujoco
    except ImportError:
        raise ImportError("zmpkit's MuJoCo export needs the mujoco extra: pip install 'zmpkit[mujoco]'") from None
    return mujoco


def _entry(name):
    models = _models()  # read only: the cached manifest's models
    if name not in models:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(sorted(models))}")
    entry = models[name]
    if "error" in entry["mjcf"]:
        raise ValueError(f"model {name!r} has no MuJoCo export: {entry['mjcf']['error']}")
    return entry


def _sole(entry, heel, toe):
    gait = entry["gait"]
    heel = gait.get("heel") if heel is None else heel
    toe = gait.get("toe") if toe is None else toe
    for key, value in (("heel", heel), ("toe", toe)):
        if value is None:
            raise ValueError(f"{key!r}: the model declares no sole; give heel and toe")
        checks.number(key, value, -1.0, 1.0, False)
    if not heel < toe:
        raise ValueError(f"option 'heel' ({heel}) must be less than option 'toe' ({toe})")
    return float(heel), float(toe)


def _f(*values):
    return " ".join(repr(float(v)) for v in values)  # shortest text that reads back exactly


def _inertial(parts, extra_mass=None):
    """The <inertial> of point masses and rods [(m, x, z, I)] merged about their common centre, with
    ``extra_mass`` at the origin if they weigh nothing (a moving body must weigh something)."""
    parts = [p for p in parts if p[0] > 0] or [(extra_mass, 0.0, 0.0, 0.0)]
    mass = sum(p[0] for p in parts)
    cx = sum(p[0] * p[1] for p in parts) / mass
    cz = sum(p[0] * p[2] for p in parts) / mass
    inertia = sum(p[3] + p[0] * ((p[1] - cx) ** 2 + (p[2] - cz) ** 2) for p in parts)
    inertia = max(inertia, INERTIA_FLOOR)
    return f'<inertial pos="{_f(cx, 0, cz)}" mass="{_f(mass)}" diaginertia="{_f(inertia, inertia, inertia)}"/>'


def _biped(entry):
    return entry["rollout"] is not None and entry["rollout"]["kind"] == "biped"


def _foot(heel, toe, h, mass, at_ankle):
    """The lines of a foot body's inertia and sole box (the frame at the ankle, the sole h below it):
    its centre of mass at the box's centre, or ``at_ankle`` (a declared foot, a point at its ankle)."""
    centre = _f((heel + toe) / 2, 0, -h + SOLE_THICKNESS / 2)
    inertia = max(mass * ((toe - heel) ** 2 + SOLE_THICKNESS ** 2) / 12, INERTIA_FLOOR)
    com = _f(0, 0, 0) if at_ankle else centre
    return lambda geom: [f'<inertial pos="{com}" mass="{_f(mass)}" diaginertia="{_f(inertia, inertia, inertia)}"/>',
                         f'<geom name="{geom}" type="box" pos="{centre}" contype="2" conaffinity="1" '
                         f'size="{_f((toe - heel) / 2, SOLE_HALF_WIDTH, SOLE_THICKNESS / 2)}"/>']


def _contact(solref, solimp, noslip_iterations, friction):
    """The contact's options checked against MuJoCo's ranges (its XML reference, option and geom
    solref/solimp/friction, and the Computation chapter's solver parameters): ``solref``
    (timeconst, dampratio) both > 0, or the direct form (-stiffness, -damping) both < 0; ``solimp``
    (dmin, dmax, width[, midpoint, power]) with MIN_IMPEDANCE <= dmin <= dmax <= MAX_IMPEDANCE,
    width > 0, midpoint in [MIN_IMPEDANCE, MAX_IMPEDANCE], power >= 1; ``noslip_iterations`` a whole
    number >= 0; ``friction`` (sliding) >= MIN_FRICTION. Returns them as written to the MJCF."""
    solref = checks.vector("solref", solref, 2)
    if not (min(solref) > 0 or max(solref) < 0):  # mixed signs: a negative damping or stiffness
        raise ValueError(f"option 'solref' must be (timeconst, dampratio) both > 0 or (-stiffness, -damping) "
                         f"both < 0, got {tuple(solref)}")
    given = len(solimp) if isinstance(solimp, (list, tuple, np.ndarray)) else 0
    solimp = checks.vector("solimp", solimp, 5 if given == 5 else 3)  # MuJoCo's midpoint and power, or its defaults
    dmin, dmax, width, mid, power = (solimp + list(SOLIMP_TAIL))[:5]
    checks.number("solimp dmin", dmin, MIN_IMPEDANCE, MAX_IMPEDANCE)
    checks.number("solimp dmax", dmax, dmin, MAX_IMPEDANCE)  # the impedance grows with penetration
    checks.number("solimp width", width, 0.0, None, strict=True)
    checks.number("solimp midpoint", mid, MIN_IMPEDANCE, MAX_IMPEDANCE)
    checks.number("solimp power", power, 1.0)
    noslip_iterations = checks.whole("noslip_iterations", noslip_iterations, 0, INT_MAX)
    friction = checks.number("friction", friction, MIN_FRICTION)
    return solref, solimp, noslip_iterations, friction


def _per_joint(name, value, joints):
    """``value`` (MuJoCo's damping or frictionloss: None for none) as one number >= 0 for each
    derived joint (one number serves all)."""
    return None if value is None else checks.vector(name, value, len(joints), low=0.0)


def start_state(name, plant, opts):
    """The MuJoCo driver's initial (q, dq) of ``name`` (``plant``: the bound model) at the walk
    options ``opts`` (walk.walk_options): a leg's stance is :func:`zmpkit.runtime.walk.initial_state`'s,
    a biped's single support begins with the trunk at (x0, y0) moving at (vx0, vy0) and the swing foot
    at rest on the ground a step behind (:meth:`_Chains.support`). The start of both loops and the
    export's keyframe (:func:`model`); an unreachable start is a ValueError naming the options."""
    entry, table = walk._kind(name)
    if entry["rollout"]["kind"] == "leg":
        return walk.initial_state(plant, opts, table["constants"])
    found = _Chains(plant, table["constants"]).support([opts["x0"], opts["y0"]], [opts["vx0"], opts["vy0"]],
                                                       -opts["step_length"], opts["q_guess"])
    if found is None:
        raise ValueError(f"options 'x0', 'y0', 'q_guess': unreachable: no posture from q_guess {tuple(opts['q_guess'])} "
                         f"puts the trunk at ({opts['x0']}, {opts['y0']}) with the swing foot a step behind")
    return found


def _walks(entry):
    """The model has a MuJoCo closed loop (:func:`simulate`), hence a declared start."""
    return entry["rollout"] is not None and entry["rollout"]["kind"] in ("leg", "biped")


def _ranges(leg, joints, q):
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
    MuJoCo's ranges, :func:`_contact`): a value out of range is a ValueError naming it.

    A walking model's MJCF holds the keyframe ``stance``: ``stance`` = (q, dq) as MuJoCo's state
    (:func:`set_state`), by default the driver's start at the rollout's default options
    (:func:`start_state`); so MuJoCo's viewer (or mj_resetDataKeyframe) begins where the walk does, not
    straight up at qpos = 0. Joints get MuJoCo's limits (range, as stiff as the contact) from the
    declared coordinate limits (:func:`_ranges`)."""
    entry = _entry(name)
    heel, toe = _sole(entry, heel, toe)
    chain = entry["mjcf"]
    solref, solimp, noslip_iterations, friction = _contact(solref, solimp, noslip_iterations, friction)
    damping, frictionloss = (_per_joint(key, v, chain["joints"]) for key, v in
                             (("damping", damping), ("frictionloss", frictionloss)))
    declared = chain.get("foot")
    if declared is not None and foot_mass is not None:
        raise ValueError(f"option 'foot_mass': {name} declares its feet's mass, a parameter of the model: set that")
    if link_mass is None:
        link_mass = FILLER_MASS if _biped(entry) else LINK_MASS
    for key, value in (("link_mass", link_mass), ("foot_mass", FOOT_MASS if foot_mass is None else foot_mass),
                       ("timestep", timestep)):
        checks.number(key, value, 0.0, 1.0, True)
    leg = load(name, **params)
    if stance is None and _walks(entry):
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
    ranges = _ranges(leg, chain["joints"], np.zeros(len(entry["coordinates"])) if stance is None else stance[0])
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
            lines.append(f"{pad}  {_inertial(frames.get(frame, []), link_mass)}")
        elif any(p[0] > 0 for p in frames.get(frame, [])):  # welded to its parent: massless, it needs none
            lines.append(f"{pad}  {_inertial(frames[frame])}")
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
                          f"{pad}    {_inertial(frames[frame], link_mass)}", f"{pad}  </body>"]
        body(2 * k + 1, depth + 1, (0.0, 0.0, float(length[k])), 0.0, seg["slide"])
        closers += ["  " * depth + "</body>", "  " * (depth + 1) + "</body>"]
        depth += 2
    foot = _foot(heel, toe, h, foot_mass, declared is not None)
    actuated = list(chain["joints"])
    if _biped(entry):  # its swing foot: the stance foot's twin on a hinge at the end of the chain, level at q = 0
        pad = "  " * depth
        lines += [f'{pad}<body name="swing_foot" pos="0 0 0" euler="{_f(0, -sum(float(a) for a in angle), 0)}">',
                  f'{pad}  <joint name="{SWING_ANKLE}" type="hinge" axis="0 1 0"/>',
                  *(f"{pad}  {line}" for line in foot("swing_sole")), f"{pad}</body>"]
        actuated.append(SWING_ANKLE)
    lines += list(reversed(closers))
    head = f"""<mujoco model="{name}">
  <!-- DO NOT EDIT: written by zmpkit export-mjcf from the manifest's derived chain (runtime/mujoco.py) -->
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
    mujoco = _mujoco()
    mj = mujoco.MjModel.from_xml_string(text + "</mujoco>\n")
    data = mujoco.MjData(mj)
    set_state(mj, data, leg, q, dq)
    return (f'  <keyframe>\n    <key name="stance" qpos="{_f(*data.qpos)}" qvel="{_f(*data.qvel)}"/>\n'
            "  </keyframe>\n")


def compile_model(name, **options):
    """(mujoco.MjModel, mujoco.MjData, the bound zmpkit model) of :func:`model`'s MJCF."""
    mujoco = _mujoco()
    params = {k: v for k, v in options.items() if k in {p["name"] for p in _entry(name)["parameters"]}}
    mj = mujoco.MjModel.from_xml_string(model(name, **options))
    return mj, mujoco.MjData(mj), load(name, **params)


def joints(mj, name):
    """(qpos addresses, dof addresses) of the derived chain's joints of model ``name`` in ``mj``, in
    the manifest's order, and the couplings [(qpos, dof, followed chain index, ratio)] of its share
    slides."""
    chain = _entry(name)["mjcf"]
    ids = [mj.joint(j).id for j in chain["joints"]]
    shares = [(mj.jnt_qposadr[mj.joint(c["name"]).id], mj.jnt_dofadr[mj.joint(c["name"]).id],
               chain["joints"].index(c["joint"]), c["ratio"]) for c in chain["couplings"]]
    return np.array([mj.jnt_qposadr[i] for i in ids]), np.array([mj.jnt_dofadr[i] for i in ids]), shares


def _set_joints(mj, data, name, s, ds):
    """MuJoCo's joint values of the chain's ``s`` and rates ``ds``, the share slides at their ratio."""
    qpos, dofs, shares = joints(mj, name)
    data.qpos[qpos], data.qvel[dofs] = s, ds
    for adr, dof, follows, ratio in shares:
        data.qpos[adr], data.qvel[dof] = ratio * s[follows], ratio * ds[follows]


def set_state(mj, data, leg, q, dq):
    """MuJoCo's state for zmpkit's (q, dq), the stance foot flat at the origin: s = joint_map(q),
    ds = J dq."""
    mujoco = _mujoco()
    n = len(q)
    data.qpos[:] = 0
    data.qvel[:] = 0
    _set_joints(mj, data, leg.name, leg.joint_map(q), leg.joint_jacobian(q).reshape(n, n) @ np.asarray(dq, float))
    if _biped(_entry(leg.name)):  # its swing foot: level, at rest
        turn, rate = swing_foot_pitch(data, hinges(mj))
        ankle = mj.joint(SWING_ANKLE)
        data.qpos[ankle.qposadr[0]] -= turn
        data.qvel[ankle.dofadr[0]] -= rate
    mujoco.mj_forward(mj, data)


def hinges(mj):
    """(qpos addresses, dof addresses) of every hinge of the model."""
    mujoco = _mujoco()
    joints = [j for j in range(mj.njnt) if mj.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    return np.array([mj.jnt_qposadr[j] for j in joints]), np.array([mj.jnt_dofadr[j] for j in joints])


def swing_foot_pitch(data, hinge_addresses):
    """A biped's swing foot's (pitch, pitch rate) in the world: the sum of the turns of every hinge
    (:func:`hinges`) from the stance foot's on (the export makes it level with every joint at zero)."""
    return float(data.qpos[hinge_addresses[0]].sum()), float(data.qvel[hinge_addresses[1]].sum())


def _solve(A, b):
    """A^-1 b; a 2 x 2 by Cramer's rule (numpy's solve costs more than a MuJoCo step at this size)."""
    if A.shape != (2, 2):
        return np.linalg.solve(A, b)
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    if not (math.isfinite(det) and det != 0):
        raise np.linalg.LinAlgError("singular matrix")
    return np.array([A[1, 1] * b[0] - A[0, 1] * b[1], A[0, 0] * b[1] - A[1, 0] * b[0]]) / det


def pitch(data, body):
    """A body's turn about y in the world (zmpkit's angle sign: z turned towards +x)."""
    R = data.xmat[body].reshape(3, 3)
    return math.atan2(R[0, 2], R[0, 0])


def settle(mj, data, iterations=30):
    """Sink and pitch the stance foot into the ground until, under the forces in ``data.ctrl``, it
    does not accelerate (Newton's method on foot_z, foot_pitch): the walk then starts in contact
    equilibrium instead of dropping the robot onto an unloaded contact. Where the contact set
    changes on the way (delta at the sole's edge) Newton may not converge: the best point found is
    kept, and the start counts as a change of the contact set in the CoP figures. Returns the
    residual foot acceleration."""
    mujoco = _mujoco()
    dofs = [1, 2]

    def residual(x):
        data.qpos[dofs] = x
        mujoco.mj_forward(mj, data)
        return data.qacc[dofs].copy()

    x = data.qpos[dofs] + [-1e-4, 0.0]  # in contact: an unloaded contact has no stiffness to solve with
    r = residual(x)
    best = (np.abs(r).max(), x)
    for _ in range(iterations):
        if best[0] < 1e-9:
            break
        J = np.empty((2, 2))
        for j, eps in enumerate((1e-9, 1e-8)):
            probe = x.copy()
            probe[j] += eps
            J[:, j] = (residual(probe) - r) / eps
        try:
            step = np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            break
        x = x - step * min(1.0, 0.5 * abs(x[0]) / max(abs(step[0]), 1e-300))  # at most halfway out of the ground
        r = residual(x)
        best = min(best, (np.abs(r).max(), x), key=lambda b: b[0])
    residual(best[1])
    return best[0]


def read_state(data, leg, q_guess, addresses=None):
    """zmpkit's (q, dq) of MuJoCo's joint values, by Newton's method on the joint map from ``q_guess``
    (one step is exact for the linear maps of the paper's models), stopped at a residual under 1e-13.
    No state (q and dq all NaN, which the loops end as not_finite) when 20 residuals are not enough,
    the joint values are not finite or the Jacobian is singular. ``addresses``: :func:`joints`' of
    the model, if known."""
    n = len(q_guess)
    qpos, dofs, _ = joints(data.model, leg.name) if addresses is None else addresses
    s, ds = data.qpos[qpos], data.qvel[dofs]
    q = np.array(q_guess, float)
    try:
        for _ in range(20):
            err = leg.joint_map(q) - s
            if np.abs(err).max() < 1e-13:
                return q, np.linalg.solve(leg.joint_jacobian(q).reshape(n, n), ds)
            q = q - np.linalg.solve(leg.joint_jacobian(q).reshape(n, n), err)
    except np.linalg.LinAlgError:
        pass
    return np.full(n, np.nan), np.full(n, np.nan)


def contact_pressure(mj, data, geom, body=None):
    """(centre of pressure x in the world, vertical force, contact set, horizontal force) of the contacts of ``geom``
    with the ground: the point on the ground about which the contact forces have no moment. With
    ``body`` (the stance foot, at rest on the ground) its own weight is taken off: what is left is
    the pressure of the robot the controller knows, which stands on the foot."""
    mujoco = _mujoco()
    force = np.zeros(6)
    fz = fx = moment = 0.0
    points = []
    for i in range(data.ncon):
        c = data.contact[i]
        if geom not in (c.geom1, c.geom2):
            continue
        mujoco.mj_contactForce(mj, data, i, force)
        f = c.frame.reshape(3, 3).T @ force[:3]
        if c.geom1 == geom:  # the force on geom2: the foot must receive it
            f = -f
        fz += f[2]
        fx += f[0]
        moment += c.pos[0] * f[2] - c.pos[2] * f[0]
        points.append(round(float(c.pos[0]) * 1e4))
    if body is not None:
        weight = mj.body_mass[body] * -mj.opt.gravity[2]
        fz -= weight
        moment -= weight * data.xipos[body][0]
    return (moment / fz if fz > 0 else math.nan), fz, tuple(sorted(points)), fx


@contextlib.contextmanager
def _warnings_kept(kept):
    """MuJoCo's warnings (an unstable simulation, which it resets) appended to ``kept`` instead of
    printed and logged to MUJOCO_LOG.TXT in the working directory; the previous handler restored."""
    mujoco = _mujoco()
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(kept.append)
    try:
        yield kept
    finally:
        mujoco.set_mju_user_warning(previous)


def _unstable(warned):
    """MuJoCo said the simulation went unstable (and reset it): the run is over (event not_finite)."""
    return any("unstable" in w.lower() or "nan" in w.lower() for w in warned)


def simulate(name="articulated", **options):
    """The compiled controller walking ``name`` in MuJoCo, the kind of loop decided by the manifest's
    rollout kind: a massless leg (kind ``leg``) one single-support phase (:func:`single_support`), a
    biped (kind ``biped``) its steps with landings and support exchange (:func:`walk_biped`).

    Options: those of :func:`zmpkit.runtime.simulate` for the model (checked the same way; ``dt`` is
    MuJoCo's timestep and the control period, default 0.25 ms; ``margin`` default 1 mm) and the
    MJCF's settings (:func:`model`). Returns a :class:`zmpkit.runtime.walk.Rollout` with the columns
    of runtime.simulate plus ``cop`` (the centre of pressure from the ankle), ``foot_pitch``,
    ``foot_slip`` and ``contacts`` (the number of contact points); the summary adds the CoP error
    figures (:func:`cop_summary`)."""
    entry = _entry(name)
    kind = entry["rollout"]["kind"] if entry["rollout"] else None
    loops = {"leg": single_support, "biped": walk_biped}
    if kind not in loops:
        raise ValueError(f"model {name!r}: the MuJoCo closed loop runs the walking models' controllers; "
                         f"{name} has none compiled")
    with _warnings_kept([]) as warned:
        result = loops[kind](name, entry, warned, **options)
    return result


def _horizon(table, opts, substeps=1):
    """The rows of a MuJoCo walk: the compiled rollout's (walk.horizon: the same walks refused in
    the same line, at the manifest's max_samples); with ``substeps``, MuJoCo's steps, dt / substeps
    apart, are held to the same cap and dt / substeps to dt's range."""
    rows = walk.horizon(table, opts)
    if substeps > 1:
        dt = next(o for o in table["options"] if o["name"] == "dt")
        step = checks.number("dt / substeps", opts["dt"] / substeps, dt["low"], dt["high"], dt["strict"])
        try:
            walk.horizon(table, {**opts, "dt": step})
        except ValueError as error:
            raise ValueError(f"options 'dt', 'substeps': MuJoCo's steps: {error}") from None
    return rows


def _export_options(options):
    keys = ("link_mass", "foot_mass", "solref", "solimp", "noslip_iterations", "friction")
    return {k: options.pop(k) for k in keys if k in options}


def single_support(name, entry, warned, controller="massless", **options):
    """A massless leg's controller ``NAME_control`` (eqs 29-30) in MuJoCo, one single support phase
    (until the trunk is ``step_trigger`` past the ankle: the leg has no swing leg to land). Each MuJoCo
    step reads (q, dq) from the joints, calls the controller, applies the mapped joint forces
    J^-T tau and steps. ``margin`` (not a leg rollout option) narrows the controller's sole."""
    if controller != "massless":
        raise ValueError(f"option 'controller' must be 'massless' for {name} (its only law), got {controller!r}")
    steps = options.pop("steps", 1)
    walk.walk_options(name, steps=steps)  # the runtime's check of its type and range first
    if steps != 1:
        raise ValueError(f"option 'steps' = {steps}: in MuJoCo the massless leg {name} walks one single-support "
                         "phase (it has no swing leg to land on); give steps=1")
    export = _export_options(options)
    margin = checks.number("margin", options.pop("margin", MARGIN), 0.0, 0.1, False)
    options.setdefault("dt", TIMESTEP)
    opts = walk.walk_options(name, steps=1, **options)
    table = walk._kind(name)[1]
    rows = _horizon(table, opts)  # before anything is built: a walk too long is refused at once
    mujoco = _mujoco()
    heel, toe = opts["heel"] + margin, opts["toe"] - margin
    if not heel < toe:
        raise ValueError(f"option 'margin' ({margin}) leaves no sole between heel and toe")
    leg = load(name, **opts["params"])
    q, dq = start_state(name, leg, opts)
    mj = mujoco.MjModel.from_xml_string(model(name, heel=opts["heel"], toe=opts["toe"], timestep=opts["dt"],
                                              stance=(q, dq), **export, **opts["params"]))
    data = mujoco.MjData(mj)
    set_state(mj, data, leg, q, dq)
    n = len(q)
    printed = opts["law"] == "printed"
    gains = [(-1 if printed else 1) * opts["k_px"], opts["k_vx"], opts["k_py"], opts["k_vy"]]
    sole = [heel, toe]
    x_ref0 = float(leg.trunk(q)[0])
    tau, _, _ = leg.control(q, dq, [x_ref0, 0.0 if printed else opts["v_ref"], opts["y_ref"]], gains, sole)
    data.ctrl[:] = leg.joint_forces(q, tau)
    settle(mj, data)
    sole_geom = mj.geom("sole").id
    trunk_site = mj.site("trunk").id
    foot_body = mj.body("foot").id
    cols = {k: np.zeros(rows) for k in ("t", "x", "y", "vx", "vy", "foot", "delta", "u", "cop", "foot_pitch",
                                        "foot_slip", "contacts")}
    cols.update(delta_saturated=np.zeros(rows, bool), stepped=np.zeros(rows, bool),
                tau=np.zeros((rows, n)), q=np.zeros((rows, n)), dq=np.zeros((rows, n)))
    event = "timeout"
    start = time.perf_counter()
    k = kept = 0
    for k in range(rows):
        t = k * opts["dt"]
        q, dq = read_state(data, leg, q)
        ref = [x_ref0 + opts["v_ref"] * t, 0.0 if printed else opts["v_ref"], opts["y_ref"]]
        try:
            tau, delta, u = leg.control(q, dq, ref, gains, sole)
        except ValueError:  # the law undefined at this state (an output not finite): the C's not_finite
            event = "not_finite"
            break
        data.ctrl[:] = leg.joint_forces(q, tau)
        cop, fz, contact_set, _ = contact_pressure(mj, data, sole_geom, foot_body)
        ankle = data.xpos[foot_body]
        trunk = data.site_xpos[trunk_site]
        vel = leg.trunk_jacobian(q).reshape(2, n) @ dq
        for key, value in (("t", t), ("x", trunk[0]), ("y", trunk[2] - ankle[2]), ("vx", vel[0]), ("vy", vel[1]),
                           ("foot", ankle[0]), ("delta", delta), ("u", u), ("cop", cop - ankle[0]),
                           ("foot_pitch", data.qpos[2]), ("foot_slip", data.qpos[0]),
                           ("contacts", len(contact_set))):
            cols[key][k] = value
        cols["delta_saturated"][k] = delta <= heel or delta >= toe
        cols["tau"][k], cols["q"][k], cols["dq"][k] = tau, q, dq
        kept = k + 1  # the samples recorded (a run that ends before recording sample k keeps k)
        if _unstable(warned) or not (np.all(np.isfinite(q)) and np.all(np.isfinite(tau))):
            event = "not_finite"
            break
        if u >= 0:
            event = "foot_lift"
            break
        if cols["y"][k] < opts["y_min"]:
            event = "fell"
            break
        if trunk[0] - ankle[0] >= opts["step_trigger"] and vel[0] > 0:
            event = "none"
            break
        mujoco.mj_step(mj, data)
    wall = time.perf_counter() - start
    cols = {key: value[:kept] for key, value in cols.items()}
    result = walk.Rollout(name, cols, None if event == "none" else (event, k * opts["dt"]),
                          {**opts, "margin": margin, "controller": controller, "engine": "mujoco",
                           "single_support": True})  # walk.outcome: one phase asked, no landing
    result.summary = {**walk.summarize_walk(result, wall), **cop_summary(result)}
    return result


def _newton(f, jac, q, cols, target, constants):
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
            q[cols] -= _solve(jac(q)[:, cols], err)
        except np.linalg.LinAlgError:
            return None
    return None


class _Chains:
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
        return _newton(self.model.trunk, lambda x: pad(self.model.trunk_jacobian(x)), q, self.stance, target,
                       self.constants)

    def place_foot(self, q, target):
        return _newton(self.model.swing_foot, self.foot_jacobian, q, self.swing, target, self.constants)

    def swing_rates(self, q, stance_rates, foot_rates):
        """The swing coordinates' rates (or accelerations) that give the swing foot ``foot_rates``
        given the stance's: J_swing r = foot_rates - J_stance stance_rates."""
        J = self.foot_jacobian(q)
        return _solve(J[:, self.swing], foot_rates - J[:, self.stance] @ stance_rates)

    def support(self, trunk, trunk_v, rear, q_guess):
        """Single support begins: the trunk at ``trunk`` moving at ``trunk_v``, the swing foot at rest
        on the ground at x = ``rear``; (q, dq) or None if out of reach."""
        q = self.place_trunk(q_guess, trunk)
        q = None if q is None else self.place_foot(q, [rear, 0.0])
        if q is None:
            return None
        dq = np.zeros(self.n)
        dq[self.stance] = _solve(self.model.trunk_jacobian(q).reshape(2, self.k), np.asarray(trunk_v, float))
        dq[self.swing] = self.swing_rates(q, dq[self.stance], np.zeros(2))
        return q, dq


def _reroot(mj, data, chains, q_guess, addresses=None):
    """Support exchange: the same robot, in the same configuration and motion, with MuJoCo's tree
    rooted at the other foot (the export's tree always hangs from the stance foot): the new stance
    foot takes the swing foot's pose, the coordinates are solved for the trunk and the old stance foot
    (now the swing foot) in its frame, the swing ankle keeps that foot's pitch, and the velocities
    give every body origin and both feet the velocity they had. Returns (q, dq), or None if out of reach."""
    mujoco = _mujoco()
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
    _set_joints(mj, data, chains.model.name, chains.model.joint_map(q), np.zeros(n))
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


def walk_biped(name, entry, warned, **options):
    """A biped walking its steps in MuJoCo under the compiled controller of its rollout
    (``controller`` mass_aware or massless: NAME_controller_step, the C rollout's own, through
    :class:`zmpkit.runtime.controller.Controller`). Each MuJoCo step reads (q, dq)
    in the stance foot's frame from the joints, calls the controller, applies the mapped joint forces
    J^-T tau (and a level-holding servo on the swing ankle, a joint of MuJoCo's only) and steps. The
    swing path ends ``sink`` (default SINK) below the ground; support is exchanged at touchdown: once
    the swing foot carries load (LANDING_LOAD of the robot's weight) with the path past LANDING_PHASE.
    The plant's parameters are ``params``, the controller's ``controller_params`` on top; ``mu`` is
    the contact's friction; ``viscous`` and ``coulomb`` friction act in MuJoCo's joints (damping,
    frictionloss), joint k for coordinate k. ``friction``, the MJCF's (:func:`model`), is the
    contact's if given: the plant's ground then differs from the controller's ``mu``, recorded in
    the options as used. ``dt`` is the control period, ``substeps`` MuJoCo steps in each (default
    1: dt = TIMESTEP); the run's rows are the compiled rollout's (:func:`_horizon`). Events: the
    runtime's, measured in MuJoCo: tip (the stance foot pitches past TIP_PITCH), slip (it slides
    SLIP in a step), foot_lift (its sole carries nothing), scuff (the swing sole touches the ground
    with its path above ground_tolerance), fell, out_of_range, unreachable, singular (as the C rollout: the swing chain's Jacobian singular in the
    controller, or the trunk chain's regularity below singular_min), not_finite, timeout."""
    export = _export_options(options)
    options.setdefault("sink", SINK)
    substeps = checks.whole("substeps", options.pop("substeps", 1), 1, 100)
    options.setdefault("dt", TIMESTEP * substeps)
    options.setdefault("margin", MARGIN)
    opts = walk.walk_options(name, **options)
    table = walk._kind(name)[1]
    rows = _horizon(table, opts, substeps)  # before anything is built: a walk too long is refused at once
    constants = table["constants"]
    mujoco = _mujoco()
    n = len(entry["coordinates"])
    friction = export.pop("friction", opts["mu"])  # the ground's: the controller's mu unless given
    plant = load(name, **opts["params"])
    controller = Controller(name, **opts)
    chains = _Chains(plant, constants)
    q, dq = start_state(name, plant, opts)
    mj = mujoco.MjModel.from_xml_string(model(
        name, heel=opts["heel"], toe=opts["toe"], timestep=opts["dt"] / substeps, friction=friction, damping=opts["viscous"],
        frictionloss=opts["coulomb"], stance=(q, dq), **export, **opts["params"]))
    data = mujoco.MjData(mj)
    set_state(mj, data, plant, q, dq)
    first = controller(q, dq, 0.0)  # the torques MuJoCo settles under; the walk's first sample begins afresh
    if first[0] is not None:
        raise ValueError(f"options 'x0', 'y0', 'q_guess': the controller cannot begin at the start ({first[0]})")
    controller.begin(0.0, -opts["step_length"], opts["x0"])
    data.ctrl[:n] = plant.joint_forces(q, first[1])
    settle(mj, data)
    ids = {key: mj.geom(key).id for key in ("sole", "swing_sole")}
    stance_foot, swing_foot, trunk_site = mj.body("foot").id, mj.body("swing_foot").id, mj.site("trunk").id
    weight = float(mj.body_subtreemass[stance_foot] * -mj.opt.gravity[2])
    ipos = mj.body_ipos[swing_foot]
    servo_inertia = mj.body_inertia[swing_foot][1] + mj.body_mass[swing_foot] * (ipos[0] ** 2 + ipos[2] ** 2)
    hinge_addresses, addresses = hinges(mj), joints(mj, name)
    low, high = opts["heel"] + opts["margin"], opts["toe"] - opts["margin"]
    limits = np.array(list(plant.limits.values()))
    names = ["t", "x", "y", "vx", "vy", "foot", "delta", "zmp", "f_x", "f_y", "phase", "swing_x", "swing_y",
             "cop", "foot_pitch", "foot_slip", "contacts"]
    cols = {key: np.zeros(rows) for key in names}
    cols.update(delta_saturated=np.zeros(rows, bool), stepped=np.zeros(rows, bool), landing=np.zeros(rows, bool),
                tau=np.zeros((rows, n)), q=np.zeros((rows, n)), dq=np.zeros((rows, n)))
    event, steps, stepped, landing, k, kept = "timeout", 0, False, True, 0, 0
    planted = data.qpos[0]
    begun = time.perf_counter()
    for k in range(rows):
        t = k * opts["dt"]
        q, dq = read_state(data, plant, q, addresses)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
            event = "not_finite"
            break
        failed, tau, delta, sigma, foot_ref = controller(q, dq, t)
        if failed:  # unreachable, singular (the swing chain's Jacobian) or not_finite, as in the C rollout
            event = failed
            break
        data.ctrl[:n] = plant.joint_forces(q, tau)
        foot_x, foot_pitch = data.qpos[0], data.qpos[2]
        for sub in range(substeps):  # the control held over the sample; the swing ankle's servo at every step
            turn, rate = swing_foot_pitch(data, hinge_addresses)
            data.ctrl[n] = -servo_inertia * (SWING_FOOT_OMEGA ** 2 * turn + 2 * SWING_FOOT_OMEGA * rate)
            mujoco.mj_step(mj, data)  # the first: its contact forces and positions are those of this sample
            if sub == 0:
                cop, fz, contact_set, fx = contact_pressure(mj, data, ids["sole"], stance_foot)
                _, swing_load, _, _ = contact_pressure(mj, data, ids["swing_sole"])
                ankle, trunk = data.xpos[stance_foot].copy(), data.site_xpos[trunk_site].copy()
                swing = data.xpos[swing_foot].copy()
        vel = chains.trunk(q, dq)[1]
        row = dict(t=t, x=trunk[0], y=trunk[2] - ankle[2], vx=vel[0], vy=vel[1], foot=ankle[0], delta=delta,
                   zmp=cop - ankle[0], f_x=fx, f_y=fz, phase=sigma, swing_x=swing[0], swing_y=swing[2] - ankle[2],
                   cop=cop - ankle[0], foot_pitch=foot_pitch, foot_slip=foot_x - planted,
                   contacts=len(contact_set), delta_saturated=delta <= low or delta >= high, stepped=stepped,
                   landing=landing, tau=tau, q=q, dq=dq)
        for key, value in row.items():
            cols[key][k] = value
        kept = k + 1  # the samples recorded (a run that ends before recording sample k keeps k)
        stepped = landing = False
        if _unstable(warned) or not all(np.all(np.isfinite(v)) for v in (tau, delta, data.qpos, data.qvel)):
            event = "not_finite"
            break
        if fz <= 0:
            event = "foot_lift"
            break
        if abs(row["foot_pitch"]) > TIP_PITCH:
            event = "tip"
            break
        if abs(row["foot_slip"]) > SLIP:
            event = "slip"
            break
        if trunk_regularity(plant, q) < opts["singular_min"]:
            event = "singular"
            break
        if np.any(q < limits[:, 0]) or np.any(q > limits[:, 1]):
            event = "out_of_range"
            break
        if row["y"] < opts["y_min"]:
            event = "fell"
            break
        if swing_load > 0 and foot_ref[1] > constants["ground_tolerance"]:
            event = "scuff"
            break
        if steps >= opts["steps"]:
            event = "none"
            break
        if sigma >= LANDING_PHASE and swing_load >= LANDING_LOAD * weight:  # touchdown: the legs swap roles
            landed = _reroot(mj, data, chains, opts["q_guess"], addresses)
            if landed is None:
                event = "unreachable"
                break
            q = landed[0]
            planted = data.qpos[0]
            controller.begin(foot=data.qpos[0], rear=chains.model.swing_foot(q)[0],
                             x_start=chains.trunk(q, landed[1])[0][0])
            steps += 1
            stepped = landing = True
    wall = time.perf_counter() - begun
    order = [key for key in walk.record_names(name) if key in cols] + sorted(set(cols) - set(walk.record_names(name)))
    cols = {key: cols[key][:kept] for key in order}  # the runtime's record columns first, in its order
    result = walk.Rollout(name, cols, None if event == "none" else (event, k * opts["dt"]),
                          {**opts, "substeps": substeps, "friction": friction, "engine": "mujoco"})
    # the runtime's figures over the samples with a centre of pressure (none once the foot carries nothing)
    result.summary = {**walk.SUMMARIES["biped"](result.finite_part(), wall), **cop_summary(result)}
    return result


def after_changes(t, changed, window):
    """Samples within ``window`` s after a sample where ``changed`` is True (the first sample counts)."""
    near = np.zeros(len(t), bool)
    for t0 in t[np.flatnonzero(changed)]:
        near |= (t >= t0) & (t <= t0 + window + 1e-12)
    return near


def cop_errors(r, exclude=None):
    """|cop - delta| [m] of a MuJoCo run, without the samples ``exclude`` marks."""
    err = np.abs(r.cop - r.delta)
    return err if exclude is None else err[~exclude]


def contact_changes(r):
    changed = np.ones(len(r.t), bool)
    changed[1:] = r.contacts[1:] != r.contacts[:-1]
    return changed


def saturation_changes(r):
    changed = np.ones(len(r.t), bool)
    changed[1:] = r.delta_saturated[1:] != r.delta_saturated[:-1]
    return changed


def cop_summary(r):
    """max, RMS and 99th percentile of |cop - delta|: over the samples outside the LANDING_SETTLE s
    after each landing (a biped's start, double support, counts as one; a leg has none), and
    ``_settled`` also without the CONTACT_SETTLE s after each change of the set of contact points
    (the start included); ``cop_error_max_all`` over every sample. The stance foot's largest pitch
    and slip."""
    landed = r.columns.get("landing")
    landing = np.zeros(len(r.t), bool) if landed is None else after_changes(r.t, landed, LANDING_SETTLE)
    settling = landing | after_changes(r.t, contact_changes(r), CONTACT_SETTLE)
    out = {"cop_error_max_all": _figures(cop_errors(r))[0]}
    for label, exclude in (("", landing), ("_settled", settling)):
        for key, value in zip(("max", "rms", "p99"), _figures(cop_errors(r, exclude))):
            out[f"cop_error_{key}{label}"] = value
    out["foot_pitch_max"] = float(np.abs(r.foot_pitch).max())
    out["foot_slip_max"] = float(np.abs(r.foot_slip).max())
    return out


def _figures(err):
    """(max, RMS, 99th percentile) of the finite errors, NaN if none."""
    err = err[np.isfinite(err)]
    if not err.size:
        return math.nan, math.nan, math.nan
    return float(err.max()), float(np.sqrt(np.mean(err ** 2))), float(np.percentile(err, 99))


__all__ = ["model", "compile_model", "simulate", "set_state", "read_state", "contact_pressure", "cop_summary",
           "CONTACT", "TIMESTEP", "MARGIN", "LINK_MASS", "FOOT_MASS", "INERTIA_FLOOR"]


def summary_rows(r):
    """The CoP rows `zmpkit simulate --engine mujoco` adds to the table."""
    s = r.summary
    landings = f" (without {LANDING_SETTLE * 1e3:g} ms after each landing)" if "landing" in r.columns else ""
    return {
        "CoP - delta max, every sample [mm]": f"{s['cop_error_max_all'] * 1e3:.4f}",
        f"CoP - delta max / RMS / p99{landings} [mm]": f"{s['cop_error_max'] * 1e3:.4f} / "
                                                     f"{s['cop_error_rms'] * 1e3:.4f} / {s['cop_error_p99'] * 1e3:.4f}",
        f"  without {CONTACT_SETTLE * 1e3:g} ms after contact changes [mm]":
            f"{s['cop_error_max_settled'] * 1e3:.4f} / {s['cop_error_rms_settled'] * 1e3:.4f} / "
            f"{s['cop_error_p99_settled'] * 1e3:.4f}",
        "foot pitch max [rad]": f"{s['foot_pitch_max']:.2e}",
        "foot slip max [mm]": f"{s['foot_slip_max'] * 1e3:.2e}",
    }


def plot_cop(r, path=None):
    """The MuJoCo run ``r`` in the compiled engine's figure (:func:`zmpkit.runtime.plots.figure`,
    its title naming MuJoCo), plus the centre of pressure MuJoCo's contact forces measure on the ZMP
    panel; written to ``path`` if given."""
    from . import plots
    fig = plots.figure(r)
    zmp = fig.axes[2]
    zmp.plot(r.t, r.cop * 1e3, "--", lw=0.8, color="C3", label="CoP measured (MuJoCo contact forces)")
    plots.legend(zmp)
    return plots.written(fig, path)
