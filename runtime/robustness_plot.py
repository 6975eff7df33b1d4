"""The robustness grid's map (matplotlib, imported only when plotting): a row a case, a column a
figure, each column coloured over its own range, the first column whether the case walked."""
from __future__ import annotations

import numpy as np

from .plots import pyplot, written

SHOWN = (("steps", "steps walked"), ("cop_error_rms", "CoP - delta RMS [m]"), ("cop_error_p99", "p99 [m]"),
         ("cop_error_max", "max [m]"), ("foot_pitch_max", "foot pitch max [rad]"),
         ("touchdown_speed_max", "touchdown speed max [m/s]"))
LABELLED = 60  # cases up to which every cell shows its value


def robustness_map(table, steps, title=None, path=None):
    """The map of a robustness table (runtime.robustness's): walked (all ``steps``) green, fallen
    red, then each figure of SHOWN coloured from its least (dark) to its largest over the cases
    (a figure no case has, grey); written to ``path`` if given."""
    plt = pyplot()
    cases = [str(c) for c in np.asarray(table["case"]).tolist()]
    walked = np.asarray(table["steps"], dtype=float) >= steps
    values = np.array([np.asarray(table[key], dtype=float) for key, _ in SHOWN]).T
    shown = np.full(values.shape, np.nan)
    for j in range(values.shape[1]):
        column = values[:, j]
        finite = column[np.isfinite(column)]
        if finite.size:
            span = finite.max() - finite.min()
            shown[:, j] = (column - finite.min()) / span if span > 0 else 0.5
    n = len(cases)
    fig, (walk_ax, ax) = plt.subplots(1, 2, figsize=(10, 1.5 + 0.22 * n), sharey=True,
                                      gridspec_kw={"width_ratios": [1, len(SHOWN)]})
    walk_ax.imshow(walked[:, None].astype(float), cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
    walk_ax.set_xticks([0], ["walked"])
    walk_ax.set_yticks(range(n), cases, fontsize=7)
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.85")
    ax.imshow(np.ma.masked_invalid(shown), cmap=cmap, vmin=0, vmax=1, aspect="auto")
    ax.set_xticks(range(len(SHOWN)), [label for _, label in SHOWN], rotation=30, ha="right", fontsize=8)
    if n <= LABELLED:
        for i in range(n):
            for j in range(len(SHOWN)):
                if np.isfinite(values[i, j]):
                    ax.text(j, i, f"{values[i, j]:.3g}", ha="center", va="center", fontsize=6,
                            color="w" if shown[i, j] < 0.5 else "k")
    ax.set_title(title or f"{n} cases, {int(walked.sum())} walked {steps} steps", fontsize=10)
    return written(fig, path)
