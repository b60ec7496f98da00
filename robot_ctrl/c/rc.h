/*
 * rc.h - the smallsize heading controller in C99 for robot firmware.
 *
 * The same controller as the Python package robot_ctrl (which stays the
 * reference): kinematics (the paper's eq. 1, 2), the three heading estimators
 * (encoder baseline; fusion = eq. 3 + eq. 5 with the 20 Hz zero-order hold;
 * a two-state Kalman filter with slip and compass gates), compass deviation
 * correction, the heading PID on the unwrapped target, slew limits, wheel
 * scaling, the per-wheel motor PI loops and the rejection counters.
 *
 * Rules: no malloc, no globals, no I/O. All state of one robot is one plain
 * data struct (rc_state; a snapshot is a copy), owned by the caller and passed
 * by pointer with the constant configuration (rc_params, generated as
 * rc_config.h by `smallsize firmware config`) on every call:
 *
 *     static const rc_params params = RC_CONFIG_INIT;   (from rc_config.h)
 *     static rc_state robot;
 *     rc_init(&robot, &params, RC_MODE_FUSION);
 *     every control period (140 Hz):  rc_step(&robot, &params, &sample, cmd_or_NULL, &out);
 *
 * Real type: float32 by default (what a Cortex-M4F runs); -DRC_DOUBLE for the
 * host build that equals the Python reference bit for bit. Build with
 * -std=c99 -ffp-contract=off (never -ffast-math): a fused multiply-add
 * changes the rounding of most outputs.
 *
 * Units are SI (m, s, rad, V, A); the robot frame is the paper's (X right,
 * Y forward, omega counter-clockwise), headings are world frame (DESIGN.md §3).
 */
#ifndef RC_H
#define RC_H

#include <stdint.h>

#ifdef RC_DOUBLE
#define RC_REAL double
#define RC_LIT(x) x
#else
#define RC_REAL float
#define RC_LIT(x) x##f
#endif

/* A constant of rc_config.h: an exact double hex literal, rounded once to RC_REAL. */
#define RC_HEX(x) ((RC_REAL)(x))

#ifndef RC_MAX_WHEELS
#define RC_MAX_WHEELS 8
#endif

typedef RC_REAL rc_real;

/* --- cffi:begin (plain declarations only: read by the host binding) --- */
#define RC_MODE_ENCODER 0
#define RC_MODE_FUSION 1
#define RC_MODE_KALMAN 2

#define RC_OK 0
#define RC_ERR_ARG -1

/* Eq. 1 and eq. 2: D (one row [-sin phi_i, cos phi_i, R_i] per wheel) and D+ = (D'D)^-1 D'. */
typedef struct rc_kin_params {
    int32_t wheel_count;
    rc_real d[RC_MAX_WHEELS][3];
    rc_real d_pinv[3][RC_MAX_WHEELS];
} rc_kin_params;

/* Input checks shared by the estimators (robot_ctrl/estimators/base.py). */
typedef struct rc_check_params {
    rc_real gyro_limit_rad_s;      /* 0.99 x gyro range: at or beyond it a reading is saturated */
    rc_real wheel_speed_limit_mps; /* a wheel speed beyond it is a fault */
    rc_real compass_max_abs_rad;   /* 2 pi: a compass value beyond it is no heading */
    int32_t compass_correction;    /* 1: remove the deviation harmonics below */
    rc_real compass_deviation[5];  /* a0, a1, b1, a2, b2, rad (robot_ctrl/compass.py) */
} rc_check_params;

/* Fusion: eq. 3 weights and the eq. 5 complementary filter. */
typedef struct rc_fusion_params {
    rc_real weight_gyro;
    rc_real weight_encoder;
    rc_real dt_gain;               /* dt * K */
    int32_t hold_steps;            /* a held compass error expires after this many periods */
} rc_fusion_params;

/* Kalman filter of heading and gyro bias (robot_ctrl/estimators/kalman.py). */
typedef struct rc_kalman_params {
    rc_real q_theta;               /* (sigma_g dt)^2 */
    rc_real q_scale;               /* s_g^2 dt tau_g */
    rc_real q_bias;                /* q_b^2 dt */
    rc_real two_dt;                /* 2 dt */
    rc_real dt_dt;                 /* dt dt */
    rc_real p11_initial;           /* sigma_b0^2 */
    rc_real q_encoder_input;       /* (sigma_enc dt)^2: encoder rate as the input */
    rc_real q_hold_input;          /* 4 (sigma_enc dt)^2: last rate held */
    rc_real r_enc_base;            /* sigma_q^2 + sigma_g^2 */
    rc_real r_enc_systematic_scale;/* tau / dt */
    rc_real encoder_scale_uncertainty;
    rc_real encoder_translation_coupling_rad_per_m;
    rc_real slip_gate_rad_s;
    rc_real compass_current_limit_a;
    rc_real compass_deviation_correlation_s;
    rc_real compass_deviation_correlation_rad;
    rc_real compass_deviation2;    /* sigma_d^2 */
    rc_real compass_white_deviation2; /* sigma_c^2 + sigma_d^2 */
    rc_real compass_current_sensitivity_rad_per_a;
    rc_real compass_gate_sigma;
    int32_t compass_reacquire_count;
} rc_kalman_params;

/* Heading PID (robot_ctrl/pid.py). */
typedef struct rc_pid_params {
    rc_real kp;
    rc_real ki_dt;                 /* ki dt */
    rc_real kd;
    rc_real alpha;                 /* dt / (tau + dt) */
    rc_real dt_s;
    rc_real output_limit;          /* max yaw rate, rad/s */
    rc_real integral_limit;
    rc_real integral_band;
    rc_real rate_lead_rad;         /* rate mode: the ramp target stays within this of theta_u */
} rc_pid_params;

/* Slew limits, wheel scaling and the motor speed loops (robot_ctrl/controller.py). */
typedef struct rc_drive_params {
    rc_real dv_max;                /* max accel x dt, m/s per period */
    rc_real dw_max;                /* max yaw accel x dt, rad/s per period */
    rc_real max_wheel_speed_mps;
    rc_real kv;                    /* back-EMF V per m/s: kt gear / r */
    rc_real ff_v_per_mps;          /* feedforward fraction x kv */
    rc_real kp_v_per_mps;
    rc_real ki_dt_v_per_m;
    rc_real vmax;                  /* supply, V */
    rc_real current_window_v;      /* I_max R_w */
    rc_real inv_resistance;
} rc_drive_params;

/* Every constant the step needs, computed once in double by the Python reference. */
typedef struct rc_params {
    rc_real dt_s;
    rc_real pi;
    rc_real two_pi;
    rc_kin_params kin;
    rc_check_params check;
    rc_fusion_params fusion;
    rc_kalman_params kalman;
    rc_pid_params pid;
    rc_drive_params drive;
} rc_params;

/* One control period's readings. A missing reading (has_* = 0) and a NaN
 * reading are different things: a missing compass is the normal state between
 * its 20 Hz samples and is not counted, a NaN compass is. */
typedef struct rc_sample {
    rc_real wheel_mps[RC_MAX_WHEELS];
    rc_real gyro_rad_s;
    rc_real compass_rad;
    uint8_t has_wheels;
    uint8_t has_gyro;
    uint8_t has_compass;
} rc_sample;

/* What the team AI asks (robot_ctrl.types.MotionCommand). has_yaw_rate = 1 is rate
 * mode: the heading target advances by yaw_rate_rad_s dt every period (heading_rad is
 * then ignored), what a simulator's or a team's "angular velocity" asks. */
typedef struct rc_command {
    rc_real vx_mps;
    rc_real vy_mps;
    rc_real heading_rad;
    rc_real yaw_rate_rad_s;
    uint8_t heading_unwrapped;
    uint8_t has_yaw_rate;
} rc_command;

/* What goes to the motor drivers (robot_ctrl.types.WheelCommand) and the heading. */
typedef struct rc_output {
    rc_real speeds_mps[RC_MAX_WHEELS];
    rc_real voltages_v[RC_MAX_WHEELS];
    rc_real heading_rad;
} rc_output;

/* Readings not used, since rc_init (not cleared by rc_reset). */
typedef struct rc_counters {
    uint32_t rejected_gyro;
    uint32_t rejected_encoder;
    uint32_t rejected_compass;
    uint32_t gated_encoder;
    uint32_t gated_compass;
    uint32_t reacquisitions;
    uint32_t rejected_commands;
} rc_counters;

typedef struct rc_pid_state {
    rc_real integral;
    rc_real derivative;
    rc_real previous;
    uint8_t has_previous;
} rc_pid_state;

typedef struct rc_state {
    int32_t mode;
    /* estimator (all modes) */
    rc_real heading_rad;
    rc_real rate_rad_s;
    rc_real estimator_current_a;   /* last finite total motor current reported */
    /* fusion: held compass error (zero-order hold) */
    rc_real compass_error_rad;
    int32_t compass_error_age;
    /* kalman */
    rc_real bias_rad_s;
    rc_real p00;
    rc_real p01;
    rc_real p11;
    rc_real since_compass_s;
    int32_t compass_rejections_in_row;
    rc_counters counters;
    /* controller */
    rc_real heading_unwrapped_rad; /* RC_DOUBLE: theta_u; float32: theta_u - 2 pi heading_turns,
                                      the wrapped heading (rc_controller.c, whole turns) */
    int32_t heading_turns;         /* float32: whole turns of theta_u (always 0 in RC_DOUBLE) */
    rc_real heading_error_rad;
    rc_real vx_ref_mps;
    rc_real vy_ref_mps;
    rc_real omega_ref_rad_s;
    rc_real motor_current_a;
    rc_command command;
    rc_pid_state pid;
    /* rate mode: the ramp target (float32: less 2 pi heading_turns, like theta_u) and
     * the sum of every rate-mode omega_c dt since the reset (float32: kept in [-pi, pi],
     * the PID's previous measurement moved with it) */
    uint8_t rate_mode;
    rc_real rate_target_rad;
    rc_real ramp_rad;
    rc_real wheel_integral_v[RC_MAX_WHEELS];
} rc_state;

/* Controller: init (zero state and counters, then reset to heading 0), reset
 * (rest at a known heading; counters kept), step (one control period; cmd NULL
 * keeps the previous command). init/reset return RC_OK or RC_ERR_ARG. */
int rc_init(rc_state *s, const rc_params *p, int32_t mode);
int rc_reset(rc_state *s, const rc_params *p, rc_real heading_rad);
void rc_step(rc_state *s, const rc_params *p, const rc_sample *in, const rc_command *cmd,
             rc_output *out);

/* The fixed-rate loop around rc_step (rc_loop.c; robot_ctrl/runtime.py's ControlLoop).
 * The watchdog: a period with no new command, once more than timeout_periods have
 * passed since the last one (or before the first), counts a watchdog stop; on the
 * first such period the robot is commanded to stop translating and hold its heading. */
typedef struct rc_loop {
    rc_state ctl;
    uint32_t timeout_periods;      /* command timeout in control periods */
    uint32_t since_command;        /* periods since the last command */
    uint8_t has_commanded;         /* a command arrived since init */
    uint8_t stopped;               /* the watchdog's stop command was sent */
    uint32_t steps;
    uint32_t watchdog_stops;
} rc_loop;

/* What the robot's drivers and radio provide, each with the caller's context pointer
 * (no globals: one rc_hal per robot or per board). read_sensors fills the period's
 * readings (has_* flags for what arrived); latest_command returns 1 and fills *out when
 * a new command arrived since the previous call, else 0; write_voltages applies the
 * motor voltages (count = wheel count). */
typedef struct rc_hal {
    void *ctx;
    void (*read_sensors)(void *ctx, rc_sample *out);
    int (*latest_command)(void *ctx, rc_command *out);
    void (*write_voltages)(void *ctx, const rc_real *voltages_v, int32_t count);
} rc_hal;

int rc_loop_init(rc_loop *loop, const rc_params *p, int32_t mode, uint32_t timeout_periods);
/* One control period: sensors and radio through the callbacks, rc_step, voltages out. */
void rc_loop_step(rc_loop *loop, const rc_params *p, const rc_hal *hal, rc_output *out);
/* The same period from data already read (new_command NULL when none arrived). */
void rc_loop_step_data(rc_loop *loop, const rc_params *p, const rc_sample *in,
                       const rc_command *new_command, rc_output *out);
/* Every robot of a simulated world in one call: loop i runs rc_loop_step_data with
 * has_command[i] ? &commands[i] : NULL. */
void rc_loop_step_batch(int32_t count, rc_loop *loops, const rc_params *params,
                        const rc_sample *samples, const rc_command *commands,
                        const uint8_t *has_command, rc_output *outputs);

/* Batched step for a simulator (rc_batch.c): robot i runs
 *   rc_step(&states[i], &params[i], &samples[i], has_command[i] ? &commands[i] : NULL, &outputs[i]).
 * One call per control period for all robots of a world; params may differ per robot. */
void rc_step_batch(int32_t count, rc_state *states, const rc_params *params,
                   const rc_sample *samples, const rc_command *commands,
                   const uint8_t *has_command, rc_output *outputs);

/* angles (robot_ctrl/angles.py) */
rc_real rc_wrap(const rc_params *p, rc_real angle_rad);
rc_real rc_unwrap_step(const rc_params *p, rc_real previous_unwrapped_rad, rc_real wrapped_rad);
int rc_is_wrapped(const rc_params *p, rc_real angle_rad);

/* kinematics (robot_ctrl/kinematics.py) */
void rc_wheel_speeds(const rc_kin_params *k, rc_real vx, rc_real vy, rc_real omega,
                     rc_real *speeds_out);
void rc_body_velocity(const rc_kin_params *k, const rc_real *speeds, rc_real *vx_out,
                      rc_real *vy_out, rc_real *omega_out);
rc_real rc_yaw_rate(const rc_kin_params *k, const rc_real *speeds);

/* Python's semantics where C's obvious call differs (rc_math.c) */
rc_real rc_hypot(rc_real x, rc_real y);
rc_real rc_square_like_python(rc_real x);
/* Portable single-precision sine and cosine: IEEE +, -, * only, so the host and the
 * Cortex-M4 give the same bits (rc_math.c; both builds define them, float32 uses them) */
float rc_sinf(float x_rad);
float rc_cosf(float x_rad);
rc_real rc_min(rc_real a, rc_real b);
rc_real rc_max(rc_real a, rc_real b);

/* compass deviation (robot_ctrl/compass.py) */
rc_real rc_compass_corrected(const rc_params *p, rc_real compass_rad);
/* --- cffi:end --- */

/* Module interfaces used between the sources (not part of the binding). */
int rc_usable_wheels(const rc_params *p, const rc_sample *in);
int rc_take_gyro(rc_state *s, const rc_params *p, const rc_sample *in, rc_real *gyro_out);
int rc_take_wheels(rc_state *s, const rc_params *p, const rc_sample *in);
int rc_take_compass(rc_state *s, const rc_params *p, const rc_sample *in, rc_real *compass_out);
void rc_pid_reset(rc_pid_state *pid, rc_real measurement);
rc_real rc_pid_step(rc_pid_state *pid, const rc_pid_params *g, rc_real error,
                    rc_real measurement);
void rc_encoder_reset(rc_state *s, const rc_params *p, rc_real heading_rad);
rc_real rc_encoder_update(rc_state *s, const rc_params *p, const rc_sample *in);
void rc_fusion_reset(rc_state *s, const rc_params *p, rc_real heading_rad);
rc_real rc_fusion_update(rc_state *s, const rc_params *p, const rc_sample *in);
void rc_kalman_reset(rc_state *s, const rc_params *p, rc_real heading_rad);
rc_real rc_kalman_update(rc_state *s, const rc_params *p, const rc_sample *in);

/* Math of the chosen precision (float32: single-precision libm calls, our own sine and cosine). */
#ifdef RC_DOUBLE
#define RC_SQRT sqrt
#define RC_FABS fabs
#define RC_FMOD fmod
#define RC_COS cos
#define RC_SIN sin
#else
#define RC_SQRT sqrtf
#define RC_FABS fabsf
#define RC_FMOD fmodf
#define RC_COS rc_cosf /* not libm cosf/sinf: glibc and newlib differ in the last bit */
#define RC_SIN rc_sinf
#endif

#endif /* RC_H */
