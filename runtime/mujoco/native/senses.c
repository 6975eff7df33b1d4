/* The robot's senses (issue 31): the one measurement model of a MuJoCo walk, in plain C over the
 * MJCF's sensors (runtime/mujoco/mjcf_sensors.py), read once per control sample by both loops (loop.c
 * directly, the Python loop through runtime/mujoco/sensors.py's Senses, ctypes), so a sensing walk
 * is the same, draw for draw, in either. The spec (Sensors: resolution, noise, latency, rate filter,
 * seed) and its checks are sensors.py's; sensors.py packs it and the sensors' addresses (zk_senses_init).
 *
 * - Encoders: a hinge's angle quantised to 2^bits counts a revolution, a slide's length to its
 *   resolution, after Gaussian noise (the nearest count, ties to even: zk_quantise). Their rates are
 *   the controller's own estimate, not MuJoCo's qvel: the backward difference of the delivered
 *   values over the control period T, low-passed to first order at f_c (zk_rate_filter:
 *   v_k = a v_(k-1) + (1 - a) (x_k - x_(k-1)) / T, a = exp(-2 pi f_c T), the zero-order-hold
 *   discretisation of 1 / (1 + s / (2 pi f_c))).
 * - The trunk IMU: the pitch of its orientation quaternion (zk_quaternion_pitch) and its gyro's
 *   rate about y, each with Gaussian noise.
 * - Each sole's force/torque sensor at the ankle: the leg's force and moment on the foot in the
 *   foot's frame, with noise, give the sole's load, normal force and centre of pressure (zk_sole).
 * - Latency: every reading delivered `latency` samples late, the first until then (zk_delay).
 * - The servos' levels: a foot's pitch by the encoders' kinematics, the IMU's plus the hinges down
 *   to it (zk_senses_levels; the path is sensors.foot_path's).
 *
 * The noise: xoshiro256** (Blackman and Vigna, 2018) seeded by splitmix64 from (seed, stream),
 * standard normals by Box-Muller (one a draw: sqrt(-2 ln u1) cos(2 pi u2), u1 in (0, 1], u2 in
 * [0, 1), 53-bit uniforms). One draw per channel and sample whatever the sigmas (a channel's sigma
 * changes no other channel's draws), in the order: the encoders, the IMU's pitch, its rate, per foot
 * f_x, f_z, m_y. Stream 0 is the controller's readings', stream 1 the recorded CoP's (zk_senses_record). */
#include "senses.h"

#include <math.h>
#include <string.h>

static const double ZK_PI = 3.141592653589793;  /* math.pi */

static uint64_t splitmix64(uint64_t* x) {
  uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

static uint64_t next(zk_rng* r) {
  uint64_t* s = r->s;
  const uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
  s[2] ^= s[0], s[3] ^= s[1], s[1] ^= s[2], s[0] ^= s[3], s[2] ^= t, s[3] = rotl(s[3], 45);
  return result;
}

/* the generator of (seed, stream): its four words splitmix64's from seed + stream * 2^64 / phi */
void zk_seed(zk_rng* r, uint64_t seed, uint64_t stream) {
  uint64_t x = seed + stream * 0x9E3779B97F4A7C15ULL;
  int k;
  for (k = 0; k < 4; ++k) r->s[k] = splitmix64(&x);
}

/* a standard normal draw (Box-Muller) */
double zk_normal(zk_rng* r) {
  const double u1 = (double)((next(r) >> 11) + 1) * 0x1.0p-53, u2 = (double)(next(r) >> 11) * 0x1.0p-53;
  return sqrt(-2 * log(u1)) * cos(2 * ZK_PI * u2);
}

/* value as a whole number of counts of resolution, the nearest (ties to even, as numpy's round) */
double zk_quantise(double value, double resolution) { return nearbyint(value / resolution) * resolution; }

/* the turn about y (z turned towards +x) of the unit quaternion (w, x, y, z): atan2(R02, R00) */
double zk_quaternion_pitch(const double* q) {
  return atan2(2 * (q[1] * q[3] + q[0] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
}

/* A flat foot at rest from the leg's force (f_x, f_z) and moment m_y on it at the ankle (foot frame):
 * sole = (load -f_z, the centre of pressure c from the ankle, where m_y + h f_x + c f_z = 0 with the
 * sole h below the ankle (NaN without load), normal force load + mass g). */
void zk_sole(double fx, double fz, double moment, double mass, double gravity, double height, double* sole) {
  const double load = -fz;
  sole[0] = load;
  sole[1] = load > 0 ? -(moment + height * fx) / fz : NAN;
  sole[2] = load + mass * gravity;
}

/* the first-order filtered backward difference, in place: v = a v + (1 - a) (xk - x) / T; x = xk */
void zk_rate_filter(int64_t n, double a, double period, double* x, double* v, const double* xk) {
  int64_t j;
  for (j = 0; j < n; ++j) {
    v[j] = a * v[j] + (1 - a) * (xk[j] - x[j]) / period;
    x[j] = xk[j];
  }
}

/* reading (width values) delivered samples calls late, the first until then, into out: a ring of
 * samples + 1 slots in queue, state (head, count); count 0 begins afresh */
void zk_delay(double* queue, int64_t width, int64_t samples, int64_t* state, const double* reading, double* out) {
  const int64_t slots = samples + 1;
  int64_t k;
  if (state[1] == 0) {
    for (k = 0; k < samples; ++k) memcpy(queue + k * width, reading, sizeof(double) * (size_t)width);
    state[0] = 0, state[1] = samples;
  }
  memcpy(queue + ((state[0] + state[1]) % slots) * width, reading, sizeof(double) * (size_t)width);
  memcpy(out, queue + state[0] * width, sizeof(double) * (size_t)width);
  state[0] = (state[0] + 1) % slots;
}

int64_t zk_senses_bytes(void) { return (int64_t)sizeof(zk_senses); }

int64_t zk_senses_width(const zk_senses* S) { return 2 * S->nj + 2 + 3 * S->nfeet; }

/* ints: nj, nfeet, latency, the IMU's quat and gyro addresses, per joint (its encoder's address,
 * dof, qpos address, whether a hinge), per foot (force and torque addresses, the ankle site, the foot
 * body, the path's length or -1, its joints); reals: T, f_c, g, the sigmas, per joint its resolution,
 * per foot (the site's sign, the foot's mass, the ankle's height, the path's offset, its signs) */
void zk_senses_init(zk_senses* S, const int64_t* ints, const double* reals, uint64_t seed) {
  int64_t j, f, k;
  memset(S, 0, sizeof(*S));
  S->nj = *ints++, S->nfeet = *ints++, S->latency = *ints++, S->quat = *ints++, S->gyro = *ints++;
  S->period = *reals++;
  S->a = exp(-2 * ZK_PI * *reals++ * S->period);
  S->gravity = *reals++;
  for (k = 0; k < ZK_NOISY; ++k) S->sigma[k] = *reals++;
  for (j = 0; j < S->nj; ++j) {
    S->encoder[j] = *ints++, S->dof[j] = *ints++, S->qpos[j] = *ints++, S->hinge[j] = *ints++;
    S->resolution[j] = *reals++;
  }
  for (f = 0; f < S->nfeet; ++f) {
    S->force[f] = *ints++, S->torque[f] = *ints++, S->site[f] = *ints++, S->body[f] = *ints++;
    S->path_n[f] = *ints++;
    S->sign[f] = *reals++, S->mass[f] = *reals++, S->height[f] = *reals++, S->path_offset[f] = *reals++;
    for (k = 0; k < S->path_n[f]; ++k) S->path[f][k] = *ints++, S->path_sign[f][k] = *reals++;
  }
  zk_seed(&S->noise, seed, 0);
  zk_seed(&S->record, seed, 1);
}

/* the leg's (f_x, f_z, m_y) on foot f at the ankle in the foot's frame: the site's reading turned by
 * R = xmat[foot]^T site_xmat, with the site's sign (on the leg, the foot's force on it) */
static void wrench(const zk_senses* S, const mjData* d, int64_t f, double* out) {
  const double *body = d->xmat + 9 * S->body[f], *site = d->site_xmat + 9 * S->site[f];
  const double *force = d->sensordata + S->force[f], *torque = d->sensordata + S->torque[f];
  double R[3][3], F[3], M[3];
  int i, j, k;
  for (i = 0; i < 3; ++i)
    for (j = 0; j < 3; ++j) {
      R[i][j] = 0;
      for (k = 0; k < 3; ++k) R[i][j] += body[3 * k + i] * site[3 * k + j];
    }
  for (i = 0; i < 3; ++i) {
    F[i] = M[i] = 0;
    for (j = 0; j < 3; ++j) F[i] += R[i][j] * force[j], M[i] += R[i][j] * torque[j];
  }
  out[0] = S->sign[f] * F[0], out[1] = S->sign[f] * F[2], out[2] = S->sign[f] * M[1];
}

/* MuJoCo's values now: the encoders' joint values, qvel, the IMU's, the soles (the wrenches kept) */
static void truth(zk_senses* S, const mjData* d, double* r) {
  const int64_t nj = S->nj;
  int64_t j, f;
  for (j = 0; j < nj; ++j) r[j] = d->sensordata[S->encoder[j]], r[nj + j] = d->qvel[S->dof[j]];
  r[2 * nj] = zk_quaternion_pitch(d->sensordata + S->quat);
  r[2 * nj + 1] = d->sensordata[S->gyro + 1];
  for (f = 0; f < S->nfeet; ++f) {
    double* w = S->wrench[f];
    wrench(S, d, f, w);
    zk_sole(w[0], w[1], w[2], S->mass[f], S->gravity, S->height[f], r + 2 * nj + 2 + 3 * f);
  }
}

/* the true reading as the sensors deliver it now, before the latency: noise, then counts (no rates) */
static void measure(zk_senses* S, const double* t, double* r) {
  const int64_t nj = S->nj;
  const double* sigma = S->sigma;  /* encoder, slide, imu_pitch, imu_rate, force, torque */
  int64_t j, f;
  for (j = 0; j < nj; ++j) {
    const double noise = zk_normal(&S->noise);
    r[j] = zk_quantise(t[j] + noise * (S->hinge[j] ? sigma[0] : sigma[1]), S->resolution[j]);
    r[nj + j] = 0;
  }
  r[2 * nj] = t[2 * nj] + sigma[2] * zk_normal(&S->noise);
  r[2 * nj + 1] = t[2 * nj + 1] + sigma[3] * zk_normal(&S->noise);
  for (f = 0; f < S->nfeet; ++f) {
    const double* w = S->wrench[f];
    const double fx = w[0] + sigma[4] * zk_normal(&S->noise), fz = w[1] + sigma[4] * zk_normal(&S->noise);
    zk_sole(fx, fz, w[2] + sigma[5] * zk_normal(&S->noise), S->mass[f], S->gravity, S->height[f],
            r + 2 * nj + 2 + 3 * f);
  }
}

/* At the walk's start (d forward at it): the latency's queue begins afresh and the rate filter at
 * the start's true rates v0, its last value one period back along them (x0 - v0 T), so read at the
 * start the rates are v0. reading: the start's as the sensors give it, with those rates. */
void zk_senses_start(zk_senses* S, const mjData* d, double* reading) {
  double t[ZK_SENSE_WIDTH];
  int64_t j;
  truth(S, d, t);
  measure(S, t, reading);
  for (j = 0; j < S->nj; ++j) {
    const double v0 = t[S->nj + j];
    S->x[j] = reading[j] - v0 * S->period, S->v[j] = v0, reading[S->nj + j] = v0;
  }
  S->delay[0] = S->delay[1] = 0;
}

/* this control sample's (measured, true) readings: the measured one late, its rates the filter's */
void zk_senses_read(zk_senses* S, const mjData* d, double* measured, double* t) {
  double now[ZK_SENSE_WIDTH];
  truth(S, d, t);
  measure(S, t, now);
  zk_delay(S->queue, zk_senses_width(S), S->latency, S->delay, now, measured);
  zk_rate_filter(S->nj, S->a, S->period, S->x, S->v, measured);
  memcpy(measured + S->nj, S->v, sizeof(double) * (size_t)S->nj);
}

/* foot f's sole as its sensor reads it now (its noise from the record's stream, undelayed): the CoP
 * the record keeps for the instant */
void zk_senses_record(zk_senses* S, const mjData* d, int64_t f, double* sole) {
  double w[3], fx, fz;
  wrench(S, d, f, w);
  fx = w[0] + S->sigma[4] * zk_normal(&S->record);
  fz = w[1] + S->sigma[4] * zk_normal(&S->record);
  zk_sole(fx, fz, w[2] + S->sigma[5] * zk_normal(&S->record), S->mass[f], S->gravity, S->height[f], sole);
}

/* the servos' (trunk pitch, its rate, foot f's pitch, its rate) of a reading: the IMU's, and the
 * foot's by the encoders' kinematics (the IMU's + offset + sum sign_j value_j); f < 0 or no path: 0 */
void zk_senses_levels(const zk_senses* S, const double* reading, int64_t f, double* levels) {
  const int64_t nj = S->nj;
  int64_t k;
  levels[0] = reading[2 * nj], levels[1] = reading[2 * nj + 1], levels[2] = levels[3] = 0;
  if (f < 0 || f >= S->nfeet || S->path_n[f] < 0) return;
  levels[2] = reading[2 * nj] + S->path_offset[f];
  levels[3] = reading[2 * nj + 1];
  for (k = 0; k < S->path_n[f]; ++k) {
    levels[2] += S->path_sign[f][k] * reading[S->path[f][k]];
    levels[3] += S->path_sign[f][k] * reading[nj + S->path[f][k]];
  }
}
