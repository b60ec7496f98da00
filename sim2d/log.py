"""Per-robot logs at the control rate: what each controller saw and did, and the truth."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim2d.clock import tick_time_s


def log_width(wheel_count: int) -> int:
    """Columns of one log row for a robot with ``wheel_count`` wheels."""
    return 15 + 4 * wheel_count


@dataclass(frozen=True)
class RobotLog:
    """What one robot's controller saw and did, one row per control period (140 Hz).

    Arrays of length k (rows) unless noted; world frame, SI units.

    Attributes:
        tick: base tick of the period.
        t_s: ``tick / 840``.
        x_m, y_m, theta_rad: true pose (theta wrapped).
        theta_unwrapped_rad: true heading, continuous.
        estimate_rad: heading the estimator reported.
        wheel_speeds_mps: (k, w) encoder speeds as the controller received them.
        gyro_rad_s: gyro reading.
        compass_rad: compass reading, NaN between compass samples.
        setpoints_mps: (k, w) wheel setpoints the controller computed.
        voltages_v: (k, w) motor voltages it commanded.
        current_a: total true motor current |I| summed over wheels.
        command: (k, 3) the motion command in force (vx, vy, heading).
        true_wheel_speeds_mps: (k, w) true wheel surface speeds r·ω_w.
        true_body_velocity: (k, 3) true (vx, vy, ω) in the robot frame
            (right, forward, counter-clockwise), for kinematic calibration.
    """

    tick: np.ndarray
    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    theta_rad: np.ndarray
    theta_unwrapped_rad: np.ndarray
    estimate_rad: np.ndarray
    wheel_speeds_mps: np.ndarray
    gyro_rad_s: np.ndarray
    compass_rad: np.ndarray
    setpoints_mps: np.ndarray
    voltages_v: np.ndarray
    current_a: np.ndarray
    command: np.ndarray
    true_wheel_speeds_mps: np.ndarray
    true_body_velocity: np.ndarray

    @classmethod
    def from_rows(cls, rows: np.ndarray, wheel_count: int) -> RobotLog:
        """Split rows of :func:`log_width` columns (the order of
        :func:`sim2d.kernels.fill_log_block`) into named arrays."""
        col = 0

        def take(width: int) -> np.ndarray:
            nonlocal col
            out = rows[:, col] if width == 1 else rows[:, col:col + width]
            col += width
            return out

        nw = wheel_count
        tick = take(1).astype(np.int64)
        x, y, theta, theta_u, estimate = take(1), take(1), take(1), take(1), take(1)
        wheels = take(nw)
        gyro, compass = take(1), take(1)
        setpoints, voltages = take(nw), take(nw)
        current = take(1)
        command = take(3)
        true_wheels = take(nw)
        true_body = take(3)
        return cls(tick, tick_time_s(tick), x, y, theta, theta_u, estimate, wheels, gyro,
                   compass, setpoints, voltages, current, command, true_wheels, true_body)
