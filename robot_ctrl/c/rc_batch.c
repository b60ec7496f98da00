/* rc_batch.c - every robot of a simulated world in one call (software in the loop).
 *
 * A simulator that drives many firmware controllers pays one foreign call per
 * control period instead of one per robot; the arithmetic is rc_step's, so a
 * batched robot and a robot stepped alone give the same bits.
 */
#include "rc.h"

void rc_step_batch(int32_t count, rc_state *states, const rc_params *params,
                   const rc_sample *samples, const rc_command *commands,
                   const uint8_t *has_command, rc_output *outputs)
{
    int32_t i;
    for (i = 0; i < count; i++) {
        const rc_command *cmd = (has_command != 0 && has_command[i]) ? &commands[i] : 0;
        rc_step(&states[i], &params[i], &samples[i], cmd, &outputs[i]);
    }
}
