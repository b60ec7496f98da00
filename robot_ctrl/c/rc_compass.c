/* rc_compass.c - compass deviation correction (robot_ctrl/compass.py).
 *
 *   dev(c) = a0 + a1 cos c + b1 sin c + a2 cos 2c + b2 sin 2c
 *   theta  = wrap(c - dev(c))
 */
#include <math.h>

#include "rc.h"

rc_real rc_compass_corrected(const rc_params *p, rc_real compass_rad)
{
    const rc_real *k = p->check.compass_deviation;
    rc_real dev;
    if (!p->check.compass_correction) {
        return compass_rad;
    }
    dev = k[0] + k[1] * RC_COS(compass_rad) + k[2] * RC_SIN(compass_rad)
          + k[3] * RC_COS(RC_LIT(2.0) * compass_rad) + k[4] * RC_SIN(RC_LIT(2.0) * compass_rad);
    return rc_wrap(p, compass_rad - dev);
}
