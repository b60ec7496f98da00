"""What vision saw, drawn for a person to check it (SSL-Vision's visualisation stage).

:func:`draw_overlay` draws on a copy of the frame, and never feeds back into processing:

* every colour blob: a ring of its class colour, of its equal-area radius;
* every robot: a white ring of the robot's size, its team and ID (``B3``, ``Y?`` when
  not identified, then why), its confidence, and a heading arrow: the fitted heading
  projected into the image with a calibration; without one, the direction from the
  centre dot away from the sum of the corner-dot offsets (the pattern's front pair lies
  nearer the heading: Σ unit offsets = 2 cos 57.4° + 2 cos 147.4° = −0.61 along it),
  when all four corners are seen;
* every ball: an orange ring and its confidence;
* every rejection (:mod:`vision.rejects`): a red cross, and its reason unless that would
  overwrite another label;
* a summary line at the top left.

Sizes of rings, text and lines grow with the image (``scale = max(1, short side / 580)``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from vision.calibration import CameraCalibration
from vision.colors import check_bgr
from vision.pattern import CENTER_DOT_RADIUS_M, CORNER_DISTANCE_M
from vision.rejects import undecoded_reason
from vision.types import Blob, FrameDetections, Rejection, RobotDetection

CLASS_COLORS_BGR = {"blue": (255, 80, 0), "yellow": (0, 230, 255), "pink": (200, 60, 255),
                    "green": (60, 220, 60), "orange": (0, 140, 255)}
"""Ring colour of each colour class (BGR)."""
ROBOT_BGR = (255, 255, 255)
BALL_BGR = (0, 140, 255)
REJECT_BGR = (40, 40, 255)
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_ROBOT_RADIUS_M = 0.09


def _text(img: np.ndarray, text: str, org: tuple[int, int], scale: float,
          color: tuple[int, int, int]) -> tuple[int, int, int, int]:
    """Text with a dark outline, readable on any background (the outline is the text
    itself shifted by a pixel: a thicker stroke would advance the glyphs differently); its
    box (x0, y0, x1, y1), px."""
    thick = max(1, round(scale * 2.5))
    for dx, dy in ((-1, -1), (1, -1), (-1, 1), (1, 1)):
        cv2.putText(img, text, (org[0] + dx, org[1] + dy), _FONT, scale, (0, 0, 0), thick,
                    cv2.LINE_AA)
    cv2.putText(img, text, org, _FONT, scale, color, thick, cv2.LINE_AA)
    (tw, th), base = cv2.getTextSize(text, _FONT, scale, thick)
    return org[0] - 1, org[1] - th - 1, org[0] + tw + 1, org[1] + base + 1


def _centre_radius_px(robot: RobotDetection, blobs: Sequence[Blob]) -> float | None:
    """Radius of the robot's centre dot, px: the nearest blob of its team colour."""
    best, best_d = None, math.inf
    for b in blobs:
        if b.color == robot.team:
            d = math.hypot(b.pixel_x - robot.pixel_x, b.pixel_y - robot.pixel_y)
            if d < best_d:
                best, best_d = b, d
    if best is None:
        return None
    r = math.sqrt(best.area_px / math.pi)
    return r if best_d <= 2.0 * r + 3.0 else None


def heading_in_image(robot: RobotDetection, blobs: Sequence[Blob],
                     calibration: CameraCalibration | None = None,
                     robot_height_m: float = 0.14) -> tuple[float, float] | None:
    """Unit vector (px, image axes) of the robot's heading, or None when unknown.

    With a calibration and a fitted heading: the image direction of the heading at the
    robot. Without: from the four corner dots round the centre (module docstring).
    """
    if calibration is not None and robot.theta_rad is not None and robot.x_m is not None \
            and robot.y_m is not None:
        step = 0.05
        ends = calibration.project(np.array([
            [robot.x_m, robot.y_m, robot_height_m],
            [robot.x_m + step * math.cos(robot.theta_rad),
             robot.y_m + step * math.sin(robot.theta_rad), robot_height_m]]))
        d = ends[1] - ends[0]
    else:
        r_c = _centre_radius_px(robot, blobs)
        if r_c is None or None in robot.corner_colors:
            return None
        ring = CORNER_DISTANCE_M / CENTER_DOT_RADIUS_M * r_c
        offsets = [(b.pixel_x - robot.pixel_x, b.pixel_y - robot.pixel_y) for b in blobs
                   if b.color in ("pink", "green")
                   and abs(math.hypot(b.pixel_x - robot.pixel_x, b.pixel_y - robot.pixel_y)
                           / ring - 1.0) <= 0.3]
        if len(offsets) != 4:
            return None
        d = -np.sum([np.array(o) / math.hypot(*o) for o in offsets], axis=0)
    norm = float(np.hypot(d[0], d[1]))
    if not math.isfinite(norm) or norm < 1e-9:
        return None
    return float(d[0] / norm), float(d[1] / norm)


def _robot_radius_px(robot: RobotDetection, blobs: Sequence[Blob], scale: float) -> int:
    r_c = _centre_radius_px(robot, blobs)
    if r_c is None:
        return round(14 * scale)
    return max(4, round(_ROBOT_RADIUS_M / CENTER_DOT_RADIUS_M * r_c))


def draw_overlay(frame_bgr: np.ndarray, detections: FrameDetections,
                 rejected: Sequence[Rejection] = (),
                 calibration: CameraCalibration | None = None,
                 robot_height_m: float = 0.14) -> np.ndarray:
    """A copy of the frame with what the pipeline saw drawn on it (module docstring)."""
    check_bgr(frame_bgr)
    out = frame_bgr.copy()
    scale = max(1.0, min(out.shape[:2]) / 580.0)
    line = max(1, round(scale))
    font = 0.4 * scale
    blobs = detections.blobs
    for b in blobs:
        r = max(2, round(math.sqrt(b.area_px / math.pi)))
        cv2.circle(out, (round(b.pixel_x), round(b.pixel_y)), r + line, CLASS_COLORS_BGR[b.color],
                   line, cv2.LINE_AA)
    labelled: list[tuple[int, int, int, int]] = []  # text boxes drawn so far
    for robot in detections.robots:
        c = (round(robot.pixel_x), round(robot.pixel_y))
        rad = _robot_radius_px(robot, blobs, scale)
        cv2.circle(out, c, rad, ROBOT_BGR, line, cv2.LINE_AA)
        heading = heading_in_image(robot, blobs, calibration, robot_height_m)
        if heading is not None:
            tip = (round(c[0] + 1.6 * rad * heading[0]), round(c[1] + 1.6 * rad * heading[1]))
            cv2.arrowedLine(out, c, tip, ROBOT_BGR, line + 1, cv2.LINE_AA, tipLength=0.25)
        ident = "?" if robot.robot_id is None else str(robot.robot_id)
        label = f"{robot.team[0].upper()}{ident} {robot.confidence:.2f}"
        org = (c[0] + rad + 2, c[1] - rad // 2)
        labelled.append(_text(out, label, org, font, ROBOT_BGR))
        why = undecoded_reason(robot)
        if why is not None:
            labelled.append(_text(out, why, (org[0], org[1] + round(16 * scale)), 0.8 * font,
                                  ROBOT_BGR))
    for ball in detections.balls:
        c = (round(ball.pixel_x), round(ball.pixel_y))
        rad = max(round(8 * scale), round(1.6 * math.sqrt(ball.area_px / math.pi)))
        cv2.circle(out, c, rad, BALL_BGR, line + 1, cv2.LINE_AA)
        labelled.append(_text(out, f"ball {ball.confidence:.2f}", (c[0] + rad + 2, c[1] + rad),
                              font, BALL_BGR))
    for rej in rejected:
        c = (round(rej.pixel_x), round(rej.pixel_y))
        size = max(round(2.2 * rej.radius_px), round(8 * scale))
        cv2.drawMarker(out, c, REJECT_BGR, cv2.MARKER_TILTED_CROSS, size, line, cv2.LINE_AA)
        text = f"{rej.kind}: {rej.reason}"
        org = (c[0] + size // 2 + 2, c[1] + size // 2)
        thick = max(1, round(0.8 * font * 2.5))
        (tw, th), base = cv2.getTextSize(text, _FONT, 0.8 * font, thick)
        box = (org[0] - 1, org[1] - th - 1, org[0] + tw + 1, org[1] + base + 1)
        if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
                   for b in labelled):  # no reason over another label
            labelled.append(_text(out, text, org, 0.8 * font, REJECT_BGR))
    named = sum(r.robot_id is not None for r in detections.robots)
    summary = (f"{len(detections.robots)} robots ({named} identified), "
               f"{len(detections.balls)} balls, {len(blobs)} blobs, {len(rejected)} rejected")
    _text(out, summary, (round(8 * scale), round(20 * scale)), 1.2 * font, (255, 255, 255))
    return out
