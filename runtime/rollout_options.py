"""The rollouts' options as the manifest declares them: a model's rollout table, its options
resolved (the manifest's default, or the model's gait) and checked through runtime.options, their
units, the record's column names, the event names, and the sample cap every run keeps."""
from __future__ import annotations

from functools import lru_cache

from . import _models, manifest, options as checks


def model_rollout(name):
    """(the manifest's entry of model ``name``, its rollout kind's table); an unknown model, or one
    without a compiled rollout, is one line naming those there are."""
    models = _models()
    if name not in models:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(sorted(models))}")
    entry = models[name]
    if entry["rollout"] is None:
        walking = sorted(n for n, e in models.items() if e["rollout"])
        raise ValueError(f"model {name!r} has no compiled rollout; models that run: {', '.join(walking)}")
    return entry, tables()["rollouts"][entry["rollout"]["kind"]]


@lru_cache(maxsize=None)
def tables():
    """The manifest's rollout tables, event names (by code) and sample cap, read once."""
    m = manifest()
    return {"rollouts": m["rollouts"], "events": [e["name"] for e in m["events"]], "max_samples": m["max_samples"],
            "event_docs": {e["name"]: e["doc"] for e in m["events"]}}


def event_names():
    """The rollouts' event names by code, from the manifest; code 0 ("none"): the walk completed."""
    return tuple(tables()["events"])


def option_table(name):
    """The options of ``name``'s rollout, as the manifest lists them (name, doc, kind, default...)."""
    return model_rollout(name)[1]["options"]


def unit(name, key):
    """The unit of option ``key`` of ``name``'s rollout as the manifest records it, or None (no unit,
    or not an option): for ``OPTION.PARAM``, an option of parameter overrides (``params.m``,
    ``controller_params.m_link``), the model's parameter's unit."""
    table = {o["name"]: o for o in option_table(name)}
    option, dot, parameter = key.partition(".")
    if dot and table.get(option, {}).get("kind") == "params":
        return {p["name"]: p["unit"] for p in manifest()["models"][name]["parameters"]}.get(parameter) or None
    return table[key]["unit"] or None if key in table else None


def record_names(name):
    """The names of the record columns of ``name``'s rollout, as the manifest lists them."""
    return [c["name"] for c in model_rollout(name)[1]["record"]]


def walk_options(name, **options):
    """Every option of ``name``'s rollout as used: the manifest's defaults (the model's gait, or
    the rollout's own) updated by ``options``, each checked against its range."""
    entry, table = model_rollout(name)
    gait = entry["gait"]
    n = len(entry["coordinates"])
    user = [o for o in table["options"] if not o["computed"]]
    known = {o["name"] for o in user}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ValueError(f"unknown option(s) {unknown} for {name}; options: {', '.join(sorted(known))}")
    # every option the gait would default and does not (none declared): all named at once, not one a run
    missing = [o["name"] for o in user if options.get(o["name"]) is None and o["default"] is None
               and o["name"] not in gait]
    if missing:
        raise ValueError(f"{name}: option{'s' if len(missing) > 1 else ''} {', '.join(map(repr, missing))} "
                         f"{'have' if len(missing) > 1 else 'has'} no default: give {'them' if len(missing) > 1 else 'it'}")
    values = {}
    # plain options first, then those whose default or bounds refer to another option
    refers = lambda o: any(isinstance(o[k], list) for k in ("default", "low", "high"))  # noqa: E731
    for opt in sorted(user, key=refers):
        key = opt["name"]
        if key in options and options[key] is not None:
            value = options[key]
        elif opt["default"] is not None:
            value = checks.bound(opt["default"], values)
        else:
            value = gait[key]
        values[key] = checks.check(opt, value, values, n)
    for a, b in table["behind"]:
        if values[a] >= values[b]:
            raise ValueError(f"option {a!r} ({values[a]}) must be less than option {b!r} ({values[b]})")
    if "margin" in values and values["heel"] + 2 * values["margin"] >= values["toe"]:
        raise ValueError(f"option 'margin' ({values['margin']}) leaves no sole: delta is kept in [heel + margin, "
                         f"toe - margin] = [{values['heel'] + values['margin']:g}, {values['toe'] - values['margin']:g}]")
    return {o["name"]: values[o["name"]] for o in user}


def samples(seconds, dt, what):
    """The samples of ``seconds`` at ``dt`` (t = 0, dt, ..., seconds), at most the manifest's
    max_samples, the cap every rollout keeps: ``what`` (the walk, an option) names a run past it."""
    count = seconds / dt + 1  # a float first: a tiny dt must not overflow int()
    if count > tables()["max_samples"]:
        raise ValueError(f"{what} needs {count:.3g} samples at dt = {dt:.3g} s, more than "
                         f"{tables()['max_samples']}: use a larger 'dt'")
    return int(round(seconds / dt)) + 1
