"""Gait maps: :func:`runtime.simulate <zmpkit.runtime.simulate>` over a grid of options and/or
seeded random samples, one summary row per rollout (never the per-sample arrays).

A sweepable option is any option of ``simulate`` or ``OVERRIDES.NAME`` for one model parameter of an
option of parameter overrides (kind ``params`` in the manifest): ``params.m`` for the model's (a
biped's plant), ``controller_params.m_link`` for a biped's controller, so a plant/controller mismatch
is one more option. The grid is the product of its options' values; ``n_samples`` random draws of
``samples`` (seeded, the same draws at every grid point) are crossed with it.

Runs go to threads on this machine (the compiled rollout releases the GIL) or, with ``client``,
to a ``dask.distributed.Client`` as tasks over chunks of runs. Rows come back in run order, so
the table is the same whatever the number of workers and equal to serial ``simulate`` calls.

The module is ``sweeps`` (plural) so that it does not shadow the function ``runtime.sweep``. It owns
no code: it hands on the public names of the modules of one job each that do the work, so that
``from zmpkit.runtime.sweeps import NAME`` reaches every one of them:

- :mod:`~zmpkit.runtime.sweep_plan`: the runs counted before any value is made, then made from their index;
- :mod:`~zmpkit.runtime.sweep_samples`: the seeded random draws;
- :mod:`~zmpkit.runtime.sweep_options`: what may be swept, each run's options folded and checked;
- :mod:`~zmpkit.runtime.sweep_run`: the runs on threads or Dask (:func:`~zmpkit.runtime.sweep_run.sweep`);
- :mod:`~zmpkit.runtime.sweep_progress`: the progress bar;
- :mod:`~zmpkit.runtime.sweep_rows`: one walk summarized in a row;
- :mod:`~zmpkit.runtime.sweep_output`: the table, its CSV and its text;
- :mod:`~zmpkit.runtime.sweep_command`: the ``zmpkit sweep`` command;
- :mod:`~zmpkit.runtime.sweep_plot`: the feasibility map (matplotlib, imported only when plotting).
"""
from __future__ import annotations

from .sweep_command import add_arguments, command, parse_assignment, parse_grid, parse_sample
from .sweep_options import (check_overrides, default_gait, describe_values, fold_options, override_options,
                            plain_scalar, simulate_options, sweepable)
from .sweep_output import as_table, text_table, write_csv
from .sweep_plan import MAX_RUNS, Column, Lazy, Linspace, Plan, plan
from .sweep_progress import PROGRESS_FROM, progress_bar
from .sweep_rows import COLUMNS, NEEDS, summarize
from .sweep_run import on_dask, on_processes, on_threads, run, run_chunk, sweep, worker_count
from .sweep_samples import DISTRIBUTIONS, draw, sample_count, seeded_draws

__all__ = ["COLUMNS", "Column", "DISTRIBUTIONS", "Lazy", "Linspace", "MAX_RUNS", "NEEDS", "PROGRESS_FROM", "Plan",
           "add_arguments", "as_table", "check_overrides", "command", "default_gait", "describe_values", "draw",
           "fold_options", "on_dask", "on_processes", "on_threads", "override_options", "parse_assignment", "parse_grid",
           "parse_sample", "plain_scalar", "plan", "progress_bar", "run", "run_chunk", "sample_count",
           "seeded_draws", "simulate_options", "summarize", "sweep", "sweepable", "text_table", "worker_count",
           "write_csv"]
