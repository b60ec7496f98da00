"""Camera calibration: the pinhole + OpenCV distortion model, its YAML file, and geometry.

Model (OpenCV's, DESIGN.md §6): a world point X (world frame of DESIGN.md §3,
metres) maps to the camera frame by ``Xc = R·X + t`` (R from the Rodrigues
vector ``rvec``), to normalised coordinates ``(x, y) = (Xc/Zc, Yc/Zc)``, is
distorted with ``k1 k2 p1 p2 k3`` and mapped to pixels by the camera matrix
K. The file is OpenCV ``FileStorage`` YAML with keys ``image_width``,
``image_height``, ``camera_matrix``, ``dist_coeffs``, ``rvec``, ``tvec``,
readable by ``cv2.FileStorage`` and usable as is with ``cv2.projectPoints``.

Back-projection to a plane (what vision does for every blob): undistort the
pixel to a normalised ray ``d_c = (x, y, 1)``, turn it into the world frame
``d = Rᵀ·d_c`` from the camera centre ``C = −Rᵀ·t``, and intersect it with
the plane ``z = h`` (the marker plane at robot height, or the floor):
``X = C + d·(h − C_z)/d_z``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import cv2
import numpy as np

from vision.filestorage import open_for_reading, open_for_writing

REQUIRED_KEYS: tuple[str, ...] = ("image_width", "image_height", "camera_matrix",
                                  "dist_coeffs", "rvec", "tvec")


_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-12)
"""Iterate the inverse distortion to 1e-12 in normalised units (≪ 1 µm on the field)."""


class CalibrationError(ValueError):
    """A calibration file or value that cannot be used (names the key or the sizes)."""


def _as_tuple(values: np.ndarray | list[float] | tuple[float, ...], n: int,
              name: str) -> tuple[float, ...]:
    arr = np.asarray(values, dtype=np.float64).reshape(-1)
    if arr.size != n:
        raise CalibrationError(f"{name}: expected {n} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise CalibrationError(f"{name}: values must be finite")
    return tuple(float(v) for v in arr)


@dataclass(frozen=True)
class CameraCalibration:
    """Intrinsics, distortion and pose of one camera.

    Attributes:
        image_width, image_height: image size the calibration belongs to, px.
        camera_matrix: K row by row (fx 0 cx; 0 fy cy; 0 0 1), px.
        dist_coeffs: k1, k2, p1, p2, k3.
        rvec: Rodrigues rotation world → camera.
        tvec: translation world → camera, m.
    """

    image_width: int
    image_height: int
    camera_matrix: tuple[float, ...]
    dist_coeffs: tuple[float, ...]
    rvec: tuple[float, ...]
    tvec: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("image_width", "image_height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
                raise CalibrationError(f"{name}: must be a positive integer, got {value!r}")
            object.__setattr__(self, name, int(value))
        object.__setattr__(self, "camera_matrix", _as_tuple(self.camera_matrix, 9,
                                                            "camera_matrix"))
        object.__setattr__(self, "dist_coeffs", _as_tuple(self.dist_coeffs, 5, "dist_coeffs"))
        object.__setattr__(self, "rvec", _as_tuple(self.rvec, 3, "rvec"))
        object.__setattr__(self, "tvec", _as_tuple(self.tvec, 3, "tvec"))
        k = self.K
        if not (k[0, 0] > 0 and k[1, 1] > 0 and k[2, 2] == 1.0):
            raise CalibrationError("camera_matrix: needs fx > 0, fy > 0 and K[2][2] = 1")

    # ------------------------------------------------------------------ arrays
    # Computed once per calibration (cached); treat the arrays as read-only.

    @property
    def size(self) -> tuple[int, int]:
        """(width, height), px."""
        return (self.image_width, self.image_height)

    @cached_property
    def K(self) -> np.ndarray:  # noqa: N802 - the textbook name
        """Camera matrix, 3×3."""
        return np.array(self.camera_matrix, dtype=np.float64).reshape(3, 3)

    @cached_property
    def dist(self) -> np.ndarray:
        """Distortion coefficients (k1, k2, p1, p2, k3)."""
        return np.array(self.dist_coeffs, dtype=np.float64)

    @cached_property
    def rotation(self) -> np.ndarray:
        """R, world → camera, 3×3."""
        return cv2.Rodrigues(np.array(self.rvec, dtype=np.float64))[0]

    @cached_property
    def translation(self) -> np.ndarray:
        """t, world → camera, m."""
        return np.array(self.tvec, dtype=np.float64)

    @cached_property
    def camera_center_m(self) -> np.ndarray:
        """Camera centre in the world frame, ``C = −Rᵀ·t``, m."""
        return -self.rotation.T @ self.translation

    # --------------------------------------------------------------- geometry

    def project(self, points_world_m: np.ndarray) -> np.ndarray:
        """Pixels (N, 2) of world points (N, 3) with distortion (``cv2.projectPoints``)."""
        pts = np.asarray(points_world_m, dtype=np.float64).reshape(-1, 1, 3)
        px, _ = cv2.projectPoints(pts, np.array(self.rvec), np.array(self.tvec), self.K,
                                  self.dist)
        return px.reshape(-1, 2)

    def pixels_to_plane(self, pixels: np.ndarray, z_m: float,
                        distorted: bool = True) -> np.ndarray:
        """World (x, y) on the plane ``z = z_m`` seen at each pixel (N, 2).

        ``distorted=False`` takes pixels of an image already undistorted with
        :meth:`undistort_maps` (same K, no distortion).
        """
        return self.rays_to_plane(self.pixel_rays(pixels, distorted), z_m)

    def pixel_rays(self, pixels: np.ndarray, distorted: bool = True) -> np.ndarray:
        """World-frame directions (N, 3) of the viewing rays through pixels (N, 2):
        ``d = Rᵀ·(x, y, 1)`` with (x, y) the undistorted normalised coordinates."""
        px = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
        if px.shape[0] == 0:
            return np.zeros((0, 3))
        dist = self.dist if distorted else np.zeros(5)
        normalised = cv2.undistortPoints(px, self.K, dist, None, None, None,
                                         _UNDISTORT_CRITERIA).reshape(-1, 2)
        rays_c = np.column_stack([normalised, np.ones(len(normalised))])
        return rays_c @ self.rotation  # (Rᵀ·d)ᵀ = dᵀ·R

    def rays_to_plane(self, rays_w: np.ndarray, z_m: float) -> np.ndarray:
        """Where rays from the camera centre (see :meth:`pixel_rays`) meet ``z = z_m``:
        ``X = C + d·(z − C_z)/d_z``, world (x, y), m."""
        center = self.camera_center_m
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = (z_m - center[2]) / rays_w[:, 2]
        return center[:2] + rays_w[:, :2] * scale[:, None]

    def undistort_maps(self) -> tuple[np.ndarray, np.ndarray]:
        """``cv2.remap`` maps that undistort a whole frame onto the same K."""
        return cv2.initUndistortRectifyMap(self.K, self.dist, None, self.K, self.size,
                                           cv2.CV_32FC1)

    def meters_per_pixel(self, x_m: float, y_m: float, z_m: float) -> float:
        """Approximate ground size of one pixel at a world point, m (for scale checks)."""
        p = self.project(np.array([[x_m, y_m, z_m], [x_m + 0.01, y_m, z_m],
                                   [x_m, y_m + 0.01, z_m]]))
        d = 0.5 * (np.linalg.norm(p[1] - p[0]) + np.linalg.norm(p[2] - p[0]))
        return 0.01 / d

    def with_size_check(self, width: int, height: int) -> CameraCalibration:
        """Self, or CalibrationError naming both sizes when an image's size differs."""
        if (width, height) != self.size:
            raise CalibrationError(f"image size {width}×{height} differs from the calibration's "
                                   f"{self.image_width}×{self.image_height}")
        return self

    # ------------------------------------------------------------ construction

    @classmethod
    def looking_down(cls, width: int, height: int, focal_px: float, camera_xyz_m: tuple[
            float, float, float], yaw_rad: float = 0.0, tilt_rad: float = 0.0,
            dist_coeffs: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0),
            principal_offset_px: tuple[float, float] = (0.0, 0.0)) -> CameraCalibration:
        """A camera above the field looking down.

        With ``yaw = 0`` and no tilt the image's right is world +x and the
        image's up is world +y. ``tilt_rad`` leans the optical axis towards
        world +x (a camera mounted off-centre and aimed back at the field).
        """
        # Camera axes in the world: x_c = image right, y_c = image down, z_c = view direction.
        cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
        ct, st = math.cos(tilt_rad), math.sin(tilt_rad)
        x_c = np.array([cy * ct, sy * ct, st])
        y_c = np.array([sy, -cy, 0.0])
        z_c = np.cross(x_c, y_c)
        r = np.vstack([x_c, y_c, z_c])  # rows: camera axes in world coordinates
        c = np.array(camera_xyz_m, dtype=np.float64)
        t = -r @ c
        rvec = cv2.Rodrigues(r)[0].reshape(-1)
        k = (focal_px, 0.0, width / 2.0 + principal_offset_px[0],
             0.0, focal_px, height / 2.0 + principal_offset_px[1], 0.0, 0.0, 1.0)
        return cls(width, height, k, dist_coeffs, tuple(rvec), tuple(t))

    # ------------------------------------------------------------------- files

    def save(self, path: str | Path) -> None:
        """Write the OpenCV FileStorage YAML of DESIGN.md §6."""
        fs = open_for_writing(path)
        fs.write("image_width", self.image_width)
        fs.write("image_height", self.image_height)
        fs.write("camera_matrix", self.K)
        fs.write("dist_coeffs", self.dist.reshape(1, 5))
        fs.write("rvec", np.array(self.rvec).reshape(3, 1))
        fs.write("tvec", np.array(self.tvec).reshape(3, 1))
        fs.release()

    @classmethod
    def load(cls, path: str | Path) -> CameraCalibration:
        """Read the YAML; a missing key raises CalibrationError naming it."""
        fs = open_for_reading(path, "calibration file", CalibrationError)
        values = {}
        for key in REQUIRED_KEYS:
            node = fs.getNode(key)
            if node.empty():
                fs.release()
                raise CalibrationError(f"{path}: missing key '{key}'")
            values[key] = int(node.real()) if key.startswith("image_") else node.mat()
            if values[key] is None:
                fs.release()
                raise CalibrationError(f"{path}: key '{key}' is not a matrix")
        fs.release()
        return cls(**values)
