"""Closed-loop rollouts in compiled C: the walking legs of Section 4 and the point mass of Section 3.

One call runs a whole rollout (``NAME_rollout`` in ``generated/NAME_rollout.c``): for a leg, the
controller (NAME_control, eqs 29-30, the ZMP saturated to the sole) and the dynamics
(NAME_forward_dynamics) integrated by fixed-step RK4, the control held over each step. No Python
runs per step. Everything this module knows of a rollout (its options and their defaults and
ranges, its record columns, its events) it reads from the manifest.

The gait of a leg: the stance ankle stays put; once the trunk is ``step_trigger`` past it (moving
forward; by default half a step, a symmetric gait), the swing foot lands one step length ahead and
becomes the stance foot; the new stance leg's coordinates follow from the trunk position by inverse
kinematics (massless legs).

>>> from zmpkit import runtime
>>> r = runtime.simulate("articulated", steps=2)
>>> r.steps, r.event
(2, None)
>>> r.q.shape[1], r.summary["steps"]
(2, 2)
"""
from __future__ import annotations

import math
import threading
import time
from functools import lru_cache

import numpy as np

from . import _zmpkit, _models, load, manifest, options as checks


def _kind(name):
    models = _models()
    if name not in models:
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(sorted(models))}")
    entry = models[name]
    if entry["rollout"] is None:
        walking = sorted(n for n, e in models.items() if e["rollout"])
        raise ValueError(f"model {name!r} has no compiled rollout; models that run: {', '.join(walking)}")
    return entry, _tables()["rollouts"][entry["rollout"]["kind"]]


@lru_cache(maxsize=None)
def _tables():
    """The manifest's rollout tables, event names (by code) and sample cap, read once."""
    m = manifest()
    return {"rollouts": m["rollouts"], "events": [e["name"] for e in m["events"]], "max_samples": m["max_samples"],
            "event_docs": {e["name"]: e["doc"] for e in m["events"]}}


def event_names():
    """The rollouts' event names by code, from the manifest; code 0 ("none"): the walk completed."""
    return tuple(_tables()["events"])


def option_table(name):
    """The options of ``name``'s rollout, as the manifest lists them (name, doc, kind, default...)."""
    return _kind(name)[1]["options"]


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
    return [c["name"] for c in _kind(name)[1]["record"]]


def walk_options(name, **options):
    """Every option of ``name``'s rollout as used: the defaults of the compiled NAME_defaults (the
    model's gait, or the rollout's own; :func:`defaults`) updated by ``options``, each checked against
    its range; an option that defaults to another's value times a factor (step_trigger: half the step
    length) is resolved by the compiled NAME_resolve from the values given."""
    entry, table = _kind(name)
    n = len(entry["coordinates"])
    user = [o for o in table["options"] if not o["computed"]]
    known = {o["name"] for o in user}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ValueError(f"unknown option(s) {unknown} for {name}; options: {', '.join(sorted(known))}")
    compiled = defaults(name)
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
    if "margin" in values and values["heel"] + 2 * values["margin"] >= values["toe"]:
        raise ValueError(f"option 'margin' ({values['margin']}) leaves no sole: delta is kept in [heel + margin, "
                         f"toe - margin] = [{values['heel'] + values['margin']:g}, {values['toe'] - values['margin']:g}]")
    return {o["name"]: values[o["name"]] for o in user}


@lru_cache(maxsize=None)
def _compiled_defaults(name):
    """(p, opt) of the compiled NAME_defaults (read once; read-only)."""
    _, p, opt = _zmpkit.defaults(name)
    p.flags.writeable = opt.flags.writeable = False
    return p, opt


def defaults(name):
    """{option: default} of ``name``'s packed options, as the compiled NAME_defaults resolves them (the
    one default resolver: the option's own default, another option's value times a factor, or the
    model's gait), in the runtime's types (a choice by name, a count an int, a vector a list); None
    where the model's gait gives none (it must be given). The computed options aside."""
    entry, table = _kind(name)
    opt = _compiled_defaults(name)[1]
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
    entry, table = _kind(name)
    opt = _compiled_defaults(name)[1].copy()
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


def initial_state(model, opts, constants=None):
    """``model``'s start (q, dq) at the walk options ``opts`` (:func:`walk_options`): the compiled
    NAME_initial_state, the rollout's own solver (a leg's stance from ``q_guess`` by Newton's method
    to a tenth of the rollout's tolerance; a biped's single support with the swing foot at rest a
    step behind, as at every landing). A start out of reach is a ValueError naming the options; a
    leg's stance is also checked within its coordinates' limits and able to hold y_ref. (``constants``,
    the manifest's Newton constants, are the compiled solver's own: unused.)"""
    del constants
    entry, table = _kind(model.name)
    kind, n = entry["rollout"]["kind"], len(entry["coordinates"])
    opt = pack(table, entry["rollout"], {**opts, **_computed(kind, model, opts, table["constants"])})
    code, s = _zmpkit.initial_state(model.name, model.p, opt)
    if code and kind == "biped":
        raise ValueError(f"options 'x0', 'y0', 'q_guess': {event_names()[code]}: no posture from q_guess "
                         f"{tuple(opts['q_guess'])} puts the trunk at ({opts['x0']}, {opts['y0']}) with the "
                         f"swing foot a step behind")
    if code:
        raise ValueError(f"options 'x0', 'y0': no stance from 'q_guess' {tuple(opts['q_guess'])} puts the trunk at "
                         f"({opts['x0']}, {opts['y0']}): out of the reach of the leg with {model.parameter_text}, "
                         "or q_guess is singular")
    q, dq = s[:n], s[n:]
    if kind == "leg":
        _check_within_limits(model, q, "options 'x0', 'y0'", (opts["x0"], opts["y0"]))
        held_opts = {**opts, "x0": 0.0, "y0": opts["y_ref"], "vx0": 0.0, "vy0": 0.0, "q_guess": list(q)}
        code, held = _zmpkit.initial_state(model.name, model.p, pack(table, entry["rollout"], {
            **held_opts, **_computed(kind, model, held_opts, table["constants"])}))
        if code:
            raise ValueError(f"option 'y_ref' = {opts['y_ref']:g} m: the leg cannot hold the trunk that high above "
                             f"the ankle with {model.parameter_text} (out of its reach)")
        _check_within_limits(model, held[:n], "option 'y_ref'", (0.0, opts["y_ref"]))
    return q, dq


def _check_within_limits(model, q, what, trunk):
    """The posture q (trunk at ``trunk``) keeps every coordinate inside its declared limits."""
    for value, (name, (lo, hi)) in zip(q, model.limits.items()):
        if not lo <= value <= hi:
            raise ValueError(f"{what}: the trunk at ({trunk[0]:g}, {trunk[1]:g}) needs {name} = {value:.4g}, "
                             f"outside its range [{lo:g}, {hi:g}]")


def _computed(kind, model, opts, constants):
    """The computed options: the controller's parameters, the plant's (``model``'s) with a biped's
    controller_params on top. (The initial state is solved in C, by NAME_initial_state.)"""
    del kind, constants  # every kind alike
    own = opts.get("controller_params")
    return {"p_ctl": load(model.name, **{**opts["params"], **own}).p if own else model.p}


def horizon(table, opts):
    """Rows to allocate: a walk gets three times its nominal duration plus 2 s, at most 600 s (then
    it ends in timeout); the point mass its duration."""
    rule = table["horizon"]
    if rule["rule"] == "walk":
        nominal = opts["steps"] * opts["step_length"] / opts["v_ref"]
        if nominal > rule["cap"]:
            raise ValueError(f"option 'steps' = {opts['steps']} needs {nominal:.4g} s of walking at step_length "
                             f"{opts['step_length']:g} m and v_ref {opts['v_ref']:g} m/s, more than the "
                             f"{rule['cap']:g} s a walk may take: fewer steps, or a faster or longer step")
        seconds, what = min(rule["factor"] * nominal + rule["margin"], rule["cap"]), "the walk"
    else:
        seconds, what = opts["duration"], f"option 'duration' = {opts['duration']:g} s"
    return samples(seconds, opts["dt"], what)


def samples(seconds, dt, what):
    """The samples of ``seconds`` at ``dt`` (t = 0, dt, ..., seconds), at most the manifest's
    max_samples, the cap every rollout keeps: ``what`` (the walk, an option) names a run past it."""
    count = seconds / dt + 1  # a float first: a tiny dt must not overflow int()
    if count > _tables()["max_samples"]:
        raise ValueError(f"{what} needs {count:.3g} samples at dt = {dt:.3g} s, more than "
                         f"{_tables()['max_samples']}: use a larger 'dt'")
    return int(round(seconds / dt)) + 1


def pack(table, layout, values):
    """The opt vector of a rollout, laid out as the manifest says."""
    opt = np.zeros(layout["n_opt"])
    by_name = {o["name"]: o for o in table["options"]}
    for slot in layout["options"]:
        value = values[slot["name"]]
        choices = by_name[slot["name"]]["choices"]
        opt[slot["offset"]:slot["offset"] + slot["size"]] = choices.index(value) if choices else value
    return opt


class Rollout:
    """A rollout's samples, one attribute per record column (``r.t``, ``r.x``, ``r.tau`` ...: a
    column of size n is an (N, n) array), with ``name``, ``event`` ((name, t) or None),
    ``options`` (every option as used), ``summary`` and, for a walk, ``steps``."""

    def __init__(self, name, columns, event, options):
        self.name, self.columns, self.event, self.options = name, columns, event, options
        self.summary = {}

    def __getattr__(self, key):
        columns = self.__dict__.get("columns", {})
        if key in columns:
            return columns[key]
        raise AttributeError(f"rollout of {self.__dict__.get('name')} has no {key!r}; columns: {', '.join(columns)}")

    @property
    def steps(self):
        return int(self.stepped.sum()) if "stepped" in self.columns else 0

    @property
    def step_times(self):
        return self.t[self.stepped]

    def finite_part(self):
        """This rollout up to its last sample whose every column is finite (a not_finite run's
        tail dropped), for drawing."""
        rows = np.ones(len(self.t), dtype=bool)
        for values in self.columns.values():
            finite = np.isfinite(values) if values.ndim == 1 else np.isfinite(values).all(axis=1)
            rows &= finite
        keep = len(rows) if rows.all() else int(np.argmin(rows))
        part = Rollout(self.name, {k: v[:keep] for k, v in self.columns.items()}, self.event, self.options)
        part.summary = self.summary
        return part


def _columns(table, layout, rec):
    """The record's columns by name: a column declared of size 1 is 1-D, of size n is (N, n)."""
    declared = {c["name"]: c for c in table["record"]}
    out = {}
    for slot in layout["record"]:
        block = rec[:, slot["offset"]:slot["offset"] + slot["size"]]
        column = declared[slot["name"]]
        block = block[:, 0] if column["size"] == 1 else block
        out[slot["name"]] = block.astype(bool) if column["kind"] == "bool" else block
    return out


def simulate(name="articulated", **options):
    """Run ``name``'s compiled rollout (a walk for a leg, Sections 2-3 for the point mass) with
    ``options`` (see the README's tables, or :func:`option_table`). Returns a :class:`Rollout`
    whose ``summary`` has the figures of the run."""
    entry, table = _kind(name)
    opts = walk_options(name, **options)
    model = load(name, **opts["params"])
    if entry["rollout"]["kind"] == "leg":  # a leg's start checked first: the options named in one line
        initial_state(model, opts)
    values = {**opts, **_computed(entry["rollout"]["kind"], model, opts, table["constants"])}
    layout = entry["rollout"]
    rec = np.empty((horizon(table, opts), layout["width"]))
    start = time.perf_counter()
    # Ctrl-C reaches a rollout only in the main thread (where Python takes signals); a sweep's worker
    # threads finish their rollout and the main thread stops the sweep
    interruptible = threading.current_thread() is threading.main_thread()
    code, rows = _zmpkit.rollout(name, model.p, pack(table, layout, values), rec, interruptible)
    wall = time.perf_counter() - start
    rec = rec[:rows]
    events = _tables()["events"]
    if rows == 0:  # the rollout could not begin: the compiled initial stance (a biped's) is out of reach
        raise ValueError(f"options 'x0', 'y0', 'q_guess': {events[code]}: no posture from q_guess "
                         f"{tuple(opts['q_guess'])} puts the trunk at ({opts['x0']}, {opts['y0']}) with the "
                         f"swing foot a step behind")
    event = None if code == 0 else (events[code], float(rec[-1, 0]))
    result = Rollout(name, _columns(table, layout, rec), event, opts)
    result.summary = SUMMARIES[layout["kind"]](result, wall)
    return result


def outcome(r, explain=True):
    """A run's outcome in one sentence, the one every report of a run uses (the CLI's table for
    both engines, the walk figures' titles). A run that did what was asked says so: "walked the 20
    steps asked", "walked 1 single-support phase" (a massless leg in MuJoCo, whose options say
    ``single_support``: it has no swing leg to land), "ran the 20 s asked" (the point mass). One
    that ended early names its event (the manifest's name and words), its step and its time:
    "stopped in step 3 of 20 at t = 1.234 s: tip (the plant's actual ZMP left the sole ...)";
    ``explain=False`` leaves the event's words out (a figure's title)."""
    o = r.options
    if r.event is None:
        if "stepped" not in r.columns:
            return f"ran the {o['duration']:g} s asked"
        if o.get("single_support"):
            return "walked 1 single-support phase, as asked"
        return f"walked the {r.steps} step{'s' if r.steps != 1 else ''} asked"
    name, t = r.event
    if "stepped" not in r.columns:
        where = ""
    elif o.get("single_support"):
        where = " in its single-support phase"
    else:  # the step under way: one more than the landings so far
        where = f" in step {min(r.steps + 1, o['steps'])} of {o['steps']}"
    words = f" ({_tables()['event_docs'][name]})" if explain else ""
    return f"stopped{where} at t = {t:.3f} s: {name}{words}"


def summarize_walk(r, wall):
    """The figures of a walk: steps, mean speed over the last 10 steps, RMS height error after the
    first step, the ZMP's range against the sole, the time saturated, the event, the wall time.
    A run that recorded no sample (a MuJoCo loop whose law, controller or state failed at once,
    after the start's own call passed; the compiled rollout records that sample) is refused in one
    line: it has no figures."""
    if not len(r.t):
        event = "" if r.event is None else f" ({r.event[0]} at t = {r.event[1]:g} s)"
        raise ValueError(f"rollout of {r.name} ended at its first sample{event}, before recording it: no figures")
    o = r.options
    idx = np.flatnonzero(r.stepped)
    if len(idx) >= 2:  # between the landings of the last (up to) 10 steps
        span = idx[-min(len(idx), 11):]
        speed = (r.x[span[-1]] - r.x[span[0]]) / (r.t[span[-1]] - r.t[span[0]])
        speed_steps = len(span) - 1
    else:  # over the whole run (speed_steps 0 says so)
        speed = (r.x[-1] - r.x[0]) / max(r.t[-1] - r.t[0], 1e-12)
        speed_steps = 0
    y = r.y[idx[0]:] if len(idx) else r.y  # after the first landing
    return {
        "steps": r.steps,
        "mean_speed": float(speed),
        "speed_steps": speed_steps,
        "v_ref": o["v_ref"],
        "rms_height_error": float(np.sqrt(np.mean((y - o["y_ref"]) ** 2))),
        "delta_min": float(r.delta.min()),
        "delta_max": float(r.delta.max()),
        "heel": o["heel"],
        "toe": o["toe"],
        "time_saturated": float(r.delta_saturated.mean()),
        "event": None if r.event is None else f"{r.event[0]} at t = {r.event[1]:.3f} s",
        "wall_time": wall,
    }


def summarize_point_mass(r, wall):
    """The figures of a point-mass run: where it ended, the law, the event, the wall time."""
    return {"final_x": float(r.x[-1]), "final_vx": float(r.vx[-1]), "final_y": float(r.y[-1]),
            "law": r.options["law"], "event": None if r.event is None else r.event[0], "wall_time": wall}


def summarize_biped(r, wall):
    """A walk's figures (:func:`summarize_walk`) and the plant's actual ZMP against the commanded
    delta: the maximum and RMS of zmp - delta, the actual ZMP's range, the largest friction use
    |f_x| / f_y over the samples whose sole carries load (f_y > 0: not a foot_lift's last; NaN if
    none does), the controller."""
    error = r.zmp - r.delta
    loaded = r.f_y > 0
    return {**summarize_walk(r, wall), "controller": r.options["controller"],
            "zmp_error_max": float(np.max(np.abs(error))), "zmp_error_rms": float(np.sqrt(np.mean(error ** 2))),
            "zmp_min": float(r.zmp.min()), "zmp_max": float(r.zmp.max()),
            "friction_used": float(np.max(np.abs(r.f_x[loaded]) / r.f_y[loaded])) if loaded.any() else math.nan}


SUMMARIES = {"leg": summarize_walk, "biped": summarize_biped, "point_mass": summarize_point_mass}


def ramp_point_mass(x0=0.0, v0=0.0, delta_lo=-0.05, delta_hi=0.05, T=1.0, y=None, g=None, dt=1e-3):
    """Section 2 / Figure 3: the point mass at constant height whose ZMP moves from delta_lo to
    delta_hi at constant velocity, xdd = g (x - delta(t)) / y (eq 8), by RK4. Returns (t, x, delta).
    y and g default to the declared point mass's (its gait's h_ref and its parameter g, from the manifest).
    Every argument is checked by :mod:`zmpkit.runtime.options` (T, y, g, dt > 0, dt <= T, at most the
    rollouts' sample cap), so a bad one is one line naming it, never a ZeroDivisionError."""
    y = _models()["point_mass"]["gait"]["h_ref"] if y is None else y
    g = load("point_mass").parameters["g"] if g is None else g
    x0, v0, delta_lo, delta_hi = (checks.number(k, v) for k, v in
                                  (("x0", x0), ("v0", v0), ("delta_lo", delta_lo), ("delta_hi", delta_hi)))
    T, y, g = (checks.number(k, v, 0.0, strict=True) for k, v in (("T", T), ("y", y), ("g", g)))
    dt = checks.number("dt", dt, 0.0, T, strict=True)
    n = samples(T, dt, "ramp_point_mass")
    t = np.arange(n) * dt
    ramp = lambda s: delta_lo + (delta_hi - delta_lo) / T * s  # noqa: E731
    f = lambda s, z: np.array([z[1], g * (z[0] - ramp(s)) / y])  # noqa: E731
    z = np.array([x0, v0], dtype=float)
    xs = np.empty(n)
    for k in range(n):
        xs[k] = z[0]
        s = t[k]
        k1 = f(s, z)
        k2 = f(s + dt / 2, z + dt / 2 * k1)
        k3 = f(s + dt / 2, z + dt / 2 * k2)
        k4 = f(s + dt, z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return t, xs, ramp(t)
