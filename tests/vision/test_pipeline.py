"""The pipeline end to end on rendered frames, its input checks, drawing and bench
(``vision detect`` is tested in tests/experiments/test_cli_vision.py)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from robot_ctrl import wrap
from tests.vision.synth import SHADES, Palette, Scene, SynthRobot, lab_camera, render, robot_grid
from vision.bench import bench_vision
from vision.calibration import CalibrationError, CameraCalibration
from vision.color_autocal import auto_calibrate
from vision.colors import DEFAULT_PROFILE
from vision.pipeline import VisionPipeline, draw_detections

CAMERA = lab_camera()


def _errors(det, robots):
    """Position (m) and heading (rad) errors of robots found with the right team and ID."""
    pos, head = [], []
    for r in robots:
        match = [d for d in det.robots if (d.team, d.robot_id) == (r.team, r.robot_id)
                 and math.hypot(d.x_m - r.x_m, d.y_m - r.y_m) < 0.05]
        assert len(match) == 1, r
        pos.append(math.hypot(match[0].x_m - r.x_m, match[0].y_m - r.y_m))
        head.append(wrap(match[0].theta_rad - r.theta_rad))
    assert len(det.robots) == len(robots)
    return np.array(pos), np.array(head)


PALETTE = Palette()


def _run(calibration, undistort, frames, palette=PALETTE, profile=DEFAULT_PROFILE, seed=0,
         half=(2.3, 1.3), grid=(6, 4)):
    rng = np.random.default_rng(seed)
    pipe = VisionPipeline(calibration, profile, undistort=undistort)
    pos, head = [], []
    for k in range(frames):
        robots = robot_grid(rng, grid[0], grid[1], *half)
        det = pipe.process(render(calibration, Scene(robots), palette, seed=seed + k))
        p, h = _errors(det, robots)
        pos.append(p)
        head.append(h)
    return np.concatenate(pos), np.concatenate(head)


def _rms(a):
    return math.sqrt(float(np.mean(np.square(a))))


@pytest.mark.parametrize("undistort", ["points", "frame"])
def test_accuracy_over_the_whole_floor(undistort):
    """24 robots from the centre to the corners of the 5 m × 3 m floor, barrel distortion."""
    pos, head = _run(CAMERA, undistort, frames=2)
    assert _rms(pos) <= 0.002 and _rms(head) <= math.radians(0.5)
    assert pos.max() <= 0.002  # measured ≈ 0.15 mm RMS, 0.07° RMS


def test_another_resolution_lens_tilt_and_shades_with_automatic_colours():
    camera = CameraCalibration.looking_down(1280, 720, 820.0, (-0.6, 0.2, 3.6),
                                            yaw_rad=math.radians(3.0),
                                            tilt_rad=math.radians(10.0),
                                            dist_coeffs=(-0.12, 0.02, -0.001, 0.0008, 0.0))
    pos, head = _run(camera, "points", frames=2, palette=SHADES, profile=None, seed=3,
                     half=(1.9, 1.1), grid=(5, 3))
    assert _rms(pos) <= 0.002 and _rms(head) <= math.radians(0.5)


def test_parallax_needs_the_robot_height():
    robot = SynthRobot("blue", 5, 2.3, 1.35, 0.4)
    frame = render(CAMERA, Scene((robot,)), seed=2)
    (right,) = VisionPipeline(CAMERA, DEFAULT_PROFILE, robot_height_m=0.14).process(frame).robots
    (wrong,) = VisionPipeline(CAMERA, DEFAULT_PROFILE, robot_height_m=0.0).process(frame).robots
    assert math.hypot(right.x_m - 2.3, right.y_m - 1.35) < 0.002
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
    assert {b.color for b in det.blobs} == {"blue", "pink", "green", "orange"}


def test_uncalibrated_pipeline_reports_pixels_only():
    robots = (SynthRobot("blue", 3, 0.3, 0.2, 1.0), SynthRobot("yellow", 14, -0.9, -0.5, -2.0))
    frame = render(CAMERA, Scene(robots), seed=8)
    det = VisionPipeline(None).process(frame)
    assert sorted((d.team, d.robot_id) for d in det.robots) == [("blue", 3), ("yellow", 14)]
    for d in det.robots:
        r = robots[0] if d.team == "blue" else robots[1]
        px = CAMERA.project(np.array([[r.x_m, r.y_m, 0.14]]))[0]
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
    assert result["fps_points"] > result["fps_frame"] > 0 and result["ratio_to_cvtcolor"] > 1
    assert cv2.getNumThreads() == threads  # one thread only inside the benchmark
