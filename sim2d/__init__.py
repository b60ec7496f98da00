"""sim2d: a pymunk field simulator standing in for real robots.

One integer clock at 840 Hz (:mod:`sim2d.clock`), the league's field
geometry (:mod:`vision.field`, re-exported as ``sim2d.Field``), robots as
built (:mod:`sim2d.robot`) with motors, wheel traction and slip (:mod:`sim2d.kernels`), the ball
(:mod:`sim2d.ball`), sensor models (:mod:`sim2d.sensors`), and the
:class:`World` that runs ``robot_ctrl`` in the loop (:mod:`sim2d.world`).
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
