"""What the pipeline left out and why (vision.rejects), and the overlay (vision.draw)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from tests.vision.synth import Scene, SynthRobot, render
from tests.vision.test_real_photos import DATA
from vision.calibration import CameraCalibration
from vision.colors import DEFAULT_PROFILE
from vision.draw import REJECT_BGR, ROBOT_BGR, draw_overlay, heading_in_image
from vision.pipeline import VisionPipeline
from vision.rejects import undecoded_reason
from vision.types import RobotDetection

CAMERA = CameraCalibration.looking_down(780, 580, 560.0, (0.0, 0.0, 4.0),
                                        dist_coeffs=(-0.22, 0.06, 0.0005, -0.0003, 0.0))
LAB = CameraCalibration(*(getattr(CAMERA, f) for f in (
    "image_width", "image_height", "camera_matrix", "dist_coeffs", "rvec", "tvec")),
    field_name="lab")


@pytest.fixture(scope="module")
def scene_frame():
    """Robots (one with three corners hidden), a ball on the field and one beyond the
    lab's right wall."""
    robots = (SynthRobot("blue", 3, -1.0, 0.6, 0.5), SynthRobot("yellow", 10, 1.0, -0.6, 2.0),
              SynthRobot("blue", 7, 0.3, 0.2, -1.0, hidden=(0, 1, 2)),
              SynthRobot("yellow", 5, -1.2, -0.8, 1.0, hidden=(3,)))
    return render(CAMERA, Scene(robots, ((0.5, -0.3), (2.66, 0.0))), seed=11)


@pytest.mark.parametrize("calibration", [None, CAMERA, LAB], ids=["pixels", "metric", "lab"])
def test_asking_for_rejections_changes_no_detection(scene_frame, calibration):
    plain = VisionPipeline(calibration, DEFAULT_PROFILE).process(scene_frame, 3, 0.05)
    rejected = []
    explained = VisionPipeline(calibration, DEFAULT_PROFILE).process(scene_frame, 3, 0.05,
                                                                     rejected=rejected)
    assert explained == plain
    assert all(r.kind in ("blob", "robot", "ball") and r.reason for r in rejected)


def test_each_stage_says_why(scene_frame):
    rejected = []
    det = VisionPipeline(LAB, DEFAULT_PROFILE).process(scene_frame, rejected=rejected)
    # The ball beyond the right wall: stage 5, at the ball's pixel.
    off = [r for r in rejected if r.reason == "off the field"]
    assert det.rejected_off_field == len(off) == 1 and off[0].kind == "ball"
    ball_px = CAMERA.project(np.array([[2.66, 0.0, 0.0215]]))[0]
    assert math.hypot(off[0].pixel_x - ball_px[0], off[0].pixel_y - ball_px[1]) < 2.0
    # The robot with one corner left: its centre dot is no robot, near its true centre.
    lone = [r for r in rejected if r.kind == "robot"]
    assert [r.reason for r in lone] == ["fewer than 2 corner dots fit"]
    centre = CAMERA.project(np.array([[0.3, 0.2, 0.14]]))[0]
    assert math.hypot(lone[0].pixel_x - centre[0], lone[0].pixel_y - centre[1]) < 2.0
    assert lone[0].color == "blue"
    # The robot with three corners is found, without an ID, and says why.
    unnamed = [r for r in det.robots if r.robot_id is None]
    assert len(unnamed) == 1 and undecoded_reason(unnamed[0]) == "3 of 4 corners"
    assert {r.robot_id for r in det.robots} == {3, 10, None}


def test_undecoded_reasons():
    def robot(corners, robot_id=None):
        return RobotDetection("blue", robot_id, 0.0, 0.0, corners, 0.5)

    assert undecoded_reason(robot(("pink", "pink", "green", "pink"), 0)) is None
    assert undecoded_reason(robot((None, None, None, None))) == "corners ambiguous"
    assert undecoded_reason(robot(("pink", None, "green", None))) == "2 of 4 corners"
    assert undecoded_reason(robot(("pink", "pink", "green", "pink"))) == "fit residual too high"


def test_blob_filters_name_the_failing_bound():
    from vision.blobs import SizeFilter, blob_rejections

    size = SizeFilter(10.0, 100.0, max_aspect=2.0, min_fill=0.5)
    color = np.zeros(4, np.int64)
    area = np.array([5.0, 500.0, 40.0, 40.0])
    bw, bh = np.array([3.0, 25.0, 20.0, 9.0]), np.array([3.0, 25.0, 4.0, 9.0])
    out = blob_rejections(color, np.arange(4.0), np.zeros(4), area, bw, bh, size,
                          np.ones(4, bool))
    assert [r.reason.split(" (")[0] for r in out] == ["too small", "too large", "elongated",
                                                      "not a disc"]
    assert out[0].radius_px == pytest.approx(math.sqrt(5.0 / math.pi))


def test_overlay_draws_robots_headings_and_rejections(scene_frame):
    rejected = []
    det = VisionPipeline(LAB, DEFAULT_PROFILE).process(scene_frame, rejected=rejected)
    before = scene_frame.copy()
    out = draw_overlay(scene_frame, det, rejected, LAB)
    assert np.array_equal(scene_frame, before) and out.shape == scene_frame.shape
    white = np.all(out == ROBOT_BGR, axis=2)
    red = np.all(np.abs(out.astype(int) - REJECT_BGR) <= 10, axis=2)
    for r in det.robots:
        ring = white[round(r.pixel_y) - 40:round(r.pixel_y) + 41,
                     round(r.pixel_x) - 40:round(r.pixel_x) + 41]
        assert ring.sum() > 30
    for rej in rejected:
        cx, cy = round(rej.pixel_x), round(rej.pixel_y)
        assert red[cy - 12:cy + 13, cx - 12:cx + 13].sum() > 10
    # The heading arrow: white pixels ahead of robot 3, not behind it.
    r3 = next(r for r in det.robots if r.robot_id == 3)
    u = heading_in_image(r3, det.blobs, LAB)
    assert u is not None
    expected = CAMERA.project(np.array([[r3.x_m, r3.y_m, 0.14],
                                        [r3.x_m + 0.1 * math.cos(0.5),
                                         r3.y_m + 0.1 * math.sin(0.5), 0.14]]))
    d = expected[1] - expected[0]
    assert math.degrees(math.acos(np.dot(u, d / np.linalg.norm(d)))) < 2.0


def test_heading_without_a_calibration_follows_the_pattern(scene_frame):
    det = VisionPipeline(None, DEFAULT_PROFILE).process(scene_frame)
    for r, theta in ((3, 0.5), (10, 2.0)):
        robot = next(d for d in det.robots if d.robot_id == r)
        u = heading_in_image(robot, det.blobs)
        assert u is not None
        # Looking down, image x is world x and image y is world −y.
        assert math.degrees(abs(math.atan2(-u[1], u[0]) - theta)) < 4.0


@pytest.mark.claims
@pytest.mark.skipif(not DATA.is_dir(), reason="real field photos not available")
def test_lab_photo_overlay_is_the_same_detection():
    image = cv2.imread(str(DATA / "lab-field-lights-on.jpg"))
    plain = VisionPipeline(None).process(image)
    rejected = []
    explained = VisionPipeline(None).process(image, rejected=rejected)
    assert explained == plain and len(rejected) > 0
    assert not np.array_equal(draw_overlay(image, explained, rejected), image)
