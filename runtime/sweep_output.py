"""A sweep's table: the DataFrame (a dict of numpy columns without pandas), its CSV and its text."""
from __future__ import annotations

import csv

import numpy as np


def as_table(columns):
    """{column: values} as a pandas DataFrame, or without pandas a dict of numpy columns."""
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
