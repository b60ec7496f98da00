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
