"""sim2d: a pymunk field simulator standing in for real robots.

One integer clock at 840 Hz (:mod:`sim2d.clock`: every periodic part declares
its period on the world's scheduler), the league's field geometry
(:mod:`vision.field`, re-exported as ``sim2d.Field``), robots as built
(:mod:`sim2d.robot`) with motors, wheel traction and slip (the numba physics
kernels, :mod:`sim2d.kernels`), the ball (:mod:`sim2d.ball`), sensor models
(:mod:`sim2d.sensors`), the overhead camera (:mod:`sim2d.camera`), and the
:class:`World` that runs ``robot_ctrl`` in the loop (:mod:`sim2d.world`).

What sim2d may import (DESIGN.md §8): ``robot_ctrl`` (the controller it runs
in the loop, and its types); ``sslproto`` (the league's wire formats); from
``vision`` only the facts it shares with what sees the field: the field
(:mod:`vision.field`), the SSL pattern (:mod:`vision.pattern`), the camera
calibration model (:mod:`vision.calibration`) and the files they are written
to (:mod:`vision.io`). Never ``strategy`` or ``experiments``: they use sim2d,
not the other way round.
"""

from sim2d.ball import BallParams, BallState
from sim2d.events import Event
from sim2d.log import RobotLog
from sim2d.robot import AsBuiltErrors, ChassisParams, DriveParams, RobotBuild, SimRobotSpec
from sim2d.world import SensorSuite, World
from vision.field import Field

__all__ = [
    "AsBuiltErrors",
    "BallParams",
    "BallState",
    "ChassisParams",
    "DriveParams",
    "Event",
    "Field",
    "RobotBuild",
    "RobotLog",
    "SensorSuite",
    "SimRobotSpec",
    "World",
]
