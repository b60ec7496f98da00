/* rc_math.c - the few library functions whose Python behaviour the port must match.
 *
 * Python's min/max of two values, math.hypot and x ** 2 are not the obvious C
 * calls: glibc hypot() and x * x differ from them in the last bit for about
 * 0.1 % of inputs. The double build reproduces Python exactly; the float32
 * build uses the plain formulas (tier B compares it within tolerances).
 */
#include <math.h>
#include <float.h>

#include "rc.h"

/* Python min(a, b): a unless b < a (so a NaN b gives a). */
rc_real rc_min(rc_real a, rc_real b)
{
    return b < a ? b : a;
}

/* Python max(a, b): a unless b > a. */
rc_real rc_max(rc_real a, rc_real b)
{
    return b > a ? b : a;
}

#ifdef RC_DOUBLE
/* Exact product x*y = hi + lo (Dekker's mul12 with Veltkamp splitting; no fma). */
static void rc_two_product(double x, double y, double *hi, double *lo)
{
    double t = x * 134217729.0; /* 2^27 + 1 */
    double xh = t - (t - x);
    double xl = x - xh;
    double u = y * 134217729.0;
    double yh = u - (u - y);
    double yl = y - yh;
    double p = xh * yh;
    double q = xh * yl + xl * yh;
    *hi = p + q;
    *lo = p - *hi + q + xl * yl;
}

/* CPython's math.hypot for two arguments (Modules/mathmodule.c, vector_norm):
 * scale by a power of two, sum the squares with compensated error terms, one
 * square root, one differential correction. Correctly rounded in nearly all
 * cases, and unlike glibc hypot() bit-identical to the Python reference. */
double rc_hypot(double x, double y)
{
    double a = fabs(x), b = fabs(y);
    double max = 0.0, subnormal_scale = 1.0, scale, h, csum = 1.0, frac1 = 0.0, frac2 = 0.0;
    double hi, lo, sum, v[2];
    int max_e, i;
    if (isinf(a) || isinf(b)) {
        return (double)INFINITY;
    }
    if (isnan(a) || isnan(b)) {
        return (double)NAN;
    }
    if (a > max) {
        max = a;
    }
    if (b > max) {
        max = b;
    }
    if (max == 0.0) {
        return max;
    }
    (void)frexp(max, &max_e);
    if (max_e < -1023) { /* subnormal: make normal first, as CPython does */
        a /= DBL_MIN;
        b /= DBL_MIN;
        max /= DBL_MIN;
        subnormal_scale = DBL_MIN;
        (void)frexp(max, &max_e);
    }
    scale = ldexp(1.0, -max_e);
    v[0] = a;
    v[1] = b;
    for (i = 0; i < 2; i++) {
        double s = v[i] * scale;            /* lossless scaling */
        rc_two_product(s, s, &hi, &lo);     /* lossless squaring */
        sum = csum + hi;                    /* lossless addition (|csum| >= |hi|) */
        frac2 += (csum - sum) + hi;
        csum = sum;
        frac1 += lo;
    }
    h = sqrt(csum - 1.0 + (frac1 + frac2));
    rc_two_product(-h, h, &hi, &lo);
    sum = csum + hi;
    frac2 += (csum - sum) + hi;
    csum = sum;
    frac1 += lo;
    h += (csum - 1.0 + (frac1 + frac2)) / (2.0 * h); /* differential correction */
    return subnormal_scale * (h / scale);
}

/* Python's x ** 2 is C pow(x, 2.0), which is not always x * x; a volatile
 * exponent keeps the compiler from folding pow(x, 2.0) into x * x. */
double rc_square_like_python(double x)
{
    volatile double two = 2.0;
    return pow(fabs(x), two);
}
#else
float rc_hypot(float x, float y)
{
    return sqrtf(x * x + y * y);
}

float rc_square_like_python(float x)
{
    return x * x;
}
#endif

/* Portable single-precision sine and cosine (defined in both builds; the float32 step
 * uses them through RC_SIN and RC_COS, the double build keeps libm's sin and cos).
 *
 * Why: glibc's sinf/cosf and newlib's differ in the last bit for some inputs, so the
 * float32 step on the host and on the Cortex-M4 would not give the same bits. These
 * use only IEEE +, -, * and int/float conversions, all exactly rounded on both.
 *
 * Range reduction (Cody-Waite): q = nearest integer to x 2/pi and
 *   r = (((x - q P1) - q P2) - q P3) - q P4,   P1 + P2 + P3 + P4 = pi/2 within 1e-19,
 * where P1, P2, P3 have at most 11 significant bits, so q Pi is exact for |q| < 2^13
 * (|x| <= RC_TRIG_REDUCE_MAX). Then |r| <= pi/4 and, with z = r^2,
 *   sin r = r + r z (S1 + S2 z + S3 z^2)                 relative error < 4e-9
 *   cos r = (1 - z/2) + z^2 (C1 + C2 z + C3 z^2)         relative error < 2e-10
 * (minimax coefficients fitted for this file by iteratively reweighted least squares
 * on [0, pi/4], rounded to float); quadrant q mod 4 picks +-sin r or +-cos r.
 *
 * Accuracy: at most 2 ulp from the correctly rounded result for |x| <= 8192 rad (every
 * float in [0, 4 pi] checked; tests/integration/firmware/test_cortex_m4.py samples
 * the whole range against math.sin). Odd/even symmetry is exact. Beyond 8192 rad the
 * argument is first reduced by fmodf(x, 2 pi as a float): bounded, deterministic, not
 * accurate (the controller never goes there: compass |c| <= 2 pi, so |2c| <= 4 pi).
 * NaN gives the same NaN, +-inf the default NaN.
 */
#define RC_TRIG_TWO_OVER_PI 0x1.45f306p-1f
#define RC_TRIG_TWO_PI 0x1.921fb6p+2f
#define RC_TRIG_REDUCE_MAX 0x1p+13f
#define RC_TRIG_P1 0x1.92p+0f
#define RC_TRIG_P2 0x1.fb4p-12f
#define RC_TRIG_P3 0x1.444p-24f
#define RC_TRIG_P4 0x1.68c234p-39f
#define RC_TRIG_S1 -0x1.555546p-3f
#define RC_TRIG_S2 0x1.11073ap-7f
#define RC_TRIG_S3 -0x1.9943ep-13f
#define RC_TRIG_C1 0x1.55554ap-5f
#define RC_TRIG_C2 -0x1.6c0c34p-10f
#define RC_TRIG_C3 0x1.99eb9cp-16f

/* r = x - q pi/2 with |r| <= pi/4 (about); the quadrant q goes to *quadrant. */
static float rc_trig_reduce(float x, int32_t *quadrant)
{
    float fn, k;
    int32_t q;
    if (fabsf(x) > RC_TRIG_REDUCE_MAX) {
        x = fmodf(x, RC_TRIG_TWO_PI);
    }
    fn = x * RC_TRIG_TWO_OVER_PI;
    q = (int32_t)(fn + (fn >= 0.0f ? 0.5f : -0.5f)); /* round half away from zero */
    k = (float)q;
    *quadrant = q;
    return (((x - k * RC_TRIG_P1) - k * RC_TRIG_P2) - k * RC_TRIG_P3) - k * RC_TRIG_P4;
}

/* sin r on [-pi/4, pi/4] */
static float rc_sin_kernel(float r)
{
    float z = r * r;
    float poly = (RC_TRIG_S3 * z + RC_TRIG_S2) * z + RC_TRIG_S1;
    return r + (r * z) * poly;
}

/* cos r on [-pi/4, pi/4] */
static float rc_cos_kernel(float r)
{
    float z = r * r;
    float poly = (RC_TRIG_C3 * z + RC_TRIG_C2) * z + RC_TRIG_C1;
    return (1.0f - 0.5f * z) + (z * z) * poly;
}

float rc_sinf(float x_rad)
{
    int32_t q;
    float r;
    if (!isfinite(x_rad)) {
        return isnan(x_rad) ? x_rad : NAN;
    }
    r = rc_trig_reduce(x_rad, &q);
    switch (q & 3) {
    case 0:
        return rc_sin_kernel(r);
    case 1:
        return rc_cos_kernel(r);
    case 2:
        return -rc_sin_kernel(r);
    default:
        return -rc_cos_kernel(r);
    }
}

float rc_cosf(float x_rad)
{
    int32_t q;
    float r;
    if (!isfinite(x_rad)) {
        return isnan(x_rad) ? x_rad : NAN;
    }
    r = rc_trig_reduce(x_rad, &q);
    switch (q & 3) {
    case 0:
        return rc_cos_kernel(r);
    case 1:
        return -rc_sin_kernel(r);
    case 2:
        return -rc_cos_kernel(r);
    default:
        return rc_sin_kernel(r);
    }
}
