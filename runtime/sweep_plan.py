"""A sweep's plan: its runs counted before any value is made (at most :data:`MAX_RUNS`), then each
run's options made from its index (:class:`Plan`, :class:`Column`, :class:`Linspace`: lazy
sequences, never stored) and checked, before any run."""
from __future__ import annotations

import itertools
import math
import sys
from collections.abc import Sequence

import numpy as np

from .sweep_options import check_overrides, fold_options, override_options, plain_scalar, simulate_options, sweepable
from .sweep_progress import progress_bar
from .sweep_samples import sample_count, seeded_draws

MAX_RUNS = 10_000_000  # each run's options and row take ~0.5 kB: 10^7 runs are ~5 GB, refuse more


def plan(name, grid=None, samples=None, n_samples=None, seed=0, progress=None, **fixed):
    """The sweep's runs, checked before any runs: ({swept option: its value per run}, simulate's
    options per run), both sequences computed from the run's index, never stored. The count (the
    grid's points times the draws) is checked against :data:`MAX_RUNS` before any value is made;
    then every run's options pass ``walk_options`` (about 0.1 ms a run; ``progress`` as for
    :func:`~zmpkit.runtime.sweep_run.sweep`, a bar named "plan"), so a sweep fails at once, not half-way."""
    known = sweepable(name)
    if grid is None and samples is None:
        raise ValueError("sweep needs a grid (option -> values) or samples (option -> distribution)")
    grid = _checked_grid(name, {} if grid is None else grid, known)
    samples = {} if samples is None else samples
    n_draws = sample_count(samples, n_samples)
    for key in fixed:
        if key not in known and key not in override_options(name):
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
    check_overrides(name, grid)
    runs = Plan(name, fixed, grid, seeded_draws(name, samples, n_samples, seed, known), n_draws)
    bar = progress_bar(progress, total, "plan")
    try:
        for index in range(total):
            simulate_options(name, fixed, runs.values(index), index)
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
    ``index % n_draws``, folded as :func:`~zmpkit.runtime.sweep_options.simulate_options` folds them (checked by :func:`plan`)."""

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
            picked[key] = plain_scalar(self.grid[key][i])
        values = {key: picked[key] for key in self.grid}
        values.update({key: column[draw] for key, column in self.draws.items()})
        return values

    def item(self, index):
        return fold_options(self.name, self.fixed, self.values(index))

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


def _too_many(total):
    return f"the sweep has {total} runs, more than {MAX_RUNS}: split it"
