"""The models MuJoCo takes: a model's manifest entry, and what its data says of it."""
from __future__ import annotations

from .. import model_entries

STATE_INPUTS = ["q", "dq", "t"]  # the ports of a controller step that reads the joints' state, as the bridge does


def model_entry(name):
    models = model_entries()  # read only: the cached manifest's models
    if name not in models:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(sorted(models))}")
    entry = models[name]
    if "error" in entry["mjcf"]:
        raise ValueError(f"model {name!r} has no MuJoCo export: {entry['mjcf']['error']}")
    return entry


def has_swing_foot(entry):
    """The MJCF hangs a swing foot at the chain's end (the manifest's ``mjcf.foot``, the declared body
    centred there): the walk lands on it and exchanges support (its rollout has a swing chain)."""
    return entry["mjcf"].get("foot") is not None




def walks(entry):
    """The model has a MuJoCo closed loop (:func:`simulate`), hence a declared start: a compiled
    controller step whose inputs are the state the bridge reads."""
    controller = (entry["rollout"] or {}).get("controller")
    return controller is not None and [port["name"] for port in controller["inputs"]] == STATE_INPUTS
