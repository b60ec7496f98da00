/* rc_loop.c - the fixed-rate loop and its radio watchdog, robot_ctrl/runtime.py.
 *
 * Firmware calls rc_loop_step from its control-period interrupt or task (140 Hz or
 * faster); the callbacks in rc_hal reach the drivers and the radio with the caller's
 * context pointer. A simulator that already holds the readings calls
 * rc_loop_step_data, or rc_loop_step_batch for all its robots at once.
 *
 * Watchdog (ControlLoop.step_once): a new command resets the count and clears the stop;
 * otherwise, before the first command or once more than timeout_periods have passed
 * since the last, the period counts as a watchdog stop, and the first such period
 * commands (0, 0, present heading) - a lost radio must not leave a robot driving.
 */
#include "rc.h"

int rc_loop_init(rc_loop *loop, const rc_params *p, int32_t mode, uint32_t timeout_periods)
{
    rc_loop zero = {0};
    int status;
    if (loop == 0 || timeout_periods == 0) {
        return RC_ERR_ARG;
    }
    *loop = zero;
    status = rc_init(&loop->ctl, p, mode);
    loop->timeout_periods = timeout_periods;
    return status;
}

void rc_loop_step_data(rc_loop *loop, const rc_params *p, const rc_sample *in,
                       const rc_command *new_command, rc_output *out)
{
    rc_command stop = {0};
    const rc_command *cmd = new_command;
    if (new_command != 0) {
        loop->since_command = 0;
        loop->has_commanded = 1;
        loop->stopped = 0;
    } else {
        if (loop->since_command < UINT32_MAX) {
            loop->since_command++;
        }
        if (!loop->has_commanded || loop->since_command > loop->timeout_periods) {
            loop->watchdog_stops++;
            if (!loop->stopped) {
                stop.vx_mps = RC_LIT(0.0);
                stop.vy_mps = RC_LIT(0.0);
                stop.heading_rad = loop->ctl.heading_rad;
                stop.heading_unwrapped = 0;
                stop.has_yaw_rate = 0;
                cmd = &stop;
                loop->stopped = 1;
            }
        }
    }
    rc_step(&loop->ctl, p, in, cmd, out);
    loop->steps++;
}

void rc_loop_step(rc_loop *loop, const rc_params *p, const rc_hal *hal, rc_output *out)
{
    rc_sample in;
    rc_command received = {0};
    int arrived;
    hal->read_sensors(hal->ctx, &in);
    arrived = hal->latest_command(hal->ctx, &received);
    rc_loop_step_data(loop, p, &in, arrived ? &received : 0, out);
    hal->write_voltages(hal->ctx, out->voltages_v, p->kin.wheel_count);
}

void rc_loop_step_batch(int32_t count, rc_loop *loops, const rc_params *params,
                        const rc_sample *samples, const rc_command *commands,
                        const uint8_t *has_command, rc_output *outputs)
{
    int32_t i;
    for (i = 0; i < count; i++) {
        const rc_command *cmd = (has_command != 0 && has_command[i]) ? &commands[i] : 0;
        rc_loop_step_data(&loops[i], &params[i], &samples[i], cmd, &outputs[i]);
    }
}
