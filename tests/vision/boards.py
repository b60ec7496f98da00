"""Checkerboard images as a real camera would see them (test helper).

Rendering by inverse mapping: every output pixel (supersampled n×n) is
undistorted to a ray of the camera, the ray is intersected with the board's
plane, and the board coordinates give black or white; the n² samples are
averaged (box-filter anti-aliasing), then a slight optical blur and seeded
sensor noise are added.
"""

from __future__ import annotations

import cv2
import numpy as np

from vision.calibration import CameraCalibration

BACKGROUND = 70.0
"""Grey level around the board's white margin."""


def camera_rays(calibration: CameraCalibration, supersample: int) -> np.ndarray:
    """Normalised ray coordinates (x, y) (H·n, W·n, 2), camera frame, of every supersample
    of every pixel (the ray is (x, y, 1)).

    Rays are undistorted exactly at the pixel centres (and one pixel beyond
    the border) and bilinearly interpolated to the n×n samples of each pixel
    at offsets ``(k + ½)/n − ½``: the distortion is smooth on a pixel's scale.
    """
    w, h, n = calibration.image_width, calibration.image_height, supersample
    xs = np.arange(-1, w + 1, dtype=np.float64)
    ys = np.arange(-1, h + 1, dtype=np.float64)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 1, 2)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 1e-10)
    normalised = cv2.undistortPoints(grid, calibration.K, calibration.dist, None, None, None,
                                     criteria).reshape(len(ys), len(xs), 2)
    # cv2.resize samples source position (j + ½)/n − ½ for destination j.
    fine = cv2.resize(normalised.astype(np.float32), ((w + 2) * n, (h + 2) * n),
                      interpolation=cv2.INTER_LINEAR)[n:(h + 1) * n, n:(w + 1) * n]
    return fine


def render_board(calibration: CameraCalibration, rays: np.ndarray, supersample: int,
                 board_size: tuple[int, int], square_m: float, rvec_board: np.ndarray,
                 tvec_board: np.ndarray, rng: np.random.Generator,
                 noise_sigma: float = 1.0, blur_sigma_px: float = 0.5) -> np.ndarray:
    """A grey uint8 image of the board at pose (board → camera Rodrigues ``rvec``, ``tvec``, m).

    The board's inner corner (c, r) is at (c·square, r·square, 0) in its frame
    (:func:`vision.camera_fit.board_points_m`); the checker area has one more
    square on each side than the inner corners, then a white margin of one
    square.
    """
    cols, rows = board_size
    h, w, n = calibration.image_height, calibration.image_width, supersample
    rotation = cv2.Rodrigues(np.asarray(rvec_board, dtype=np.float64))[0]
    t = np.asarray(tvec_board, dtype=np.float64).reshape(3)
    image = np.full((h, w), BACKGROUND)
    # Only the pixels inside the projected outline of the paper need rendering.
    x0, y0 = -2 * square_m, -2 * square_m
    x1, y1 = (cols + 1) * square_m, (rows + 1) * square_m
    s = np.linspace(0.0, 1.0, 41)
    outline = np.concatenate([
        np.column_stack([x0 + s * (x1 - x0), np.full_like(s, y0)]),
        np.column_stack([x0 + s * (x1 - x0), np.full_like(s, y1)]),
        np.column_stack([np.full_like(s, x0), y0 + s * (y1 - y0)]),
        np.column_stack([np.full_like(s, x1), y0 + s * (y1 - y0)])])
    outline_px, _ = cv2.projectPoints(np.column_stack([outline, np.zeros(len(outline))]),
                                      np.asarray(rvec_board, dtype=np.float64), t,
                                      calibration.K, calibration.dist)
    outline_px = outline_px.reshape(-1, 2)
    u0 = int(np.clip(np.floor(outline_px[:, 0].min()) - 2, 0, w))
    u1 = int(np.clip(np.ceil(outline_px[:, 0].max()) + 3, 0, w))
    v0 = int(np.clip(np.floor(outline_px[:, 1].min()) - 2, 0, h))
    v1 = int(np.clip(np.ceil(outline_px[:, 1].max()) + 3, 0, h))
    if u1 > u0 and v1 > v0:
        roi = rays[v0 * n:v1 * n, u0 * n:u1 * n]
        origin = -rotation.T @ t             # camera centre in the board frame
        x, y = roi[..., 0], roi[..., 1]
        # Ray direction in the board frame: Rᵀ·(x, y, 1), component j = x·R0j + y·R1j + R2j.
        rot = rotation.astype(np.float32)
        e = [x * rot[0, j] + y * rot[1, j] + rot[2, j] for j in range(3)]
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = np.float32(-origin[2]) / e[2]
        a = np.float32(origin[0]) + lam * e[0]
        b = np.float32(origin[1]) + lam * e[1]
        visible = lam > 0
        ia = np.floor(a * np.float32(1.0 / square_m))
        ib = np.floor(b * np.float32(1.0 / square_m))
        in_checker = (ia >= -1) & (ia <= cols - 1) & (ib >= -1) & (ib <= rows - 1) & visible
        in_paper = (ia >= -2) & (ia <= cols) & (ib >= -2) & (ib <= rows) & visible
        black = ((ia + ib) % 2 == 0) & in_checker
        fine = np.where(in_paper, np.float32(255.0), np.float32(BACKGROUND))
        fine[black] = 0.0
        image[v0:v1, u0:u1] = fine.reshape(v1 - v0, n, u1 - u0, n).mean(axis=(1, 3),
                                                                        dtype=np.float64)
    if blur_sigma_px > 0:
        image = cv2.GaussianBlur(image, (0, 0), blur_sigma_px)
    image = image + rng.normal(0.0, noise_sigma, image.shape)
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def board_to_camera_pose(distance_m: float, roll_rad: float, pitch_rad: float, yaw_rad: float,
                         offset_m: tuple[float, float], board_size: tuple[int, int],
                         square_m: float) -> tuple[np.ndarray, np.ndarray]:
    """``(rvec, tvec)`` board → camera: the board's centre ``distance_m`` in front of the
    camera, shifted by ``offset_m`` (camera x, y) and turned by roll/pitch/yaw (rad)."""
    cols, rows = board_size
    center_board = np.array([(cols - 1) * square_m / 2, (rows - 1) * square_m / 2, 0.0])
    rx = cv2.Rodrigues(np.array([pitch_rad, 0.0, 0.0]))[0]
    ry = cv2.Rodrigues(np.array([0.0, roll_rad, 0.0]))[0]
    rz = cv2.Rodrigues(np.array([0.0, 0.0, yaw_rad]))[0]
    rotation = rx @ ry @ rz
    t = np.array([offset_m[0], offset_m[1], distance_m]) - rotation @ center_board
    return cv2.Rodrigues(rotation)[0].reshape(3), t
