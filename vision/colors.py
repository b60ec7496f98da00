"""Colour classes of the markers and the ball: thresholds, profile files, classification.

Colour space: OpenCV's 8-bit HSV (``cv2.COLOR_BGR2HSV``): H in 0–179 (degrees / 2),
S and V in 0–255. Each class is a box ``H ∈ [h_min, h_max]`` (wrapping through 0
when ``h_min > h_max``) × ``S ∈ [s_min, s_max]`` × ``V ∈ [v_min, v_max]``. HSV
because printed marker colours differ mainly in hue while light level and paper
move S and V far more, so a hue interval with saturation/value floors is a
faithful, readable threshold (SSL-Vision's YUV boxes work too, but are harder
to set by hand).

Classification (:func:`classify`) decides exactly as the boxes do, through one
table lookup per pixel and HSV channel (:mod:`vision.color_lut`); the result
(:class:`ColorMasks`) holds one bit per class per pixel and gives each class's uint8
0/255 mask.

A profile is written by hand, loaded from its YAML file (:meth:`ColorProfile.load`)
or fitted to one frame by :func:`vision.color_autocal.auto_calibrate`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, fields, replace
from pathlib import Path

import cv2
import numpy as np

from vision.color_lut import channel_tables, classify_bits
from vision.errors import InputError
from vision.filestorage import StorageReader, open_for_writing

COLOR_NAMES: tuple[str, ...] = ("blue", "yellow", "pink", "green", "orange")
"""The colour classes, in the order masks and profiles list them."""

HUE_MAX = 179
"""Largest hue value of OpenCV's 8-bit HSV (hue = degrees / 2)."""


class ColorProfileError(InputError):
    """A colour profile file or value that cannot be used (names the key)."""


def _check_int(name: str, value: object, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ColorProfileError(f"{name}: must be an integer, got {value!r}")
    if not 0 <= int(value) <= hi:
        raise ColorProfileError(f"{name}: must be in 0–{hi}, got {value!r}")
    return int(value)


@dataclass(frozen=True, slots=True)
class HsvRange:
    """One colour class's box in OpenCV 8-bit HSV.

    Attributes:
        h_min, h_max: hue interval, 0–179; ``h_min > h_max`` wraps through 0
            (e.g. 170..5 for red).
        s_min, s_max: saturation interval, 0–255.
        v_min, v_max: value (brightness) interval, 0–255.
    """

    h_min: int
    h_max: int
    s_min: int
    s_max: int
    v_min: int
    v_max: int

    def __post_init__(self) -> None:
        for f in fields(self):
            hi = HUE_MAX if f.name.startswith("h_") else 255
            object.__setattr__(self, f.name, _check_int(f.name, getattr(self, f.name), hi))
        if self.s_min > self.s_max:
            raise ColorProfileError(f"s_min {self.s_min} > s_max {self.s_max}")
        if self.v_min > self.v_max:
            raise ColorProfileError(f"v_min {self.v_min} > v_max {self.v_max}")

    @property
    def wraps(self) -> bool:
        """True when the hue interval passes through 0/179."""
        return self.h_min > self.h_max

    def contains(self, hsv: np.ndarray) -> np.ndarray:
        """Boolean array: which HSV triples (..., 3) fall in the box (for tests and tools)."""
        h, s, v = (np.asarray(hsv)[..., i].astype(np.int32) for i in range(3))
        in_h = ((h >= self.h_min) | (h <= self.h_max)) if self.wraps else (
            (h >= self.h_min) & (h <= self.h_max))
        return in_h & (s >= self.s_min) & (s <= self.s_max) & (v >= self.v_min) & (
            v <= self.v_max)


@dataclass(frozen=True, slots=True)
class ColorProfile:
    """Thresholds of the five colour classes (see the module docstring for the space)."""

    blue: HsvRange
    yellow: HsvRange
    pink: HsvRange
    green: HsvRange
    orange: HsvRange

    def range_of(self, color: str) -> HsvRange:
        """The box of ``color`` (one of :data:`COLOR_NAMES`)."""
        if color not in COLOR_NAMES:
            raise ValueError(f"color: must be one of {COLOR_NAMES}, got {color!r}")
        return getattr(self, color)

    def with_range(self, color: str, rng: HsvRange) -> ColorProfile:
        """A copy with ``color``'s box replaced."""
        self.range_of(color)
        return replace(self, **{color: rng})

    # ------------------------------------------------------------------ files

    def save(self, path: str | Path) -> None:
        """Write OpenCV FileStorage YAML: one map per colour with h/s/v min/max."""
        fs = open_for_writing(path)
        fs.write("color_space", "OpenCV HSV 8-bit (H 0-179, S 0-255, V 0-255)")
        for color in COLOR_NAMES:
            rng = self.range_of(color)
            fs.startWriteStruct(color, cv2.FileNode_MAP)
            for f in fields(rng):
                fs.write(f.name, int(getattr(rng, f.name)))
            fs.endWriteStruct()
        fs.release()

    @classmethod
    def load(cls, path: str | Path) -> ColorProfile:
        """Read a profile written by :meth:`save`.

        Raises:
            vision.errors.MissingInputError: the file does not exist.
            ColorProfileError: anything else that makes it unusable, named in one line: not
                FileStorage, a missing colour or key, a value that is not an integer in
                range (0–179 for hue, 0–255 otherwise), a min above its max.
        """
        ranges = {}
        with StorageReader(path, "colour profile", ColorProfileError) as r:
            for color in COLOR_NAMES:
                node = r.node(color)
                if node is None or not node.isMap():
                    raise ColorProfileError(f"{path}: missing key '{color}' (a map of "
                                            "h/s/v min/max)")
                values = {f.name: r.integer(f"{color}.{f.name}", 0,
                                            HUE_MAX if f.name.startswith("h_") else 255)
                          for f in fields(HsvRange)}
                try:
                    ranges[color] = HsvRange(**values)
                except ColorProfileError as exc:
                    raise ColorProfileError(f"{path}: '{color}': {exc}") from None
        return cls(**ranges)


DEFAULT_PROFILE = ColorProfile(
    blue=HsvRange(90, 130, 100, 255, 70, 255),
    yellow=HsvRange(21, 38, 110, 255, 110, 255),
    pink=HsvRange(140, 178, 80, 255, 110, 255),
    green=HsvRange(40, 88, 90, 255, 170, 255),
    orange=HsvRange(3, 20, 130, 255, 120, 255),
)
"""Saturated printed colours under even light: pure hues with high S and V; green needs
V ≥ 170 so a typical (darker) green carpet is not green."""


@dataclass(frozen=True)
class ColorMasks:
    """The colour classes of every pixel of one frame.

    Attributes:
        bits: uint8 image; bit i is set where the pixel is in class ``COLOR_NAMES[i]``.
    """

    bits: np.ndarray

    def of(self, color: str) -> np.ndarray:
        """uint8 mask of ``color``: 255 in the class, 0 elsewhere."""
        if color not in COLOR_NAMES:
            raise ValueError(f"color: must be one of {COLOR_NAMES}, got {color!r}")
        bit = 1 << COLOR_NAMES.index(color)
        return cv2.compare(cv2.bitwise_and(self.bits, bit), 0, cv2.CMP_GT)

    @property
    def blue(self) -> np.ndarray:
        """Mask of the blue class."""
        return self.of("blue")

    @property
    def yellow(self) -> np.ndarray:
        """Mask of the yellow class."""
        return self.of("yellow")

    @property
    def pink(self) -> np.ndarray:
        """Mask of the pink class."""
        return self.of("pink")

    @property
    def green(self) -> np.ndarray:
        """Mask of the green class."""
        return self.of("green")

    @property
    def orange(self) -> np.ndarray:
        """Mask of the orange class."""
        return self.of("orange")

def check_bgr(frame_bgr: np.ndarray) -> None:
    """ValueError unless ``frame_bgr`` is an H × W × 3 uint8 array."""
    if not isinstance(frame_bgr, np.ndarray):
        raise ValueError(f"frame: expected a numpy BGR image, got {type(frame_bgr).__name__}")
    if frame_bgr.ndim != 3 or frame_bgr.shape[2] != 3 or frame_bgr.dtype != np.uint8:
        raise ValueError(f"frame: expected an H×W×3 uint8 BGR image, got shape "
                         f"{frame_bgr.shape} dtype {frame_bgr.dtype}")
    if frame_bgr.shape[0] < 2 or frame_bgr.shape[1] < 2:
        raise ValueError(f"frame: image too small ({frame_bgr.shape[1]}×{frame_bgr.shape[0]})")


@functools.lru_cache(maxsize=16)
def _tables(profile: ColorProfile) -> np.ndarray:
    """The profile's per-channel class tables (:func:`vision.color_lut.channel_tables`)."""
    boxes = []
    for color in COLOR_NAMES:
        r = profile.range_of(color)
        boxes.append((r.h_min, r.h_max, r.s_min, r.s_max, r.v_min, r.v_max))
    tables = channel_tables(tuple(boxes))
    tables.flags.writeable = False
    return tables


FULL_TABLE_AFTER_PIXELS = 50_000_000
"""Pixels a profile classifies through its per-channel tables before :func:`classify`
builds its 2²⁴-entry table (≈ 110 frames of 780 × 580; :mod:`vision.color_lut_full`):
the table costs ≈ 0.2 s and the numba import once, and saves ≈ 1.5 ``cvtColor`` passes
on every later frame. The bits are the same either way."""

_pixels_seen: dict[ColorProfile, int] = {}


@functools.lru_cache(maxsize=2)
def _full_table(profile: ColorProfile) -> np.ndarray:
    from vision.color_lut_full import full_table

    table = full_table(_tables(profile))
    table.flags.writeable = False
    return table


def use_full_table(profile: ColorProfile) -> None:
    """Build ``profile``'s 2²⁴-entry table now and classify with it from here on (what a
    long run reaches after :data:`FULL_TABLE_AFTER_PIXELS`; benches time that steady
    state)."""
    _full_table(profile)
    _pixels_seen[profile] = max(_pixels_seen.get(profile, 0), FULL_TABLE_AFTER_PIXELS)


def classify(frame_bgr: np.ndarray, profile: ColorProfile) -> ColorMasks:
    """Classes of every pixel: bit i where the pixel's HSV lies in class i's box.

    Exactly the boxes' decision, computed as the AND of one table lookup per HSV channel
    (:mod:`vision.color_lut`), the way SSL-Vision's CMVision thresholds; once the profile
    has classified :data:`FULL_TABLE_AFTER_PIXELS` pixels, by one lookup per pixel in
    the 2²⁴-entry table built from those channel tables (the same bits, faster).
    """
    check_bgr(frame_bgr)
    frame = np.ascontiguousarray(frame_bgr)
    seen = _pixels_seen.get(profile, 0)
    if seen >= FULL_TABLE_AFTER_PIXELS:
        from vision.color_lut_full import lookup_bits

        return ColorMasks(lookup_bits(frame, _full_table(profile)))
    if len(_pixels_seen) >= 64 and profile not in _pixels_seen:
        _pixels_seen.clear()  # bounded: profiles fitted per clip come and go
    _pixels_seen[profile] = seen + frame.shape[0] * frame.shape[1]
    return ColorMasks(classify_bits(frame, _tables(profile)))
