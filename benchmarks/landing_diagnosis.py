"""Why the sensing robot falls at its landings (issue 32, docs/ROBUST.md): one family of sensing walks,
each variant changing one thing the walk reads, the steps walked summed over the family.

The family: articulated_biped (or --model), the floating plant on the tuned stiff contact (where the
grid's falls are at landings), the default senses at 1 kHz, the controller's observer on, 20 steps
asked, over margins 0, 0.5, 1, 1.5 and 2 mm times v_ref x0.9, 0.95, 1, 1.05 and 1.1: 25 walks.

Variants (a diagnosis, not a controller: the "true" ones hand a servo MuJoCo's state, which no robot
has):

- ``default``: the robot as it is;
- ``encoders 16 bit``, ``16 bit, no latency``: better senses for everything;
- ``servos on the truth``: both servos outside the law (the trunk's pitch, the swing foot's level)
  read MuJoCo's state at every step, the law still its senses;
- ``swing foot servo on the truth``: that servo alone, held over the sample; ``..., a sample late``:
  the truth of the last sample;
- ``trunk servo on the truth``: the other servo alone.

    python benchmarks/landing_diagnosis.py [--model articulated_biped] [--variants NAME ...] [--workers 2]

prints per variant the walks that walked all 20 steps, the steps walked in all (of 500) and the
events that ended the others."""
import argparse
import itertools
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

from zmpkit.runtime import mujoco as zm, walk
from zmpkit.runtime.mujoco import measurement

MARGINS = (0.0, 0.0005, 0.001, 0.0015, 0.002)
SPEEDS = (0.9, 0.95, 1.0, 1.05, 1.1)
STEPS = 20


def _levels(which):
    """Sensed.levels with the swing foot's part, the trunk's, or both MuJoCo's (``which``)."""
    sensed = measurement.Sensed.levels

    def levels(self):
        got, true = sensed(self), self.plant.true_levels()
        if which == "foot_late":
            last, self._last = getattr(self, "_last", true), true
            return (*got[:2], *last[2:])
        return (*true[:2], *got[2:]) if which == "trunk" else (*got[:2], *true[2:])
    return levels


VARIANTS = {
    "default": ({}, None),
    "encoders 16 bit": (dict(encoder_bits=16), None),
    "16 bit, no latency": (dict(encoder_bits=16, latency=0), None),
    "servos on the truth": ({}, "all"),
    "swing foot servo on the truth": ({}, "foot"),
    "swing foot servo on the truth, a sample late": ({}, "foot_late"),
    "trunk servo on the truth": ({}, "trunk"),
}


def one(args):
    """(steps walked, event) of one walk of the family under a variant."""
    name, variant, margin, speed = args
    senses, servo = VARIANTS[variant]
    options = {}
    if servo == "all":
        measurement.Sensed.levels = lambda self: None  # the servos then read MuJoCo's state at every step
        options["native"] = False
    elif servo is not None:
        measurement.Sensed.levels = _levels(servo)
        options["native"] = False
    v_ref = speed * walk.walk_options(name)["v_ref"]
    try:
        r = zm.simulate(name, steps=STEPS, sensors=zm.Sensors(**senses), contact="stiff", margin=margin,
                        v_ref=v_ref, **options)
    except ValueError:
        return 0, "refused"
    return r.steps, "none" if r.event is None else r.event[0]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="articulated_biped")
    parser.add_argument("--variants", nargs="+", choices=tuple(VARIANTS), default=tuple(VARIANTS))
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    family = list(itertools.product(MARGINS, SPEEDS))
    print(f"{args.model}: {len(family)} sensing walks on the stiff contact, {STEPS} steps asked "
          f"(margins {MARGINS} m x v_ref {SPEEDS})")
    print(f"{'variant':46s} {'walked':>8s} {'steps':>9s}  events  wall s")
    for variant in args.variants:
        begun = time.perf_counter()
        with ProcessPoolExecutor(args.workers) as pool:  # a fresh pool: each variant's patch its own
            out = list(pool.map(one, [(args.model, variant, m, s) for m, s in family]))
        walked = sum(steps == STEPS for steps, _ in out)
        events = dict(Counter(event for _, event in out if event != "none"))
        print(f"{variant:46s} {walked:>3d} / {len(out):<3d} {sum(s for s, _ in out):>4d} / {STEPS * len(out):<4d} "
              f"{events}  {time.perf_counter() - begun:.0f}")


if __name__ == "__main__":
    main()
