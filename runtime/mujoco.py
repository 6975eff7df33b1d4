"""The models in MuJoCo (issue 10): the MJCF export, and the compiled controller walking against real contact.

Needs the ``mujoco`` extra (``pip install 'zmpkit[mujoco]'``); the rest of the runtime never imports
it. Everything the export knows of a model comes from the manifest (its ``mjcf`` entry: the joint
chain derived from the declared skeleton, derive/chain.py) and the generated functions
``NAME_joint_map``, ``NAME_joint_jacobian``, ``NAME_joint_forces`` and ``NAME_mjcf_geometry``.

The MJCF model, planar in MuJoCo's x-z plane (zmpkit's y is MuJoCo's z):

- the ground is a plane; the stance foot is a box spanning the sole [heel, toe] from the ankle, its
  underside ``ankle_height`` below the ankle hinge, free to slide in x and z and to pitch (three
  planar joints ``foot_x``, ``foot_z``, ``foot_pitch``) so that MuJoCo measures whether it holds;
- one body per link of the chain: a hinge about y where a segment's relative angle varies, a slide
  along the link where its length does, each driven by a motor (``ctrl`` = the joint force);
- each declared body with mass is merged into the inertia of the link that carries it. MuJoCo
  refuses a moving body without mass: a link carrying no declared mass (the paper's massless
  legs) gets ``link_mass`` (default 1 g) at its joint, and every inertia is at least
  ``INERTIA_FLOOR``; the stance foot has ``foot_mass`` (default 1 g). A biped's swing foot is a
  massless box welded to the end of its swing chain, level when that link points straight down.

Contact defaults (the issue's prototype figures, verified by the tests): ``solref`` (0.002, 1),
``solimp`` (0.99, 0.999, width 1e-6), ``noslip_iterations`` 10, friction 1, timestep 0.25 ms, Euler.
The impedance width is ours: the issue's prototype did not say it, and MuJoCo's default (1 mm, far
more than the micrometre penetrations here) leaves the articulated foot pitching 8e-4 rad and the
prismatic CoP 1 mm off; 1e-6 gives 7e-5 rad and 0.1 mm (see tests/test_mujoco.py).
"""
from __future__ import annotations

import math
import time

import numpy as np

from . import load, manifest
from . import walk

LINK_MASS = 1e-3  # kg: a link without declared mass (MuJoCo needs mass on every moving body)
FOOT_MASS = 1e-3  # kg: the stance foot
INERTIA_FLOOR = 1e-10  # kg m^2: the least rotational inertia of a moving body (MuJoCo's check)
SOLE_THICKNESS = 0.01  # m
SOLE_HALF_WIDTH = 0.02  # m, across the plane of motion
CONTACT = dict(solref=(0.002, 1.0), solimp=(0.99, 0.999, 1e-6), noslip_iterations=10, friction=1.0)
TIMESTEP = 2.5e-4  # s: MuJoCo's step, and the controller's period
MARGIN = 1e-3  # m: the controller keeps delta this far inside the sole (at the edge the foot rocks)
CONTACT_SETTLE = 2e-3  # s: the CoP figures are also given without this long after a change of contact set
BASE = ("foot_x", "foot_z", "foot_pitch")


def _mujoco():
    try:
        import mujoco
    except ImportError:
        raise ImportError("zmpkit's MuJoCo export needs the mujoco extra: pip install 'zmpkit[mujoco]'") from None
    return mujoco


def _entry(name):
    models = manifest()["models"]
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
        walk._check_number(key, value, -1.0, 1.0, False)
    if not heel < toe:
        raise ValueError(f"option 'heel' ({heel}) must be less than option 'toe' ({toe})")
    return float(heel), float(toe)


def _f(*values):
    return " ".join(repr(float(v)) for v in values)  # shortest text that reads back exactly


def _inertial(parts, extra_mass):
    """The <inertial> of point masses and rods [(m, x, z, I)] merged about their common centre, with
    ``extra_mass`` at the origin if they weigh nothing."""
    parts = [p for p in parts if p[0] > 0] or [(extra_mass, 0.0, 0.0, 0.0)]
    mass = sum(p[0] for p in parts)
    cx = sum(p[0] * p[1] for p in parts) / mass
    cz = sum(p[0] * p[2] for p in parts) / mass
    inertia = sum(p[3] + p[0] * ((p[1] - cx) ** 2 + (p[2] - cz) ** 2) for p in parts)
    inertia = max(inertia, INERTIA_FLOOR)
    return f'<inertial pos="{_f(cx, 0, cz)}" mass="{_f(mass)}" diaginertia="{_f(inertia, inertia, inertia)}"/>'


def model(name, *, heel=None, toe=None, link_mass=LINK_MASS, foot_mass=FOOT_MASS, timestep=TIMESTEP,
          solref=CONTACT["solref"], solimp=CONTACT["solimp"], noslip_iterations=CONTACT["noslip_iterations"],
          friction=CONTACT["friction"], **params):
    """The MJCF text of model ``name`` with its parameters (any overridden by name, as
    :func:`zmpkit.runtime.load`), deterministic. See the module's docstring for what it holds."""
    entry = _entry(name)
    heel, toe = _sole(entry, heel, toe)
    for key, value in (("link_mass", link_mass), ("foot_mass", foot_mass), ("timestep", timestep)):
        walk._check_number(key, value, 0.0, 1.0, True)
    leg = load(name, **params)
    chain = entry["mjcf"]
    angle, length, mass, inertia, offset, tilt, ankle_height, gravity = (
        np.atleast_1d(v) for v in leg.mjcf_geometry())
    h = float(ankle_height[0])
    frames = {}
    for k, body in enumerate(chain["bodies"]):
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
            lines.append(f'{pad}  <joint name="{jname}" type="{kind}" axis="{axis}"/>')
            lines.append(f"{pad}  {_inertial(frames.get(frame, []), link_mass)}")
        elif frame in frames:
            lines.append(f"{pad}  {_inertial(frames[frame], 0.0)}")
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
        body(2 * k + 1, depth + 1, (0.0, 0.0, float(length[k])), 0.0, seg["slide"])
        closers += ["  " * depth + "</body>", "  " * (depth + 1) + "</body>"]
        depth += 2
    if "swing_foot" in [f["name"] for f in entry["functions"]]:  # a biped: its swing foot, welded to the last link
        lines.append("  " * depth + f'<geom name="swing_sole" type="box" pos="{_f(-(heel + toe) / 2, 0, h - SOLE_THICKNESS / 2)}" '
                     f'size="{_f((toe - heel) / 2, SOLE_HALF_WIDTH, SOLE_THICKNESS / 2)}"/>')
    lines += list(reversed(closers))
    foot_inertia = foot_mass * ((toe - heel) ** 2 + SOLE_THICKNESS ** 2) / 12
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
      <inertial pos="{_f((heel + toe) / 2, 0, -h + SOLE_THICKNESS / 2)}" mass="{_f(foot_mass)}" diaginertia="{_f(foot_inertia, foot_inertia, foot_inertia)}"/>
      <geom name="sole" type="box" pos="{_f((heel + toe) / 2, 0, -h + SOLE_THICKNESS / 2)}" size="{_f((toe - heel) / 2, SOLE_HALF_WIDTH, SOLE_THICKNESS / 2)}"/>
"""
    tail = "    </body>\n  </worldbody>\n  <actuator>\n" + "".join(
        f'    <motor name="{j}" joint="{j}"/>\n' for j in chain["joints"]) + "  </actuator>\n</mujoco>\n"
    return head + "\n".join(lines) + "\n" + tail


def compile_model(name, **options):
    """(mujoco.MjModel, mujoco.MjData, the bound zmpkit model) of :func:`model`'s MJCF."""
    mujoco = _mujoco()
    params = {k: v for k, v in options.items() if k in {p["name"] for p in _entry(name)["parameters"]}}
    mj = mujoco.MjModel.from_xml_string(model(name, **options))
    return mj, mujoco.MjData(mj), load(name, **params)


def set_state(mj, data, leg, q, dq):
    """MuJoCo's state for zmpkit's (q, dq), the stance foot flat at the origin: s = joint_map(q),
    ds = J dq."""
    mujoco = _mujoco()
    data.qpos[:] = 0
    data.qvel[:] = 0
    data.qpos[len(BASE):] = leg.joint_map(q)
    data.qvel[len(BASE):] = leg.joint_jacobian(q).reshape(len(q), len(q)) @ np.asarray(dq, float)
    mujoco.mj_forward(mj, data)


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


def read_state(data, leg, q_guess):
    """zmpkit's (q, dq) of MuJoCo's joint values, by Newton's method on the joint map from ``q_guess``
    (one iteration is exact for the linear maps of the paper's models)."""
    n = len(q_guess)
    s, ds = data.qpos[len(BASE):], data.qvel[len(BASE):]
    q = np.array(q_guess, float)
    for _ in range(20):
        J = leg.joint_jacobian(q).reshape(n, n)
        err = leg.joint_map(q) - s
        q = q - np.linalg.solve(J, err)
        if np.abs(err).max() < 1e-13:
            break
    return q, np.linalg.solve(leg.joint_jacobian(q).reshape(n, n), ds)


def contact_pressure(mj, data, geom, body=None):
    """(centre of pressure x in the world, vertical force, contact set) of the contacts of ``geom``
    with the ground: the point on the ground about which the contact forces have no moment. With
    ``body`` (the stance foot, at rest on the ground) its own weight is taken off: what is left is
    the pressure of the robot the controller knows, which stands on the foot."""
    mujoco = _mujoco()
    force = np.zeros(6)
    fz = moment = 0.0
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
        moment += c.pos[0] * f[2] - c.pos[2] * f[0]
        points.append(round(float(c.pos[0]) * 1e4))
    if body is not None:
        weight = mj.body_mass[body] * -mj.opt.gravity[2]
        fz -= weight
        moment -= weight * data.xipos[body][0]
    return (moment / fz if fz > 0 else math.nan), fz, tuple(sorted(points))


def simulate(name="articulated", controller="massless", **options):
    """The compiled controller ``NAME_control`` (eqs 29-30) walking ``name`` in MuJoCo, one single
    support phase (until the trunk is ``step_trigger`` past the ankle). Each MuJoCo step reads (q, dq)
    from the joints, calls the controller, applies the mapped joint forces J^-T tau and steps.

    Options: those of :func:`zmpkit.runtime.simulate` (checked the same way; ``dt`` is MuJoCo's
    timestep and the control period, default 0.25 ms), ``margin`` (the controller's sole is
    [heel + margin, toe - margin], default 1 mm) and the MJCF's contact settings (:func:`model`).
    Returns a :class:`zmpkit.runtime.walk.Rollout` with the columns of runtime.simulate plus ``cop``
    (the centre of pressure from the ankle), ``foot_pitch``, ``foot_slip`` and ``contacts`` (the
    number of contact points); the summary adds the CoP error figures."""
    entry = _entry(name)
    if entry["rollout"] is None or entry["rollout"]["kind"] != "leg":
        raise ValueError(f"model {name!r}: the MuJoCo closed loop runs the massless legs' controller; "
                         f"{name} has none compiled")
    if controller != "massless":
        raise ValueError(f"option 'controller' must be 'massless' for {name} (its only law), got {controller!r}")
    export = {k: options.pop(k) for k in ("link_mass", "foot_mass", "solref", "solimp", "noslip_iterations",
                                          "friction") if k in options}
    margin = walk._check_number("margin", options.pop("margin", MARGIN), 0.0, 0.1, False)
    options.setdefault("dt", TIMESTEP)
    opts = walk.walk_options(name, **options)
    table = walk._kind(name)[1]
    mujoco = _mujoco()
    heel, toe = opts["heel"] + margin, opts["toe"] - margin
    if not heel < toe:
        raise ValueError(f"option 'margin' ({margin}) leaves no sole between heel and toe")
    mj = mujoco.MjModel.from_xml_string(model(name, heel=opts["heel"], toe=opts["toe"], timestep=opts["dt"],
                                              **export, **opts["params"]))
    data = mujoco.MjData(mj)
    leg = load(name, **opts["params"])
    q, dq = walk.initial_state(leg, opts, table["constants"])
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
    rows = walk.horizon(table, {**opts, "steps": 1})
    cols = {k: np.zeros(rows) for k in ("t", "x", "y", "vx", "vy", "foot", "delta", "u", "cop", "foot_pitch",
                                        "foot_slip", "contacts")}
    cols.update(delta_saturated=np.zeros(rows, bool), stepped=np.zeros(rows, bool),
                tau=np.zeros((rows, n)), q=np.zeros((rows, n)), dq=np.zeros((rows, n)))
    event = "timeout"
    prev_set = None
    start = time.perf_counter()
    k = 0
    for k in range(rows):
        t = k * opts["dt"]
        q, dq = read_state(data, leg, q)
        ref = [x_ref0 + opts["v_ref"] * t, 0.0 if printed else opts["v_ref"], opts["y_ref"]]
        tau, delta, u = leg.control(q, dq, ref, gains, sole)
        data.ctrl[:] = leg.joint_forces(q, tau)
        cop, fz, contact_set = contact_pressure(mj, data, sole_geom, foot_body)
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
        prev_set = contact_set
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(tau))):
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
    del prev_set
    cols = {key: value[:k + 1] for key, value in cols.items()}
    result = walk.Rollout(name, cols, None if event == "none" else (event, float(cols["t"][-1])),
                          {**opts, "margin": margin, "controller": controller, "engine": "mujoco"})
    result.summary = {**walk.summarize_walk(result, wall), **cop_summary(result)}
    result.summary["heel"], result.summary["toe"] = opts["heel"], opts["toe"]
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
    """max, RMS and 99th percentile of |cop - delta|, all samples and without the CONTACT_SETTLE s after
    each change of the set of contact points (the start included)."""
    out = {}
    for label, exclude in (("", None), ("_settled", after_changes(r.t, contact_changes(r), CONTACT_SETTLE))):
        err = cop_errors(r, exclude)
        err = err[np.isfinite(err)] if err.size else err
        if not err.size:
            err = np.array([math.nan])
        out[f"cop_error_max{label}"] = float(err.max())
        out[f"cop_error_rms{label}"] = float(np.sqrt(np.mean(err ** 2)))
        out[f"cop_error_p99{label}"] = float(np.percentile(err, 99))
    out["foot_pitch_max"] = float(np.abs(r.foot_pitch).max())
    out["foot_slip_max"] = float(np.abs(r.foot_slip).max())
    return out


__all__ = ["model", "compile_model", "simulate", "set_state", "read_state", "contact_pressure", "cop_summary",
           "CONTACT", "TIMESTEP", "MARGIN", "LINK_MASS", "FOOT_MASS", "INERTIA_FLOOR"]


def summary_rows(r):
    """The CoP rows `zmpkit simulate --engine mujoco` adds to the table."""
    s = r.summary
    return {
        "CoP - delta max / RMS / p99 [mm]": f"{s['cop_error_max'] * 1e3:.4f} / {s['cop_error_rms'] * 1e3:.4f} / "
                                             f"{s['cop_error_p99'] * 1e3:.4f}",
        f"  without {CONTACT_SETTLE * 1e3:g} ms after contact changes [mm]":
            f"{s['cop_error_max_settled'] * 1e3:.4f} / {s['cop_error_rms_settled'] * 1e3:.4f} / "
            f"{s['cop_error_p99_settled'] * 1e3:.4f}",
        "foot pitch max [rad]": f"{s['foot_pitch_max']:.2e}",
        "foot slip max [mm]": f"{s['foot_slip_max'] * 1e3:.2e}",
    }


def plot_cop(r, path):
    """The centre of pressure measured in MuJoCo next to the commanded delta, against the sole."""
    from .plots import _plt
    plt = _plt()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    top.plot(r.t, r.delta * 1e3, label="delta (commanded)")
    top.plot(r.t, r.cop * 1e3, "--", label="CoP (MuJoCo contact)")
    for edge in (r.options["heel"], r.options["toe"]):
        top.axhline(edge * 1e3, color="k", lw=0.5)
    top.set_ylabel("from the ankle [mm]")
    top.legend()
    bottom.plot(r.t, (r.cop - r.delta) * 1e3)
    bottom.set_ylabel("CoP - delta [mm]")
    bottom.set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, format="png")
    plt.close(fig)
