/* bench_main.c - the benchmark harness: rc_step over a stimulus the host puts in RAM.
 *
 * The host (the Unicorn emulator of experiments/firmware_target.py, or a debugger
 * script on a real board) talks to the harness through one mailbox, bench_io:
 *
 *   main: probe the FPU, enable the DWT cycle counter, then forever
 *           bench_host_sync();   <- the host stops here, fills bench_io, resumes
 *           execute bench_io.op
 *
 *   BENCH_OP_INIT  rc_init(&bench_robot, &bench_params, bench_io.mode) -> status
 *   BENCH_OP_RUN   for each of bench_io.count steps: an optional rc_reset, then
 *                  rc_step, its output, the whole rc_state after it and the DWT
 *                  cycles of the rc_step call go to bench_io.out[i]
 *   BENCH_OP_TRIG  rc_sinf and rc_cosf of bench_io.trig_x[0 .. count)
 *
 * bench_layout gives the host every size and offset it needs, so nothing about the
 * target's struct layout is assumed.
 */
#include <stddef.h>
#include <stdint.h>

#include "rc.h"
#include "rc_config.h"

#define BENCH_CHUNK 64
#define BENCH_TRIG 256

#define BENCH_OP_INIT 1u
#define BENCH_OP_RUN 2u
#define BENCH_OP_TRIG 3u

/* Debug and trace: DEMCR.TRCENA, DWT_CTRL.CYCCNTENA, DWT_CYCCNT (ARMv7-M ARM, C1). */
#define RC_DEMCR (*(volatile uint32_t *)0xE000EDFCu)
#define RC_DEMCR_TRCENA (1u << 24)
#define RC_DWT_CTRL (*(volatile uint32_t *)0xE0001000u)
#define RC_DWT_CTRL_CYCCNTENA 1u
#define RC_DWT_CYCCNT (*(volatile uint32_t *)0xE0001004u)

typedef struct bench_step_in {
    rc_sample sample;
    rc_command command;
    uint8_t has_command;
    uint8_t has_reset;
    rc_real reset_heading_rad;
} bench_step_in;

typedef struct bench_step_out {
    rc_output output;
    rc_state state;
    int32_t reset_status;
    uint32_t cycles;                /* DWT_CYCCNT around rc_step (0 in the emulator) */
} bench_step_out;

typedef struct bench_mailbox {
    uint32_t op;
    int32_t mode;
    uint32_t count;
    int32_t status;
    bench_step_in in[BENCH_CHUNK];
    bench_step_out out[BENCH_CHUNK];
    float trig_x[BENCH_TRIG];
    float trig_sin[BENCH_TRIG];
    float trig_cos[BENCH_TRIG];
} bench_mailbox;

/* What main found out about the FPU before the first step. */
typedef struct bench_fpu_report {
    uint32_t fpscr;                 /* FPSCR as the step runs with it */
    uint32_t subnormal_product;     /* bits of 0x1p-126f * 0x1p-3f: 0x00100000 unless flushed */
    uint32_t invalid_nan;           /* bits of 0.0f / 0.0f: the default NaN */
    uint32_t ready;                 /* 1 once main reached the host loop */
} bench_fpu_report;

typedef union bench_bits {
    float f;
    uint32_t u;
} bench_bits;

const rc_params bench_params = RC_CONFIG_INIT;
rc_state bench_robot;
bench_mailbox bench_io;
bench_fpu_report bench_fpu;
volatile float bench_probe_operands[3] = {0x1p-126f, 0x1p-3f, 0.0f};

/* Sizes and offsets, in the order experiments/firmware_target.py reads them. */
const uint32_t bench_layout[] = {
    0x52434231u, /* "RCB1" */
    (uint32_t)sizeof(rc_real),
    (uint32_t)sizeof(rc_params),
    (uint32_t)sizeof(rc_state),
    (uint32_t)sizeof(rc_sample),
    (uint32_t)sizeof(rc_command),
    (uint32_t)sizeof(rc_output),
    (uint32_t)offsetof(rc_sample, has_wheels),
    (uint32_t)offsetof(rc_state, counters),
    (uint32_t)offsetof(rc_state, wheel_integral_v),
    (uint32_t)sizeof(bench_step_in),
    (uint32_t)offsetof(bench_step_in, command),
    (uint32_t)offsetof(bench_step_in, has_command),
    (uint32_t)offsetof(bench_step_in, has_reset),
    (uint32_t)offsetof(bench_step_in, reset_heading_rad),
    (uint32_t)sizeof(bench_step_out),
    (uint32_t)offsetof(bench_step_out, state),
    (uint32_t)offsetof(bench_step_out, reset_status),
    (uint32_t)offsetof(bench_step_out, cycles),
    (uint32_t)offsetof(bench_mailbox, in),
    (uint32_t)offsetof(bench_mailbox, out),
    (uint32_t)offsetof(bench_mailbox, trig_x),
    (uint32_t)offsetof(bench_mailbox, trig_sin),
    (uint32_t)offsetof(bench_mailbox, trig_cos),
    BENCH_CHUNK,
    BENCH_TRIG,
};

/* The host's stop: it fills bench_io here and resumes at the return address. */
__attribute__((noinline, used)) void bench_host_sync(void)
{
    __asm volatile("" ::: "memory");
}

static void bench_probe_fpu(void)
{
    bench_bits b;
    uint32_t fpscr;
    __asm volatile("vmrs %0, fpscr" : "=r"(fpscr));
    bench_fpu.fpscr = fpscr;
    b.f = bench_probe_operands[0] * bench_probe_operands[1];
    bench_fpu.subnormal_product = b.u;
    b.f = bench_probe_operands[2] / bench_probe_operands[2];
    bench_fpu.invalid_nan = b.u;
}

static void bench_run(void)
{
    uint32_t i, n = bench_io.count < BENCH_CHUNK ? bench_io.count : BENCH_CHUNK;
    for (i = 0; i < n; i++) {
        const bench_step_in *in = &bench_io.in[i];
        bench_step_out *out = &bench_io.out[i];
        uint32_t t0;
        out->reset_status = in->has_reset
            ? rc_reset(&bench_robot, &bench_params, in->reset_heading_rad) : RC_OK;
        t0 = RC_DWT_CYCCNT;
        rc_step(&bench_robot, &bench_params, &in->sample, in->has_command ? &in->command : 0,
                &out->output);
        out->cycles = RC_DWT_CYCCNT - t0;
        out->state = bench_robot;
    }
    bench_io.status = RC_OK;
}

static void bench_trig(void)
{
    uint32_t i, n = bench_io.count < BENCH_TRIG ? bench_io.count : BENCH_TRIG;
    for (i = 0; i < n; i++) {
        bench_io.trig_sin[i] = rc_sinf(bench_io.trig_x[i]);
        bench_io.trig_cos[i] = rc_cosf(bench_io.trig_x[i]);
    }
    bench_io.status = RC_OK;
}

int main(void)
{
    bench_probe_fpu();
    RC_DEMCR |= RC_DEMCR_TRCENA;
    RC_DWT_CYCCNT = 0u;
    RC_DWT_CTRL |= RC_DWT_CTRL_CYCCNTENA;
    bench_fpu.ready = 1u;
    for (;;) {
        bench_host_sync();
        switch (bench_io.op) {
        case BENCH_OP_INIT:
            bench_io.status = rc_init(&bench_robot, &bench_params, bench_io.mode);
            break;
        case BENCH_OP_RUN:
            bench_run();
            break;
        case BENCH_OP_TRIG:
            bench_trig();
            break;
        default:
            bench_io.status = RC_ERR_ARG;
            break;
        }
    }
}
