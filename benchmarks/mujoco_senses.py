"""Today's mass-aware controller on a robot's senses and control rate (issue 31), one factor at a time:
articulated_biped, 20 steps asked, the stiff tuned contact given explicitly (settings.CONTACT's
solref, solimp and noslip_iterations; the ground's friction the walk's own, the controller's mu = 0.6,
unless ``--friction``: CONTACT's 1.0 walks further), on each plant (``--base``). Per run: steps walked,
the event, CoP - delta (the plant's CoP, MuJoCo's contact, against the same sample's delta: max over
every sample; RMS and 99th percentile without the 20 ms after each landing), the stance foot's
largest pitch, and the wall time.

Runs: the reference (the controller at MuJoCo's 0.25 ms, the true state); the control at 1 ms
(zero-order hold over four 0.25 ms steps), the true state; the sensors at their defaults (1 kHz,
12-bit encoders, one sample late, the 50 Hz rate filter); and, at 0.25 ms, each sensor factor alone
against senses as good as the truth (24-bit, no latency, the raw backward difference).

    python benchmarks/mujoco_senses.py [--steps 20] [--base stance floating] [--margin 0.001] [--friction MU]
"""
import argparse
import time

from zmpkit.runtime import mujoco as zm
from zmpkit.runtime.mujoco.settings import CONTACT

NAME = "articulated_biped"
STIFF = {key: CONTACT[key] for key in ("solref", "solimp", "noslip_iterations")}  # the tuned contact
FINE = dict(encoder_bits=24, latency=0, rate_cutoff=1e6)  # senses as good as the truth
RUNS = [  # (label, options): one factor at a time
    ("reference: 0.25 ms, true state", {}),
    ("control 1 ms, true state", dict(control_dt=1e-3)),
    ("sensors at defaults (1 kHz)", dict(control_dt=1e-3, sensors=zm.Sensors())),
    ("0.25 ms, senses ~ truth", dict(sensors=zm.Sensors(**FINE))),
    ("0.25 ms, 12-bit encoders", dict(sensors=zm.Sensors(**{**FINE, "encoder_bits": 12}))),
    ("0.25 ms, 1 sample late", dict(sensors=zm.Sensors(**{**FINE, "latency": 1}))),
    ("0.25 ms, 50 Hz rate filter", dict(sensors=zm.Sensors(**{**FINE, "rate_cutoff": 50.0}))),
]


def row(label, r, wall):
    s = r.summary
    ending = "none" if r.event is None else f"{r.event[0]} at {r.event[1]:.4f} s"
    mm = lambda key: f"{s[key] * 1e3:9.4f}"  # noqa: E731
    return (f"{label:32s} {r.steps:5d}  {ending:26s} {mm('cop_error_max_all')} {mm('cop_error_rms')} "
            f"{mm('cop_error_p99')} {s['foot_pitch_max']:10.2e} {wall:7.1f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--base", nargs="*", default=["stance", "floating"])
    parser.add_argument("--margin", type=float, default=1e-3, help="sole margin of the walks [m] (default 1 mm)")
    parser.add_argument("--friction", type=float, default=None, help="the ground's friction (default: the walk's mu)")
    args = parser.parse_args(argv)
    contact = {**STIFF, **({} if args.friction is None else {"friction": args.friction})}
    print(f"{NAME}, mass_aware, {args.steps} steps asked, contact {contact}, margin {args.margin * 1e3:g} mm")
    print(f"{'run':32s} {'steps':>5s}  {'event':26s} {'max':>9s} {'RMS':>9s} {'p99':>9s} {'pitch':>10s} {'wall s':>7s}"
          "   (CoP - delta in mm, foot pitch in rad)")
    for base in args.base:
        print(f"base={base}", flush=True)
        for label, options in RUNS:
            begun = time.perf_counter()
            r = zm.simulate(NAME, controller="mass_aware", steps=args.steps, margin=args.margin, base=base,
                            **contact, **options)
            print(row(label, r, time.perf_counter() - begun), flush=True)


if __name__ == "__main__":
    main()
