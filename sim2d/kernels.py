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
TRACTION_FIELDS = ("drive_f", "drive_l", "contact_f", "contact_l", "radius_m", "inertia_kgm2",
                   "lever_d_m", "mass_d", "limit_d_ns", "lever_e_m", "mass_e", "limit_e_ns",
                   "coulomb_dw_rad_s")
"""Rows of :func:`traction_constants`: the wheel geometry of ``geom`` (its first six
columns), then the lever ``p×d`` (m) and inverse effective mass ``k_d`` of the drive
constraint and its impulse bound ``μ_d·N·dt`` (N·s); the same for the roller-axis
constraint (``p×e``, ``k_e``, ``μ_l·N·dt``); and the wheel speed Coulomb friction
removes in one step, ``dt·τ_c/J_w`` (rad/s)."""


@njit(cache=True, fastmath=False)
def traction_constants(geom: np.ndarray, drive: np.ndarray,
                       dt: float) -> np.ndarray:  # pragma: no cover - compiled
    """What :func:`wheel_traction_step` needs of each wheel and does not change from
    step to step, shape (13, w, n): row ``k`` of :data:`TRACTION_FIELDS` for wheel
    ``j`` of robot ``i`` at ``[k, j, i]`` (robots innermost, so the solver sweeps all
    robots' wheel ``j`` in one contiguous pass).

    ``k_d = 1/m + (p×d)²/I_z + r²/J_w``, ``k_e = 1/m + (p×e)²/I_z`` with the roller
    axis ``e = (−d_l, d_f)``: evaluated with the same operations in the same order as
    the step once evaluated them inline, so its numbers are unchanged.
    """
    n = geom.shape[0]
    nw = geom.shape[1]
    out = np.zeros((13, nw, n))
    for i in range(n):
        m = drive[i, 0]
        iz = drive[i, 1]
        coul = drive[i, 8]
        mud = drive[i, 9]
        mul = drive[i, 10]
        for j in range(nw):
            df = geom[i, j, 0]
            dl = geom[i, j, 1]
            px = geom[i, j, 2]
            py = geom[i, j, 3]
            r = geom[i, j, 4]
            jw = geom[i, j, 5]
            nrm = geom[i, j, 6]
            for k in range(6):
                out[k, j, i] = geom[i, j, k]
            lever = px * dl - py * df
            out[6, j, i] = lever
            out[7, j, i] = 1.0 / m + lever * lever / iz + r * r / jw
            out[8, j, i] = mud * nrm * dt
            ef = -dl
            el = df
            lever_e = px * el - py * ef
            out[9, j, i] = lever_e
            out[10, j, i] = 1.0 / m + lever_e * lever_e / iz
            out[11, j, i] = mul * nrm * dt
            out[12, j, i] = dt * coul / jw
    return out


@njit(cache=True, fastmath=False)
def wheel_traction_step(body: np.ndarray, angle: np.ndarray, wheel: np.ndarray,
                        drive: np.ndarray, consts: np.ndarray, voltage: np.ndarray,
                        slip: np.ndarray, dt: float) -> None:  # pragma: no cover - compiled
    """Advance motors and wheel–carpet traction by one step of ``dt`` seconds.

    ``consts`` is :func:`traction_constants` of the robots' ``geom``, ``drive`` and
    the same ``dt``. For each robot:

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

    Robots do not interact here, so each sweep over wheel ``j`` runs through all
    robots at once (independent chains the processor overlaps); every robot sees the
    same operations in the same order as when solved alone.
    """
    n = body.shape[0]
    nw = wheel.shape[1]
    vf = np.empty(n)
    vl = np.empty(n)
    om = np.empty(n)
    cs = np.empty(n)
    sn = np.empty(n)
    ww = np.empty((nw, n))
    pd = np.zeros((nw, n))
    pl = np.zeros((nw, n))
    # 1. motors; body-frame velocity (forward, left)
    for i in range(n):
        kt = drive[i, 2]
        rw = drive[i, 3]
        imax = drive[i, 4]
        g = drive[i, 5]
        vs = drive[i, 6]
        visc = drive[i, 7]
        c = math.cos(angle[i])
        s = math.sin(angle[i])
        cs[i] = c
        sn[i] = s
        vf[i] = c * body[i, 0] + s * body[i, 1]
        vl[i] = -s * body[i, 0] + c * body[i, 1]
        om[i] = body[i, 2]
        for j in range(nw):
            jw = consts[5, j, i]
            v_cmd = voltage[i, j]
            if v_cmd > vs:
                v_cmd = vs
            elif v_cmd < -vs:
                v_cmd = -vs
            w0 = wheel[i, j, 0]
            cur = (v_cmd - kt * g * w0) / rw
            if cur > imax:
                cur = imax
            elif cur < -imax:
                cur = -imax
            wheel[i, j, 2] = cur
            tau = g * kt * cur - visc * w0
            w_new = w0 + dt * tau / jw
            # Coulomb friction: at most stops the wheel in this step.
            dw_c = consts[12, j, i]
            if w_new > dw_c:
                w_new -= dw_c
            elif w_new < -dw_c:
                w_new += dw_c
            else:
                w_new = 0.0
            ww[j, i] = w_new
    # 2. traction by projected Gauss–Seidel
    for _ in range(TRACTION_ITERATIONS):
        for j in range(nw):
            for i in range(n):
                df = consts[0, j, i]
                dl = consts[1, j, i]
                px = consts[2, j, i]
                py = consts[3, j, i]
                r = consts[4, j, i]
                jw = consts[5, j, i]
                m = drive[i, 0]
                iz = drive[i, 1]
                v_f = vf[i]
                v_l = vl[i]
                w = om[i]
                # contact velocity v + ω×p (forward, left)
                cf = v_f - w * py
                cl = v_l + w * px
                # drive constraint
                s_d = r * ww[j, i] - (df * cf + dl * cl)
                p_old = pd[j, i]
                p_new = p_old + s_d / consts[7, j, i]
                lim = consts[8, j, i]
                if p_new > lim:
                    p_new = lim
                elif p_new < -lim:
                    p_new = -lim
                dp = p_new - p_old
                pd[j, i] = p_new
                v_f += dp * df / m
                v_l += dp * dl / m
                w += dp * consts[6, j, i] / iz
                ww[j, i] -= r * dp / jw
                # roller-axis constraint: e = (−d_l, d_f) turned towards the wheel's axle
                ef = -dl
                el = df
                cf = v_f - w * py
                cl = v_l + w * px
                u = ef * cf + el * cl
                q_old = pl[j, i]
                q_new = q_old - u / consts[10, j, i]
                lim_e = consts[11, j, i]
                if q_new > lim_e:
                    q_new = lim_e
                elif q_new < -lim_e:
                    q_new = -lim_e
                dq = q_new - q_old
                pl[j, i] = q_new
                vf[i] = v_f + dq * ef / m
                vl[i] = v_l + dq * el / m
                om[i] = w + dq * consts[9, j, i] / iz
    # 3. slip, wheel angle, chassis velocity back in the world frame
    for i in range(n):
        v_f = vf[i]
        v_l = vl[i]
        w = om[i]
        for j in range(nw):
            cf = v_f - w * consts[3, j, i]
            cl = v_l + w * consts[2, j, i]
            wheel[i, j, 0] = ww[j, i]
            slip[i, j] = consts[4, j, i] * ww[j, i] - (consts[0, j, i] * cf
                                                       + consts[1, j, i] * cl)
            wheel[i, j, 1] += dt * ww[j, i]
        c = cs[i]
        s = sn[i]
        body[i, 0] = c * v_f - s * v_l
        body[i, 1] = s * v_f + c * v_l
        body[i, 2] = w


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


@njit(cache=True, fastmath=False)
def advance_bodies(body: np.ndarray, angle: np.ndarray, wheel: np.ndarray, drive: np.ndarray,
                   consts: np.ndarray, voltage: np.ndarray, slip: np.ndarray, traction: bool,
                   ball_vel: np.ndarray, ball_spin: np.ndarray, mu_slide: float,
                   roll_decel: float, ball_friction: bool, data: np.ndarray, col_vel: int,
                   col_w: int, rows: np.ndarray, ball_row: int, out: np.ndarray, set_vel: int,
                   set_w: int, dt: float) -> None:  # pragma: no cover - compiled
    """The tick's work between the controllers and pymunk's step, in one call:
    :func:`wheel_traction_step` (when ``traction``), :func:`ball_friction_step` (when
    ``ball_friction``), then :func:`scatter_bodies` of the new velocities into ``out``."""
    if traction:
        wheel_traction_step(body, angle, wheel, drive, consts, voltage, slip, dt)
    if ball_friction:
        ball_friction_step(ball_vel, ball_spin, mu_slide, roll_decel, dt)
    scatter_bodies(data, col_vel, col_w, rows, body, ball_row, ball_vel, out, set_vel, set_w)


@njit(cache=True)
def gather_positions(data: np.ndarray, rows: np.ndarray, col_pos: int,
                     pos: np.ndarray) -> None:  # pragma: no cover - compiled
    """Copy the robots' positions (x, y), m, out of a pymunk batch record array."""
    for i in range(rows.shape[0]):
        r = rows[i]
        pos[i, 0] = data[r, col_pos]
        pos[i, 1] = data[r, col_pos + 1]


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
def firmware_inputs(speeds: np.ndarray, gyro: np.ndarray, compass: np.ndarray,
                    compass_due: bool, rows: np.ndarray, wheel_mps: np.ndarray,
                    gyro_rad_s: np.ndarray, compass_rad: np.ndarray, has_wheels: np.ndarray,
                    has_gyro: np.ndarray, has_compass: np.ndarray, has_command: np.ndarray,
                    commanded: np.ndarray) -> None:  # pragma: no cover - compiled
    """One control period's readings of world robots ``rows`` into a firmware batch's
    C arrays (row ``j`` of the batch is world robot ``rows[j]``): wheel speeds (m/s),
    gyro (rad/s), the compass (rad) when ``compass_due``, and the command marks."""
    nw = speeds.shape[1]
    for j in range(rows.shape[0]):
        i = rows[j]
        for w in range(nw):
            wheel_mps[j, w] = speeds[i, w]
        gyro_rad_s[j] = gyro[i]
        has_wheels[j] = 1
        has_gyro[j] = 1
        if compass_due:
            compass_rad[j] = compass[i]
            has_compass[j] = 1
        else:
            has_compass[j] = 0
        has_command[j] = commanded[j]


@njit(cache=True)
def firmware_outputs(rows: np.ndarray, voltages_v: np.ndarray, speeds_mps: np.ndarray,
                     heading_rad: np.ndarray, vx_mps: np.ndarray, vy_mps: np.ndarray,
                     command_heading_rad: np.ndarray, voltage: np.ndarray, setp: np.ndarray,
                     misc: np.ndarray, logging: bool) -> None:  # pragma: no cover - compiled
    """A firmware batch's outputs back to world robots ``rows``: motor voltages (V)
    and, when ``logging``, wheel set-points (m/s) and the log's heading estimate,
    commanded velocity and heading (the columns of ``misc``)."""
    nw = voltage.shape[1]
    for j in range(rows.shape[0]):
        i = rows[j]
        for w in range(nw):
            voltage[i, w] = voltages_v[j, w]
        if logging:
            for w in range(nw):
                setp[i, w] = speeds_mps[j, w]
            misc[i, 0] = heading_rad[j]
            misc[i, 1] = vx_mps[j]
            misc[i, 2] = vy_mps[j]
            misc[i, 3] = command_heading_rad[j]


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
