/* The closed loop without Python: one model's controller and rollout from its generated C alone
 * (generated/MODEL.c, MODEL_rollout.c and their headers; libm), in double or float (-DZK_REAL=float).
 *
 *   make [MODEL=articulated] [REAL=double|float] run > walk.csv      (see the Makefile)
 *
 * Runs MODEL's rollout at its default parameters and options (MODEL_defaults: the model's gait, as
 * `zmpkit simulate MODEL` uses them) for SECONDS of simulated time (the first argument, default 10)
 * and prints every sample as CSV on stdout, one column per record value under the rendered header
 * ZK_MODEL_REC_HEADER (t, trunk x, y, vx, vy, foot, delta, ..., the coordinates). How the rollout
 * ended goes to stderr in words ("ran the 10 s asked", "walked the steps asked", "stopped at t = ...: EVENT"). Every index comes from the rendered enums of MODEL_rollout.h
 * (derive/codegen/layouts.py), none is typed here.
 *
 * -DZK_FLOAT_INPUTS (in a double build) rounds the parameters and options to float before the run: the
 * double rollout of exactly what the float build is given, the floor of how close float can come to
 * double (docs/EMBEDDED.md, "Float vs double accuracy measured").
 *
 * SECONDS is the whole argument read as a number by strtod, finite and > 0, whose samples (t = 0,
 * dt, ..., SECONDS: SECONDS / dt + 1) are at most ZK_MAX_SAMPLES, the runtime's cap (manifest.json
 * "max_samples", which runtime.walk.horizon enforces; rendered into MODEL_rollout.h). Any
 * other argument, or more than one, is refused with one line on stderr and exit 2; nothing is cast
 * to an integer or allocated before it is checked (issue 35). */
#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include ZK_MODEL_HEADER

/* MODEL's names: ZK_FN(_rollout) is articulated_rollout, ZK_ID(_REC_WIDTH) ZK_ARTICULATED_REC_WIDTH */
#define ZK_FN(suffix) ZK_CAT(ZK_MODEL, suffix)
#define ZK_ID(suffix) ZK_CAT(ZK_CAT(ZK_, ZK_MODEL_UPPER), suffix)
#define ZK_STR_(x) #x
#define ZK_STR(x) ZK_STR_(x)
#define ZK_PROG "walk_" ZK_STR(ZK_MODEL) "_" ZK_STR(ZK_REAL)

/* text as one printable line in quotes (a byte that is not printable as \xHH, at most 40 shown):
 * the refusal stays one line whatever the argument holds */
static void quoted(const char* text) {
  int n;
  fputc('\'', stderr);
  for (n = 0; *text && n < 40; ++text, ++n) {
    unsigned char c = (unsigned char)*text;
    if (isprint(c) && c != '\\' && c != '\'') fputc(c, stderr);
    else fprintf(stderr, "\\x%02x", c);
  }
  fputs(*text ? "'..." : "'", stderr);
}

/* SECONDS from the argument (see above), or 0 after printing why it is refused */
static double duration(const char* text, double dt) {
  const double most = ((double)ZK_MAX_SAMPLES - 1) * dt;
  char* end;
  double seconds = strtod(text, &end), samples;
  if (end == text || *end != '\0' || !isfinite(seconds) || !(seconds > 0)) {
    fprintf(stderr, ZK_PROG ": SECONDS must be a number > 0 and at most %.10g (%lld samples at dt = %g s), not ",
            most, (long long)ZK_MAX_SAMPLES, dt);
    quoted(text);
    fputc('\n', stderr);
    return 0;
  }
  samples = seconds / dt + 1;  /* in double, as the runtime counts: inf or past any integer is refused, never cast */
  if (!(samples <= (double)ZK_MAX_SAMPLES)) {
    fprintf(stderr, ZK_PROG ": SECONDS = %.10g needs %.10g samples at dt = %g s, more than the %lld allowed: "
            "at most %.10g s\n", seconds, samples, dt, (long long)ZK_MAX_SAMPLES, most);
    return 0;
  }
  return seconds;
}

int main(int argc, char** argv) {
  static const char* const events[] = ZK_EVENT_NAMES;
  zk_real p[ZK_ID(_N_P)], opt[ZK_ID(_N_OPT)];
  zk_real* rec;
  zk_index rows, n_out = 0, k;
  const size_t row_bytes = (size_t)ZK_ID(_REC_WIDTH) * sizeof(zk_real);
  double seconds = 10.0, t_end;
  int event, i, done;
  if (argc > 2) {
    fprintf(stderr, ZK_PROG ": one argument, SECONDS, not %d (usage: " ZK_PROG " [SECONDS])\n", argc - 1);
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
  if (argc > 1 && !(seconds = duration(argv[1], (double)opt[ZK_ID(_OPT_DT)]))) return 2;
  /* t = 0, dt, ..., seconds: to the nearest sample, a tie to even, as the runtime rounds (Python's round) */
  rows = (zk_index)rint(seconds / (double)opt[ZK_ID(_OPT_DT)]) + 1;
  if ((size_t)rows > SIZE_MAX / row_bytes) {  /* the size checked before it is computed: no wrap */
    fprintf(stderr, ZK_PROG ": %lld samples of %lu bytes are more than this target can address\n", rows,
            (unsigned long)row_bytes);
    return 2;
  }
  rec = (zk_real*)malloc((size_t)rows * row_bytes);
  if (!rec) {
    fprintf(stderr, ZK_PROG ": no memory for %lld samples\n", rows);
    return 1;
  }
  event = ZK_FN(_rollout)(p, opt, rec, rows, &n_out, NULL);
  printf("%s\n", ZK_ID(_REC_HEADER));
  for (k = 0; k < n_out; ++k) {
    const zk_real* row = rec + k * ZK_ID(_REC_WIDTH);
    for (i = 0; i < ZK_ID(_REC_WIDTH); ++i) printf(i ? ",%.17g" : "%.17g", (double)row[i]);
    printf("\n");
  }
  t_end = n_out ? (double)rec[(n_out - 1) * ZK_ID(_REC_WIDTH) + ZK_ID(_REC_T)] : 0.0;
  free(rec);
  /* the outcome in words, as runtime.walk.outcome says it: a walk still under way at the last sample
   * ends in ZK_EVENT_TIMEOUT, and that is the SECONDS asked for, not a failure */
  done = event == ZK_EVENT_NONE || event == ZK_EVENT_TIMEOUT;
  if (done && n_out == rows)
    fprintf(stderr, ZK_STR(ZK_MODEL) ": ran the %g s asked: %lld samples to t = %g s (event %s)\n", seconds,
            (long long)n_out, t_end, events[event]);
  else if (event == ZK_EVENT_NONE)
    fprintf(stderr, ZK_STR(ZK_MODEL) ": walked the steps asked: %lld samples to t = %g s (event %s)\n",
            (long long)n_out, t_end, events[event]);
  else
    fprintf(stderr, ZK_STR(ZK_MODEL) ": stopped at t = %g s: %s (%lld samples)\n", t_end, events[event],
            (long long)n_out);
  return done ? 0 : 1;
}
