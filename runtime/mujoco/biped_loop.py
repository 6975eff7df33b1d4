"""A biped's closed loop in MuJoCo: its steps under the compiled controller, with landings and
support exchange."""
from __future__ import annotations

import time

import numpy as np

from .. import load, options as checks, walk
from ..controller import Controller
from ..rollout_options import narrowed_sole
from .bridge import contact_pressure, hinges, joints, read_state, set_state, settle, swing_foot_pitch
from .chains import Chains, reroot, start_state
from .engine import import_mujoco, unstable
from .figures import cop_summary
from .inputs import export_options, walk_rows
from .mjcf import model
from .plant_events import plant_event
from .settings import LANDING_LOAD, LANDING_PHASE, SINK, SWING_FOOT_OMEGA, TIMESTEP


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
    1: dt = TIMESTEP); the run's rows are the compiled rollout's (:func:`walk_rows`). Events: the
    controller's (unreachable, singular: the swing chain's Jacobian, not_finite), MuJoCo's instability
    (not_finite), the plant's measured at its contact (:func:`plant_event`: foot_lift, tip, slip,
    scuff), then the rollout's own check of the sample's record row, its part that reads no plant
    reaction (NAME_state_events: singular, the trunk chain's regularity below singular_min;
    out_of_range, fell), timeout."""
    export = export_options(options)
    options.setdefault("sink", SINK)
    substeps = checks.whole("substeps", options.pop("substeps", 1), 1, 100)
    options.setdefault("dt", TIMESTEP * substeps)
    opts = walk.walk_options(name, **options)
    table = walk.model_rollout(name)[1]
    rows = walk_rows(table, opts, substeps)  # before anything is built: a walk too long is refused at once
    constants = table["constants"]
    mujoco = import_mujoco()
    n = len(entry["coordinates"])
    friction = export.pop("friction", opts["mu"])  # the ground's: the controller's mu unless given
    plant = load(name, **opts["params"])
    controller = Controller(name, **opts)
    chains = Chains(plant, constants)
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
    low, high = narrowed_sole(opts)
    names = ["t", "x", "y", "vx", "vy", "foot", "delta", "zmp", "f_x", "f_y", "phase", "swing_x", "swing_y",
             "cop", "foot_pitch", "foot_slip", "contacts"]
    cols = {key: np.zeros(rows) for key in names}
    cols.update(delta_saturated=np.zeros(rows, bool), stepped=np.zeros(rows, bool), landing=np.zeros(rows, bool),
                tau=np.zeros((rows, n)), q=np.zeros((rows, n)), dq=np.zeros((rows, n)))
    record, row = entry["rollout"]["record"], np.zeros(entry["rollout"]["width"])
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
        sample = dict(t=t, x=trunk[0], y=trunk[2] - ankle[2], vx=vel[0], vy=vel[1], foot=ankle[0], delta=delta,
                   zmp=cop - ankle[0], f_x=fx, f_y=fz, phase=sigma, swing_x=swing[0], swing_y=swing[2] - ankle[2],
                   cop=cop - ankle[0], foot_pitch=foot_pitch, foot_slip=foot_x - planted,
                   contacts=len(contact_set), delta_saturated=delta <= low or delta >= high, stepped=stepped,
                   landing=landing, tau=tau, q=q, dq=dq)
        for key, value in sample.items():
            cols[key][k] = value
        kept = k + 1  # the samples recorded (a run that ends before recording sample k keeps k)
        stepped = landing = False
        for slot in record:  # the sample as the rollout records it, for its event check
            row[slot["offset"]:slot["offset"] + slot["size"]] = cols[slot["name"]][k]
        failed = ("not_finite" if unstable(warned) or not (np.all(np.isfinite(data.qpos)) and
                                                            np.all(np.isfinite(data.qvel)))
                  else plant_event(fz, foot_pitch, foot_x - planted, swing_load, foot_ref[1],
                                   constants["ground_tolerance"]) or controller.state_events(plant.p, row))
        if failed:
            event = failed
            break
        if steps >= opts["steps"]:
            event = "none"
            break
        if sigma >= LANDING_PHASE and swing_load >= LANDING_LOAD * weight:  # touchdown: the legs swap roles
            landed = reroot(mj, data, chains, opts["q_guess"], addresses)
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
