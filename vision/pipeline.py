"""The detection pipeline: one ordered list of stages (SSL-Vision's stack, STYLE.md).

    frame (BGR, as captured)
      0. undistort the frame            optional, undistort="frame"     cv2.remap
      1. classify colours               vision.colors.classify          ColorMasks
      2. blobs                          vision.blobs.find_blobs         BlobSet (sub-pixel)
         → marker plane                 vision.blobs.to_plane           x_m, y_m (calibrated)
      3. robots                         vision.detect.detect_robots     RobotDetection
      4. balls                          vision.detect.detect_balls      BallDetection
      5. off the field                  vision.detect.reject_off_field  (counted, left out)
      → FrameDetections

Stage 5 keeps what lies on the field: with a calibration, inside the walls of the
field the calibration names (else the pipeline's ``field``, else
:data:`vision.detect.DEFAULT_FIELD`); without one, on the carpet found in the
image (:func:`vision.detect.find_carpet`). ``FrameDetections.rejected_robots``
and ``rejected_balls`` count what it left out.

Distortion is handled in one of two ways. ``undistort="points"`` (default):
blobs are found in the captured image and only their centroids are undistorted
when they are back-projected (exact and cheap). ``undistort="frame"``: the whole
frame is remapped first (what the paper did), blobs are found in the
undistorted image and back-projected without distortion. Either way every
reported pixel coordinate is one of the captured (distorted) image.

What each stage left out, and why, is reported when asked
(``process(..., rejected=[])``, :mod:`vision.rejects`). Drawing (:mod:`vision.draw`) is
separate and never feeds back into processing.
"""

from __future__ import annotations

import math
from dataclasses import replace

import cv2
import numpy as np

from vision.blobs import BlobSet, SizeFilter, find_blobs, to_plane
from vision.calibration import MAX_IMAGE_SIDE_PX, CalibrationError, CameraCalibration
from vision.color_autocal import auto_calibrate
from vision.colors import ColorProfile, check_bgr, classify
from vision.detect import (
    DEFAULT_FIELD,
    DEFAULT_PATTERN,
    PatternConfig,
    detect_balls,
    detect_robots,
    find_carpet,
    reject_off_field,
)
from vision.errors import FrameError
from vision.field import Field
from vision.pattern import CENTER_DOT_RADIUS_M, CORNER_DOT_RADIUS_M
from vision.rejects import ball_rejections, off_field_rejections, robot_rejections
from vision.types import BallDetection, FrameDetections, Rejection, RobotDetection

UNDISTORT_MODES = ("points", "frame")


def _size_filter(calibration: CameraCalibration, robot_height_m: float) -> SizeFilter:
    """Blob areas to accept: from the dot sizes seen across the image (5 × 5 grid)."""
    w, h = calibration.size
    grid = np.array([[x, y] for x in np.linspace(0, w - 1, 5) for y in np.linspace(0, h - 1, 5)])
    on_plane = calibration.pixels_to_plane(grid, robot_height_m)
    ok = np.all(np.isfinite(on_plane), axis=1)
    mpp = np.array([calibration.meters_per_pixel(x, y, robot_height_m) for x, y in on_plane[ok]])
    mpp = mpp[np.isfinite(mpp) & (mpp > 0)]
    if len(mpp) == 0:
        return SizeFilter.for_image(w, h)
    return SizeFilter.for_dot_diameter(2.0 * CORNER_DOT_RADIUS_M / float(mpp.max()),
                                       2.0 * CENTER_DOT_RADIUS_M / float(mpp.min()))


class VisionPipeline:
    """Detection of robots and balls in overhead frames (stages in the module docstring).

    Args:
        calibration: the camera; None detects in pixels only (no x_m, y_m, theta).
        profile: colour thresholds; None calibrates them automatically from the
            first frame processed (:func:`vision.color_autocal.auto_calibrate`).
        robot_height_m: height of the marker plane (robot tops) above the floor, m.
        undistort: "points" (undistort blob centroids) or "frame" (remap the frame).
        pattern: tolerances of the pattern match.
        field: the field whose walls bound calibrated detections when the calibration
            names none (default :data:`vision.detect.DEFAULT_FIELD`); unused without a
            calibration (the carpet in the image bounds them then).

    Raises:
        ValueError: a bad argument; vision.calibration.CalibrationError when the
            calibration puts the camera at or below the marker plane.
    """

    def __init__(self, calibration: CameraCalibration | None,
                 profile: ColorProfile | None = None, robot_height_m: float = 0.14,
                 undistort: str = "points", pattern: PatternConfig = DEFAULT_PATTERN,
                 field: Field | None = None):
        if undistort not in UNDISTORT_MODES:
            raise ValueError(f"undistort: must be one of {UNDISTORT_MODES}, got {undistort!r}")
        if undistort == "frame" and calibration is None:
            raise ValueError("undistort='frame' needs a calibration")
        if not (math.isfinite(robot_height_m) and robot_height_m >= 0.0):
            raise ValueError(f"robot_height_m: must be finite and ≥ 0, got {robot_height_m!r}")
        if calibration is not None and not robot_height_m < calibration.camera_center_m[2]:
            raise CalibrationError(f"robot_height_m {robot_height_m} is not below the camera "
                                   f"({calibration.camera_center_m[2]:.3f} m)")
        self.calibration = calibration
        self.profile = profile
        self.robot_height_m = float(robot_height_m)
        self.undistort = undistort
        self.pattern = pattern
        self.field: Field | None = None
        if calibration is not None:
            self.field = calibration.field or field or DEFAULT_FIELD
        self._maps = None
        if undistort == "frame":
            assert calibration is not None
            self._maps = cv2.convertMaps(*calibration.undistort_maps(), cv2.CV_16SC2)
        self._size = (_size_filter(calibration, self.robot_height_m)
                      if calibration is not None else None)

    def process(self, frame_bgr: np.ndarray, frame_index: int = 0, t_s: float = 0.0, *,
                rejected: list[Rejection] | None = None) -> FrameDetections:
        """Detections in one frame (BGR uint8, the calibration's size).

        When ``rejected`` is a list, what each stage left out is appended to it, with
        the reason (:mod:`vision.rejects`); the detections are the same either way.

        Raises:
            vision.errors.FrameError: not an H × W × 3 uint8 image of at least 2 × 2 px.
            vision.calibration.CalibrationError: a frame of another size than the
                calibration's.
        """
        check_frame(frame_bgr)
        height, width = frame_bgr.shape[:2]
        cal = self.calibration
        if cal is not None:
            cal.with_size_check(width, height)
        if self.profile is None:
            self.profile = auto_calibrate(frame_bgr)
        size = self._size or SizeFilter.for_image(width, height)
        h = self.robot_height_m

        image = self._undistorted(frame_bgr)                        # 0. undistort (optional)
        masks = classify(image, self.profile)                       # 1. colours
        blobs = self._on_marker_plane(find_blobs(image, masks, size, rejected))  # 2. blobs
        robots = detect_robots(blobs, cal, h, self.pattern)         # 3. robots
        balls = detect_balls(blobs, robots, cal, h, self.pattern)   # 4. balls
        on_field = self._on_field(image, robots, balls)             # 5. off the field
        if rejected is not None:
            rejected.extend(self._rejections(blobs, robots, balls, on_field))
        robots_in, balls_in, off_robots, off_balls = on_field
        return FrameDetections(int(frame_index), float(t_s), robots_in, balls_in,
                               blobs.to_blobs(), off_robots, off_balls)

    def _rejections(self, blobs: BlobSet, robots: tuple[RobotDetection, ...],
                    balls: tuple[BallDetection, ...], on_field: tuple[
                        tuple[RobotDetection, ...], tuple[BallDetection, ...], int, int]
                    ) -> list[Rejection]:
        """What stages 3–5 left out (:mod:`vision.rejects`)."""
        return (robot_rejections(blobs, robots, self.calibration, self.pattern)
                + ball_rejections(blobs, robots, balls)
                + off_field_rejections(robots, on_field[0], balls, on_field[1]))

    def _on_field(self, image: np.ndarray, robots: tuple[RobotDetection, ...],
                  balls: tuple[BallDetection, ...]) -> tuple[
            tuple[RobotDetection, ...], tuple[BallDetection, ...], int, int]:
        """Stage 5: the robots and balls on the field and the counts of those off it."""
        if self.calibration is not None:
            return reject_off_field(robots, balls, field=self.field)
        if not robots and not balls:
            return robots, balls, 0, 0
        carpet = find_carpet(image)
        return reject_off_field(robots, balls, carpet=carpet,
                                image_size=(image.shape[1], image.shape[0]))

    def _undistorted(self, frame_bgr: np.ndarray) -> np.ndarray:
        """The frame remapped onto the undistorted image (undistort="frame"), else itself."""
        if self._maps is None:
            return frame_bgr
        return cv2.remap(frame_bgr, self._maps[0], self._maps[1], cv2.INTER_LINEAR)

    def _on_marker_plane(self, blobs: BlobSet) -> BlobSet:
        """Blobs back-projected onto the marker plane (pixels of the captured image);
        unchanged without a calibration."""
        cal = self.calibration
        if cal is None:
            return blobs
        if self._maps is None:
            return to_plane(blobs, cal, self.robot_height_m, distorted=True)
        blobs = to_plane(blobs, cal, self.robot_height_m, distorted=False)
        if len(blobs) == 0:
            return blobs
        assert blobs.x_m is not None and blobs.y_m is not None
        px = cal.project(np.column_stack([blobs.x_m, blobs.y_m,
                                          np.full(len(blobs), self.robot_height_m)]))
        return replace(blobs, x=px[:, 0], y=px[:, 1])


def check_frame(frame_bgr: np.ndarray) -> None:
    """FrameError unless ``frame_bgr`` is an H × W × 3 uint8 array of at least 2 × 2 px
    and at most :data:`vision.calibration.MAX_IMAGE_SIDE_PX` a side."""
    try:
        check_bgr(frame_bgr)
    except ValueError as exc:
        raise FrameError(str(exc)) from None
    if max(frame_bgr.shape[:2]) > MAX_IMAGE_SIDE_PX:
        raise FrameError(f"frame: image too large ({frame_bgr.shape[1]}×{frame_bgr.shape[0]}; "
                         f"at most {MAX_IMAGE_SIDE_PX} px a side)")


def draw_detections(frame_bgr: np.ndarray, detections: FrameDetections,
                    calibration: CameraCalibration | None = None,
                    robot_height_m: float = 0.14) -> np.ndarray:
    """A copy of the frame with blobs, robots and balls drawn on it
    (:func:`vision.draw.draw_overlay` without rejections)."""
    from vision.draw import draw_overlay

    return draw_overlay(frame_bgr, detections, (), calibration, robot_height_m)
