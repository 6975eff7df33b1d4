"""The table of generated functions: every declared system's :meth:`functions`, with what the
manifest says of the system. This is the only place that decides what is generated; the C,
the wrappers and the manifest all follow from it."""
from __future__ import annotations

from dataclasses import dataclass

from .. import model, models
from ..chain import mjcf_functions


@dataclass(frozen=True)
class ModelSpec:
    name: str
    coordinates: tuple  # (name, unit, limits, note, force)
    parameters: tuple  # (name, unit, value, note, bound)
    functions: tuple
    section: str
    rollout: str  # the kind of compiled rollout (codegen/layouts.py)
    gait: dict  # the walking defaults
    mjcf: dict  # the MuJoCo joint chain (derive/chain.py), or {"error": why there is none}


def model_spec(name):
    system = model(name)
    geometry = system.geometry
    coords = tuple((c.name, c.unit, c.limits, c.note, c.force or None) for c in geometry.coordinates)
    params = tuple((x.name, x.unit, x.value, x.note, x.bound) for x in geometry.parameters)
    chain_functions, mjcf = mjcf_functions(system)
    return ModelSpec(name, coords, params, system.functions() + tuple(chain_functions), geometry.section,
                     system.rollout, system.gait(), mjcf)


def all_specs(names=None):
    """The specs of the named models (default all), derived one at a time as iterated."""
    for n in names or models():
        if n not in models():
            raise ValueError(f"unknown model {n!r}; known models: {', '.join(models())}")
        yield model_spec(n)
