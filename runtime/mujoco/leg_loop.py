"""A massless leg's closed loop in MuJoCo: one single-support phase under its compiled law."""
from __future__ import annotations

import time

import numpy as np

from .. import load, walk
from ..controller import Controller
from ..rollout_options import narrowed_sole
from .bridge import contact_pressure, read_state, set_state, settle
from .chains import start_state
from .engine import import_mujoco, unstable
from .figures import cop_summary
from .inputs import export_options, walk_rows
from .mjcf import model
from .settings import TIMESTEP


def single_support(name, entry, warned, controller="massless", **options):
    """A massless leg's compiled controller step (NAME_controller_step, its rollout's own: the law of
    eqs 29-30, delta saturated to the sole narrowed by ``margin``) in MuJoCo, one single support phase
    (until the trunk is ``step_trigger`` past the ankle: the leg has no swing leg to land). Each MuJoCo
    step reads (q, dq) from the joints, calls the step, applies the mapped joint forces J^-T tau and
    steps; each recorded sample is checked by the rollout's own event check (NAME_state_events: a
    leg's is all of NAME_events), after MuJoCo's instability. ``margin`` is the rollout's option, its
    default and range the manifest's (walk.walk_options)."""
    if controller != "massless":
        raise ValueError(f"option 'controller' must be 'massless' for {name} (its only law), got {controller!r}")
    steps = options.pop("steps", 1)
    walk.walk_options(name, steps=steps)  # the runtime's check of its type and range first
    if steps != 1:
        raise ValueError(f"option 'steps' = {steps}: in MuJoCo the massless leg {name} walks one single-support "
                         "phase (it has no swing leg to land on); give steps=1")
    export = export_options(options)
    options.setdefault("dt", TIMESTEP)
    opts = walk.walk_options(name, steps=1, **options)
    table = walk.model_rollout(name)[1]
    rows = walk_rows(table, opts)  # before anything is built: a walk too long is refused at once
    mujoco = import_mujoco()
    leg = load(name, **opts["params"])
    q, dq = start_state(name, leg, opts)
    mj = mujoco.MjModel.from_xml_string(model(name, heel=opts["heel"], toe=opts["toe"], timestep=opts["dt"],
                                              stance=(q, dq), **export, **opts["params"]))
    data = mujoco.MjData(mj)
    set_state(mj, data, leg, q, dq)
    n = len(q)
    step = Controller(name, **opts)
    heel, toe = narrowed_sole(opts)  # the record's saturated, as the C's
    data.ctrl[:] = leg.joint_forces(q, step(q, dq, 0.0)[1])
    settle(mj, data)
    sole_geom = mj.geom("sole").id
    trunk_site = mj.site("trunk").id
    foot_body = mj.body("foot").id
    cols = {k: np.zeros(rows) for k in ("t", "x", "y", "vx", "vy", "foot", "delta", "u", "cop", "foot_pitch",
                                        "foot_slip", "contacts")}
    cols.update(delta_saturated=np.zeros(rows, bool), stepped=np.zeros(rows, bool),
                tau=np.zeros((rows, n)), q=np.zeros((rows, n)), dq=np.zeros((rows, n)))
    record = entry["rollout"]["record"]
    row = np.zeros(entry["rollout"]["width"])
    event = "timeout"
    start = time.perf_counter()
    k = kept = 0
    for k in range(rows):
        t = k * opts["dt"]
        q, dq = read_state(data, leg, q)
        failed, tau, delta, u = step(q, dq, t) if np.all(np.isfinite(q)) else ("not_finite", None, None, None)
        if failed:  # the law undefined at this state (an output not finite), or no state: the C's not_finite
            event = failed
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
        for slot in record:  # the sample as the rollout records it, for its event check
            row[slot["offset"]:slot["offset"] + slot["size"]] = cols[slot["name"]][k]
        failed = "not_finite" if unstable(warned) else step.state_events(leg.p, row)
        if failed:
            event = failed
            break
        if trunk[0] - ankle[0] >= opts["step_trigger"] and vel[0] > 0:
            event = "none"
            break
        mujoco.mj_step(mj, data)
    wall = time.perf_counter() - start
    cols = {key: value[:kept] for key, value in cols.items()}
    result = walk.Rollout(name, cols, None if event == "none" else (event, k * opts["dt"]),
                          {**opts, "controller": controller, "engine": "mujoco",
                           "single_support": True})  # walk.outcome: one phase asked, no landing
    result.summary = {**walk.summarize_walk(result, wall), **cop_summary(result)}
    return result
