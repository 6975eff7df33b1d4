"""The robustness grid of issue 32, declared: data, not code. Each :class:`Axis` is one way a robot
differs from the controller's model, its range the issue's ("The robustness grid"), its nominal the
robot plant of issue 31 (docs/ROBOT.md: the floating base, the senses at their defaults, the
controller at 1 kHz) on the tuned stiff contact, the declared masses and no joint losses; what each
axis sets in the MuJoCo walk's options is its ``target`` (:mod:`~zmpkit.runtime.robustness_cases`
reads it: the one place a target becomes options).

Targets:

- ``mass:ROLE``: the plant's mass parameters of ROLE (``leg``, ``foot``, ``trunk``; ``trunk_inertia``
  its inertia) against the controller's model, which keeps the declared values (``controller_params``);
  the role's parameters are found from the model's own geometry, never by name
  (:func:`~zmpkit.runtime.robustness_cases.mass_roles`). A ``scale`` axis multiplies them, a
  ``value`` axis sets them;
- ``option:NAME``: the walk's option NAME (``viscous``/``coulomb`` on every joint alike, the ground's
  ``friction``, the ``cone``, the ``contact``); ``gait:NAME`` the gait's NAME scaled;
- ``rate``: the controller's rate [Hz] (``control_dt`` = 1 / rate over MuJoCo's 0.25 ms step);
- ``senses:FIELD``: a field of :class:`~zmpkit.runtime.mujoco.Sensors`; ``noise`` scales :data:`NOISE`;
- ``plant``: ``"attached"`` walks a robot file given to the grid (runtime.mujoco.attach) instead of
  the export; only a one-factor case (the file has its own contact and friction);
- ``push:FIELD``: the walk's ``push`` (runtime.mujoco.simulate): its ``impulse`` (0: none), its
  ``direction``, its ``duration`` (0: one MuJoCo step) and the ``phase`` of step PUSH_STEP it begins
  at, in time: t = (PUSH_STEP + phase) step_length / v_ref, the case's gait.

An axis that means nothing alone (a push's direction, duration or phase without a push) has its
``alongside`` values in its one-factor cases: the largest push.
"""
from __future__ import annotations

from dataclasses import dataclass

STEPS = 20  # steps asked of every case's walk
PUSH_STEP = 4  # a push lands in the fifth step (0-based 4), the walk well under way
PUSH_MAX = 0.3  # N s: the largest push, beside a push's direction, duration or phase varied alone
N_RANDOM = 200  # seeded random combinations by default
CONTROL_TIMESTEP = 2.5e-4  # s: MuJoCo's step under the controller's period (settings.TIMESTEP)
# The sensor noise profile the "sensor_noise" axis scales (Gaussian sigmas, Sensors.noise): the encoder's
# 1e-3 rad is the ("encoder noise to 1e-3 rad"); the others are of a hobby robot's parts, chosen here
NOISE = {"encoder": 1e-3, "slide": 1e-5, "imu_pitch": 1e-3, "imu_rate": 1e-2, "force": 0.05, "torque": 1e-3}


@dataclass(frozen=True)
class Axis:
    """One axis: ``kind`` "scale" / "value" (a real in [low, high]), "whole" (an integer in [low,
    high]) or "choice" (one of ``choices``); ``nominal`` its value in every case that does not vary
    it (None: the model's own, e.g. the declared foot mass, the walk's mu); ``random``: drawn in the
    random combinations."""
    name: str
    doc: str
    unit: str
    kind: str
    target: str
    low: float | None = None
    high: float | None = None
    choices: tuple = ()
    nominal: object = None
    random: bool = True
    alongside: tuple = ()  # (axis, value) pairs its one-factor cases set too

    @property
    def ends(self):
        """The one-factor values: the range's two ends, or every choice."""
        return self.choices if self.kind == "choice" else (self.low, self.high)


AXES = (
    Axis("leg_mass", "the plant's leg masses over the controller's", "x", "scale", "mass:leg", 0.8, 1.2, nominal=1.0),
    Axis("foot_mass", "each foot's mass in the plant (the controller keeps the declared)", "kg", "value",
         "mass:foot", 0.001, 0.030),
    Axis("trunk_mass", "the plant's trunk mass over the controller's", "x", "scale", "mass:trunk", 0.8, 1.2,
         nominal=1.0),
    Axis("trunk_inertia", "the plant's trunk inertia over the declared", "x", "scale", "mass:trunk_inertia",
         0.7, 1.3, nominal=1.0),
    Axis("damping", "viscous damping of every joint", "N m s/rad", "value", "option:viscous", 0.0, 0.05,
         nominal=0.0),
    Axis("frictionloss", "Coulomb friction of every joint", "N m", "value", "option:coulomb", 0.0, 0.02,
         nominal=0.0),
    Axis("friction", "the ground's friction coefficient", "", "value", "option:friction", 0.4, 1.0),
    Axis("cone", "MuJoCo's friction cone", "", "choice", "option:cone", choices=("pyramidal", "elliptic"),
         nominal="pyramidal"),
    Axis("contact", "MuJoCo's contact: the tuned stiff one or MuJoCo's default", "", "choice", "option:contact",
         choices=("stiff", "default"), nominal="stiff"),
    Axis("control_rate", "the controller's rate", "Hz", "choice", "rate", choices=(1000, 500), nominal=1000),
    Axis("encoder_bits", "encoder counts a revolution, as bits", "bits", "whole", "senses:encoder_bits", 10, 14,
         nominal=12),
    Axis("sensor_noise", "every sensor's noise, a share of the profile NOISE", "x", "value", "senses:noise",
         0.0, 1.0, nominal=0.0),
    Axis("latency", "the senses' delay", "samples", "whole", "senses:latency", 1, 2, nominal=1),
    Axis("v_ref", "the gait's speed over the model's", "x", "scale", "gait:v_ref", 0.8, 1.2, nominal=1.0),
    Axis("step_length", "the gait's step length over the model's", "x", "scale", "gait:step_length", 0.8, 1.2,
         nominal=1.0),
    Axis("push", "a horizontal push on the trunk (0: none)", "N s", "value", "push:impulse", 0.05, PUSH_MAX,
         nominal=0.0),
    Axis("push_direction", "the push's direction", "", "choice", "push:direction", choices=("forward", "backward"),
         nominal="forward", alongside=(("push", PUSH_MAX),)),
    Axis("push_duration", "the push in one MuJoCo step (0) or spread over 20 ms", "s", "choice", "push:duration",
         choices=(0.0, 0.02), nominal=0.0, alongside=(("push", PUSH_MAX),)),
    Axis("push_phase", "when in its step the push begins (0 the step's start, 1 its end)", "", "value",
         "push:phase", 0.0, 1.0, nominal=0.5, alongside=(("push", PUSH_MAX),)),
    Axis("plant", "the robot: the export, or a robot file given (attached)", "", "choice", "plant",
         choices=("export", "attached"), nominal="export", random=False),
)
