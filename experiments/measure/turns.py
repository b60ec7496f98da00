"""Turns between still segments against commanded angles (the paper's Table 1; pure).

With targets, ``relative_to="first"`` (the default) pairs
still segment k (k = 1, 2, ...) with ``targets[k − 1]`` and measures
``turn_k = θ(segment k) − θ(segment 0)``: the targets are cumulative from the
first still segment, e.g. 90, 180, 270, 360 for four 90° turns or for four
trials turned from one start. ``relative_to="previous"`` measures
``θ(segment k) − θ(segment k − 1)`` instead (each target a separate turn).
``error = turn − target``, counter-clockwise positive. Segments or targets
beyond the shorter list are reported as unmatched.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from experiments.measure.config import RELATIVE_TO


@dataclass(frozen=True)
class TurnRow:
    """One turn against its target.

    Attributes:
        segment: index of the still segment the turn ends in.
        target_rad: commanded turn, rad (counter-clockwise positive).
        turn_rad: measured turn, rad.
        error_rad: turn − target, rad.
    """

    segment: int
    target_rad: float
    turn_rad: float
    error_rad: float


@dataclass(frozen=True)
class TurnReport:
    """Turns against targets (Table 1 style).

    Attributes:
        relative_to: "first" (cumulative from still segment 0) or "previous".
        rows: the matched turns.
        unmatched_segments: indices of still segments without a target.
        unmatched_targets_rad: targets without a still segment, rad.
    """

    relative_to: str
    rows: tuple[TurnRow, ...]
    unmatched_segments: tuple[int, ...]
    unmatched_targets_rad: tuple[float, ...]

    @property
    def matched(self) -> bool:
        """Every segment after the first has a target and every target a segment."""
        return not self.unmatched_segments and not self.unmatched_targets_rad

    @property
    def mean_error_rad(self) -> float:
        """Mean signed error (Table 1's figure), rad; NaN without rows."""
        return float(np.mean([r.error_rad for r in self.rows])) if self.rows else math.nan

    @property
    def mean_abs_error_rad(self) -> float:
        """Mean |error|, rad; NaN without rows."""
        return (float(np.mean([abs(r.error_rad) for r in self.rows])) if self.rows
                else math.nan)


def turn_errors(headings_rad: Sequence[float], targets_rad: Sequence[float],
                relative_to: str = "first") -> TurnReport:
    """Turns between still-segment headings (unwrapped, rad, segment 0 first) against
    targets (module docstring): segment k ≥ 1 ↔ ``targets[k − 1]``."""
    if relative_to not in RELATIVE_TO:
        raise ValueError(f"relative_to: must be one of {RELATIVE_TO}, got {relative_to!r}")
    h = [float(v) for v in headings_rad]
    rows = []
    for k in range(1, min(len(h), len(targets_rad) + 1)):
        ref = h[0] if relative_to == "first" else h[k - 1]
        turn = h[k] - ref
        target = float(targets_rad[k - 1])
        rows.append(TurnRow(k, target, turn, turn - target))
    n = len(rows)
    return TurnReport(relative_to, tuple(rows), tuple(range(n + 1, len(h))),
                      tuple(float(v) for v in targets_rad[n:]))
