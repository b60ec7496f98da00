/* rc_fusion.c - the paper's method, robot_ctrl/estimators/fusion.py.
 *
 * Rate fusion (eq. 3): omega = w_g omega_g + w_e omega_e (one sensor alone
 * when the other is unusable, the last rate when both are).
 * Complementary filter (eq. 5, forward difference), compass zero-order hold:
 *
 *   pred[k]  = theta[k-1] + dt omega[k]
 *   e[k]     = wrap(theta_mag[k] - pred[k]) when a compass sample arrives, else e[k-1]
 *              (expires to 0 after hold_steps periods without a sample)
 *   theta[k] = wrap(pred[k] + dt K e[k])
 *
 * The rate source's own integrated heading (a Python diagnostic) is not kept.
 */
#include "rc.h"

void rc_fusion_reset(rc_state *s, const rc_params *p, rc_real heading_rad)
{
    s->heading_rad = rc_wrap(p, heading_rad);
    s->rate_rad_s = RC_LIT(0.0);
    s->compass_error_rad = RC_LIT(0.0);
    s->compass_error_age = p->fusion.hold_steps;
}

rc_real rc_fusion_update(rc_state *s, const rc_params *p, const rc_sample *in)
{
    rc_real gyro = RC_LIT(0.0), compass = RC_LIT(0.0), predicted;
    int has_gyro = rc_take_gyro(s, p, in, &gyro);
    int has_wheels = rc_take_wheels(s, p, in);
    if (has_gyro && has_wheels) {
        /* omega = w_g omega_g + w_e omega_e  (eq. 3) */
        s->rate_rad_s = p->fusion.weight_gyro * gyro
                        + p->fusion.weight_encoder * rc_yaw_rate(&p->kin, in->wheel_mps);
    } else if (has_gyro) {
        s->rate_rad_s = gyro;
    } else if (has_wheels) {
        s->rate_rad_s = rc_yaw_rate(&p->kin, in->wheel_mps);
    }
    predicted = s->heading_rad + p->dt_s * s->rate_rad_s;
    if (rc_take_compass(s, p, in, &compass)) {
        s->compass_error_rad = rc_wrap(p, compass - predicted);
        s->compass_error_age = 0;
    } else if (s->compass_error_age < p->fusion.hold_steps) {
        s->compass_error_age++;
    }
    if (s->compass_error_age >= p->fusion.hold_steps) {
        s->compass_error_rad = RC_LIT(0.0);
    }
    /* theta[k] = pred[k] + dt K e  (eq. 5, forward difference) */
    s->heading_rad = rc_wrap(p, predicted + p->fusion.dt_gain * s->compass_error_rad);
    return s->heading_rad;
}
