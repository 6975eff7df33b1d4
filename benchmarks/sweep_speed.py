"""Sweep throughput from one run: the 16 x 11 gait map of the articulated robot (v_ref x
step_length, 20 steps each) as a loop of runtime.simulate calls, as runtime.sweep on 1, 2 and all
cores, and on a Dask LocalCluster (threads in this process, and one worker process per core).
Each time is the best of --repeat runs; every table is checked equal to the 1-worker one.

Run: python benchmarks/sweep_speed.py [--plot map.png] [--repeat 3]
"""
import argparse
import os
import time

import numpy as np

from zmpkit import runtime
from zmpkit.runtime import sweeps

NAME = "articulated"
GRID = {"v_ref": np.linspace(0.1, 0.4, 16).tolist(), "step_length": np.linspace(0.06, 0.16, 11).tolist()}


def best(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", help="write the feasibility map to this PNG")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    cores = len(os.sched_getaffinity(0))
    _, runs = sweeps.plan(NAME, grid=GRID)
    n = len(runs)
    print(f"{NAME}: {n} gaits ({' x '.join(f'{len(v)} {k}' for k, v in GRID.items())}), {cores} cores")

    loop, _ = best(lambda: [runtime.simulate(NAME, **options) for options in runs], args.repeat)
    print(f"loop of runtime.simulate: {loop:.3f} s, {n / loop:.0f} rollouts/s")
    reference = None
    local = {}
    for workers in sorted({1, 2, cores}):
        wall, table = best(lambda: runtime.sweep(NAME, grid=GRID, workers=workers, progress=False), args.repeat)
        reference = table if reference is None else reference
        local[workers] = wall
        print(f"sweep, {workers} worker(s): {wall:.3f} s, {n / wall:.0f} rollouts/s, "
              f"{loop / wall:.2f}x the simulate loop, {local[1] / wall:.2f}x 1 worker; "
              f"same table as 1 worker: {table.equals(reference)}")

    from distributed import Client, LocalCluster
    for label, kwargs in (("threads in this process", dict(n_workers=1, threads_per_worker=cores, processes=False)),
                          (f"{cores} worker processes", dict(n_workers=cores, threads_per_worker=1, processes=True))):
        t0 = time.perf_counter()
        with LocalCluster(dashboard_address=None, **kwargs) as cluster, Client(cluster) as client:
            client.run(lambda: runtime.load(NAME))  # import zmpkit on every worker before timing
            started = time.perf_counter() - t0
            wall, table = best(lambda: runtime.sweep(NAME, grid=GRID, client=client, progress=False), args.repeat)
        print(f"Dask LocalCluster, {label}: {wall:.3f} s, {n / wall:.0f} rollouts/s, "
              f"{wall / local[cores]:.2f}x the time of the local {cores}-worker sweep "
              f"(cluster start {started:.2f} s, not included); same table: {table.equals(reference)}")

    events = reference["event"].value_counts().to_dict()
    walked = reference[reference["event"] == "none"]
    print(f"map: ended {events}; walked 20 steps: max |ZMP - delta| {walked['zmp_error_max'].max():.1e} m, "
          f"least ZMP margin {walked['zmp_margin_min'].min():.1e} m, "
          f"|speed error| <= {walked['speed_error'].abs().max():.2e} m/s")
    if args.plot:
        from zmpkit.runtime.sweep_plot import feasibility_map
        feasibility_map(reference, "v_ref", "step_length", default=sweeps.default_gait(NAME, list(GRID)),
                        title=f"{NAME}: {n} gaits", path=args.plot)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
