"""The one MuJoCo driver: any walking model's compiled controller step against MuJoCo's contact.

What differs between models is the manifest's data, never a branch on a name: the record's columns
(``rollout.record``), the controller's ports and memory (``rollout.controller``), the options
(the rollout's table) and whether the model has a swing foot (``mjcf.foot``, the body the MJCF
hangs on a hinge at the swing chain's end; the binding's ``place`` has a chain 1 exactly then).
With a swing foot the walk lands by touchdown and exchanges support (:func:`chains.reroot`); without
one its landing is the rollout's own (the trunk ``step_trigger`` past the ankle), which ends the
walk's one single-support phase: there is no swing leg to land on."""
from __future__ import annotations

import time

import numpy as np

from .. import load, options as checks, walk
from ..controller import Controller
from ..rollout_options import narrowed_sole
from .bridge import contact_pressure, hinges, joints, read_state, set_state, settle, swing_foot_pitch
from .catalog import has_swing_foot
from .chains import Chains, reroot, start_state, trunk_velocity
from .engine import import_mujoco, unstable
from .figures import cop_summary
from .inputs import export_options, walk_rows
from .mjcf import model
from .plant_events import plant_event
from .settings import CONTACT, LANDING_LOAD, LANDING_PHASE, SINK, SWING_FOOT_OMEGA, TIMESTEP

MEASURED = ("cop", "foot_pitch", "foot_slip", "contacts")  # MuJoCo's own columns, after the record's


def walk_in_mujoco(name, entry, warned, **options):
    """``name`` walking in MuJoCo under its compiled controller step (NAME_controller_step, the C
    rollout's own, through :class:`zmpkit.runtime.controller.Controller`). Each sample reads (q, dq)
    in the stance foot's frame from the joints, calls the step, applies the mapped joint forces
    J^-T tau (and, with a swing foot, a level-holding servo on its ankle, a joint of MuJoCo's only)
    and makes ``substeps`` MuJoCo steps (default 1: dt = TIMESTEP); the first step's contact forces
    and positions are the sample's. A swing path ends ``sink`` (default SINK) below the ground;
    touchdown is the swing sole carrying LANDING_LOAD of the robot's weight with the path past
    LANDING_PHASE. ``mu``, where the rollout has it, is the contact's friction unless ``friction``
    (the MJCF's, :func:`model`) is given; ``viscous`` and ``coulomb`` act in MuJoCo's joints.

    Events, in order: a state read not finite; the step's own (unreachable, singular, not_finite);
    MuJoCo's instability (not_finite); the plant's measured at its contact (:func:`plant_event`:
    foot_lift, tip, slip, scuff); the rollout's check of the sample's record row, its part that
    reads no plant reaction (NAME_state_events); a swing foot that cannot be rerooted at touchdown
    (unreachable); timeout."""
    swings = has_swing_foot(entry)
    table = walk.model_rollout(name)[1]
    opts, substeps, export, plant_options = walk_options_in_mujoco(name, table, swings, options)
    rows = walk_rows(table, opts, substeps)  # before anything is built: a walk too long is refused at once
    mujoco = import_mujoco()
    n = len(entry["coordinates"])
    plant = load(name, **opts["params"])
    controller = Controller(name, **opts)
    q, dq = start_state(name, plant, opts)
    mj = mujoco.MjModel.from_xml_string(model(
        name, heel=opts["heel"], toe=opts["toe"], timestep=opts["dt"] / substeps, **plant_options, stance=(q, dq),
        **export, **opts["params"]))
    data = mujoco.MjData(mj)
    set_state(mj, data, plant, q, dq)
    first = controller(q, dq, 0.0)  # the torques MuJoCo settles under; the walk's first sample begins afresh
    if first[0] is not None:
        raise ValueError(f"options 'x0', 'y0', 'q_guess': the controller cannot begin at the start ({first[0]})")
    controller.start()
    data.ctrl[:n] = plant.joint_forces(q, first[1])
    settle(mj, data)
    swing = SwingFoot(mj, plant, table["constants"]) if swings else None
    sole, stance_foot, trunk_site = mj.geom("sole").id, mj.body("foot").id, mj.site("trunk").id
    addresses = joints(mj, name)
    low, high = narrowed_sole(opts)
    record, row = entry["rollout"]["record"], np.zeros(entry["rollout"]["width"])
    names = [slot["name"] for slot in record] + sorted([*MEASURED, *(["landing"] if swings else [])])
    wide = {column["name"] for column in table["record"] if column["size"] == "n"}
    flags = {column["name"] for column in table["record"] if column["kind"] == "bool"} | {"landing"}
    cols = {key: np.zeros((rows, n) if key in wide else rows, bool if key in flags else float) for key in names}
    event, steps, stepped, k, kept = "timeout", 0, False, 0, 0
    planted = data.qpos[0]
    begun = time.perf_counter()
    for k in range(rows):
        t = k * opts["dt"]
        q, dq = read_state(data, plant, q, addresses)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
            event = "not_finite"
            break
        failed, *values = controller(q, dq, t)
        if failed:  # unreachable, singular or not_finite, as in the C rollout
            event = failed
            break
        outputs = dict(zip(controller.output_names, values))
        data.ctrl[:n] = plant.joint_forces(q, outputs["tau"])
        foot_x, foot_pitch = data.qpos[0], data.qpos[2]
        for sub in range(substeps):  # the control held over the sample; the swing ankle's servo at every step
            if swing:
                data.ctrl[n] = swing.servo(data)
            mujoco.mj_step(mj, data)  # the first: its contact forces and positions are those of this sample
            if sub == 0:
                cop, fz, contact_set, fx = contact_pressure(mj, data, sole, stance_foot)
                ankle, trunk = data.xpos[stance_foot].copy(), data.site_xpos[trunk_site].copy()
                swing_load, swing_at = swing.measure(data) if swing else (0.0, None)  # no swing sole, no load
        vel = trunk_velocity(plant, q, dq)
        sample = dict(outputs, t=t, x=trunk[0], y=trunk[2] - ankle[2], vx=vel[0], vy=vel[1], foot=ankle[0],
                      zmp=cop - ankle[0], f_x=fx, f_y=fz, phase=outputs.get("sigma"), cop=cop - ankle[0],
                      foot_pitch=foot_pitch, foot_slip=foot_x - planted, contacts=len(contact_set),
                      delta_saturated=outputs["delta"] <= low or outputs["delta"] >= high, stepped=stepped,
                      landing=stepped or k == 0, q=q, dq=dq)
        if swing_at is not None:
            sample.update(swing_x=swing_at[0], swing_y=swing_at[2] - ankle[2])
        for key in names:
            cols[key][k] = sample[key]
        kept = k + 1  # the samples recorded (a run that ends before recording sample k keeps k)
        stepped = False
        for slot in record:  # the sample as the rollout records it, for its event check
            row[slot["offset"]:slot["offset"] + slot["size"]] = cols[slot["name"]][k]
        failed = ("not_finite" if unstable(warned) or not (np.all(np.isfinite(data.qpos)) and
                                                            np.all(np.isfinite(data.qvel)))
                  else plant_event(fz, foot_pitch, foot_x - planted, swing_load,
                                   *(swing.path(outputs) if swing else ()))
                  or controller.state_events(plant.p, row))
        if failed:
            event = failed
            break
        if steps >= opts["steps"]:
            event = "none"
            break
        if not swing:  # the rollout's own landing ends the one phase: there is no swing leg to land on
            if trunk[0] - ankle[0] >= opts["step_trigger"] and vel[0] > 0:
                event = "none"
                break
            continue
        if swing.touchdown(outputs, swing_load):
            landed = reroot(mj, data, swing.chains, opts["q_guess"], addresses)
            if landed is None:
                event = "unreachable"
                break
            q = landed[0]
            planted = data.qpos[0]
            controller.begin(foot=data.qpos[0], rear=swing.chains.model.swing_foot(q)[0],
                             x_start=swing.chains.trunk(q, landed[1])[0][0])
            steps += 1
            stepped = True
    wall = time.perf_counter() - begun
    cols = {key: value[:kept] for key, value in cols.items()}
    used = {**opts, "substeps": substeps, "friction": plant_options.get("friction", CONTACT["friction"]),
            "engine": "mujoco", **({} if swings else {"single_support": True})}  # walk.outcome: one phase asked
    result = walk.Rollout(name, cols, None if event == "none" else (event, k * opts["dt"]), used)
    # the runtime's figures over the samples with a centre of pressure (none once the foot carries nothing)
    kind = entry["rollout"]["kind"]
    result.summary = {**walk.SUMMARIES[kind](result.finite_part(), wall), **cop_summary(result)}
    return result


def walk_options_in_mujoco(name, table, swings, options):
    """(the walk options checked, substeps, the export's options, the MJCF's plant options) of a
    MuJoCo walk of ``name`` (its rollout's ``table``; ``swings``: it has a swing foot). A path's
    ``sink`` defaults to SINK where the rollout has one (MuJoCo's soft ground: a path ending on it
    would not load it); a walk without a swing foot is its one single-support phase (steps 1)."""
    export = export_options(options)
    if "sink" in (o["name"] for o in table["options"]):
        options.setdefault("sink", SINK)
    if not swings:
        options.setdefault("steps", 1)
    substeps = checks.whole("substeps", options.pop("substeps", 1), 1, 100)
    options.setdefault("dt", TIMESTEP * substeps)
    opts = walk.walk_options(name, **options)
    if not swings and opts["steps"] != 1:
        raise ValueError(f"option 'steps' = {opts['steps']}: in MuJoCo the massless leg {name} walks one "
                         "single-support phase (it has no swing leg to land on); give steps=1")
    friction = export.pop("friction", opts.get("mu"))  # the ground's: the controller's mu unless given
    # the plant's own options of the MJCF where the rollout has them (its contact's mu, its joints' friction)
    plant_options = {key: value for key, value in (("friction", friction), ("damping", opts.get("viscous")),
                                                   ("frictionloss", opts.get("coulomb"))) if value is not None}
    return opts, substeps, export, plant_options


class SwingFoot:
    """A swing foot in MuJoCo: its chain (placed by the compiled Newton), its load and position, and
    the servo holding it level (critically damped on its inertia about the ankle)."""

    def __init__(self, mj, plant, constants):
        self.chains, self.ground_tolerance = Chains(plant, constants), constants["ground_tolerance"]
        self.sole, self.body = mj.geom("swing_sole").id, mj.body("swing_foot").id
        self.weight = float(mj.body_subtreemass[mj.body("foot").id] * -mj.opt.gravity[2])
        ipos = mj.body_ipos[self.body]
        self.inertia = mj.body_inertia[self.body][1] + mj.body_mass[self.body] * (ipos[0] ** 2 + ipos[2] ** 2)
        self.hinges, self.mj = hinges(mj), mj

    def servo(self, data):
        turn, rate = swing_foot_pitch(data, self.hinges)
        return -self.inertia * (SWING_FOOT_OMEGA ** 2 * turn + 2 * SWING_FOOT_OMEGA * rate)

    def measure(self, data):
        """(the swing sole's vertical load, the swing foot's position in the world)."""
        return contact_pressure(self.mj, data, self.sole)[1], data.xpos[self.body].copy()

    def path(self, outputs):
        """(the swing path's height above the ground, the tolerance it may have there): the step's
        ``foot_ref``, for :func:`plant_event`'s scuff."""
        return outputs["foot_ref"][1], self.ground_tolerance

    def touchdown(self, outputs, load):
        """The legs swap roles: the path (the step's ``sigma``) is past LANDING_PHASE and the swing sole
        carries LANDING_LOAD of the robot's weight."""
        return outputs["sigma"] >= LANDING_PHASE and load >= LANDING_LOAD * self.weight
