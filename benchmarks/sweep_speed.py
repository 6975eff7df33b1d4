"""Sweep throughput from one run: the 16 x 11 gait map of the articulated robot (v_ref x
step_length, 20 steps each) as a loop of runtime.simulate calls, as runtime.sweep on 1, 2 and all
cores, and on a Dask LocalCluster (threads in this process, and one worker process per core).
Each time is the best of --repeat rounds, each contender once a round; every table is checked equal to the 1-worker one.

Run: python benchmarks/sweep_speed.py [--plot map.png] [--repeat 3] [--refine K]
(--refine K: K times as many values of each option, K^2 times the gaits, for steadier ratios)
"""
import argparse
import logging
import math
import os
import time

import numpy as np

from zmpkit import runtime
from zmpkit.runtime import sweeps

NAME = "articulated"


def make_grid(refine):
    return {"v_ref": np.linspace(0.1, 0.4, 16 * refine).tolist(),
            "step_length": np.linspace(0.06, 0.16, 11 * refine).tolist()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", help="write the feasibility map to this PNG")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--refine", type=int, default=1)
    args = parser.parse_args()
    grid = make_grid(args.refine)
    cores = len(os.sched_getaffinity(0))
    _, runs = sweeps.plan(NAME, grid=grid)
    n = len(runs)
    print(f"{NAME}: {n} gaits ({' x '.join(f'{len(v)} {k}' for k, v in grid.items())}), {cores} cores, "
          f"load average before {os.getloadavg()[0]:.2f}")

    from distributed import Client, LocalCluster
    logging.getLogger("distributed").setLevel(logging.ERROR)  # its INFO lines on closing are no figures
    clusters = {"threads in this process": dict(n_workers=1, threads_per_worker=cores, processes=False),
                f"{cores} worker processes": dict(n_workers=cores, threads_per_worker=1, processes=True)}
    clients, started = {}, {}
    for label, kwargs in clusters.items():
        t0 = time.perf_counter()
        clients[label] = Client(LocalCluster(dashboard_address=":0", **kwargs))
        clients[label].run(lambda: runtime.load(NAME))  # import zmpkit on every worker before timing
        started[label] = time.perf_counter() - t0

    # every contender once per round, best of the rounds: drift in the machine's load hits all alike
    contenders = {"loop": lambda: [runtime.simulate(NAME, **options) for options in runs]}
    for workers in sorted({1, 2, cores}):
        contenders[workers] = lambda w=workers: runtime.sweep(NAME, grid=grid, workers=w, progress=False)
    for label, client in clients.items():
        contenders[label] = lambda c=client: runtime.sweep(NAME, grid=grid, client=c, progress=False)
    wall, tables = {key: math.inf for key in contenders}, {}
    for _ in range(args.repeat):
        for key, fn in contenders.items():
            t0 = time.perf_counter()
            tables[key] = fn()
            wall[key] = min(wall[key], time.perf_counter() - t0)
    for client in clients.values():
        cluster = client.cluster
        client.close()
        cluster.close()

    reference = tables[1]
    print(f"loop of runtime.simulate: {wall['loop']:.3f} s, {n / wall['loop']:.0f} rollouts/s")
    for workers in sorted({1, 2, cores}):
        print(f"sweep, {workers} worker(s): {wall[workers]:.3f} s, {n / wall[workers]:.0f} rollouts/s, "
              f"{wall['loop'] / wall[workers]:.2f}x the simulate loop, {wall[1] / wall[workers]:.2f}x 1 worker; "
              f"same table as 1 worker: {tables[workers].equals(reference)}")
    for label in clients:
        print(f"Dask LocalCluster, {label}: {wall[label]:.3f} s, {n / wall[label]:.0f} rollouts/s, "
              f"{wall[label] / wall[cores]:.2f}x the time of the local {cores}-worker sweep "
              f"(cluster start {started[label]:.2f} s, not included); same table: {tables[label].equals(reference)}")
    print(f"load average after {os.getloadavg()[0]:.2f}")

    events = reference["event"].value_counts().to_dict()
    walked = reference[reference["event"] == "none"]
    print(f"map: ended {events}; walked 20 steps: max |ZMP - delta| {walked['zmp_error_max'].max():.1e} m, "
          f"least ZMP margin {walked['zmp_margin_min'].min():.1e} m, "
          f"|speed error| <= {walked['speed_error'].abs().max():.2e} m/s")
    if args.plot:
        from zmpkit.runtime.sweep_plot import feasibility_map
        feasibility_map(reference, "v_ref", "step_length", default=sweeps.default_gait(NAME, list(grid)),
                        title=f"{NAME}: {n} gaits", path=args.plot, name=NAME)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
