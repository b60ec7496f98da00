"""Calibration from rendered checkerboards and known field points."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from tests.vision.boards import board_to_camera_pose, camera_rays, render_board
from vision.calibration import CameraCalibration
from vision.camera_fit import (
    board_points_m,
    build_calibration,
    calibrate_intrinsics,
    detect_board,
    solve_extrinsics,
    solve_extrinsics_from_board,
)

BOARD = (9, 6)
SQUARE_M = 0.03
SUPERSAMPLE = 3

# The simulated camera of DESIGN.md §4: 780 × 580, 4 m above a tilted lab floor, barrel lens.
TRUTH = CameraCalibration.looking_down(
    780, 580, 560.0, (0.1, -0.2, 4.0), yaw_rad=0.03, tilt_rad=0.05,
    dist_coeffs=(-0.22, 0.06, 0.0008, -0.0005, -0.005), principal_offset_px=(6.0, -4.0))


@pytest.fixture(scope="module")
def rays():
    return camera_rays(TRUTH, SUPERSAMPLE)


def _board_views(rays, rng):
    """Ten views: frontal, turned, and tilted towards each image corner."""
    poses = [(0.55, 0.0, 0.0, 0.0, (0.0, 0.0)), (0.5, 0.2, -0.2, 1.57, (0.0, 0.0))]
    for sx in (-1, 1):
        for sy in (-1, 1):
            poses.append((0.6, 0.45 * sy, -0.45 * sx, 0.15 * sx * sy, (0.2 * sx, 0.14 * sy)))
            poses.append((0.75, -0.3 * sy, 0.3 * sx, 0.4, (0.3 * sx, 0.2 * sy)))
    views = []
    for distance, roll, pitch, yaw, offset in poses:
        rvec, tvec = board_to_camera_pose(distance, roll, pitch, yaw, offset, BOARD, SQUARE_M)
        views.append(render_board(TRUTH, rays, SUPERSAMPLE, BOARD, SQUARE_M, rvec, tvec, rng))
    return poses, views


def test_rendered_corners_are_where_the_camera_model_puts_them(rays):
    """The renderer itself: detected corners within 0.3 px of the model's projection."""
    rvec, tvec = board_to_camera_pose(0.6, 0.3, -0.3, 0.2, (0.15, 0.1), BOARD, SQUARE_M)
    image = render_board(TRUTH, rays, SUPERSAMPLE, BOARD, SQUARE_M, rvec, tvec,
                         np.random.default_rng(0))
    corners = detect_board(image, BOARD)
    assert corners is not None and corners.shape == (54, 2)
    expected, _ = cv2.projectPoints(board_points_m(BOARD, SQUARE_M), rvec, tvec, TRUTH.K,
                                    TRUTH.dist)
    expected = expected.reshape(-1, 2)
    err = min(np.linalg.norm(corners - expected, axis=1).max(),
              np.linalg.norm(corners[::-1] - expected, axis=1).max())
    assert err < 0.3


def test_intrinsics_from_ten_rendered_views(rays):
    _, views = _board_views(rays, np.random.default_rng(1))
    camera_matrix, dist, rms = calibrate_intrinsics(views, BOARD, SQUARE_M)
    assert rms < 0.3
    k = TRUTH.K
    assert camera_matrix[0, 0] == pytest.approx(k[0, 0], rel=0.005)
    assert camera_matrix[1, 1] == pytest.approx(k[1, 1], rel=0.005)
    assert camera_matrix[0, 2] == pytest.approx(k[0, 2], abs=3.0)
    assert camera_matrix[1, 2] == pytest.approx(k[1, 2], abs=3.0)
    assert dist.shape == (5,)
    assert dist[0] == pytest.approx(-0.22, abs=0.02)
    assert dist[2] == pytest.approx(0.0008, abs=0.001)
    assert dist[3] == pytest.approx(-0.0005, abs=0.001)
    # The lens as a whole: over the part of the image the views cover, the estimated
    # and true models map pixels to rays that agree up to a homography (a tiny
    # rotation of the camera frame traded against the principal point) within a
    # fraction of a pixel.
    grid = np.stack(np.meshgrid(np.linspace(90, 690, 13), np.linspace(65, 515, 10)),
                    axis=-1).reshape(-1, 1, 2)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12)
    true_rays = cv2.undistortPoints(grid, k, TRUTH.dist, None, None, None, criteria)
    est_rays = cv2.undistortPoints(grid, camera_matrix, dist, None, None, None, criteria)
    h, _ = cv2.findHomography(est_rays, true_rays, 0)
    mapped = cv2.perspectiveTransform(est_rays, h)
    assert np.abs(mapped - true_rays).max() * k[0, 0] < 0.5


def test_too_few_views_or_mixed_sizes_are_errors(rays):
    _, views = _board_views(rays, np.random.default_rng(2))
    with pytest.raises(ValueError, match="at least 3"):
        calibrate_intrinsics(views[:2], BOARD, SQUARE_M)
    blank = np.zeros_like(views[0])
    with pytest.raises(ValueError, match="found in 2 of 4"):
        calibrate_intrinsics([views[0], blank, views[1], blank], BOARD, SQUARE_M)
    with pytest.raises(ValueError, match="one size"):
        calibrate_intrinsics([views[0], views[1][:-2]], BOARD, SQUARE_M)


def _field_points():
    """Field features on the floor (z = 0) and one at robot height, world frame, m."""
    return np.array([[-2.0, -1.2, 0.0], [2.2, -1.3, 0.0], [2.1, 1.25, 0.0], [-2.2, 1.3, 0.0],
                     [0.0, 0.0, 0.0], [1.0, 0.5, 0.14], [-1.1, 0.4, 0.0], [0.6, -0.9, 0.0]])


@pytest.mark.parametrize("n_points", [4, 5, 8])
def test_solve_pnp_recovers_the_camera_pose_to_a_millimetre(n_points):
    world = _field_points()[:n_points] if n_points != 5 else _field_points()[[0, 1, 2, 3, 5]]
    pixels = TRUTH.project(world)
    rvec, tvec = solve_extrinsics(TRUTH.K, TRUTH.dist, world, pixels)
    found = build_calibration(TRUTH.K, TRUTH.dist, rvec, tvec, TRUTH.size)
    assert np.linalg.norm(found.camera_center_m - TRUTH.camera_center_m) < 0.001
    angle = np.linalg.norm(cv2.Rodrigues(found.rotation @ TRUTH.rotation.T)[0])
    assert math.degrees(angle) < 0.01
    # Field points measured to a tenth of a pixel (seeded noise) still place the camera
    # to a few millimetres from eight points.
    if n_points == 8:
        noisy = pixels + np.random.default_rng(3).normal(0.0, 0.1, pixels.shape)
        rvec, tvec = solve_extrinsics(TRUTH.K, TRUTH.dist, world, noisy)
        centre = -cv2.Rodrigues(rvec)[0].T @ tvec
        assert np.linalg.norm(centre - TRUTH.camera_center_m) < 0.01


def test_solve_pnp_needs_four_points():
    world = _field_points()[:3]
    with pytest.raises(ValueError, match="at least 4"):
        solve_extrinsics(TRUTH.K, TRUTH.dist, world, TRUTH.project(world))
    with pytest.raises(ValueError, match="points"):
        solve_extrinsics(TRUTH.K, TRUTH.dist, _field_points(), TRUTH.project(world))


@pytest.mark.parametrize("yaw_deg", [20.0, 150.0, -70.0])
def test_pose_from_a_board_lying_on_the_field(rays, yaw_deg):
    """A 9×6 board of 12 cm squares on the floor, seen by the field camera 4 m up."""
    square, origin, yaw = 0.12, (-0.5, -0.3, 0.0), math.radians(yaw_deg)
    c, s = math.cos(yaw), math.sin(yaw)
    board_to_world = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    rotation = TRUTH.rotation @ board_to_world
    translation = TRUTH.rotation @ np.array(origin) + TRUTH.translation
    image = render_board(TRUTH, rays, SUPERSAMPLE, BOARD, square, cv2.Rodrigues(rotation)[0],
                         translation, np.random.default_rng(4))
    corners = detect_board(image, BOARD)
    assert corners is not None
    rvec, tvec = solve_extrinsics_from_board(TRUTH.K, TRUTH.dist, image, corners, BOARD,
                                             square, origin, yaw)
    centre = -cv2.Rodrigues(rvec)[0].T @ tvec
    assert np.linalg.norm(centre - TRUTH.camera_center_m) < 0.01
    # The wrong placement (board turned by 90°) is refused or lands far off.
    try:
        rvec2, tvec2 = solve_extrinsics_from_board(TRUTH.K, TRUTH.dist, image, corners, BOARD,
                                                   square, origin, yaw + math.pi / 2)
    except ValueError:
        return
    assert np.linalg.norm(-cv2.Rodrigues(rvec2)[0].T @ tvec2 - TRUTH.camera_center_m) > 0.1


def test_build_calibration_round_trips_through_yaml(tmp_path):
    world = _field_points()
    rvec, tvec = solve_extrinsics(TRUTH.K, TRUTH.dist, world, TRUTH.project(world))
    calib = build_calibration(TRUTH.K, TRUTH.dist, rvec, tvec, TRUTH.size)
    path = tmp_path / "calib.yaml"
    calib.save(path)
    back = CameraCalibration.load(path)
    assert back.size == (780, 580)
    np.testing.assert_allclose(back.project(world), TRUTH.project(world), atol=1e-6)
