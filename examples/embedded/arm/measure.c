/* One model's costs on the Cortex-M4F, run under QEMU's mps2-an386 with -icount shift=0 (one
 * instruction = 1 ns of virtual time, so SysTick, on the processor clock, counts instructions):
 * written by benchmarks/embedded_arm.py into docs/EMBEDDED.md.
 *
 *   -DZK_MODEL=... -DZK_MODEL_UPPER=... -DZK_MODEL_HEADER=...   as for main.c
 *   -DZK_STEP_ARGS(row, out)=...   the model's controller step's ports after (opt, mem): its inputs
 *       read from a record row (by the rendered ZK_NAME_REC_* of the same names), its outputs into
 *       out; given by the script from the manifest when the model has a step (layout "controller")
 *   -DZK_STEP_DIFFERS(row, out)=...   nonzero when an output the record holds too (same name) differs
 *   -DZK_ONLY=1 (the step alone), 2 (the rollout alone), 0 (neither): a minimal image that links only
 *       that and prints nothing, for its flash and RAM (arm-none-eabi-size, against ZK_ONLY=0)
 *
 * Without ZK_ONLY it prints, one "key value..." line each: the instructions per SysTick tick (a
 * calibration loop of known length), the rollout of ROWS samples (its ticks), then for the step:
 * the ticks of its calls replayed at the rollout's own samples of the first support phase, the
 * most ticks of one call, the calls whose torques differ from the rollout's (0: the same step),
 * and the bytes of stack one call used (the stack painted below the caller's, then scanned). */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include ZK_MODEL_HEADER

#define ZK_FN(suffix) ZK_CAT(ZK_MODEL, suffix)
#define ZK_ID(suffix) ZK_CAT(ZK_CAT(ZK_, ZK_MODEL_UPPER), suffix)
#define ROWS 1001 /* 1 s at the default dt */
#define PAINT_WORDS 8192
#define PAINT 0xA5C3E1F0u

#ifdef ZK_STEP_ARGS
#define N_OUT 64
static inline int step(const zk_real* opt, zk_real* mem, const zk_real* row, zk_real* out) {
  return ZK_FN(_controller_step)(opt, mem, ZK_STEP_ARGS(row, out));
}
/* the step's first phase as the rollout begins it (NAME_rollout.h: "The rollout begins with
 * (0, -step_length, x0)") */
static inline void begin(zk_real* mem, const zk_real* opt) {
  ZK_FN(_controller_begin)(mem, 0, -opt[ZK_ID(_OPT_STEP_LENGTH)], opt[ZK_ID(_OPT_X0)]);
}
#endif

#ifdef ZK_ONLY
volatile zk_real zk_sink; /* what main computes, kept */

int main(void) {
  zk_real p[ZK_ID(_N_P)], opt[ZK_ID(_N_OPT)];
  zk_index n_out = 0;
  ZK_FN(_defaults)(p, opt);
#if ZK_ONLY == 1
  {
    zk_real mem[ZK_ID(_N_MEM)], out[N_OUT], row[ZK_ID(_REC_WIDTH)];
    memset(row, 0, sizeof row);
    begin(mem, opt);
    zk_sink = (zk_real)step(opt, mem, row, out) + out[0];
  }
#elif ZK_ONLY == 2
  {
    zk_real rows[2 * ZK_ID(_REC_WIDTH)]; /* on the stack: the image's RAM is the rollout's own */
    zk_sink = (zk_real)ZK_FN(_rollout)(p, opt, rows, 2, &n_out, NULL) + rows[0];
  }
#else
  zk_sink = p[0] + opt[0];
#endif
  (void)n_out;
  return 0;
}
#else
#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)

static volatile uint32_t wraps;
void SysTick_Handler(void);
void SysTick_Handler(void) { ++wraps; }

static void clock_run(int on) {
  SYST_RVR = 0xFFFFFFu;
  SYST_CVR = 0;
  SYST_CSR = on ? 7u : 0u; /* processor clock, interrupt at each wrap, enabled */
  while (on && SYST_CVR == 0) continue; /* the first tick loads the reload value: from there it counts */
}

static uint64_t ticks(void) {
  uint32_t w, v;
  do {
    w = wraps;
    v = SYST_CVR;
  } while (w != wraps);
  return (uint64_t)w * 0x1000000u + (0xFFFFFFu - v);
}

static zk_real rec[ROWS * ZK_ID(_REC_WIDTH)];

/* r0 iterations of two instructions (subs, bne): the calibration of ticks to instructions */
static void spin(uint32_t n) {
  __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

int main(void) {
  zk_real p[ZK_ID(_N_P)], opt[ZK_ID(_N_OPT)];
  zk_index n_out = 0;
  uint64_t t0;
  int event;
  const uint32_t spins = 1000000u;
  clock_run(1);
  t0 = ticks();
  spin(spins);
  printf("calibration %lu %llu\n", (unsigned long)(2 * spins), (unsigned long long)(ticks() - t0));
  ZK_FN(_defaults)(p, opt);
  t0 = ticks();
  event = ZK_FN(_rollout)(p, opt, rec, ROWS, &n_out, NULL);
  printf("rollout %lld %llu %d\n", (long long)n_out, (unsigned long long)(ticks() - t0), event);
#ifdef ZK_STEP_ARGS
  {
    zk_real mem[ZK_ID(_N_MEM)], out[N_OUT];
    uint64_t total = 0, most = 0, dt;
    zk_index k, calls = 0;
    int differ = 0, used = 0;
    begin(mem, opt);
    for (k = 0; k < n_out; ++k) {
      const zk_real* row = rec + k * ZK_ID(_REC_WIDTH);
      if (row[ZK_ID(_REC_STEPPED)] != 0) break; /* the first landing: a new phase */
      t0 = ticks();
      step(opt, mem, row, out);
      dt = ticks() - t0;
      total += dt;
      most = dt > most ? dt : most;
      ++calls;
      differ += ZK_STEP_DIFFERS(row, out) != 0;
    }
    printf("step %lld %llu %llu %d\n", (long long)calls, (unsigned long long)total, (unsigned long long)most, differ);
    /* the stack of one call (no SysTick: its exception frame would count) */
    clock_run(0);
    {
      uint32_t* sp;
      uint32_t* w;
      __asm__ volatile("mov %0, sp" : "=r"(sp));
      for (w = sp - PAINT_WORDS; w < sp - 16; ++w) *w = PAINT;
      begin(mem, opt);
      step(opt, mem, rec, out);
      for (w = sp - PAINT_WORDS; w < sp - 16 && *w == PAINT; ++w) continue;
      used = (int)((char*)sp - (char*)w);
    }
    printf("stack %d\n", used);
  }
#endif
  return 0;
}
#endif
