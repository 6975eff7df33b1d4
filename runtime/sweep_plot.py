"""The feasibility map of a sweep (matplotlib, imported only when plotting)."""
from __future__ import annotations

import numpy as np

from .plots import pyplot, written
from .walk import event_names, unit

SHAPES = ["o", "X", "s", "^", "v", "D", "P", "*", "<", ">", "p", "h"]  # by event code: "none" (walked) a disc
LABELS = {"steps": "steps walked", "zmp_margin_min": "least ZMP margin to the sole's edge [m]",
          "speed_error": "mean speed - v_ref [m/s]", "time_saturated": "fraction of the time saturated"}


def axis_label(name, key):
    """An option's axis: its name and, for model ``name``, its unit (:func:`zmpkit.runtime.walk.unit`), e.g.
    ``v_ref [m/s]``; the bare name without a model or a unit."""
    found = name and unit(name, key)
    return f"{key} [{found}]" if found else key


def feasibility_map(table, x, y, color="steps", default=None, title=None, path=None, name=None):
    """Each run of ``table`` (a sweep's result) at its (``x``, ``y``) option values, coloured by
    ``color`` (a column, e.g. steps or zmp_margin_min), its marker the event that ended it;
    ``default``, the (x, y) of the default gait, is marked with a cross. With ``name``, the swept
    model, each axis names its option's unit (:func:`axis_label`)."""
    plt = pyplot()
    for key in (x, y, color):
        if key not in table:
            raise ValueError(f"the table has no column {key!r}; columns: {', '.join(table)}")
    xs, ys, cs = (np.asarray(table[key], dtype=float) for key in (x, y, color))
    fig, ax = plt.subplots(figsize=(8, 5.5))
    finite = cs[np.isfinite(cs)]
    norm = plt.Normalize(*(finite.min(), finite.max()) if len(finite) else (0, 1))
    codes = event_names()
    ended = np.asarray(table["event"]).astype(str)
    for event in sorted(set(ended.tolist()), key=codes.index):
        sel = ended == event
        shape = SHAPES[codes.index(event) % len(SHAPES)]
        ax.scatter(xs[sel], ys[sel], c=cs[sel], cmap="viridis", norm=norm, marker=shape, s=60,
                   edgecolors="k", linewidths=0.4, label=f"{event} ({int(sel.sum())})")
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=ax, label=LABELS.get(color, color))
    if default is not None:
        ax.plot(*default, marker="+", color="red", ms=22, mew=2.5, ls="none", label="default gait")
    ax.set_xlabel(axis_label(name, x))
    ax.set_ylabel(axis_label(name, y))
    legend = ax.legend(title="ended by", fontsize=8, loc="upper left", bbox_to_anchor=(1.25, 1.0))
    for handle in legend.legend_handles[:len(set(ended.tolist()))]:  # markers, not colours, name the events
        handle.set_array(None)
        handle.set_facecolor("0.8")
    ax.set_title(title or f"{len(xs)} gaits")
    return written(fig, path)
