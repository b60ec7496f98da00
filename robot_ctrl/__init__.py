"""On-robot heading controller of a four-wheel omni robot (standard library only).

This package is what a team flashes onto its robots: kinematics (the paper's
eq. 1, 2), heading estimators (encoder baseline, the paper's gyro/encoder/
compass fusion, a Kalman filter), PID loops and the 140 Hz controller. It
imports nothing outside the Python standard library and nothing else of
this project.
"""

from robot_ctrl.angles import angle_diff, unwrap_step, wrap
from robot_ctrl.config_file import config_from_toml, config_to_toml, load_config
from robot_ctrl.controller import HeadingController
from robot_ctrl.estimators import MODES, HeadingEstimator, make_estimator
from robot_ctrl.kinematics import OmniKinematics
from robot_ctrl.params import (
    ControllerConfig,
    ControllerGains,
    EstimatorConfig,
    RobotParams,
)
from robot_ctrl.pid import PID
from robot_ctrl.types import MotionCommand, Pose2D, SensorSample, WheelCommand

__all__ = [
    "MODES",
    "PID",
    "ControllerConfig",
    "ControllerGains",
    "EstimatorConfig",
    "HeadingController",
    "HeadingEstimator",
    "MotionCommand",
    "OmniKinematics",
    "Pose2D",
    "RobotParams",
    "SensorSample",
    "WheelCommand",
    "angle_diff",
    "config_from_toml",
    "config_to_toml",
    "load_config",
    "make_estimator",
    "unwrap_step",
    "wrap",
]
