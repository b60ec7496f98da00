"""The 2²⁴-entry class table and its compiled lookup: the fast path for long runs.

:func:`vision.color_lut.classify_bits` costs one ``cvtColor`` pass plus three ``LUT``
and two ``AND`` passes per frame, and nothing to set up. A table with one entry per
BGR colour classifies a frame with one gather per pixel and no HSV conversion (≈ 0.6 of
a ``cvtColor`` pass), but costs ≈ 0.2 s to build and the numba import to run. This
module builds that table *from the per-channel tables* —

    table[b<<16 | g<<8 | r] = T_H[h] & T_S[s] & T_V[v],   (h, s, v) = cvtColor((b, g, r))

over every colour at once, so it holds exactly the per-channel decision — and looks
frames up in it. :func:`vision.colors.classify` switches to it once a profile has
classified :data:`vision.colors.FULL_TABLE_AFTER_FRAMES` frames: short runs start fast,
long runs go fast, and both give the same bits.
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit

from vision.color_lut import all_colors_bgr


def full_table(tables: np.ndarray) -> np.ndarray:
    """The (2²⁴,) uint8 class table of per-channel ``tables`` ((3, 256, 1), H, S, V)."""
    h, s, v = cv2.split(cv2.cvtColor(all_colors_bgr(), cv2.COLOR_BGR2HSV))
    bits = cv2.LUT(h, tables[0])
    cv2.bitwise_and(bits, cv2.LUT(s, tables[1]), dst=bits)
    cv2.bitwise_and(bits, cv2.LUT(v, tables[2]), dst=bits)
    return bits.reshape(-1)


@njit(cache=True, nogil=True)
def _lookup(frame: np.ndarray, table: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    for v in range(frame.shape[0]):
        for u in range(frame.shape[1]):
            out[v, u] = table[(np.int64(frame[v, u, 0]) << 16)
                              | (np.int64(frame[v, u, 1]) << 8) | np.int64(frame[v, u, 2])]


def lookup_bits(frame_bgr: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Class bits (H × W uint8) of a contiguous BGR uint8 frame: ``table[b<<16|g<<8|r]``."""
    out = np.empty(frame_bgr.shape[:2], np.uint8)
    _lookup(frame_bgr, table, out)
    return out
