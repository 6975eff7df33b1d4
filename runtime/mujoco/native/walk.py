"""A MuJoCo walk's loop run natively (loop.c, zk_native_walk): the driver's sample, packed as data.

What loop.c takes of the walk, each from its one owner: the compiled functions by the manifest's
names from libzmpkit (:func:`zmpkit.runtime.library_path`); the floating plant's joint values by
its own plan (:meth:`FloatingMap.read_plan`, which loop.c runs sum for sum) and its force map
(:meth:`Floating.force_map`); the plant's bodies, gains and the
events' thresholds from runtime/mujoco/settings.py and plants.py; the record's columns from the
manifest. The sample's columns are loop.c's (its names), gathered into the driver's."""
from __future__ import annotations

import ctypes
from functools import lru_cache

import numpy as np

from ... import library_path, walk
from ...rollout_options import narrowed_sole
from ..catalog import model_entry
from ..engine import unstable
from ..floating_map import LEGS
from ..settings import LANDING_LOAD, LANDING_PHASE, SLIP, TIP_PITCH
from . import library, names

LIMITS = dict(n=16, outputs=32, nu=64, row=256, nq=64, nv=64)  # loop.c's ZK_MAX_N, ZK_MAX_OUT, held[], row[], ZK_MAX_QPOS
ALIASES = {"phase": "sigma"}  # the driver's record names for a controller output (driver.walk_in_mujoco)


def _c(array, dtype):
    array = np.ascontiguousarray(array, dtype)
    return array, array.ctypes.data


@lru_cache(maxsize=None)
def compiled_functions(name):
    """The addresses of model ``name``'s compiled functions loop.c calls, in its order (absent: 0),
    from libzmpkit, looked up once a process: finding and checking the library (its digest against
    the manifest, read once a process) and loading it cost ~1 ms, the whole loop of a short walk."""
    compiled = ctypes.CDLL(library_path())
    return [ctypes.cast(getattr(compiled, f"{name}_{fn}"), ctypes.c_void_p).value
            if hasattr(compiled, f"{name}_{fn}") else 0 for fn in names(library(), "function")]


def packed_plan(fmap, stance):
    """:meth:`FloatingMap.read_plan` with stance leg ``stance`` as loop.c reads it: (its addresses and
    indices, its turns), each led by its length (absent: -1)."""
    (pitch_q, pitch_v), legs, segments = fmap.plans[stance]
    plan, turns = [pitch_q, pitch_v, len(legs)], []
    for half, hip, down in legs:
        turns.append(half)
        plan += [*hip, len(down)]
        for k, slide, hinge in down:
            plan += [k, *(slide or (-1, -1)), *hinge]
    plan.append(len(segments))
    for parent, hinge, slide, fixed in segments:
        plan += [parent, -1 if hinge is None else hinge, -1 if slide is None else slide]
        turns.append(fixed)
    return [len(plan) + 1, *plan], [len(turns) + 1, *turns]


def run(plant, controller, model, opts, q, rows, substeps, swings, warned, cols, reader):
    """The driver's loop natively from its start (``plant`` settled, ``controller`` started, ``q``
    the start state, ``reader`` the measurement started: the true state, or the senses, whose
    models and state loop.c carries on): ``cols`` (the driver's columns, ``rows`` long) filled;
    returns (event name, the sample index it ended at, samples kept, double-support samples, the
    seconds spent in mj_step: 0 unless loop.c's zk_native_timing is set, benchmarks/mujoco_native.py)."""
    lib = library()
    name, entry = model.name, model_entry(model.name)
    layout = entry["rollout"]
    mj, data = plant.mj, plant.data
    n, outputs = len(q), layout["controller"]["outputs"]
    out_at = {port["name"]: port["offset"] for port in outputs}
    width_out = sum(port["size"] for port in outputs)
    sample = names(lib, "sample")
    slots = {key: (k, 1) for k, key in enumerate(sample)}
    slots.update(q=(len(sample), n), dq=(len(sample) + n, n), q_true=(len(sample) + 2 * n, n),
                 dq_true=(len(sample) + 3 * n, n))
    slots.update({port["name"]: (len(sample) + 4 * n + port["offset"], port["size"]) for port in outputs})
    slots.update({alias: slots[source] for alias, source in ALIASES.items() if source in slots})
    width = len(sample) + 4 * n + width_out
    row_src = np.full(layout["width"], -1)
    for slot in layout["record"]:
        at, size = slots[slot["name"]]
        row_src[slot["offset"]:slot["offset"] + slot["size"]] = np.arange(at, at + size)
    sizes = dict(n=n, outputs=width_out, nu=mj.nu, row=layout["width"], nq=mj.nq, nv=mj.nv)
    over = [key for key, limit in LIMITS.items() if sizes[key] > limit]
    if over or (row_src < 0).any() or len(outputs) not in (3, 4):
        raise ValueError(f"model {name}: its layout is beyond the native loop's ({over or 'record or ports'}); "
                         "give native=False")
    legs = plant.legs
    side = lambda table, absent=-1: [table[leg] if leg in legs else absent for leg in LEGS]  # noqa: E731
    events = walk.event_names()
    low, high = narrowed_sole(opts)
    reals = dict(dt=opts["dt"], landing_phase=LANDING_PHASE, landing_load=LANDING_LOAD, weight=plant.weight,
                 tip_pitch=TIP_PITCH, slip=SLIP, trunk_omega=plant.trunk_omega, foot_omega=plant.foot_omega,
                 trunk_inertia=plant.trunk_inertia, sole_low=low, sole_high=high,
                 step_trigger=opts.get("step_trigger", 0.0), ground_tolerance=plant.ground_tolerance,
                 sensed_foot=getattr(reader, "foot", 0.0),  # the stance ankle's x as the senses know it
                 **dict(zip(("push_start", "push_end", "push_force"), plant.push)))
    reals.update(zip(("foot_inertia_0", "foot_inertia_1"), side(plant.foot_inertia, 0.0)))
    jacobian = next(f for f in entry["functions"] if f["name"] == "trunk_jacobian")["outputs"][0]["size"]
    ints = dict(rows=rows, substeps=substeps, steps=opts["steps"], n=n, n_stance=jacobian // 2, swings=int(swings),
                unstable=int(unstable(warned)), trunk_site=plant.trunk_site, pitch_qpos=plant.pitch_adr[0],
                pitch_dof=plant.pitch_adr[1], n_out=len(outputs), out_tau=out_at["tau"], out_delta=out_at["delta"],
                out_sigma=out_at.get("sigma", -1), out_foot_ref=out_at.get("foot_ref", -1),
                n_force=len(plant.forces[legs[0]]), row_width=layout["width"], width=width,
                restore_bias=int(plant.restores_bias), push_body=plant.push_body,
                **{f"event_{e}": events.index(e) for e in ("none", "not_finite", "unreachable", "timeout",
                                                           "foot_lift", "tip", "slip", "scuff")})
    for key, values in (("sole", plant.sole), ("foot", plant.body),
                        ("hip", {leg: plant.motor[f"{leg}_hip"] for leg in legs}),
                        ("ankle", {leg: plant.motor[f"{leg}_hinge0"] for leg in legs})):
        ints.update(zip((f"{key}_0", f"{key}_1"), side(values)))
    pointers = compiled_functions(name)
    plans = [packed_plan(plant.map, leg) for leg in legs]
    force = [plant.forces[leg] for leg in legs]
    arrays = [
        _c([reals[key] for key in names(lib, "real")], float), _c([ints[key] for key in names(lib, "int")], np.int64),
        _c(pointers, np.uintp), controller.opt, controller.memory, _c(model.p, float), _c(q, float),
        _c(opts["q_guess"], float), _c(sum((plan for plan, _ in plans), []), np.int64),
        _c(sum((turns for _, turns in plans), []), float), _c(np.array(force).reshape(-1), np.int64),
        _c([port["size"] for port in outputs], np.int64), _c(row_src, np.int64), _c(np.empty((rows, width)), float),
        _c(np.zeros(5), np.int64)]
    pointer = lambda a: a[1] if isinstance(a, tuple) else a.ctypes.data  # noqa: E731
    if not controller.memory.flags.c_contiguous or controller.memory.dtype != np.float64:
        raise ValueError("the controller's memory must be a C-contiguous float64 array")
    senses = getattr(reader, "senses", None)  # measurement.Sensed's; the true state: none
    code = lib.zk_native_walk(mj._address, data._address, *(pointer(a) for a in arrays),
                              None if senses is None else ctypes.addressof(senses.state))
    samples, result = arrays[-2][0], arrays[-1][0]
    k, kept, both, _, stepping = (int(v) for v in result)
    for key, column in cols.items():
        at, size = slots[key]
        column[:kept] = samples[:kept, at] if size == 1 and column.ndim == 1 else samples[:kept, at:at + size]
    return events[code], k, kept, both, stepping * 1e-9
