/* rc_kinematics.c - eq. 1 (m = D v) and eq. 2 (v = D+ m), robot_ctrl/kinematics.py.
 * D and D+ come precomputed from rc_config.h: no matrix solve on the robot. */
#include "rc.h"

/* Eq. 1: m_i = -sin(phi_i) vx + cos(phi_i) vy + R_i omega, m/s. */
void rc_wheel_speeds(const rc_kin_params *k, rc_real vx, rc_real vy, rc_real omega,
                     rc_real *speeds_out)
{
    int32_t i;
    for (i = 0; i < k->wheel_count; i++) {
        speeds_out[i] = k->d[i][0] * vx + k->d[i][1] * vy + k->d[i][2] * omega;
    }
}

/* Eq. 2: least-squares body velocity (vx, vy, omega) from wheel speeds. */
void rc_body_velocity(const rc_kin_params *k, const rc_real *speeds, rc_real *vx_out,
                      rc_real *vy_out, rc_real *omega_out)
{
    rc_real vx = RC_LIT(0.0), vy = RC_LIT(0.0), w = RC_LIT(0.0);
    int32_t i;
    for (i = 0; i < k->wheel_count; i++) {
        vx += k->d_pinv[0][i] * speeds[i];
        vy += k->d_pinv[1][i] * speeds[i];
        w += k->d_pinv[2][i] * speeds[i];
    }
    *vx_out = vx;
    *vy_out = vy;
    *omega_out = w;
}

/* The omega row of eq. 2 alone, rad/s. */
rc_real rc_yaw_rate(const rc_kin_params *k, const rc_real *speeds)
{
    rc_real w = RC_LIT(0.0);
    int32_t i;
    for (i = 0; i < k->wheel_count; i++) {
        w += k->d_pinv[2][i] * speeds[i];
    }
    return w;
}
