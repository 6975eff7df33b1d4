/* The robot's senses (issue 31) in plain C: the one measurement model, run by both MuJoCo loops
 * (loop.c calls it; the Python loop through runtime/mujoco/sensors.py, ctypes). senses.c says what
 * each model is. */
#ifndef ZK_SENSES_H
#define ZK_SENSES_H

#include <stdint.h>

#include <mujoco/mujoco.h>

#define ZK_SENSE_JOINTS 16   /* motor joints (sensors.py refuses more) */
#define ZK_SENSE_FEET 2
#define ZK_SENSE_LATENCY 10  /* samples (Sensors' latency is 0..10) */
/* a reading: joints[nj], rates[nj], pitch, pitch rate, per foot (load, cop, normal) */
#define ZK_SENSE_WIDTH (2 * ZK_SENSE_JOINTS + 2 + 3 * ZK_SENSE_FEET)
#define ZK_NOISY 6           /* the noise channels, sensors.NOISY's order */

typedef struct {
  uint64_t s[4];  /* xoshiro256** */
} zk_rng;

typedef struct {
  int64_t nj, nfeet, latency, quat, gyro;
  int64_t encoder[ZK_SENSE_JOINTS], dof[ZK_SENSE_JOINTS], qpos[ZK_SENSE_JOINTS], hinge[ZK_SENSE_JOINTS];
  int64_t force[ZK_SENSE_FEET], torque[ZK_SENSE_FEET], site[ZK_SENSE_FEET], body[ZK_SENSE_FEET];
  int64_t path_n[ZK_SENSE_FEET], path[ZK_SENSE_FEET][ZK_SENSE_JOINTS];  /* path_n < 0: no path */
  double period, a, gravity, sigma[ZK_NOISY], resolution[ZK_SENSE_JOINTS];
  double sign[ZK_SENSE_FEET], mass[ZK_SENSE_FEET], height[ZK_SENSE_FEET];
  double path_sign[ZK_SENSE_FEET][ZK_SENSE_JOINTS], path_offset[ZK_SENSE_FEET];
  zk_rng noise, record;                   /* the controller's draws; the recorded CoP's */
  double x[ZK_SENSE_JOINTS], v[ZK_SENSE_JOINTS];  /* the rate filter */
  double queue[(ZK_SENSE_LATENCY + 1) * ZK_SENSE_WIDTH];
  int64_t delay[2];                       /* the queue's (head, count) */
  double wrench[ZK_SENSE_FEET][3];        /* the last true reading's (f_x, f_z, m_y) per foot */
} zk_senses;

int64_t zk_senses_bytes(void);
void zk_senses_init(zk_senses* S, const int64_t* ints, const double* reals, uint64_t seed);
int64_t zk_senses_width(const zk_senses* S);
void zk_senses_start(zk_senses* S, const mjData* d, double* reading);
void zk_senses_read(zk_senses* S, const mjData* d, double* measured, double* truth);
void zk_senses_record(zk_senses* S, const mjData* d, int64_t foot, double* sole);
void zk_senses_levels(const zk_senses* S, const double* reading, int64_t foot, double* levels);

#endif
