/* rc_angles.c - the one wrap function (robot_ctrl/angles.py). */
#include <math.h>

#include "rc.h"

/* wrap(a) = ((a + pi) mod 2 pi) - pi in [-pi, pi), exact remainder; non-finite unchanged. */
rc_real rc_wrap(const rc_params *p, rc_real angle_rad)
{
    rc_real r, wrapped;
    if (!isfinite(angle_rad)) {
        return angle_rad;
    }
    r = RC_FMOD(angle_rad + p->pi, p->two_pi);
    if (r < RC_LIT(0.0)) {
        r += p->two_pi;
    }
    wrapped = r - p->pi;
    if (wrapped >= p->pi) { /* rounding can land on +pi; the interval is half-open */
        wrapped -= p->two_pi;
    }
    return wrapped;
}

/* theta_u[k] = theta_u[k-1] + wrap(theta[k] - theta_u[k-1]) */
rc_real rc_unwrap_step(const rc_params *p, rc_real previous_unwrapped_rad, rc_real wrapped_rad)
{
    return previous_unwrapped_rad + rc_wrap(p, wrapped_rad - previous_unwrapped_rad);
}

/* True for a canonical heading in [-pi, pi). */
int rc_is_wrapped(const rc_params *p, rc_real angle_rad)
{
    return -p->pi <= angle_rad && angle_rad < p->pi;
}
