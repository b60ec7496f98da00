"""Colour classes: thresholds, classification, the profile file (automatic calibration:
test_color_autocal.py)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from tests.vision.synth import Scene, SynthRobot, lab_camera, render
from vision.colors import (
    COLOR_NAMES,
    DEFAULT_PROFILE,
    ColorProfile,
    ColorProfileError,
    HsvRange,
    classify,
)
from vision.pattern import pattern_dots

CAMERA = lab_camera()
ROBOTS = (SynthRobot("blue", 3, -1.2, 0.5, 0.3), SynthRobot("yellow", 12, 0.8, -0.4, 2.0),
          SynthRobot("blue", 8, 1.9, 1.1, -1.0), SynthRobot("yellow", 9, -2.0, -1.2, -2.5))
BALL = (0.2, 0.9)


def dot_pixels(robots, height=0.14):
    """(colour, pixel) of every dot centre."""
    out = []
    for r in robots:
        for d in pattern_dots(r.team, r.robot_id, r.x_m, r.y_m, r.theta_rad):
            px = CAMERA.project(np.array([[d.x_m, d.y_m, height]]))[0]
            out.append((d.color, px))
    return out


def truth_check(masks, robots, ball):
    """Each dot centre in its own class and no other; the ball centre orange."""
    for color, px in dot_pixels(robots):
        x, y = round(px[0]), round(px[1])
        for c in COLOR_NAMES:
            assert (masks.of(c)[y, x] > 0) == (c == color), (color, c, px)
    bx, by = CAMERA.project(np.array([[ball[0], ball[1], 0.0215]]))[0]
    assert masks.orange[round(by), round(bx)] > 0


def test_hsv_range_validates_and_wraps():
    with pytest.raises(ColorProfileError, match="h_min"):
        HsvRange(180, 10, 0, 255, 0, 255)
    with pytest.raises(ColorProfileError, match="s_min"):
        HsvRange(0, 10, 200, 100, 0, 255)
    with pytest.raises(ColorProfileError, match="integer"):
        HsvRange(0, 10.5, 0, 255, 0, 255)  # type: ignore[arg-type]
    red = HsvRange(170, 5, 50, 255, 50, 255)
    assert red.wraps
    hsv = np.array([[175, 100, 100], [3, 100, 100], [90, 100, 100], [175, 20, 100]])
    assert red.contains(hsv).tolist() == [True, True, False, False]


@pytest.mark.parametrize("scene", ["dark", "carpet", "random"])
def test_classify_matches_the_boxes_exactly(scene):
    """All classification paths (whole planes; the carpet's class on whole planes and the
    rest pixel by pixel; all pixel by pixel) equal the plain box test."""
    rng = np.random.default_rng(5)
    frame = rng.integers(0, 256, (60, 80, 3), dtype=np.uint8)
    some = rng.random((60, 80)) < 0.98
    if scene == "dark":  # a dark red floor: no class's hue, few pixels pass any floor
        frame[some] = (0, 0, 20)
    elif scene == "carpet":  # a green carpet (the green class's hue) with noise
        frame[some] = np.clip(np.array([40, 120, 35]) + rng.normal(0, 12, (some.sum(), 3)),
                              0, 255).astype(np.uint8)
    profile = DEFAULT_PROFILE.with_range("pink", HsvRange(150, 176, 40, 250, 30, 240))
    if scene == "random":
        profile = profile.with_range("orange", HsvRange(3, 20, 0, 255, 0, 200))
    masks = classify(frame, profile)
    hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
    for c in COLOR_NAMES:
        expected = profile.range_of(c).contains(hsv)
        assert np.array_equal(masks.of(c) > 0, expected), c
        assert masks.of(c).dtype == np.uint8 and set(np.unique(masks.of(c))) <= {0, 255}


def test_classify_rejects_non_bgr_input():
    for bad in (np.zeros((10, 10), np.uint8), np.zeros((10, 10, 4), np.uint8),
                np.zeros((10, 10, 3), np.float32), [[1, 2, 3]]):
        with pytest.raises(ValueError, match="frame"):
            classify(bad, DEFAULT_PROFILE)  # type: ignore[arg-type]


def test_profile_file_round_trip_and_errors(tmp_path):
    path = tmp_path / "colors.yaml"
    profile = DEFAULT_PROFILE.with_range("pink", HsvRange(160, 4, 70, 250, 90, 255))
    profile.save(path)
    assert ColorProfile.load(path) == profile
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)  # plain OpenCV YAML
    assert int(fs.getNode("pink").getNode("h_max").real()) == 4
    fs.release()
    text = path.read_text().replace("   v_max: 255\n", "", 1)
    broken = tmp_path / "broken.yaml"
    broken.write_text(text)
    with pytest.raises(ColorProfileError, match=r"blue\.v_max"):
        ColorProfile.load(broken)
    with pytest.raises(OSError, match="no such file"):
        ColorProfile.load(tmp_path / "absent.yaml")
    with pytest.raises(ValueError, match="color"):
        DEFAULT_PROFILE.range_of("purple")


def test_default_profile_on_saturated_prints():
    frame = render(CAMERA, Scene(ROBOTS, (BALL,)), seed=1)
    masks = classify(frame, DEFAULT_PROFILE)
    truth_check(masks, ROBOTS, BALL)
    carpet = CAMERA.project(np.array([[0.5, -1.0, 0.0]]))[0]
    assert masks.bits[round(carpet[1]), round(carpet[0])] == 0
