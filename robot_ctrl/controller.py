"""The robot's 140 Hz heading and motion loop (the paper's Fig. 2, with better estimators)."""

from __future__ import annotations

import math

from robot_ctrl.angles import is_wrapped, unwrap_step, wrap
from robot_ctrl.estimators import HeadingEstimator, make_estimator
from robot_ctrl.estimators.base import usable_wheel_speeds
from robot_ctrl.kinematics import OmniKinematics
from robot_ctrl.params import ControllerGains, EstimatorConfig, RobotParams
from robot_ctrl.pid import PID
from robot_ctrl.types import MotionCommand, SensorSample, WheelCommand


class HeadingController:
    """Sensor sample and motion command in, wheel setpoints and motor voltages out.

    One :meth:`step` per control period:

    1. the estimator turns the sample into a heading θ; the controller keeps
       it unwrapped as θu (``θu += wrap(θ − θu)``);
    2. heading error ``e = wrap(θ* − θ)`` for targets in [-π, π), or
       ``e = θ* − θu`` for targets beyond (a 270° or 360° turn);
    3. the heading PID turns e into a yaw-rate command ω*, within
       ``max_yaw_rate_rad_s``;
    4. the translation command (robot frame) and ω* are slew-limited
       (``max_accel_mps2``, ``max_yaw_accel_rad_s2``) so the wheels do not
       slip because of the controller itself;
    5. decomposition ``m* = D·[vx, vy, ω]`` (eq. 1); when one wheel setpoint
       exceeds ``max_wheel_speed_mps`` all are scaled by the same factor, so
       the direction of motion is kept;
    6. per wheel a speed PI loop with back-EMF feedforward:
       ``V = f·kv·m* + kp·(m* − m) + ki·∫(m* − m)dt`` with ``kv = kt·gear/r``,
       clamped to the supply and to the current limit
       (``|V − kv·m| ≤ I_max·R_w``), integrating only when not clamped.

    Rate mode (``MotionCommand.yaw_rate_rad_s`` not None) replaces step 2:
    the target θr is a ramp on the unwrapped heading,
    ``θr[k] = θr[k−1] + ω_c·dt`` (``θr`` starts at ``θu`` when rate mode is
    entered), kept within ``±RATE_TARGET_LEAD_RAD`` of ``θu`` (a blocked robot
    does not wind up a turn it then spins off); ``e = θr − θu`` and
    ``ω* = clip(PID(e) + ω_c, ±max_yaw_rate_rad_s)``. The PID's derivative
    acts on ``θu − Σω_c·dt`` (the heading less the ramp), so the commanded
    rate is not fought by the derivative term; in heading mode that sum is
    constant and the derivative is the heading's rate as before.

    Missing or non-finite readings never reach the outputs: the estimator
    holds or predicts, a wheel without a speed reading gets its feedforward
    voltage only. A non-finite command is ignored (the previous command
    stays) and counted in ``rejected_commands``.

    Args:
        mode: estimator, "encoder" | "fusion" | "kalman".
        params: nominal robot parameters.
        config: estimator configuration.
        dt_s: control period, s.
        gains: loop gains.
    """

    RATE_TARGET_LEAD_RAD = 0.5
    """Rate mode: the ramp target never leads (or lags) the estimate by more, rad."""

    def __init__(self, mode: str, params: RobotParams, config: EstimatorConfig,
                 dt_s: float = 1.0 / 140.0, gains: ControllerGains | None = None) -> None:
        self.mode = mode
        self.params = params
        self.config = config
        self.gains = gains if gains is not None else ControllerGains()
        self.dt_s = dt_s
        self.estimator: HeadingEstimator = make_estimator(mode, params, config, dt_s)
        self.kinematics = OmniKinematics.from_params(params)
        g = self.gains
        self.heading_pid = PID(g.heading_kp_per_s, g.heading_ki_per_s2, g.heading_kd, dt_s,
                               params.max_yaw_rate_rad_s, g.heading_integral_limit_rad_s,
                               g.heading_derivative_tau_s, g.heading_integral_band_rad)
        n = params.wheel_count
        self._wheel_integral_v = [0.0] * n
        self._voltage_buffer = [0.0] * n  # reused every step; the output is a tuple copy
        self._kv = params.volts_per_mps
        self._current_window_v = params.motor_current_limit_a * params.motor_resistance_ohm
        self._ff_v_per_mps = self.gains.wheel_feedforward * self._kv
        self._kp_v_per_mps = self.gains.wheel_kp_v_per_mps
        self._ki_dt_v_per_m = self.gains.wheel_ki_v_per_m * dt_s
        self._vmax = params.supply_voltage_v
        self._inv_resistance = 1.0 / params.motor_resistance_ohm
        self._wheel_limit_mps = config.wheel_speed_limit_mps
        self._dv_max = params.max_accel_mps2 * dt_s
        self._dw_max = params.max_yaw_accel_rad_s2 * dt_s
        self.rejected_commands = 0
        self.reset(0.0)

    def reset(self, heading_rad: float) -> None:
        """Start from rest at a known heading; hold it until commanded otherwise.

        The compass is not re-referenced: its readings stay world-frame.
        """
        self.estimator.reset(heading_rad)
        self.heading_rad = self.estimator.heading_rad
        self.heading_unwrapped_rad = self.heading_rad
        self.heading_pid.reset(self.heading_unwrapped_rad)
        self.command = MotionCommand(0.0, 0.0, self.heading_rad)
        self.vx_ref_mps = 0.0
        self.vy_ref_mps = 0.0
        self.omega_ref_rad_s = 0.0
        self.heading_error_rad = 0.0
        self.motor_current_a = 0.0
        self.rate_mode = False
        self.rate_target_rad = self.heading_unwrapped_rad
        self._ramp_rad = 0.0  # Σ ω_c·dt over every rate-mode period since the reset
        n = len(self._wheel_integral_v)
        self.last_output = WheelCommand((0.0,) * n, (0.0,) * n)
        for i in range(n):
            self._wheel_integral_v[i] = 0.0

    def _accept(self, command: MotionCommand) -> None:
        rate = command.yaw_rate_rad_s
        if (math.isfinite(command.vx_mps) and math.isfinite(command.vy_mps)
                and math.isfinite(command.heading_rad)
                and (rate is None or math.isfinite(rate))):
            self.command = command
        else:
            self.rejected_commands += 1

    def step(self, sample: SensorSample, command: MotionCommand | None = None) -> WheelCommand:
        """One control period. ``command=None`` keeps the previous command."""
        if command is not None:
            self._accept(command)
        p = self.params
        est = self.estimator
        theta = est.update(sample)
        self.heading_rad = theta
        self.heading_unwrapped_rad = unwrap_step(self.heading_unwrapped_rad, theta)

        rate = self.command.yaw_rate_rad_s
        if rate is None:
            self.rate_mode = False
            target = self.command.heading_rad
            if self.command.heading_unwrapped or not is_wrapped(target):
                error = target - self.heading_unwrapped_rad
            else:
                error = wrap(target - theta)
            self.heading_error_rad = error
            omega_cmd = self.heading_pid.step(error, self.heading_unwrapped_rad - self._ramp_rad)
        else:
            omega_cmd = self._rate_step(rate)

        # Slew limits (norm-limited for translation).
        dvx = self.command.vx_mps - self.vx_ref_mps
        dvy = self.command.vy_mps - self.vy_ref_mps
        dv = math.hypot(dvx, dvy)
        if dv > self._dv_max:
            scale = self._dv_max / dv
            dvx *= scale
            dvy *= scale
        self.vx_ref_mps += dvx
        self.vy_ref_mps += dvy
        dw = omega_cmd - self.omega_ref_rad_s
        dw = min(self._dw_max, max(-self._dw_max, dw))
        self.omega_ref_rad_s += dw

        # Eq. 1, then scale all wheels together if one is too fast.
        setpoints = self.kinematics.wheel_speeds(self.vx_ref_mps, self.vy_ref_mps,
                                                 self.omega_ref_rad_s)
        peak = 0.0
        for s in setpoints:
            if abs(s) > peak:
                peak = abs(s)
        if peak > p.max_wheel_speed_mps:
            k = p.max_wheel_speed_mps / peak
            setpoints = tuple(s * k for s in setpoints)

        voltages = self._wheel_loops(setpoints, sample.wheel_speeds_mps)
        est.observe_motor_current(self.motor_current_a)
        self.last_output = WheelCommand(speeds_mps=setpoints, voltages_v=voltages)
        return self.last_output

    def _rate_step(self, rate_rad_s: float) -> float:
        """Rate mode's heading loop: advance the ramp target, return ω* (rad/s)."""
        heading_u = self.heading_unwrapped_rad
        if not self.rate_mode:
            self.rate_mode = True
            self.rate_target_rad = heading_u
        step = rate_rad_s * self.dt_s
        # θr[k] = θr[k−1] + ω_c·dt, within ±lead of θu
        lead = self.RATE_TARGET_LEAD_RAD
        target = min(heading_u + lead, max(heading_u - lead, self.rate_target_rad + step))
        self.rate_target_rad = target
        self._ramp_rad += step
        error = target - heading_u
        self.heading_error_rad = error
        # ω* = PID(e) + ω_c, derivative on θu − Σω_c·dt
        omega = self.heading_pid.step(error, heading_u - self._ramp_rad) + rate_rad_s
        limit = self.params.max_yaw_rate_rad_s
        return min(limit, max(-limit, omega))

    def _wheel_loops(self, setpoints: tuple[float, ...],
                     measured: tuple[float, ...] | None) -> tuple[float, ...]:
        kv = self._kv
        ff = self._ff_v_per_mps
        kp = self._kp_v_per_mps
        ki_dt = self._ki_dt_v_per_m
        vmax = self._vmax
        window = self._current_window_v
        inv_r = self._inv_resistance
        integral = self._wheel_integral_v
        usable = usable_wheel_speeds(measured, len(setpoints), self._wheel_limit_mps)
        out = self._voltage_buffer
        total_current = 0.0
        for i, sp in enumerate(setpoints):
            if usable:
                speed = measured[i]  # type: ignore[index]
                err = sp - speed
            else:
                speed = sp
                err = 0.0
            unclamped = ff * sp + kp * err + integral[i]
            emf = kv * speed
            lo = emf - window
            if lo < -vmax:
                lo = -vmax
            hi = emf + window
            if hi > vmax:
                hi = vmax
            if lo > hi:  # back-EMF beyond the supply: best effort at the nearer bound
                lo = hi = vmax if emf > 0 else -vmax
            if unclamped > hi:
                clamped = hi
                integrate = err < 0.0
            elif unclamped < lo:
                clamped = lo
                integrate = err > 0.0
            else:
                clamped = unclamped
                integrate = True
            if integrate:
                acc = integral[i] + ki_dt * err
                integral[i] = vmax if acc > vmax else (-vmax if acc < -vmax else acc)
            out[i] = clamped
            total_current += abs(clamped - emf) * inv_r
        self.motor_current_a = total_current
        return tuple(out)
