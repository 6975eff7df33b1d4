"""What a MuJoCo walk's controller reads at each control sample (issue 31): the plant's true state
(``sensors`` None, as before), or only what the robot's sensors measure (:class:`Sensed`), the
true state recorded beside it. The driver calls one of them once per control sample; what differs
between plants (the stance-rooted export, the floating one) is how joint values become zmpkit's
(q, dq), a function the plant hands in."""
from __future__ import annotations

import numpy as np

from .. import _zmpkit
from .engine import import_mujoco
from .sensors import Senses, sensors_option

TRUE_STATE = ("q_true", "dq_true")  # recorded beside q and dq where the controller senses (a value per coordinate) ...
TRUE_COLUMNS = (*TRUE_STATE, "cop_true")  # ... and MuJoCo's CoP beside the sole sensor's


def stance_rooted_state(leg, joints, values, rates, q_guess):
    """The stance-rooted export's (q, dq) of measured joint ``values`` and ``rates`` {joint: value}: the
    compiled NAME_joint_state (the rollouts' Newton on the joint map, as read_state) of the derived
    chain's ``joints``. The IMU's pitch does not enter: that plant's stance foot is its frame."""
    s, ds = np.array([values[j] for j in joints]), np.array([rates[j] for j in joints])
    _, q, dq = _zmpkit.joint_state(leg.name, np.asarray(q_guess, float), s, ds, leg.p)
    return q, dq


def stance_rooted_feet(mj, leg, swings):
    """The stance-rooted export's feet for :class:`Senses`: {label: (body, its mass, the ankle
    height)}, labelled by role as its bodies are (``swings``: it has a swing foot)."""
    height = float(np.atleast_1d(leg.mjcf_geometry()[6])[0])
    bodies = {"stance": "foot", **({"swing": "swing_foot"} if swings else {})}
    return {label: (body, float(mj.body_mass[mj.body(body).id]), height) for label, body in bodies.items()}


class TrueState:
    """The controller reads the ``plant``'s true state (its ``read``), as before issue 31."""
    columns = ()

    def __init__(self, plant):
        self.plant = plant

    def start(self):
        pass

    def landing(self, landed, q_before, q_guess):
        """(q, dq, the new stance ankle's world x) the controller begins a step from after a support
        exchange: the plant's ``landed`` state and its foot."""
        return (*landed, self.plant.planted)

    def sample(self, q_guess):
        """(the controller's q, dq; the record's columns beside them)."""
        return (*self.plant.read(q_guess), {})

    def levels(self):
        """None: the plant's servos read MuJoCo's true state at every step, as before issue 31."""
        return None

    def swing_load(self, m):
        """The swing sole's load the touchdown reads: MuJoCo's contact (``m``: the plant's measurement)."""
        return m.swing_load

    def sense(self):
        return None


class Sensed:
    """The controller reads the robot's sensors under the :class:`sensors.Sensors` ``spec`` every
    ``period`` s (:class:`Senses` of the ``plant``'s ``sensor_feet`` and ``sensor_names``), the joint
    values made zmpkit's (q, dq) by the plant's ``sensed_state``; the plant's ``read`` gives the true
    state for the record.

    Each sample's readings are the plant's at the sample's start: MuJoCo evaluates the sensors in its
    forward pass, which mj_step makes before it integrates, so :meth:`sample` makes one (under the
    forces still held from the last sample: what the force sensors carry then). The reading is
    therefore the state at the sample's instant t = k dt, before its first step: the encoders, the
    IMU and the soles' wrenches of that qpos and qvel under the previous sample's ctrl. It changes
    nothing of the motion: mj_step's own forward pass recomputes the same from the same state (the
    native loop does not recompute it: its first step reuses the pass's position and velocity
    stages, loop.c's step1_after_forward, to the bit)."""
    columns = TRUE_COLUMNS

    def __init__(self, spec, plant, period):
        self.plant, self.mujoco = plant, import_mujoco()
        self.senses = Senses(spec, plant.mj, plant.sensor_feet(), period, plant.sensor_names())
        self.q_true, self.reading = None, None
        self.foot = plant.planted  # the stance ankle's world x as the robot knows it: the start's

    def start(self):
        self.mujoco.mj_forward(self.plant.mj, self.plant.data)
        return self.senses.start(self.plant.data)

    def landing(self, landed, q_before, q_guess):
        """(q, dq, the new stance ankle's world x) the controller begins a step from, from its senses
        alone: the foot by its own kinematics (the old stance ankle's x plus the swing foot's from it
        at ``q_before``, the last measured state), the state from the last reading in the new stance
        foot's frame. A plant that renames its joints at the exchange (the stance-rooted tree,
        rerooted: its joints are the other leg's, its feet's roles swapped) begins the latency's
        queue and the rate filter again there, from its state (:meth:`Senses.start`); the floating
        plant's sensors go on."""
        del landed  # the plant's: not the controller's to read
        self.foot += float(self.plant.model.swing_foot(q_before)[0])
        r = self.start() if self.plant.renames_joints else self.reading
        return (*self.plant.sensed_state(r.joints, r.rates, self.trunk_pitch(r), r.pitch_rate, q_guess), self.foot)

    def trunk_pitch(self, reading):
        """The trunk's pitch of a reading: the IMU's less its frame's turn on the trunk (the plant's ``imu_turn``)."""
        return reading.pitch - self.plant.imu_turn

    def sample(self, q_guess):
        plant = self.plant
        self.mujoco.mj_forward(plant.mj, plant.data)
        self.reading, true = self.senses.read(plant.data)
        r = self.reading
        q, dq = plant.sensed_state(r.joints, r.rates, self.trunk_pitch(r), r.pitch_rate, q_guess)
        q_true, dq_true = plant.read(q_guess if self.q_true is None else self.q_true)
        self.q_true = q_true
        return q, dq, {"q_true": q_true, "dq_true": dq_true}

    def levels(self):
        """(trunk pitch, its rate, the swing foot's pitch, its rate) the plant's servos hold over the
        sample: the IMU's, and the swing foot's by the encoders' kinematics (:meth:`Senses.foot_pitch`)."""
        r = self.reading
        foot = self.senses.foot_pitch(r, self.plant.sole_labels[1]) if len(self.senses.feet) > 1 else (0.0, 0.0)
        return (self.trunk_pitch(r), r.pitch_rate, *foot)

    def swing_load(self, m):
        """The swing sole's normal force as its sensor delivered it this sample."""
        return self.reading.soles[self.plant.sole_labels[1]].normal

    def sense(self):
        """The stance sole as its sensor reads it now (called after mj_step's forward pass: this
        sample's forces), with its noise, undelayed: the CoP the robot records for the instant."""
        return self.senses.record(self.plant.data, self.plant.sole_labels[0])


def measurement(sensors, plant, period):
    """The controller's reader for a walk's ``sensors`` option (None: the true state) on ``plant``."""
    sensors = sensors_option(sensors)
    return TrueState(plant) if sensors is None else Sensed(sensors, plant, period)
