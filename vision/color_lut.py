"""Colour classification by per-channel tables, as CMVision (SSL-Vision's thresholder) does.

A class is a box ``H ∈ [h0, h1] × S ∈ [s0, s1] × V ∈ [v0, v1]`` in OpenCV's 8-bit HSV, so
"the pixel is in class i" is the AND of three one-channel tests. Each channel gets one
256-entry table whose entry ``x`` has bit i set when ``x`` lies in class i's interval on
that channel (the hue interval may wrap through 0), and a frame is classified by

    hsv = cvtColor(frame, BGR2HSV);  bits = T_H[h] & T_S[s] & T_V[v]

(``cv2.cvtColor``, three ``cv2.LUT`` and two ``cv2.bitwise_and`` passes), which decides
exactly as the boxes do for every one of the 2²⁴ colours (a test checks them all). The
tables are 768 bytes, built in microseconds; the cost per frame does not depend on how
many distinct colours the frame holds (a 2²⁴-entry table would, through cache misses
on a noisy camera image).
"""

from __future__ import annotations

import cv2
import numpy as np

MAX_CLASSES = 8
"""Classes that fit the uint8 bit image."""


def channel_tables(boxes: tuple[tuple[int, int, int, int, int, int], ...]) -> np.ndarray:
    """The (3, 256, 1) uint8 tables (H, S, V) of HSV boxes given in class-bit order (a
    column per table: ``cv2.LUT`` takes a 256 × 1 table without converting it).

    ``boxes`` rows: h_min, h_max, s_min, s_max, v_min, v_max (bounds included;
    h_min > h_max wraps through 0).
    """
    if len(boxes) > MAX_CLASSES:
        raise ValueError(f"channel_tables: at most {MAX_CLASSES} classes, got {len(boxes)}")
    x = np.arange(256)
    tables = np.zeros((3, 256, 1), np.uint8)
    for i, (h0, h1, s0, s1, v0, v1) in enumerate(boxes):
        in_h = ((x >= h0) | (x <= h1)) if h0 > h1 else ((x >= h0) & (x <= h1))
        for channel, inside in enumerate((in_h, (x >= s0) & (x <= s1), (x >= v0) & (x <= v1))):
            tables[channel, inside, 0] |= np.uint8(1 << i)
    return tables


def classify_bits(frame_bgr: np.ndarray, tables: np.ndarray) -> np.ndarray:
    """Class bits (H × W uint8) of a BGR uint8 frame: ``T_H[h] & T_S[s] & T_V[v]``."""
    h, s, v = cv2.split(cv2.cvtColor(frame_bgr, cv2.COLOR_BGR2HSV))
    bits = cv2.LUT(h, tables[0])
    cv2.bitwise_and(bits, cv2.LUT(s, tables[1]), dst=bits)
    cv2.bitwise_and(bits, cv2.LUT(v, tables[2]), dst=bits)
    return bits


def all_colors_bgr() -> np.ndarray:
    """Every BGR colour once, as a 4096 × 4096 image (entry ``b<<16 | g<<8 | r`` at row
    ``b·16 + g // 16``, column ``(g mod 16)·256 + r``), for exhaustive checks."""
    levels = np.arange(256, dtype=np.uint8)
    bgr = np.empty((256, 256, 256, 3), np.uint8)
    bgr[..., 0] = levels[:, None, None]
    bgr[..., 1] = levels[None, :, None]
    bgr[..., 2] = levels[None, None, :]
    return bgr.reshape(4096, 4096, 3)
