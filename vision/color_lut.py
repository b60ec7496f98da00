"""Colour classification by lookup table, as SSL-Vision thresholds through its YUV LUT.

A profile's HSV boxes are evaluated once for every one of the 2²⁴ BGR
colours (through OpenCV's own BGR→HSV conversion, so the table decides
exactly as the boxes do); a frame is then classified with one table lookup
per pixel, without converting it to HSV.
"""

from __future__ import annotations

import functools

import cv2
import numpy as np
from numba import njit


@functools.lru_cache(maxsize=1)
def all_colors_hsv() -> np.ndarray:
    """HSV (OpenCV 8-bit) of every BGR colour, shape (2²⁴, 3), index ``b<<16 | g<<8 | r``."""
    idx = np.arange(1 << 24, dtype=np.uint32)
    bgr = np.empty((1 << 24, 3), np.uint8)
    bgr[:, 0] = idx >> 16
    bgr[:, 1] = (idx >> 8) & 0xFF
    bgr[:, 2] = idx & 0xFF
    return cv2.cvtColor(bgr.reshape(4096, 4096, 3), cv2.COLOR_BGR2HSV).reshape(-1, 3)


@njit(cache=True)
def _build(hsv: np.ndarray, boxes: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """Bit i of entry c is set when colour c's HSV lies in box i.

    ``boxes`` rows: h_min, h_max, s_min, s_max, v_min, v_max (h_min > h_max wraps).
    """
    n = hsv.shape[0]
    out = np.zeros(n, np.uint8)
    for c in range(n):
        h = hsv[c, 0]
        s = hsv[c, 1]
        v = hsv[c, 2]
        bits = 0
        for i in range(boxes.shape[0]):
            h0, h1 = boxes[i, 0], boxes[i, 1]
            in_h = (h >= h0 or h <= h1) if h0 > h1 else (h0 <= h <= h1)
            if in_h and boxes[i, 2] <= s <= boxes[i, 3] and boxes[i, 4] <= v <= boxes[i, 5]:
                bits |= 1 << i
        out[c] = bits
    return out


def build_lut(boxes: tuple[tuple[int, int, int, int, int, int], ...]) -> np.ndarray:
    """The class-bit table (2²⁴ uint8) of HSV boxes given in class-bit order."""
    return _build(all_colors_hsv(), np.array(boxes, dtype=np.int64).reshape(-1, 6))


@njit(cache=True)
def lookup(frame: np.ndarray, lut: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """``out[v, u] = lut[b<<16 | g<<8 | r]`` for a BGR uint8 frame."""
    for v in range(frame.shape[0]):
        for u in range(frame.shape[1]):
            out[v, u] = lut[(np.int64(frame[v, u, 0]) << 16) | (np.int64(frame[v, u, 1]) << 8)
                            | np.int64(frame[v, u, 2])]
