"""The compiled controller walking a model in MuJoCo: the loop its rollout kind runs."""
from __future__ import annotations

from .. import DEFAULT_MODEL
from .biped_loop import walk_biped
from .catalog import model_entry
from .engine import warnings_kept
from .leg_loop import single_support


def simulate(name=DEFAULT_MODEL, **options):
    """The compiled controller walking ``name`` in MuJoCo, the kind of loop decided by the manifest's
    rollout kind: a massless leg (kind ``leg``) one single-support phase (:func:`single_support`), a
    biped (kind ``biped``) its steps with landings and support exchange (:func:`walk_biped`).

    Options: those of :func:`zmpkit.runtime.simulate` for the model (checked the same way; ``dt`` is
    MuJoCo's timestep and the control period, default 0.25 ms; ``margin``'s one default and range
    are the manifest's) and the MJCF's settings (:func:`model`). Returns a :class:`zmpkit.runtime.walk.Rollout` with the columns
    of runtime.simulate plus ``cop`` (the centre of pressure from the ankle), ``foot_pitch``,
    ``foot_slip`` and ``contacts`` (the number of contact points); the summary adds the CoP error
    figures (:func:`cop_summary`)."""
    entry = model_entry(name)
    kind = entry["rollout"]["kind"] if entry["rollout"] else None
    loops = {"leg": single_support, "biped": walk_biped}
    if kind not in loops:
        raise ValueError(f"model {name!r}: the MuJoCo closed loop runs the walking models' controllers; "
                         f"{name} has none compiled")
    with warnings_kept([]) as warned:
        result = loops[kind](name, entry, warned, **options)
    return result
