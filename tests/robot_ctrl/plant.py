"""A kinematic robot for closed-loop tests of the controller (no physics, no slip).

The wheels follow their setpoints exactly; the body moves by eq. 2 of the
*true* geometry (which may differ from the nominal one), the gyro and
compass measure the true heading with optional seeded noise.
"""

from __future__ import annotations

import math
import random

from robot_ctrl import HeadingController, MotionCommand, OmniKinematics, SensorSample, wrap


class KinematicPlant:
    """True heading integrator for one robot driven by a controller."""

    def __init__(self, controller: HeadingController, true_kinematics: OmniKinematics | None = None,
                 heading_rad: float = 0.0, gyro_noise_rad_s: float = 0.0,
                 compass_every: int = 7, seed: int = 0) -> None:
        self.ctrl = controller
        self.kin_true = true_kinematics or controller.kinematics
        self.theta = heading_rad
        self.theta_unwrapped = heading_rad
        self.gyro_noise = gyro_noise_rad_s
        self.compass_every = compass_every
        self.rng = random.Random(seed)
        self.k = 0
        self.wheels = (0.0,) * controller.kinematics.wheel_count
        controller.reset(heading_rad)

    def step(self, command: MotionCommand | None) -> None:
        _, _, omega = self.kin_true.body_velocity(self.wheels)
        dt = self.ctrl.dt_s
        self.theta_unwrapped += omega * dt
        self.theta = wrap(self.theta_unwrapped)
        compass = self.theta if self.k % self.compass_every == 0 else None
        gyro = omega + (self.rng.gauss(0.0, self.gyro_noise) if self.gyro_noise else 0.0)
        out = self.ctrl.step(SensorSample(self.wheels, gyro, compass), command)
        self.wheels = out.speeds_mps
        self.k += 1

    def run(self, command: MotionCommand, seconds: float) -> None:
        for _ in range(round(seconds / self.ctrl.dt_s)):
            self.step(command)


def heading_error_deg(a_rad: float, b_rad: float) -> float:
    """Wrapped difference a − b in degrees."""
    return math.degrees(wrap(a_rad - b_rad))
