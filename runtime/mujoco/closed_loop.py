"""The compiled controller walking a model in MuJoCo: the one driver, for every model that walks."""
from __future__ import annotations

from .. import DEFAULT_MODEL
from .catalog import model_entry, walks
from .driver import walk_in_mujoco
from .engine import warnings_kept


def simulate(name=DEFAULT_MODEL, **options):
    """The compiled controller walking ``name`` in MuJoCo (:func:`walk_in_mujoco`): a model with a
    swing foot its steps, with landings and support exchange; one without (a massless leg) one
    single-support phase.

    Options: those of :func:`zmpkit.runtime.simulate` for the model (checked the same way; ``dt`` is
    the control period, default ``substeps`` MuJoCo steps of 0.25 ms; ``margin``'s one default and
    range are the manifest's), the MJCF's settings (:func:`model`) and ``base``, the plant:
    "floating" (default: the robot, one free planar tree, support passed through contact) or
    "stance" (the stance-rooted tree, rerooted at each landing: the model-exact plant;
    runtime/mujoco/plants.py). The senses stay opt-in: without ``sensors`` (default None) the
    controller reads the plant's true state at every ``dt`` (default MuJoCo's step, TIMESTEP) unless
    ``control_dt`` is given; ``sensors=Sensors()`` are the robot's encoders, IMU and force sensors,
    read at 1 kHz unless ``control_dt`` (or ``dt``) is given, the controller's observer on
    (docs/ROBOT.md, docs/ROBUST.md). Returns a
    :class:`zmpkit.runtime.walk.Rollout` with the columns of runtime.simulate plus ``cop`` (the centre
    of pressure from the ankle), ``foot_pitch``, ``foot_slip``, ``contacts`` (the number of contact
    points), ``stance`` (0 the left foot, 1 the right) and ``trunk_pitch``, and with a swing foot
    ``landing``; the summary adds the CoP error figures
    (:func:`cop_summary`)."""
    entry = model_entry(name)
    if not walks(entry):
        raise ValueError(f"model {name!r}: the MuJoCo closed loop runs the walking models' controllers; "
                         f"{name} has none compiled")
    with warnings_kept([]) as warned:
        result = walk_in_mujoco(name, entry, warned, **options)
    return result
