"""Pattern matching (IDs, slots, fit) and balls, from blob sets and from rendered frames."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_ctrl import wrap
from tests.vision.accuracy import Accuracy
from tests.vision.synth import Scene, SynthRobot, lab_camera, render
from vision.blobs import BlobSet
from vision.colors import COLOR_NAMES
from vision.detect import BALL_RADIUS_M, PatternConfig, detect_balls, detect_robots
from vision.pattern import ID_TABLE, pattern_dots
from vision.pipeline import VisionPipeline

CAMERA = lab_camera()
MPP = 0.007  # m per px used to give the synthetic blobs a pixel area


def blob_set(dots: list[tuple[str, float, float, float]], rng: np.random.Generator | None = None,
             noise_m: float = 0.0) -> BlobSet:
    """Blobs on the marker plane from (colour, x_m, y_m, radius_m); pixels by projection."""
    color = np.array([COLOR_NAMES.index(c) for c, *_ in dots])
    xy = np.array([[x, y] for _, x, y, _ in dots], float)
    if rng is not None:
        xy = xy + rng.normal(0.0, noise_m, xy.shape)
    px = CAMERA.project(np.column_stack([xy, np.full(len(xy), 0.14)]))
    area = np.array([math.pi * (r / MPP) ** 2 for *_, r in dots])
    side = 2.0 * np.sqrt(area / math.pi)
    return BlobSet(color, px[:, 0], px[:, 1], area, side, side, xy[:, 0], xy[:, 1],
                   np.full(len(dots), MPP))


def robot_dots(team: str, robot_id: int, x: float, y: float, theta: float,
               hidden: tuple[int, ...] = ()) -> list[tuple[str, float, float, float]]:
    dots = pattern_dots(team, robot_id, x, y, theta)
    return [(d.color, d.x_m, d.y_m, d.radius_m) for k, d in enumerate(dots)
            if k == 0 or (k - 1) not in hidden]


def test_every_id_and_heading_from_exact_dots():
    for team in ("blue", "yellow"):
        for robot_id in ID_TABLE:
            for theta in np.linspace(-math.pi, math.pi, 13)[:-1]:
                robots = detect_robots(blob_set(robot_dots(team, robot_id, 0.3, -0.2, theta)),
                                       CAMERA)
                assert len(robots) == 1
                r = robots[0]
                assert (r.team, r.robot_id) == (team, robot_id)
                assert r.corner_colors == ID_TABLE[robot_id]
                assert math.hypot(r.x_m - 0.3, r.y_m + 0.2) < 1e-9
                assert abs(wrap(r.theta_rad - theta)) < 1e-9
                assert r.confidence == pytest.approx(1.0)


def test_noisy_dots_fit_all_five():
    """1 mm of centroid noise per dot: the fit of five dots beats the centre dot alone."""
    rng = np.random.default_rng(0)
    dx, dy, head, centre_only = [], [], [], []
    for k in range(300):
        theta = rng.uniform(-math.pi, math.pi)
        blobs = blob_set(robot_dots("blue", k % 16, 0.0, 0.0, theta), rng, 0.001)
        (r,) = detect_robots(blobs, CAMERA)
        dx.append(r.x_m)
        dy.append(r.y_m)
        head.append(wrap(r.theta_rad - theta))
        centre_only.append(math.hypot(blobs.x_m[0], blobs.y_m[0]))
    acc = Accuracy(dx, dy, head)
    assert acc.rms_mm < 0.8 * 1000.0 * np.sqrt(np.mean(np.square(centre_only)))
    assert acc.rms_deg < 1.0
    # Regression and bias (the fit of exact dots is exact, so all of it is the noise's):
    # measured 0.66 mm, 0.47° (rng seeds 0–9: 0.62–0.66 mm, 0.41–0.47°); |mean| ≤ 0.06 mm
    # in x, 0.03 mm in y, 0.044° in heading (the standard error of a mean of 300 is
    # ≈ 0.03 mm, 0.025°).
    acc.check(rms_mm=0.75, rms_deg=0.55, bias_mm=0.15, bias_deg=0.1)


@pytest.mark.parametrize("hidden", [(0,), (1,), (2,), (3,), (2, 3), (0, 1)])
def test_missing_corners_keep_team_position_and_heading(hidden):
    theta = 0.7
    blobs = blob_set(robot_dots("yellow", 6, -1.0, 0.5, theta, hidden))
    (r,) = detect_robots(blobs, CAMERA)
    assert r.team == "yellow" and r.robot_id is None
    assert r.corner_colors == tuple(None if k in hidden else ID_TABLE[6][k] for k in range(4))
    assert math.hypot(r.x_m + 1.0, r.y_m - 0.5) < 1e-9
    assert abs(wrap(r.theta_rad - theta)) < 1e-9
    assert r.confidence == pytest.approx((4 - len(hidden)) / 4)


@pytest.mark.parametrize("hidden", [(0, 3), (1, 2), (1, 3), (0, 2)])
def test_two_diagonal_or_side_corners_give_position_but_no_heading(hidden):
    """Such a pair matches two slot assignments 90° / 155° apart: heading unknown."""
    (r,) = detect_robots(blob_set(robot_dots("blue", 6, 0.4, 0.1, -1.2, hidden)), CAMERA)
    assert r.team == "blue" and r.robot_id is None and r.theta_rad is None
    assert r.corner_colors == (None, None, None, None)
    assert math.hypot(r.x_m - 0.4, r.y_m - 0.1) < 1e-9


def test_a_lone_team_blob_or_one_corner_is_not_a_robot():
    assert detect_robots(blob_set([("blue", 0.0, 0.0, 0.025)]), CAMERA) == ()
    assert detect_robots(blob_set(robot_dots("blue", 1, 0.0, 0.0, 0.0, (0, 1, 2))),
                         CAMERA) == ()
    # pink and green dots scattered around but not on the corner ring
    stray = [("blue", 0.0, 0.0, 0.025), ("pink", 0.2, 0.0, 0.02), ("green", 0.0, 0.03, 0.02)]
    assert detect_robots(blob_set(stray), CAMERA) == ()


def test_a_stray_dot_near_a_robot_does_not_change_it():
    dots = [*robot_dots("blue", 13, 0.5, 0.5, -2.0), ("green", 0.5 + 0.066, 0.5, 0.02)]
    (r,) = detect_robots(blob_set(dots), CAMERA)
    assert r.robot_id == 13 and abs(wrap(r.theta_rad + 2.0)) < 1e-9


def test_neighbouring_robots_keep_their_own_corners():
    dots = robot_dots("blue", 2, 0.0, 0.0, 0.3) + robot_dots("yellow", 7, 0.185, 0.0, 2.9)
    robots = sorted(detect_robots(blob_set(dots), CAMERA), key=lambda r: r.x_m)
    assert [(r.team, r.robot_id) for r in robots] == [("blue", 2), ("yellow", 7)]


def test_wrong_size_dots_are_ignored():
    dots = [(c, x, y, 3.0 * r) for c, x, y, r in robot_dots("blue", 4, 0.0, 0.0, 0.0)]
    assert detect_robots(blob_set(dots), CAMERA) == ()


def test_uncalibrated_detection_in_pixels():
    """Without a calibration: image coordinates (y down), scale from the centre dot."""
    s = 0.3 / 0.025 * 25.0  # px per m: a centre dot of radius 7.5 px
    for robot_id in (0, 5, 11):
        theta = 0.4 * robot_id
        dots = pattern_dots("blue", robot_id, 0.0, 0.0, theta)
        color = np.array([COLOR_NAMES.index(d.color) for d in dots])
        x = 500.0 + s * np.array([d.x_m for d in dots])
        y = 300.0 - s * np.array([d.y_m for d in dots])
        area = np.array([math.pi * (s * d.radius_m) ** 2 for d in dots])
        side = 2.0 * np.sqrt(area / math.pi)
        (r,) = detect_robots(BlobSet(color, x, y, area, side, side))
        assert (r.team, r.robot_id) == ("blue", robot_id)
        assert (r.pixel_x, r.pixel_y) == (500.0, 300.0)
        assert r.x_m is None and r.theta_rad is None


def test_calibrated_detection_needs_plane_coordinates():
    blobs = blob_set(robot_dots("blue", 1, 0.0, 0.0, 0.0))
    bare = BlobSet(blobs.color, blobs.x, blobs.y, blobs.area, blobs.width, blobs.height)
    with pytest.raises(ValueError, match="marker plane"):
        detect_robots(bare, CAMERA)


def test_balls_by_size_and_not_on_robots():
    ball_r_px = BALL_RADIUS_M / MPP * (4.0 - 0.14) / (4.0 - BALL_RADIUS_M)
    dots = robot_dots("blue", 3, 0.0, 0.0, 0.0)
    blobs = blob_set([*dots, ("orange", 1.0, 0.5, ball_r_px * MPP),
                      ("orange", -1.0, 0.5, 4.0 * ball_r_px * MPP),
                      ("orange", 0.02, 0.0, ball_r_px * MPP)])
    # x_m of the orange blobs must be where the ball-plane ray meets the marker plane
    robots = detect_robots(blobs, CAMERA)
    balls = detect_balls(blobs, robots, CAMERA)
    assert len(balls) == 1
    expected = CAMERA.pixels_to_plane(np.array([[blobs.x[-3], blobs.y[-3]]]), BALL_RADIUS_M)[0]
    assert (balls[0].x_m, balls[0].y_m) == pytest.approx(tuple(expected))
    assert 0.5 < balls[0].confidence <= 1.0


def test_pattern_config_is_used():
    dots = robot_dots("blue", 9, 0.0, 0.0, 1.0)
    dots[1] = (dots[1][0], dots[1][1] + 0.012, dots[1][2], dots[1][3])  # 12 mm off
    (r,) = detect_robots(blob_set(dots), CAMERA)
    assert r.robot_id == 9
    assert r.theta_rad is not None
    (strict,) = detect_robots(blob_set(dots), CAMERA, config=PatternConfig(id_max_rms_m=0.002))
    assert strict.robot_id is None and strict.x_m == r.x_m and strict.theta_rad is not None
    (guess,) = detect_robots(blob_set(dots), CAMERA,
                             config=PatternConfig(heading_max_rms_m=0.002))
    assert guess.theta_rad is None and guess.robot_id == 9


@pytest.mark.parametrize("team", ["blue", "yellow"])
def test_all_sixteen_ids_round_trip_in_rendered_frames(team):
    """16 robots of one team, many headings, over the distorted lab image."""
    rng = np.random.default_rng(11 if team == "blue" else 12)
    pipe = VisionPipeline(CAMERA)
    dx, dy, head = [], [], []
    for frame_no in range(3):
        robots = tuple(SynthRobot(team, k, -1.95 + 1.3 * (k % 4), -1.05 + 0.7 * (k // 4),
                                  float(rng.uniform(-math.pi, math.pi))) for k in range(16))
        det = pipe.process(render(CAMERA, Scene(robots), seed=frame_no))
        assert sorted(d.robot_id for d in det.robots if d.team == team) == list(range(16))
        assert len(det.robots) == 16
        for r in robots:
            (d,) = [d for d in det.robots if d.robot_id == r.robot_id]
            assert math.hypot(d.x_m - r.x_m, d.y_m - r.y_m) < 0.003
            assert abs(wrap(d.theta_rad - r.theta_rad)) < math.radians(1.0)
            dx.append(d.x_m - r.x_m)
            dy.append(d.y_m - r.y_m)
            head.append(wrap(d.theta_rad - r.theta_rad))
    # Regression and bias (48 robots): measured 0.11 mm, 0.06° for both teams (other
    # headings and noise, 10 seeds: 0.09–0.12 mm, 0.05–0.07°); |mean| ≤ 0.02 mm in x,
    # 0.06 mm in y, 0.025° in heading.
    Accuracy(dx, dy, head).check(rms_mm=0.2, rms_deg=0.12, bias_mm=0.12, bias_deg=0.05)
