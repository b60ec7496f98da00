/* rc_pid.c - heading PID, robot_ctrl/pid.py.
 *
 *   d[k] = d[k-1] + alpha ((y[k] - y[k-1]) / dt - d[k-1])     derivative on measurement
 *   u    = kp e + I - kd d, clamped to +-output_limit
 *   I[k] = clamp(I[k-1] + ki dt e, +-integral_limit), only while |e| < integral_band and
 *          the output is not saturated in the direction of e (no wind-up)
 */
#include <math.h>

#include "rc.h"

void rc_pid_reset(rc_pid_state *pid, rc_real measurement)
{
    pid->integral = RC_LIT(0.0);
    pid->derivative = RC_LIT(0.0);
    pid->previous = measurement;
    pid->has_previous = 1;
}

rc_real rc_pid_step(rc_pid_state *pid, const rc_pid_params *g, rc_real error,
                    rc_real measurement)
{
    rc_real unclamped, out, lim = g->output_limit;
    int winding;
    if (pid->has_previous) {
        rc_real raw = (measurement - pid->previous) / g->dt_s;
        pid->derivative += g->alpha * (raw - pid->derivative);
    }
    pid->previous = measurement;
    pid->has_previous = 1;
    unclamped = g->kp * error + pid->integral - g->kd * pid->derivative;
    winding = (unclamped > lim && error > RC_LIT(0.0)) || (unclamped < -lim && error < RC_LIT(0.0));
    if (!winding && RC_FABS(error) < g->integral_band) {
        rc_real il = g->integral_limit;
        pid->integral = rc_min(il, rc_max(-il, pid->integral + g->ki_dt * error));
    }
    out = g->kp * error + pid->integral - g->kd * pid->derivative;
    return rc_min(lim, rc_max(-lim, out));
}
