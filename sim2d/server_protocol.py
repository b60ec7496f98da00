"""The SSL simulation protocol ↔ our robot commands and truth: pure conversions, no sockets.

What :mod:`sim2d.server` receives and sends, one function per message part. Units at the
boundary are the league's: the simulation protocol in m, m/s, rad, rad/s (kick angle in
degrees, dribbler in rpm), detections in mm and rad; inside, SI as always.

Frames (DESIGN.md §3). The protocol's robot frame is *forward* (towards the dribbler),
*left*, angular counter-clockwise; ours is X right, Y forward. So a
``MoveLocalVelocity(forward=f, left=l, angular=w)`` is ``vx_mps = −l`` (right),
``vy_mps = f`` (forward) and a yaw *rate* ``w`` (:func:`local_velocity_command`).

* Local velocity → a rate command to the robot's own controller
  (``MotionCommand(yaw_rate_rad_s=w)``): the robot turns at ``w`` on its *estimated*
  heading, so estimator drift and wheel slip stay real.
* Global velocity (field x, y, angular) → rotated into the robot frame with the heading
  the robot *believes* (its estimator), as a real robot would execute a global-velocity
  command it receives over the radio:
  ``v_right = vx·sin θ̂ − vy·cos θ̂``, ``v_forward = vx·cos θ̂ + vy·sin θ̂``
  (:func:`global_velocity_command`).
* Wheel velocity (front_right, back_right, back_left, front_left; m/s of each wheel's
  surface, positive driving the robot counter-clockwise about its centre, our wheel
  convention) → the body velocity of the nominal kinematics' least-squares synthesis
  ``v = D⁺ m`` (the paper's eq. 2, :class:`robot_ctrl.OmniKinematics`), then as a local
  velocity. The robot's own loops then track it; wheel speeds are not imposed directly.

Bounds (:data:`COMMAND_LIMITS`): a value that is not finite, or beyond what no SSL robot
can do (|v| > 10 m/s, |ω| > 50 rad/s, a wheel faster than 10 m/s, a kick above
10 m/s), is *rejected* with a :class:`SimulatorError` and the robot keeps its previous
command; anything within them is passed on and the robot's controller *clamps* it to
its physical limits as on a real robot (wheel-speed scaling, ``max_yaw_rate_rad_s``,
slew limits).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_ctrl import MotionCommand, OmniKinematics
from sim2d.actuators import DRIBBLER_HALF_WIDTH_M, DRIBBLER_REACH_M
from sslproto.messages import (
    HeadingEstimates,
    RobotCommand,
    SimulatorError,
    SSL_DetectionFrame,
    SSL_Source,
    SSL_WrapperPacket,
    Team,
)
from vision.field import BALL_RADIUS_M, Field
from vision.wire import geometry_data

MM_PER_M = 1000.0
"""Millimetres per metre (detection and geometry are in mm)."""

SOURCE = SSL_Source.Value("SSL_SOURCE_OTHER")
"""``SSL_WrapperPacket.source`` of our simulator: neither SSL-Vision, a vision
processor, grSim nor the ER-Force simulator."""

TEAM_OF: dict[int, str] = {Team.Value("BLUE"): "blue", Team.Value("YELLOW"): "yellow"}
"""The league's ``Team`` enum → our team names."""


@dataclass(frozen=True, slots=True)
class CommandLimits:
    """What the server rejects outright (beyond any SSL robot); SI units.

    Attributes:
        speed_mps: translation speed of a local or global velocity command.
        yaw_rate_rad_s: angular velocity.
        wheel_speed_mps: one wheel's surface speed.
        kick_speed_mps: kick speed (:data:`sim2d.ball.MAX_KICK_SPEED_MPS`).
        dribbler_rpm: dribbler speed.
    """

    speed_mps: float = 10.0
    yaw_rate_rad_s: float = 50.0
    wheel_speed_mps: float = 10.0
    kick_speed_mps: float = 10.0
    dribbler_rpm: float = 100_000.0


COMMAND_LIMITS = CommandLimits()
"""The default bounds."""


class CommandError(ValueError):
    """A robot command the server refuses: ``code`` (machine-readable) and a message."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code


def simulator_error(code: str, message: str) -> SimulatorError:
    """A ``SimulatorError`` with ``code`` (our constant names) and a one-line message."""
    return SimulatorError(code=code, message=message)


@dataclass(frozen=True, slots=True)
class RobotRequest:
    """One ``RobotCommand`` as our robot understands it.

    Attributes:
        robot_id: the robot's pattern id.
        motion: the motion command for its controller (None: keep moving as before).
        kick_speed_mps: flat kick speed to arm (0 disarms; None: unchanged).
        chip_requested: the command asked for a chip (kick_angle > 0), which a 2-D
            simulator cannot do: the kick is flat at ``speed·cos(angle)``.
        dribbler_on: dribbler switched on (None: unchanged).
    """

    robot_id: int
    motion: MotionCommand | None
    kick_speed_mps: float | None
    chip_requested: bool
    dribbler_on: bool | None


def _finite(name: str, value: float, bound: float) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise CommandError("NOT_FINITE", f"{name} must be finite, got {value!r}")
    if abs(v) > bound:
        raise CommandError("OUT_OF_RANGE", f"{name} = {v:g} is beyond any SSL robot "
                                           f"(|{name}| <= {bound:g})")
    return v


def local_velocity_command(forward_mps: float, left_mps: float, angular_rad_s: float,
                           limits: CommandLimits = COMMAND_LIMITS) -> MotionCommand:
    """``MoveLocalVelocity`` → a rate command: ``vx = −left``, ``vy = forward``,
    ``yaw_rate = angular`` (rad/s, counter-clockwise). Raises :class:`CommandError`."""
    f = _finite("forward", forward_mps, limits.speed_mps)
    lft = _finite("left", left_mps, limits.speed_mps)
    w = _finite("angular", angular_rad_s, limits.yaw_rate_rad_s)
    if math.hypot(f, lft) > limits.speed_mps:
        raise CommandError("OUT_OF_RANGE", f"speed {math.hypot(f, lft):g} m/s is beyond any "
                                           f"SSL robot (<= {limits.speed_mps:g})")
    return MotionCommand(-lft, f, 0.0, yaw_rate_rad_s=w)


def global_velocity_command(vx_mps: float, vy_mps: float, angular_rad_s: float,
                            believed_heading_rad: float,
                            limits: CommandLimits = COMMAND_LIMITS) -> MotionCommand:
    """``MoveGlobalVelocity`` → a rate command in the robot frame of the heading θ̂ the
    robot believes: ``v_right = vx·sin θ̂ − vy·cos θ̂``, ``v_forward = vx·cos θ̂ + vy·sin θ̂``."""
    vx = _finite("x", vx_mps, limits.speed_mps)
    vy = _finite("y", vy_mps, limits.speed_mps)
    w = _finite("angular", angular_rad_s, limits.yaw_rate_rad_s)
    if math.hypot(vx, vy) > limits.speed_mps:
        raise CommandError("OUT_OF_RANGE", f"speed {math.hypot(vx, vy):g} m/s is beyond any "
                                           f"SSL robot (<= {limits.speed_mps:g})")
    c, s = math.cos(believed_heading_rad), math.sin(believed_heading_rad)
    return MotionCommand(vx * s - vy * c, vx * c + vy * s, 0.0, yaw_rate_rad_s=w)


def wheel_velocity_command(front_right_mps: float, back_right_mps: float,
                           back_left_mps: float, front_left_mps: float,
                           kinematics: OmniKinematics,
                           limits: CommandLimits = COMMAND_LIMITS) -> MotionCommand:
    """``MoveWheelVelocity`` → the body velocity ``v = D⁺ m`` of the wheel speeds (eq. 2)
    as a rate command. Our wheel order is front-left, back-left, back-right, front-right
    (``RobotParams.wheel_angles_deg`` 60°, 135°, 225°, 300°)."""
    if kinematics.wheel_count != 4:
        raise CommandError("UNSUPPORTED", "wheel velocity needs a four-wheel robot")
    wheels = (_finite("front_left", front_left_mps, limits.wheel_speed_mps),
              _finite("back_left", back_left_mps, limits.wheel_speed_mps),
              _finite("back_right", back_right_mps, limits.wheel_speed_mps),
              _finite("front_right", front_right_mps, limits.wheel_speed_mps))
    vx, vy, w = kinematics.body_velocity(wheels)
    return MotionCommand(vx, vy, 0.0, yaw_rate_rad_s=w)


def robot_request(command: RobotCommand, kinematics: OmniKinematics,
                  believed_heading_rad: float,
                  limits: CommandLimits = COMMAND_LIMITS) -> RobotRequest:
    """One ``RobotCommand`` → :class:`RobotRequest`; raises :class:`CommandError` for a
    value that is not finite or out of range (then nothing of the command applies)."""
    motion = None
    if command.HasField("move_command"):
        move = command.move_command
        kind = move.WhichOneof("command")
        if kind == "local_velocity":
            m = move.local_velocity
            motion = local_velocity_command(m.forward, m.left, m.angular, limits)
        elif kind == "global_velocity":
            g = move.global_velocity
            motion = global_velocity_command(g.vel_x, g.vel_y, g.vel_angular, believed_heading_rad,
                                             limits)
        elif kind == "wheel_velocity":
            wv = move.wheel_velocity
            motion = wheel_velocity_command(wv.front_right, wv.back_right, wv.back_left,
                                            wv.front_left, kinematics, limits)
    kick = None
    chip = False
    if command.HasField("kick_speed"):
        speed = _finite("kick_speed", command.kick_speed, limits.kick_speed_mps)
        if speed < 0.0:
            raise CommandError("OUT_OF_RANGE", f"kick_speed must be >= 0, got {speed:g}")
        angle_deg = _finite("kick_angle", command.kick_angle, 90.0)
        if angle_deg < 0.0 or angle_deg >= 90.0:
            raise CommandError("OUT_OF_RANGE", f"kick_angle must be in [0, 90) degrees, "
                                               f"got {angle_deg:g}")
        chip = angle_deg > 0.0 and speed > 0.0
        kick = speed * math.cos(math.radians(angle_deg))
    dribbler = None
    if command.HasField("dribbler_speed"):
        rpm = _finite("dribbler_speed", command.dribbler_speed, limits.dribbler_rpm)
        dribbler = rpm != 0.0
    return RobotRequest(int(command.id), motion, kick, chip, dribbler)


# ------------------------------------------------------------------ dribbler contact


def ball_at_dribbler(robot_x_m: float, robot_y_m: float, robot_theta_rad: float,
                     front_flat_m: float, ball_x_m: float, ball_y_m: float,
                     ball_radius_m: float = BALL_RADIUS_M) -> bool:
    """Whether the ball touches (or is within reach of) the robot's dribbler: its
    centre, in the robot frame, lies ``front_flat_m … front_flat_m + radius +
    DRIBBLER_REACH_M`` ahead and within ±``DRIBBLER_HALF_WIDTH_M`` sideways (the zone
    where :func:`sim2d.actuators.actuate_ball` acts)."""
    dx, dy = ball_x_m - robot_x_m, ball_y_m - robot_y_m
    c, s = math.cos(robot_theta_rad), math.sin(robot_theta_rad)
    forward = dx * c + dy * s
    left = -dx * s + dy * c
    return (front_flat_m <= forward <= front_flat_m + ball_radius_m + DRIBBLER_REACH_M
            and abs(left) <= DRIBBLER_HALF_WIDTH_M)


# ------------------------------------------------------------------ vision output


@dataclass(frozen=True, slots=True)
class VisionNoise:
    """Gaussian noise on the published detections (σ per coordinate, SI units).

    The defaults are those of ``experiments.worlds.FastVisionConfig`` (2 mm, 0.8°,
    ball 3 mm: SSL-Vision's single-frame jitter plus calibration residue; the sources
    are in that module's docstring), so a team sees the same vision through the network
    as the in-process match's teams. No latency is added: ``t_capture`` is the true
    capture time.
    """

    position_sigma_m: float = 0.002
    heading_sigma_rad: float = math.radians(0.8)
    ball_sigma_m: float = 0.003

    @classmethod
    def none(cls) -> VisionNoise:
        """Exact truth."""
        return cls(0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class SeenRobot:
    """A robot as the simulated camera reports it (world frame, m and rad)."""

    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float


def detection_frame(robots: list[SeenRobot], ball_xy_m: tuple[float, float] | None, *,
                    frame_number: int, t_capture_s: float, t_sent_s: float,
                    t_capture_camera_s: float, robot_height_m: float,
                    camera_id: int = 0) -> SSL_DetectionFrame:
    """``SSL_DetectionFrame`` of one simulated camera frame: positions in mm, orientation
    in rad, confidence 1, no pixel coordinates (0: there is no image), ``height`` the
    robots' marker plane (mm)."""
    frame = SSL_DetectionFrame(frame_number=int(frame_number) & 0xFFFFFFFF,
                               t_capture=float(t_capture_s), t_sent=float(t_sent_s),
                               camera_id=int(camera_id),
                               t_capture_camera=float(t_capture_camera_s))
    if ball_xy_m is not None:
        frame.balls.add(confidence=1.0, x=ball_xy_m[0] * MM_PER_M, y=ball_xy_m[1] * MM_PER_M,
                        z=0.0, pixel_x=0.0, pixel_y=0.0)
    height_mm = robot_height_m * MM_PER_M
    for r in robots:
        team = frame.robots_blue if r.team == "blue" else frame.robots_yellow
        team.add(confidence=1.0, robot_id=r.robot_id, x=r.x_m * MM_PER_M, y=r.y_m * MM_PER_M,
                 orientation=r.theta_rad, pixel_x=0.0, pixel_y=0.0, height=height_mm)
    return frame


def noisy_robots(poses: list[tuple[str, int, float, float, float]], noise: VisionNoise,
                 rng: np.random.Generator) -> list[SeenRobot]:
    """Each pose (team, id, x_m, y_m, theta_rad) plus independent Gaussian noise;
    heading wrapped to [−π, π)."""
    n = len(poses)
    if n == 0:
        return []
    z = rng.standard_normal(3 * n).tolist() if (noise.position_sigma_m
                                                or noise.heading_sigma_rad) else [0.0] * 3 * n
    sp, sh = noise.position_sigma_m, noise.heading_sigma_rad
    out = []
    for i, (team, rid, x, y, th) in enumerate(poses):
        t = th + sh * z[3 * i + 2]
        t = (t + math.pi) % (2.0 * math.pi) - math.pi
        out.append(SeenRobot(team, rid, x + sp * z[3 * i], y + sp * z[3 * i + 1], t))
    return out


def detection_packet(frame: SSL_DetectionFrame) -> SSL_WrapperPacket:
    """The wrapper packet of a detection frame (``source`` set)."""
    packet = SSL_WrapperPacket(source=SOURCE)
    packet.detection.CopyFrom(frame)
    return packet


@dataclass(frozen=True, slots=True)
class HeadingBelief:
    """One robot's true heading and the one its onboard estimator holds (rad)."""

    team: str
    robot_id: int
    true_heading_rad: float
    believed_heading_rad: float
    estimator: str


def estimates_message(beliefs: list[HeadingBelief], *, frame_number: int,
                      t_capture_s: float) -> HeadingEstimates:
    """``HeadingEstimates`` (our own message, ``sslproto/smallsize_estimates.proto``) of
    one camera frame: per robot the true and the believed heading, rad, unrounded."""
    msg = HeadingEstimates(frame_number=int(frame_number) & 0xFFFFFFFF,
                           t_capture=float(t_capture_s))
    for b in beliefs:
        r = msg.robots.add(true_heading=float(b.true_heading_rad),
                           believed_heading=float(b.believed_heading_rad),
                           estimator=b.estimator)
        r.robot_id.id = int(b.robot_id)
        r.robot_id.team = Team.Value(b.team.upper())
    return msg


def geometry_packet(field: Field) -> SSL_WrapperPacket:
    """The wrapper packet of the field's geometry (sizes, lines, arcs, defense areas as
    SSL-Vision sends them, :func:`vision.wire.geometry_data`; no camera calibration: the
    simulated camera has no image)."""
    packet = SSL_WrapperPacket(source=SOURCE)
    packet.geometry.CopyFrom(geometry_data(field, ()))
    return packet


__all__ = [
    "COMMAND_LIMITS",
    "MM_PER_M",
    "SOURCE",
    "TEAM_OF",
    "CommandError",
    "CommandLimits",
    "HeadingBelief",
    "RobotRequest",
    "SeenRobot",
    "VisionNoise",
    "ball_at_dribbler",
    "detection_frame",
    "detection_packet",
    "estimates_message",
    "geometry_packet",
    "global_velocity_command",
    "local_velocity_command",
    "noisy_robots",
    "robot_request",
    "simulator_error",
    "wheel_velocity_command",
]
