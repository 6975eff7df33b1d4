"""``runtime.robustness`` (this module is robustness_run, so that it does not shadow the function): the
robustness grid (:mod:`~zmpkit.runtime.robustness_grid`, issue 32) walked in MuJoCo, case by case
through the sweep engine (processes on this machine, or a Dask client), one row a case: steps
walked, the event, the centre of pressure against delta, the stance foot's pitch and the swing
foot's touchdown speed."""
from __future__ import annotations

import json
import math
from functools import lru_cache

import numpy as np

from . import manifest, options as checks
from .robustness_cases import axes as chosen_axes, case_options, nominal, one_factor_cases, random_cases
from .robustness_grid import AXES, N_RANDOM, STEPS
from .sweep_output import as_table
from .sweep_progress import progress_bar
from .sweep_run import on_dask, on_processes, worker_count

FIGURES = ("steps", "event", "t_end", "cop_error_rms", "cop_error_p99", "cop_error_max", "foot_pitch_max",
           "touchdown_speed_max", "note")  # a case's row after its label and axis values


def robustness(name, axes=None, n_random=N_RANDOM, seed=0, steps=STEPS, nominal_values=None, mjcf=None,
               controller="mass_aware", controller_step=None, workers=None, client=None, progress=None, chunk=None):
    """The robustness grid of ``name`` (a biped) walked in MuJoCo: the one-factor cases of ``axes``
    (default every axis; "nominal", then each axis at each end of its range), then ``n_random``
    combinations drawn with ``seed`` (:func:`~zmpkit.runtime.robustness_cases.random_cases`), each a
    walk of ``steps`` steps (:func:`~zmpkit.runtime.robustness_cases.case_options`: the floating
    plant, the native loop, the senses seeded by the case's index). ``nominal_values``: {axis: value}
    in place of the grid's nominals; ``mjcf``: (robot file, {"joints", "feet", "sensors"} by role)
    adds the ``plant`` axis (runtime.mujoco.attach); ``controller``: zmpkit's law (the walk's option of
    that name); ``controller_step``: a controller of your own
    (the driver's hook, e.g. benchmarks/lipm_baseline.py's, which runs in the Python loop). The cases
    run on ``workers`` processes (default every core; 1: this process) or, with ``client``, on a
    Dask cluster in tasks of ``chunk`` cases; ``progress`` as for runtime.sweep (a tqdm bar). Returns
    the table (a pandas DataFrame, without pandas a dict of numpy columns): ``case``, each axis's
    value, then :data:`FIGURES`."""
    if client is not None and workers is not None:
        raise ValueError("workers is for processes on this machine; with client, the cluster's workers run the grid")
    entry = manifest()["models"].get(name)
    if entry is None or not entry.get("mjcf") or entry["mjcf"].get("foot") is None:
        raise ValueError(f"model {name!r}: the robustness grid walks a biped in MuJoCo; the bipeds: "
                         + ", ".join(sorted(n for n, e in manifest()["models"].items()
                                            if e.get("mjcf") and e["mjcf"].get("foot") is not None)))
    steps = checks.whole("steps", steps, 1, 1000)
    controller = checks.choice("controller", controller, controllers(name))
    if mjcf is not None:
        mjcf = _mjcf_option(mjcf)
        _attached(name, *mjcf)  # the file checked here, once, before any case runs
    chosen = chosen_axes(axes, attached=mjcf is not None)
    base = nominal(nominal_values)
    cases = one_factor_cases(chosen, base) + random_cases(chosen, base, n_random, seed)
    runs = [dict(label=label, values=values, seed=i, steps=steps, mjcf=mjcf, controller=controller,
                 controller_step=controller_step)
            for i, (label, values) in enumerate(cases)]
    bar = progress_bar(progress, len(runs), "robustness")
    try:
        if client is not None:
            rows = on_dask(client, name, runs, chunk, bar, job=run_case)
        else:
            rows = on_processes(name, runs, worker_count(workers), bar, job=run_case)
    finally:
        if bar is not None:
            bar.close()
    columns = {"case": [label for label, _ in cases]}
    columns.update({axis.name: [_cell(values[axis.name]) for _, values in cases] for axis in AXES})
    columns.update({key: [row[key] for row in rows] for key in FIGURES})
    return as_table(columns)


def run_case(name, run):
    """One case's row (a worker's job): its walk (runtime.mujoco.simulate) summarized in FIGURES; a
    walk the driver refuses before its first sample (e.g. a start out of reach) is the row of event
    ``refused``, its one line in ``note``."""
    from .mujoco import simulate

    attached = None if run["mjcf"] is None else _attached(name, *run["mjcf"])
    options = case_options(name, run["values"], seed=run["seed"], steps=run["steps"], attached=attached,
                           controller=run["controller"])
    if run["controller_step"] is not None:
        options.update(controller_step=run["controller_step"], native=False)
    try:
        r = simulate(name, **options)
    except ValueError as error:
        note = " ".join(str(error).split())
        return {**dict.fromkeys(FIGURES, math.nan), "steps": 0, "event": "refused", "note": note}
    s = r.summary
    return {"steps": int(r.steps), "event": "none" if r.event is None else r.event[0], "t_end": float(r.t[-1]),
            "cop_error_rms": s["cop_error_rms"], "cop_error_p99": s["cop_error_p99"],
            "cop_error_max": s["cop_error_max"], "foot_pitch_max": s["foot_pitch_max"],
            "touchdown_speed_max": touchdown_speed_max(r), "note": ""}


def controllers(name):
    """zmpkit's laws for ``name``: the choices of its walk's option ``controller`` (the manifest's)."""
    from .walk import option_table
    return tuple(next(o["choices"] for o in option_table(name) if o["name"] == "controller"))


def touchdown_speeds(r):
    """The landing foot's vertical speed [m/s] at each touchdown of the MuJoCo walk ``r``: MuJoCo's
    swing ankle height (``swing_y``) differenced over the two samples before the one marked
    ``stepped`` (the sample whose step detected the touchdown, and the one before it)."""
    k = np.flatnonzero(r.stepped)
    k = k[k >= 2]
    return np.abs(r.swing_y[k - 1] - r.swing_y[k - 2]) / r.options["dt"]


def touchdown_speed_max(r):
    speeds = touchdown_speeds(r)
    speeds = speeds[np.isfinite(speeds)]
    return float(speeds.max()) if speeds.size else math.nan


def _mjcf_option(mjcf):
    """``mjcf`` = (file, names by role) checked as plain data (it is sent to the workers)."""
    if not (isinstance(mjcf, (tuple, list)) and len(mjcf) == 2 and isinstance(mjcf[1], dict)):
        raise ValueError(f"option 'mjcf' must be (robot file, {{'joints': ..., 'feet': ..., 'sensors': ...}}), "
                         f"got {mjcf!r}")
    return str(mjcf[0]), json.dumps(mjcf[1], sort_keys=True)


@lru_cache(maxsize=8)  # a worker attaches the file once
def _attached(name, path, names):
    from .mujoco.attach import attach
    return attach(path, name, **json.loads(names))


def _cell(value):
    return "" if value is None else value
