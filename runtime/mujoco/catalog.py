"""The models MuJoCo takes: a model's manifest entry, and what its rollout kind says of it."""
from __future__ import annotations

from .. import model_entries


def model_entry(name):
    models = model_entries()  # read only: the cached manifest's models
    if name not in models:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(sorted(models))}")
    entry = models[name]
    if "error" in entry["mjcf"]:
        raise ValueError(f"model {name!r} has no MuJoCo export: {entry['mjcf']['error']}")
    return entry


def is_biped(entry):
    return entry["rollout"] is not None and entry["rollout"]["kind"] == "biped"


def walks(entry):
    """The model has a MuJoCo closed loop (:func:`simulate`), hence a declared start."""
    return entry["rollout"] is not None and entry["rollout"]["kind"] in ("leg", "biped")
