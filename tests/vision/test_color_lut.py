"""Per-channel tables classify exactly as the HSV boxes do."""

import cv2
import numpy as np
import pytest

from vision.color_lut import all_colors_bgr, channel_tables, classify_bits
from vision.colors import COLOR_NAMES, DEFAULT_PROFILE, ColorProfile, HsvRange, classify

WRAPPING = ColorProfile(blue=HsvRange(170, 10, 50, 255, 40, 255),
                        yellow=HsvRange(0, 179, 0, 255, 0, 255),
                        pink=HsvRange(5, 5, 7, 7, 9, 9),
                        green=HsvRange(179, 0, 0, 0, 255, 255),
                        orange=HsvRange(100, 20, 30, 200, 0, 255))


def _reference_bits(bgr: np.ndarray, profile: ColorProfile) -> np.ndarray:
    hsv = cv2.cvtColor(bgr, cv2.COLOR_BGR2HSV)
    bits = np.zeros(bgr.shape[:2], np.uint8)
    for i, color in enumerate(COLOR_NAMES):
        bits |= profile.range_of(color).contains(hsv).astype(np.uint8) << i
    return bits


@pytest.mark.parametrize("profile", [DEFAULT_PROFILE, WRAPPING], ids=["default", "wrapping"])
def test_random_colours_are_classified_as_the_boxes_say(profile):
    rng = np.random.default_rng(3)
    bgr = rng.integers(0, 256, (512, 1024, 3), dtype=np.uint8)
    bits = classify(bgr, profile).bits
    assert np.array_equal(bits, _reference_bits(bgr, profile))
    assert len(np.unique(bits)) >= 4  # several classes and their overlaps are present


@pytest.mark.claims
@pytest.mark.parametrize("profile", [DEFAULT_PROFILE, WRAPPING], ids=["default", "wrapping"])
def test_every_colour_is_classified_as_the_boxes_say(profile):
    bgr = all_colors_bgr()
    assert np.array_equal(classify(bgr, profile).bits, _reference_bits(bgr, profile))


def test_tables_set_one_bit_per_class_interval():
    tables = channel_tables(((10, 20, 0, 255, 100, 200), (170, 5, 30, 40, 0, 255)))
    assert tables.shape == (3, 256, 1) and tables.dtype == np.uint8
    tables = tables[:, :, 0]
    assert np.flatnonzero(tables[0] & 1).tolist() == list(range(10, 21))
    assert np.flatnonzero(tables[0] & 2).tolist() == list(range(0, 6)) + list(range(170, 256))
    assert np.flatnonzero(tables[1] & 2).tolist() == list(range(30, 41))
    assert np.flatnonzero(tables[2] & 1).tolist() == list(range(100, 201))
    with pytest.raises(ValueError, match="at most 8"):
        channel_tables(((0, 1, 0, 1, 0, 1),) * 9)


def test_a_strided_frame_is_classified_like_its_copy():
    rng = np.random.default_rng(4)
    big = rng.integers(0, 256, (64, 96, 3), dtype=np.uint8)
    view = big[::2, 1::3]
    assert np.array_equal(classify_bits(np.ascontiguousarray(view),
                                        channel_tables(((0, 179, 50, 255, 50, 255),))),
                          classify(view, ColorProfile(*(HsvRange(0, 179, 50, 255, 50, 255),)
                                                      * 5)).bits & 1)


def test_the_full_table_holds_the_channel_decision_for_every_colour():
    from vision.color_lut_full import full_table

    for profile in (DEFAULT_PROFILE, WRAPPING):
        tables = channel_tables(tuple(
            (r.h_min, r.h_max, r.s_min, r.s_max, r.v_min, r.v_max)
            for r in (profile.range_of(c) for c in COLOR_NAMES)))
        assert np.array_equal(full_table(tables),
                              classify_bits(all_colors_bgr(), tables).reshape(-1))


@pytest.mark.parametrize("profile", [DEFAULT_PROFILE, WRAPPING], ids=["default", "wrapping"])
def test_classify_gives_the_same_bits_before_and_after_it_switches_to_the_full_table(
        profile, monkeypatch):
    import vision.colors as colors

    monkeypatch.setattr(colors, "FULL_TABLE_AFTER_PIXELS", 3 * 256 * 320)
    monkeypatch.setattr(colors, "_pixels_seen", {})
    rng = np.random.default_rng(5)
    frames = [rng.integers(0, 256, (256, 320, 3), dtype=np.uint8) for _ in range(6)]
    frames.append(np.ascontiguousarray(frames[0][:, ::-1]))
    for k, frame in enumerate(frames):
        assert np.array_equal(classify(frame, profile).bits,
                              _reference_bits(frame, profile)), k
    assert colors._pixels_seen[profile] == 3 * 256 * 320  # it stopped counting: switched
