/* The closed loop without Python: one model's controller and rollout from its generated C alone
 * (generated/MODEL.c, MODEL_rollout.c and their headers; libm), in double or float (-DZK_REAL=float).
 *
 *   make [MODEL=articulated] [REAL=double|float] run > walk.csv      (see the Makefile)
 *
 * Runs MODEL's rollout at its default parameters and options (MODEL_defaults: the model's gait, as
 * `zmpkit simulate MODEL` uses them) for SECONDS of simulated time (the first argument, default 10)
 * and prints every sample as CSV on stdout, one column per record value under the rendered header
 * ZK_MODEL_REC_HEADER (t, trunk x, y, vx, vy, foot, delta, ..., the coordinates). The event that
 * ended the rollout goes to stderr. Every index comes from the rendered enums of MODEL_rollout.h
 * (derive/codegen/layouts.py), none is typed here.
 *
 * -DZK_FLOAT_INPUTS (in a double build) rounds the parameters and options to float before the run: the
 * double rollout of exactly what the float build is given, the floor of how close float can come to
 * double (docs/EMBEDDED.md, "Float vs double accuracy measured"). */
#include <stdio.h>
#include <stdlib.h>
#include ZK_MODEL_HEADER

/* MODEL's names: ZK_FN(_rollout) is articulated_rollout, ZK_ID(_REC_WIDTH) ZK_ARTICULATED_REC_WIDTH */
#define ZK_FN(suffix) ZK_CAT(ZK_MODEL, suffix)
#define ZK_ID(suffix) ZK_CAT(ZK_CAT(ZK_, ZK_MODEL_UPPER), suffix)
#define ZK_STR_(x) #x
#define ZK_STR(x) ZK_STR_(x)

int main(int argc, char** argv) {
  static const char* const events[] = ZK_EVENT_NAMES;
  zk_real p[ZK_ID(_N_P)], opt[ZK_ID(_N_OPT)];
  zk_real* rec;
  zk_index rows, n_out = 0, k;
  double seconds = 10.0;
  int event, i;
  if (argc > 1 && (seconds = atof(argv[1])) <= 0) {
    fprintf(stderr, "usage: %s [SECONDS > 0]\n", argv[0]);
    return 2;
  }
  event = ZK_FN(_defaults)(p, opt);
  if (event != ZK_EVENT_NONE) {
    fprintf(stderr, ZK_STR(ZK_MODEL) ": no default start (%s)\n", events[event]);
    return 1;
  }
#ifdef ZK_FLOAT_INPUTS
  for (i = 0; i < ZK_ID(_N_P); ++i) p[i] = (zk_real)(float)p[i];
  for (i = 0; i < ZK_ID(_N_OPT); ++i) opt[i] = (zk_real)(float)opt[i];
#endif
  rows = (zk_index)(seconds / (double)opt[ZK_ID(_OPT_DT)] + 0.5) + 1;  /* t = 0, dt, ..., seconds */
  rec = (zk_real*)malloc((size_t)rows * ZK_ID(_REC_WIDTH) * sizeof(zk_real));
  if (!rec) {
    fprintf(stderr, "no memory for %lld samples\n", rows);
    return 1;
  }
  event = ZK_FN(_rollout)(p, opt, rec, rows, &n_out, NULL);
  printf("%s\n", ZK_ID(_REC_HEADER));
  for (k = 0; k < n_out; ++k) {
    const zk_real* row = rec + k * ZK_ID(_REC_WIDTH);
    for (i = 0; i < ZK_ID(_REC_WIDTH); ++i) printf(i ? ",%.17g" : "%.17g", (double)row[i]);
    printf("\n");
  }
  fprintf(stderr, ZK_STR(ZK_MODEL) ": %lld samples to t = %g s, event %s\n", n_out,
          n_out ? (double)rec[(n_out - 1) * ZK_ID(_REC_WIDTH) + ZK_ID(_REC_T)] : 0.0, events[event]);
  free(rec);
  /* a walk still under way at the last sample ends in ZK_EVENT_TIMEOUT: that is the 10 s asked for */
  return event == ZK_EVENT_NONE || event == ZK_EVENT_TIMEOUT ? 0 : 1;
}
