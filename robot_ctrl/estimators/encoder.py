"""The paper's baseline (Fig. 2): heading from integrated encoder yaw rate."""

from __future__ import annotations

from robot_ctrl.angles import wrap
from robot_ctrl.estimators.base import HeadingEstimator
from robot_ctrl.kinematics import OmniKinematics
from robot_ctrl.types import SensorSample


class EncoderOdometry(HeadingEstimator):
    """Encoder-only heading, the paper's Fig. 2 baseline.

    ``ω[k] = D⁺ω-row · m[k]`` (eq. 2), ``θ[k] = θ[k-1] + dt·ω[k]``, where
    ``m[k]`` are the wheel speeds over the control period that just ended.
    A missing wheel reading repeats the last valid rate. The paper's three
    weaknesses all show here: slip and mechanical error corrupt ω, and the
    integral never forgets them.

    Args:
        kinematics: nominal geometry.
        dt_s: control period, s.
        gyro_range_rad_s: unused by this estimator except for the shared checks.
    """

    def __init__(self, kinematics: OmniKinematics, dt_s: float,
                 gyro_range_rad_s: float = 1e9, wheel_speed_limit_mps: float = 10.0) -> None:
        super().__init__(kinematics.wheel_count, gyro_range_rad_s, wheel_speed_limit_mps)
        self._kin = kinematics
        self._dt = dt_s

    def reset(self, heading_rad: float) -> None:
        self.heading_rad = wrap(self._check_reset(heading_rad))
        self.rate_rad_s = 0.0

    def update(self, sample: SensorSample) -> float:
        ws = self._wheels(sample)
        if ws is not None:
            self.rate_rad_s = self._kin.yaw_rate(ws)
        self.heading_rad = wrap(self.heading_rad + self._dt * self.rate_rad_s)
        return self.heading_rad
