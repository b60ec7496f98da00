"""Every message class of the package under one roof, by its league name.

``from sslproto.messages import SSL_WrapperPacket, Referee`` instead of reaching into the
generated ``*_pb2`` modules (which stay importable as ``sslproto.ssl_vision_wrapper_pb2``
and so on). The classes live in protobuf's default descriptor pool under the file names
``sslproto/NAME.proto``; the messages have no protobuf package (as upstream), so a process
that also loads another copy of the league's definitions into the default pool gets a
duplicate-symbol error: load such a copy in its own process.
"""

from __future__ import annotations

from google.protobuf.message import DecodeError, Message

from sslproto.smallsize_estimates_pb2 import HeadingEstimates, RobotHeadingEstimate
from sslproto.ssl_gc_common_pb2 import Division, RobotId, Team
from sslproto.ssl_gc_game_event_pb2 import GameEvent
from sslproto.ssl_gc_geometry_pb2 import Vector2, Vector3
from sslproto.ssl_gc_referee_message_pb2 import (
    GameEventProposalGroup,
    HullColor,
    MatchType,
    Referee,
)
from sslproto.ssl_simulation_config_pb2 import (
    RealismConfig,
    RobotLimits,
    RobotSpecs,
    RobotWheelAngles,
    SimulatorConfig,
)
from sslproto.ssl_simulation_control_pb2 import (
    SimulatorCommand,
    SimulatorControl,
    SimulatorResponse,
    TeleportBall,
    TeleportRobot,
)
from sslproto.ssl_simulation_error_pb2 import SimulatorError
from sslproto.ssl_simulation_robot_control_pb2 import (
    MoveGlobalVelocity,
    MoveLocalVelocity,
    MoveWheelVelocity,
    RobotCommand,
    RobotControl,
    RobotMoveCommand,
)
from sslproto.ssl_simulation_robot_feedback_pb2 import RobotControlResponse, RobotFeedback
from sslproto.ssl_vision_detection_pb2 import (
    SSL_DetectionBall,
    SSL_DetectionFrame,
    SSL_DetectionRobot,
)
from sslproto.ssl_vision_detection_tracked_pb2 import (
    Capability,
    KickedBall,
    TrackedBall,
    TrackedFrame,
    TrackedRobot,
)
from sslproto.ssl_vision_geometry_pb2 import (
    SSL_BallModelChipFixedLoss,
    SSL_BallModelStraightTwoPhase,
    SSL_FieldCircularArc,
    SSL_FieldLineSegment,
    SSL_FieldShapeType,
    SSL_GeometryCameraCalibration,
    SSL_GeometryData,
    SSL_GeometryFieldSize,
    SSL_GeometryModels,
    Vector2f,
)
from sslproto.ssl_vision_wrapper_pb2 import SSL_Source, SSL_WrapperPacket
from sslproto.ssl_vision_wrapper_tracked_pb2 import TrackerWrapperPacket

__all__ = [
    "Capability",
    "DecodeError",
    "Division",
    "GameEvent",
    "GameEventProposalGroup",
    "HeadingEstimates",
    "HullColor",
    "KickedBall",
    "MatchType",
    "Message",
    "MoveGlobalVelocity",
    "MoveLocalVelocity",
    "MoveWheelVelocity",
    "RealismConfig",
    "Referee",
    "RobotCommand",
    "RobotControl",
    "RobotControlResponse",
    "RobotFeedback",
    "RobotHeadingEstimate",
    "RobotId",
    "RobotLimits",
    "RobotMoveCommand",
    "RobotSpecs",
    "RobotWheelAngles",
    "SSL_BallModelChipFixedLoss",
    "SSL_BallModelStraightTwoPhase",
    "SSL_DetectionBall",
    "SSL_DetectionFrame",
    "SSL_DetectionRobot",
    "SSL_FieldCircularArc",
    "SSL_FieldLineSegment",
    "SSL_FieldShapeType",
    "SSL_GeometryCameraCalibration",
    "SSL_GeometryData",
    "SSL_GeometryFieldSize",
    "SSL_GeometryModels",
    "SSL_Source",
    "SSL_WrapperPacket",
    "SimulatorCommand",
    "SimulatorConfig",
    "SimulatorControl",
    "SimulatorError",
    "SimulatorResponse",
    "Team",
    "TeleportBall",
    "TeleportRobot",
    "TrackedBall",
    "TrackedFrame",
    "TrackedRobot",
    "TrackerWrapperPacket",
    "Vector2",
    "Vector2f",
    "Vector3",
]
