"""What the detection stages left out, and why: the pipeline's account for people.

Filled only when asked (``VisionPipeline.process(..., rejected=[])``); it reads the
stages' results and never changes them. Reasons, by stage:

* blobs (:func:`vision.blobs.blob_rejections`): a colour region whose coverage-weighted
  area is below or above the size filter, whose box is too elongated, or which fills
  too little of its box for a dot;
* robots (:func:`robot_rejections`): a team-colour dot that became no robot, because
  (calibrated) its area on the marker plane is not a centre dot's, or because fewer
  than two corner dots fit the pattern round it;
* balls (:func:`ball_rejections`): an orange blob that is not a ball, because it lies
  on a robot or is not a ball's size;
* off the field (:func:`off_field_rejections`): robots and balls outside the walls
  (calibrated) or the carpet (uncalibrated).

Robots that were found but not identified carry their reason in
:func:`undecoded_reason` (a corner missing, colours not in the ID table, a fit too
poor to trust).
"""

from __future__ import annotations

import math

import numpy as np

from vision.blobs import BlobSet
from vision.calibration import CameraCalibration
from vision.colors import COLOR_NAMES
from vision.detect import DEFAULT_PATTERN, PatternConfig
from vision.pattern import CENTER_DOT_RADIUS_M, COLORS_TO_ID
from vision.types import BallDetection, Rejection, RobotDetection

_TEAM = (COLOR_NAMES.index("blue"), COLOR_NAMES.index("yellow"))
_ORANGE = COLOR_NAMES.index("orange")


def _radius_px(area_px: float) -> float:
    return math.sqrt(max(area_px, 1.0) / math.pi)


def robot_rejections(blobs: BlobSet, robots: tuple[RobotDetection, ...],
                     calibration: CameraCalibration | None,
                     config: PatternConfig = DEFAULT_PATTERN) -> list[Rejection]:
    """Team-colour blobs with no robot of their team within a dot's radius (+ 3 px).

    ``blobs`` are those the robot stage saw (on the marker plane when calibrated).
    """
    out = []
    for i in np.flatnonzero(np.isin(blobs.color, _TEAM)).tolist():
        team = COLOR_NAMES[int(blobs.color[i])]
        x, y, r_px = float(blobs.x[i]), float(blobs.y[i]), _radius_px(float(blobs.area[i]))
        if any(d.team == team and math.hypot(d.pixel_x - x, d.pixel_y - y) <= r_px + 3.0
               for d in robots):
            continue
        reason = "fewer than 2 corner dots fit"
        if calibration is not None and blobs.m_per_px is not None:
            ratio = float(blobs.area[i] * blobs.m_per_px[i] ** 2) / (
                math.pi * CENTER_DOT_RADIUS_M ** 2)
            if not config.size_low <= ratio <= config.size_high:
                reason = f"not a centre dot's size ({ratio:.2f} of it)"
        out.append(Rejection("robot", reason, x, y, r_px, team))
    return out


def ball_rejections(blobs: BlobSet, robots: tuple[RobotDetection, ...],
                    balls: tuple[BallDetection, ...]) -> list[Rejection]:
    """Orange blobs that the ball stage did not report: on a robot or of the wrong size."""
    found = {(b.pixel_x, b.pixel_y) for b in balls}
    out = []
    for i in np.flatnonzero(blobs.color == _ORANGE).tolist():
        x, y = float(blobs.x[i]), float(blobs.y[i])
        if (x, y) in found:
            continue
        r_px = _radius_px(float(blobs.area[i]))
        on_robot = any(math.hypot(d.pixel_x - x, d.pixel_y - y) <= 3.5 * r_px for d in robots)
        out.append(Rejection("ball", "on a robot" if on_robot else "not a ball's size", x, y,
                             r_px, "orange"))
    return out


def off_field_rejections(robots: tuple[RobotDetection, ...], kept_robots:
                         tuple[RobotDetection, ...], balls: tuple[BallDetection, ...],
                         kept_balls: tuple[BallDetection, ...]) -> list[Rejection]:
    """The robots and balls of stage 5's input that it did not keep."""
    kept_r = {id(r) for r in kept_robots}
    kept_b = {id(b) for b in kept_balls}
    out = [Rejection("robot", "off the field", r.pixel_x, r.pixel_y, 8.0, r.team)
           for r in robots if id(r) not in kept_r]
    out += [Rejection("ball", "off the field", b.pixel_x, b.pixel_y, _radius_px(b.area_px),
                      "orange") for b in balls if id(b) not in kept_b]
    return out


def undecoded_reason(robot: RobotDetection) -> str | None:
    """Why a found robot has no ID (None when it has one)."""
    if robot.robot_id is not None:
        return None
    seen = sum(c is not None for c in robot.corner_colors)
    if seen == 0:
        return "corners ambiguous"
    if seen < 4:
        return f"{seen} of 4 corners"
    if robot.corner_colors not in COLORS_TO_ID:
        return "colours not in the ID table"
    return "fit residual too high"
