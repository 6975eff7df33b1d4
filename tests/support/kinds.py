"""The models of each kind of rollout ("leg", "biped", "point_mass"), as the manifest (the compiled
models) or the declarations (what zmpkit.derive derives) list them. A test that holds for every model
of a kind takes its models from here, so that a new model's file is all its tests need."""


def compiled(kind):
    """The compiled models whose rollout is of ``kind``, by name."""
    from zmpkit import runtime
    return sorted(name for name, entry in runtime.model_entries().items() if (entry["rollout"] or {}).get("kind") == kind)


def declared(kind):
    """The declared models whose derived system walks with a rollout of ``kind``, by name (each system
    is constructed, not derived: its results derive on first use)."""
    from zmpkit import derive
    return [name for name in derive.models() if derive.model(name).rollout == kind]
