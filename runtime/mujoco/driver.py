"""The one MuJoCo driver: any walking model's compiled controller step against MuJoCo's contact.

What differs between models is the manifest's data, never a branch on a name: the record's columns
(``rollout.record``), the controller's ports and memory (``rollout.controller``), the options
(the rollout's table) and whether the model has a swing foot (``mjcf.foot``, the body the MJCF
hangs on a hinge at the swing chain's end; the binding's ``place`` has a chain 1 exactly then).
With a swing foot the walk lands by touchdown and exchanges support (the plant's: rerooted, or by
contact alone, runtime/mujoco/plants.py, ``base``); without one its landing is the rollout's own (the trunk ``step_trigger`` past the ankle), which ends the
walk's one single-support phase: there is no swing leg to land on."""
from __future__ import annotations

import time

import numpy as np

from .. import load, options as checks, walk
from ..controller import Controller
from ..rollout_options import narrowed_sole
from .catalog import has_swing_foot
from .chains import start_state, trunk_velocity
from .engine import import_mujoco, unstable
from .figures import cop_summary
from .control_rate import control_substeps
from .inputs import export_options, walk_rows
from .native.walk import run as native_loop
from .measurement import TRUE_STATE, measurement
from .export import default_base
from .plant_events import plant_event
from .plants import PLANTS, push_force
from .sensors import sensors_option
from .settings import CONTACT, OBSERVER_W_DT, SENSING_PERIOD, SINK, TIMESTEP

MEASURED = ("cop", "foot_pitch", "foot_slip", "contacts", "stance", "trunk_pitch")  # MuJoCo's own columns, after the record's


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

    ``push`` = (t [s], impulse [N s], duration [s]) pushes the trunk forward (a negative impulse,
    backward) over the MuJoCo steps from t (:func:`plants.push_force`; default None).

    Events, in order: a state read not finite; the step's own (unreachable, singular, not_finite);
    MuJoCo's instability (not_finite); the plant's measured at its contact (:func:`plant_event`:
    foot_lift, tip, slip, scuff); the rollout's check of the sample's record row, its part that
    reads no plant reaction (NAME_state_events); a swing foot that cannot be rerooted at touchdown
    (unreachable); timeout."""
    swings = has_swing_foot(entry)
    table = walk.model_rollout(name)[1]
    attached = options.pop("plant", None)  # a user's robot file (runtime/mujoco/attach.py): its own plant
    if attached is not None:
        if "base" in options:
            raise ValueError("options 'base' and 'plant': an attached file is its own plant; give one of them")
        options.setdefault("heel", attached.heel)  # the file's sole
        options.setdefault("toe", attached.toe)
    base = (options.pop("base", None) or default_base(name)) if attached is None else "attached"
    if attached is None:
        checks.choice("base", base, tuple(PLANTS))
    # the native loop (runtime/mujoco/native/) runs the export's floating plant; an attached file's
    # own signs and gains, and the stance-rooted tree's rerooting, are the Python loop's
    sensors = sensors_option(options.pop("sensors", None))
    push = options.pop("push", None)
    make = controller_step_option(options.pop("controller_step", Controller))
    native = checks.choice("native", options.pop("native", base == "floating" and make is Controller), (True, False))
    if native and base != "floating":
        raise ValueError(f"option 'native': the native loop runs the floating plant (base='floating'), not "
                         f"{'an attached file' if attached is not None else repr(base)}: give native=False")
    if native and make is not Controller:
        raise ValueError("options 'native' and 'controller_step': the native loop calls the compiled step; a "
                         "controller of your own runs in the Python loop: give native=False")
    opts, substeps, export, plant_options = walk_options_in_mujoco(name, table, swings, options, sensors)
    rows = walk_rows(table, opts, substeps)  # before anything is built: a walk too long is refused at once
    push = push_force(push, opts["dt"] / substeps)  # and a bad push
    import_mujoco()
    n = len(entry["coordinates"])
    model_ = load(name, **opts["params"])
    controller = make(name, **opts)
    q, dq = start_state(name, model_, opts)
    build = PLANTS[base] if attached is None else attached.plant
    plant = build(name, model_, q, dq, dict(heel=opts["heel"], toe=opts["toe"], timestep=opts["dt"] / substeps,
                                            **plant_options, **export, **opts["params"]),
                  swings, table["constants"])
    plant.push = push
    first = controller(q, dq, 0.0)  # the torques MuJoCo settles under; the walk's first sample begins afresh
    if first[0] is not None:
        raise ValueError(f"options 'x0', 'y0', 'q_guess': the controller cannot begin at the start ({first[0]})")
    controller.start()
    if sensors is not None:  # the servos hold the senses' reading over each sample: their rates follow it
        plant.hold_servos_every(opts["dt"], sensors.latency)
    plant.apply(q, first[1])
    plant.servo()
    plant.settle()
    reader = measurement(sensors, plant, opts["dt"])  # what the controller reads: the true state, or the senses
    reader.start()
    low, high = narrowed_sole(opts)
    record, row = entry["rollout"]["record"], np.zeros(entry["rollout"]["width"])
    names = [slot["name"] for slot in record] + sorted([*MEASURED, *(["landing"] if swings else []),
                                                        *reader.columns])
    wide = {column["name"] for column in table["record"] if column["size"] == "n"} | set(TRUE_STATE)
    flags = {column["name"] for column in table["record"] if column["kind"] == "bool"} | {"landing"}
    cols = {key: np.zeros((rows, n) if key in wide else rows, bool if key in flags else float) for key in names}
    event, steps, stepped, k, kept, both, stepping = "timeout", 0, False, 0, 0, 0, 0.0
    planted = plant.planted = plant.foot_state()[0]
    begun = time.perf_counter()
    if native:  # the loop below in C (runtime/mujoco/native/): the same columns, event and time
        event, k, kept, both, stepping = native_loop(plant, controller, model_, opts, q, rows, substeps, swings,
                                                     warned, cols, reader)
    for k in range(0 if native else rows):  # the reference loop
        t = k * opts["dt"]
        q, dq, true = reader.sample(q)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
            event = "not_finite"
            break
        failed, *values = controller(q, dq, t)
        if failed:  # unreachable, singular or not_finite, as in the C rollout
            event = failed
            break
        outputs = dict(zip(controller.output_names, values))
        plant.apply(q, outputs["tau"])
        foot_x, foot_pitch, trunk_pitch = plant.foot_state()
        m = plant.step(substeps, reader.sense, reader.levels(), t)  # the control and the servos' senses held over the sample
        both += m.both
        vel = trunk_velocity(model_, q, dq)
        sample = dict(outputs, t=t, x=m.trunk[0], y=m.trunk[2] - m.ankle[2], vx=vel[0], vy=vel[1], foot=m.ankle[0],
                      zmp=m.cop - m.ankle[0], f_x=m.fx, f_y=m.fz, phase=outputs.get("sigma"), cop=m.cop - m.ankle[0],
                      foot_pitch=foot_pitch, foot_slip=foot_x - planted, contacts=len(m.contacts),
                      delta_saturated=outputs["delta"] <= low or outputs["delta"] >= high, stepped=stepped,
                      landing=stepped or k == 0, q=q, dq=dq, stance=plant.stance_index, trunk_pitch=trunk_pitch)
        if m.swing_at is not None:
            sample.update(swing_x=m.swing_at[0], swing_y=m.swing_at[2] - m.ankle[2])
        if m.sensed is not None:  # the controller senses: its record's CoP is the sole sensor's, MuJoCo's beside it
            sample.update(true, cop=m.sensed.cop, cop_true=sample["cop"])
        for key in names:
            cols[key][k] = sample[key]
        kept = k + 1  # the samples recorded (a run that ends before recording sample k keeps k)
        stepped = False
        for slot in record:  # the sample as the rollout records it, for its event check
            row[slot["offset"]:slot["offset"] + slot["size"]] = cols[slot["name"]][k]
        failed = ("not_finite" if unstable(warned) or not (np.all(np.isfinite(plant.data.qpos)) and
                                                            np.all(np.isfinite(plant.data.qvel)))
                  else plant_event(m.fz, foot_pitch, foot_x - planted, m.swing_load,
                                   *(plant.path(outputs) if swings else ()))
                  or controller.state_events(model_.p, row))
        if failed:
            event = failed
            break
        if steps >= opts["steps"]:
            event = "none"
            break
        if not swings:  # the rollout's own landing ends the one phase: there is no swing leg to land on
            if m.trunk[0] - m.ankle[0] >= opts["step_trigger"] and vel[0] > 0:
                event = "none"
                break
            continue
        if plant.touchdown(outputs, reader.swing_load(m)):
            landed = plant.exchange(opts["q_guess"])
            if landed is None:
                event = "unreachable"
                break
            q, landed_dq, foot = reader.landing(landed, q, opts["q_guess"])  # the state as the controller sees it
            planted = plant.planted
            controller.begin(foot=foot, rear=model_.swing_foot(q)[0],
                             x_start=plant.chains.trunk(q, landed_dq)[0][0])
            steps += 1
            stepped = True
    wall = time.perf_counter() - begun
    cols = {key: value[:kept] for key, value in cols.items()}
    used = {**opts, "substeps": substeps, "base": base, "native": native, "sensors": sensors, "double_support": both,
            "mj_step_time": stepping,  # the native loop's seconds in mj_step when timed (loop.c's zk_native_timing)
            "restores_bias": plant.restores_bias, "servo_omegas": (plant.trunk_omega, plant.foot_omega), "friction": plant_options.get("friction", CONTACT["friction"]),
            "engine": "mujoco", **({} if swings else {"single_support": True})}  # walk.outcome: one phase asked
    result = walk.Rollout(name, cols, None if event == "none" else (event, k * opts["dt"]), used)
    # the runtime's figures over the samples with a centre of pressure (none once the foot carries nothing)
    kind = entry["rollout"]["kind"]
    result.summary = {**walk.SUMMARIES[kind](result.finite_part(), wall), **cop_summary(result)}
    return result


def controller_step_option(make):
    """``controller_step``: what builds the controller each sample calls, ``make(name, **options)`` (the walk's
    checked options), an object with :class:`Controller`'s face (``start``, ``begin``, ``output_names``, the
    call and ``state_events``); default the compiled step's :class:`Controller` itself. The hook for a
    foreign controller driving the same plant (benchmarks/lipm_baseline.py); the Python loop runs it."""
    if not callable(make):
        raise ValueError(f"option 'controller_step': a callable make(name, **options) returning a controller, "
                         f"got {type(make).__name__}")
    return make


def walk_options_in_mujoco(name, table, swings, options, sensors=None):
    """(the walk options checked, substeps, the export's options, the MJCF's plant options) of a
    MuJoCo walk of ``name`` (its rollout's ``table``; ``swings``: it has a swing foot). A path's
    ``sink`` defaults to SINK where the rollout has one (MuJoCo's soft ground: a path ending on it
    would not load it); a walk without a swing foot is its one single-support phase (steps 1). Where
    the controller reads ``sensors`` it runs every SENSING_PERIOD (1 kHz) unless ``control_dt``,
    ``substeps`` or ``dt`` is given, and where its rollout has an observer, the observer is on by
    default (OBSERVER_W_DT / dt) and its ``latency`` is the senses'."""
    export = export_options(options)
    if "sink" in (o["name"] for o in table["options"]):
        options.setdefault("sink", SINK)
    if not swings:
        options.setdefault("steps", 1)
    if sensors is not None and not {"control_dt", "substeps", "dt"} & set(options):
        options["control_dt"] = SENSING_PERIOD  # a robot's controller reads its senses at 1 kHz
    if "control_dt" in options:  # the controller's period, dt MuJoCo's step (default TIMESTEP)
        if "substeps" in options:
            raise ValueError("options 'control_dt' and 'substeps': give one (control_dt is the controller's "
                             "period, dt MuJoCo's step)")
        control_dt = options.pop("control_dt")
        substeps = control_substeps(options.pop("dt", TIMESTEP), control_dt)
        options["dt"] = control_dt  # the rollout's dt: the controller's period
    else:
        substeps = checks.whole("substeps", options.pop("substeps", 1), 1, 100)
    options.setdefault("dt", TIMESTEP * substeps)
    latency_option = next((o for o in table["options"] if o["name"] == "latency"), None)  # a biped's observer
    if sensors is not None and latency_option is not None:
        options.setdefault("observer", OBSERVER_W_DT / options["dt"])
        if "latency" not in options:
            most = latency_option["high"]
            if sensors.latency > most and options["observer"]:
                raise ValueError(f"Sensors(latency={sensors.latency}): the controller's observer carries a late "
                                 f"measurement forward {most} samples at most (option 'latency'); give "
                                 "observer=0 to read the senses as they come")
            options["latency"] = min(sensors.latency, most)
    opts = walk.walk_options(name, **options)
    if not swings and opts["steps"] != 1:
        raise ValueError(f"option 'steps' = {opts['steps']}: in MuJoCo the massless leg {name} walks one "
                         "single-support phase (it has no swing leg to land on); give steps=1")
    friction = export.pop("friction", opts.get("mu"))  # the ground's: the controller's mu unless given
    # the plant's own options of the MJCF where the rollout has them (its contact's mu, its joints' friction)
    plant_options = {key: value for key, value in (("friction", friction), ("damping", opts.get("viscous")),
                                                   ("frictionloss", opts.get("coulomb"))) if value is not None}
    return opts, substeps, export, plant_options
