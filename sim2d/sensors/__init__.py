"""Simulated robot sensors: wheel encoders, yaw gyro, digital compass, and the Allan deviation.

Fault injection (:mod:`sim2d.sensors.faults`) sits between these models and
the robot's controller: scheduled, seeded compass, gyro, encoder, radio,
collision and camera faults.

The Allan deviation (:mod:`sim2d.sensors.allan`) is the statistic the gyro's
noise parameters are defined by and checked against.

Every model is vectorised over robots, takes a frozen parameter dataclass
(SI units, with ``ideal()`` presets for the stochastic ones) and, where it is
random, its own ``numpy.random.Generator``.
"""

from sim2d.sensors.allan import allan_deviation
from sim2d.sensors.compass import CompassModel, CompassParams
from sim2d.sensors.encoders import EncoderBank, EncoderParams, counts_to_speed_mps
from sim2d.sensors.faults import FAULT_KINDS, CameraFrameLoss, Fault, FaultInjector, FaultyLink
from sim2d.sensors.gyro import GyroModel, GyroParams

__all__ = [
    "FAULT_KINDS",
    "CameraFrameLoss",
    "CompassModel",
    "CompassParams",
    "EncoderBank",
    "EncoderParams",
    "Fault",
    "FaultInjector",
    "FaultyLink",
    "GyroModel",
    "GyroParams",
    "allan_deviation",
    "counts_to_speed_mps",
]
