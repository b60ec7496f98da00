"""Robots and balls outside the field are left out and counted: the walls of the
calibrated field, or the carpet found in an uncalibrated image."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from tests.vision.synth import Scene, SynthRobot, render
from tests.vision.test_real_photos import DATA, LABELS_PX, _check
from vision.calibration import CameraCalibration
from vision.colors import DEFAULT_PROFILE, ColorProfile, HsvRange
from vision.detect import (
    CARPET_MARGIN,
    DEFAULT_FIELD,
    OFF_FIELD_MARGIN_M,
    find_carpet,
    reject_off_field,
)
from vision.field import Field
from vision.pipeline import VisionPipeline
from vision.types import BallDetection, RobotDetection

CAMERA = CameraCalibration.looking_down(780, 580, 560.0, (0.0, 0.0, 4.0),
                                        dist_coeffs=(-0.22, 0.06, 0.0005, -0.0003, 0.0))
LAB = CameraCalibration(*(getattr(CAMERA, f) for f in (
    "image_width", "image_height", "camera_matrix", "dist_coeffs", "rvec", "tvec")),
    field_name="lab")

# The profile the automatic calibration found in the lights-on photo when the issue was
# filed: with it the photo shows 20 "balls" (fixed here so that the off-field rule is
# tested, whatever the automatic calibration does).
LIGHTS_ON_PROFILE = ColorProfile(
    blue=HsvRange(97, 109, 112, 255, 104, 255), yellow=HsvRange(28, 38, 200, 255, 104, 255),
    pink=HsvRange(159, 172, 80, 255, 112, 255), green=HsvRange(53, 71, 96, 255, 208, 247),
    orange=HsvRange(16, 27, 136, 255, 192, 231))
REAL_BALLS_PX = [(153.0, 635.3), (1519.0, 380.2), (1110.7, 1037.3)]
"""The three balls on the lights-on photo's field: in the left goal, right of centre, and
at the bottom wall."""


def _robot(x_m, y_m, px=(10.0, 10.0)) -> RobotDetection:
    return RobotDetection("blue", 1, px[0], px[1], ("pink",) * 4, 1.0, x_m, y_m, 0.0)


def _ball(x_m, y_m, px=(10.0, 10.0)) -> BallDetection:
    return BallDetection(px[0], px[1], 50.0, 1.0, x_m, y_m)


def test_calibrated_rule_is_the_walls_plus_a_margin():
    lab = Field.lab()  # walls at |x| = 2.5, |y| = 1.5
    edge = 2.5 + OFF_FIELD_MARGIN_M
    robots = (_robot(0.0, 0.0), _robot(edge - 1e-6, 0.0), _robot(edge + 1e-3, 0.0),
              _robot(0.0, -1.5 - OFF_FIELD_MARGIN_M - 0.01), _robot(math.nan, 0.0),
              _robot(None, None))
    balls = (_ball(2.4, 1.4), _ball(-3.0, 0.0), _ball(math.inf, 0.0))
    kept_r, kept_b, off_r, off_b = reject_off_field(robots, balls, field=lab)
    assert kept_r == (robots[0], robots[1], robots[5]) and off_r == 3
    assert kept_b == (balls[0],) and off_b == 2
    division_b = Field.division_b()  # walls at 4.8 × 3.3
    assert reject_off_field(robots[:4], balls[:2], field=division_b)[2:] == (0, 0)
    assert reject_off_field(robots, balls)[2:] == (0, 0)  # no field, no carpet: all kept


def test_carpet_rule_is_the_hull_plus_a_margin():
    hull = np.array([[100.0, 100.0], [900.0, 100.0], [900.0, 500.0], [100.0, 500.0]])
    margin = CARPET_MARGIN * 1000
    robots = (_robot(None, None, (500, 300)), _robot(None, None, (100 - margin + 1, 300)),
              _robot(None, None, (100 - margin - 1, 300)))
    balls = (_ball(None, None, (950, 300)), _ball(None, None, (899, 499)))
    kept_r, kept_b, off_r, off_b = reject_off_field(robots, balls, carpet=hull,
                                                    image_size=(1000, 600))
    assert kept_r == robots[:2] and off_r == 1 and kept_b == balls[1:] and off_b == 1


def test_pipeline_field_comes_from_the_calibration_then_the_caller_then_the_default():
    assert VisionPipeline(LAB, DEFAULT_PROFILE, field=Field.division_b()).field == Field.lab()
    assert VisionPipeline(CAMERA, DEFAULT_PROFILE, field=Field.division_b()).field == \
        Field.division_b()
    assert VisionPipeline(CAMERA, DEFAULT_PROFILE).field == DEFAULT_FIELD == Field.division_a()
    assert VisionPipeline(None, DEFAULT_PROFILE).field is None


@pytest.fixture(scope="module")
def lab_frame():
    """A rendered lab (5 × 3 m carpet on a grey floor) with robots near the walls and a
    ball; a second ball lies on the floor beyond the right wall, still in the view."""
    robots = (SynthRobot("blue", 3, -2.38, 1.38, 0.5), SynthRobot("yellow", 10, 2.38, -1.38, 2.0),
              SynthRobot("blue", 7, 0.3, 0.2, -1.0), SynthRobot("yellow", 0, -1.0, -1.3, 3.0))
    return render(CAMERA, Scene(robots, ((2.40, 1.40), (2.66, 0.0))), seed=4)


def test_frames_lose_nothing_on_the_field(lab_frame):
    default = VisionPipeline(CAMERA).process(lab_frame)
    assert len(default.robots) == 4 and len(default.balls) == 2
    assert default.rejected_off_field == 0
    uncalibrated = VisionPipeline(None).process(lab_frame)
    assert len(uncalibrated.robots) == 4 and uncalibrated.rejected_robots == 0
    # The ball on the floor beyond the carpet is off the field to the carpet rule too.
    assert len(uncalibrated.balls) == 1 and uncalibrated.rejected_balls == 1


def test_the_ball_beyond_the_named_fields_wall_is_rejected(lab_frame):
    det = VisionPipeline(LAB).process(lab_frame)
    assert len(det.robots) == 4 and det.rejected_robots == 0
    assert [round(b.x_m, 1) for b in det.balls] == [2.4] and det.rejected_balls == 1
    assert det.rejected_off_field == 1


def test_carpet_of_a_rendered_frame_and_none_without_one(lab_frame):
    hull = find_carpet(lab_frame)
    assert hull is not None
    area = cv2.contourArea(hull.astype(np.float32).reshape(-1, 1, 2))
    inside = CAMERA.project(np.array([[-2.5, -1.5, 0.0], [2.5, 1.5, 0.0]]))
    expected = abs(np.prod(inside[1] - inside[0]))
    assert area == pytest.approx(expected, rel=0.08)  # the carpet, seen with distortion
    assert find_carpet(np.full((100, 100, 3), 128, np.uint8)) is None
    assert find_carpet(np.zeros((2, 2, 3), np.uint8)) is None


@pytest.mark.skipif(not DATA.is_dir(), reason=f"real field photos not available ({DATA})")
def test_lab_photo_keeps_the_robots_and_drops_the_floor_box_and_shoe():
    name = "lab-field-lights-on.jpg"
    det = VisionPipeline(None, LIGHTS_ON_PROFILE).process(cv2.imread(str(DATA / name)))
    _check([(r.team, r.pixel_x, r.pixel_y) for r in det.robots], LABELS_PX[name])
    assert det.rejected_robots == 0
    assert det.rejected_balls == 17
    kept = sorted((round(b.pixel_x, 1), round(b.pixel_y, 1)) for b in det.balls)
    assert len(kept) == 3
    for (x, y), (lx, ly) in zip(kept, sorted(REAL_BALLS_PX), strict=True):
        assert math.hypot(x - lx, y - ly) < 2.0


@pytest.mark.skipif(not DATA.is_dir(), reason=f"real field photos not available ({DATA})")
@pytest.mark.parametrize("name", sorted(LABELS_PX))
def test_lab_photos_with_automatic_colours_reject_no_robot(name):
    image = cv2.imread(str(DATA / name))
    det = VisionPipeline(None).process(image)
    _check([(r.team, r.pixel_x, r.pixel_y) for r in det.robots], LABELS_PX[name])
    assert det.rejected_robots == 0
    hull = find_carpet(image)
    assert hull is not None
    contour = hull.astype(np.float32).reshape(-1, 1, 2)
    margin = CARPET_MARGIN * max(image.shape[:2])
    assert all(cv2.pointPolygonTest(contour, (b.pixel_x, b.pixel_y), True) >= -margin
               for b in det.balls)
