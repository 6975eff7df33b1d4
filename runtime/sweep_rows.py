"""A sweep's row: one walk summarized in :data:`COLUMNS` (never its per-sample arrays), from the
record columns :data:`NEEDS` names."""
from __future__ import annotations

import math

import numpy as np

from .walk import event_names

NEEDS = ("t", "delta", "delta_saturated", "stepped", "tau", "q", "dq")  # record columns a row is made of
COLUMNS = ("event", "t_end", "steps", "speed_error", "rms_height_error", "zmp_error_max", "zmp_margin_min",
           "time_saturated")


def summarize(result, model):
    """One row of a walk: the event (event_names()[0], "none", if it walked every step), the time it ended, steps
    walked, mean speed minus v_ref, RMS height error, max |ZMP - delta| and the least margin of the
    ZMP to the sole's edges (heel, toe) where the ZMP is the plant's actual one where the rollout records
    it (a biped's ``zmp``: its friction included), else that of the torques applied (``model.zmp(q, dq,
    tau)``, eq 22), and the fraction of the time delta was saturated."""
    s, o = result.summary, result.options
    zmp = np.atleast_1d(result.zmp if "zmp" in result.columns else model.zmp(result.q, result.dq, result.tau))
    finite = np.isfinite(zmp) & np.isfinite(result.delta)  # a not_finite walk ends on a NaN sample
    zmp, delta = zmp[finite], result.delta[finite]
    return {
        "event": event_names()[0] if result.event is None else result.event[0],
        "t_end": float(result.t[-1]),
        "steps": int(result.steps),
        "speed_error": float(s["mean_speed"] - s["v_ref"]),
        "rms_height_error": float(s["rms_height_error"]),
        "zmp_error_max": float(np.max(np.abs(zmp - delta))) if len(zmp) else math.nan,
        "zmp_margin_min": float(np.min(np.minimum(zmp - o["heel"], o["toe"] - zmp))) if len(zmp) else math.nan,
        "time_saturated": float(s["time_saturated"]),
    }
