"""The paper's published numbers (Wu, Li, Feng, Du 2011), for side-by-side reports."""

from __future__ import annotations

TABLE1_TARGETS_DEG: tuple[int, ...] = (90, 180, 270, 360)
"""Experiment 1: rotate in place by these angles (counter-clockwise)."""

TABLE1_BEFORE_DEG: dict[int, float] = {90: 2.42, 180: 5.63, 270: 9.78, 360: 12.60}
"""Table 1, mean heading error with encoders only (the baseline), degrees."""

TABLE1_AFTER_DEG: dict[int, float] = {90: -1.90, 180: -0.52, 270: 1.36, 360: 0.28}
"""Table 1, mean heading error with gyro/encoder/compass fusion, degrees."""
