"""The frame renderer: field background once, then robots, balls and camera noise per frame.

Rendering is by inverse mapping: every output pixel knows, once, where its
viewing ray meets the floor and the marker plane (through the camera's own
calibration, distortion included), so the distorted image is drawn
directly and parallax comes for free. The static background (carpet, lines,
uneven light, blur) is made once; a frame costs a copy, a few hundred pixels
of compiled painting per robot, a local blur and one noise addition.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from sim2d.camera import raster
from sim2d.camera.model import CameraImperfections, MarkerColors
from sim2d.robot import ChassisParams
from vision.calibration import CameraCalibration
from vision.field import BALL_RADIUS_M, Field
from vision.pattern import CORNER_OFFSETS_M, ID_TABLE, TEAM_COLORS


@dataclass(frozen=True, slots=True)
class RobotView:
    """A robot as the camera sees it: identity and true pose (world frame)."""

    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float


@dataclass(frozen=True, slots=True)
class BallView:
    """A ball's true centre (world frame), m."""

    x_m: float
    y_m: float


def _segment_distance(px: np.ndarray, py: np.ndarray, a: tuple[float, float],
                      b: tuple[float, float]) -> np.ndarray:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    seg2 = dx * dx + dy * dy
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / seg2, 0.0, 1.0) if seg2 > 0 else 0.0
    return np.hypot(px - (ax + t * dx), py - (ay + t * dy))


class FrameRenderer:
    """Draws what a camera with ``calibration`` sees of a field with robots and a ball.

    Args:
        calibration: the camera (intrinsics, distortion, pose).
        field: the floor and its lines.
        robot_height_m: marker plane height (SSL-Vision default 0.14 m).
        chassis: robot shape (radius, flat front).
        imperfections: noise, blur, light, colour errors.
        colors: scene colours.
        seed: seeds every random imperfection.
    """

    def __init__(self, calibration: CameraCalibration, field: Field,
                 robot_height_m: float = 0.14, chassis: ChassisParams | None = None,
                 imperfections: CameraImperfections | None = None,
                 colors: MarkerColors | None = None, seed: int = 0) -> None:
        if not (math.isfinite(robot_height_m) and 0.0 < robot_height_m < 1.0):
            raise ValueError(f"robot_height_m: must be in (0, 1) m, got {robot_height_m!r}")
        self.calibration = calibration
        self.field = field
        self.robot_height_m = robot_height_m
        self.chassis = chassis if chassis is not None else ChassisParams()
        self.imperfections = imp = (imperfections if imperfections is not None
                                    else CameraImperfections())
        self.colors = colors if colors is not None else MarkerColors()
        self._rng = np.random.default_rng(seed)
        w, h = calibration.size
        self.width, self.height = w, h
        uu, vv = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        pix = np.column_stack([uu.ravel(), vv.ravel()])
        rays = calibration.pixel_rays(pix)
        self._rays = rays
        p0 = calibration.rays_to_plane(rays, 0.0).reshape(h, w, 2)
        ph = calibration.rays_to_plane(rays, robot_height_m).reshape(h, w, 2)
        self._p0 = np.ascontiguousarray(p0)
        self._ph = np.ascontiguousarray(ph)
        # Pixel size on the marker plane: √|det J| of the pixel → plane map.
        dxu = np.gradient(ph[:, :, 0], axis=1)
        dyu = np.gradient(ph[:, :, 1], axis=1)
        dxv = np.gradient(ph[:, :, 0], axis=0)
        dyv = np.gradient(ph[:, :, 1], axis=0)
        self._scale = np.ascontiguousarray(np.sqrt(np.abs(dxu * dyv - dxv * dyu)))
        rng = self._rng
        self._wb = 1.0 + imp.color_gain_std * rng.standard_normal(3)
        self._gain = self._lighting(uu, vv, p0)
        self._marker_bgr = self._shaded_marker_colors()
        self.background = self._background(p0)
        self._noise = self._noise_bank()
        self._frame_rng = np.random.default_rng([seed, 1])

    # ------------------------------------------------------------- static parts

    def _lighting(self, uu: np.ndarray, vv: np.ndarray, p0: np.ndarray) -> np.ndarray:
        imp = self.imperfections
        w, h = self.width, self.height
        k = self.calibration.K
        r2 = ((uu - k[0, 2]) ** 2 + (vv - k[1, 2]) ** 2) / (0.25 * (w * w + h * h))
        gain = 1.0 - imp.vignetting * r2 ** 2 / max(1.0, float(np.max(r2 ** 2)))
        rng = self._rng
        fx, fy = self.field.wall_half_length_m, self.field.wall_half_width_m
        for _ in range(imp.light_spots):
            cx, cy = rng.uniform(-fx, fx), rng.uniform(-fy, fy)
            sigma = rng.uniform(0.8, 1.6)
            d2 = (p0[:, :, 0] - cx) ** 2 + (p0[:, :, 1] - cy) ** 2
            gain = gain * (1.0 + imp.light_spot_gain * np.exp(-d2 / (2 * sigma * sigma)))
        return np.ascontiguousarray(gain)

    def _shade(self, bgr: tuple[int, int, int]) -> np.ndarray:
        jitter = self.imperfections.shade_jitter_dn * self._rng.standard_normal(3)
        return np.clip((np.asarray(bgr, dtype=np.float64) + jitter) * self._wb, 0.0, 255.0)

    def _shaded_marker_colors(self) -> dict[str, np.ndarray]:
        c = self.colors
        return {name: self._shade(getattr(c, name)) for name in (
            "blue", "yellow", "pink", "green", "orange", "robot_top", "robot_side")}

    def _background(self, p0: np.ndarray) -> np.ndarray:
        f, c = self.field, self.colors
        x, y = p0[:, :, 0], p0[:, :, 1]
        scale0 = self._scale * 1.0  # floor pixels are a little larger; close enough for AA
        inside = (np.abs(x) <= f.wall_half_length_m) & (np.abs(y) <= f.wall_half_width_m)
        img = np.empty((self.height, self.width, 3))
        img[:] = np.asarray(c.outside, dtype=np.float64) * self._wb
        carpet = np.asarray(c.carpet, dtype=np.float64) * self._wb
        texture = cv2.GaussianBlur(self._rng.normal(0.0, 6.0, (self.height, self.width)),
                                   (0, 0), 1.2)
        img[inside] = carpet + texture[inside][:, None]
        if f.line_width_m > 0:
            d = np.full(x.shape, np.inf)
            for a, b in f.line_segments():
                d = np.minimum(d, _segment_distance(x, y, a, b))
            circle = f.center_circle()
            if circle is not None:
                (cx, cy), radius = circle
                d = np.minimum(d, np.abs(np.hypot(x - cx, y - cy) - radius))
            cover = np.clip(0.5 + (0.5 * f.line_width_m - d) / scale0, 0.0, 1.0)[:, :, None]
            line = np.asarray(c.line, dtype=np.float64) * self._wb
            img = img * (1.0 - cover) + line * cover
        # The walls' top edge: a light strip just outside the field.
        edge = np.maximum(np.abs(x) - f.wall_half_length_m, np.abs(y) - f.wall_half_width_m)
        wall = ((edge > 0.0) & (edge < 0.02))[:, :, None]
        img = np.where(wall, 0.8 * np.asarray(c.line, dtype=np.float64), img)
        img *= self._gain[:, :, None]
        img = np.clip(img, 0, 255).astype(np.uint8)
        if self.imperfections.blur_sigma_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), self.imperfections.blur_sigma_px)
        return img

    def _noise_bank(self) -> list[tuple[np.ndarray, np.ndarray]]:
        imp = self.imperfections
        if imp.noise_std_dn <= 0:
            return []
        bank = []
        for _ in range(imp.noise_bank_frames):
            n = np.rint(imp.noise_std_dn * self._rng.standard_normal(
                (self.height, self.width, 3), dtype=np.float32))
            bank.append((np.clip(n, 0, 255).astype(np.uint8), np.clip(-n, 0, 255).astype(np.uint8)))
        return bank

    # ---------------------------------------------------------------- per frame

    def _dots(self, team: str, robot_id: int) -> np.ndarray:
        from vision.pattern import CENTER_DOT_RADIUS_M, CORNER_DOT_RADIUS_M

        rows = [(0.0, 0.0, CENTER_DOT_RADIUS_M, *self._marker_bgr[team])]
        for color, (fwd, left) in zip(ID_TABLE[robot_id], CORNER_OFFSETS_M, strict=True):
            rows.append((fwd, left, CORNER_DOT_RADIUS_M, *self._marker_bgr[color]))
        return np.array(rows, dtype=np.float64)

    def _roi(self, x: float, y: float, reach_m: float) -> tuple[int, int, int, int] | None:
        """Pixel box covering a disc of ``reach_m`` at (x, y) on the floor and marker plane."""
        pts = np.array([[x + dx, y + dy, z] for z in (0.0, self.robot_height_m)
                        for dx, dy in ((-reach_m, -reach_m), (reach_m, -reach_m),
                                       (-reach_m, reach_m), (reach_m, reach_m))])
        px = self.calibration.project(pts)
        u0 = max(0, math.floor(px[:, 0].min()) - 2)
        v0 = max(0, math.floor(px[:, 1].min()) - 2)
        u1 = min(self.width, math.ceil(px[:, 0].max()) + 3)
        v1 = min(self.height, math.ceil(px[:, 1].max()) + 3)
        if u0 >= u1 or v0 >= v1:
            return None
        return u0, v0, u1, v1

    def render(self, robots: tuple[RobotView, ...] | list[RobotView] = (),
               balls: tuple[BallView, ...] | list[BallView] = (),
               rng: np.random.Generator | None = None) -> np.ndarray:
        """One frame (BGR uint8, height × width × 3) of the scene.

        ``rng`` draws the frame's sensor noise (default: the renderer's own
        generator); callers sharing one renderer pass their own for determinism.
        """
        frame = self.background.copy()
        boxes = []
        ch = self.chassis
        top = self._marker_bgr["robot_top"]
        side = self._marker_bgr["robot_side"]
        for r in robots:
            if r.team not in TEAM_COLORS:
                raise ValueError(f"team: must be one of {TEAM_COLORS}, got {r.team!r}")
            box = self._roi(r.x_m, r.y_m, ch.radius_m + 0.01)
            if box is None:
                continue
            u0, v0, u1, v1 = box
            raster.paint_robot(frame, self._p0, self._ph, self._scale, self._gain, u0, v0, u1,
                                v1, r.x_m, r.y_m, r.theta_rad, ch.radius_m, ch.front_flat_m,
                                top, side, self._dots(r.team, r.robot_id))
            boxes.append(box)
        for b in balls:
            box = self._roi(b.x_m, b.y_m, BALL_RADIUS_M + 0.01)
            if box is None:
                continue
            u0, v0, u1, v1 = box
            raster.paint_ball(frame, self._p0, self._ph, self._scale, self._gain, u0, v0, u1,
                               v1, b.x_m, b.y_m, BALL_RADIUS_M, BALL_RADIUS_M,
                               self.robot_height_m, self._marker_bgr["orange"])
            boxes.append(box)
        sigma = self.imperfections.blur_sigma_px
        if sigma > 0:
            for u0, v0, u1, v1 in boxes:
                roi = frame[v0:v1, u0:u1]
                roi[:] = cv2.GaussianBlur(roi, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE)
        if self._noise:
            gen = rng if rng is not None else self._frame_rng
            pos, neg = self._noise[int(gen.integers(len(self._noise)))]
            cv2.add(frame, pos, dst=frame)
            cv2.subtract(frame, neg, dst=frame)
        return frame

    def render_checkerboard(self, board_size: tuple[int, int], square_m: float,
                            origin_xy_m: tuple[float, float], angle_rad: float = 0.0,
                            z_m: float = 0.0) -> np.ndarray:
        """A frame of a flat checkerboard lying on the plane ``z = z_m``.

        ``board_size`` counts inner corners (cols, rows) as OpenCV does; the
        board has one more square each way, its first inner corner at
        ``origin_xy_m`` and its rows along ``angle_rad``. Anti-aliased by 4×4
        supersampling of the ray–plane intersection. Returns BGR uint8.
        """
        cols, rows = board_size
        if cols < 2 or rows < 2 or not square_m > 0:
            raise ValueError("board_size: needs ≥ 2 inner corners each way; square_m > 0")
        w, h = self.width, self.height
        plane = self.calibration.rays_to_plane(self._rays, z_m).reshape(h, w, 2)
        # Sub-pixel samples from the local Jacobian of the pixel → plane map.
        d_du = np.gradient(plane, axis=1)
        d_dv = np.gradient(plane, axis=0)
        c, s = math.cos(angle_rad), math.sin(angle_rad)
        ss = 4
        acc = np.zeros((h, w))
        for a in (np.arange(ss) + 0.5) / ss - 0.5:
            for b in (np.arange(ss) + 0.5) / ss - 0.5:
                pts = plane + a * d_du + b * d_dv
                dx, dy = pts[:, :, 0] - origin_xy_m[0], pts[:, :, 1] - origin_xy_m[1]
                bu = (c * dx + s * dy) / square_m + 1.0
                bv = (-s * dx + c * dy) / square_m + 1.0
                on = (bu >= 0) & (bu < cols + 1) & (bv >= 0) & (bv < rows + 1)
                black = ((np.floor(bu) + np.floor(bv)) % 2 == 0) & on
                acc += np.where(on, np.where(black, 20.0, 235.0), 120.0)
        img = acc / (ss * ss)
        return cv2.cvtColor(np.clip(img, 0, 255).astype(np.uint8), cv2.COLOR_GRAY2BGR)
