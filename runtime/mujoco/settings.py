"""The MuJoCo side's fixed figures: the bodies' least masses and inertia, the sole, the contact's
defaults and MuJoCo's own limits, the step, and the thresholds of the closed loops' events.

The contact (issue 31): by default MuJoCo's own, what a user's robot file has (the export writes no
solref, solimp or noslip_iterations, so MuJoCo's defaults apply: solref (0.02, 1), solimp (0.9,
0.95, 1 mm), no noslip; friction 1, MuJoCo's too), and its default pyramidal cone. The tuned stiff
contact, ``contact="stiff"`` (CONTACT, the issue 10 prototype's figures, verified by the tests):
``solref`` (0.002, 1), ``solimp`` (0.99, 0.999, width 1e-6), ``noslip_iterations`` 10, friction 1;
on it the walks are model-exact. Its impedance width is ours: the issue's prototype did not say it,
and MuJoCo's default (1 mm, far more than the micrometre penetrations here) leaves the articulated
foot pitching 8e-4 rad and the prismatic CoP 1 mm off; 1e-6 gives 7e-5 rad and 0.1 mm (see
tests/runtime/mujoco/test_mujoco.py). Timestep 0.25 ms, Euler, with either contact.
"""
LINK_MASS = 1e-3  # kg: a massless leg's link (the 1 g links; MuJoCo needs mass on every moving body)
FOOT_MASS = 1e-3  # kg: the stance foot (its weight is taken off the CoP; MuJoCo's contact softness grows as it lightens)
FILLER_MASS = 1e-6  # kg: a biped's body without declared mass: negligible against its legs
INERTIA_FLOOR = 1e-10  # kg m^2: the least rotational inertia of a moving body (MuJoCo's check)
SOLE_THICKNESS = 0.01  # m
SOLE_HALF_WIDTH = 0.02  # m, across the plane of motion
CONTACT = dict(solref=(0.002, 1.0), solimp=(0.99, 0.999, 1e-6), noslip_iterations=10, friction=1.0)  # "stiff"
CONTACTS = {"default": {}, "stiff": CONTACT}  # the named contacts: what each writes (MuJoCo's defaults the rest)
DEFAULT_CONTACT = "default"
# The named contacts whose MuJoCo step restores each contact's Jdot qdot (runtime/mujoco/contact_bias.py):
# part of the tuned contact, not of MuJoCo as users have it (an explicit solref etc. over "stiff" keeps it;
# contact="default" and an attached user's file step as MuJoCo's own mj_step)
RESTORES_BIAS = ("stiff",)
CONES = ("pyramidal", "elliptic")  # MuJoCo's friction cones (<option cone>), its default first
# MuJoCo's own limits (mjMINIMP, mjMAXIMP, mjMINMU in mjmodel.h; checked against the module by the
# tests): it clamps solimp's dmin, dmax and midpoint into [MIN_IMPEDANCE, MAX_IMPEDANCE] and raises a
# contact's friction to MIN_FRICTION, so a value outside would run as another, silently: refused
MIN_IMPEDANCE, MAX_IMPEDANCE, MIN_FRICTION = 1e-4, 0.9999, 1e-5
SOLIMP_TAIL = (0.5, 2.0)  # MuJoCo's midpoint and power where solimp gives three values
# A coordinate limit's impedance: MuJoCo's hardest (d = MAX_IMPEDANCE at every depth). Its softness
# is (1 - d) / d times each limit row's inverse inertia at qpos0, which along almost massless links is
# far more than the heavy trunk's that the limits hold: with the contact's dmax 0.999 a dropped
# two-link leg locked by both limits sagged 0.16 rad, with 0.9999 0.04 rad (the relative knee alone
# 29 -> 11 mrad at 13 rad/s)
LIMIT_SOLIMP = (MAX_IMPEDANCE, MAX_IMPEDANCE, 1e-6, *SOLIMP_TAIL)
INT_MAX = 2 ** 31 - 1  # noslip_iterations is a C int in MuJoCo
TIMESTEP = 2.5e-4  # s: MuJoCo's step, and the controller's period
CONTACT_SETTLE = 2e-3  # s: the CoP figures are also given without this long after a change of contact set
BASE = ("foot_x", "foot_z", "foot_pitch")
SWING_ANKLE = "swing_ankle"  # a biped's MuJoCo-only joint: the swing foot's hinge, servoed level
SWING_FOOT_OMEGA = 1000.0  # rad/s: the swing ankle's level-holding servo (critically damped)
TRUNK_PITCH_OMEGA = 1000.0  # rad/s: the floating trunk's pitch servo at the stance hip (critically damped)
# The servos' rates follow the interval at which they are updated (plants._Plant.hold_servos_every): each
# runs at min(its omega above, SERVO_RATE / (period (1 + LATENCY_PERIODS latency))), period MuJoCo's step
# where a servo reads MuJoCo's state at every step, the control period where it holds the senses'
# reading over a sample. The two
# omegas were tuned at the 0.25 ms step (omega period = 0.25, so every 0.25 ms walk is unchanged);
# a sampled critically damped servo at 1000 rad/s held over 1 ms with a sample of latency is
# unstable (articulated_biped, floating, the default senses at 1 kHz: its heel lifted at 0.061 s)
SERVO_RATE = 0.25  # rad: the servos' omega times their update period, at most
# A sample of the senses' latency counts as LATENCY_PERIODS update periods more (issue 32): at 1 kHz with
# the default one sample, 100 rad/s. Measured, articulated_biped's sensing walk (floating, stiff contact,
# margin 0, its observer on, 20 steps asked): at 100 rad/s it walks 20; at 250 (no allowance) its swing
# foot scuffed at 0.162 s; at 40 it tipped at 4.961 s. Such a walk lives at the sole's edge: it decides
# between settings only as far as one walk can (docs/ROBUST.md judges by families of walks)
LATENCY_PERIODS = 1.5
# The controller's state observer under the senses (the rollout's option observer): its bandwidth w
# times the control period, w dt (100 rad/s at 1 kHz: its angle gain sqrt(2) w dt is 0.14, its rate
# gain (w dt)^2 0.01), so that the encoders' quantum of 1.5 mrad moves the rate the law reads by about
# 0.015 rad/s, not the rate filter's 0.4: on the filter's rates the law's feedback jumped delta across
# the sole. Measured on the same walk: 100 and 120 rad/s walk 20; 80, 160 and 200 fall in the 5th, 2nd
# and 2nd step (tip at 2.299 s, foot_lift at 0.440 s, tip at 0.473 s)
OBSERVER_W_DT = 0.1
SENSING_PERIOD = 1e-3  # s: a sensing walk's control period unless one is given (issue 31: 1 kHz by default)
SINK = 3e-5  # m: the swing path ends this far below the ground, so that the landing foot takes load
LANDING_PHASE = 0.9  # support is exchanged once the path is this far through the step ...
LANDING_LOAD = 0.01  # ... and the swing sole carries this share of the robot's weight
LANDING_SETTLE = 0.02  # s: the CoP's RMS and 99th percentile leave out this long after each landing
TIP_PITCH = 0.02  # rad: the stance foot pitching further has tipped (event tip)
SLIP = 1e-3  # m: the stance foot sliding further in one step has slipped (event slip)
