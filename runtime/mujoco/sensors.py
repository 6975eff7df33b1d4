"""The robot's senses (issue 31): what a robot measures of itself, each with its declared resolution,
noise and latency, read from the MJCF's sensors (runtime/mujoco/mjcf_sensors.py) once per control
sample.

- Encoders: a hinge's angle quantised to 2**encoder_bits counts a revolution, a slide's length to
  ``slide_resolution``, after Gaussian noise. Their rates are the controller's own estimate, not
  MuJoCo's qvel: the backward difference of the delivered (quantised, late) values over the control
  period T, low-passed to first order at ``rate_cutoff`` f_c (:class:`RateFilter`:
  v_k = a v_{k-1} + (1 - a) (x_k - x_{k-1}) / T, a = exp(-2 pi f_c T), the zero-order-hold
  discretisation of 1 / (1 + s / (2 pi f_c)); its delay at low frequency is a T / (1 - a), 2.7 ms
  at 50 Hz and 1 kHz).
- The trunk IMU: the trunk's pitch from its orientation quaternion (:func:`quaternion_pitch`) and its
  pitch rate from the gyro, each with Gaussian noise.
- Each sole's force/torque sensor: the leg's force and moment on the foot at the ankle, with noise,
  give the sole's normal force and centre of pressure (:func:`sole`, a static foot).
- Latency: every reading is delivered ``latency`` control samples late (:class:`Delay`).

The noise is a numpy Generator of ``seed``: one draw per channel and sample whatever the sigmas, so
a run is reproduced exactly and one channel's sigma changes no other channel's draws."""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .. import options as checks
from .mjcf_sensors import IMU, ankle_site, encoder, foot_sensors

NOISY = ("encoder", "slide", "imu_pitch", "imu_rate", "force", "torque")  # the channels a noise sigma is given for
ENCODER_BITS, LATENCY, RATE_CUTOFF = 12, 1, 50.0  # the defaults: 4096 counts a revolution, one sample late, Hz
SLIDE_RESOLUTION = 1e-5  # m a count of a slide's encoder (a linear scale's 10 um)


@dataclass(frozen=True)
class Sensors:
    """The senses a walk gives its controller: ``encoder_bits`` (8..24) counts a revolution of
    every hinge encoder, ``slide_resolution`` [m] of a slide's, ``noise`` {channel: sigma >= 0}
    (channels NOISY; rad, m, rad, rad/s, N, N m; default 0), ``latency`` (0..10 control samples),
    ``rate_cutoff`` [Hz] of the rate filter, ``seed`` of the noise. Checked when made
    (runtime.options): a bad value is one ValueError naming it."""
    encoder_bits: int = ENCODER_BITS
    slide_resolution: float = SLIDE_RESOLUTION
    noise: dict = field(default_factory=dict)
    latency: int = LATENCY
    rate_cutoff: float = RATE_CUTOFF
    seed: int = 0

    def __post_init__(self):
        checks.whole("encoder_bits", self.encoder_bits, 8, 24)
        checks.number("slide_resolution", self.slide_resolution, 0.0, 1.0, strict=True)
        checks.whole("latency", self.latency, 0, 10)
        checks.number("rate_cutoff", self.rate_cutoff, 0.0, None, strict=True)
        checks.whole("seed", self.seed, 0, 2 ** 63 - 1)
        if not isinstance(self.noise, dict):
            raise ValueError(f"option 'noise' must be a dict {{sensor: sigma}} of sensors {NOISY}, got {self.noise!r}")
        for key, sigma in self.noise.items():
            checks.choice("noise", key, NOISY)
            checks.number(f"noise {key}", sigma, 0.0)
        object.__setattr__(self, "noise", MappingProxyType({key: float(self.noise.get(key, 0.0)) for key in NOISY}))

    @property
    def angle_resolution(self):
        return 2 * math.pi / 2 ** self.encoder_bits


def sensors_option(value):
    """A walk's ``sensors`` option: None (the controller reads the plant's true state) or a
    :class:`Sensors`."""
    if value is None or isinstance(value, Sensors):
        return value
    raise ValueError(f"option 'sensors' must be None or a runtime.mujoco.Sensors, got {value!r}")


def quantise(value, resolution):
    """``value`` read as a whole number of counts of ``resolution`` (the nearest)."""
    return np.round(np.asarray(value, float) / resolution) * resolution


def quaternion_pitch(quat):
    """The turn about y (zmpkit's angle sign: z turned towards +x) of the frame with unit quaternion
    (w, x, y, z): atan2(R[0, 2], R[0, 0]) of its rotation matrix, as runtime.mujoco.pitch reads a body."""
    w, x, y, z = quat
    return math.atan2(2 * (x * z + w * y), 1 - 2 * (y * y + z * z))


@dataclass(frozen=True)
class Sole:
    """A sole as its force/torque sensor sees it: ``load`` the robot's push on it (its normal force
    less the foot's own weight, as contact_pressure(..., body) has it), ``cop`` the centre of
    pressure of that load from the ankle along the foot [m], ``normal`` the sole's normal force
    (the load and the foot's weight)."""
    load: float
    cop: float
    normal: float


def sole(force, moment, mass, gravity, ankle_height):
    """The :class:`Sole` of a foot at rest, flat, from the leg's force (f_x, f_z) and moment m_y on
    it at the ankle in the foot's frame (MuJoCo's: x forward, z up, moment about +y, r_z f_x - r_x f_z).
    The load is -f_z; its centre of pressure c on the sole, ``ankle_height`` h below the ankle, is
    where the leg's force has no moment: m_y + h f_x + c f_z = 0. ``mass`` and ``gravity`` [m/s^2]
    are the foot's declared mass and g: normal = -f_z + mass g. No load: the centre of pressure is NaN."""
    fx, fz = force
    load = -float(fz)
    cop = -(float(moment) + ankle_height * float(fx)) / float(fz) if load > 0 else math.nan
    return Sole(load, cop, load + mass * gravity)


class RateFilter:
    """The controller's rate of a signal sampled every ``period`` s: the backward difference,
    low-passed to first order at ``cutoff`` Hz (the module's docstring), starting from value ``x0``
    and rate ``v0`` (the walk's declared start, which the controller knows)."""

    def __init__(self, period, cutoff, x0, v0):
        self.period, self.a = period, math.exp(-2 * math.pi * cutoff * period)
        self.x, self.v = np.array(x0, float), np.array(v0, float)

    def __call__(self, x):
        x = np.asarray(x, float)
        self.v = self.a * self.v + (1 - self.a) * (x - self.x) / self.period
        self.x = x
        return self.v


class Delay:
    """A reading delivered ``samples`` calls late: until that many have come, the first one."""

    def __init__(self, samples):
        self.samples, self.queue = samples, deque()

    def __call__(self, reading):
        if not self.queue:
            self.queue.extend([reading] * self.samples)
        self.queue.append(reading)
        return self.queue.popleft()


def foot_path(mj, foot, site, encoders):
    """How a planar tree's foot body ``foot`` is turned from the IMU at ``site``, the bodies between
    them carrying the encoders' joints ``encoders`` (names): (the encoders' indices of the hinges on
    the way, each its axis' sign about y, the fixed turns of the bodies and the site), so the foot's
    pitch is the IMU's + offset + sum sign_j value_j. None where the foot does not hang below the
    IMU's body (a root foot); a hinge on the way without an encoder: ValueError naming it."""
    top, bodies, joints, signs = int(mj.site_bodyid[site]), [int(foot)], [], []
    while bodies[-1] != top:
        if bodies[-1] == 0:
            return None
        bodies.append(int(mj.body_parentid[bodies[-1]]))
    offset = -quaternion_pitch(mj.site_quat[site])
    for body in bodies[:-1]:
        offset += quaternion_pitch(mj.body_quat[body])
        for j in range(mj.njnt):
            if mj.jnt_bodyid[j] == body and mj.jnt_type[j] == 3:  # mjJNT_HINGE
                name = mj.joint(j).name
                if name not in encoders:
                    raise ValueError(f"the hinge {name} between the IMU and a foot has no encoder")
                joints.append(encoders.index(name))
                signs.append(float(np.sign(mj.jnt_axis[j][1])))
    return joints, signs, math.remainder(offset, 2 * math.pi)  # the turns' sum in (-pi, pi]


@dataclass(frozen=True)
class Reading:
    """One control sample's senses: ``joints`` {motor joint: value} and ``rates`` {motor joint: rate},
    the trunk's ``pitch`` and ``pitch_rate``, ``soles`` {foot label: :class:`Sole`}."""
    joints: dict
    rates: dict
    pitch: float
    pitch_rate: float
    soles: dict


class Senses:
    """The sensors of a compiled MJCF ``mj`` (with :func:`mjcf_sensors.add_sensors`' sensors) as a
    controller running every ``period`` s gets them under the :class:`Sensors` ``spec``, and as they
    truly are. ``feet`` {label: (the foot body, its declared mass, its ankle height)}. A sensor the
    spec needs that the MJCF lacks: ValueError "missing sensor NAME in the MJCF".

    :meth:`start` at the walk's start, then :meth:`read` once per control sample: (measured, true)
    :class:`Reading`; the true one has MuJoCo's exact values, the joints' true rates (qvel) and no
    latency. The readings are those of ``data`` as the last forward pass left it."""

    def __init__(self, spec, mj, feet, period):
        self.spec, self.period, self.mj = spec, period, mj
        names = {mj.sensor(i).name for i in range(mj.nsensor)}

        def address(name):
            if name not in names:
                raise ValueError(f"missing sensor {name} in the MJCF")
            return int(mj.sensor(name).adr[0])

        motors = [mj.joint(int(mj.actuator_trnid[a][0])).name for a in range(mj.nu)]
        self.joints = motors
        self.encoders = np.array([address(encoder(j)) for j in motors], int)
        # a hinge's qpos is an angle; the other encoders (slides) read a length
        hinge = np.array([mj.jnt_type[mj.joint(j).id] == 3 for j in motors])  # mjJNT_HINGE
        self.resolution = np.where(hinge, spec.angle_resolution, spec.slide_resolution)
        self.hinge = hinge
        self.dofs = np.array([mj.jnt_dofadr[mj.joint(j).id] for j in motors], int)
        self.quat, self.gyro = (address(name) for name in IMU)
        self.feet = {}
        for label, (body, mass, height) in feet.items():
            force, torque = (address(name) for name in foot_sensors(label))
            site = mj.site(ankle_site(label)).id
            foot = mj.body(body).id
            # the site on the foot reads the leg's force on it; on the leg (a root foot) the foot's on the leg
            sign = 1.0 if mj.site_bodyid[site] == foot else -1.0
            self.feet[label] = (force, torque, site, foot, sign, float(mass), float(height))
        self.gravity = float(-mj.opt.gravity[2])
        imu = int(mj.sensor_objid[mj.sensor(IMU[0]).id])  # the IMU's site
        self.paths = {label: foot_path(mj, foot[3], imu, self.joints) for label, foot in self.feet.items()}
        self.rng = np.random.default_rng(spec.seed)
        self.delay = Delay(spec.latency)
        self.filter = None

    def wrench(self, data, foot):
        """The leg's (force, moment) on the foot at the ankle in the foot's frame: (f_x, f_z), m_y."""
        force, torque, site, body, sign, _, _ = foot
        R = data.xmat[body].reshape(3, 3).T @ data.site_xmat[site].reshape(3, 3)  # site frame -> foot frame
        f = sign * R @ data.sensordata[force:force + 3]
        m = sign * R @ data.sensordata[torque:torque + 3]
        return f[[0, 2]], m[1]

    def _true(self, data):
        soles = {}
        wrenches = {}
        for label, foot in self.feet.items():
            wrenches[label] = self.wrench(data, foot)
            soles[label] = sole(*wrenches[label], foot[5], self.gravity, foot[6])
        joints = data.sensordata[self.encoders].copy()
        quat = data.sensordata[self.quat:self.quat + 4]
        reading = Reading(dict(zip(self.joints, joints)), dict(zip(self.joints, data.qvel[self.dofs].copy())),
                          quaternion_pitch(quat), float(data.sensordata[self.gyro + 1]), soles)
        return reading, wrenches

    def _measured(self, true, wrenches):
        """The true reading as the sensors deliver it now (before the latency): noise, then counts."""
        sigma, draw = self.spec.noise, self.rng.standard_normal
        n = len(self.joints)
        noise = draw(n)
        joints = np.array(list(true.joints.values())) + noise * np.where(self.hinge, sigma["encoder"], sigma["slide"])
        joints = quantise(joints, self.resolution)
        pitch = true.pitch + sigma["imu_pitch"] * draw()
        rate = true.pitch_rate + sigma["imu_rate"] * draw()
        soles = {}
        for label, foot in self.feet.items():
            (fx, fz), m = wrenches[label]
            f = np.array([fx, fz]) + sigma["force"] * draw(2)
            soles[label] = sole(f, m + sigma["torque"] * draw(), foot[5], self.gravity, foot[6])
        return joints, pitch, rate, soles

    def foot_pitch(self, reading, label):
        """(pitch, pitch rate) in the world of foot ``label`` as the senses give it: the IMU's plus the
        encoders' hinges from the IMU's body down to the foot (:func:`foot_path`), the rates the filter's."""
        path = self.paths[label]
        if path is None:
            raise ValueError(f"the foot {label!r} does not hang below the IMU: its pitch is not the encoders'")
        joints, signs, offset = path
        values, rates = list(reading.joints.values()), list(reading.rates.values())
        turn = reading.pitch + offset + sum(sign * values[j] for j, sign in zip(joints, signs))
        return turn, reading.pitch_rate + sum(sign * rates[j] for j, sign in zip(joints, signs))

    def start(self, data):
        """At the walk's start (``data`` forward at it): the latency's queue begins afresh and the rate
        filter at the start's true rates v0 (the declared start the controller begins from), its last
        value one period back along them (x0 - v0 T): read at the start, the rates are v0. Returns the
        start's :class:`Reading` as the sensors give it, with those rates."""
        true, wrenches = self._true(data)
        joints, pitch, rate, soles = self._measured(true, wrenches)
        v0 = np.array(list(true.rates.values()))
        self.filter = RateFilter(self.period, self.spec.rate_cutoff, joints - v0 * self.period, v0)
        self.delay = Delay(self.spec.latency)
        return Reading(dict(zip(self.joints, joints)), dict(zip(self.joints, v0)), pitch, rate, soles)

    def read(self, data):
        """(measured, true) :class:`Reading` of this control sample."""
        true, wrenches = self._true(data)
        joints, pitch, rate, soles = self.delay(self._measured(true, wrenches))
        rates = self.filter(joints)
        measured = Reading(dict(zip(self.joints, joints)), dict(zip(self.joints, rates)), pitch, rate, soles)
        return measured, true
