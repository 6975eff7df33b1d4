"""Running a sweep: each run's row (:func:`run`), the runs on threads of this machine (the compiled
rollout releases the GIL) or as tasks over chunks of runs on a ``dask.distributed.Client``, the rows in
run order whatever the number of workers."""
from __future__ import annotations

import collections
import math
import os
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from functools import lru_cache

import numpy as np

from . import DEFAULT_MODEL, load, simulate
from .sweep_options import describe_values
from .sweep_output import as_table
from .sweep_plan import plan
from .sweep_progress import progress_bar
from .sweep_rows import COLUMNS, summarize


def sweep(name=DEFAULT_MODEL, grid=None, samples=None, n_samples=None, seed=0, workers=None, client=None,
          progress=None, chunk=None, **fixed):
    """Run ``simulate(name, **fixed, **point)`` for every point of ``grid`` (dict option -> values,
    product) crossed with ``n_samples`` seeded draws of ``samples`` (dict option -> (kind, *args),
    kind in :data:`~zmpkit.runtime.sweep_samples.DISTRIBUTIONS`). Returns a pandas DataFrame (a dict of numpy columns without
    pandas): the swept options, then :data:`~zmpkit.runtime.sweep_rows.COLUMNS` (see :func:`~zmpkit.runtime.sweep_rows.summarize`), one row per run.

    ``workers``: threads on this machine (default: every core); ``client``: a
    ``dask.distributed.Client`` that runs chunks of ``chunk`` runs as tasks instead;
    ``progress``: a tqdm bar (default: for sweeps of at least 500 runs, if tqdm is installed)."""
    if client is not None and workers is not None:
        raise ValueError("workers is for threads on this machine; with client, the cluster's workers run the sweep")
    _, runs = plan(name, grid, samples, n_samples, seed, progress=progress, **fixed)
    bar = progress_bar(progress, len(runs))
    try:
        if client is not None:
            rows = on_dask(client, name, runs, chunk, bar)
        else:
            rows = on_threads(name, runs, worker_count(workers), bar)
    finally:
        if bar is not None:
            bar.close()
    columns = runs.columns()
    columns.update({key: [row[key] for row in rows] for key in COLUMNS})
    return as_table(columns)


@lru_cache(maxsize=256)  # bounded: a sweep over params loads one model per distinct set
def _model(name, params):
    return load(name, **dict(params))


def run(name, options):
    """One run's row: ``simulate(name, **options)`` summarized by :func:`~zmpkit.runtime.sweep_rows.summarize`."""
    try:
        result = simulate(name, **options)
    except ValueError as exc:  # what only the rollout can tell, e.g. a start out of the leg's reach
        raise ValueError(f"run ({describe_values(options)}): {exc}") from None
    return summarize(result, _model(name, tuple(sorted(options.get("params", {}).items()))))


def run_chunk(name, runs, job=None):
    """The rows of a list of runs (a Dask task): ``job(name, options)`` of each, by default :func:`run`."""
    job = run if job is None else job
    return [job(name, options) for options in runs]


def worker_count(workers):
    """The threads a sweep runs on: ``workers`` checked (a whole number >= 1), or by default the
    cores this process may use (its affinity mask, a container's share), else the machine's, else 1."""
    if workers is None:
        return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
    return int(workers)


def on_threads(name, runs, workers, bar, job=None):
    """``job(name, options)`` (default :func:`run`) of each of ``runs``, the rows in their order: on
    this thread for one worker, else on at most ``workers`` threads with a bounded window of runs in
    flight; ``bar`` (or None) counts them."""
    return _on_pool(ThreadPoolExecutor, name, runs, workers, bar, job)


def on_processes(name, runs, workers, bar, job=None):
    """:func:`on_threads` on ``workers`` processes of this machine instead: for runs that hold the
    GIL or a process-wide state (a MuJoCo walk: its warning handler is MuJoCo's one global);
    ``job`` and the runs are pickled to the workers."""
    return _on_pool(ProcessPoolExecutor, name, runs, workers, bar, job)


def _on_pool(pool_class, name, runs, workers, bar, job):
    job = run if job is None else job
    if workers == 1:
        rows = []
        for options in runs:
            rows.append(job(name, options))
            if bar is not None:
                bar.update()
        return rows
    rows, pending = [], collections.deque()
    with pool_class(workers) as pool:
        try:  # a window of runs in flight, not a future per run: a plan's runs are made as they are run
            for options in runs:
                future = pool.submit(job, name, options)
                if bar is not None:
                    future.add_done_callback(lambda _: bar.update())
                pending.append(future)
                if len(pending) >= 4 * workers:
                    rows.append(pending.popleft().result())
            while pending:
                rows.append(pending.popleft().result())
            return rows
        except BaseException:
            for future in pending:
                future.cancel()
            raise


def on_dask(client, name, runs, chunk, bar, job=None):
    """The rows of ``runs`` in their order, run on the Dask ``client`` as tasks of ``chunk`` runs
    (:func:`run_chunk` of ``job``; by default about four tasks a cluster thread), cancelled if any fails;
    ``bar`` (or None) counts the runs as their tasks complete."""
    from distributed import as_completed

    if chunk is None:  # about four tasks a thread: balanced, few enough to keep the scheduler idle
        threads = max(1, sum(client.nthreads().values()))
        chunk = max(1, math.ceil(len(runs) / (4 * threads)))
    elif isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ValueError(f"chunk must be a whole number >= 1, got {chunk!r}")
    chunks = [runs[i:i + chunk] for i in range(0, len(runs), chunk)]
    jobs = [] if job is None else [[job] * len(chunks)]  # the default, run, is run_chunk's own
    futures = client.map(run_chunk, [name] * len(chunks), chunks, *jobs, pure=False)
    sizes = {future.key: len(runs) for future, runs in zip(futures, chunks)}
    try:
        if bar is not None:
            for future in as_completed(futures):
                bar.update(sizes[future.key])
        return [row for rows in client.gather(futures) for row in rows]
    finally:
        client.cancel(futures)
