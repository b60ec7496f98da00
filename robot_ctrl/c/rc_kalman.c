/* rc_kalman.c - heading and gyro bias, robot_ctrl/estimators/kalman.py.
 *
 * State x = [theta, b], covariance P = [[p00, p01], [p01, p11]].
 * Predict, gyro as input u:   x = F x + B u,  F = [[1, -dt], [0, 1]],  B = [dt, 0]
 *                             P = F P F' + Q,  Q = diag(q_theta + q_scale omega^2, q_bias)
 * Encoder rate as a measurement of the bias: z = omega_g - omega_e, H = [0, 1],
 *   R = r_base + (s |omega_e| + c |v_e|)^2 tau/dt; gated as slip beyond
 *   slip_gate + sigma_sys + 3 sqrt(p11 + r_base).
 * Compass as a heading measurement: z = theta_mag, H = [1, 0], nu = wrap(z - theta),
 *   R = sigma_c^2 + sigma_d^2 n + (k_I I)^2 with n readings sharing one deviation;
 *   gated beyond gate sqrt(p00 + R1), re-acquired after reacquire_count gated in a row.
 * Every update in Joseph form  P = (I - K H) P (I - K H)' + K R K'.
 */
#include <math.h>

#include "rc.h"

void rc_kalman_reset(rc_state *s, const rc_params *p, rc_real heading_rad)
{
    s->heading_rad = rc_wrap(p, heading_rad);
    s->bias_rad_s = RC_LIT(0.0);
    s->rate_rad_s = RC_LIT(0.0);
    s->p00 = RC_LIT(0.0);
    s->p01 = RC_LIT(0.0);
    s->p11 = p->kalman.p11_initial;
    s->compass_rejections_in_row = 0;
    s->since_compass_s = (rc_real)INFINITY; /* the first reading stands alone */
}

static void kalman_predict_coupled(rc_state *s, const rc_params *p, rc_real gyro)
{
    const rc_kalman_params *k = &p->kalman;
    rc_real rate, p00, p01;
    /* x = F x + B u */
    s->rate_rad_s = gyro - s->bias_rad_s;
    rate = s->rate_rad_s;
    /* P = F P F' + Q */
    p00 = s->p00 - k->two_dt * s->p01 + k->dt_dt * s->p11 + k->q_theta + k->q_scale * rate * rate;
    p01 = s->p01 - p->dt_s * s->p11;
    s->p00 = p00;
    s->p01 = p01;
    s->p11 += k->q_bias;
    s->heading_rad = rc_wrap(p, s->heading_rad + p->dt_s * s->rate_rad_s);
}

static void kalman_predict_input(rc_state *s, const rc_params *p, rc_real rate, rc_real q)
{
    s->rate_rad_s = rate;
    s->p00 += q;
    s->p11 += p->kalman.q_bias;
    s->heading_rad = rc_wrap(p, s->heading_rad + p->dt_s * s->rate_rad_s);
}

/* Scalar measurement of state `index` (H = e_index), Joseph form. */
static void kalman_update(rc_state *s, const rc_params *p, int index, rc_real innovation,
                          rc_real sv, rc_real r)
{
    rc_real k0, k1, a00, a01, a10, a11, p00, p01, p11, b00, b01, b10, b11;
    if (index == 0) {
        k0 = s->p00 / sv;
        k1 = s->p01 / sv;
    } else {
        k0 = s->p01 / sv;
        k1 = s->p11 / sv;
    }
    /* x = x + K nu */
    s->heading_rad = rc_wrap(p, s->heading_rad + k0 * innovation);
    s->bias_rad_s += k1 * innovation;
    /* A = I - K H;  P = A P A' + K R K' */
    if (index == 0) {
        a00 = RC_LIT(1.0) - k0;
        a01 = RC_LIT(0.0);
        a10 = -k1;
        a11 = RC_LIT(1.0);
    } else {
        a00 = RC_LIT(1.0);
        a01 = -k0;
        a10 = RC_LIT(0.0);
        a11 = RC_LIT(1.0) - k1;
    }
    p00 = s->p00;
    p01 = s->p01;
    p11 = s->p11;
    /* A P */
    b00 = a00 * p00 + a01 * p01;
    b01 = a00 * p01 + a01 * p11;
    b10 = a10 * p00 + a11 * p01;
    b11 = a10 * p01 + a11 * p11;
    /* (A P) A' + K R K' */
    s->p00 = b00 * a00 + b01 * a01 + k0 * r * k0;
    s->p01 = b00 * a10 + b01 * a11 + k0 * r * k1;
    s->p11 = b10 * a10 + b11 * a11 + k1 * r * k1;
}

static void kalman_compass(rc_state *s, const rc_params *p, rc_real compass)
{
    const rc_kalman_params *k = &p->kalman;
    rc_real current = s->estimator_current_a;
    rc_real since = s->since_compass_s;
    rc_real span_s, turn, shared, r_one, r, innovation;
    s->since_compass_s = RC_LIT(0.0);
    if (current > k->compass_current_limit_a) {
        s->counters.gated_compass++;
        return;
    }
    span_s = k->compass_deviation_correlation_s;
    turn = RC_FABS(s->rate_rad_s);
    if (turn * span_s > k->compass_deviation_correlation_rad) {
        span_s = k->compass_deviation_correlation_rad / turn;
    }
    shared = rc_max(RC_LIT(1.0), span_s / since);
    r_one = k->compass_white_deviation2
            + rc_square_like_python(k->compass_current_sensitivity_rad_per_a * current);
    r = r_one + k->compass_deviation2 * (shared - RC_LIT(1.0));
    innovation = rc_wrap(p, compass - s->heading_rad);
    if (RC_FABS(innovation) <= k->compass_gate_sigma * RC_SQRT(s->p00 + r_one)) {
        s->compass_rejections_in_row = 0;
        kalman_update(s, p, 0, innovation, s->p00 + r, r);
    } else if (s->compass_rejections_in_row < k->compass_reacquire_count) {
        s->counters.gated_compass++;
        s->compass_rejections_in_row++;
    } else {
        /* restart from the compass: theta = z, P00 = R1, P01 = 0 */
        s->heading_rad = rc_wrap(p, compass);
        s->p00 = r_one;
        s->p01 = RC_LIT(0.0);
        s->compass_rejections_in_row = 0;
        s->counters.reacquisitions++;
    }
}

rc_real rc_kalman_update(rc_state *s, const rc_params *p, const rc_sample *in)
{
    const rc_kalman_params *k = &p->kalman;
    rc_real gyro = RC_LIT(0.0), enc = RC_LIT(0.0), speed = RC_LIT(0.0), vx, vy, compass;
    int has_gyro = rc_take_gyro(s, p, in, &gyro);
    int has_enc = rc_take_wheels(s, p, in);
    if (has_enc) {
        rc_body_velocity(&p->kin, in->wheel_mps, &vx, &vy, &enc);
        speed = rc_hypot(vx, vy);
    }
    if (has_gyro) {
        kalman_predict_coupled(s, p, gyro);
        if (has_enc) {
            /* z = omega_g - omega_e measures b;  S = P11 + R */
            rc_real systematic = k->encoder_scale_uncertainty * RC_FABS(enc)
                                 + k->encoder_translation_coupling_rad_per_m * speed;
            rc_real r = k->r_enc_base + systematic * systematic * k->r_enc_systematic_scale;
            rc_real innovation = (gyro - enc) - s->bias_rad_s;
            rc_real gate = k->slip_gate_rad_s + systematic
                           + RC_LIT(3.0) * RC_SQRT(s->p11 + k->r_enc_base);
            if (RC_FABS(innovation) > gate) {
                s->counters.gated_encoder++;
            } else {
                kalman_update(s, p, 1, innovation, s->p11 + r, r);
            }
        }
    } else if (has_enc) {
        kalman_predict_input(s, p, enc, k->q_encoder_input);
    } else {
        kalman_predict_input(s, p, s->rate_rad_s, k->q_hold_input);
    }
    s->since_compass_s += p->dt_s;
    if (rc_take_compass(s, p, in, &compass)) {
        kalman_compass(s, p, compass);
    }
    return s->heading_rad;
}
