"""The team client's edge: the league's messages ↔ the team AI's types (SI inside).

In: ``SSL_DetectionFrame`` (mm, rad) → :class:`CameraFrame` (m, rad) by
:func:`camera_frame`. Out: a :class:`strategy.types.RobotAction` → the simulation
protocol's ``RobotCommand`` by :func:`robot_command`.

Frames (DESIGN.md §3 and the SSL simulation protocol):

* our robot frame: x to the right, y forward (``MotionCommand.vx_mps`` right,
  ``vy_mps`` forward);
* the protocol's ``MoveLocalVelocity``: ``forward`` along the robot's heading, ``left``
  90° counter-clockwise from it, ``angular`` counter-clockwise, m/s and rad/s.

So ``forward = vy_mps`` and ``left = −vx_mps``. ``MotionCommand`` carries an absolute
heading target that our own robots hold with their onboard estimator; a simulator (or
another team's robot) takes a rate instead, so the client closes the heading loop on the
observed heading with a bounded proportional controller::

    angular = clamp(k_θ · wrap(θ_target − θ_observed), −ω_max, ω_max)

(``k_θ`` = 6 /s and ``ω_max`` = 4 rad/s by default: the gain and rate limit of
``robot_ctrl``'s own heading loop, ``ControllerGains.heading_kp_per_s`` and
``max_yaw_rate_rad_s``).

Kicks: ``kick_speed`` = ``RobotAction.kick_speed_mps`` (m/s; the kicker fires when the
ball is at the dribbler, as an armed kicker does), ``kick_angle`` 0 (a flat kick: our team
does not chip). Dribbler: ``dribbler_speed`` = :attr:`ControlConfig.dribbler_rpm` when
``RobotAction.dribble``, else 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot_ctrl import wrap
from sslproto.messages import RobotCommand, SSL_DetectionFrame
from strategy.types import RobotAction

M_PER_MM = 0.001
"""Metres per millimetre (detections arrive in mm)."""


@dataclass(frozen=True, slots=True)
class RobotSighting:
    """One robot in one camera frame (world frame, m, rad).

    Attributes:
        team, robot_id: identity ("blue"/"yellow", pattern id).
        x_m, y_m: position, m.
        theta_rad: heading, rad in [−π, π), or None when the camera fitted none.
        confidence: 0–1.
    """

    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float | None
    confidence: float


@dataclass(frozen=True, slots=True)
class BallSighting:
    """One ball in one camera frame (world frame, m)."""

    x_m: float
    y_m: float
    confidence: float


@dataclass(frozen=True, slots=True)
class CameraFrame:
    """One camera's detection frame in SI units.

    Attributes:
        camera_id: the camera.
        frame_number: its frame counter.
        t_capture_s: capture time on the vision host's clock (unix time), s.
        robots: robots with a pattern id, both teams.
        balls: balls, in the camera's order.
    """

    camera_id: int
    frame_number: int
    t_capture_s: float
    robots: tuple[RobotSighting, ...]
    balls: tuple[BallSighting, ...]


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def camera_frame(msg: SSL_DetectionFrame) -> CameraFrame:
    """``SSL_DetectionFrame`` (mm, rad) → :class:`CameraFrame` (m, rad).

    Robots without ``robot_id`` and anything with a non-finite coordinate are left out
    (a robot's non-finite orientation becomes None).
    """
    robots = []
    for team, group in (("blue", msg.robots_blue), ("yellow", msg.robots_yellow)):
        for r in group:
            if not r.HasField("robot_id") or not _finite(r.x, r.y):
                continue
            theta = None
            if r.HasField("orientation") and math.isfinite(r.orientation):
                theta = wrap(float(r.orientation))
            robots.append(RobotSighting(team, int(r.robot_id), r.x * M_PER_MM,
                                        r.y * M_PER_MM, theta,
                                        min(1.0, max(0.0, float(r.confidence)))))
    balls = tuple(BallSighting(b.x * M_PER_MM, b.y * M_PER_MM,
                               min(1.0, max(0.0, float(b.confidence))))
                  for b in msg.balls if _finite(b.x, b.y))
    return CameraFrame(int(msg.camera_id), int(msg.frame_number), float(msg.t_capture),
                       tuple(robots), balls)


@dataclass(frozen=True, slots=True)
class ControlConfig:
    """How a :class:`~strategy.types.RobotAction` becomes a ``RobotCommand``.

    Attributes:
        heading_kp_per_s: rad/s of rate command per rad of heading error.
        max_angular_rad_s: bound of the rate command, rad/s.
        dribbler_rpm: ``dribbler_speed`` while the team AI wants the dribbler on, rpm.
        max_speed_mps: bound of the commanded translation speed, m/s (None: none).
    """

    heading_kp_per_s: float = 6.0
    max_angular_rad_s: float = 4.0
    dribbler_rpm: float = 1000.0
    max_speed_mps: float | None = None

    def __post_init__(self) -> None:
        for name in ("heading_kp_per_s", "max_angular_rad_s", "dribbler_rpm"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name}: must be finite and >= 0, got {value!r}")
        if self.max_speed_mps is not None and not (
                math.isfinite(self.max_speed_mps) and self.max_speed_mps >= 0.0):
            raise ValueError(f"max_speed_mps: must be finite and >= 0, got "
                             f"{self.max_speed_mps!r}")


def heading_rate(target_rad: float, observed_rad: float, config: ControlConfig) -> float:
    """``clamp(k_θ · wrap(target − observed), ±ω_max)``, rad/s (module docstring)."""
    rate = config.heading_kp_per_s * wrap(target_rad - observed_rad)
    return max(-config.max_angular_rad_s, min(config.max_angular_rad_s, rate))


def local_velocity(vx_right_mps: float, vy_forward_mps: float,
                   max_speed_mps: float | None = None) -> tuple[float, float]:
    """Our robot frame (right, forward) → the protocol's (forward, left), m/s; scaled down
    to ``max_speed_mps`` when faster (direction kept); non-finite input gives (0, 0)."""
    if not _finite(vx_right_mps, vy_forward_mps):
        return 0.0, 0.0
    forward, left = float(vy_forward_mps), -float(vx_right_mps)
    if max_speed_mps is not None:
        speed = math.hypot(forward, left)
        if speed > max_speed_mps:
            scale = max_speed_mps / speed if speed > 0.0 else 0.0
            forward, left = forward * scale, left * scale
    return forward, left


def robot_command(robot_id: int, action: RobotAction, observed_heading_rad: float,
                  config: ControlConfig, max_speed_mps: float | None = None) -> RobotCommand:
    """The ``RobotCommand`` of one robot's action (module docstring).

    ``max_speed_mps`` bounds the translation speed for this command (e.g. during STOP)
    on top of :attr:`ControlConfig.max_speed_mps`.
    """
    limits = [v for v in (config.max_speed_mps, max_speed_mps) if v is not None]
    forward, left = local_velocity(action.command.vx_mps, action.command.vy_mps,
                                   min(limits) if limits else None)
    target = action.command.heading_rad
    angular = (heading_rate(target, observed_heading_rad, config)
               if _finite(target, observed_heading_rad) else 0.0)
    kick = float(action.kick_speed_mps)
    cmd = RobotCommand(id=int(robot_id), kick_speed=kick if math.isfinite(kick) and kick > 0.0
                       else 0.0, kick_angle=0.0,
                       dribbler_speed=config.dribbler_rpm if action.dribble else 0.0)
    move = cmd.move_command.local_velocity
    move.forward, move.left, move.angular = forward, left, angular
    return cmd


def stop_command(robot_id: int) -> RobotCommand:
    """A robot standing still: zero local velocity, no kick, dribbler off."""
    cmd = RobotCommand(id=int(robot_id), kick_speed=0.0, kick_angle=0.0, dribbler_speed=0.0)
    move = cmd.move_command.local_velocity
    move.forward, move.left, move.angular = 0.0, 0.0, 0.0
    return cmd


__all__ = [
    "M_PER_MM",
    "BallSighting",
    "CameraFrame",
    "ControlConfig",
    "RobotSighting",
    "camera_frame",
    "heading_rate",
    "local_velocity",
    "robot_command",
    "stop_command",
]
