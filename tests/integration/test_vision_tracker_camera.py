"""Rendered frames (the simulated camera) → VisionPipeline → tracker."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from robot_ctrl.angles import wrap
from tests.vision.accuracy import Accuracy
from tests.vision.test_tracker import PERIOD_S, only
from vision.tracker import (
    RobotTracker,
)


def test_pipeline_and_tracker_keep_a_robot_whose_dot_is_covered():
    """Rendered frames → VisionPipeline → tracker; a hand covers one corner dot mid-run."""
    pipeline_module = pytest.importorskip("vision.pipeline", reason="VisionPipeline not written")
    camera = pytest.importorskip("sim2d.camera", reason="the simulated camera is not there")
    from sim2d import Field
    from vision.calibration import CameraCalibration
    from vision.pattern import CORNER_DOT_RADIUS_M, pattern_dots

    calib = CameraCalibration.looking_down(780, 580, 560.0, (0.0, 0.0, 4.0),
                                           dist_coeffs=(-0.22, 0.06, 0.0005, -0.0003, 0.0))
    renderer = camera.FrameRenderer(calib, Field.lab(), seed=6)
    pipeline = pipeline_module.VisionPipeline(calib)
    tracker = RobotTracker()
    top_bgr = camera.MarkerColors().robot_top
    errors = ([], [], [])
    for k in range(16):
        t = k * PERIOD_S
        x, y, th = 0.8 + 0.5 * t, -0.4, 1.0 + 1.5 * t
        image = renderer.render([camera.RobotView("yellow", 6, x, y, th)])
        if k >= 8:  # cover the back-left dot
            dot = pattern_dots("yellow", 6, x, y, th)[3]
            (u, v), = calib.project(np.array([[dot.x_m, dot.y_m, 0.14]]))
            r_px = CORNER_DOT_RADIUS_M / calib.meters_per_pixel(dot.x_m, dot.y_m, 0.14) + 1.5
            cv2.circle(image, (round(u), round(v)), round(r_px), top_bgr, -1)
        detections = pipeline.process(image, frame_index=k, t_s=t)
        if k >= 8:
            assert [d.robot_id for d in detections.robots] == [None]
        r = only(tracker.update(detections), "yellow", 6)
        assert r.frames_missed == 0
        assert math.hypot(r.x_m - x, r.y_m - y) < 0.005
        assert abs(math.degrees(wrap(r.theta_rad - th))) < 1.5
        for e, v in zip(errors, (r.x_m - x, r.y_m - y, wrap(r.theta_rad - th)), strict=True):
            e.append(v)
    # Regression and bias (16 frames of one robot, so the mean is that robot's error):
    # measured 0.24 mm, 0.064°, mean x −0.03 mm, y −0.21 mm, heading 0.000° (renderer seeds
    # 0–9: 0.10–0.27 mm, 0.04–0.10°; |mean| ≤ 0.07 mm in x, 0.24 mm in y, 0.05°).
    Accuracy(*errors).check(rms_mm=0.45, rms_deg=0.2, bias_mm=0.4, bias_deg=0.12)
