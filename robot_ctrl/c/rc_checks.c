/* rc_checks.c - input checks and rejection counters (robot_ctrl/estimators/base.py).
 *
 * Bad readings never reach the state: each check says whether a reading is
 * usable and counts the ones that are not. A missing compass (between its
 * 20 Hz samples) is normal and not counted; a NaN compass is.
 */
#include <math.h>

#include "rc.h"

/* Present, and every wheel speed finite and within the plausible limit. */
int rc_usable_wheels(const rc_params *p, const rc_sample *in)
{
    int32_t i;
    if (!in->has_wheels) {
        return 0;
    }
    for (i = 0; i < p->kin.wheel_count; i++) {
        rc_real v = in->wheel_mps[i];
        if (!(isfinite(v) && RC_FABS(v) <= p->check.wheel_speed_limit_mps)) {
            return 0;
        }
    }
    return 1;
}

/* The gyro rate if present, finite and below saturation; else counted. */
int rc_take_gyro(rc_state *s, const rc_params *p, const rc_sample *in, rc_real *gyro_out)
{
    rc_real g = in->gyro_rad_s;
    if (!in->has_gyro || !isfinite(g) || RC_FABS(g) >= p->check.gyro_limit_rad_s) {
        s->counters.rejected_gyro++;
        return 0;
    }
    *gyro_out = g;
    return 1;
}

/* Whether the wheel speeds are usable; else counted. */
int rc_take_wheels(rc_state *s, const rc_params *p, const rc_sample *in)
{
    if (!rc_usable_wheels(p, in)) {
        s->counters.rejected_encoder++;
        return 0;
    }
    return 1;
}

/* The corrected compass heading if a finite one within +-2 pi arrived. */
int rc_take_compass(rc_state *s, const rc_params *p, const rc_sample *in, rc_real *compass_out)
{
    rc_real c = in->compass_rad;
    if (!in->has_compass) {
        return 0;
    }
    if (!(isfinite(c) && RC_FABS(c) <= p->check.compass_max_abs_rad)) {
        s->counters.rejected_compass++;
        return 0;
    }
    *compass_out = rc_compass_corrected(p, c);
    return 1;
}
