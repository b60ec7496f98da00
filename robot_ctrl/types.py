"""Boundary types of the on-robot controller.

Every value is SI: metres, seconds, radians, volts. The robot frame is the
paper's (DESIGN.md §3): Y forward, X to the right, ω counter-clockwise
positive. Headings are in the world frame (SSL-Vision's), counter-clockwise
from the field's +x axis.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Pose2D:
    """A pose in the world frame (SSL-Vision's: origin at the field centre).

    Attributes:
        x_m: position along the field length, m.
        y_m: position along the field width, m.
        theta_rad: heading (robot forward) counter-clockwise from +x, rad,
            in [-π, π).
    """

    x_m: float
    y_m: float
    theta_rad: float


@dataclass(frozen=True, slots=True)
class SensorSample:
    """One control period's sensor readings.

    Attributes:
        wheel_speeds_mps: wheel surface speeds from the encoders over the period
            that just ended, m/s, one per wheel in the order of
            ``RobotParams.wheel_angles_deg`` (positive drives the robot
            counter-clockwise about its centre). ``None`` when missing.
        gyro_rad_s: yaw rate from the MEMS gyro, rad/s, counter-clockwise
            positive. ``None`` when missing.
        compass_rad: heading from the digital compass in the world frame, rad
            (the driver has already added the configured offset between
            magnetic north and the field's x axis). ``None`` between compass
            samples (the compass runs at 20 Hz, the loop at 140 Hz).
    """

    wheel_speeds_mps: tuple[float, ...] | None
    gyro_rad_s: float | None
    compass_rad: float | None = None


@dataclass(frozen=True, slots=True)
class MotionCommand:
    """What the team AI asks of the robot.

    Attributes:
        vx_mps: translation velocity to the robot's right, m/s (robot frame).
        vy_mps: translation velocity forward, m/s (robot frame).
        heading_rad: heading target in the world frame, rad. A value in
            [-π, π) is reached by the shortest turn. A value outside [-π, π)
            (π itself, 3π/2, 2π, ...) is a target on the controller's
            unwrapped heading, so ``2π`` from a start at 0 turns once
            counter-clockwise instead of standing still.
        heading_unwrapped: True makes ``heading_rad`` a target on the
            controller's unwrapped heading whatever its value (the unwrapped
            heading starts at the reset heading and counts whole turns), for
            scripted turns that must go a given way even near ±180°.
        yaw_rate_rad_s: None (heading mode, the default) or a yaw rate,
            rad/s counter-clockwise (rate mode, what a simulator's or a
            team's "angular velocity" command asks). In rate mode the
            controller's unwrapped heading target advances by
            ``yaw_rate_rad_s · dt`` every control period — from the present
            unwrapped estimate when rate mode is entered, continuing from the
            previous target while it lasts — and the rate is fed forward into
            the yaw-rate reference; ``heading_rad`` and ``heading_unwrapped``
            are then ignored. The heading loop still closes on the robot's
            own estimate, so estimator drift and wheel slip act as in heading
            mode.
    """

    vx_mps: float
    vy_mps: float
    heading_rad: float
    heading_unwrapped: bool = False
    yaw_rate_rad_s: float | None = None


@dataclass(frozen=True, slots=True)
class WheelCommand:
    """What the controller sends to the motor drivers.

    Attributes:
        speeds_mps: wheel surface-speed setpoints, m/s, one per wheel.
        voltages_v: motor terminal voltages, V, within ± the supply voltage.
    """

    speeds_mps: tuple[float, ...]
    voltages_v: tuple[float, ...]
