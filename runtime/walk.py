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

The options (:mod:`zmpkit.runtime.rollout_options`), the summaries and outcome
(:mod:`zmpkit.runtime.summaries`) and Section 2's ramp (:mod:`zmpkit.runtime.ramp`) are modules of
their own; their names are importable from here as well.

>>> from zmpkit import runtime
>>> r = runtime.simulate("articulated", steps=2)
>>> r.steps, r.event
(2, None)
>>> r.q.shape[1], r.summary["steps"]
(2, 2)
"""
from __future__ import annotations

import threading
import time

import numpy as np

from . import DEFAULT_MODEL, _zmpkit, load
from .ramp import ramp_point_mass
from .rollout_options import (defaults, event_names, model_rollout, option_table, record_names, samples, tables,
                              unit, walk_options)
from .summaries import SUMMARIES, outcome, summarize_biped, summarize_point_mass, summarize_walk


def initial_state(model, opts, constants=None):
    """``model``'s start (q, dq) at the walk options ``opts`` (:func:`walk_options`): the compiled
    NAME_initial_state, the rollout's own solver (a leg's stance from ``q_guess`` by Newton's method
    to a tenth of the rollout's tolerance; a biped's single support with the swing foot at rest a
    step behind, as at every landing). A start out of reach is a ValueError naming the options; a
    leg's stance is also checked within its coordinates' limits and able to hold y_ref. (``constants``,
    the manifest's Newton constants, are the compiled solver's own: unused.)"""
    del constants
    entry, table = model_rollout(model.name)
    kind, n = entry["rollout"]["kind"], len(entry["coordinates"])
    opt = pack(table, entry["rollout"], {**opts, **computed_options(kind, model, opts, table["constants"])})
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
        check_within_limits(model, q, "options 'x0', 'y0'", (opts["x0"], opts["y0"]))
        held_opts = {**opts, "x0": 0.0, "y0": opts["y_ref"], "vx0": 0.0, "vy0": 0.0, "q_guess": list(q)}
        code, held = _zmpkit.initial_state(model.name, model.p, pack(table, entry["rollout"], {
            **held_opts, **computed_options(kind, model, held_opts, table["constants"])}))
        if code:
            raise ValueError(f"option 'y_ref' = {opts['y_ref']:g} m: the leg cannot hold the trunk that high above "
                             f"the ankle with {model.parameter_text} (out of its reach)")
        check_within_limits(model, held[:n], "option 'y_ref'", (0.0, opts["y_ref"]))
    return q, dq


def check_within_limits(model, q, what, trunk):
    """The posture q (trunk at ``trunk``) keeps every coordinate inside its declared limits."""
    for value, (name, (lo, hi)) in zip(q, model.limits.items()):
        if not lo <= value <= hi:
            raise ValueError(f"{what}: the trunk at ({trunk[0]:g}, {trunk[1]:g}) needs {name} = {value:.4g}, "
                             f"outside its range [{lo:g}, {hi:g}]")


def computed_options(kind, model, opts, constants):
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


def simulate(name=DEFAULT_MODEL, **options):
    """Run ``name``'s compiled rollout (a walk for a leg, Sections 2-3 for the point mass) with
    ``options`` (see the README's tables, or :func:`option_table`). Returns a :class:`Rollout`
    whose ``summary`` has the figures of the run."""
    entry, table = model_rollout(name)
    opts = walk_options(name, **options)
    model = load(name, **opts["params"])
    initial_state(model, opts)  # the start first (the rollout's own solver): one out of reach named in one line
    values = {**opts, **computed_options(entry["rollout"]["kind"], model, opts, table["constants"])}
    layout = entry["rollout"]
    rec = np.empty((horizon(table, opts), layout["width"]))
    start = time.perf_counter()
    # Ctrl-C reaches a rollout only in the main thread (where Python takes signals); a sweep's worker
    # threads finish their rollout and the main thread stops the sweep
    interruptible = threading.current_thread() is threading.main_thread()
    code, rows = _zmpkit.rollout(name, model.p, pack(table, layout, values), rec, interruptible)
    wall = time.perf_counter() - start
    rec = rec[:rows]
    events = tables()["events"]
    if rows == 0:  # the rollout could not begin (its start, which initial_state has checked)
        raise ValueError(f"rollout of {name} could not begin: {events[code]}")
    event = None if code == 0 else (events[code], float(rec[-1, 0]))
    result = Rollout(name, _columns(table, layout, rec), event, opts)
    result.summary = SUMMARIES[layout["kind"]](result, wall)
    return result


__all__ = ["simulate", "Rollout", "horizon", "pack", "samples", "initial_state", "defaults",
           "computed_options", "check_within_limits", "model_rollout", "tables", "event_names", "option_table",
           "unit", "record_names", "walk_options", "outcome", "SUMMARIES", "summarize_walk", "summarize_biped",
           "summarize_point_mass", "ramp_point_mass"]
