"""Heading estimators: ``reset(heading_rad)`` / ``update(sample) -> heading_rad``.

* ``encoder`` — :class:`EncoderOdometry`, the paper's baseline (Fig. 2).
* ``fusion`` — :class:`ComplementaryHeading` over :class:`GyroEncoderFusion`,
  the paper's method (eq. 3 and 5).
* ``kalman`` — :class:`KalmanHeading`, heading and gyro bias, slip and
  compass gates.
"""

from __future__ import annotations

from robot_ctrl.estimators.base import EstimatorDiagnostics, HeadingEstimator
from robot_ctrl.estimators.encoder import EncoderOdometry
from robot_ctrl.estimators.fusion import (
    ComplementaryHeading,
    GyroEncoderFusion,
    inverse_variance_weights,
)
from robot_ctrl.estimators.kalman import KalmanHeading
from robot_ctrl.kinematics import OmniKinematics
from robot_ctrl.params import EstimatorConfig, RobotParams

MODES: tuple[str, ...] = ("encoder", "fusion", "kalman")


def make_estimator(mode: str, params: RobotParams, config: EstimatorConfig,
                   dt_s: float) -> HeadingEstimator:
    """Build the estimator named ``mode`` ("encoder" | "fusion" | "kalman").

    Args:
        mode: which estimator.
        params: nominal robot geometry.
        config: estimator configuration.
        dt_s: control period, s (1/140 by default on the robot).
    """
    if not (isinstance(dt_s, (int, float)) and dt_s > 0 and dt_s < 1.0):
        raise ValueError(f"dt_s: must be in (0, 1) s, got {dt_s!r}")
    kin = OmniKinematics.from_params(params)
    if mode == "encoder":
        est: HeadingEstimator = EncoderOdometry(kin, dt_s, config.gyro_range_rad_s,
                                                config.wheel_speed_limit_mps)
    elif mode == "fusion":
        rate = GyroEncoderFusion(kin, config.gyro_noise_rad_s, config.encoder_rate_noise_rad_s,
                                 dt_s, config.gyro_range_rad_s, config.wheel_speed_limit_mps)
        est = ComplementaryHeading(rate, config.complementary_gain_per_s, dt_s)
    elif mode == "kalman":
        est = KalmanHeading(kin, config, dt_s)
    else:
        raise ValueError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
    est.compass_deviation = config.compass_deviation
    est.reset(0.0)
    return est


__all__ = [
    "MODES",
    "ComplementaryHeading",
    "EncoderOdometry",
    "EstimatorDiagnostics",
    "GyroEncoderFusion",
    "HeadingEstimator",
    "KalmanHeading",
    "inverse_variance_weights",
    "make_estimator",
]
