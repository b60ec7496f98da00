"""The simulator's camera → the vision pipeline, against truth (issue: what it must show)."""

import math

import numpy as np
import pytest

from robot_ctrl import wrap
from sim2d import Field
from sim2d.camera import BallView, CameraImperfections, CameraParams, FrameRenderer, RobotView
from tests.vision.accuracy import Accuracy
from vision.pipeline import VisionPipeline


def _grid_robots(rng, n_x=6, n_y=4, margin=0.25):
    """Robots over the whole lab floor, corners included, random IDs, teams and headings."""
    xs = np.linspace(-2.5 + margin, 2.5 - margin, n_x)
    ys = np.linspace(-1.5 + margin, 1.5 - margin, n_y)
    robots = []
    for i, x in enumerate(xs):
        for j, y in enumerate(ys):
            k = i * n_y + j
            robots.append(RobotView("blue" if k % 2 else "yellow", int(rng.integers(16)),
                                    float(x + rng.uniform(-0.03, 0.03)),
                                    float(y + rng.uniform(-0.03, 0.03)),
                                    float(rng.uniform(-math.pi, math.pi))))
    return robots


def _errors(detections, robots):
    """Signed errors (x, y in m; heading in rad) of the robots found once with the right
    team and ID within 5 cm, and how many were found."""
    dx, dy, head, found = [], [], [], 0
    for r in robots:
        match = [d for d in detections.robots
                 if d.team == r.team and d.robot_id == r.robot_id and d.x_m is not None
                 and math.hypot(d.x_m - r.x_m, d.y_m - r.y_m) < 0.05]
        if len(match) == 1:
            found += 1
            d = match[0]
            dx.append(d.x_m - r.x_m)
            dy.append(d.y_m - r.y_m)
            head.append(wrap(d.theta_rad - r.theta_rad))
    return np.array(dx), np.array(dy), np.array(head), found


def _run(params, frames=4, seed=0, undistort="points", height=0.14):
    rng = np.random.default_rng(seed)
    calib = params.calibration()
    renderer = FrameRenderer(calib, Field.lab(), imperfections=params.imperfections, seed=seed)
    pipe = VisionPipeline(calib, robot_height_m=height, undistort=undistort)
    dx, dy, head, found, total, extra = [], [], [], 0, 0, 0
    for _ in range(frames):
        robots = _grid_robots(rng)
        det = pipe.process(renderer.render(robots, [BallView(0.05, 0.02)]))
        x, y, h, f = _errors(det, robots)
        dx.append(x)
        dy.append(y)
        head.append(h)
        found += f
        total += len(robots)
        extra += len(det.robots) - f
    return Accuracy(np.concatenate(dx), np.concatenate(dy), np.concatenate(head)), \
        found / total, extra


# Limits: the spec (the claim, RMS ≤ 2 mm and 0.5°), then a regression bound and a bias
# bound near what is measured. The comments give the test's own value and, for the same
# scenario over seeds 0–9, the RMS range and the largest |mean| in x, y and heading; each
# bound clears that range with margin, while a bias of 1.5 mm or 0.4° (well inside the
# spec, which it passes) fails it.


def test_default_camera_accuracy_over_the_whole_floor():
    acc, rate, extra = _run(CameraParams())
    assert rate >= 0.995
    assert extra == 0
    acc.check(rms_mm=2.0, rms_deg=0.5)  # the spec
    # Measured (96 robots, 4 frames): 0.18 mm, 0.08° (seeds 0–9: 0.15–0.31 mm,
    # 0.06–0.22°); |mean| ≤ 0.03 mm in x and y, ≤ 0.03° in heading.
    acc.check(rms_mm=0.4, rms_deg=0.3, bias_mm=0.1, bias_deg=0.07)


def test_frame_undistortion_mode_is_also_accurate():
    acc, rate, _ = _run(CameraParams(), frames=2, undistort="frame")
    assert rate >= 0.99
    acc.check(rms_mm=3.0, rms_deg=0.7)  # the spec of this mode
    # Measured (48 robots): 0.20 mm, 0.07° (seeds 0–9: 0.18–0.26 mm, 0.07–0.19°);
    # |mean| ≤ 0.05 mm in x, 0.04 mm in y, 0.04° in heading.
    acc.check(rms_mm=0.4, rms_deg=0.3, bias_mm=0.12, bias_deg=0.1)


def test_another_camera_lens_tilt_and_shades():
    params = CameraParams(width_px=1280, height_px=720, focal_px=820.0,
                          camera_xyz_m=(-0.6, 0.2, 3.6), tilt_rad=math.radians(9.0),
                          yaw_rad=math.radians(2.0), dist_coeffs=(-0.12, 0.02, -0.001, 0.0008, 0.0),
                          imperfections=CameraImperfections(shade_jitter_dn=15.0,
                                                            color_gain_std=0.06))
    acc, rate, extra = _run(params, frames=2, seed=4)
    assert rate >= 0.99 and extra == 0
    acc.check(rms_mm=2.0, rms_deg=0.5)  # the spec
    # Measured (48 robots): 0.15 mm, 0.10° (seeds 0–9: 0.10–0.22 mm, 0.04–0.20°);
    # |mean| ≤ 0.03 mm in x, 0.02 mm in y, 0.04° in heading.
    acc.check(rms_mm=0.3, rms_deg=0.25, bias_mm=0.1, bias_deg=0.08)


def test_parallax_needs_the_robot_height():
    params = CameraParams()
    calib = params.calibration()
    renderer = FrameRenderer(calib, Field.lab(), seed=2)
    robot = RobotView("blue", 5, 2.25, 1.25, 0.4)
    frame = renderer.render([robot])
    right = VisionPipeline(calib, robot_height_m=0.14).process(frame).robots
    wrong = VisionPipeline(calib, robot_height_m=0.0).process(frame).robots
    assert len(right) == 1 and len(wrong) == 1
    assert math.hypot(right[0].x_m - 2.25, right[0].y_m - 1.25) < 0.003
    # Regression: measured 0.54 mm (renderer seeds 0–9: 0.16–0.54 mm) in the far corner.
    assert math.hypot(right[0].x_m - 2.25, right[0].y_m - 1.25) < 0.001
    assert math.hypot(wrong[0].x_m - 2.25, wrong[0].y_m - 1.25) > 0.05


def test_empty_field_reports_nothing():
    params = CameraParams()
    calib = params.calibration()
    renderer = FrameRenderer(calib, Field.lab(), seed=9)
    pipe = VisionPipeline(calib)
    for _ in range(3):
        det = pipe.process(renderer.render([]))
        assert det.robots == () and det.balls == ()


def test_ball_position():
    params = CameraParams()
    calib = params.calibration()
    renderer = FrameRenderer(calib, Field.lab(), seed=9)
    det = VisionPipeline(calib).process(renderer.render([], [BallView(1.9, -1.1)]))
    assert len(det.balls) == 1
    assert math.hypot(det.balls[0].x_m - 1.9, det.balls[0].y_m + 1.1) < 0.005
    # Regression: measured 0.19 mm (renderer seeds 0–9: up to 0.84 mm).
    assert math.hypot(det.balls[0].x_m - 1.9, det.balls[0].y_m + 1.1) < 0.0015


@pytest.mark.parametrize("team", ["blue", "yellow"])
def test_all_sixteen_ids_round_trip(team):
    params = CameraParams()
    calib = params.calibration()
    renderer = FrameRenderer(calib, Field.lab(), seed=1)
    pipe = VisionPipeline(calib)
    rng = np.random.default_rng(3)
    for _ in range(3):
        robots = [RobotView(team, k, -1.95 + 1.3 * (k % 4), -1.05 + 0.7 * (k // 4),
                            float(rng.uniform(-math.pi, math.pi))) for k in range(16)]
        det = pipe.process(renderer.render(robots))
        assert sorted(d.robot_id for d in det.robots if d.team == team) == list(range(16))
