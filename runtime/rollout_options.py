"""The rollouts' options as the manifest declares them: a model's rollout table, its options
resolved (the compiled NAME_defaults and NAME_resolve, the one default resolver, read through the
binding) and checked through runtime.options, their units, the record's column names, the event
names, and the sample cap every run keeps."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import _zmpkit, manifest, model_entries, options as checks


def model_rollout(name):
    """(the manifest's entry of model ``name``, its rollout kind's table); an unknown model, or one
    without a compiled rollout, is one line naming those there are."""
    models = model_entries()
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
    """Every option of ``name``'s rollout as used: the defaults of the compiled NAME_defaults (the
    model's gait, or the rollout's own; :func:`defaults`) updated by ``options``, each checked against
    its range; an option that defaults to another's value times a factor (step_trigger: half the step
    length) is resolved by the compiled NAME_resolve from the values given."""
    entry, table = model_rollout(name)
    n = len(entry["coordinates"])
    user = [o for o in table["options"] if not o["computed"]]
    known = {o["name"] for o in user}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ValueError(f"unknown option(s) {unknown} for {name}; options: {', '.join(sorted(known))}")
    compiled = defaults(name)
    # every option with no default anywhere (a model with no Gait): all named at once, not one a run
    missing = [o["name"] for o in user if options.get(o["name"]) is None and not isinstance(o["default"], list)
               and compiled.get(o["name"], o["default"]) is None]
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
        elif isinstance(opt["default"], list):
            value = _resolved(name, key, values)
        else:
            value = compiled.get(key, opt["default"])  # an option that does not travel to C: its own default
        if value is None:
            raise ValueError(f"{name}: option {key!r} has no default: give it")
        values[key] = checks.check(opt, value, values, n)
    for a, b in table["behind"]:
        if values[a] >= values[b]:
            raise ValueError(f"option {a!r} ({values[a]}) must be less than option {b!r} ({values[b]})")
    if "margin" in values:  # every kind with a sole
        low, high = narrowed_sole(values)
        if not low < high:
            raise ValueError(f"option 'margin' ({values['margin']}) leaves no sole: delta is kept in [heel + margin, "
                             f"toe - margin] = [{low:g}, {high:g}]")
    limit = table["constants"].get("observer_max")
    if limit is not None and values["observer"] * values["dt"] > limit:  # a biped's observer
        raise ValueError(f"option 'observer' ({values['observer']:g} rad/s) must be at most observer_max / dt = "
                         f"{limit / values['dt']:g} rad/s at dt = {values['dt']:g} s")
    return {o["name"]: values[o["name"]] for o in user}


def narrowed_sole(opts):
    """(heel + margin, toe - margin) of walk options ``opts``: where the controller saturates delta and
    what a record counts as saturated (the C's zk_sole, for the records Python writes: MuJoCo's)."""
    return opts["heel"] + opts["margin"], opts["toe"] - opts["margin"]


@lru_cache(maxsize=None)
def compiled_defaults(name):
    """(p, opt) of the compiled NAME_defaults, the model's default parameters and packed options (read
    once; read-only)."""
    _, p, opt = _zmpkit.defaults(name)
    p.flags.writeable = opt.flags.writeable = False
    return p, opt


def defaults(name):
    """{option: default} of ``name``'s packed options, as the compiled NAME_defaults resolves them (the
    one default resolver: the option's own default, another option's value times a factor, or the
    model's gait), in the runtime's types (a choice by name, a count an int, a vector a list); None
    where the model's gait gives none (it must be given). The computed options aside."""
    entry, table = model_rollout(name)
    opt = compiled_defaults(name)[1]
    by_name = {o["name"]: o for o in table["options"]}
    out = {}
    for slot in entry["rollout"]["options"]:
        o, v = by_name[slot["name"]], opt[slot["offset"]:slot["offset"] + slot["size"]]
        if o["computed"]:
            continue
        if np.isnan(v).any():
            out[slot["name"]] = None
        elif o["choices"]:
            out[slot["name"]] = o["choices"][int(v[0])]
        elif o["kind"] == "count":
            out[slot["name"]] = int(v[0])
        else:
            out[slot["name"]] = v.tolist() if o["kind"] == "vector" else float(v[0])
    return out


def _resolved(name, key, values):
    """Option ``key``'s default, another option's value times a factor: NAME_resolve, in C, over the
    compiled defaults with ``values`` (checked so far) in place."""
    entry, table = model_rollout(name)
    opt = compiled_defaults(name)[1].copy()
    given = np.ones(len(opt))
    by_name = {o["name"]: o for o in table["options"]}
    for slot in entry["rollout"]["options"]:
        at = slice(slot["offset"], slot["offset"] + slot["size"])
        if slot["name"] == key:
            given[at] = 0
        elif slot["name"] in values:
            choices = by_name[slot["name"]]["choices"]
            opt[at] = choices.index(values[slot["name"]]) if choices else values[slot["name"]]
    slot = next(s for s in entry["rollout"]["options"] if s["name"] == key)
    out = _zmpkit.resolve(name, opt, given)[slot["offset"]:slot["offset"] + slot["size"]]
    return float(out[0]) if slot["size"] == 1 else out.tolist()


def samples(seconds, dt, what):
    """The samples of ``seconds`` at ``dt`` (t = 0, dt, ..., seconds), at most the manifest's
    max_samples, the cap every rollout keeps: ``what`` (the walk, an option) names a run past it."""
    count = seconds / dt + 1  # a float first: a tiny dt must not overflow int()
    if count > tables()["max_samples"]:
        raise ValueError(f"{what} needs {count:.3g} samples at dt = {dt:.3g} s, more than "
                         f"{tables()['max_samples']}: use a larger 'dt'")
    return int(round(seconds / dt)) + 1
