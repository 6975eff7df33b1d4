"""A run's figures and outcome: the summary of a walk, a biped's walk and a point-mass run, and the
one sentence every report of a run uses."""
from __future__ import annotations

import math

import numpy as np

from .rollout_options import tables


def outcome(r, explain=True):
    """A run's outcome in one sentence, the one every report of a run uses (the CLI's table for
    both engines, the walk figures' titles). A run that did what was asked says so: "walked the 20
    steps asked", "walked 1 single-support phase" (a massless leg in MuJoCo, whose options say
    ``single_support``: it has no swing leg to land), "ran the 20 s asked" (the point mass). One
    that ended early names its event (the manifest's name and words), its step and its time:
    "stopped in step 3 of 20 at t = 1.234 s: tip (the plant's actual ZMP left the sole ...)";
    ``explain=False`` leaves the event's words out (a figure's title)."""
    o = r.options
    if r.event is None:
        if "stepped" not in r.columns:
            return f"ran the {o['duration']:g} s asked"
        if o.get("single_support"):
            return "walked 1 single-support phase, as asked"
        return f"walked the {r.steps} step{'s' if r.steps != 1 else ''} asked"
    name, t = r.event
    if "stepped" not in r.columns:
        where = ""
    elif o.get("single_support"):
        where = " in its single-support phase"
    else:  # the step under way: one more than the landings so far
        where = f" in step {min(r.steps + 1, o['steps'])} of {o['steps']}"
    words = f" ({tables()['event_docs'][name]})" if explain else ""
    return f"stopped{where} at t = {t:.3f} s: {name}{words}"


def summarize_walk(r, wall):
    """The figures of a walk: steps, mean speed over the last 10 steps, RMS height error after the
    first step, the ZMP's range against the sole, the time saturated, the event, the wall time.
    A run that recorded no sample (a MuJoCo loop whose law, controller or state failed at once,
    after the start's own call passed; the compiled rollout records that sample) is refused in one
    line: it has no figures."""
    if not len(r.t):
        event = "" if r.event is None else f" ({r.event[0]} at t = {r.event[1]:g} s)"
        raise ValueError(f"rollout of {r.name} ended at its first sample{event}, before recording it: no figures")
    o = r.options
    idx = np.flatnonzero(r.stepped)
    if len(idx) >= 2:  # between the landings of the last (up to) 10 steps
        span = idx[-min(len(idx), 11):]
        speed = (r.x[span[-1]] - r.x[span[0]]) / (r.t[span[-1]] - r.t[span[0]])
        speed_steps = len(span) - 1
    else:  # over the whole run (speed_steps 0 says so)
        speed = (r.x[-1] - r.x[0]) / max(r.t[-1] - r.t[0], 1e-12)
        speed_steps = 0
    y = r.y[idx[0]:] if len(idx) else r.y  # after the first landing
    return {
        "steps": r.steps,
        "mean_speed": float(speed),
        "speed_steps": speed_steps,
        "v_ref": o["v_ref"],
        "rms_height_error": float(np.sqrt(np.mean((y - o["y_ref"]) ** 2))),
        "delta_min": float(r.delta.min()),
        "delta_max": float(r.delta.max()),
        "heel": o["heel"],
        "toe": o["toe"],
        "time_saturated": float(r.delta_saturated.mean()),
        "event": None if r.event is None else f"{r.event[0]} at t = {r.event[1]:.3f} s",
        "wall_time": wall,
    }


def summarize_point_mass(r, wall):
    """The figures of a point-mass run: where it ended, the law, the event, the wall time."""
    return {"final_x": float(r.x[-1]), "final_vx": float(r.vx[-1]), "final_y": float(r.y[-1]),
            "law": r.options["law"], "event": None if r.event is None else r.event[0], "wall_time": wall}


def summarize_biped(r, wall):
    """A walk's figures (:func:`summarize_walk`) and the plant's actual ZMP against the commanded
    delta: the maximum and RMS of zmp - delta, the actual ZMP's range, the largest friction use
    |f_x| / f_y over the samples whose sole carries load (f_y > 0: not a foot_lift's last; NaN if
    none does), the controller."""
    error = r.zmp - r.delta
    loaded = r.f_y > 0
    return {**summarize_walk(r, wall), "controller": r.options["controller"],
            "zmp_error_max": float(np.max(np.abs(error))), "zmp_error_rms": float(np.sqrt(np.mean(error ** 2))),
            "zmp_min": float(r.zmp.min()), "zmp_max": float(r.zmp.max()),
            "friction_used": float(np.max(np.abs(r.f_x[loaded]) / r.f_y[loaded])) if loaded.any() else math.nan}


SUMMARIES = {"leg": summarize_walk, "biped": summarize_biped, "point_mass": summarize_point_mass}
