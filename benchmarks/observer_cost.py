"""What the state observer (issue 32) costs in the compiled rollout: each biped's 20-step walk, the
controller's observer off (the rollout's default) and on at 100 rad/s with 0, 1 and 2 samples of
latency, side by side in one run, at a 1 mm sole margin (at margin 0 delta sits on the sole's edge, and
the observer's own prediction error, 2.3e-7 m of ZMP, tips the exact rollout at its first landing). The
rollout's state is never late: with latency 1 or 2 the observer carries a measurement forward that
needs none, which costs the same. The rollout is C end to end (runtime.simulate: the RK4 plant's four
forward dynamics and the controller step, NAME_controller_step, per sample); the observer adds to the
step one forward dynamics per sample plus one per sample of latency.

    python benchmarks/observer_cost.py [--repeat 5]

prints, per biped and setting, the best wall time per sample [us] over the repeats, its ratio to the
observer off, the steps walked and the largest |ZMP - delta| [m]. Which models run follows the manifest's rollout kinds (no model is named here)."""
import argparse

from zmpkit import runtime

MARGIN = 1e-3  # m
SETTINGS = (("observer off", {}), ("observer, latency 0", dict(observer=100.0, latency=0)),
            ("observer, latency 1", dict(observer=100.0, latency=1)),
            ("observer, latency 2", dict(observer=100.0, latency=2)))


def per_sample(name, repeat, **options):
    best = None
    for _ in range(repeat):
        r = runtime.simulate(name, steps=20, margin=MARGIN, **options)
        sample = r.summary["wall_time"] / len(r.t)
        best = sample if best is None else min(best, sample)
    return best, r


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    bipeds = [n for n, e in runtime.manifest()["models"].items() if e.get("rollout", {}).get("kind") == "biped"]
    print(f"{'model':18s} {'setting':22s} {'us/sample':>10s} {'x off':>6s}  steps  ZMP - delta max")
    for name in sorted(bipeds):
        off = None
        for label, options in SETTINGS:
            seconds, r = per_sample(name, args.repeat, **options)
            off = seconds if off is None else off
            print(f"{name:18s} {label:22s} {seconds * 1e6:10.2f} {seconds / off:6.2f}  {r.steps:5d}  "
                  f"{r.summary['zmp_error_max']:.2e}")


if __name__ == "__main__":
    main()
