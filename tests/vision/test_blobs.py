"""Blobs: regions, size filters, sub-pixel centroids, back-projection."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from tests.vision.synth import Canvas, Scene, circle_xy, lab_camera, render, robot_grid
from vision.blobs import BlobSet, SizeFilter, find_blobs, to_plane
from vision.colors import COLOR_NAMES, DEFAULT_PROFILE, classify
from vision.pattern import pattern_dots
from vision.types import Blob

CAMERA = lab_camera()
SIZE = SizeFilter(4.0, 400.0)


def _matched(blobs, truth_px, colors):
    """Per truth dot: (dx, dy, area) of the nearest blob of its colour."""
    out = []
    for (tx, ty), c in zip(truth_px, colors, strict=True):
        sel = np.flatnonzero(blobs.color == COLOR_NAMES.index(c))
        d = np.hypot(blobs.x[sel] - tx, blobs.y[sel] - ty)
        j = sel[np.argmin(d)]
        out.append((blobs.x[j] - tx, blobs.y[j] - ty, blobs.area[j]))
    return np.array(out)


@pytest.fixture(scope="module")
def rendered():
    robots = robot_grid(np.random.default_rng(7), 6, 4, 2.3, 1.3)
    frame = render(CAMERA, Scene(robots), seed=7)
    dots = [d for r in robots for d in pattern_dots(r.team, r.robot_id, r.x_m, r.y_m,
                                                    r.theta_rad)]
    truth = CAMERA.project(np.array([[d.x_m, d.y_m, 0.14] for d in dots]))
    return frame, dots, truth


def test_sub_pixel_centroids_of_rendered_dots(rendered):
    """Anti-aliased 5–7 px dots over the whole distorted image: ≈ 0.03 px RMS."""
    frame, dots, truth = rendered
    masks = classify(frame, DEFAULT_PROFILE)
    blobs = find_blobs(frame, masks, SIZE)
    assert len(blobs) == len(dots)  # one blob per dot, nothing else
    err = _matched(blobs, truth, [d.color for d in dots])
    rms = math.sqrt(np.mean(err[:, 0] ** 2 + err[:, 1] ** 2))
    assert rms < 0.06
    assert np.abs(err[:, :2]).max() < 0.3
    # The quantised centroid of the thresholded mask is much worse.
    *_, centroids = cv2.connectedComponentsWithStats(
        cv2.compare(masks.bits, 0, cv2.CMP_GT))
    binary = []
    for tx, ty in truth:
        k = 1 + np.argmin(np.hypot(centroids[1:, 0] - tx, centroids[1:, 1] - ty))
        binary.append(np.hypot(centroids[k, 0] - tx, centroids[k, 1] - ty))
    assert math.sqrt(np.mean(np.square(binary))) > 2.0 * rms


def test_area_is_the_covered_area(rendered):
    frame, dots, truth = rendered
    blobs = find_blobs(frame, classify(frame, DEFAULT_PROFILE), SIZE)
    err = _matched(blobs, truth, [d.color for d in dots])
    expected = np.array([math.pi * (d.radius_m / CAMERA.meters_per_pixel(d.x_m, d.y_m, 0.14))
                         ** 2 for d in dots])
    rel = err[:, 2] / expected - 1.0
    assert abs(np.median(rel)) < 0.04
    assert np.percentile(np.abs(rel), 95) < 0.1  # a few dots touch a white field line


def test_size_and_shape_filters_drop_specks_lines_and_regions():
    cal = lab_camera()
    canvas = Canvas(cal, 4, (30, 30, 30))
    for x, y, r in ((-1.0, 0.0, 0.02), (0.0, 0.0, 0.002), (1.0, 0.0, 0.3)):
        canvas.fill_world(circle_xy(x, y, r), 0.14, (220, 120, 20))  # dot, speck, disc
    canvas.fill_world(np.array([[-1.5, 0.8], [1.5, 0.8], [1.5, 0.83], [-1.5, 0.83]]), 0.0,
                      (220, 120, 20))  # a thin line
    frame = canvas.result()
    blobs = find_blobs(frame, classify(frame, DEFAULT_PROFILE), SizeFilter(6.0, 200.0))
    assert len(blobs) == 1
    px = cal.project(np.array([[-1.0, 0.0, 0.14]]))[0]
    assert math.hypot(blobs.x[0] - px[0], blobs.y[0] - px[1]) < 0.05


def test_size_filter_from_dot_diameter():
    f = SizeFilter.for_dot_diameter(6.0, 8.0)
    assert f.min_area_px == pytest.approx(0.3 * math.pi * 9.0)
    assert f.max_area_px == pytest.approx(2.5 * math.pi * 16.0)
    with pytest.raises(ValueError, match="min_area_px"):
        SizeFilter(10.0, 5.0)


def test_empty_masks_give_no_blobs():
    frame = np.full((100, 120, 3), 40, np.uint8)
    blobs = find_blobs(frame, classify(frame, DEFAULT_PROFILE), SIZE)
    assert len(blobs) == 0 and blobs.to_blobs() == ()


def test_to_plane_back_projects_and_scales(rendered):
    frame, _, _ = rendered
    blobs = to_plane(find_blobs(frame, classify(frame, DEFAULT_PROFILE), SIZE), CAMERA, 0.14)
    xy = CAMERA.pixels_to_plane(np.column_stack([blobs.x, blobs.y]), 0.14)
    assert np.allclose(np.column_stack([blobs.x_m, blobs.y_m]), xy, atol=1e-9)
    for k in (0, len(blobs) // 2, len(blobs) - 1):
        assert blobs.m_per_px[k] == pytest.approx(
            CAMERA.meters_per_pixel(blobs.x_m[k], blobs.y_m[k], 0.14), rel=0.02)
    records = blobs.to_blobs()
    assert isinstance(records[0], Blob) and records[0].x_m == pytest.approx(blobs.x_m[0])
    back = BlobSet.from_blobs(records)
    assert np.allclose(back.x, blobs.x) and np.array_equal(back.color, blobs.color)


@pytest.mark.parametrize(("gap_m", "tolerance_px"), [(0.0, 0.25), (0.005, 0.06)])
def test_dot_next_to_a_white_line_keeps_its_centre(gap_m, tolerance_px):
    """A third colour near the dot (a field line) is gated out of the weights."""
    cal = lab_camera()
    for k in range(4):
        x0, y0 = 0.37 * k, 0.009 * k
        canvas = Canvas(cal, 4, (40, 120, 35))
        y_line = y0 + 0.02 + gap_m
        canvas.fill_world(np.array([[x0 - 0.5, y_line], [x0 + 0.5, y_line],
                                    [x0 + 0.5, y_line + 0.03], [x0 - 0.5, y_line + 0.03]]), 0.14,
                          (235, 235, 235))
        canvas.fill_world(circle_xy(x0, y0, 0.02), 0.14, (180, 60, 255))
        frame = canvas.result()
        blobs = find_blobs(frame, classify(frame, DEFAULT_PROFILE), SIZE)
        pink = np.flatnonzero(blobs.color == COLOR_NAMES.index("pink"))
        assert len(pink) == 1
        px = cal.project(np.array([[x0, y0, 0.14]]))[0]
        assert math.hypot(blobs.x[pink[0]] - px[0], blobs.y[pink[0]] - px[1]) < tolerance_px
