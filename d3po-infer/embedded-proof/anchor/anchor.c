/* The C anchor: the Building-9d actor (29+9 -> 64 -> 64 -> 23, tanh, clip)
 * in plain C, built with arm-none-eabi-gcc -O3 for Cortex-M4F and run in the
 * same QEMU as the Rust firmware, so its instruction count has a reference a
 * C engineer trusts. Two kernels: the loop a port starts from (y += x_i * row
 * over all outputs), and the Rust kernel's blocking (16 accumulators held in
 * registers while the inputs stream). Reads the committed model file
 * (../models/building9d.d3po, linked by anchor.S); same inputs as cases.rs.
 * Freestanding: no libc, semihosting by hand, SysTick counts instructions
 * under -icount shift=0 (calibrated with a 2-instruction loop). */
#include <stdint.h>

extern const unsigned char model[];

#define OBS 29
#define PREF 9
#define H 64
#define OUT 23

static float h0[H], h1[H], y[OUT];

/* d3po-infer's tanh (src/policy/tanh.rs): same constants, same operations. */
static inline float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
static inline float fast_tanh(float x) {
    x = clampf(x, -8.2f, 8.2f);
    float x2 = x * x;
    float p = x * (9.999992177e-1f + x2 * (1.289539078e-1f + x2 * (2.919378594e-3f + x2 * 1.110303165e-5f)));
    float q = 1.0f + x2 * (4.622844063e-1f + x2 * (2.368386613e-2f + x2 * (2.342974146e-4f + x2 * 2.358187105e-7f)));
    return clampf(p / q, -1.0f, 1.0f);
}

/* y = b + x W, W input-major: the plain loop. */
static void dense_plain(const float *x, int n_in, const float *w, const float *b, int n_out, float *out) {
    for (int o = 0; o < n_out; o++) out[o] = b[o];
    for (int i = 0; i < n_in; i++) {
        float xi = x[i];
        const float *row = w + i * n_out;
        for (int o = 0; o < n_out; o++) out[o] += xi * row[o];
    }
}

/* The same, 16 columns at a time in registers (ragged rest: plain). */
static void dense_blocked(const float *x, int n_in, const float *w, const float *b, int n_out, float *out) {
    int col = 0;
    for (; col + 16 <= n_out; col += 16) {
        float acc[16];
        for (int c = 0; c < 16; c++) acc[c] = b[col + c];
        for (int i = 0; i < n_in; i++) {
            float xi = x[i];
            const float *row = w + i * n_out + col;
            for (int c = 0; c < 16; c++) acc[c] += xi * row[c];
        }
        for (int c = 0; c < 16; c++) out[col + c] = acc[c];
    }
    for (; col < n_out; col++) {
        float acc = b[col];
        for (int i = 0; i < n_in; i++) acc += x[i] * w[i * n_out + col];
        out[col] = acc;
    }
}

typedef void (*dense_fn)(const float *, int, const float *, const float *, int, float *);

static const float *params(void) {
    uint32_t hlen = model[8] | model[9] << 8 | model[10] << 16 | (uint32_t)model[11] << 24;
    return (const float *)(model + (16 + hlen + 15) / 16 * 16);
}

__attribute__((noinline)) static void act(dense_fn dense, const float *obs, const float *pref) {
    const float *p = params();
    const float *mean = p, *var = p + OBS, *low = p + 2 * OBS, *high = low + OUT;
    const float *w0 = high + 2 * OUT, *b0 = w0 + (OBS + PREF) * H;
    const float *w1 = b0 + H, *b1 = w1 + H * H, *w2 = b1 + H, *b2 = w2 + H * OUT;
    float x[OBS + PREF];
    for (int i = 0; i < OBS; i++) {
        float v = var[i] + 1e-8f, r;
        __asm__("vsqrt.f32 %0, %1" : "=t"(r) : "t"(v));
        x[i] = clampf((obs[i] - mean[i]) / r, -10.0f, 10.0f);
    }
    for (int k = 0; k < PREF; k++) x[OBS + k] = pref[k];
    dense(x, OBS + PREF, w0, b0, H, h0);
    for (int o = 0; o < H; o++) h0[o] = fast_tanh(h0[o]);
    dense(h0, H, w1, b1, H, h1);
    for (int o = 0; o < H; o++) h1[o] = fast_tanh(h1[o]);
    dense(h1, H, w2, b2, OUT, y);
    for (int o = 0; o < OUT; o++) y[o] = clampf(y[o], low[o], high[o]);
}

/* -- board: semihosting, SysTick -------------------------------------------- */
static int semihost(int op, const void *arg) {
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}
static void puts_(const char *s) { semihost(0x04, s); }
static void putu(uint32_t v) {
    char b[12], *e = b + 11;
    *e = 0;
    do { *--e = '0' + v % 10; v /= 10; } while (v);
    puts_(e);
}
#define SYST_CSR (*(volatile uint32_t *)0xE000E010)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018)

static void putx(uint32_t v) {
    char b[9];
    for (int k = 7; k >= 0; k--, v >>= 4) b[k] = "0123456789abcdef"[v & 15];
    b[8] = 0;
    puts_(b);
}
static uint32_t ticks_of(void (*f)(void)) {
    uint32_t a = SYST_CVR;
    f();
    return (a - SYST_CVR) & 0xFFFFFF;
}
#define LOOP 1000000u
static void calibrate(void) { /* LOOP iterations of subs; bne = 2·LOOP instructions */
    uint32_t n = LOOP;
    __asm__ volatile("1: subs %0, #1\n bne 1b" : "+r"(n));
}
static float obs[OBS], pref[PREF];
static void run_plain(void) { act(dense_plain, obs, pref); }
static void run_blocked(void) { act(dense_blocked, obs, pref); }

static void report(const char *name, uint32_t t, uint32_t cal) {
    puts_(name);
    putu((uint32_t)((uint64_t)t * 2 * LOOP / cal));
    puts_(" instructions; action[0..3] bits");
    for (int k = 0; k < 3; k++) {
        union { float f; uint32_t u; } v = {y[k]};
        puts_(" ");
        putx(v.u);
    }
    puts_("\n");
}

void reset(void) {
    *(volatile uint32_t *)0xE000ED88 |= 0xFu << 20; /* CPACR: enable the FPU */
    __asm__ volatile("dsb\n isb");
    for (int i = 0; i < OBS; i++) obs[i] = (i - 3.0f) / 4.0f;
    float sum = 0;
    for (int k = 0; k < PREF; k++) sum += k + 1.0f;
    for (int k = 0; k < PREF; k++) pref[k] = (k + 1.0f) / sum;
    SYST_RVR = 0xFFFFFF; SYST_CVR = 0; SYST_CSR = 5;
    uint32_t cal = ticks_of(calibrate);
    report("C plain   act: ", ticks_of(run_plain), cal);
    report("C blocked act: ", ticks_of(run_blocked), cal);
    semihost(0x18, (const void *)0x20026); /* SYS_EXIT, ADP_Stopped_ApplicationExit */
    for (;;) {}
}

extern uint32_t __stack_top;
__attribute__((section(".vectors"), used)) static const void *vectors[2] = {&__stack_top, reset};
