"""Fitting the camera to images: intrinsics from a checkerboard, pose from field points.

Two OpenCV steps, as every SSL team runs them:

1. Intrinsics: a planar checkerboard (``board_size = (cols, rows)`` inner
   corners, squares of ``square_m``) photographed at several poses;
   ``cv2.findChessboardCorners`` + ``cv2.cornerSubPix`` find the corners and
   ``cv2.calibrateCamera`` fits K and the five coefficients k1 k2 p1 p2 k3
   (the rational model off) by minimising the reprojection error.
2. Extrinsics: world points of known position (field line crossings, or
   the board lying on the field) and their pixels → ``cv2.solvePnP``
   (SQPnP for a global start, then Levenberg–Marquardt refinement) gives
   ``rvec, tvec`` world → camera in the world frame of DESIGN.md §3.

:func:`build_calibration` packs the result into a :class:`CameraCalibration`, the
model and file of :mod:`vision.calibration`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np

from vision.calibration import CameraCalibration

MIN_BOARD_VIEWS = 3
"""Fewest checkerboard views ``calibrate_intrinsics`` accepts (OpenCV needs ≥ 3 for
five distortion terms to be meaningful; 10–20 views are the usual practice)."""

_SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 100, 1e-4)
_CALIB_CRITERIA = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 200, 1e-12)


def board_points_m(board_size: tuple[int, int], square_m: float) -> np.ndarray:
    """Inner corners of the board in its own plane (N, 3), m, in OpenCV's corner order.

    Row by row: corner ``(c, r)`` is at ``(c·square, r·square, 0)``.
    """
    cols, rows = board_size
    grid = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2).astype(np.float64)
    return np.column_stack([grid * square_m, np.zeros(len(grid))])


def _gray(image: np.ndarray) -> np.ndarray:
    if image.ndim == 2:
        return image
    if image.ndim == 3 and image.shape[2] == 3:
        return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    if image.ndim == 3 and image.shape[2] == 1:
        return image[:, :, 0]
    raise ValueError(f"image: expected H×W or H×W×3, got shape {image.shape}")


def detect_board(image: np.ndarray, board_size: tuple[int, int]) -> np.ndarray | None:
    """Sub-pixel inner corners (N, 2) of the checkerboard in ``image``, px, or None.

    The ``cornerSubPix`` window scales with the corner spacing (a third of
    it, 2–11 px half-width) so it never reaches into the next square.
    """
    gray = _gray(image)
    if gray.dtype != np.uint8:
        gray = cv2.normalize(gray, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    found, corners = cv2.findChessboardCorners(gray, board_size, flags=flags)
    if not found or corners is None:
        return None
    cols, _ = board_size
    pts = corners.reshape(-1, 2)
    grid = pts.reshape(-1, cols, 2)
    spacing = float(np.median(np.linalg.norm(np.diff(grid, axis=1), axis=2)))
    half = max(2, min(11, int(spacing / 3.0)))
    refined = cv2.cornerSubPix(gray, corners.astype(np.float32), (half, half), (-1, -1),
                               _SUBPIX_CRITERIA)
    return refined.reshape(-1, 2).astype(np.float64)


def _check_board(board_size: tuple[int, int], square_m: float) -> None:
    cols, rows = board_size
    if cols < 2 or rows < 2:
        raise ValueError(f"board_size: needs at least 2×2 inner corners, got {cols}×{rows}")
    if not (math.isfinite(square_m) and square_m > 0.0):
        raise ValueError(f"square_m: must be a positive length, got {square_m!r}")


def calibrate_from_corners(corners_px: Sequence[np.ndarray], image_size: tuple[int, int],
                           board_size: tuple[int, int],
                           square_m: float) -> tuple[np.ndarray, np.ndarray, float]:
    """``cv2.calibrateCamera`` over detected boards: ``(camera_matrix 3×3, dist (5,), rms_px)``.

    Args:
        corners_px: per view, the inner corners (N, 2) from :func:`detect_board`.
        image_size: (width, height), px.
        board_size: (cols, rows) inner corners.
        square_m: square side, m.
    """
    _check_board(board_size, square_m)
    if len(corners_px) < MIN_BOARD_VIEWS:
        raise ValueError(f"need at least {MIN_BOARD_VIEWS} checkerboard views, got "
                         f"{len(corners_px)}")
    obj = board_points_m(board_size, square_m).astype(np.float32)
    object_points = [obj for _ in corners_px]
    image_points = [np.asarray(c, dtype=np.float32).reshape(-1, 1, 2) for c in corners_px]
    rms, camera_matrix, dist, _, _ = cv2.calibrateCamera(
        object_points, image_points, tuple(int(v) for v in image_size), None, None,
        flags=0, criteria=_CALIB_CRITERIA)  # flags 0: k1 k2 p1 p2 k3, no rational model
    return (np.asarray(camera_matrix, dtype=np.float64),
            np.asarray(dist, dtype=np.float64).reshape(-1)[:5], float(rms))


def calibrate_intrinsics(images: Sequence[np.ndarray], board_size: tuple[int, int],
                         square_m: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Camera matrix, distortion (k1 k2 p1 p2 k3) and RMS reprojection error (px).

    Args:
        images: views of the checkerboard (BGR or grey, all one size); views
            where the board is not found are left out.
        board_size: (cols, rows) inner corners, e.g. (9, 6).
        square_m: square side, m (scales only the boards' poses, not K).

    Raises:
        ValueError: images of different sizes, or fewer than
            :data:`MIN_BOARD_VIEWS` views with the board found.
    """
    _check_board(board_size, square_m)
    if not images:
        raise ValueError("images: no checkerboard images given")
    sizes = {(img.shape[1], img.shape[0]) for img in images}
    if len(sizes) != 1:
        listed = ", ".join(f"{w}×{h}" for w, h in sorted(sizes))
        raise ValueError(f"images: all views must have one size, got {listed}")
    corners = [c for c in (detect_board(img, board_size) for img in images) if c is not None]
    if len(corners) < MIN_BOARD_VIEWS:
        raise ValueError(f"checkerboard {board_size[0]}×{board_size[1]} found in "
                         f"{len(corners)} of {len(images)} images; need at least "
                         f"{MIN_BOARD_VIEWS}")
    return calibrate_from_corners(corners, sizes.pop(), board_size, square_m)


def solve_extrinsics(camera_matrix: np.ndarray, dist_coeffs: np.ndarray,
                     world_points_m: np.ndarray,
                     image_points_px: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Camera pose ``(rvec (3,), tvec (3,))`` world → camera from N ≥ 4 point pairs.

    ``cv2.solvePnP`` with SQPnP (a global solution for planar and general
    point sets alike) refined by Levenberg–Marquardt. Image points are
    pixels of the distorted image.

    Raises:
        ValueError: fewer than 4 points, mismatched shapes, or no solution.
    """
    world = np.asarray(world_points_m, dtype=np.float64).reshape(-1, 3)
    pixels = np.asarray(image_points_px, dtype=np.float64).reshape(-1, 2)
    if len(world) != len(pixels):
        raise ValueError(f"world_points_m has {len(world)} points, image_points_px "
                         f"{len(pixels)}")
    if len(world) < 4:
        raise ValueError(f"solve_extrinsics needs at least 4 point pairs, got {len(world)}")
    k = np.asarray(camera_matrix, dtype=np.float64).reshape(3, 3)
    d = np.asarray(dist_coeffs, dtype=np.float64).reshape(-1)
    ok, rvec, tvec = cv2.solvePnP(world, pixels, k, d, flags=cv2.SOLVEPNP_SQPNP)
    if not ok:
        raise ValueError("solvePnP found no camera pose for these points")
    rvec, tvec = cv2.solvePnPRefineLM(world, pixels, k, d, rvec, tvec)
    return rvec.reshape(3), tvec.reshape(3)


def reprojection_errors_px(camera_matrix: np.ndarray, dist_coeffs: np.ndarray,
                           rvec: np.ndarray, tvec: np.ndarray, world_points_m: np.ndarray,
                           image_points_px: np.ndarray) -> np.ndarray:
    """Distance between each measured pixel and its world point's projection (N,), px."""
    world = np.asarray(world_points_m, dtype=np.float64).reshape(-1, 1, 3)
    projected, _ = cv2.projectPoints(world, np.asarray(rvec, dtype=np.float64),
                                     np.asarray(tvec, dtype=np.float64),
                                     np.asarray(camera_matrix, dtype=np.float64).reshape(3, 3),
                                     np.asarray(dist_coeffs, dtype=np.float64))
    pixels = np.asarray(image_points_px, dtype=np.float64).reshape(-1, 2)
    return np.linalg.norm(projected.reshape(-1, 2) - pixels, axis=1)


def board_on_field_points_m(board_size: tuple[int, int], square_m: float,
                            origin_m: tuple[float, float, float],
                            yaw_rad: float) -> np.ndarray:
    """World positions (N, 3) of the inner corners of a board lying face up on a plane.

    Convention (the simulator's ``render_checkerboard`` draws boards this
    way): the first inner corner is at ``origin_m``; each row of ``cols``
    corners runs along ``yaw_rad`` (counter-clockwise from world +x); the next
    row lies 90° to the left of that; the square diagonally outside the first
    inner corner is black. Order as :func:`board_points_m`: corner (c, r) at
    index ``r·cols + c``.
    """
    local = board_points_m(board_size, square_m)
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    along_row = np.array([c, s])
    next_row = np.array([-s, c])
    xy = local[:, :1] * along_row + local[:, 1:2] * next_row
    return np.column_stack([xy + np.asarray(origin_m[:2], dtype=np.float64),
                            np.full(len(local), float(origin_m[2]))])


def _mean_gray(gray: np.ndarray, point: np.ndarray) -> float:
    patch = cv2.getRectSubPix(gray, (5, 5), (float(point[0]), float(point[1])))
    return float(patch.mean())


def _first_square_is_black(gray: np.ndarray, grid: np.ndarray) -> bool:
    """Whether the square diagonally outside ``grid[0, 0]`` is darker than the one beside it."""
    first, right, down = grid[0, 0], grid[0, 1], grid[1, 0]
    step_row, step_col = right - first, down - first
    outside = first - 0.5 * step_row - 0.5 * step_col
    beside = first + 0.5 * step_row - 0.5 * step_col
    return _mean_gray(gray, outside) < _mean_gray(gray, beside)


def solve_extrinsics_from_board(camera_matrix: np.ndarray, dist_coeffs: np.ndarray,
                                image: np.ndarray, corners_px: np.ndarray,
                                board_size: tuple[int, int], square_m: float,
                                origin_m: tuple[float, float, float],
                                yaw_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """Camera pose ``(rvec, tvec)`` from a board lying on the field at a known place.

    The board follows the convention of :func:`board_on_field_points_m`;
    ``corners_px`` are its corners found in ``image`` by :func:`detect_board`.
    ``findChessboardCorners`` may start its list at any of the board's four
    outer inner corners; of the four orders, the one whose first square is
    black (in ``image``) and which puts the camera above the board is used.

    Raises:
        ValueError: no order satisfies both (wrong board size or placement).
    """
    cols, rows = board_size
    world = board_on_field_points_m(board_size, square_m, origin_m, yaw_rad)
    pixels = np.asarray(corners_px, dtype=np.float64).reshape(-1, 2)
    if len(pixels) != len(world):
        raise ValueError(f"corners_px has {len(pixels)} corners, the {cols}×{rows} board "
                         f"{len(world)}")
    gray = _gray(image)
    gray = gray if gray.dtype == np.float32 else gray.astype(np.float32)
    grid = pixels.reshape(rows, cols, 2)
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    for order in (grid, grid[::-1, ::-1], grid[::-1, :], grid[:, ::-1]):
        if not _first_square_is_black(gray, order):
            continue
        candidate = order.reshape(-1, 2)
        rvec, tvec = solve_extrinsics(camera_matrix, dist_coeffs, world, candidate)
        rotation = cv2.Rodrigues(rvec)[0]
        if float((-rotation.T @ tvec)[2]) <= float(origin_m[2]):
            continue
        err = float(np.sqrt(np.mean(reprojection_errors_px(
            camera_matrix, dist_coeffs, rvec, tvec, world, candidate) ** 2)))
        if best is None or err < best[0]:
            best = (err, rvec, tvec)
    if best is None:
        raise ValueError("no order of the board's corners puts a black first square under a "
                         "camera above the board (check --board and the board's placement)")
    return best[1], best[2]


def build_calibration(camera_matrix: np.ndarray, dist_coeffs: np.ndarray, rvec: np.ndarray,
                      tvec: np.ndarray, image_size: tuple[int, int]) -> CameraCalibration:
    """A :class:`CameraCalibration` from the results above; ``image_size`` is (width, height)."""
    width, height = image_size
    return CameraCalibration(
        image_width=int(width), image_height=int(height),
        camera_matrix=tuple(np.asarray(camera_matrix, dtype=np.float64).reshape(-1)),
        dist_coeffs=tuple(np.asarray(dist_coeffs, dtype=np.float64).reshape(-1)[:5]),
        rvec=tuple(np.asarray(rvec, dtype=np.float64).reshape(-1)),
        tvec=tuple(np.asarray(tvec, dtype=np.float64).reshape(-1)))
