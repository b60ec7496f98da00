"""A small overhead-camera renderer for vision tests (not the lead's simulator renderer).

Draws a lab floor, a green field with white lines, robots (dark body with the
flat front, the SSL standard pattern on top at robot height) and balls through
a :class:`CameraCalibration` (pinhole + distortion), on a canvas ``supersample``
times finer, then downsamples with ``cv2.INTER_AREA``, so edges are
anti-aliased with the exact area coverage. Every outline is a world-space
polygon projected point by point, so distortion and parallax are exact up to
the polygon's sampling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from vision.calibration import CameraCalibration
from vision.pattern import FRONT_FLAT_M, ID_TABLE, pattern_dots

BALL_RADIUS_M = 0.0215
ROBOT_RADIUS_M = 0.09

BGR = tuple[int, int, int]


@dataclass(frozen=True)
class Palette:
    """Colours of the rendered scene, BGR."""

    floor: BGR = (120, 125, 130)
    carpet: BGR = (40, 120, 35)
    line: BGR = (235, 235, 235)
    top: BGR = (35, 35, 38)
    blue: BGR = (220, 120, 20)
    yellow: BGR = (20, 220, 240)
    pink: BGR = (180, 60, 255)
    green: BGR = (70, 230, 80)
    orange: BGR = (0, 128, 255)


SHADES = Palette(floor=(90, 110, 140), carpet=(50, 105, 45), line=(220, 225, 230),
                 top=(50, 48, 45), blue=(200, 90, 30), yellow=(40, 200, 215),
                 pink=(150, 40, 230), green=(90, 210, 40), orange=(20, 100, 240))
"""A second palette: other paper, other light (darker carpet, warmer floor, duller prints)."""


@dataclass(frozen=True)
class SynthRobot:
    """A robot to draw: pose on the marker plane; ``hidden`` corners are not drawn."""

    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float
    hidden: tuple[int, ...] = ()


@dataclass(frozen=True)
class Scene:
    """What to draw: robots, balls (centre x, y on the floor, m) and the field size."""

    robots: tuple[SynthRobot, ...] = ()
    balls: tuple[tuple[float, float], ...] = ()
    field_length_m: float = 5.0
    field_width_m: float = 3.0
    lines: bool = True
    extra: tuple[tuple[BGR, np.ndarray], ...] = field(default_factory=tuple)


class Canvas:
    """A supersampled canvas that fills world polygons projected through a calibration."""

    def __init__(self, calibration: CameraCalibration, supersample: int, background: BGR):
        self.calibration = calibration
        self.ss = supersample
        self.image = np.empty((calibration.image_height * supersample,
                               calibration.image_width * supersample, 3), np.uint8)
        self.image[:] = background

    def fill_world(self, points_xy_m: np.ndarray, z_m: float | np.ndarray,
                   color: BGR) -> None:
        """Fill the polygon of world points (N, 2) on the plane z (or per-point z)."""
        pts = np.asarray(points_xy_m, dtype=np.float64)
        z = np.broadcast_to(np.asarray(z_m, dtype=np.float64), (len(pts),))
        px = self.calibration.project(np.column_stack([pts, z]))
        self.fill_pixels(px, color)

    def fill_pixels(self, px: np.ndarray, color: BGR) -> None:
        """Fill a polygon given in image pixels (N, 2) of the output image."""
        canvas = (px + 0.5) * self.ss - 0.5
        fixed = np.round(canvas * 16.0).astype(np.int32)
        cv2.fillPoly(self.image, [fixed], color, lineType=cv2.LINE_8, shift=4)

    def fill_convex_hull(self, px: np.ndarray, color: BGR) -> None:
        """Fill the convex hull of image pixels (N, 2)."""
        hull = cv2.convexHull(px.astype(np.float32)).reshape(-1, 2).astype(np.float64)
        self.fill_pixels(hull, color)

    def result(self) -> np.ndarray:
        """The image at output resolution (area-averaged)."""
        c = self.calibration
        return cv2.resize(self.image, (c.image_width, c.image_height),
                          interpolation=cv2.INTER_AREA)


def circle_xy(x_m: float, y_m: float, r_m: float, n: int = 64) -> np.ndarray:
    """Points on a circle, (n, 2)."""
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    return np.column_stack([x_m + r_m * np.cos(t), y_m + r_m * np.sin(t)])


def rectangle_xy(x0: float, y0: float, x1: float, y1: float, step_m: float = 0.05) -> np.ndarray:
    """A rectangle's outline sampled every ``step_m`` (so distortion bends its edges)."""
    def edge(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        n = max(2, math.ceil(float(np.linalg.norm(b - a)) / step_m))
        s = np.linspace(0.0, 1.0, n, endpoint=False)[:, None]
        return a + s * (b - a)
    c = [np.array(p, dtype=np.float64) for p in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
    return np.vstack([edge(c[i], c[(i + 1) % 4]) for i in range(4)])


def robot_outline_xy(x_m: float, y_m: float, theta_rad: float, n: int = 72) -> np.ndarray:
    """The robot's top outline: a circle of radius 90 mm cut by the flat front at 55 mm."""
    half = math.acos(FRONT_FLAT_M / ROBOT_RADIUS_M)
    t = np.linspace(half, 2.0 * math.pi - half, n)
    fwd = ROBOT_RADIUS_M * np.cos(t)
    left = ROBOT_RADIUS_M * np.sin(t)
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    return np.column_stack([x_m + c * fwd - s * left, y_m + s * fwd + c * left])


DEFAULT_PALETTE = Palette()


def render(calibration: CameraCalibration, scene: Scene, palette: Palette = DEFAULT_PALETTE,
           robot_height_m: float = 0.14, supersample: int = 4, noise_std: float = 1.0,
           seed: int = 0) -> np.ndarray:
    """Render ``scene`` as the camera of ``calibration`` sees it (BGR uint8)."""
    cv = Canvas(calibration, supersample, palette.floor)
    half_l, half_w = scene.field_length_m / 2.0, scene.field_width_m / 2.0
    cv.fill_world(rectangle_xy(-half_l, -half_w, half_l, half_w), 0.0, palette.carpet)
    if scene.lines:
        lw = 0.01
        inner = half_l - 0.25, half_w - 0.25
        for x0, y0, x1, y1 in ((-inner[0], -inner[1] - lw, inner[0], -inner[1] + lw),
                               (-inner[0], inner[1] - lw, inner[0], inner[1] + lw),
                               (-inner[0] - lw, -inner[1], -inner[0] + lw, inner[1]),
                               (inner[0] - lw, -inner[1], inner[0] + lw, inner[1]),
                               (-lw, -inner[1], lw, inner[1])):
            cv.fill_world(rectangle_xy(x0, y0, x1, y1, 0.05), 0.0, palette.line)
        ring_out, ring_in = circle_xy(0, 0, 0.5 + lw, 128), circle_xy(0, 0, 0.5 - lw, 128)
        cv.fill_world(ring_out, 0.0, palette.line)
        cv.fill_world(ring_in, 0.0, palette.carpet)
    for color, poly in scene.extra:
        cv.fill_world(poly, 0.0, color)
    for bx, by in scene.balls:
        cv.fill_world(circle_xy(bx, by, BALL_RADIUS_M, 48), BALL_RADIUS_M, palette.orange)
    colors = {"blue": palette.blue, "yellow": palette.yellow, "pink": palette.pink,
              "green": palette.green}
    inset = 0.5 / supersample  # fillPoly covers boundary pixels: shrink by half a canvas px
    for r in scene.robots:
        outline = robot_outline_xy(r.x_m, r.y_m, r.theta_rad)
        top = calibration.project(np.column_stack([outline, np.full(len(outline),
                                                                    robot_height_m)]))
        bottom = calibration.project(np.column_stack([outline, np.zeros(len(outline))]))
        cv.fill_convex_hull(np.vstack([top, bottom]), palette.top)
        for k, dot in enumerate(pattern_dots(r.team, r.robot_id, r.x_m, r.y_m, r.theta_rad)):
            if k > 0 and (k - 1) in r.hidden:
                continue
            mpp = calibration.meters_per_pixel(dot.x_m, dot.y_m, robot_height_m)
            radius = max(dot.radius_m - inset * mpp, 1e-4)
            cv.fill_world(circle_xy(dot.x_m, dot.y_m, radius, 48), robot_height_m,
                          colors[dot.color])
    image = cv.result()
    if noise_std > 0:
        rng = np.random.default_rng(seed)
        noisy = image.astype(np.float32) + rng.normal(0.0, noise_std, image.shape)
        image = np.clip(np.round(noisy), 0, 255).astype(np.uint8)
    return image


def lab_camera(width: int = 780, height: int = 580, focal_px: float = 560.0,
               height_m: float = 4.0, k1: float = -0.22, k2: float = 0.06,
               tilt_rad: float = 0.0, camera_x_m: float = 0.0) -> CameraCalibration:
    """The paper's lab camera: 4 m above a 5 m × 3 m floor, moderate barrel distortion."""
    return CameraCalibration.looking_down(width, height, focal_px, (camera_x_m, 0.0, height_m),
                                          tilt_rad=tilt_rad, dist_coeffs=(k1, k2, 0, 0, 0))


def robot_grid(rng: np.random.Generator, nx: int, ny: int, half_l: float, half_w: float,
               teams: tuple[str, ...] = ("blue", "yellow")) -> tuple[SynthRobot, ...]:
    """Robots on an nx × ny grid spanning ±half_l × ±half_w, random ids, teams and headings."""
    robots = []
    for i, x in enumerate(np.linspace(-half_l, half_l, nx)):
        for j, y in enumerate(np.linspace(-half_w, half_w, ny)):
            robots.append(SynthRobot(teams[(i + j) % len(teams)],
                                     int(rng.integers(0, len(ID_TABLE))),
                                     float(x + rng.uniform(-0.02, 0.02)),
                                     float(y + rng.uniform(-0.02, 0.02)),
                                     float(rng.uniform(-math.pi, math.pi))))
    return tuple(robots)
