/* rc_encoder.c - the paper's baseline (Fig. 2), robot_ctrl/estimators/encoder.py.
 *
 *   omega[k] = D+_omega . m[k]   (eq. 2; a missing reading repeats the last rate)
 *   theta[k] = wrap(theta[k-1] + dt omega[k])
 */
#include "rc.h"

void rc_encoder_reset(rc_state *s, const rc_params *p, rc_real heading_rad)
{
    s->heading_rad = rc_wrap(p, heading_rad);
    s->rate_rad_s = RC_LIT(0.0);
}

rc_real rc_encoder_update(rc_state *s, const rc_params *p, const rc_sample *in)
{
    if (rc_take_wheels(s, p, in)) {
        s->rate_rad_s = rc_yaw_rate(&p->kin, in->wheel_mps);
    }
    s->heading_rad = rc_wrap(p, s->heading_rad + p->dt_s * s->rate_rad_s);
    return s->heading_rad;
}
