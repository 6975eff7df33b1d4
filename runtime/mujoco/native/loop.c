/* The MuJoCo closed loop of runtime/mujoco/driver.py (walk_in_mujoco) on the floating plant
 * (runtime/mujoco/plants.py, Floating), in plain C over MuJoCo's C API: the same sample, the same
 * order, the same events, without a Python call per sample (issue 31, "Speed").
 *
 * Hand-written, not templated: nothing in it is a model's. The model's compiled functions (its
 * controller step, joint state, joint forces, trunk and swing foot kinematics and state events, from
 * libzmpkit) arrive as function pointers, looked up by the manifest's names; the floating tree's
 * joint map and force map, the plant's bodies, gains and thresholds arrive as data
 * (runtime/mujoco/native/walk.py packs them). The scalar settings and the sample's columns are
 * named here once (the X lists below) and read by name from Python (zk_native_*_names).
 *
 * Per sample k (t = k dt), as the Python loop:
 *   read (q, dq): the floating tree's joint values s = wrap(c + A qpos), ds = B qvel, then the
 *     compiled NAME_joint_state (Newton from the last q); not finite: not_finite
 *   the compiled NAME_controller_step (q, dq, t): its event ends the walk
 *   the derived joint forces tau_s = NAME_joint_forces(q, tau) on the motors they act across
 *   (the force map), held over the sample; each MuJoCo step first servos the trunk pitch at the
 *   stance hip and the swing foot level at its ankle, -I (w^2 turn + 2 w rate)
 *   the first step's contact: the stance sole's CoP and loads (its foot's weight off), the swing
 *   sole's load; the record row; the events: MuJoCo unstable (a bad-number warning) or a state
 *   not finite, the plant's (foot_lift, tip, slip, scuff), then NAME_state_events of the row
 *   the steps done: none; a leg past its step_trigger: none; a biped's touchdown (the path past
 *   landing_phase, the swing sole carrying landing_load of the weight): the legs swap roles, the
 *   state read afresh in the new stance foot's frame (from q_guess; not finite: unreachable) and
 *   NAME_controller_begin(foot, rear, x_start).
 * A sensing walk (the senses S of senses.c, measurement.Sensed's own state carried on): each sample
 * begins with a forward pass and the senses' reading (the first step's mj_step1 reuses the pass's
 * position and velocity stages: step1_after_forward); (q, dq) are the reading's (the encoders and
 * the IMU's pitch as the tree's qpos/qvel, then the same read), the true state recorded beside; the
 * servos hold the reading's levels over the sample; the record's CoP is the stance sole sensor's
 * (MuJoCo's as cop_true); the touchdown reads the swing sole sensor's load, and the next step begins
 * at the foot the controller's own kinematics put down, from the last reading (Sensed.landing). */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#include "senses.h"

/* the settings, by name (walk.py packs them in this order, read from the names below) */
#define ZK_REALS(X) X(dt) X(landing_phase) X(landing_load) X(weight) X(tip_pitch) X(slip) X(trunk_omega) \
  X(foot_omega) X(trunk_inertia) X(foot_inertia_0) X(foot_inertia_1) X(sole_low) X(sole_high) X(step_trigger) \
  X(ground_tolerance) X(sensed_foot) X(push_start) X(push_end) X(push_force)
#define ZK_INTS(X) X(rows) X(substeps) X(steps) X(n) X(n_stance) X(swings) X(unstable) X(trunk_site) X(pitch_qpos) \
  X(pitch_dof) X(sole_0) X(sole_1) X(foot_0) X(foot_1) X(hip_0) X(hip_1) X(ankle_0) X(ankle_1) X(n_out) \
  X(out_tau) X(out_delta) X(out_sigma) X(out_foot_ref) X(n_force) X(row_width) X(width) X(event_none) \
  X(event_not_finite) X(event_unreachable) X(event_timeout) X(event_foot_lift) X(event_tip) X(event_slip) \
  X(event_scuff) X(restore_bias) X(push_body)
/* the compiled functions, by name (NAME_ prefixed: walk.py looks each up in libzmpkit) */
#define ZK_FUNCTIONS(X) X(controller_step) X(controller_begin) X(state_events) X(joint_state) X(joint_forces_eval) \
  X(trunk_eval) X(trunk_jacobian_eval) X(swing_foot_eval)
/* the sample's scalar columns, then q[n], dq[n], q_true[n], dq_true[n] (a sensing walk's) and the
 * controller's outputs in the manifest's order */
#define ZK_SAMPLE(X) X(t) X(x) X(y) X(vx) X(vy) X(foot) X(zmp) X(f_x) X(f_y) X(cop) X(foot_pitch) X(foot_slip) \
  X(contacts) X(delta_saturated) X(stepped) X(landing) X(stance) X(trunk_pitch) X(swing_x) X(swing_y) X(cop_true)

#define ZK_ENUM(name) ZK_##name,
#define ZK_NAME(name) #name ","
enum { ZK_REALS(ZK_ENUM) ZK_N_REALS };
enum { ZK_INTS(ZK_ENUM) ZK_N_INTS };
enum { ZK_FUNCTIONS(ZK_ENUM) ZK_N_FUNCTIONS };
enum { ZK_SAMPLE(ZK_ENUM) ZK_N_SAMPLE };
const char zk_native_real_names[] = ZK_REALS(ZK_NAME);
const char zk_native_int_names[] = ZK_INTS(ZK_NAME);
const char zk_native_function_names[] = ZK_FUNCTIONS(ZK_NAME);
const char zk_native_sample_names[] = ZK_SAMPLE(ZK_NAME);

#define ZK_MAX_N 16    /* coordinates and derived joints (walk.py refuses more) */
#define ZK_MAX_QPOS 64 /* the floating tree's qpos and qvel (walk.py refuses more) */
#define ZK_MAX_OUT 32  /* the controller's output values */
#define ZK_PORTS 4     /* the controller's output ports */

typedef int (*step3_fn)(const double*, double*, const double*, const double*, const double*, double*, double*,
                        double*);
typedef int (*step4_fn)(const double*, double*, const double*, const double*, const double*, double*, double*,
                        double*, double*);
typedef void (*begin_fn)(double*, double, double, double);
typedef int (*events_fn)(const double*, const double*, const double*);
typedef int (*joint_state_fn)(const double*, const double*, const double*, const double*, double*, double*);
typedef int (*forces_fn)(const double*, const double*, const double*, double*);
typedef int (*kinematics_fn)(const double*, const double*, double*);

typedef struct {
  const mjModel* m;
  mjData* d;
  const double* r;
  const int64_t* i;
  void* const* fn;
  const int64_t* plan;     /* per stance: FloatingMap.read_plan's addresses and indices (walk.py packs them) */
  const double* turns;     /* per stance: its legs' half turns and the chain segments' fixed turns */
  const int64_t* force;    /* per stance: n_force (motor, derived joint, sign) */
  double held[64];
  double levels[4];        /* a sensing walk's servo inputs, held over the sample (zk_senses_levels) */
  int stance, sensing;
} loop;

/* Python's (a + pi) % (2 pi) - pi (runtime/mujoco/floating_map.py, _wrap) */
static double wrap(double a) {
  const double pi = 3.141592653589793, turn = 2 * pi;  /* math.pi */
  double r = fmod(a + pi, turn);
  if (r != 0 && r < 0) r += turn;
  return r - pi;
}

static int all_finite(const double* v, int n) {
  int j;
  for (j = 0; j < n; ++j) if (!isfinite(v[j])) return 0;
  return 1;
}

/* zmpkit's (q, dq) in the stance foot's frame from q_guess: 0, or 1 with q, dq all NaN. The joint
 * values by FloatingMap.joint_values' plan, sum for sum (its read_plan; each stance's part led by its
 * length), then the compiled NAME_joint_state. */
static int read_state(loop* L, const double* qpos, const double* qvel, const double* q_guess, const double* p,
                      double* q, double* dq) {
  const int64_t* a = L->plan;
  const double* turn = L->turns;
  double psi[ZK_MAX_N][2], length[ZK_MAX_N][2], foot[2] = {0, 0}, s[ZK_MAX_N] = {0}, ds[ZK_MAX_N] = {0};
  int64_t pitch_q, pitch_v, legs, side, down, k, segments;
  if (L->stance) turn += (int64_t)turn[0], a += a[0];
  pitch_q = a[1], pitch_v = a[2], legs = a[3], a += 4, turn += 1;
  for (side = 0; side < legs; ++side) {
    double angle[2], half = *turn++;
    angle[0] = qpos[pitch_q] + qpos[a[0]], angle[1] = qvel[pitch_v] + qvel[a[1]];
    for (down = a[2], a += 3; down > 0; --down, a += 5) {  /* (k, slide q, slide v, hinge q, hinge v) */
      psi[a[0]][0] = angle[0] + half, psi[a[0]][1] = angle[1];
      if (a[1] >= 0) length[a[0]][0] = qpos[a[1]], length[a[0]][1] = qvel[a[2]];
      angle[0] = angle[0] + qpos[a[3]], angle[1] = angle[1] + qvel[a[4]];
    }
    if (side == 0) foot[0] = angle[0], foot[1] = angle[1];  /* the stance foot's pitch: zmpkit's frame */
  }
  for (segments = *a++, k = 0; k < segments; ++k, a += 3) {  /* (parent, derived hinge, derived slide) */
    const double* base = a[0] >= 0 ? psi[a[0]] : foot;
    double fixed = *turn++;
    if (a[1] >= 0) s[a[1]] = wrap(psi[k][0] - base[0] - fixed), ds[a[1]] = psi[k][1] - base[1];
    if (a[2] >= 0) s[a[2]] = length[k][0], ds[a[2]] = length[k][1];
  }
  return ((joint_state_fn)L->fn[ZK_joint_state])(q_guess, s, ds, p, q, dq);
}

/* the derived joint forces on the motors they act across, held over the sample */
static void apply(loop* L, const double* q, const double* tau, const double* p) {
  const int64_t* f = L->force + L->stance * 3 * L->i[ZK_n_force];
  double tau_s[ZK_MAX_N];
  int j;
  ((forces_fn)L->fn[ZK_joint_forces_eval])(q, tau, p, tau_s);
  memset(L->held, 0, sizeof(double) * (size_t)L->m->nu);
  for (j = 0; j < L->i[ZK_n_force]; ++j) L->held[f[3 * j]] = (double)f[3 * j + 2] * tau_s[f[3 * j + 1]];
}

/* a body's turn about y in the world (bridge.pitch) */
static double pitch(const mjData* d, int body) {
  return atan2(d->xmat[9 * body + 2], d->xmat[9 * body + 0]);
}

/* (q, dq) of a sensing walk's reading: the encoders' values and rates and the IMU's pitch as the
 * floating tree's qpos and qvel (Floating.sensed_state), read as the plant's (read_state) */
static void sensed_state(loop* L, const zk_senses* S, const double* reading, const double* q_guess, const double* p,
                         double* q, double* dq) {
  double qpos[ZK_MAX_QPOS] = {0}, qvel[ZK_MAX_QPOS] = {0};
  int64_t j;
  for (j = 0; j < S->nj; ++j) qpos[S->qpos[j]] = reading[j], qvel[S->dof[j]] = reading[S->nj + j];
  qpos[L->i[ZK_pitch_qpos]] = reading[2 * S->nj], qvel[L->i[ZK_pitch_dof]] = reading[2 * S->nj + 1];
  read_state(L, qpos, qvel, q_guess, p, q, dq);
}

/* the held forces, the trunk pitch servo at the stance hip and the swing foot's level servo
 * (Floating.servo), on MuJoCo's true state or, sensing, the sample's held levels */
static void servo(loop* L) {
  const double* r = L->r;
  mjData* d = L->d;
  double turn = d->qpos[L->i[ZK_pitch_qpos]], rate = d->qvel[L->i[ZK_pitch_dof]], w = r[ZK_trunk_omega], hold;
  if (L->sensing) turn = L->levels[0], rate = L->levels[1];
  memcpy(d->ctrl, L->held, sizeof(double) * (size_t)L->m->nu);
  hold = -r[ZK_trunk_inertia] * (w * w * turn + 2 * w * rate);
  d->ctrl[L->i[ZK_hip_0 + L->stance]] -= hold;
  if (L->i[ZK_swings]) {
    int swing = 1 - L->stance, body = (int)L->i[ZK_foot_0 + swing];
    w = r[ZK_foot_omega];
    turn = L->sensing ? L->levels[2] : pitch(d, body);
    rate = L->sensing ? L->levels[3] : d->cvel[6 * body + 1];
    d->ctrl[L->i[ZK_ankle_0 + swing]] = -r[ZK_foot_inertia_0 + swing] * (w * w * turn + 2 * w * rate);
  }
}

/* bridge.contact_pressure: (CoP x, vertical force, contact points, horizontal force) of geom's contacts
 * with the ground; with body >= 0 its weight off */
static void pressure(const mjModel* m, const mjData* d, int geom, int body, double* cop, double* fz_out,
                     int* points, double* fx_out) {
  double force[6], f[3], fz = 0, fx = 0, moment = 0;
  int c, a, b;
  *points = 0;
  for (c = 0; c < d->ncon; ++c) {
    const mjContact* con = d->contact + c;
    if (con->geom[0] != geom && con->geom[1] != geom) continue;
    mj_contactForce(m, d, c, force);
    for (b = 0; b < 3; ++b) {
      f[b] = 0;
      for (a = 0; a < 3; ++a) f[b] += con->frame[3 * a + b] * force[a];
    }
    if (con->geom[0] == geom) for (b = 0; b < 3; ++b) f[b] = -f[b];
    fz += f[2];
    fx += f[0];
    moment += con->pos[0] * f[2] - con->pos[2] * f[0];
    ++*points;
  }
  if (body >= 0) {
    double weight = m->body_mass[body] * -m->opt.gravity[2];
    fz -= weight;
    moment -= weight * d->xipos[3 * body];
  }
  *cop = fz > 0 ? moment / fz : NAN;
  *fz_out = fz;
  if (fx_out) *fx_out = fx;
}

/* set (from Python: benchmarks/mujoco_native.py) to time the walk's MuJoCo steps: two clock reads a
 * step, a few per cent of the loop's time on a virtual machine's clock, so off unless asked */
int zk_native_timing = 0;

static double seconds(void) {
  struct timespec now;
  clock_gettime(CLOCK_MONOTONIC, &now);
  return (double)now.tv_sec + 1e-9 * (double)now.tv_nsec;
}

static int bad_numbers(const mjData* d) {
  return d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number +
         d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADCTRL].number;
}

/* contact_bias.restore_bias: each contact row's aref less its share of Jdot qdot, the relative
 * acceleration of the two geoms' points at the contact in its frame (after mj_step1). The angular
 * part enters only a contact with torsion or rolling (dim > 3): without, its Jacobian is not made.
 * The Jacobians are the loop's own arrays (nv <= ZK_MAX_QPOS, walk.py checks), not MuJoCo's stack. */
static void restore_bias(const mjModel* m, mjData* d) {
  int c, g, j, r, nv = m->nv, pyramidal = m->opt.cone == mjCONE_PYRAMIDAL;
  mjtNum jacp[3 * ZK_MAX_QPOS], jacr[3 * ZK_MAX_QPOS];
  for (c = 0; c < d->ncon; ++c) {
    const mjContact* con = d->contact + c;
    const int angular = con->dim > 3;
    double acc[6] = {0}, v[6] = {0}, lin[3], ang[3];
    double* aref = d->efc_aref + con->efc_address;
    if (con->efc_address < 0) continue;
    for (g = 0; g < 2; ++g) {
      int body = m->geom_bodyid[g ? con->geom1 : con->geom2];
      double sign = g ? -1.0 : 1.0;
      if (!body) continue;
      mj_jacDot(m, d, jacp, angular ? jacr : NULL, con->pos, body);
      mju_mulMatVec(lin, jacp, d->qvel, 3, nv);
      for (r = 0; r < 3; ++r) acc[r] += sign * lin[r];
      if (angular) {
        mju_mulMatVec(ang, jacr, d->qvel, 3, nv);
        for (r = 0; r < 3; ++r) acc[3 + r] += sign * ang[r];
      }
    }
    mju_mulMatVec(v, con->frame, acc, 3, 3);
    if (angular) mju_mulMatVec(v + 3, con->frame, acc + 3, 3, 3);
    if (pyramidal) {
      for (j = 1; j < con->dim; ++j) {
        aref[2 * (j - 1)] -= v[0] + con->friction[j - 1] * v[j];
        aref[2 * (j - 1) + 1] -= v[0] - con->friction[j - 1] * v[j];
      }
    } else {
      for (j = 0; j < con->dim; ++j) aref[j] -= v[j];
    }
  }
}

/* mj_step1 of the state a forward pass (the senses' at the sample's start) has just computed: its
 * position and velocity stages (and their sensors) are that pass's, of the same qpos and qvel, which
 * the pass's acceleration stage leaves as they were (aref too), so only mj_step1's checks run; one
 * that resets the state runs mj_step1 whole on it. The step is mj_step1's to the bit. */
static void step1_after_forward(const mjModel* m, mjData* d) {
  const int before = d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number;
  mj_checkPos(m, d);
  mj_checkVel(m, d);
  if (d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number != before || mjcb_control) mj_step1(m, d);
}

/* The walk from MuJoCo's state in d (settled, the controller started, the left foot the stance),
 * q0 its zmpkit state; samples[rows][width] the sample rows, row_src[row_width] the sample column of
 * each record row value (for NAME_state_events). S: the senses (started; the controller reads only
 * them, the servos their levels, the true state recorded beside) or NULL (the true state). Returns
 * the event's code; result: (the sample index it ended at, samples kept, double-support samples,
 * steps, the nanoseconds spent in mj_step if zk_native_timing is set, else 0). */
int zk_native_walk(const mjModel* m, mjData* d, const double* reals, const int64_t* ints, void* const* fns,
                   const double* opt, double* mem, const double* p, const double* q0, const double* q_guess,
                   const int64_t* plan, const double* turns, const int64_t* force, const int64_t* out_size,
                   const int64_t* row_src, double* samples, int64_t* result, zk_senses* S) {
  loop L;
  double reading[ZK_SENSE_WIDTH], truth[ZK_SENSE_WIDTH], q_true[ZK_MAX_N], dq_true[ZK_MAX_N];
  double sensed_foot = reals[ZK_sensed_foot];
  const int64_t* I = ints;
  const int n = (int)I[ZK_n], swings = (int)I[ZK_swings], width = (int)I[ZK_width];
  const int outputs = 4 * n + ZK_N_SAMPLE;  /* the outputs' first column */
  double q[ZK_MAX_N], dq[ZK_MAX_N], out[ZK_MAX_OUT], row[256], planted, t, stepping = 0;
  double* port[ZK_PORTS];
  int64_t k = 0, kept = 0, both = 0, steps = 0;
  int event = (int)I[ZK_event_timeout], stepped = 0, j, o;
  L.m = m, L.d = d, L.r = reals, L.i = ints, L.fn = fns, L.plan = plan, L.turns = turns, L.force = force;
  L.stance = 0, L.sensing = S != NULL;
  for (j = 0, o = 0; j < I[ZK_n_out]; o += (int)out_size[j++]) port[j] = out + o;
  memcpy(q, q0, sizeof(double) * (size_t)n);
  memcpy(q_true, q0, sizeof(double) * (size_t)n);
  planted = d->xpos[3 * I[ZK_foot_0]];
  for (k = 0; k < I[ZK_rows]; ++k) {
    double* s = samples + k * width;
    double foot_x, foot_pitch, trunk_pitch, cop, fz, fx, swing_load = 0, vel[2], J[2 * ZK_MAX_N];
    const double *ankle, *trunk, *tau = out + I[ZK_out_tau];
    double delta;
    int points, unstable, bad, sub, code, stance_body = (int)I[ZK_foot_0 + L.stance];
    t = (double)k * reals[ZK_dt];
    if (S) {  /* the senses at the sample's start (a forward pass: Sensed.sample), the true state beside */
      mj_forward(m, d);
      zk_senses_read(S, d, reading, truth);
      sensed_state(&L, S, reading, q, p, q, dq);
      read_state(&L, d->qpos, d->qvel, q_true, p, q_true, dq_true);
      zk_senses_levels(S, reading, swings ? 1 - L.stance : -1, L.levels);
    } else {
      read_state(&L, d->qpos, d->qvel, q, p, q, dq);
    }
    if (!(all_finite(q, n) && all_finite(dq, n))) {
      event = (int)I[ZK_event_not_finite];
      break;
    }
    code = I[ZK_n_out] == 3 ? ((step3_fn)fns[ZK_controller_step])(opt, mem, q, dq, &t, port[0], port[1], port[2])
                            : ((step4_fn)fns[ZK_controller_step])(opt, mem, q, dq, &t, port[0], port[1], port[2],
                                                                   port[3]);
    if (code) {  /* unreachable, singular or not_finite, as in the C rollout */
      event = code;
      break;
    }
    delta = out[I[ZK_out_delta]];
    apply(&L, q, tau, p);
    foot_x = d->xpos[3 * stance_body];
    foot_pitch = pitch(d, stance_body);
    trunk_pitch = d->qpos[I[ZK_pitch_qpos]];
    bad = bad_numbers(d);
    for (sub = 0; sub < I[ZK_substeps]; ++sub) {  /* the control held over the sample; the servos at every step */
      double begun = 0, at = t + sub * m->opt.timestep;
      servo(&L);
      /* the push (plants.push_force): a horizontal force on the trunk over the MuJoCo steps begun in it */
      if (reals[ZK_push_force] != 0)
        d->xfrc_applied[6 * I[ZK_push_body]] = at >= reals[ZK_push_start] && at < reals[ZK_push_end]
                                                   ? reals[ZK_push_force] : 0;
      if (zk_native_timing) begun = seconds();
      if (I[ZK_restore_bias] || (S && sub == 0)) {  /* mj_step in its two halves */
        if (S && sub == 0) step1_after_forward(m, d);  /* the sensing pass's position and velocity stages */
        else mj_step1(m, d);
        if (I[ZK_restore_bias]) restore_bias(m, d);  /* the tuned contact's: the contacts' Jdot qdot restored */
        mj_step2(m, d);
      } else {
        mj_step(m, d);  /* MuJoCo's own */
      }
      if (zk_native_timing) stepping += seconds() - begun;
      if (sub == 0) {
        int swing_points;
        double swing_cop;
        pressure(m, d, (int)I[ZK_sole_0 + L.stance], stance_body, &cop, &fz, &points, &fx);
        ankle = d->xpos + 3 * stance_body;
        trunk = d->site_xpos + 3 * I[ZK_trunk_site];
        memset(s, 0, sizeof(double) * (size_t)width);
        s[ZK_x] = trunk[0], s[ZK_y] = trunk[2] - ankle[2], s[ZK_foot] = ankle[0];
        s[ZK_zmp] = s[ZK_cop] = cop - ankle[0];
        if (S) {  /* the record's CoP the stance sole sensor's, MuJoCo's beside it */
          double sole[3];
          zk_senses_record(S, d, L.stance, sole);
          s[ZK_cop] = sole[1], s[ZK_cop_true] = cop - ankle[0];
        }
        if (swings) {
          const double* at = d->xpos + 3 * I[ZK_foot_0 + 1 - L.stance];
          pressure(m, d, (int)I[ZK_sole_0 + 1 - L.stance], -1, &swing_cop, &swing_load, &swing_points, NULL);
          s[ZK_swing_x] = at[0], s[ZK_swing_y] = at[2] - ankle[2];
        }
        both += swings && swing_load > 0 && fz > 0;
      }
    }
    unstable = I[ZK_unstable] || bad_numbers(d) != bad;
    ((kinematics_fn)fns[ZK_trunk_jacobian_eval])(q, p, J);
    for (j = 0; j < 2; ++j) {  /* the trunk's velocity J dq, J over the stance chain's coordinates (chains.trunk_velocity) */
      int c;
      vel[j] = 0;
      for (c = 0; c < I[ZK_n_stance]; ++c) vel[j] += J[j * I[ZK_n_stance] + c] * dq[c];
    }
    s[ZK_t] = t, s[ZK_vx] = vel[0], s[ZK_vy] = vel[1], s[ZK_f_x] = fx, s[ZK_f_y] = fz;
    s[ZK_foot_pitch] = foot_pitch, s[ZK_foot_slip] = foot_x - planted, s[ZK_contacts] = points;
    s[ZK_delta_saturated] = delta <= reals[ZK_sole_low] || delta >= reals[ZK_sole_high];
    s[ZK_stepped] = stepped, s[ZK_landing] = stepped || k == 0, s[ZK_stance] = L.stance;
    s[ZK_trunk_pitch] = trunk_pitch;
    memcpy(s + ZK_N_SAMPLE, q, sizeof(double) * (size_t)n);
    memcpy(s + ZK_N_SAMPLE + n, dq, sizeof(double) * (size_t)n);
    if (S) {
      memcpy(s + ZK_N_SAMPLE + 2 * n, q_true, sizeof(double) * (size_t)n);
      memcpy(s + ZK_N_SAMPLE + 3 * n, dq_true, sizeof(double) * (size_t)n);
    }
    memcpy(s + outputs, out, sizeof(double) * (size_t)(width - outputs));
    kept = k + 1;
    stepped = 0;
    for (j = 0; j < I[ZK_row_width]; ++j) row[j] = s[row_src[j]];
    if (unstable || !all_finite(d->qpos, m->nq) || !all_finite(d->qvel, m->nv)) {
      event = (int)I[ZK_event_not_finite];
      break;
    }
    /* the plant's events (plant_events.plant_event), then the rollout's of the row */
    code = fz <= 0 ? (int)I[ZK_event_foot_lift]
         : fabs(foot_pitch) > reals[ZK_tip_pitch] ? (int)I[ZK_event_tip]
         : fabs(foot_x - planted) > reals[ZK_slip] ? (int)I[ZK_event_slip]
         : swings && swing_load > 0 && out[I[ZK_out_foot_ref] + 1] > reals[ZK_ground_tolerance] ? (int)I[ZK_event_scuff]
         : ((events_fn)fns[ZK_state_events])(opt, p, row);
    if (code) {
      event = code;
      break;
    }
    if (steps >= I[ZK_steps]) {
      event = (int)I[ZK_event_none];
      break;
    }
    if (!swings) {  /* the rollout's own landing ends the one phase: there is no swing leg to land on */
      if (s[ZK_x] - s[ZK_foot] >= reals[ZK_step_trigger] && vel[0] > 0) {
        event = (int)I[ZK_event_none];
        break;
      }
      continue;
    }
    /* the touchdown reads the swing sole's load: MuJoCo's contact, or its sensor's (the reading's normal) */
    if (S) swing_load = reading[2 * S->nj + 2 + 3 * (1 - L.stance) + 2];
    if (out[I[ZK_out_sigma]] >= reals[ZK_landing_phase] && swing_load >= reals[ZK_landing_load] * reals[ZK_weight]) {
      double rear[2], hip[2], landed[ZK_MAX_N], landed_dq[ZK_MAX_N], foot;
      L.stance = 1 - L.stance;  /* the legs swap roles; the state read afresh in the new stance foot's frame */
      planted = d->xpos[3 * I[ZK_foot_0 + L.stance]];
      read_state(&L, d->qpos, d->qvel, q_guess, p, landed, landed_dq);
      if (!all_finite(landed, n)) {
        event = (int)I[ZK_event_unreachable];
        break;
      }
      if (S) {  /* the foot by the controller's own kinematics, the state from the last reading (Sensed.landing) */
        ((kinematics_fn)fns[ZK_swing_foot_eval])(q, p, rear);
        foot = sensed_foot += rear[0];
        sensed_state(&L, S, reading, q_guess, p, q, landed_dq);
      } else {
        foot = planted;
        memcpy(q, landed, sizeof(double) * (size_t)n);
      }
      ((kinematics_fn)fns[ZK_swing_foot_eval])(q, p, rear);
      ((kinematics_fn)fns[ZK_trunk_eval])(q, p, hip);
      ((begin_fn)fns[ZK_controller_begin])(mem, foot, rear[0], hip[0]);
      ++steps;
      stepped = 1;
    }
  }
  if (k == I[ZK_rows]) k = I[ZK_rows] - 1;  /* a walk that timed out ends at its last sample, as Python's loop */
  result[0] = k, result[1] = kept, result[2] = both, result[3] = steps, result[4] = (int64_t)(stepping * 1e9);
  return event;
}

/* MuJoCo alone: n steps of the model from d's state with its ctrl held (the benchmark's bare loop) */
void zk_native_bare(const mjModel* m, mjData* d, int64_t n) {
  int64_t k;
  for (k = 0; k < n; ++k) mj_step(m, d);
}


/* MuJoCo alone replaying a walk (the benchmark's baselines): n steps of the model from d's state,
 * step k under the motors' ctrl[k][nu] the walk applied, by mj_step or, restored, by the walk's own
 * step (mj_step1, restore_bias, mj_step2: the walk's trajectory and contacts, which mj_step's leaves) */
void zk_native_replay(const mjModel* m, mjData* d, const double* ctrl, int64_t n, int64_t restored) {
  int64_t k;
  for (k = 0; k < n; ++k) {
    memcpy(d->ctrl, ctrl + k * m->nu, sizeof(double) * (size_t)m->nu);
    if (restored) {
      mj_step1(m, d);
      restore_bias(m, d);
      mj_step2(m, d);
    } else {
      mj_step(m, d);
    }
  }
}
