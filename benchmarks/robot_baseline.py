"""Today's mass-aware controller on the robot plant (issue 31), one factor at a time: the baseline the
robust-walking issue has to beat (a failure here is a result, not a defect).

The reference: the floating-base plant (base="floating"), the tuned stiff contact (contact="stiff",
pyramidal cone), the controller at MuJoCo's 0.25 ms step reading the true state, no joint losses,
the ground's friction the walk's own mu (0.6 for both bipeds), margin 1 mm, 20 steps asked. Each
other row changes one thing (the "default contact, elliptic" row two: both cones on MuJoCo's own
contact). Every option is passed explicitly, so a default changing under the script changes nothing.

    python benchmarks/robot_baseline.py [--model articulated_biped prismatic_biped] [--steps 20] [--quick]
        [--factor LABEL ...] [--sensor-factors] [--margin 0.001]

Columns: steps walked of those asked; the event and its time; CoP - delta in mm (MuJoCo's CoP against
the same sample's delta): RMS, p99 and max are the summary's ``cop_error_rms``, ``cop_error_p99``
and ``cop_error_max`` (every sample outside the 20 ms after each landing, the start counting as one),
"max all" its ``cop_error_max_all`` (every sample); the stance foot's largest pitch [rad]; the samples
in double support; the wall time of the call [s]. ``--sensor-factors`` adds the senses one at a time
at 0.25 ms against senses as good as the truth (24-bit encoders, no latency, no rate filter).
"""
import argparse
import json
import sys
import time
from pathlib import Path

from zmpkit import runtime
from zmpkit.runtime import mujoco as zm

sys.path.insert(0, str(Path(__file__).resolve().parent))  # walk_row, beside this script wherever it is loaded from
from walk_row import ending, millimetres  # noqa: E402

MODELS = ("articulated_biped", "prismatic_biped")
ROOT = Path(__file__).resolve().parents[1]
HAND = ROOT / "tests" / "support" / "fixtures" / "articulated_biped_hand.xml"  # the hand-written MJCF ...
HAND_MAP = HAND.with_name("articulated_biped_hand_map.json")  # ... and its names by role
LOSS = 0.01  # N m s/rad (damping), N m (frictionloss): the joint loss
FINE = dict(encoder_bits=24, latency=0, rate_cutoff=1e6)  # senses as good as the truth
REFERENCE = dict(base="floating", contact="stiff", cone="pyramidal", native=True)


def losses(name, key):
    """The walk option giving every coordinate's joint (viscous -> MJCF damping, coulomb ->
    frictionloss) the loss LOSS."""
    return {key: [LOSS] * len(runtime.manifest()["models"][name]["coordinates"])}


def hand_plant():
    """The hand-written articulated biped attached (runtime.mujoco.attach): its own contact (MuJoCo's
    default, friction 0.6) and timestep are the plant's; the Python loop (native refuses an attached file)."""
    names = json.loads(HAND_MAP.read_text())
    return dict(plant=zm.attach(HAND, "articulated_biped", names["joints"], names["feet"], names["sensors"]),
                native=False)


# (label, the options changed from REFERENCE, or a function of the model's name giving them; models or None for all)
FACTORS = [
    ("reference (stiff, 0.25 ms, true)", {}, None),
    ("MuJoCo's default contact", dict(contact="default"), None),
    ("elliptic cone", dict(cone="elliptic"), None),
    ("default contact, elliptic", dict(contact="default", cone="elliptic"), None),
    ("control 1 ms, true state", dict(control_dt=1e-3, dt=2.5e-4), None),
    ("sensors at defaults (1 kHz)", lambda name: dict(control_dt=1e-3, dt=2.5e-4, sensors=zm.Sensors()), None),
    ("sensors at defaults, no observer", lambda name: dict(control_dt=1e-3, dt=2.5e-4, sensors=zm.Sensors(),
                                                           observer=0.0), None),
    ("damping 0.01 N m s/rad", lambda name: losses(name, "viscous"), None),
    ("frictionloss 0.01 N m", lambda name: losses(name, "coulomb"), None),
    ("hand-written MJCF (attach)", lambda name: hand_plant(), ("articulated_biped",)),
    ("hand-written MJCF, sensors (1 kHz)", lambda name: dict(hand_plant(), control_dt=1e-3, sensors=zm.Sensors()),
     ("articulated_biped",)),
    ("stance-rooted (model-exact)", dict(base="stance", native=False), None),
]
SENSOR_FACTORS = [
    ("0.25 ms, senses ~ truth", dict(sensors=zm.Sensors(**FINE), control_dt=2.5e-4)),
    ("0.25 ms, 12-bit encoders", dict(sensors=zm.Sensors(**{**FINE, "encoder_bits": 12}), control_dt=2.5e-4)),
    ("0.25 ms, 1 sample late", dict(sensors=zm.Sensors(**{**FINE, "latency": 1}), control_dt=2.5e-4)),
    ("0.25 ms, 50 Hz rate filter", dict(sensors=zm.Sensors(**{**FINE, "rate_cutoff": 50.0}), control_dt=2.5e-4)),
]
HEADER = (f"{'run':34s} {'steps':>8s}  {'event':24s} {'RMS':>7s} {'p99':>7s} {'max':>7s} {'max all':>7s} "
          f"{'pitch':>8s} {'double':>6s} {'wall s':>6s}")


def run_options(name, changed, margin, steps):
    """The walk's options: the reference's with ``changed`` in place (a plant given stands for the base)."""
    options = {**REFERENCE, **(changed(name) if callable(changed) else changed)}
    if "plant" in options:
        del options["base"], options["contact"], options["cone"]  # the file's own
    return dict(controller="mass_aware", steps=steps, margin=margin, **options)


def row(label, r, asked, wall):
    figures = millimetres(r, "cop_error_rms", "cop_error_p99", "cop_error_max", "cop_error_max_all")
    return (f"{label:34s} {f'{r.steps}/{asked}':>8s}  {ending(r):24s} {figures} {r.summary['foot_pitch_max']:8.2e} "
            f"{r.options['double_support']:6d} {wall:6.2f}")


def walk(name, label, changed, margin, steps):
    """One row: ``name`` walked under the reference with ``changed`` (a walk that ends before its first
    sample has no figures: the row is its one-line error)."""
    begun = time.perf_counter()
    try:
        r = zm.simulate(name, **run_options(name, changed, margin, steps))
    except ValueError as error:
        return f"{label:34s} {f'0/{steps}':>8s}  {error}"
    return row(label, r, steps, time.perf_counter() - begun)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", nargs="*", default=list(MODELS), choices=MODELS)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--quick", action="store_true", help="4 steps asked (a smoke test)")
    parser.add_argument("--factor", nargs="*", default=None, help="the rows to run, by label (default: all)")
    parser.add_argument("--sensor-factors", action="store_true", help="each sense alone at 0.25 ms too")
    parser.add_argument("--margin", type=float, default=1e-3, help="sole margin of the walks [m] (default 1 mm)")
    args = parser.parse_args(argv)
    steps = 4 if args.quick else args.steps
    factors = [(label, changed, models) for label, changed, models in FACTORS] + (
        [(label, changed, None) for label, changed in SENSOR_FACTORS] if args.sensor_factors else [])
    if args.factor is not None:
        unknown = set(args.factor) - {label for label, _, _ in factors}
        if unknown:
            parser.error(f"--factor: no row {sorted(unknown)[0]!r}; the rows: "
                         + ", ".join(repr(label) for label, _, _ in factors))
        factors = [f for f in factors if f[0] in args.factor]
    print(f"mass_aware, {steps} steps asked, margin {args.margin * 1e3:g} mm; reference {REFERENCE}, the walk's mu, "
          "no joint losses\n(CoP - delta in mm: RMS/p99/max without 20 ms after each landing, max all over every "
          "sample; foot pitch max in rad; double: samples in double support)")
    for name in args.model:
        print(f"{name}\n{HEADER}", flush=True)
        for label, changed, models in factors:
            if models is None or name in models:
                print(walk(name, label, changed, args.margin, steps), flush=True)


if __name__ == "__main__":
    main()
