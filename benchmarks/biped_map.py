"""Issue 13's biped map, from one run: the mass-aware and the massless (the paper's) controllers of a
biped over the controller's leg-mass error (controller_params.m_link, the plant keeping its own) and
the plant's Coulomb joint friction (every coordinate alike), 20 steps each. Prints, per controller, a
table of steps walked / the event that ended the walk / max |zmp - delta| (the plant's actual ZMP
against the commanded one) per cell, and the sweep's wall time; writes one feasibility map per
controller. --margin narrows the ZMP interval to [heel + margin, toe - margin] in every walk (the
paper's remedy; benchmarks/biped_walk.py: the mass-aware law needs ~0.01 m with friction).

Run: python benchmarks/biped_map.py [NAME] [--margin M] [--plot PREFIX] [--workers N]
(default articulated_biped; maps PREFIX_CONTROLLER.png, PREFIX default biped_map, in this directory)
"""
import argparse
import time

import numpy as np

from zmpkit import runtime
from zmpkit.runtime import sweeps

M_LINK = "controller_params.m_link"
CONTROLLERS = ("mass_aware", "massless")
STEPS = 20


def make_grid(plant_m_link):
    """The controller's leg mass from 0 to 1.5x the plant's (7 values, the plant's among them), x Coulomb
    friction from 0 to 0.02 N m (5 values: a hobby servo's gear train is ~0.01), x the controller."""
    return {"controller": list(CONTROLLERS), M_LINK: np.linspace(0.0, 1.5 * plant_m_link, 7).round(6).tolist(),
            "coulomb": np.linspace(0.0, 0.02, 5).round(6).tolist()}


def cell(row):
    return f"{row['steps']:2d} {row['event']:5s} {row['zmp_error_max'] * 1e3:7.2g}"


def print_table(table, grid, controller):
    rows = table[table["controller"] == controller]
    print(f"\n{controller}: steps walked, event, max |zmp - delta| [mm]; rows {M_LINK} [kg], columns coulomb [N m]")
    print(f"{'m_link':>7} | " + " | ".join(f"{c:^16g}" for c in grid["coulomb"]))
    for m in grid[M_LINK]:
        cells = [cell(rows[(rows[M_LINK] == m) & (rows["coulomb"] == c)].iloc[0]) for c in grid["coulomb"]]
        print(f"{m:7.3f} | " + " | ".join(cells))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name", nargs="?", default="articulated_biped")
    parser.add_argument("--plot", default="biped_map", help="maps go to PREFIX_CONTROLLER.png (default biped_map)")
    parser.add_argument("--margin", type=float, default=0.0, help="sole margin of every walk [m] (default 0)")
    parser.add_argument("--workers", type=int, help="threads (default: every core)")
    args = parser.parse_args()
    plant_m_link = runtime.load(args.name).parameters["m_link"]
    grid = make_grid(plant_m_link)
    start = time.perf_counter()
    table = runtime.sweep(args.name, grid=grid, workers=args.workers, steps=STEPS, margin=args.margin)
    wall = time.perf_counter() - start
    n = len(table)
    print(f"{args.name}: the plant's m_link {plant_m_link} kg; {n} walks of {STEPS} steps "
          f"({' x '.join(f'{len(v)} {k}' for k, v in grid.items())}), margin {args.margin:g} m, in {wall:.2f} s "
          f"({n / wall:.0f} rollouts/s, {'every core' if args.workers is None else f'{args.workers} worker(s)'})")
    for controller in CONTROLLERS:
        print_table(table, grid, controller)
        walked = table[(table["controller"] == controller) & (table["event"] == "none")]
        print(f"{controller}: walked all {STEPS} steps in {len(walked)} of {n // len(CONTROLLERS)} cells")

    from zmpkit.runtime.sweep_plot import feasibility_map
    for controller in CONTROLLERS:
        path = f"{args.plot}_{controller}.png"
        rows = table[table["controller"] == controller]
        default = sweeps.default_gait(args.name, [M_LINK, "coulomb"], margin=args.margin)
        feasibility_map(rows, M_LINK, "coulomb", default=default, path=path, name=args.name,
                        title=f"{args.name}, {controller} controller: {len(rows)} walks of {STEPS} steps "
                              f"(plant m_link {plant_m_link} kg, margin {args.margin:g} m)")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
