"""Our detections, geometry and tracks as the league's messages (vision.wire): numbers."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from sslproto.messages import SSL_WrapperPacket, Team, TrackerWrapperPacket
from vision.calibration import CameraCalibration
from vision.field import Field
from vision.pattern import ID_TABLE
from vision.types import BallDetection, FrameDetections, RobotDetection, TrackedRobot
from vision.wire import (
    TrackedBallState,
    camera_calibration,
    detection_frame,
    detection_packet,
    field_from_geometry,
    field_size,
    geometry_packet,
    rotation_quaternion,
    tracked_frame,
    tracker_packet,
)

CAMERA = CameraCalibration.looking_down(780, 580, 560.0, (0.3, -0.2, 4.0), yaw_rad=0.4,
                                        tilt_rad=math.radians(8.0),
                                        dist_coeffs=(-0.2, 0.05, 0.0, 0.0, 0.0),
                                        principal_offset_px=(3.0, -2.0))


def _frame():
    robots = (
        RobotDetection("blue", 5, 100.25, 200.5, ID_TABLE[5], 0.9, 1.2345, -0.5, 0.75),
        RobotDetection("yellow", 11, 300.0, 40.0, ID_TABLE[11], 0.6, -2.0, 1.0, None),
        RobotDetection("blue", None, 10.0, 10.0, ("pink", None, "green", None), 0.3, 0.1,
                       0.1, 0.2),
    )
    balls = (BallDetection(400.5, 300.25, 37.6, 0.8, 0.05, -0.0125),)
    return FrameDetections(17, 0.2833, robots, balls, ())


def test_detection_frame_is_in_mm_and_rad_with_pixels_and_confidence():
    f = detection_frame(_frame(), camera_id=2, frame_number=17, t_capture_s=1700000000.25,
                        t_sent_s=1700000000.2625, robot_height_m=0.14,
                        t_capture_camera_s=0.2833)
    assert (f.camera_id, f.frame_number) == (2, 17)
    assert f.t_capture == 1700000000.25 and f.t_sent == 1700000000.2625
    assert f.t_capture_camera == pytest.approx(0.2833)
    assert len(f.robots_blue) == 1            # the undecoded pattern is left out
    b = f.robots_blue[0]
    assert (b.robot_id, b.x, b.y) == (5, pytest.approx(1234.5), pytest.approx(-500.0))
    assert b.orientation == pytest.approx(0.75)
    assert (b.pixel_x, b.pixel_y) == (pytest.approx(100.25), pytest.approx(200.5))
    assert b.confidence == pytest.approx(0.9) and b.height == pytest.approx(140.0)
    y = f.robots_yellow[0]
    assert (y.robot_id, y.x, y.y) == (11, -2000.0, 1000.0)
    assert not y.HasField("orientation")      # no fitted heading: none sent
    ball = f.balls[0]
    assert (ball.x, ball.y) == (pytest.approx(50.0), pytest.approx(-12.5))
    assert (ball.pixel_x, ball.pixel_y, ball.area) == (400.5, 300.25, 38)
    packet = SSL_WrapperPacket.FromString(detection_packet(f).SerializeToString())
    assert packet.detection == f and packet.source == 3   # SSL_SOURCE_VISION_PROCESSOR


def _quaternion_rotate(q, p):
    """p' = q p q* (Hamilton product, q = (x, y, z, w)); written apart from the code."""
    x, y, z, w = q
    u = np.array([x, y, z])
    p = np.asarray(p, dtype=float)
    return p + 2.0 * w * np.cross(u, p) + 2.0 * np.cross(u, np.cross(u, p))


def test_camera_calibration_has_ssl_vision_meanings():
    c = camera_calibration(3, CAMERA)
    assert c.camera_id == 3
    assert c.focal_length == pytest.approx(560.0)
    assert (c.principal_point_x, c.principal_point_y) == (pytest.approx(393.0),
                                                          pytest.approx(288.0))
    assert c.distortion == pytest.approx(-0.2)
    assert (c.pixel_image_width, c.pixel_image_height) == (780, 580)
    q = (c.q0, c.q1, c.q2, c.q3)
    assert math.fsum(v * v for v in q) == pytest.approx(1.0, abs=1e-6)
    # SSL-Vision's field2image without distortion: p_c = q·p_f + t (mm), then f·p/z + pp.
    undistorted = CameraCalibration(780, 580, CAMERA.camera_matrix, (0.0,) * 5, CAMERA.rvec,
                                    CAMERA.tvec)
    world_m = np.array([[1.0, 0.5, 0.14], [-2.0, -1.2, 0.0], [0.0, 0.0, 0.0]])
    expected = undistorted.project(world_m)
    for p, px in zip(world_m * 1000.0, expected, strict=True):
        pc = _quaternion_rotate(q, p) + np.array([c.tx, c.ty, c.tz])
        got = c.focal_length * pc[:2] / pc[2] + np.array([c.principal_point_x,
                                                          c.principal_point_y])
        assert got == pytest.approx(px, abs=2e-3)
    # The camera centre, mm: 0.3, −0.2, 4.0 m.
    assert (c.derived_camera_world_tx, c.derived_camera_world_ty,
            c.derived_camera_world_tz) == (pytest.approx(300.0, abs=0.01),
                                           pytest.approx(-200.0, abs=0.01),
                                           pytest.approx(4000.0, abs=0.01))


@pytest.mark.parametrize("angle", [0.0, 0.3, math.pi / 2, math.pi - 1e-3, math.pi])
@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, -2, 0.5)])
def test_rotation_quaternion_round_trips_every_branch(axis, angle):
    a = np.array(axis, float) / np.linalg.norm(axis)
    r = cv2.Rodrigues(a * angle)[0]
    q = rotation_quaternion(r)
    for p in np.eye(3):
        assert _quaternion_rotate(q, p) == pytest.approx(r @ p, abs=1e-9)


def test_division_b_field_size_and_lines_in_mm():
    size = field_size(Field.division_b())
    assert (size.field_length, size.field_width, size.goal_width, size.goal_depth,
            size.boundary_width) == (9000, 6000, 1000, 180, 300)
    assert (size.penalty_area_depth, size.penalty_area_width, size.center_circle_radius,
            size.line_thickness) == (1000, 2000, 500, 10)
    assert size.ball_radius == pytest.approx(21.5) and size.max_robot_radius == 90.0
    lines = {line.name: line for line in size.field_lines}
    assert len(lines) == 12
    top = lines["TopTouchLine"]
    assert (top.p1.x, top.p1.y, top.p2.x, top.p2.y, top.thickness) == (-4500, 3000, 4500,
                                                                        3000, 10)
    stretch = lines["LeftPenaltyStretch"]
    assert (stretch.p1.x, stretch.p1.y, stretch.p2.x, stretch.p2.y) == (-3500, -1000, -3500,
                                                                        1000)
    left_left = lines["LeftFieldLeftPenaltyStretch"]       # SSL-Vision: at y = −width/2
    assert (left_left.p1.x, left_left.p1.y, left_left.p2.x) == (-4500, -1000, -3500)
    right_right = lines["RightFieldRightPenaltyStretch"]
    assert (right_right.p1.x, right_right.p1.y, right_right.p2.x) == (4500, -1000, 3500)
    assert lines["RightFieldLeftPenaltyStretch"].p1.y == 1000
    assert all(line.type != 0 for line in size.field_lines)
    (arc,) = size.field_arcs
    assert (arc.name, arc.radius, arc.a1, arc.a2) == ("CenterCircle", 500.0, 0.0,
                                                      pytest.approx(2 * math.pi))


@pytest.mark.parametrize("field", [Field.division_b(), Field.division_a()])
def test_field_from_geometry_inverts_field_size(field):
    assert field_from_geometry(field_size(field)) == field


def test_geometry_packet_of_the_lab_has_no_lines_and_one_camera():
    packet = geometry_packet(Field.lab(), [(1, CAMERA)])
    g = SSL_WrapperPacket.FromString(packet.SerializeToString()).geometry
    assert (g.field.field_length, g.field.field_width) == (5000, 3000)
    assert len(g.field.field_lines) == 0 and len(g.field.field_arcs) == 0
    assert [c.camera_id for c in g.calib] == [1]


def test_tracked_frame_is_in_m_and_mps_with_team_and_visibility():
    robots = [TrackedRobot("yellow", 4, 1.5, -0.25, -3.0, 0.5, -1.0, 2.0, 0.7, 2)]
    ball = TrackedBallState(0.1, 0.2, 3.0, -1.0, 1.0)
    f = tracked_frame(robots, ball, frame_number=99, timestamp_s=1700000000.5)
    packet = TrackerWrapperPacket.FromString(
        tracker_packet(f, uuid="u-1", source_name="ours").SerializeToString())
    assert (packet.uuid, packet.source_name) == ("u-1", "ours")
    t = packet.tracked_frame
    assert (t.frame_number, t.timestamp) == (99, 1700000000.5)
    r = t.robots[0]
    assert (r.robot_id.id, r.robot_id.team) == (4, Team.Value("YELLOW"))
    assert (r.pos.x, r.pos.y) == (1.5, -0.25)
    assert (r.vel.x, r.vel.y, r.vel_angular) == (0.5, -1.0, 2.0)
    assert r.orientation == pytest.approx(-3.0) and r.visibility == pytest.approx(0.7)
    b = t.balls[0]
    assert (b.pos.x, b.pos.y, b.pos.z, b.vel.x, b.vel.y) == (
        pytest.approx(0.1), pytest.approx(0.2), 0.0, 3.0, -1.0)
