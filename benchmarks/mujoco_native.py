"""Wall time per sample of the MuJoCo closed loop on the floating plant (issue 31, "Speed"), side
by side in one run: a bare mj_step loop in C (loop.c's zk_native_bare: the same model, as many
MuJoCo steps as the walk made, from its keyframe with the motors holding the gravity torques, both
soles in contact); the walk's own replay (loop.c's zk_native_replay: mj_step alone from the walk's
start, each step under the ctrl the walk applied, recorded from the Python loop, which is the native
one's sample for sample), by mj_step and by the walk's own step (``restored``: mj_step1, the contacts'
Jdot qdot restored, mj_step2: the fair baseline, the same physics and contacts, which mj_step's
replay leaves as the heel opens; the sensing walk's ``sensed/restored`` against its own walk's
replay so, ``sensed/replay`` against the true-state walk's); the time the native loop
itself spent in mj_step; the native closed loop (runtime/mujoco/native/loop.c) on the true state and
on the senses at their defaults (``sensors=Sensors()``, the controller at 1 kHz, MuJoCo at its
0.25 ms step: its own walk, it may end sooner; its time per MuJoCo step); the Python loop (``native=False``); and each
walk's wall time (the loop's, and simulate's whole call with the model's export and settling). The
goal: native <= 2x bare per MuJoCo step (the true-state walk steps MuJoCo once a sample), a 20-step walk <= 1 s.

    python benchmarks/mujoco_native.py [--steps 20] [--repeat 3] [--python-steps 2] [--contact stiff] [--margin 0.001]

The Python loop walks ``--python-steps`` steps (it takes ~40x longer); each figure is the best of
``--repeat`` runs. Models: every biped (its floating walk may end sooner, in an event: printed)
and a massless leg's single-support phase.
"""
import argparse
import copy
import ctypes
import time

import numpy as np

from zmpkit import runtime
from zmpkit.runtime import mujoco as zm
from zmpkit.runtime.mujoco.engine import warnings_kept
from zmpkit.runtime.mujoco.native import library

SENSED_CONTROL_DT = 1e-3  # s: the sensing walk's control period (a robot's 1 kHz loop)


def bare_per_step(name, steps, repeat, **export):
    """(the best wall time per mj_step over ``repeat`` runs of ``steps`` steps of ``name``'s floating
    export in C, from its keyframe, the motors holding the keyframe's gravity torques; whether
    MuJoCo warned, as when the robot fell and went unstable)."""
    import mujoco

    mj, data, _ = zm.compile_model(name, base="floating", **export)
    lib = library()
    best, warned = None, []
    with warnings_kept(warned):  # the held torques do not hold every model: MuJoCo may reset it (said below)
        for _ in range(repeat):
            mujoco.mj_resetDataKeyframe(mj, data, 0)
            mujoco.mj_forward(mj, data)
            data.ctrl[:] = [data.qfrc_bias[mj.jnt_dofadr[mj.actuator_trnid[a, 0]]] for a in range(mj.nu)]
            start = time.perf_counter()
            lib.zk_native_bare(mj._address, data._address, steps)
            wall = (time.perf_counter() - start) / steps
            best = wall if best is None else min(best, wall)
    return best, bool(warned)


def replay_per_step(name, steps, repeat, **options):
    """(the best wall time per step over ``repeat`` replays in C of ``name``'s floating walk of
    ``steps`` steps (None: its one phase) by mj_step, the same by the walk's own step (mj_step1, the
    contacts' bias restored, mj_step2: the walk's trajectory, which mj_step's leaves as the heel
    opens), the MuJoCo steps replayed): from the walk's start, each step under the ctrl the walk
    applied then, recorded from the Python loop's mj_step2 (or its mj_step: under MuJoCo's own contact
    the plant steps by mj_step)."""
    import mujoco

    real, whole, start, ctrl = (mujoco.mj_step1, mujoco.mj_step2), mujoco.mj_step, [], []

    def stepped(mj, data):  # MuJoCo's own step, under its default contact
        if not start:
            start.append((mj, copy.deepcopy(data)))
        ctrl.append(data.ctrl.copy())
        whole(mj, data)

    def begun(mj, data):  # the floating plant steps as mj_step1, its contacts' bias restored, mj_step2
        if not start:
            start.append((mj, copy.deepcopy(data)))
        real[0](mj, data)

    def recorded(mj, data):
        ctrl.append(data.ctrl.copy())
        real[1](mj, data)

    mujoco.mj_step1, mujoco.mj_step2, mujoco.mj_step = begun, recorded, stepped
    try:
        zm.simulate(name, base="floating", native=False, **({} if steps is None else dict(steps=steps)), **options)
    finally:
        mujoco.mj_step1, mujoco.mj_step2 = real
        mujoco.mj_step = whole
    mj, first = start[0]
    ctrl = np.ascontiguousarray(ctrl, float)
    best = [None, None]
    for _ in range(repeat):
        for restored in (0, 1):
            data = copy.deepcopy(first)
            begun = time.perf_counter()
            library().zk_native_replay(mj._address, data._address, ctrl.ctypes.data, len(ctrl), restored)
            wall = (time.perf_counter() - begun) / len(ctrl)
            best[restored] = wall if best[restored] is None else min(best[restored], wall)
    return (*best, len(ctrl))


def walk(name, native, steps, repeat, **options):
    """(the best loop wall time per sample, the best whole call's wall time, the last run, the best
    time per sample the native loop spent in mj_step: its steps timed in one more run, as timing them
    costs two clock reads a step)."""
    per_sample = whole = r = stepping = None
    run = lambda: zm.simulate(name, base="floating", native=native,  # noqa: E731
                              **({} if steps is None else dict(steps=steps)), **options)
    for _ in range(repeat):
        start = time.perf_counter()
        r = run()
        call = time.perf_counter() - start
        sample = r.summary["wall_time"] / len(r.t)
        per_sample = sample if per_sample is None else min(per_sample, sample)
        whole = call if whole is None else min(whole, call)
    if native:
        timing = ctypes.c_int.in_dll(library(), "zk_native_timing")
        timing.value = 1
        try:
            for _ in range(repeat):
                timed = run()
                inside = timed.options["mj_step_time"] / len(timed.t)
                stepping = inside if stepping is None else min(stepping, inside)
        finally:
            timing.value = 0
    return per_sample, whole, r, stepping


def ending(r):
    return "none" if r.event is None else f"{r.event[0]} at {r.event[1]:.3f} s"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20, help="biped steps of the native walk (default 20)")
    parser.add_argument("--python-steps", type=int, default=2, help="biped steps of the Python walk (default 2)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure, the best kept (default 3)")
    parser.add_argument("--contact", default=None, help="the export's contact, e.g. stiff (default: the export's)")
    parser.add_argument("--margin", type=float, default=None,
                        help="the sole margin [m] of every walk (default the walk's, 0; at 0 the stiff true-state "
                             "articulated_biped walk falls at its 4th step, at 1 mm it walks 20)")
    args = parser.parse_args(argv)
    export = {} if args.contact is None else dict(contact=args.contact)
    sole = {} if args.margin is None else dict(margin=args.margin)  # the walks', not the export's
    zm.simulate("articulated", base="floating")  # the native loop built and loaded before any timing
    print(f"{'model':18s} {'bare [us]':>9s} {'replay [us]':>11s} {'restored [us]':>13s} {'in walk [us]':>12s} "
          f"{'native [us]':>11s} {'sensed [us]':>11s} {'python [us]':>11s} {'native/bare':>11s} {'native/replay':>13s} "
          f"{'sensed/replay':>13s} {'native/restored':>15s} {'sensed/restored':>15s} {'native/in walk':>14s} "
          f"{'python/replay':>13s} {'loop [s]':>8s} {'call [s]':>8s}  native walk; sensed walk")
    for name in runtime.models():
        kind = (runtime.manifest()["models"][name]["rollout"] or {}).get("kind")
        if kind not in ("leg", "biped"):
            continue
        biped = kind == "biped"
        native, call, r, inside = walk(name, True, args.steps if biped else None, args.repeat, **export, **sole)
        python, _, _, _ = walk(name, False, args.python_steps if biped else None, 1, **export, **sole)
        substeps = r.options["substeps"]
        sensed, _, rs, _ = walk(name, True, args.steps if biped else None, args.repeat, sensors=zm.Sensors(),
                                control_dt=SENSED_CONTROL_DT, **export, **sole)
        sensed /= rs.options["substeps"]  # per MuJoCo step, as every other figure
        _, sensed_restored, sensed_replayed = replay_per_step(name, args.steps if biped else None, args.repeat,
                                                              sensors=zm.Sensors(), control_dt=SENSED_CONTROL_DT,
                                                              **export, **sole)  # the sensing walk's own steps
        bare, reset = bare_per_step(name, len(r.t) * substeps, args.repeat, **export)
        replay, restored, replayed = replay_per_step(name, args.steps if biped else None, args.repeat, **export,
                                                     **sole)
        assert replayed == len(r.t) * substeps, (replayed, len(r.t))  # the Python loop's walk is the native one's
        bare, replay, restored = bare * substeps, replay * substeps, restored * substeps
        print(f"{name:18s} {bare * 1e6:9.2f} {replay * 1e6:11.2f} {restored * 1e6:13.2f} {inside * 1e6:12.2f} "
              f"{native * 1e6:11.2f} {sensed * 1e6:11.2f} {python * 1e6:11.1f} {native / bare:11.2f} "
              f"{native / replay:13.2f} {sensed / replay:13.2f} {native / restored:15.2f} {sensed / sensed_restored:15.2f} "
              f"{native / inside:14.2f} {python / replay:13.1f} {r.summary['wall_time']:8.3f} "
              f"{call:8.3f}  {r.steps} steps, {len(r.t)} samples, event {ending(r)}"
              f"{'; the bare loop went unstable (MuJoCo reset it)' if reset else ''}; "
              f"{rs.steps} steps, {len(rs.t)} samples of {rs.options['substeps']} MuJoCo steps, event {ending(rs)}"
              f" ({sensed_replayed} MuJoCo steps replayed)")


if __name__ == "__main__":
    main()
