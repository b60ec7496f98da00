"""Automatic colour calibration (vision.color_autocal): every marker class found, and no
pixel of the carpet or the floor in any class.

The set-up frames are the ones ``smallsize reproduce`` calibrates from
(:func:`experiments.rig.lab_color_profile`: both teams, IDs 0–3 each, and a ball, seen by
the simulated lab camera with all its imperfections), one camera per seed. Before the fix
(see :func:`vision.color_autocal.auto_calibrate`) 37 of the 40 seeds 0–39 had such pixels
(carpet noise in green on 29, the floor in yellow and orange, up to 609 false balls), and
the 40-seed check failed on all but seeds 8 and 34.
Runtime (measured on 2 shared cores under load): ≈ 1.7 s per seed (building the renderer,
calibrating, detecting); the main suite runs two of the seeds (3.3 s), the claims tier all
40 (73 s). The lab photos take ≈ 3.5 s each (calibrating a 1920 × 1080 frame).
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from sim2d import Field
from sim2d.camera import BallView, CameraParams, FrameRenderer, RobotView
from tests.vision.synth import SHADES, Palette, Scene, render
from tests.vision.test_colors import BALL, CAMERA, ROBOTS, dot_pixels, truth_check
from vision.calibration import CameraCalibration
from vision.color_autocal import auto_calibrate
from vision.colors import COLOR_NAMES, classify
from vision.pattern import pattern_dots
from vision.pipeline import VisionPipeline

PHOTOS = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "real-field-photos"

# --------------------------------------------------------------- synthetic frames


@pytest.mark.parametrize("palette", [Palette(), SHADES])
def test_auto_calibration_finds_every_class_and_not_the_carpet(palette):
    frame = render(CAMERA, Scene(ROBOTS, (BALL,)), palette, seed=2)
    profile = auto_calibrate(frame)
    masks = classify(frame, profile)
    truth_check(masks, ROBOTS, BALL)
    # Beyond the dots nothing is classified: carpet, lines, floor and robot tops are not.
    marked = cv2.countNonZero(masks.bits)
    dots_px = sum(np.pi * (0.025 if c in ("blue", "yellow") else 0.02) ** 2
                  for c, _ in dot_pixels(ROBOTS)) / CAMERA.meters_per_pixel(0, 0, 0.14) ** 2
    assert marked < 1.6 * dots_px + 40


def test_auto_calibration_rejects_a_bright_green_carpet_and_lines():
    """A carpet close to the marker green (brighter, same hue) stays out of the green class."""
    palette = Palette(carpet=(60, 170, 50), line=(250, 250, 250))
    frame = render(CAMERA, Scene(ROBOTS, (BALL,)), palette, seed=3)
    profile = auto_calibrate(frame)
    masks = classify(frame, profile)
    truth_check(masks, ROBOTS, BALL)
    assert cv2.countNonZero(masks.green) < 400  # 16 corner dots of ≈ 25 px


def test_auto_calibration_of_an_empty_field_classifies_nothing():
    frame = render(CAMERA, Scene(), seed=4)
    profile = auto_calibrate(frame)
    assert cv2.countNonZero(classify(frame, profile).bits) < 50


# ------------------------------------------------------------ the simulated camera


def _near(calib: CameraCalibration, robots: list[RobotView], balls: list[BallView],
          height_m: float = 0.14) -> np.ndarray:
    """255 on the image of every robot (0.12 m around its centre, floor to top) and ball
    (0.05 m); what is left is carpet, floor and wall tops."""
    near = np.zeros((calib.image_height, calib.image_width), np.uint8)
    t = np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)
    for x, y, r, top in ([(v.x_m, v.y_m, 0.12, height_m) for v in robots]
                         + [(b.x_m, b.y_m, 0.05, 0.043) for b in balls]):
        ring = np.column_stack([x + r * np.cos(t), y + r * np.sin(t)])
        px = np.vstack([calib.project(np.column_stack([ring, np.full(len(t), z)]))
                        for z in (0.0, top)])
        hull = cv2.convexHull(np.round(px).astype(np.int32))
        cv2.fillConvexPoly(near, hull, 255)
    return near


def test_auto_calibration_keeps_carpet_specks_out_of_every_class():
    """A camera whose white balance pushes the carpet's hue against the marker green:
    noise must not leave carpet pixels in any class (they clump into false corners)."""
    from vision.blobs import SizeFilter, find_blobs

    calib = CameraCalibration.looking_down(780, 580, 560.0, (0.0, 0.0, 4.0),
                                           dist_coeffs=(-0.22, 0.06, 0.0005, -0.0003, 0.0))
    robot = RobotView("yellow", 6, 0.8, -0.4, 1.0)
    away = cv2.bitwise_not(_near(calib, [robot], []))
    for seed in (6, 7, 8, 9):
        frame = FrameRenderer(calib, Field.lab(), seed=seed).render([robot])
        masks = classify(frame, auto_calibrate(frame))
        assert cv2.countNonZero(cv2.bitwise_and(masks.bits, away)) == 0, seed
        greens = [b for b in find_blobs(frame, masks, SizeFilter(5.0, 120.0)).to_blobs()
                  if b.color == "green"]
        assert len(greens) == 3  # ID 6 has three green dots


def _set_up_scene(field: Field) -> tuple[list[RobotView], list[BallView]]:
    """The scene of :func:`experiments.rig.lab_color_profile`."""
    hx, hy = 0.6 * field.half_length_m, 0.5 * field.half_width_m
    robots = [RobotView(team, rid, -hx + (2 * hx) * (rid + 4 * (team == "yellow")) / 7,
                        hy if team == "blue" else -hy, 0.4 * rid)
              for team in ("blue", "yellow") for rid in range(4)]
    return robots, [BallView(0.0, 0.0)]


def _check_set_up_frame(seed: int) -> None:
    """Seed ``seed``'s camera: nothing but the markers and the ball in any class, every
    dot centre in its own class, and the pipeline finds the 8 robots, the ball and no
    other blob."""
    params, field = CameraParams(), Field.lab()
    calib = params.calibration()
    robots, balls = _set_up_scene(field)
    renderer = FrameRenderer(calib, field, imperfections=params.imperfections, seed=seed)
    frame = renderer.render(robots, balls, rng=np.random.default_rng(7))
    profile = auto_calibrate(frame)
    masks = classify(frame, profile)
    away = cv2.bitwise_not(_near(calib, robots, balls))
    stray = {c: cv2.countNonZero(cv2.bitwise_and(masks.of(c), away)) for c in COLOR_NAMES}
    assert stray == dict.fromkeys(COLOR_NAMES, 0), (seed, stray)
    for r in robots:
        for dot in pattern_dots(r.team, r.robot_id, r.x_m, r.y_m, r.theta_rad):
            (u, v), = calib.project(np.array([[dot.x_m, dot.y_m, 0.14]]))
            assert masks.bits[round(v), round(u)] == 1 << COLOR_NAMES.index(dot.color), seed
    det = VisionPipeline(calib, profile).process(frame)
    assert sorted((d.team, d.robot_id) for d in det.robots) == sorted(
        (r.team, r.robot_id) for r in robots), seed
    assert len(det.balls) == 1 and len(det.blobs) == 8 * 5 + 1, (seed, len(det.blobs))


@pytest.mark.parametrize("seed", [4, 38])
def test_set_up_frames_have_only_markers_in_the_classes(seed):
    """Two of the seeds that failed before: 38 (480 carpet pixels in green), 4 (the lit
    floor taken for a ball: 20 214 floor pixels in orange, 459 false balls)."""
    _check_set_up_frame(seed)


@pytest.mark.claims
@pytest.mark.parametrize("seed", range(40))
def test_set_up_frames_have_only_markers_in_the_classes_over_40_seeds(seed):
    _check_set_up_frame(seed)


# --------------------------------------------------------------------- real photos


def _carpet(image: np.ndarray, robots_px: list[tuple[float, float]]) -> np.ndarray:
    """The photo's bare carpet: where a 31-px median is carpet green (eroded 15 px off
    lines, goals and walls) and a 7-px median too (eroded 4 px: balls and line edges
    out; single pixels do not move a median), 70 px away from every robot centre."""
    def green(k: int, hue: tuple[int, int], s_min: int, erode_px: int) -> np.ndarray:
        hsv = cv2.cvtColor(cv2.medianBlur(image, k), cv2.COLOR_BGR2HSV)
        mask = cv2.inRange(hsv, (hue[0], s_min, 0), (hue[1], 255, 255))
        se = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * erode_px + 1,) * 2)
        return cv2.erode(mask, se)

    carpet = cv2.bitwise_and(green(31, (35, 95), 80, 15), green(7, (30, 100), 40, 4))
    for x, y in robots_px:
        cv2.circle(carpet, (round(x), round(y)), 70, 0, -1)
    return carpet


@pytest.mark.skipif(not PHOTOS.is_dir(), reason=f"real field photos not available ({PHOTOS})")
@pytest.mark.parametrize("name", ["lab-field-lights-on.jpg", "lab-field-lights-off.jpg"])
def test_lab_photos_keep_the_carpet_out_of_every_class(name):
    from tests.vision.test_real_photos import LABELS_PX

    image = cv2.imread(str(PHOTOS / name))
    carpet = _carpet(image, LABELS_PX[name])
    assert cv2.countNonZero(carpet) > 0.6 * image.shape[0] * image.shape[1]
    masks = classify(image, auto_calibrate(image))
    stray = {c: cv2.countNonZero(cv2.bitwise_and(masks.of(c), carpet)) for c in COLOR_NAMES}
    assert stray == dict.fromkeys(COLOR_NAMES, 0)
