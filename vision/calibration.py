"""Camera calibration: the pinhole + OpenCV distortion model, its YAML file, and geometry.

Model (OpenCV's, DESIGN.md §6): a world point X (world frame of DESIGN.md §3,
metres) maps to the camera frame by ``Xc = R·X + t`` (R from the Rodrigues
vector ``rvec``), to normalised coordinates ``(x, y) = (Xc/Zc, Yc/Zc)``, is
distorted with ``k1 k2 p1 p2 k3`` and mapped to pixels by the camera matrix
K. The file is OpenCV ``FileStorage`` YAML with keys ``image_width``,
``image_height``, ``camera_matrix``, ``dist_coeffs``, ``rvec``, ``tvec``,
readable by ``cv2.FileStorage`` and usable as is with ``cv2.projectPoints``.

Limits (a file or value beyond them raises :class:`CalibrationError`, as does
anything else unusable: a key missing, a string for a number, NaN or inf, a
matrix of another shape): image sides 1–:data:`MAX_IMAGE_SIDE_PX` px; the camera
matrix ``fx s cx; 0 fy cy; 0 0 1`` with ``fx, fy > 0`` and every entry at most
:data:`MAX_FOCAL_PX` in size; distortion coefficients at most
:data:`MAX_DISTORTION` in size; ``‖rvec‖ ≤`` :data:`MAX_ROTATION_RAD`; ``|tvec|``
components at most :data:`MAX_TRANSLATION_M`.

The file may also say which field the camera looks at: an optional key
``field`` naming one of :data:`FIELD_NAMES` (vision rejects detections outside
that field's walls, :mod:`vision.detect`); other tools reading the file ignore it.

Back-projection to a plane (what vision does for every blob): undistort the
pixel to a normalised ray ``d_c = (x, y, 1)``, turn it into the world frame
``d = Rᵀ·d_c`` from the camera centre ``C = −Rᵀ·t``, and intersect it with
the plane ``z = h`` (the marker plane at robot height, or the floor):
``X = C + d·(h − C_z)/d_z``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import cv2
import numpy as np

from vision.errors import InputError
from vision.field import Field
from vision.filestorage import StorageReader, open_for_writing

REQUIRED_KEYS: tuple[str, ...] = ("image_width", "image_height", "camera_matrix",
                                  "dist_coeffs", "rvec", "tvec")

MAX_IMAGE_SIDE_PX = 32768
"""Largest image width or height a calibration may state, px."""

MAX_FOCAL_PX = 1.0e6
"""Largest magnitude of a camera-matrix entry (focal lengths, principal point, skew), px."""

MAX_DISTORTION = 1.0e3
"""Largest magnitude of a distortion coefficient."""

MAX_ROTATION_RAD = 4.0 * math.pi
"""Largest length of the Rodrigues vector ``rvec``, rad (any rotation has one ≤ π)."""

MAX_TRANSLATION_M = 1.0e3
"""Largest magnitude of a ``tvec`` component, m (a camera within a kilometre of the field)."""

FIELD_NAMES: dict[str, Callable[[], Field]] = {
    "lab": Field.lab, "division_a": Field.division_a, "division_b": Field.division_b}
"""Fields a calibration file's optional ``field`` key may name (vision.field presets)."""


_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-12)
"""Iterate the inverse distortion to 1e-12 in normalised units (≪ 1 µm on the field)."""


class CalibrationError(InputError):
    """A calibration file or value that cannot be used (names the key or the sizes)."""


def _as_tuple(values: np.ndarray | list[float] | tuple[float, ...], n: int,
              name: str, limit: float) -> tuple[float, ...]:
    try:
        arr = np.asarray(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise CalibrationError(f"{name}: expected {n} numbers, got {values!r:.80}") from None
    if arr.size != n:
        raise CalibrationError(f"{name}: expected {n} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise CalibrationError(f"{name}: values must be finite")
    if np.any(np.abs(arr) > limit):
        raise CalibrationError(f"{name}: values must be at most {limit:g} in size, got "
                               f"{float(np.abs(arr).max()):g}")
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
        field_name: the field the camera looks at (a key of :data:`FIELD_NAMES`), or
            None when the file does not say.

    Raises:
        CalibrationError: a value beyond the limits of the module docstring.
    """

    image_width: int
    image_height: int
    camera_matrix: tuple[float, ...]
    dist_coeffs: tuple[float, ...]
    rvec: tuple[float, ...]
    tvec: tuple[float, ...]
    field_name: str | None = None

    def __post_init__(self) -> None:
        for name in ("image_width", "image_height"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
                raise CalibrationError(f"{name}: must be a positive integer, got {value!r}")
            if value > MAX_IMAGE_SIDE_PX:
                raise CalibrationError(f"{name}: at most {MAX_IMAGE_SIDE_PX} px, got {value}")
            object.__setattr__(self, name, int(value))
        object.__setattr__(self, "camera_matrix", _as_tuple(self.camera_matrix, 9,
                                                            "camera_matrix", MAX_FOCAL_PX))
        object.__setattr__(self, "dist_coeffs", _as_tuple(self.dist_coeffs, 5, "dist_coeffs",
                                                          MAX_DISTORTION))
        object.__setattr__(self, "rvec", _as_tuple(self.rvec, 3, "rvec", MAX_ROTATION_RAD))
        object.__setattr__(self, "tvec", _as_tuple(self.tvec, 3, "tvec", MAX_TRANSLATION_M))
        k = self.K
        if not (k[0, 0] > 0 and k[1, 1] > 0 and k[2, 2] == 1.0):
            raise CalibrationError("camera_matrix: needs fx > 0, fy > 0 and K[2][2] = 1")
        if k[1, 0] != 0.0 or k[2, 0] != 0.0 or k[2, 1] != 0.0:
            raise CalibrationError("camera_matrix: must be fx s cx; 0 fy cy; 0 0 1 (the "
                                   "entries below the diagonal must be 0)")
        if math.sqrt(sum(v * v for v in self.rvec)) > MAX_ROTATION_RAD:
            raise CalibrationError(f"rvec: its length must be at most {MAX_ROTATION_RAD:.4g} "
                                   "rad")
        if self.field_name is not None and self.field_name not in FIELD_NAMES:
            raise CalibrationError(f"field: must be one of {', '.join(FIELD_NAMES)}, got "
                                   f"{self.field_name!r:.60}")

    # ------------------------------------------------------------------ arrays
    # Computed once per calibration (cached); treat the arrays as read-only.

    @property
    def field(self) -> Field | None:
        """The field the file names (:data:`FIELD_NAMES`), None when it names none."""
        return None if self.field_name is None else FIELD_NAMES[self.field_name]()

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
        if self.field_name is not None:
            fs.write("field", self.field_name)
        fs.release()

    @classmethod
    def load(cls, path: str | Path) -> CameraCalibration:
        """Read the YAML of DESIGN.md §6 (and the optional ``field``).

        Raises:
            vision.errors.MissingInputError: the file does not exist.
            CalibrationError: anything else that makes it unusable, named in one line
                (see the module docstring for the limits).
        """
        with StorageReader(path, "calibration file", CalibrationError) as r:
            vectors = ((1, 5), (5, 1), (3, 1), (1, 3))
            values = {
                "image_width": r.integer("image_width", 1, MAX_IMAGE_SIDE_PX),
                "image_height": r.integer("image_height", 1, MAX_IMAGE_SIDE_PX),
                "camera_matrix": r.matrix("camera_matrix", ((3, 3),)),
                "dist_coeffs": r.matrix("dist_coeffs", vectors[:2]),
                "rvec": r.matrix("rvec", vectors[2:]),
                "tvec": r.matrix("tvec", vectors[2:]),
            }
            field_name = r.string("field") if r.has("field") else None
        try:
            return cls(**values, field_name=field_name)
        except CalibrationError as exc:
            raise CalibrationError(f"{path}: {exc}") from None
