"""Our vision's results as the league's messages (SSL-Vision and tracker wire formats).

Pure conversions, no sockets: :mod:`vision.serve` sends what these build.

Units at the boundary are the league's (DESIGN.md §6): detection frames and geometry in
millimetres and radians, tracked frames in metres, m/s and radians; inside, SI as always.

* :func:`detection_frame` — one pipeline frame (:class:`vision.types.FrameDetections`)
  → ``SSL_DetectionFrame``: balls and robots per team (``x``, ``y`` mm; ``orientation``
  rad counter-clockwise from +x; ``pixel_x``/``pixel_y`` of the captured, distorted
  image; ``confidence`` 0–1; ``height`` = the marker plane assumed, mm). Robots whose
  pattern did not decode (``robot_id is None``) are left out, as SSL-Vision leaves them
  out; a robot without a fitted heading is sent without ``orientation``.
* :func:`field_size` — :class:`vision.field.Field` → ``SSL_GeometryFieldSize``: the sizes
  (int32 mm), the painted lines and the centre circle under SSL-Vision's names and shape
  types (``TopTouchLine`` ... ``RightFieldLeftPenaltyStretch``, ``CenterCircle``), the
  defense ("penalty") area, ball radius and largest robot radius.
* :func:`camera_calibration` — :class:`vision.calibration.CameraCalibration` →
  ``SSL_GeometryCameraCalibration`` with SSL-Vision's meanings (its
  ``src/shared/util/camera_calibration.cpp``, OpenCV model): ``focal_length`` the mean
  of fx and fy, px; ``principal_point_x/y`` px; ``distortion`` the radial k1 of the
  OpenCV model; ``q0 q1 q2 q3`` the unit quaternion (x, y, z, w: vector part first,
  scalar last) of the world → camera rotation R (``p_cam = R·p_world + t``); ``tx ty tz``
  that translation t in mm; ``derived_camera_world_t*`` the camera centre
  ``C = −Rᵀ·t`` in the world, mm; ``pixel_image_width/height`` px.
* :func:`geometry_packet`, :func:`detection_packet` — the ``SSL_WrapperPacket``\\ s.
* :func:`tracked_frame`, :func:`tracker_packet` — tracker output
  (:class:`vision.types.TrackedRobot`, a :class:`TrackedBallState`) → ``TrackedFrame`` /
  ``TrackerWrapperPacket`` (m, m/s, rad; ``visibility`` 0–1).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from sslproto.messages import (
    SSL_DetectionFrame,
    SSL_FieldShapeType,
    SSL_GeometryCameraCalibration,
    SSL_GeometryData,
    SSL_GeometryFieldSize,
    SSL_Source,
    SSL_WrapperPacket,
    Team,
    TrackedFrame,
    TrackerWrapperPacket,
)
from vision.calibration import CameraCalibration
from vision.field import BALL_RADIUS_M, MAX_ROBOT_RADIUS_M, Field
from vision.types import FrameDetections, TrackedRobot

MM_PER_M = 1000.0
"""Millimetres per metre (the league's detection and geometry unit is mm)."""

SOURCE = SSL_Source.Value("SSL_SOURCE_VISION_PROCESSOR")
"""``SSL_WrapperPacket.source`` of our packets: a vision processor that is not SSL-Vision."""

_LINE_NAMES = ("TopTouchLine", "BottomTouchLine", "LeftGoalLine", "RightGoalLine",
               "HalfwayLine", "CenterLine")
"""SSL-Vision's names of the first six of :meth:`vision.field.Field.line_segments`."""
_DEFENSE_NAMES = {
    -1.0: ("LeftPenaltyStretch", "LeftFieldLeftPenaltyStretch", "LeftFieldRightPenaltyStretch"),
    1.0: ("RightPenaltyStretch", "RightFieldRightPenaltyStretch",
          "RightFieldLeftPenaltyStretch"),
}
"""Per side (−x, +x): names of the stretch, its side at y < 0 and its side at y > 0
(SSL-Vision: ``LeftFieldLeft…`` and ``RightFieldRight…`` lie at y = −width/2)."""


def mm(value_m: float) -> float:
    """Metres → millimetres."""
    return float(value_m) * MM_PER_M


def _mm_int(value_m: float) -> int:
    return round(float(value_m) * MM_PER_M)


# ------------------------------------------------------------------ detection


def detection_frame(detections: FrameDetections, *, camera_id: int, frame_number: int,
                    t_capture_s: float, t_sent_s: float, robot_height_m: float,
                    t_capture_camera_s: float | None = None) -> SSL_DetectionFrame:
    """``SSL_DetectionFrame`` of one pipeline frame (see the module docstring).

    Args:
        detections: the pipeline's output (calibrated: ``x_m``, ``y_m`` set).
        camera_id: the camera's id (0 … n − 1 on a field).
        frame_number: the camera's frame counter.
        t_capture_s: capture time on the vision host's wall clock (unix time), s.
        t_sent_s: when the packet leaves, unix time, s.
        robot_height_m: the marker-plane height the pipeline assumed, m.
        t_capture_camera_s: the frame's time on the camera's (or video's) own clock, s.
    """
    frame = SSL_DetectionFrame(frame_number=int(frame_number) & 0xFFFFFFFF,
                               t_capture=float(t_capture_s), t_sent=float(t_sent_s),
                               camera_id=int(camera_id))
    if t_capture_camera_s is not None:
        frame.t_capture_camera = float(t_capture_camera_s)
    for b in detections.balls:
        if b.x_m is None or b.y_m is None:
            continue
        frame.balls.add(confidence=float(b.confidence), area=max(0, round(b.area_px)),
                        x=mm(b.x_m), y=mm(b.y_m), pixel_x=float(b.pixel_x),
                        pixel_y=float(b.pixel_y))
    height_mm = mm(robot_height_m)
    for r in detections.robots:
        if r.robot_id is None or r.x_m is None or r.y_m is None:
            continue
        team = frame.robots_blue if r.team == "blue" else frame.robots_yellow
        robot = team.add(confidence=float(r.confidence), robot_id=int(r.robot_id),
                         x=mm(r.x_m), y=mm(r.y_m), pixel_x=float(r.pixel_x),
                         pixel_y=float(r.pixel_y), height=height_mm)
        if r.theta_rad is not None:
            robot.orientation = float(r.theta_rad)
    return frame


def detection_packet(frame: SSL_DetectionFrame) -> SSL_WrapperPacket:
    """The wrapper packet carrying one detection frame (``source`` set)."""
    packet = SSL_WrapperPacket(source=SOURCE)
    packet.detection.CopyFrom(frame)
    return packet


# ------------------------------------------------------------------- geometry


def field_size(field: Field) -> SSL_GeometryFieldSize:
    """``SSL_GeometryFieldSize`` of ``field`` (mm; names and types as SSL-Vision's)."""
    size = SSL_GeometryFieldSize(
        field_length=_mm_int(field.length_m), field_width=_mm_int(field.width_m),
        goal_width=_mm_int(field.goal_width_m), goal_depth=_mm_int(field.goal_depth_m),
        boundary_width=_mm_int(field.boundary_width_m),
        penalty_area_depth=_mm_int(field.defense_area_depth_m),
        penalty_area_width=_mm_int(field.defense_area_width_m),
        center_circle_radius=_mm_int(field.center_circle_radius_m),
        line_thickness=_mm_int(field.line_width_m),
        ball_radius=mm(BALL_RADIUS_M), max_robot_radius=mm(MAX_ROBOT_RADIUS_M),
        boundary_width_goal_line=_mm_int(field.boundary_width_m))
    thickness = mm(field.line_width_m)
    segments = field.line_segments()
    names: list[str] = list(_LINE_NAMES)
    if field.has_defense_areas:
        for side in (-1.0, 1.0):
            names.extend(_DEFENSE_NAMES[side])
    # An unmarked floor (line width 0) has no segments, hence no lines.
    for (p1, p2), name in zip(segments, names[:len(segments)], strict=True):
        line = size.field_lines.add(name=name, thickness=thickness,
                                    type=SSL_FieldShapeType.Value(name))
        line.p1.x, line.p1.y = mm(p1[0]), mm(p1[1])
        line.p2.x, line.p2.y = mm(p2[0]), mm(p2[1])
    circle = field.center_circle()
    if circle is not None:
        (cx, cy), radius = circle
        arc = size.field_arcs.add(name="CenterCircle", radius=mm(radius), a1=0.0,
                                  a2=2.0 * math.pi, thickness=thickness,
                                  type=SSL_FieldShapeType.Value("CenterCircle"))
        arc.center.x, arc.center.y = mm(cx), mm(cy)
    return size


def rotation_quaternion(rotation: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion ``(x, y, z, w)`` of a 3 × 3 rotation matrix (w ≥ 0).

    The textbook conversion: with the largest of ``w², x², y², z²`` found from the
    trace and the diagonal, that component is ``½√(1 + …)`` and the others follow from
    the off-diagonal sums and differences (numerically safe for every rotation).
    """
    r = np.asarray(rotation, dtype=np.float64)
    trace = float(np.trace(r))
    candidates = (trace, r[0, 0], r[1, 1], r[2, 2])
    k = int(np.argmax(candidates))
    if k == 0:
        w = 0.5 * math.sqrt(1.0 + trace)
        x = (r[2, 1] - r[1, 2]) / (4.0 * w)
        y = (r[0, 2] - r[2, 0]) / (4.0 * w)
        z = (r[1, 0] - r[0, 1]) / (4.0 * w)
    elif k == 1:
        x = 0.5 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        w = (r[2, 1] - r[1, 2]) / (4.0 * x)
        y = (r[0, 1] + r[1, 0]) / (4.0 * x)
        z = (r[0, 2] + r[2, 0]) / (4.0 * x)
    elif k == 2:
        y = 0.5 * math.sqrt(1.0 - r[0, 0] + r[1, 1] - r[2, 2])
        w = (r[0, 2] - r[2, 0]) / (4.0 * y)
        x = (r[0, 1] + r[1, 0]) / (4.0 * y)
        z = (r[1, 2] + r[2, 1]) / (4.0 * y)
    else:
        z = 0.5 * math.sqrt(1.0 - r[0, 0] - r[1, 1] + r[2, 2])
        w = (r[1, 0] - r[0, 1]) / (4.0 * z)
        x = (r[0, 2] + r[2, 0]) / (4.0 * z)
        y = (r[1, 2] + r[2, 1]) / (4.0 * z)
    q = np.array([x, y, z, w], dtype=np.float64)
    q /= np.linalg.norm(q)
    if q[3] < 0.0:
        q = -q
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def camera_calibration(camera_id: int, calibration: CameraCalibration
                       ) -> SSL_GeometryCameraCalibration:
    """``SSL_GeometryCameraCalibration`` of one camera (meanings in the module docstring)."""
    k = calibration.K
    qx, qy, qz, qw = rotation_quaternion(calibration.rotation)
    t = calibration.translation
    c = calibration.camera_center_m
    return SSL_GeometryCameraCalibration(
        camera_id=int(camera_id), focal_length=0.5 * float(k[0, 0] + k[1, 1]),
        principal_point_x=float(k[0, 2]), principal_point_y=float(k[1, 2]),
        distortion=float(calibration.dist_coeffs[0]), q0=qx, q1=qy, q2=qz, q3=qw,
        tx=mm(t[0]), ty=mm(t[1]), tz=mm(t[2]),
        derived_camera_world_tx=mm(c[0]), derived_camera_world_ty=mm(c[1]),
        derived_camera_world_tz=mm(c[2]),
        pixel_image_width=calibration.image_width, pixel_image_height=calibration.image_height)


def geometry_data(field: Field, cameras: Iterable[tuple[int, CameraCalibration]]
                  ) -> SSL_GeometryData:
    """``SSL_GeometryData``: the field and one calibration per ``(camera_id, calibration)``."""
    data = SSL_GeometryData()
    data.field.CopyFrom(field_size(field))
    for camera_id, calibration in cameras:
        data.calib.append(camera_calibration(camera_id, calibration))
    return data


def geometry_packet(field: Field, cameras: Iterable[tuple[int, CameraCalibration]]
                    ) -> SSL_WrapperPacket:
    """The wrapper packet carrying the geometry (``source`` set)."""
    packet = SSL_WrapperPacket(source=SOURCE)
    packet.geometry.CopyFrom(geometry_data(field, cameras))
    return packet


# -------------------------------------------------------------------- tracked


@dataclass(frozen=True, slots=True)
class TrackedBallState:
    """The tracked ball (world frame, on the floor).

    Attributes:
        x_m, y_m: position, m.
        vx_mps, vy_mps: velocity, m/s.
        visibility: 0 (not seen lately) … 1 (seen in this frame).
    """

    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float
    visibility: float


_TEAMS = {"blue": Team.Value("BLUE"), "yellow": Team.Value("YELLOW")}


def tracked_frame(robots: Sequence[TrackedRobot], ball: TrackedBallState | None, *,
                  frame_number: int, timestamp_s: float) -> TrackedFrame:
    """``TrackedFrame`` (m, m/s, rad; robots' ``visibility`` = the track's confidence,
    which falls from the last measured confidence to 0 while a robot coasts unseen)."""
    frame = TrackedFrame(frame_number=int(frame_number) & 0xFFFFFFFF,
                         timestamp=float(timestamp_s))
    if ball is not None:
        b = frame.balls.add(visibility=min(1.0, max(0.0, float(ball.visibility))))
        b.pos.x, b.pos.y, b.pos.z = float(ball.x_m), float(ball.y_m), 0.0
        b.vel.x, b.vel.y, b.vel.z = float(ball.vx_mps), float(ball.vy_mps), 0.0
    for r in robots:
        t = frame.robots.add(orientation=float(r.theta_rad), vel_angular=float(r.omega_rad_s),
                             visibility=min(1.0, max(0.0, float(r.confidence))))
        t.robot_id.id = int(r.robot_id)
        t.robot_id.team = _TEAMS[r.team]
        t.pos.x, t.pos.y = float(r.x_m), float(r.y_m)
        t.vel.x, t.vel.y = float(r.vx_mps), float(r.vy_mps)
    return frame


def tracker_packet(frame: TrackedFrame, *, uuid: str, source_name: str) -> TrackerWrapperPacket:
    """The ``TrackerWrapperPacket`` carrying one tracked frame."""
    packet = TrackerWrapperPacket(uuid=uuid, source_name=source_name)
    packet.tracked_frame.CopyFrom(frame)
    return packet


# ---------------------------------------------------------------- the inverse


def field_from_geometry(size: SSL_GeometryFieldSize) -> Field:
    """The :class:`vision.field.Field` a geometry packet describes (mm → m).

    What the packet does not carry is filled in: the goal walls' thickness (20 mm, within
    the boundary), and the robots a team may field (11 on a field at least 12 m long,
    Division A; else 6). Named ``division_a`` / ``division_b`` when the sizes are those
    presets', else ``geometry``.

    Raises:
        ValueError: sizes no field can have (the message names the value).
    """
    def m(value_mm: float) -> float:
        return float(value_mm) / MM_PER_M

    length, width = m(size.field_length), m(size.field_width)
    boundary = m(size.boundary_width)
    goal_depth = m(size.goal_depth)
    wall = max(0.0, min(0.02, boundary - goal_depth))
    team_count_max = 11 if length >= 12.0 - 1e-9 else 6
    name = "geometry"
    for preset in (Field.division_a(), Field.division_b()):
        if (abs(preset.length_m - length) < 1e-6 and abs(preset.width_m - width) < 1e-6):
            name = preset.name
    return Field(name=name, length_m=length, width_m=width, boundary_width_m=boundary,
                 goal_width_m=m(size.goal_width), goal_depth_m=goal_depth,
                 goal_wall_thickness_m=wall,
                 defense_area_width_m=m(size.penalty_area_width),
                 defense_area_depth_m=m(size.penalty_area_depth),
                 center_circle_radius_m=m(size.center_circle_radius),
                 line_width_m=m(size.line_thickness), team_count_max=team_count_max)


__all__ = [
    "MM_PER_M",
    "SOURCE",
    "TrackedBallState",
    "camera_calibration",
    "detection_frame",
    "detection_packet",
    "field_from_geometry",
    "field_size",
    "geometry_data",
    "geometry_packet",
    "mm",
    "rotation_quaternion",
    "tracked_frame",
    "tracker_packet",
]
