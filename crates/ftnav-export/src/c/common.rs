//! The C helpers both architectures share: the tanh table, dense layers, rounding to
//! wheel commands, reading normalisation.

use crate::literal::c_float;
use crate::tanh;
use std::fmt::Write;

/// Helpers shared by both architectures: dense layers, rounding, reading normalisation.
const COMMON: &str = r#"#include "ftnav_policy.h"

#include <math.h>
#include <string.h>

#if defined(__AVR__)
#include <avr/pgmspace.h>
#define FTNAV_ROM PROGMEM
#define FTNAV_RD(p) pgm_read_float(p)
#define FTNAV_RD_I8(p) ((int8_t)pgm_read_byte(p))
#else
#define FTNAV_ROM
#define FTNAV_RD(p) (*(p))
#define FTNAV_RD_I8(p) (*(p))
#endif

@TANH_TABLE@
/* The kind of an input: multiplying by 0, 1 or -1 is exact, so those products need no
   float multiplication (the sum and its order are unchanged). */
#define IN_ZERO 0
#define IN_ONE 1
#define IN_MINUS_ONE 2
#define IN_OTHER 3

static uint8_t input_kind(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    if ((u << 1) == 0) return IN_ZERO;
    if (u == 0x3f800000ul) return IN_ONE;
    if (u == 0xbf800000ul) return IN_MINUS_ONE;
    return IN_OTHER;
}

/* tanh(x): +-1 for |x| >= TANH_RANGE; |x| - |x|^3 / 3 for |x| < 1 / TANH_STEPS (the next
   term of the series is below 5e-9 there); else the quadratic of |x|'s interval of
   1 / TANH_STEPS in the position t in [0, 1) within it; with x's sign; NaN stays NaN.
   TANH_STEPS |x| is formed by adding log2(TANH_STEPS) to the exponent (exact), and the
   comparisons are on the bits. */
static float table_tanh(float x)
{
    uint32_t u, sign;
    float r;
    memcpy(&u, &x, sizeof u);
    sign = u & 0x80000000ul;
    u &= 0x7fffffff;
    if (u >= TANH_RANGE_BITS) {
        if (u > 0x7f800000ul) return x; /* NaN */
        r = 1.0f;
    } else if (u < TANH_FIRST_BITS) {
        memcpy(&r, &u, sizeof r);
        r = r - r * (r * r) * (1.0f / 3.0f);
    } else {
        float v, t;
        uint16_t i;
        const float *c;
        u += (uint32_t)TANH_LOG2_STEPS << 23;
        memcpy(&v, &u, sizeof v);
        i = (uint16_t)v;
        t = v - (float)i; /* exact */
        c = TANH_TABLE[i];
        r = FTNAV_RD(c) + t * (FTNAV_RD(c + 1) + t * FTNAV_RD(c + 2));
    }
    memcpy(&u, &r, sizeof u);
    u |= sign;
    memcpy(&r, &u, sizeof r);
    return r;
}

/* For o < n_out: acc[o] = (start + sum_j w[o * stride + j] x[j]) summed in order of j < n,
   where start is acc[o] + pre[o] (pre in ROM, if not NULL) or, with fresh set, nothing
   (the first product is not added to 0, which gives the same value). */
static void mac(const float *w, uint8_t stride, const float *x, uint8_t n, uint8_t n_out,
                float *acc, uint8_t fresh, const float *pre)
{
    uint8_t kind[WIDEST_INPUT];
    uint8_t o, j, special = 0;
    for (j = 0; j < n; ++j) {
        kind[j] = input_kind(x[j]);
        special |= (uint8_t)(kind[j] != IN_OTHER);
    }
    for (o = 0; o < n_out; ++o, w += stride) {
        const float *wj = w, *xj = x;
        uint8_t left = n;
        float a = 0.0f;
        if (!fresh) {
            a = acc[o];
            if (pre) a += FTNAV_RD(pre + o);
        }
        if (!special) {
            if (fresh) {
                a = FTNAV_RD(wj) * *xj;
                ++wj;
                ++xj;
                --left;
            }
            for (; left; --left, ++wj, ++xj) a += FTNAV_RD(wj) * *xj;
        } else {
            const uint8_t *kj = kind;
            for (; left; --left, ++wj, ++xj, ++kj) {
                if (*kj == IN_OTHER) {
                    a += FTNAV_RD(wj) * *xj;
                } else if (*kj == IN_ONE) {
                    a += FTNAV_RD(wj);
                } else if (*kj == IN_MINUS_ONE) {
                    a -= FTNAV_RD(wj);
                }
            }
        }
        acc[o] = a;
    }
}

/* y[o] = act(acc[o] + b[o]). */
static void finish(const float *b, float *acc, uint8_t n_out, float *y, uint8_t use_tanh)
{
    uint8_t o;
    for (o = 0; o < n_out; ++o) {
        float a = acc[o] + FTNAV_RD(b + o);
        y[o] = use_tanh ? table_tanh(a) : a;
    }
}

/* y = act(W x + b), W row-major (out x in); products summed in input order, then + b. */
static void dense(const float *w, const float *b, const float *x, uint8_t n_in,
                  uint8_t n_out, float *y, uint8_t use_tanh)
{
    mac(w, n_in, x, n_in, n_out, y, 1, NULL);
    finish(b, y, n_out, y, use_tanh);
}

/* round(clamp(50 y, -50, 50)), halves away from zero; *margin = distance of the clamped
   value from the nearest rounding step (k + 1/2 with |k + 1/2| < 50). */
static int16_t to_wheel(float y, float *margin)
{
    const float max = (float)FTNAV_MAX_COMMAND;
    float v = y * max;
    float t, d;
    if (v != v) { /* NaN: ftnav's `as i32` gives 0 */
        *margin = 0.0f;
        return 0;
    }
    if (v > max) v = max;
    if (v < -max) v = -max;
    t = (float)(int16_t)v; /* truncation toward zero, exact for |v| <= 50 */
    d = v - t;             /* exact, in (-1, 1) */
    if (v >= max - 0.5f) {
        *margin = v - (max - 0.5f);
    } else if (v <= 0.5f - max) {
        *margin = (0.5f - max) - v;
    } else {
        float e = (d < 0.0f ? -d : d) - 0.5f;
        *margin = e < 0.0f ? -e : e;
    }
    if (d >= 0.5f) t += 1.0f;
    if (d <= -0.5f) t -= 1.0f;
    return (int16_t)t;
}

/* o = range / max range, the range clamped to [0, max range]; right, front, left. */
static void range_inputs(const ftnav_observation *obs, float *o)
{
    uint8_t i;
    for (i = 0; i < 3; ++i) {
        float r = obs->ranges_m[i];
        if (!(r >= 0.0f)) r = 0.0f;
        if (r > FTNAV_MAX_RANGE_M) r = FTNAV_MAX_RANGE_M;
        o[i] = r / FTNAV_MAX_RANGE_M;
    }
}
"#;

/// The tanh table and the sizes the helpers need.
fn tanh_table(widest_input: usize) -> String {
    let mut s = format!(
        "#define WIDEST_INPUT {widest_input}\n\
         #define TANH_STEPS {steps}\n\
         #define TANH_LOG2_STEPS {log2_steps}\n\
         #define TANH_RANGE {range}\n\
         #define TANH_RANGE_BITS 0x{range_bits:08x}ul /* the bits of (float)TANH_RANGE */\n\
         #define TANH_FIRST_BITS 0x{first_bits:08x}ul /* the bits of 1.0f / TANH_STEPS */\n\
         \n\
         /* tanh on [i / TANH_STEPS, (i + 1) / TANH_STEPS): c0 + t (c1 + t c2), the quadratic\n\
         \x20  through tanh at the interval's three Chebyshev nodes (stands in for tanhf). */\n\
         static const float TANH_TABLE[{n}][{k}] FTNAV_ROM = {{\n",
        steps = tanh::STEPS_PER_UNIT,
        log2_steps = tanh::STEPS_PER_UNIT.trailing_zeros(),
        range = tanh::RANGE,
        range_bits = (tanh::RANGE as f32).to_bits(),
        first_bits = tanh::FIRST.to_bits(),
        n = tanh::RANGE * tanh::STEPS_PER_UNIT,
        k = tanh::COEFFICIENTS,
    );
    for c in tanh::table() {
        let line: Vec<String> = c.iter().map(|&v| c_float(v)).collect();
        let _ = writeln!(s, "    {{{}}},", line.join(", "));
    }
    s.push_str("};\n");
    s
}

/// [`COMMON`] with the tanh table for layers of at most `widest_input` inputs.
pub(super) fn helpers(widest_input: usize) -> String {
    COMMON.replace("@TANH_TABLE@", &tanh_table(widest_input))
}
