"""The robot's senses (issue 31): what a robot measures of itself, each with its declared resolution,
noise and latency, read from the MJCF's sensors (runtime/mujoco/mjcf_sensors.py) once per control
sample. This module is the spec (:class:`Sensors`, checked here) and the Python face of the models,
which exist once, in C (runtime/mujoco/native/senses.c, which says each model): both MuJoCo loops run
them, the native one directly and the Python one through :class:`Senses` (ctypes), so a sensing walk
is the same, draw for draw, in either.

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

The noise is senses.c's own seeded generator (xoshiro256** seeded by splitmix64, Box-Muller
normals): one draw per channel and sample whatever the sigmas, so a run is reproduced exactly and
one channel's sigma changes no other channel's draws."""
from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .. import options as checks
from .mjcf_sensors import IMU, encoder, foot_sensors
from .native import library

NOISY = ("encoder", "slide", "imu_pitch", "imu_rate", "force", "torque")  # the channels a noise sigma is given for
ENCODER_BITS, LATENCY, RATE_CUTOFF = 12, 1, 50.0  # the defaults: 4096 counts a revolution, one sample late, Hz
SLIDE_RESOLUTION = 1e-5  # m a count of a slide's encoder (a linear scale's 10 um)
LIMITS = dict(joints=16, feet=2)  # senses.h's ZK_SENSE_JOINTS, ZK_SENSE_FEET
OBJ_SITE = 6  # mjtObj's mjOBJ_SITE (the runtime imports MuJoCo only where a walk runs)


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



def _c(values, dtype=float):
    array = np.ascontiguousarray(values, dtype)
    return array, array.ctypes.data


def _sole(values):
    """The :class:`Sole` of senses.c's (load, cop, normal); no load: its cop math.nan, as a Python
    sole has it (one NaN, so equal readings compare equal)."""
    load, cop, normal = map(float, values)
    return Sole(load, math.nan if math.isnan(cop) else cop, normal)


@dataclass(frozen=True)
class SensorNames:
    """The names in an MJCF of the sensors :class:`Senses` reads: ``encoders`` {motor joint: its
    jointpos sensor}, ``imu`` (its framequat, its gyro), ``feet`` {label: (force sensor, torque sensor)}."""
    encoders: object  # a mapping, or None: every motor joint's the exports' (mjcf_sensors.encoder)
    imu: tuple
    feet: dict

    def encoder(self, joint):
        return encoder(joint) if self.encoders is None else self.encoders[joint]


def export_names(feet):
    """The exports' :class:`SensorNames` (runtime/mujoco/mjcf_sensors.py's naming) of the feet labelled ``feet``."""
    return SensorNames(None, IMU, {label: foot_sensors(label) for label in feet})


def quantise(value, resolution):
    """``value`` read as a whole number of counts of ``resolution`` (the nearest; senses.c's zk_quantise)."""
    quantised = library().zk_quantise
    out = np.array([quantised(float(v), float(resolution)) for v in np.ravel(value)])
    return out.reshape(np.shape(value)) if np.ndim(value) else float(out[0])


def quaternion_pitch(quat):
    """The turn about y (zmpkit's angle sign: z turned towards +x) of the frame with unit quaternion
    (w, x, y, z): atan2(R[0, 2], R[0, 0]) of its rotation matrix, as runtime.mujoco.pitch reads a body."""
    return library().zk_quaternion_pitch(_c(quat)[1])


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
    out, at = _c(np.zeros(3))
    library().zk_sole(float(force[0]), float(force[1]), float(moment), float(mass), float(gravity),
                      float(ankle_height), at)
    return _sole(out)


class RateFilter:
    """The controller's rate of a signal sampled every ``period`` s: the backward difference,
    low-passed to first order at ``cutoff`` Hz (the module's docstring), starting from value ``x0``
    and rate ``v0`` (the walk's declared start, which the controller knows)."""

    def __init__(self, period, cutoff, x0, v0):
        self.period, self.a = period, math.exp(-2 * math.pi * cutoff * period)
        (self.x, self._x), (self.v, self._v) = _c(np.array(x0, float).copy()), _c(np.array(v0, float).copy())

    def __call__(self, x):
        library().zk_rate_filter(len(self.x), self.a, self.period, self._x, self._v, _c(x)[1])
        return self.v.copy()


class Delay:
    """A reading (a number or a vector of them) delivered ``samples`` calls late: until that many
    have come, the first one."""

    def __init__(self, samples):
        self.samples, self.queue, self.state = samples, None, _c(np.zeros(2, np.int64))

    def __call__(self, reading):
        value = np.atleast_1d(np.asarray(reading, float))
        if self.queue is None:
            self.queue = _c(np.zeros((self.samples + 1) * value.size))
        out = _c(np.zeros(value.size))
        library().zk_delay(self.queue[1], value.size, self.samples, self.state[1], _c(value)[1], out[1])
        return out[0] if np.ndim(reading) else float(out[0][0])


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
    truly are: senses.c's models on a state of their own (:attr:`state`, which the native loop
    carries on). ``feet`` {label: (the foot body, its mass, its ankle height)}; ``names`` the
    :class:`SensorNames` of the MJCF's sensors (default the exports', :func:`export_names`). A sensor
    the spec needs that the MJCF lacks: ValueError "missing sensor NAME in the MJCF".

    :meth:`start` at the walk's start, then :meth:`read` once per control sample: (measured, true)
    :class:`Reading`; the true one has MuJoCo's exact values, the joints' true rates (qvel) and no
    latency. The readings are those of ``data`` as the last forward pass left it."""

    def __init__(self, spec, mj, feet, period, names=None):
        self.spec, self.period, self.mj = spec, period, mj
        names = export_names(feet) if names is None else names
        present = {mj.sensor(i).name for i in range(mj.nsensor)}

        def address(name):
            if name not in present:
                raise ValueError(f"missing sensor {name} in the MJCF")
            return int(mj.sensor(name).adr[0])

        motors = [mj.joint(int(mj.actuator_trnid[a][0])).name for a in range(mj.nu)]
        if len(motors) > LIMITS["joints"] or len(feet) > LIMITS["feet"]:
            raise ValueError(f"the senses read at most {LIMITS['joints']} motor joints and {LIMITS['feet']} feet, "
                             f"the MJCF has {len(motors)} and {len(feet)}")
        self.joints, self.labels = motors, list(feet)
        ids = [mj.joint(j).id for j in motors]
        quat, gyro = (address(name) for name in names.imu)
        ints, reals = [len(motors), len(feet), spec.latency, quat, gyro], [
            period, spec.rate_cutoff, float(-mj.opt.gravity[2]), *(spec.noise[key] for key in NOISY)]
        for j, joint in zip(ids, motors):
            hinge = mj.jnt_type[j] == 3  # mjJNT_HINGE: its qpos an angle; the other encoders (slides) a length
            ints += [address(names.encoder(joint)), mj.jnt_dofadr[j], mj.jnt_qposadr[j], int(hinge)]
            reals.append(spec.angle_resolution if hinge else spec.slide_resolution)
        imu = mj.sensor(names.imu[0])
        if imu.objtype[0] != OBJ_SITE:  # the foot's pitch is the IMU's and the hinges' from its site down
            raise ValueError(f"the IMU's framequat {names.imu[0]} is not at a site")
        imu = int(imu.objid[0])
        self.feet = {}
        for label, (body, mass, height) in feet.items():
            force, torque = (address(name) for name in names.feet[label])
            site = int(mj.sensor(names.feet[label][0]).objid[0])  # a force sensor is at a site: the ankle's
            foot = body if isinstance(body, int) else mj.body(body).id
            # the site on the foot reads the leg's force on it; on the leg (a root foot) the foot's on the leg
            sign = 1.0 if mj.site_bodyid[site] == foot else -1.0
            path = foot_path(mj, foot, imu, motors)
            self.feet[label] = (foot, float(mass), float(height), path is not None)
            ints += [force, torque, site, foot, -1 if path is None else len(path[0])]
            reals += [sign, float(mass), float(height), 0.0 if path is None else path[2]]
            for joint, turn in zip(*(path or ((), ()))[:2]):
                ints.append(joint)
                reals.append(turn)
        lib = self.lib = library()
        self.state = ctypes.create_string_buffer(lib.zk_senses_bytes())
        lib.zk_senses_init(self.state, _c(ints, np.int64)[1], _c(reals)[1], spec.seed)
        self.width = lib.zk_senses_width(self.state)
        self.gravity = reals[2]

    def _reading(self, values):
        """The :class:`Reading` of a senses.c reading (joints, rates, pitch, pitch rate, per foot (load, cop, normal))."""
        n = len(self.joints)
        soles = {label: _sole(values[2 * n + 2 + 3 * f:2 * n + 5 + 3 * f])
                 for f, label in enumerate(self.labels)}
        return Reading(dict(zip(self.joints, values[:n])), dict(zip(self.joints, values[n:2 * n])),
                       float(values[2 * n]), float(values[2 * n + 1]), soles)

    def start(self, data):
        """At the walk's start (``data`` forward at it): the latency's queue begins afresh and the rate
        filter at the start's true rates v0 (the declared start the controller begins from), its last
        value one period back along them (x0 - v0 T): read at the start, the rates are v0. Returns the
        start's :class:`Reading` as the sensors give it, with those rates."""
        out = _c(np.zeros(self.width))
        self.lib.zk_senses_start(self.state, data._address, out[1])
        return self._reading(out[0])

    def read(self, data):
        """(measured, true) :class:`Reading` of this control sample."""
        measured, true = _c(np.zeros(self.width)), _c(np.zeros(self.width))
        self.lib.zk_senses_read(self.state, data._address, measured[1], true[1])
        return self._reading(measured[0]), self._reading(true[0])

    def record(self, data, label):
        """Foot ``label``'s :class:`Sole` as its sensor reads it now, with its noise (the record's
        own draws, not the controller's), undelayed: the CoP the robot records for the instant."""
        out = _c(np.zeros(3))
        self.lib.zk_senses_record(self.state, data._address, self.labels.index(label), out[1])
        return _sole(out[0])

    def foot_pitch(self, reading, label):
        """(pitch, pitch rate) in the world of foot ``label`` as the senses give it: the IMU's plus the
        encoders' hinges from the IMU's body down to the foot (:func:`foot_path`), the rates the filter's."""
        if not self.feet[label][3]:
            raise ValueError(f"the foot {label!r} does not hang below the IMU: its pitch is not the encoders'")
        soles = [reading.soles[key] for key in self.labels]
        values = [*reading.joints.values(), *reading.rates.values(), reading.pitch, reading.pitch_rate,
                  *(v for s in soles for v in (s.load, s.cop, s.normal))]
        out = _c(np.zeros(4))
        self.lib.zk_senses_levels(self.state, _c(values)[1], self.labels.index(label), out[1])
        return float(out[0][2]), float(out[0][3])
