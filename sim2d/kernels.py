"""Per-tick physics kernels, compiled with numba and run for all robots at once.

Chipmunk (pymunk) integrates the rigid bodies and resolves their contacts;
what it has no notion of — the motors, the wheels and their traction on the
carpet, the ball's friction on the carpet — happens here, between pymunk
steps, as velocity changes (impulses) on the bodies.

Array layouts (n robots, w wheels per robot):

``body`` (n, 3): world-frame vx, vy (m/s), ω (rad/s); updated in place.
``angle`` (n,): world heading θ of each chassis (rad).
``wheel`` (n, w, 3): wheel angular speed ω_w (rad/s, at the wheel), wheel
    rotation angle φ (rad, accumulated), motor current I (A); in place.
``geom`` (n, w, 7): as-built drive direction (d_f, d_l) and contact point
    (p_f, p_l) in the robot's (forward, left) frame (m), effective rolling
    radius r (m), inertia at the wheel J_w (kg·m²), normal load N (N).
``drive`` (n, 11): mass m (kg), yaw inertia I_z (kg·m²), torque constant
    kt (N·m/A), winding resistance R_w (Ω), current limit I_max (A), gear
    ratio g, supply V_s (V), viscous friction at the wheel b (N·m·s/rad),
    Coulomb friction at the wheel τ_c (N·m), drive friction μ_d, roller-axis
    friction μ_l.
``voltage`` (n, w): commanded motor voltages (V).
``slip`` (n, w): out, remaining slip speed along the drive direction (m/s).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

GEOM_FIELDS = ("drive_f", "drive_l", "contact_f", "contact_l", "radius_m", "inertia_kgm2",
               "normal_n")
DRIVE_FIELDS = ("mass_kg", "inertia_kgm2", "kt_nm_per_a", "resistance_ohm", "current_limit_a",
                "gear_ratio", "supply_v", "viscous_nms", "coulomb_nm", "mu_drive", "mu_lateral")
TRACTION_ITERATIONS = 8


@njit(cache=True, fastmath=False)
def wheel_traction_step(body: np.ndarray, angle: np.ndarray, wheel: np.ndarray,
                        geom: np.ndarray, drive: np.ndarray, voltage: np.ndarray,
                        slip: np.ndarray, dt: float) -> None:  # pragma: no cover - compiled
    """Advance motors and wheel–carpet traction by one step of ``dt`` seconds.

    For each robot:

    1. Motor (per wheel): ``V = clip(V_cmd, ±V_s)``,
       ``I = clip((V − kt·g·ω_w)/R_w, ±I_max)`` (the driver's current
       limit), wheel torque ``τ = g·kt·I − b·ω_w − τ_c·sgn(ω_w)``,
       ``ω_w* = ω_w + dt·τ/J_w``. Coulomb friction never reverses the wheel
       within a step.
    2. Traction (all wheels together): at each contact two constraints in the
       robot frame — along the drive direction d the carpet must not slip,
       ``r·ω_w − d·(v + ω×p) = 0``, with an impulse ``|P| ≤ μ_d·N·dt``; along
       the roller axis e the small roller friction acts,
       ``e·(v + ω×p) = 0`` with ``|Q| ≤ μ_l·N·dt``. They are solved together
       by projected Gauss–Seidel on accumulated impulses (sequential
       impulses, as rigid-body engines do), so slip appears only where the
       traction needed exceeds μN — hard acceleration, collisions, pushing.
       Each drive impulse P changes the chassis by ``P·d/m`` and ``P·(p×d)/I_z``
       and the wheel by ``−r·P/J_w``.
    3. Wheel angle ``φ += dt·ω_w``.
    """
    n = body.shape[0]
    nw = wheel.shape[1]
    pd = np.zeros(nw)
    pl = np.zeros(nw)
    for i in range(n):
        m = drive[i, 0]
        iz = drive[i, 1]
        kt = drive[i, 2]
        rw = drive[i, 3]
        imax = drive[i, 4]
        g = drive[i, 5]
        vs = drive[i, 6]
        visc = drive[i, 7]
        coul = drive[i, 8]
        mud = drive[i, 9]
        mul = drive[i, 10]
        c = math.cos(angle[i])
        s = math.sin(angle[i])
        # body-frame velocity (forward, left)
        vf = c * body[i, 0] + s * body[i, 1]
        vl = -s * body[i, 0] + c * body[i, 1]
        om = body[i, 2]
        # 1. motors
        for j in range(nw):
            jw = geom[i, j, 5]
            v_cmd = voltage[i, j]
            if v_cmd > vs:
                v_cmd = vs
            elif v_cmd < -vs:
                v_cmd = -vs
            ww = wheel[i, j, 0]
            cur = (v_cmd - kt * g * ww) / rw
            if cur > imax:
                cur = imax
            elif cur < -imax:
                cur = -imax
            wheel[i, j, 2] = cur
            tau = g * kt * cur - visc * ww
            w_new = ww + dt * tau / jw
            # Coulomb friction: at most stops the wheel in this step.
            dw_c = dt * coul / jw
            if w_new > dw_c:
                w_new -= dw_c
            elif w_new < -dw_c:
                w_new += dw_c
            else:
                w_new = 0.0
            wheel[i, j, 0] = w_new
            pd[j] = 0.0
            pl[j] = 0.0
        # 2. traction by projected Gauss–Seidel
        for _ in range(TRACTION_ITERATIONS):
            for j in range(nw):
                df = geom[i, j, 0]
                dl = geom[i, j, 1]
                px = geom[i, j, 2]
                py = geom[i, j, 3]
                r = geom[i, j, 4]
                jw = geom[i, j, 5]
                nrm = geom[i, j, 6]
                # contact velocity v + ω×p (forward, left)
                cf = vf - om * py
                cl = vl + om * px
                # drive constraint
                lever = px * dl - py * df  # p × d
                k_d = 1.0 / m + lever * lever / iz + r * r / jw
                s_d = r * wheel[i, j, 0] - (df * cf + dl * cl)
                lim = mud * nrm * dt
                p_new = pd[j] + s_d / k_d
                if p_new > lim:
                    p_new = lim
                elif p_new < -lim:
                    p_new = -lim
                dp = p_new - pd[j]
                pd[j] = p_new
                vf += dp * df / m
                vl += dp * dl / m
                om += dp * lever / iz
                wheel[i, j, 0] -= r * dp / jw
                # roller-axis constraint: e = (−d_l, d_f) turned towards the wheel's axle
                ef = -dl
                el = df
                cf = vf - om * py
                cl = vl + om * px
                lever_e = px * el - py * ef
                k_e = 1.0 / m + lever_e * lever_e / iz
                u = ef * cf + el * cl
                lim_e = mul * nrm * dt
                q_new = pl[j] - u / k_e
                if q_new > lim_e:
                    q_new = lim_e
                elif q_new < -lim_e:
                    q_new = -lim_e
                dq = q_new - pl[j]
                pl[j] = q_new
                vf += dq * ef / m
                vl += dq * el / m
                om += dq * lever_e / iz
        for j in range(nw):
            df = geom[i, j, 0]
            dl = geom[i, j, 1]
            px = geom[i, j, 2]
            py = geom[i, j, 3]
            cf = vf - om * py
            cl = vl + om * px
            slip[i, j] = geom[i, j, 4] * wheel[i, j, 0] - (df * cf + dl * cl)
            wheel[i, j, 1] += dt * wheel[i, j, 0]
        body[i, 0] = c * vf - s * vl
        body[i, 1] = s * vf + c * vl
        body[i, 2] = om


@njit(cache=True, fastmath=False)
def ball_friction_step(vel: np.ndarray, spin: np.ndarray, mu_slide: float,
                       roll_decel: float, dt: float) -> None:  # pragma: no cover - compiled
    """Carpet friction on balls, in place.

    ``vel`` (k, 2) is the ball centre's velocity, ``spin`` (k, 2) the
    velocity of its surface at the contact due to rolling (``ω × r``), both
    m/s. Slip ``s = v − u``:

    * sliding (|s| > 0): friction ``μ·g`` opposes the slip; for a solid
      sphere (I = 2/5·m·r²) the centre decelerates by ``μg`` and the
      rolling surface speed grows by ``5/2·μg``, so the slip shrinks by
      ``7/2·μg`` per second until the ball rolls (at 5/7 of the speed it
      had, after a flat kick);
    * rolling (s = 0): rolling resistance decelerates both by ``roll_decel``
      until the ball stops.
    """
    g = 9.81
    for k in range(vel.shape[0]):
        sx = vel[k, 0] - spin[k, 0]
        sy = vel[k, 1] - spin[k, 1]
        smag = math.sqrt(sx * sx + sy * sy)
        closing = 3.5 * mu_slide * g * dt
        if smag > closing:
            ax = mu_slide * g * sx / smag
            ay = mu_slide * g * sy / smag
            vel[k, 0] -= ax * dt
            vel[k, 1] -= ay * dt
            spin[k, 0] += 2.5 * ax * dt
            spin[k, 1] += 2.5 * ay * dt
        else:
            # Rolling: centre and surface move together (momentum about the
            # contact is conserved when the slip closes: v = (5v + 2u)/7).
            vx = (5.0 * vel[k, 0] + 2.0 * spin[k, 0]) / 7.0
            vy = (5.0 * vel[k, 1] + 2.0 * spin[k, 1]) / 7.0
            speed = math.sqrt(vx * vx + vy * vy)
            dv = roll_decel * dt
            if speed <= dv:
                vx = 0.0
                vy = 0.0
            else:
                f = (speed - dv) / speed
                vx *= f
                vy *= f
            vel[k, 0] = vx
            vel[k, 1] = vy
            spin[k, 0] = vx
            spin[k, 1] = vy


@njit(cache=True)
def gather_bodies(data: np.ndarray, rows: np.ndarray, col_angle: int, col_vel: int, col_w: int,
                  angle: np.ndarray, body: np.ndarray) -> None:  # pragma: no cover - compiled
    """Copy the robots' heading and velocity out of a pymunk batch record array."""
    for i in range(rows.shape[0]):
        r = rows[i]
        angle[i] = data[r, col_angle]
        body[i, 0] = data[r, col_vel]
        body[i, 1] = data[r, col_vel + 1]
        body[i, 2] = data[r, col_w]


@njit(cache=True)
def scatter_bodies(data: np.ndarray, col_vel: int, col_w: int, rows: np.ndarray,
                   body: np.ndarray, ball_row: int, ball_vel: np.ndarray, out: np.ndarray,
                   set_vel: int, set_w: int) -> None:  # pragma: no cover - compiled
    """Write velocities back as a pymunk batch record array ``out``.

    Bodies other than robots and the ball keep the velocity they had.
    """
    for r in range(data.shape[0]):
        out[r, set_vel] = data[r, col_vel]
        out[r, set_vel + 1] = data[r, col_vel + 1]
        out[r, set_w] = data[r, col_w]
    for i in range(rows.shape[0]):
        r = rows[i]
        out[r, set_vel] = body[i, 0]
        out[r, set_vel + 1] = body[i, 1]
        out[r, set_w] = body[i, 2]
    if ball_row >= 0:
        out[ball_row, set_vel] = ball_vel[0, 0]
        out[ball_row, set_vel + 1] = ball_vel[0, 1]
        out[ball_row, set_w] = 0.0


@njit(cache=True)
def control_inputs(angle: np.ndarray, angle_prev: np.ndarray, wheel: np.ndarray,
                   period_s: float, true_rate: np.ndarray,
                   current: np.ndarray) -> None:  # pragma: no cover - compiled
    """Mean true yaw rate over the last control period (for the gyro) and the
    total motor current |I| per robot (for the compass disturbance); advances
    ``angle_prev``."""
    for i in range(angle.shape[0]):
        true_rate[i] = (angle[i] - angle_prev[i]) / period_s
        angle_prev[i] = angle[i]
        total = 0.0
        for j in range(wheel.shape[1]):
            total += abs(wheel[i, j, 2])
        current[i] = total


@njit(cache=True)
def fill_log_block(block: np.ndarray, tick: int, pos: np.ndarray, angle: np.ndarray,
                   misc: np.ndarray, speeds: np.ndarray, gyro: np.ndarray,
                   compass: np.ndarray, setp: np.ndarray, voltage: np.ndarray,
                   current: np.ndarray, wheel: np.ndarray, geom: np.ndarray,
                   body: np.ndarray) -> None:  # pragma: no cover - compiled
    """One control period's log row per robot, in :class:`sim2d.world.RobotLog` column order."""
    n = block.shape[0]
    nw = speeds.shape[1]
    two_pi = 2.0 * math.pi
    for i in range(n):
        th = angle[i]
        c = math.cos(th)
        s = math.sin(th)
        block[i, 0] = tick
        block[i, 1] = pos[i, 0]
        block[i, 2] = pos[i, 1]
        wrapped = (th + math.pi) % two_pi - math.pi
        block[i, 3] = wrapped
        block[i, 4] = th
        block[i, 5] = misc[i, 0]
        col = 6
        for j in range(nw):
            block[i, col + j] = speeds[i, j]
        col += nw
        block[i, col] = gyro[i]
        block[i, col + 1] = compass[i]
        col += 2
        for j in range(nw):
            block[i, col + j] = setp[i, j]
            block[i, col + nw + j] = voltage[i, j]
        col += 2 * nw
        block[i, col] = current[i]
        block[i, col + 1] = misc[i, 1]
        block[i, col + 2] = misc[i, 2]
        block[i, col + 3] = misc[i, 3]
        col += 4
        for j in range(nw):
            block[i, col + j] = wheel[i, j, 0] * geom[i, j, 4]
        col += nw
        # robot frame (right, forward): right = (sin θ, −cos θ), forward = (cos θ, sin θ)
        block[i, col] = s * body[i, 0] - c * body[i, 1]
        block[i, col + 1] = c * body[i, 0] + s * body[i, 1]
        block[i, col + 2] = body[i, 2]
