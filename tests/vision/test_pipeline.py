"""The pipeline end to end on rendered frames, its input checks, drawing and bench
(``vision detect`` is tested in tests/experiments/test_cli_vision.py)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from robot_ctrl import wrap
from tests.vision.accuracy import Accuracy
from tests.vision.synth import SHADES, Palette, Scene, SynthRobot, lab_camera, render, robot_grid
from vision.bench import bench_vision
from vision.calibration import CalibrationError, CameraCalibration
from vision.color_autocal import auto_calibrate
from vision.colors import DEFAULT_PROFILE
from vision.pipeline import VisionPipeline, draw_detections

CAMERA = lab_camera()


def _errors(det, robots):
    """Signed errors (x, y in m; heading in rad) of robots found with the right team and ID."""
    dx, dy, head = [], [], []
    for r in robots:
        match = [d for d in det.robots if (d.team, d.robot_id) == (r.team, r.robot_id)
                 and math.hypot(d.x_m - r.x_m, d.y_m - r.y_m) < 0.05]
        assert len(match) == 1, r
        dx.append(match[0].x_m - r.x_m)
        dy.append(match[0].y_m - r.y_m)
        head.append(wrap(match[0].theta_rad - r.theta_rad))
    assert len(det.robots) == len(robots)
    return dx, dy, head


PALETTE = Palette()


def _run(calibration, undistort, frames, palette=PALETTE, profile=DEFAULT_PROFILE, seed=0,
         half=(2.3, 1.3), grid=(6, 4)):
    """The accuracy over ``frames`` frames of a grid of robots, and the largest position
    error, m."""
    rng = np.random.default_rng(seed)
    pipe = VisionPipeline(calibration, profile, undistort=undistort)
    dx, dy, head = [], [], []
    for k in range(frames):
        robots = robot_grid(rng, grid[0], grid[1], *half)
        det = pipe.process(render(calibration, Scene(robots), palette, seed=seed + k))
        x, y, h = _errors(det, robots)
        dx += x
        dy += y
        head += h
    return Accuracy(dx, dy, head), float(np.max(np.hypot(dx, dy)))


# Limits: the spec (the claim: RMS ≤ 2 mm and 0.5°, every robot within 2 mm), then a
# regression bound and a bias bound near what is measured (as in test_end_to_end.py: the
# comments give the test's own value and, over seeds 0–9, the RMS range and the largest
# |mean| in x, y and heading; a bias of 1.5 mm or 0.4° fails them).


@pytest.mark.parametrize("undistort", ["points", "frame"])
def test_accuracy_over_the_whole_floor(undistort):
    """24 robots from the centre to the corners of the 5 m × 3 m floor, barrel distortion."""
    acc, worst = _run(CAMERA, undistort, frames=2)
    acc.check(rms_mm=2.0, rms_deg=0.5)  # the spec
    assert worst <= 0.002
    # Measured (48 robots), points: 0.13 mm, 0.07° (seeds 0–9: 0.13–0.18 mm, 0.05–0.09°;
    # |mean| ≤ 0.04 mm in x, 0.08 mm in y, 0.03°); frame: 0.14 mm, 0.09° (0.13–0.19 mm,
    # 0.07–0.15°; |mean| ≤ 0.04 mm in x, 0.09 mm in y, 0.03°).
    acc.check(rms_mm=0.28, rms_deg=0.2, bias_mm=0.15, bias_deg=0.06)


def test_another_resolution_lens_tilt_and_shades_with_automatic_colours():
    camera = CameraCalibration.looking_down(1280, 720, 820.0, (-0.6, 0.2, 3.6),
                                            yaw_rad=math.radians(3.0),
                                            tilt_rad=math.radians(10.0),
                                            dist_coeffs=(-0.12, 0.02, -0.001, 0.0008, 0.0))
    acc, _ = _run(camera, "points", frames=2, palette=SHADES, profile=None, seed=3,
                  half=(1.9, 1.1), grid=(5, 3))
    acc.check(rms_mm=2.0, rms_deg=0.5)  # the spec
    # Measured (30 robots): 0.085 mm, 0.035° (seeds 0–9: 0.064–0.094 mm, 0.029–0.049°;
    # |mean| ≤ 0.04 mm in x, 0.05 mm in y, 0.015°).
    acc.check(rms_mm=0.16, rms_deg=0.08, bias_mm=0.1, bias_deg=0.04)


def test_parallax_needs_the_robot_height():
    robot = SynthRobot("blue", 5, 2.3, 1.35, 0.4)
    frame = render(CAMERA, Scene((robot,)), seed=2)
    (right,) = VisionPipeline(CAMERA, DEFAULT_PROFILE, robot_height_m=0.14).process(frame).robots
    (wrong,) = VisionPipeline(CAMERA, DEFAULT_PROFILE, robot_height_m=0.0).process(frame).robots
    assert math.hypot(right.x_m - 2.3, right.y_m - 1.35) < 0.002
    # Regression: measured 0.13 mm (render seeds 0–9: 0.10–0.17 mm).
    assert math.hypot(right.x_m - 2.3, right.y_m - 1.35) < 0.0004
    assert math.hypot(wrong.x_m - 2.3, wrong.y_m - 1.35) > 0.08  # 2.7 m off-axis × 0.14 / 4


def test_a_hidden_corner_gives_team_and_position_but_no_id():
    robots = (SynthRobot("yellow", 7, 1.0, -0.6, 2.2, hidden=(2,)),
              SynthRobot("blue", 10, -1.5, 0.9, -0.3))
    det = VisionPipeline(CAMERA).process(render(CAMERA, Scene(robots), seed=5))
    found = {d.team: d for d in det.robots}
    assert len(det.robots) == 2
    y = found["yellow"]
    assert y.robot_id is None and y.corner_colors[2] is None
    assert math.hypot(y.x_m - 1.0, y.y_m + 0.6) < 0.003
    assert abs(wrap(y.theta_rad - 2.2)) < math.radians(1.0)
    # Regression: measured 0.10 mm, −0.09° (render seeds 0–9: 0.08–0.15 mm, −0.13…−0.03°).
    assert math.hypot(y.x_m - 1.0, y.y_m + 0.6) < 0.0004
    assert abs(wrap(y.theta_rad - 2.2)) < math.radians(0.25)
    assert found["blue"].robot_id == 10


def test_empty_field_reports_nothing():
    pipe = VisionPipeline(CAMERA)  # colours calibrated from an empty field
    for seed in range(2):
        det = pipe.process(render(CAMERA, Scene(), seed=seed))
        assert det.robots == () and det.balls == ()


def test_ball_position_and_frame_fields():
    robots = (SynthRobot("blue", 1, 0.0, 0.0, 0.0),)
    frame = render(CAMERA, Scene(robots, ((1.9, -1.1), (-0.8, 0.7))), seed=6)
    det = VisionPipeline(CAMERA).process(frame, frame_index=42, t_s=0.7)
    assert (det.frame_index, det.t_s) == (42, 0.7)
    assert len(det.balls) == 2
    for bx, by in ((1.9, -1.1), (-0.8, 0.7)):
        assert min(math.hypot(b.x_m - bx, b.y_m - by) for b in det.balls) < 0.005
        # Regression: measured 0.31 and 0.13 mm (render seeds 0–9: up to 0.32 mm).
        assert min(math.hypot(b.x_m - bx, b.y_m - by) for b in det.balls) < 0.0006
    assert {b.color for b in det.blobs} == {"blue", "pink", "green", "orange"}


def test_uncalibrated_pipeline_reports_pixels_only():
    robots = (SynthRobot("blue", 3, 0.3, 0.2, 1.0), SynthRobot("yellow", 14, -0.9, -0.5, -2.0))
    frame = render(CAMERA, Scene(robots), seed=8)
    det = VisionPipeline(None).process(frame)
    assert sorted((d.team, d.robot_id) for d in det.robots) == [("blue", 3), ("yellow", 14)]
    for d in det.robots:
        r = robots[0] if d.team == "blue" else robots[1]
        px = CAMERA.project(np.array([[r.x_m, r.y_m, 0.14]]))[0]
        # Measured 0.02 and 0.07 px (render seeds 0–9: up to 0.08 px).
        assert math.hypot(d.pixel_x - px[0], d.pixel_y - px[1]) < 0.2
        assert d.x_m is None and d.theta_rad is None


def test_bad_input_is_refused():
    pipe = VisionPipeline(CAMERA, DEFAULT_PROFILE)
    with pytest.raises(CalibrationError, match=r"640×480.*780×580"):
        pipe.process(np.zeros((480, 640, 3), np.uint8))
    for bad in (np.zeros((580, 780), np.uint8), np.zeros((580, 780, 3), np.float64),
                np.zeros((580, 780, 4), np.uint8), "frame.png"):
        with pytest.raises(ValueError, match="frame"):
            pipe.process(bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="undistort"):
        VisionPipeline(CAMERA, undistort="lens")
    with pytest.raises(ValueError, match="calibration"):
        VisionPipeline(None, undistort="frame")
    with pytest.raises(ValueError, match="robot_height_m"):
        VisionPipeline(CAMERA, robot_height_m=5.0)


def test_drawing_does_not_touch_the_frame_or_the_result():
    robots = (SynthRobot("blue", 3, 0.3, 0.2, 1.0),)
    frame = render(CAMERA, Scene(robots, ((1.0, 1.0),)), seed=9)
    before = frame.copy()
    pipe = VisionPipeline(CAMERA, DEFAULT_PROFILE)
    det = pipe.process(frame)
    out = draw_detections(frame, det, CAMERA)
    assert np.array_equal(frame, before) and out.shape == frame.shape
    assert not np.array_equal(out, frame)
    assert pipe.process(frame) == det


def test_bench_reports_rates():
    robots = robot_grid(np.random.default_rng(1), 4, 3, 2.0, 1.1)
    frames = [render(CAMERA, Scene(robots, ((0.3, 0.2),)), seed=1)]
    threads = cv2.getNumThreads()
    result = bench_vision(frames, CAMERA, auto_calibrate(frames[0]), repeats=1,
                          min_seconds=0.02)
    assert set(result) == {"fps_points", "fps_frame", "ratio_to_cvtcolor"}
    # What the bench reports, not how fast: rates are finite and positive (their order is
    # a measurement, BENCHMARKS.md, not something a test can hold on a shared machine).
    assert all(isinstance(v, float) and math.isfinite(v) and v > 0 for v in result.values())
    assert cv2.getNumThreads() == threads  # one thread only inside the benchmark
