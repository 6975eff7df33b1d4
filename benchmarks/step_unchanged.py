"""Issue 30's check that moving the closed loop into one compiled step changed no walk: every model's
compiled walk (its defaults and a few option sets of its kind) and the MuJoCo walks tests/runtime/mujoco/test_mujoco.py
runs (a leg's single support, printed and derived law; a biped's one-step walk, each controller, and three
steps with landings), saved as .npz, then compared with today's: the largest |difference| per record column, walk by walk.

Run: python benchmarks/step_unchanged.py --save DIR   (before the change)
     python benchmarks/step_unchanged.py DIR          (after: prints the table; exit 1 if any > 1e-12)
Which walks run follows each model's rollout kind in the manifest (no model is named here)."""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

from zmpkit import runtime

TOLERANCE = 1e-12
# option sets per rollout kind besides the defaults: the other law, another gain, a narrowed sole
COMPILED = {"leg": [dict(law="printed"), dict(steps=3, k_px=0.3), dict(steps=2, x0=0.01, vx0=0.1)],
            "biped": [dict(controller="massless", steps=2, margin=0.01), dict(steps=2, margin=0.01),
                      dict(steps=1, viscous=0.01, coulomb=0.002)],
            "point_mass": [dict(law="regulation", x_ref=0.05), dict(vx0=0.2)]}
# the MuJoCo walks at a 1 mm sole margin, given (the rollout's one default is 0; MuJoCo had its own 1 mm), on
# the stance-rooted plant they were saved on (base="stance"; the floating robot is the default since)
MUJOCO = {"leg": [dict(margin=1e-3), dict(law="printed", margin=1e-3)],
          "biped": [dict(steps=1, margin=1e-3), dict(steps=1, controller="massless", margin=1e-3),
                    dict(steps=3, margin=0.01)]}
MUJOCO = {kind: [dict(base="stance", **o) for o in sets] for kind, sets in MUJOCO.items()}


def walks():
    """(label, run) of every walk compared."""
    models = runtime.manifest()["models"]
    out = []
    for name in sorted(models):
        layout = models[name]["rollout"]
        if layout is None:
            continue
        for i, options in enumerate([{}] + COMPILED[layout["kind"]]):
            out.append((f"compiled-{name}-{i}", lambda n=name, o=options: runtime.simulate(n, **o)))
        if "error" in models[name]["mjcf"]:
            continue
        for i, options in enumerate(MUJOCO.get(layout["kind"], [])):
            def run(n=name, o=options):
                from zmpkit.runtime import mujoco
                return mujoco.simulate(n, **o)
            out.append((f"mujoco-{name}-{i}", run))
    return out


def record(r):
    """A run's columns and its event as arrays."""
    event = np.array([] if r.event is None else [r.event[0], repr(r.event[1])])
    return {**{f"col_{k}": np.asarray(v, float) for k, v in r.columns.items()}, "event": event}


def save(directory):
    directory.mkdir(parents=True, exist_ok=True)
    for label, run in walks():
        start = time.perf_counter()
        np.savez(directory / f"{label}.npz", **record(run()))
        print(f"saved {label} ({time.perf_counter() - start:.1f} s)")


def compare(directory):
    worst = 0.0
    for label, run in walks():
        path = directory / f"{label}.npz"
        if not path.exists():
            print(f"{label:32s} no saved record")
            continue
        before, after = np.load(path), record(run())
        same_event = list(before["event"]) == list(after["event"])
        columns = sorted(k for k in before.files if k.startswith("col_"))
        rows, now = len(before["col_t"]), len(after["col_t"])
        common = min(rows, now)  # a run that ends elsewhere: its columns compared over the rows both have
        diffs = {}
        for key in columns:
            a, b = before[key][:common], after.get(key)
            b = None if b is None else b[:common]
            if b is None or a.shape != b.shape:
                diffs[key[4:]] = float("inf")
                continue
            both = np.isfinite(a) & np.isfinite(b)
            same_nan = np.array_equal(np.isfinite(a), np.isfinite(b))
            diffs[key[4:]] = float(np.max(np.abs(a[both] - b[both]), initial=0.0)) if same_nan else float("inf")
        top = max(diffs.values(), default=0.0)
        worst = max(worst, top, 0.0 if same_event and rows == now else float("inf"))
        detail = ", ".join(f"{k} {v:.1e}" for k, v in diffs.items() if v > 0) or "every column identical"
        ended = "same" if same_event and rows == now else (
            f"DIFFERS: {'/'.join(before['event']) or 'none'} at row {rows}, now {'/'.join(after['event']) or 'none'} "
            f"at row {now}; over the {common} rows both have")
        print(f"{label:32s} rows {rows:6d} event {ended}  max {top:.1e}: {detail}")
    print(f"largest difference {worst:.2e} (tolerance {TOLERANCE:g})")
    return worst <= TOLERANCE


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", type=Path)
    parser.add_argument("--save", action="store_true", help="save today's records into DIRECTORY")
    args = parser.parse_args()
    if args.save:
        save(args.directory)
        return 0
    return 0 if compare(args.directory) else 1


if __name__ == "__main__":
    sys.exit(main())
