"""The plant's events: what MuJoCo's contact measures of the feet, which no controller can compute.

The controller's side of a walk's end (not_finite, singular, out_of_range, fell of the record row
MuJoCo's sample fills; a leg's foot_lift, of its law's u) is the compiled event check's:
NAME_state_events, the part of the rollout's NAME_events that reads no plant reaction
(:meth:`zmpkit.runtime.controller.Controller.state_events`). What the rest of NAME_events reads of the
rollout's plant model (its ZMP leaving the sole, its friction cone, its swing foot below the ground)
MuJoCo measures at its contact instead: these checks, the plant's, in this one place, run first.
(MuJoCo's CoP crosses the sole's edge by 0.1 mm for a sample where its contact set flickers, the
foot flat: NAME_events' tip on it would end the walks that pitch < 1e-5 rad.)"""
from __future__ import annotations

from .settings import SLIP, TIP_PITCH


def plant_event(stance_load, foot_pitch, foot_slip, swing_load=0.0, swing_height=0.0, ground_tolerance=0.0):
    """The event MuJoCo's contact ends a sample with, or None: foot_lift (the stance sole carries
    nothing: ``stance_load``, its vertical force less the foot's weight, not positive), tip (the CoP
    left the sole, so the stance foot pitched past TIP_PITCH), slip (it slid further than SLIP since it
    was planted: ``foot_slip``), scuff (the swing sole carries load while its path, ``swing_height``
    above the ground, is above ``ground_tolerance``: a foot with no swing sole has no ``swing_load``)."""
    if stance_load <= 0:
        return "foot_lift"
    if abs(foot_pitch) > TIP_PITCH:
        return "tip"
    if abs(foot_slip) > SLIP:
        return "slip"
    if swing_load > 0 and swing_height > ground_tolerance:
        return "scuff"
    return None
