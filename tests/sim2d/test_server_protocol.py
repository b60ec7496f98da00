"""The simulation protocol ↔ our commands and detections (pure conversions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_ctrl import OmniKinematics, RobotParams
from sim2d.server_protocol import (
    CommandError,
    SeenRobot,
    VisionNoise,
    ball_at_dribbler,
    detection_frame,
    geometry_packet,
    global_velocity_command,
    local_velocity_command,
    noisy_robots,
    robot_request,
    wheel_velocity_command,
)
from sslproto.messages import RobotCommand, SSL_WrapperPacket
from vision.field import Field

KIN = OmniKinematics.from_params(RobotParams())


def test_local_velocity_maps_forward_left_to_our_frame() -> None:
    cmd = local_velocity_command(0.5, 0.2, 1.5)
    assert (cmd.vx_mps, cmd.vy_mps, cmd.yaw_rate_rad_s) == (-0.2, 0.5, 1.5)


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, -2.0])
def test_global_velocity_rotates_with_the_believed_heading(heading: float) -> None:
    cmd = global_velocity_command(0.3, -0.4, -1.0, heading)
    # back to the world: v = right·(sin θ, −cos θ) + forward·(cos θ, sin θ)
    wx = cmd.vx_mps * math.sin(heading) + cmd.vy_mps * math.cos(heading)
    wy = -cmd.vx_mps * math.cos(heading) + cmd.vy_mps * math.sin(heading)
    assert (wx, wy) == pytest.approx((0.3, -0.4), abs=1e-12)
    assert cmd.yaw_rate_rad_s == -1.0


def test_wheel_velocity_recovers_the_body_velocity() -> None:
    fl, bl, br, fr = KIN.wheel_speeds(0.2, 0.6, 1.2)
    cmd = wheel_velocity_command(fr, br, bl, fl, KIN)
    assert (cmd.vx_mps, cmd.vy_mps, cmd.yaw_rate_rad_s) == pytest.approx((0.2, 0.6, 1.2),
                                                                         abs=1e-9)


@pytest.mark.parametrize("values", [(math.nan, 0.0, 0.0), (0.0, math.inf, 0.0),
                                    (11.0, 0.0, 0.0), (0.0, 0.0, 60.0), (8.0, 8.0, 0.0)])
def test_absurd_or_non_finite_velocities_are_refused(values: tuple[float, ...]) -> None:
    with pytest.raises(CommandError) as err:
        local_velocity_command(*values)
    assert err.value.code in ("NOT_FINITE", "OUT_OF_RANGE")


def test_kick_chip_and_dribbler_of_a_robot_command() -> None:
    command = RobotCommand(id=3, kick_speed=4.0, kick_angle=60.0, dribbler_speed=1000.0)
    request = robot_request(command, KIN, 0.0)
    assert request.robot_id == 3 and request.motion is None
    assert request.kick_speed_mps == pytest.approx(2.0, abs=1e-6)  # 4·cos 60°
    assert request.chip_requested and request.dribbler_on is True
    flat = robot_request(RobotCommand(id=0, kick_speed=3.0, dribbler_speed=0.0), KIN, 0.0)
    assert flat.kick_speed_mps == 3.0 and not flat.chip_requested and flat.dribbler_on is False
    with pytest.raises(CommandError):
        robot_request(RobotCommand(id=0, kick_speed=-1.0), KIN, 0.0)
    with pytest.raises(CommandError):
        robot_request(RobotCommand(id=0, kick_speed=20.0), KIN, 0.0)


def test_ball_at_dribbler_zone() -> None:
    # robot at the origin facing +y; front flat 55 mm, ball radius 21.5 mm
    assert ball_at_dribbler(0.0, 0.0, math.pi / 2, 0.055, 0.0, 0.0765)
    assert ball_at_dribbler(0.0, 0.0, math.pi / 2, 0.055, 0.03, 0.0765)
    assert not ball_at_dribbler(0.0, 0.0, math.pi / 2, 0.055, 0.05, 0.0765)   # aside
    assert not ball_at_dribbler(0.0, 0.0, math.pi / 2, 0.055, 0.0, -0.0765)   # behind
    assert not ball_at_dribbler(0.0, 0.0, math.pi / 2, 0.055, 0.0, 0.2)       # far


def test_detection_frame_units_and_fields() -> None:
    robots = [SeenRobot("blue", 2, 1.25, -0.5, 0.75), SeenRobot("yellow", 4, -3.0, 2.0, -3.0)]
    frame = detection_frame(robots, (0.1, 0.2), frame_number=7, t_capture_s=100.5,
                            t_sent_s=100.6, t_capture_camera_s=0.5, robot_height_m=0.14)
    assert frame.frame_number == 7 and frame.camera_id == 0
    assert frame.t_capture == 100.5 and frame.t_sent == 100.6
    (b,) = frame.robots_blue
    assert (b.robot_id, b.x, b.y, b.confidence, b.height) == (2, 1250.0, -500.0, 1.0, 140.0)
    assert b.orientation == pytest.approx(0.75, abs=1e-6)
    assert frame.robots_yellow[0].x == -3000.0
    assert (frame.balls[0].x, frame.balls[0].y) == pytest.approx((100.0, 200.0), abs=1e-3)


def test_noise_is_seeded_and_of_the_stated_size() -> None:
    poses = [("blue", 0, 0.0, 0.0, 0.0)] * 2000
    a = noisy_robots(poses, VisionNoise(), np.random.default_rng(5))
    b = noisy_robots(poses, VisionNoise(), np.random.default_rng(5))
    assert a == b
    xs = np.array([r.x_m for r in a])
    ths = np.array([r.theta_rad for r in a])
    assert xs.std() == pytest.approx(0.002, rel=0.1)
    assert ths.std() == pytest.approx(math.radians(0.8), rel=0.1)
    exact = noisy_robots([("blue", 0, 1.0, 2.0, 3.0)], VisionNoise.none(),
                         np.random.default_rng(0))
    assert (exact[0].x_m, exact[0].y_m) == (1.0, 2.0)
    assert exact[0].theta_rad == pytest.approx(3.0, abs=1e-12)


def test_geometry_packet_carries_the_field() -> None:
    packet = SSL_WrapperPacket.FromString(
        geometry_packet(Field.division_b()).SerializeToString())
    size = packet.geometry.field
    assert (size.field_length, size.field_width, size.goal_width) == (9000, 6000, 1000)
    assert size.penalty_area_depth == 1000 and size.penalty_area_width == 2000
    names = {line.name for line in size.field_lines}
    assert {"TopTouchLine", "LeftGoalLine", "HalfwayLine"} <= names
    assert packet.source == 1  # SSL_SOURCE_OTHER: a simulator that is not grSim/ER-Force
