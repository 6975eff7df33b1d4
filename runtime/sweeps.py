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

The module is ``sweeps`` (plural) so that it does not shadow the function ``runtime.sweep``.
"""
from __future__ import annotations

import collections
import csv
import itertools
import math
import os
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import DEFAULT_MODEL, load, manifest, simulate
from . import options as checks
from .walk import event_names, option_table, walk_options

# kind -> (number of arguments, what they are): each sample spec is (kind, *arguments)
DISTRIBUTIONS = {
    "uniform": (2, "LO, HI with LO < HI"),
    "loguniform": (2, "LO, HI with 0 < LO < HI"),
    "normal": (2, "MEAN, SIGMA with SIGMA > 0"),
    "integers": (2, "LO, HI whole numbers with LO < HI (HI excluded)"),
    "choice": (1, "a non-empty list of values"),
}
NEEDS = ("t", "delta", "delta_saturated", "stepped", "tau", "q", "dq")  # record columns a row is made of
COLUMNS = ("event", "t_end", "steps", "speed_error", "rms_height_error", "zmp_error_max", "zmp_margin_min",
           "time_saturated")
MAX_RUNS = 10_000_000  # each run's options and row take ~0.5 kB: 10^7 runs are ~5 GB, refuse more
PROGRESS_FROM = 500  # runs from which a progress bar is shown when ``progress`` is None


def sweep(name=DEFAULT_MODEL, grid=None, samples=None, n_samples=None, seed=0, workers=None, client=None,
          progress=None, chunk=None, **fixed):
    """Run ``simulate(name, **fixed, **point)`` for every point of ``grid`` (dict option -> values,
    product) crossed with ``n_samples`` seeded draws of ``samples`` (dict option -> (kind, *args),
    kind in :data:`DISTRIBUTIONS`). Returns a pandas DataFrame (a dict of numpy columns without
    pandas): the swept options, then :data:`COLUMNS` (see :func:`summarize`), one row per run.

    ``workers``: threads on this machine (default: every core); ``client``: a
    ``dask.distributed.Client`` that runs chunks of ``chunk`` runs as tasks instead;
    ``progress``: a tqdm bar (default: for sweeps of at least 500 runs, if tqdm is installed)."""
    if client is not None and workers is not None:
        raise ValueError("workers is for threads on this machine; with client, the cluster's workers run the sweep")
    _, runs = plan(name, grid, samples, n_samples, seed, progress=progress, **fixed)
    bar = progress_bar(progress, len(runs))
    try:
        if client is not None:
            rows = _on_dask(client, name, runs, chunk, bar)
        else:
            rows = on_threads(name, runs, worker_count(workers), bar)
    finally:
        if bar is not None:
            bar.close()
    columns = runs.columns()
    columns.update({key: [row[key] for row in rows] for key in COLUMNS})
    return _table(columns)


def plan(name, grid=None, samples=None, n_samples=None, seed=0, progress=None, **fixed):
    """The sweep's runs, checked before any runs: ({swept option: its value per run}, simulate's
    options per run), both sequences computed from the run's index, never stored. The count (the
    grid's points times the draws) is checked against :data:`MAX_RUNS` before any value is made;
    then every run's options pass ``walk_options`` (about 0.1 ms a run; ``progress`` as for
    :func:`sweep`, a bar named "plan"), so a sweep fails at once, not half-way."""
    known = sweepable(name)
    if grid is None and samples is None:
        raise ValueError("sweep needs a grid (option -> values) or samples (option -> distribution)")
    grid = _checked_grid(name, {} if grid is None else grid, known)
    samples = {} if samples is None else samples
    n_draws = _sample_count(samples, n_samples)
    for key in fixed:
        if key not in known and key not in _overrides(name):
            raise ValueError(f"unknown option {key!r} for {name}; sweepable: {', '.join(sorted(known))}")
        if key in grid or (isinstance(samples, dict) and key in samples):
            raise ValueError(f"option {key!r} is both swept and fixed")
    if not grid and not samples:
        raise ValueError("the sweep has nothing to vary: its grid and samples are empty")
    both = sorted(set(grid) & set(samples))
    if both:
        raise ValueError(f"option(s) {both} are both in the grid and in the samples")
    total = math.prod(len(v) for v in grid.values()) * n_draws
    if total > MAX_RUNS:
        raise ValueError(_too_many(total))
    _check_overrides(name, grid)
    runs = Plan(name, fixed, grid, _draws(name, samples, n_samples, seed, known), n_draws)
    bar = progress_bar(progress, total, "plan")
    try:
        for index in range(total):
            _simulate_options(name, fixed, runs.values(index), index)
            if bar is not None:
                bar.update()
    finally:
        if bar is not None:
            bar.close()
    return {key: Column(runs, key) for key in runs.keys}, runs


class Lazy(Sequence):
    """A read-only sequence whose items are computed from their index (:meth:`item`): a slice is
    a list, and it equals any sequence of the same items."""

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self.item(i) for i in range(*index.indices(len(self)))]
        i = index + len(self) if index < 0 else index
        if not 0 <= i < len(self):
            raise IndexError(f"index {index} out of range for {len(self)} items")
        return self.item(i)

    def __eq__(self, other):
        if not isinstance(other, Sequence) or isinstance(other, (str, bytes)) or len(other) != len(self):
            return NotImplemented if not isinstance(other, Sequence) else False
        return all(a == b for a, b in zip(self, other))

    __hash__ = None

    def __repr__(self):
        shown = ", ".join(repr(v) for v in self[:5])
        return f"{type(self).__name__}([{shown}{', ...' if len(self) > 5 else ''}], {len(self)} items)"


class Linspace(Lazy):
    """``np.linspace(lo, hi, n)`` item by item, the same floats (its arithmetic: i * step + lo, the
    last hi), without the array; a span beyond float64 (hi - lo overflows) as lo (1 - t) + hi t."""

    def __init__(self, lo, hi, n):
        self.lo, self.hi, self.n = float(lo), float(hi), int(n)
        if self.n > sys.maxsize:  # len() cannot count it: refused here as the plan refuses any count past MAX_RUNS
            raise ValueError(_too_many(self.n))
        self.div = max(self.n - 1, 1)
        self.delta = self.hi - self.lo
        self.step = self.delta / self.div

    def __len__(self):
        return self.n

    def item(self, i):
        if i == self.n - 1 and self.n > 1:
            return self.hi
        if not math.isfinite(self.delta):
            t = i / self.div
            return self.lo * (1 - t) + self.hi * t
        if self.step == 0:  # numpy's branch for a step that underflows
            return i / self.div * self.delta + self.lo
        return i * self.step + self.lo


class Plan(Lazy):
    """The options of each run of a sweep: run ``index`` is grid point ``index // n_draws`` (the
    grid's options in mixed radix, the last fastest, as itertools.product orders them) with draw
    ``index % n_draws``, folded as :func:`_simulate_options` folds them (checked by :func:`plan`)."""

    def __init__(self, name, fixed, grid, draws, n_draws):
        self.name, self.fixed, self.grid, self.draws, self.n_draws = name, fixed, grid, draws, n_draws
        self.keys = [*grid, *draws]
        self.total = math.prod(len(v) for v in grid.values()) * n_draws

    def __len__(self):
        return self.total

    def values(self, index):
        """{swept option: value} of run ``index``."""
        point, draw = divmod(index, self.n_draws)
        picked = {}
        for key in reversed(list(self.grid)):
            point, i = divmod(point, len(self.grid[key]))
            picked[key] = _plain(self.grid[key][i])
        values = {key: picked[key] for key in self.grid}
        values.update({key: column[draw] for key, column in self.draws.items()})
        return values

    def item(self, index):
        return _fold(self.name, self.fixed, self.values(index))

    def columns(self):
        """{swept option: [its value in each run]}, in one pass."""
        columns = {key: [] for key in self.keys}
        for index in range(self.total):
            for key, value in self.values(index).items():
                columns[key].append(value)
        return columns


class Column(Lazy):
    """One swept option's value in each run of a :class:`Plan`."""

    def __init__(self, runs, key):
        self.runs, self.key = runs, key

    def __len__(self):
        return len(self.runs)

    def item(self, index):
        return self.runs.values(index)[self.key]


@lru_cache(maxsize=None)
def _overrides(name):
    """The options of ``name``'s rollout that are parameter overrides by name (kind ``params``)."""
    return tuple(o["name"] for o in option_table(name) if o["kind"] == "params")


def _split(name, key):
    """'OVERRIDES.NAME' -> ('OVERRIDES', 'NAME') for an option of parameter overrides, else None."""
    option, dot, parameter = key.partition(".")
    return (option, parameter) if dot and option in _overrides(name) else None


def sweepable(name):
    """Every option a sweep of ``name`` may vary: simulate's options and ``OVERRIDES.NAME`` for
    each option of parameter overrides (``params.m``, ``controller_params.m_link``). Only a walk
    (a rollout recording :data:`NEEDS`) can be summarized in a row."""
    overrides = _overrides(name)
    options = set(walk_options(name)) - set(overrides)
    m = manifest()
    recorded = {column["name"] for column in m["rollouts"][m["models"][name]["rollout"]["kind"]]["record"]}
    missing = [column for column in NEEDS if column not in recorded]
    if missing:
        raise ValueError(f"sweep summarizes walks; {name}'s rollout records no {', '.join(missing)}")
    return options | {f"{option}.{key}" for option in overrides for key in load(name).parameters}


def _checked_grid(name, grid, known):
    """{option: its values}, counted before any value is made: a sequence with a length (a list,
    range, :class:`Linspace`) is kept as it is; any other iterable is read up to MAX_RUNS + 1
    values, one past which the sweep is too large whatever else it has."""
    if not isinstance(grid, dict):
        raise ValueError(f"grid must be a dict of option -> values, got {type(grid).__name__}")
    checked = {}
    for key, values in grid.items():
        if key not in known:
            raise ValueError(f"unknown grid option {key!r} for {name}; sweepable: {', '.join(sorted(known))}")
        if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
            raise ValueError(f"grid option {key!r} needs a list of values, got {values!r}")
        if not isinstance(values, (Sequence, np.ndarray)):
            values = list(itertools.islice(values, MAX_RUNS + 1))
            if len(values) > MAX_RUNS:
                raise ValueError(f"grid option {key!r} has more than {MAX_RUNS} values, the most a sweep runs: split it")
        if len(values) == 0:
            raise ValueError(f"grid option {key!r} has no values")
        checked[key] = values
    return checked


def _check_overrides(name, grid):
    """Each value of a swept parameter, checked as the model would (once the sweep is counted)."""
    for key, values in grid.items():
        if _split(name, key):
            for value in values:
                try:
                    load(name, **{_split(name, key)[1]: _plain(value)})
                except TypeError as exc:
                    raise ValueError(f"grid option {key!r}: {exc}") from None


def _sample_count(samples, n_samples):
    """The draws at each grid point: ``n_samples`` if there are samples (checked), else 1."""
    if not isinstance(samples, dict):
        raise ValueError(f"samples must be a dict of option -> (kind, *args), got {type(samples).__name__}")
    if not samples:
        if n_samples is not None:
            raise ValueError("n_samples is given but samples is empty")
        return 1
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 1:
        raise ValueError(f"samples need n_samples, a whole number >= 1, got {n_samples!r}")
    return int(n_samples)


def _draws(name, samples, n_samples, seed, known):
    """{option: n_samples values}, drawn in the order of ``samples`` from one seeded generator."""
    _sample_count(samples, n_samples)
    if not samples:
        return {}
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"option 'seed' must be a whole number >= 0, got {seed!r}")
    rng = np.random.default_rng(seed)
    draws = {}
    for key, spec in samples.items():
        if key not in known:
            raise ValueError(f"unknown sample option {key!r} for {name}; sweepable: {', '.join(sorted(known))}")
        draws[key] = [_plain(v) for v in draw(rng, key, spec, int(n_samples))]
    return draws


def draw(rng, key, spec, n):
    """``n`` values of sample option ``key`` drawn from ``rng`` by ``spec`` ((kind, *args), kind one
    of DISTRIBUTIONS), its arguments checked: a ValueError naming ``key`` and ``spec`` if not."""
    if not isinstance(spec, (tuple, list)) or not spec or spec[0] not in DISTRIBUTIONS:
        raise ValueError(f"sample option {key!r}: expected (kind, *args) with kind one of "
                         f"{', '.join(DISTRIBUTIONS)}, got {spec!r}")
    kind, args = spec[0], tuple(spec[1:])
    arity, expected = DISTRIBUTIONS[kind]
    bad = ValueError(f"sample option {key!r}: {kind} takes {expected}, got {args!r}")
    if len(args) != arity:
        raise bad
    if kind == "choice":
        values = list(args[0]) if isinstance(args[0], (list, tuple)) else []
        if not values:
            raise bad
        return [values[i] for i in rng.integers(0, len(values), n)]
    try:
        a, b = (checks.number(key, v) for v in args)  # finite reals
    except (TypeError, ValueError):
        raise bad from None
    if kind == "normal":
        if b <= 0:
            raise bad
        return rng.normal(a, b, n)
    if a >= b or (kind == "loguniform" and a <= 0) or (kind == "integers" and not (a.is_integer() and b.is_integer())):
        raise bad
    if kind == "integers":
        if not -2 ** 63 <= a < b <= 2 ** 63 - 1:
            raise ValueError(f"sample option {key!r}: integers takes LO, HI within 64-bit integers, got {args!r}")
        return rng.integers(int(a), int(b), n)
    if kind == "loguniform":
        return np.exp(rng.uniform(math.log(a), math.log(b), n))
    u = rng.random(n)  # the stream rng.uniform(a, b, n) reads: the same draws
    if math.isfinite(b - a):
        return a + (b - a) * u  # rng.uniform's arithmetic, to the bit
    return np.minimum(a * (1 - u) + b * u, np.nextafter(b, a))  # HI - LO overflows: weights; HI excluded


def _too_many(total):
    return f"the sweep has {total} runs, more than {MAX_RUNS}: split it"


def _plain(value):
    """A numpy scalar as the Python scalar (small to pickle, plain in the table)."""
    return value.item() if isinstance(value, np.generic) else value


def _simulate_options(name, fixed, values, index=None):
    """simulate's options for one run (``index``; None: the fixed options alone): ``OVERRIDES.NAME``
    entries folded into the dict ``OVERRIDES`` (over the fixed one); checked."""
    options = _fold(name, fixed, values)
    try:
        walk_options(name, **options)
    except (ValueError, TypeError) as exc:
        raise ValueError(str(exc) if index is None else f"run {index} ({_describe(values)}): {exc}") from None
    return options


def _fold(name, fixed, values):
    """simulate's options for the swept ``values`` over ``fixed``, unchecked: ``OVERRIDES.NAME``
    entries folded into the dict ``OVERRIDES`` (over the fixed one)."""
    given = {**fixed, **values}
    options = {key: value for key, value in given.items() if _split(name, key) is None}
    for key, value in given.items():
        if _split(name, key):
            option, parameter = _split(name, key)
            base = options.get(option, {})
            if not isinstance(base, dict):
                raise ValueError(f"option {option!r} must be a dict of parameter overrides, got {base!r}")
            options[option] = {**base, parameter: value}
    return options


def _describe(values):
    return ", ".join(f"{key}={value!r}" for key, value in values.items())


@lru_cache(maxsize=None)
@lru_cache(maxsize=256)
def _model(name, params):
    return load(name, **dict(params))


def summarize(result, model):
    """One row of a walk: the event (event_names()[0], "none", if it walked every step), the time it ended, steps
    walked, mean speed minus v_ref, RMS height error, max |ZMP - delta| and the least margin of the
    ZMP to the sole's edges (heel, toe) where the ZMP is the plant's actual one where the rollout records
    it (a biped's ``zmp``: its friction included), else that of the torques applied (``model.zmp(q, dq,
    tau)``, eq 22), and the fraction of the time delta was saturated."""
    s, o = result.summary, result.options
    zmp = np.atleast_1d(result.zmp if "zmp" in result.columns else model.zmp(result.q, result.dq, result.tau))
    finite = np.isfinite(zmp) & np.isfinite(result.delta)  # a not_finite walk ends on a NaN sample
    zmp, delta = zmp[finite], result.delta[finite]
    return {
        "event": event_names()[0] if result.event is None else result.event[0],
        "t_end": float(result.t[-1]),
        "steps": int(result.steps),
        "speed_error": float(s["mean_speed"] - s["v_ref"]),
        "rms_height_error": float(s["rms_height_error"]),
        "zmp_error_max": float(np.max(np.abs(zmp - delta))) if len(zmp) else math.nan,
        "zmp_margin_min": float(np.min(np.minimum(zmp - o["heel"], o["toe"] - zmp))) if len(zmp) else math.nan,
        "time_saturated": float(s["time_saturated"]),
    }


def run(name, options):
    """One run's row: ``simulate(name, **options)`` summarized by :func:`summarize`."""
    try:
        result = simulate(name, **options)
    except ValueError as exc:  # what only the rollout can tell, e.g. a start out of the leg's reach
        raise ValueError(f"run ({_describe(options)}): {exc}") from None
    return summarize(result, _model(name, tuple(sorted(options.get("params", {}).items()))))


def run_chunk(name, runs):
    """The rows of a list of runs (a Dask task)."""
    return [run(name, options) for options in runs]


def worker_count(workers):
    """The threads a sweep runs on: ``workers`` checked (a whole number >= 1), or by default the
    cores this process may use (its affinity mask, a container's share), else the machine's, else 1."""
    if workers is None:
        return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
    return int(workers)


def on_threads(name, runs, workers, bar):
    """:func:`run` of each of ``runs``, the rows in their order: on this thread for one worker, else
    on at most ``workers`` threads with a bounded window of runs in flight; ``bar`` (or None) counts them."""
    def one(options):
        row = run(name, options)
        if bar is not None:
            bar.update()
        return row
    if workers == 1:
        return [one(options) for options in runs]
    rows, pending = [], collections.deque()
    with ThreadPoolExecutor(workers) as pool:
        try:  # a window of runs in flight, not a future per run: a plan's runs are made as they are run
            for options in runs:
                pending.append(pool.submit(one, options))
                if len(pending) >= 4 * workers:
                    rows.append(pending.popleft().result())
            while pending:
                rows.append(pending.popleft().result())
            return rows
        except BaseException:
            for future in pending:
                future.cancel()
            raise


def _on_dask(client, name, runs, chunk, bar):
    from distributed import as_completed

    if chunk is None:  # about four tasks a thread: balanced, few enough to keep the scheduler idle
        threads = max(1, sum(client.nthreads().values()))
        chunk = max(1, math.ceil(len(runs) / (4 * threads)))
    elif isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ValueError(f"chunk must be a whole number >= 1, got {chunk!r}")
    chunks = [runs[i:i + chunk] for i in range(0, len(runs), chunk)]
    futures = client.map(run_chunk, [name] * len(chunks), chunks, pure=False)
    sizes = {future.key: len(runs) for future, runs in zip(futures, chunks)}
    try:
        if bar is not None:
            for future in as_completed(futures):
                bar.update(sizes[future.key])
        return [row for rows in client.gather(futures) for row in rows]
    finally:
        client.cancel(futures)


def progress_bar(progress, total, desc="sweep"):
    """The bar the ``progress`` option asks for: a tqdm bar counting ``total`` runs, named ``desc``
    (the runs: "sweep"; checking them: "plan"), or None. None (the default) shows one from
    PROGRESS_FROM runs when tqdm is installed, False never, True always (a ValueError without tqdm)."""
    if progress is False or (progress is None and total < PROGRESS_FROM):
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress:
            raise ValueError("progress=True needs tqdm: pip install tqdm") from None
        return None
    return tqdm(total=total, unit="run", desc=desc)


def _table(columns):
    try:
        import pandas as pd
    except ImportError:
        return {key: np.asarray(values) for key, values in columns.items()}
    return pd.DataFrame(columns)


def write_csv(table, path):
    """The table (DataFrame or dict of columns) as CSV, a header row then one row per run (through
    outputs.write: all or nothing, a device streamed, a read-only target refused)."""
    from . import outputs

    def rows(tmp):
        keys = list(table)
        with open(tmp, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(keys)
            writer.writerows(zip(*[np.asarray(table[key]).tolist() for key in keys]))
    outputs.write(path, rows)


def default_gait(name, keys, **fixed):
    """The value of each option in ``keys`` in the gait the sweep varies (defaults plus ``fixed``); a
    parameter not overridden is the model's (for a biped's controller: the plant's, its default)."""
    opts = walk_options(name, **_simulate_options(name, fixed, {}))
    parameters = load(name, **opts["params"]).parameters

    def value(key):
        split = _split(name, key)
        if split is None:  # a per-coordinate option (friction) equal on every coordinate is that one number
            same = isinstance(opts[key], list) and len(set(opts[key])) == 1
            return opts[key][0] if same else opts[key]
        option, parameter = split
        return opts[option].get(parameter, parameters[parameter])
    return [value(key) for key in keys]


# --- the ``zmpkit sweep`` command ---------------------------------------------------------------

def parse_assignment(text, flag):
    """'OPTION=SPEC' -> (OPTION, SPEC)."""
    key, sep, spec = text.partition("=")
    if not sep or not key.strip() or not spec.strip():
        raise ValueError(f"{flag} {text!r}: expected OPTION=SPEC")
    return key.strip(), spec.strip()


def parse_grid(text):
    """'v_ref=0.1:0.4:16' (16 values from 0.1 to 0.4) or 'law=derived,printed' -> (option, values)."""
    key, spec = parse_assignment(text, "--grid")
    if ":" not in spec:
        return key, [_scalar(item) for item in spec.split(",")]
    parts = spec.split(":")
    try:
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3 or n < 1 or not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError
    except (ValueError, IndexError):
        raise ValueError(f"--grid {text!r}: expected OPTION=LO:HI:N (N >= 1 values from LO to HI) "
                         "or OPTION=A,B,C") from None
    return key, Linspace(lo, hi, n)  # counted before any value is made (a plan refuses more than MAX_RUNS)


def parse_sample(text):
    """'params.m=uniform:1.2:1.8' or 'law=choice:derived,printed' -> (option, (kind, *args))."""
    key, spec = parse_assignment(text, "--sample")
    kind, _, rest = spec.partition(":")
    if kind == "choice":
        return key, (kind, [_scalar(item) for item in rest.split(",")])
    return key, (kind, *[_scalar(item) for item in rest.split(":")])


def _scalar(text):
    text = text.strip()
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def text_table(table, head=5, tail=5):
    """The table (DataFrame or dict of columns) as aligned text, a header row then one row per run;
    more than ``head + tail`` runs show the first ``head`` and last ``tail``, the rows between
    counted in one line (what ``zmpkit sweep`` prints without --csv)."""
    keys = list(table)
    columns = [np.asarray(table[key]).tolist() for key in keys]
    n = len(columns[0]) if columns else 0
    shown = list(range(n)) if n <= head + tail else [*range(head), None, *range(n - tail, n)]
    cell = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    rows = [keys] + [None if i is None else [cell(col[i]) for col in columns] for i in shown]
    widths = [max(len(row[j]) for row in rows if row is not None) for j in range(len(keys))]
    lines = [f"... {n - head - tail} more runs ..." if row is None else
             "  ".join(v.rjust(w) for v, w in zip(row, widths)) for row in rows]
    return "\n".join(lines + [f"({n} runs)"])


def add_arguments(parser):
    """The ``zmpkit sweep`` arguments."""
    parser.add_argument("name", nargs="?", default=DEFAULT_MODEL, help=f"walking model (default {DEFAULT_MODEL})")
    parser.add_argument("--grid", action="append", default=[], metavar="OPTION=LO:HI:N",
                        help="swept option: N values from LO to HI, or OPTION=A,B,C; repeat for a product")
    parser.add_argument("--sample", action="append", default=[], metavar="OPTION=KIND:ARGS",
                        help=f"randomly drawn option, KIND one of {', '.join(DISTRIBUTIONS)} "
                             "(e.g. params.m=uniform:1.2:1.8, law=choice:derived,printed)")
    parser.add_argument("--n-samples", type=int, help="number of random draws (with --sample)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random draws (default 0)")
    parser.add_argument("--set", action="append", default=[], metavar="OPTION=VALUE",
                        help="a fixed option of every run, e.g. steps=10 or params.m=1.6")
    parser.add_argument("--workers", type=int, help="threads (default: every core)")
    parser.add_argument("--dask", metavar="ADDRESS", help="run on the Dask scheduler at ADDRESS instead")
    parser.add_argument("--csv", help="write the table to this CSV file")
    parser.add_argument("--plot", help="write the feasibility map over the first two swept options to this PNG")
    parser.add_argument("--color", default="steps", choices=["steps", "zmp_margin_min"],
                        help="what the map's colour shows (default steps)")
    parser.set_defaults(run=command)


def command(args):
    """``zmpkit sweep``: run the sweep, print what ended how, write the CSV and the map."""
    from . import outputs as files

    grid = dict(parse_grid(text) for text in args.grid)
    samples = dict(parse_sample(text) for text in args.sample)
    fixed = {key: _scalar(value) for key, value in (parse_assignment(t, "--set") for t in args.set)}
    swept = [*grid, *samples]
    if args.plot and len(swept) < 2:
        raise ValueError(f"--plot needs two swept options (--grid or --sample), got {swept}")
    files.check({flag: (path, suffixes) for flag, path, suffixes in (("--csv", args.csv, ()), ("--plot", args.plot, (".png",)))
                 if path is not None})
    client = None
    if args.dask:
        from distributed import Client
        client = Client(args.dask)
    start = time.perf_counter()
    try:
        table = sweep(args.name, grid=grid or None, samples=samples or None, n_samples=args.n_samples,
                      seed=args.seed, workers=args.workers, client=client, **fixed)
    finally:
        if client is not None:
            client.close()
    wall = time.perf_counter() - start
    events = np.asarray(table["event"])
    n = len(events)
    counts = ", ".join(f"{event} {int(np.sum(events == event))}" for event in sorted(set(events.tolist())))
    print(f"{n} runs of {args.name} in {wall:.2f} s ({n / wall:.0f} rollouts/s); ended: {counts}")
    writes = []
    if args.csv:
        writes.append((args.csv, lambda path: write_csv(table, path)))
    else:  # the table itself, or its first and last rows
        print(text_table(table))
    if args.plot:
        from .sweep_plot import feasibility_map
        default = default_gait(args.name, swept[:2], **fixed)
        writes.append((args.plot, lambda path: feasibility_map(table, *swept[:2], color=args.color, default=default,
                                                                title=f"{args.name}: {n} gaits", path=path,
                                                                name=args.name)))
    files.write_all(writes)
    return 0
