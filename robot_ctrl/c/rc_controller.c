/* rc_controller.c - the 140 Hz heading and motion loop, robot_ctrl/controller.py.
 *
 * One rc_step per control period:
 *  1. the estimator turns the sample into theta; theta_u += wrap(theta - theta_u);
 *  2. e = wrap(target - theta) for targets in [-pi, pi), e = target - theta_u beyond
 *     (or when the command says the target is unwrapped);
 *  3. heading PID: e -> omega*, within the max yaw rate; in rate mode (a command with
 *     has_yaw_rate) steps 2-3 are rate_step: a ramp target theta_r += omega_c dt within
 *     +-lead of theta_u, e = theta_r - theta_u, omega* = PID(e) + omega_c;
 *  4. slew limits: translation by norm (max_accel dt), omega* by max_yaw_accel dt;
 *  5. eq. 1 wheel setpoints, all scaled together when one exceeds the wheel limit;
 *  6. per wheel  V = f kv m* + kp (m* - m) + ki int(m* - m) dt, clamped to the supply
 *     and to the current limit |V - kv m| <= I_max R_w, integrating only when not clamped.
 * A non-finite command is ignored and counted; missing readings never reach the outputs.
 *
 * Whole turns (float32 build only). A float32 theta_u loses resolution as it grows (its
 * spacing is 6e-5 rad at 100 turns, 1e-3 rad at 2 000), so there theta_u = 2 pi n + r is
 * kept as an integer n (heading_turns) and the remainder r = theta in [-pi, pi)
 * (heading_unwrapped_rad). Step 1 becomes n += 1 when theta - r < -pi, n -= 1 when
 * theta - r >= pi (the two branches of wrap), r = theta; the unwrapped error of step 2 is
 * e = (target - 2 pi n) - r with 2 pi n subtracted exactly (minus_turns); the PID's
 * measurement is r, its previous measurement moved by -2 pi dn when n changes. The
 * RC_DOUBLE build keeps theta_u itself (n = 0), bit-identical to the Python reference.
 */
#include <math.h>

#include "rc.h"

#ifndef RC_DOUBLE
/* 2 pi = C1 + C2 + C3 (Cody-Waite): C1 = 201/32 (8 significant bits) and C2 = 127/65536
 * (7 bits), so n C1 and n C2 are exact floats for |n| < 2^16; C3 is 2 pi - C1 - C2 rounded
 * to float32, 2.2e-14 rad from the exact remainder. */
#define RC_TWO_PI_1 0x1.92p+2f
#define RC_TWO_PI_2 0x1.fcp-10f
#define RC_TWO_PI_3 (-0x1.5777a6p-19f)

/* x - 2 pi n. For x within a few turns of 2 pi n (Sterbenz: x - n C1 is exact) the result
 * is x - 2 pi n rounded twice at its own size, plus |n| 2.2e-14 rad: the turns part is
 * exact. (Beyond 2^16 turns n C1 rounds at the size of x's own float32 spacing.) */
static float minus_turns(float x, int32_t n)
{
    float f = (float)n;
    return ((x - f * RC_TWO_PI_1) - f * RC_TWO_PI_2) - f * RC_TWO_PI_3;
}

/* theta_u = 2 pi n + r  ->  2 pi n' + theta, with wrap's branch deciding the turn. */
static void unwrap_turns(rc_state *s, const rc_params *p, float theta)
{
    float d = theta - s->heading_unwrapped_rad;
    int32_t dn = d < -p->pi ? 1 : (d >= p->pi ? -1 : 0);
    if (dn != 0) {
        s->heading_turns += dn;
        s->pid.previous = minus_turns(s->pid.previous, dn); /* the same theta_u, new n */
        s->rate_target_rad = minus_turns(s->rate_target_rad, dn);
    }
    s->heading_unwrapped_rad = theta;
}

/* The ramp sum in [-pi, pi]: taking a turn off it adds one to the PID's measurement
 * (theta_u - ramp), so its previous measurement moves alike (the derivative sees only
 * differences). */
static void reduce_ramp(rc_state *s, const rc_params *p)
{
    if (s->ramp_rad > p->pi) {
        s->ramp_rad = minus_turns(s->ramp_rad, 1);
        s->pid.previous = minus_turns(s->pid.previous, -1);
    } else if (s->ramp_rad < -p->pi) {
        s->ramp_rad = minus_turns(s->ramp_rad, -1);
        s->pid.previous = minus_turns(s->pid.previous, 1);
    }
}
#endif

/* Rate mode (HeadingController._rate_step): theta_r += omega_c dt within +-lead of
 * theta_u (from theta_u when the mode is entered), e = theta_r - theta_u,
 * omega* = clip(PID(e, theta_u - ramp) + omega_c, +-max yaw rate). */
static rc_real rate_step(rc_state *s, const rc_params *p, rc_real rate)
{
    rc_real heading_u = s->heading_unwrapped_rad, step, lead, target, error, omega, lim;
    if (!s->rate_mode) {
        s->rate_mode = 1;
        s->rate_target_rad = heading_u;
    }
    step = rate * p->pid.dt_s;
    lead = p->pid.rate_lead_rad;
    target = rc_min(heading_u + lead, rc_max(heading_u - lead, s->rate_target_rad + step));
    s->rate_target_rad = target;
    s->ramp_rad += step;
#ifndef RC_DOUBLE
    reduce_ramp(s, p);
#endif
    error = target - heading_u;
    s->heading_error_rad = error;
    omega = rc_pid_step(&s->pid, &p->pid, error, heading_u - s->ramp_rad) + rate;
    lim = p->pid.output_limit;
    return rc_min(lim, rc_max(-lim, omega));
}

int rc_init(rc_state *s, const rc_params *p, int32_t mode)
{
    rc_state zero = {0};
    if (s == 0 || p == 0) {
        return RC_ERR_ARG;
    }
    if (mode != RC_MODE_ENCODER && mode != RC_MODE_FUSION && mode != RC_MODE_KALMAN) {
        return RC_ERR_ARG;
    }
    if (p->kin.wheel_count < 3 || p->kin.wheel_count > RC_MAX_WHEELS) {
        return RC_ERR_ARG;
    }
    *s = zero;
    s->mode = mode;
    return rc_reset(s, p, RC_LIT(0.0));
}

int rc_reset(rc_state *s, const rc_params *p, rc_real heading_rad)
{
    int32_t i;
    if (!isfinite(heading_rad)) {
        return RC_ERR_ARG;
    }
    switch (s->mode) {
    case RC_MODE_FUSION:
        rc_fusion_reset(s, p, heading_rad);
        break;
    case RC_MODE_KALMAN:
        rc_kalman_reset(s, p, heading_rad);
        break;
    default:
        rc_encoder_reset(s, p, heading_rad);
        break;
    }
    s->heading_unwrapped_rad = s->heading_rad;
    s->heading_turns = 0;
    rc_pid_reset(&s->pid, s->heading_unwrapped_rad);
    s->rate_mode = 0;
    s->rate_target_rad = s->heading_unwrapped_rad;
    s->ramp_rad = RC_LIT(0.0);
    s->command.vx_mps = RC_LIT(0.0);
    s->command.vy_mps = RC_LIT(0.0);
    s->command.heading_rad = s->heading_rad;
    s->command.heading_unwrapped = 0;
    s->vx_ref_mps = RC_LIT(0.0);
    s->vy_ref_mps = RC_LIT(0.0);
    s->omega_ref_rad_s = RC_LIT(0.0);
    s->heading_error_rad = RC_LIT(0.0);
    s->motor_current_a = RC_LIT(0.0);
    for (i = 0; i < RC_MAX_WHEELS; i++) {
        s->wheel_integral_v[i] = RC_LIT(0.0);
    }
    return RC_OK;
}

/* Step 6: the motor speed loops; returns the estimated total motor current, A. */
static rc_real wheel_loops(rc_state *s, const rc_params *p, const rc_sample *in,
                           const rc_real *setpoints, rc_real *voltages)
{
    const rc_drive_params *d = &p->drive;
    int usable = rc_usable_wheels(p, in);
    rc_real total_current = RC_LIT(0.0);
    int32_t i;
    for (i = 0; i < p->kin.wheel_count; i++) {
        rc_real sp = setpoints[i], speed, err, unclamped, emf, lo, hi, clamped;
        int integrate;
        if (usable) {
            speed = in->wheel_mps[i];
            err = sp - speed;
        } else {
            speed = sp;
            err = RC_LIT(0.0);
        }
        unclamped = d->ff_v_per_mps * sp + d->kp_v_per_mps * err + s->wheel_integral_v[i];
        emf = d->kv * speed;
        lo = emf - d->current_window_v;
        if (lo < -d->vmax) {
            lo = -d->vmax;
        }
        hi = emf + d->current_window_v;
        if (hi > d->vmax) {
            hi = d->vmax;
        }
        if (lo > hi) { /* back-EMF beyond the supply: best effort at the nearer bound */
            lo = hi = emf > RC_LIT(0.0) ? d->vmax : -d->vmax;
        }
        if (unclamped > hi) {
            clamped = hi;
            integrate = err < RC_LIT(0.0);
        } else if (unclamped < lo) {
            clamped = lo;
            integrate = err > RC_LIT(0.0);
        } else {
            clamped = unclamped;
            integrate = 1;
        }
        if (integrate) {
            rc_real acc = s->wheel_integral_v[i] + d->ki_dt_v_per_m * err;
            s->wheel_integral_v[i] = acc > d->vmax ? d->vmax : (acc < -d->vmax ? -d->vmax : acc);
        }
        voltages[i] = clamped;
        total_current += RC_FABS(clamped - emf) * d->inv_resistance;
    }
    return total_current;
}

void rc_step(rc_state *s, const rc_params *p, const rc_sample *in, const rc_command *cmd,
             rc_output *out)
{
    const rc_drive_params *d = &p->drive;
    rc_real theta, target, error, omega_cmd, dvx, dvy, dv, dw, peak = RC_LIT(0.0);
    int32_t i, n = p->kin.wheel_count;

    if (cmd != 0) {
        if (isfinite(cmd->vx_mps) && isfinite(cmd->vy_mps) && isfinite(cmd->heading_rad)
                && (!cmd->has_yaw_rate || isfinite(cmd->yaw_rate_rad_s))) {
            s->command = *cmd;
            s->command.heading_unwrapped = cmd->heading_unwrapped ? 1 : 0;
            s->command.has_yaw_rate = cmd->has_yaw_rate ? 1 : 0;
        } else {
            s->counters.rejected_commands++;
        }
    }
    /* 1. estimate, unwrap */
    switch (s->mode) {
    case RC_MODE_FUSION:
        theta = rc_fusion_update(s, p, in);
        break;
    case RC_MODE_KALMAN:
        theta = rc_kalman_update(s, p, in);
        break;
    default:
        theta = rc_encoder_update(s, p, in);
        break;
    }
#ifdef RC_DOUBLE
    s->heading_unwrapped_rad = rc_unwrap_step(p, s->heading_unwrapped_rad, theta);
#else
    unwrap_turns(s, p, theta);
#endif

    /* 2., 3. heading error and PID (float32: heading_unwrapped_rad is r, see above);
     * the PID measures theta_u - ramp, theta_u itself until rate mode was first used */
    if (s->command.has_yaw_rate) {
        omega_cmd = rate_step(s, p, s->command.yaw_rate_rad_s);
    } else {
        s->rate_mode = 0;
        target = s->command.heading_rad;
        if (s->command.heading_unwrapped || !rc_is_wrapped(p, target)) {
#ifdef RC_DOUBLE
            error = target - s->heading_unwrapped_rad;
#else
            error = minus_turns(target, s->heading_turns) - s->heading_unwrapped_rad;
#endif
        } else {
            error = rc_wrap(p, target - theta);
        }
        s->heading_error_rad = error;
        omega_cmd = rc_pid_step(&s->pid, &p->pid, error,
                                s->heading_unwrapped_rad - s->ramp_rad);
    }

    /* 4. slew limits (norm-limited for translation) */
    dvx = s->command.vx_mps - s->vx_ref_mps;
    dvy = s->command.vy_mps - s->vy_ref_mps;
    dv = rc_hypot(dvx, dvy);
    if (dv > d->dv_max) {
        rc_real scale = d->dv_max / dv;
        dvx *= scale;
        dvy *= scale;
    }
    s->vx_ref_mps += dvx;
    s->vy_ref_mps += dvy;
    dw = omega_cmd - s->omega_ref_rad_s;
    dw = rc_min(d->dw_max, rc_max(-d->dw_max, dw));
    s->omega_ref_rad_s += dw;

    /* 5. eq. 1, then scale all wheels together if one is too fast */
    rc_wheel_speeds(&p->kin, s->vx_ref_mps, s->vy_ref_mps, s->omega_ref_rad_s, out->speeds_mps);
    for (i = 0; i < n; i++) {
        if (RC_FABS(out->speeds_mps[i]) > peak) {
            peak = RC_FABS(out->speeds_mps[i]);
        }
    }
    if (peak > d->max_wheel_speed_mps) {
        rc_real k = d->max_wheel_speed_mps / peak;
        for (i = 0; i < n; i++) {
            out->speeds_mps[i] = out->speeds_mps[i] * k;
        }
    }
    for (i = n; i < RC_MAX_WHEELS; i++) {
        out->speeds_mps[i] = RC_LIT(0.0);
        out->voltages_v[i] = RC_LIT(0.0);
    }

    /* 6. motor loops; the estimator hears the motor current (compass disturbance) */
    s->motor_current_a = wheel_loops(s, p, in, out->speeds_mps, out->voltages_v);
    if (isfinite(s->motor_current_a)) {
        s->estimator_current_a = RC_FABS(s->motor_current_a);
    }
    out->heading_rad = theta;
}
