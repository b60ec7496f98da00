"""A straight run against its initial heading and its best-fit line (the paper's Fig. 4).

The initial heading is the mean over the first
``initial_window_s`` of the track (outliers left out, as for a segment); the
heading error is ``θu − θ_initial``.
The lateral deviation is the signed distance from the best-fit line through
all positions (total least squares: through the centroid along the principal
axis, oriented from the first to the last position; positive to the left of
the travel direction); the deviation from the start line (through the initial
position along the initial heading, the paper's "lateral displacement") is
reported beside it. Max |·| and RMS of each.

Kind "auto" takes a straight run when the positions extend at least
``straight_min_length_m`` along their principal axis and the heading spans
at most ``straight_max_heading_span_rad``; turns otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from experiments.measure.config import MeasureConfig, MeasureError
from experiments.measure.segments import pose_stats
from experiments.measure.track import PoseTrack


@dataclass(frozen=True)
class StraightRun:
    """A straight run measured against its initial heading and its best-fit line.

    Attributes:
        initial_heading_rad: mean heading over the initial window, rad (unwrapped).
        initial_x_m, initial_y_m: mean position over the initial window, m.
        line_x_m, line_y_m: a point of the best-fit line (the centroid), m.
        line_direction_rad: its direction, from the first towards the last position, rad.
        length_m: extent of the positions along the line, m.
        heading_error_rad: θu − initial heading per sample, rad (N,).
        lateral_m: signed distance from the best-fit line per sample, m, + to the left (N,).
        start_lateral_m: signed distance from the start line per sample, m (N,).
    """

    initial_heading_rad: float
    initial_x_m: float
    initial_y_m: float
    line_x_m: float
    line_y_m: float
    line_direction_rad: float
    length_m: float
    heading_error_rad: np.ndarray
    lateral_m: np.ndarray
    start_lateral_m: np.ndarray

    @property
    def max_abs_heading_error_rad(self) -> float:
        """max |heading error|, rad."""
        return float(np.max(np.abs(self.heading_error_rad)))

    @property
    def rms_heading_error_rad(self) -> float:
        """RMS heading error, rad."""
        return float(math.sqrt(np.mean(self.heading_error_rad ** 2)))

    @property
    def max_abs_lateral_m(self) -> float:
        """max |lateral deviation from the best-fit line|, m."""
        return float(np.max(np.abs(self.lateral_m)))

    @property
    def rms_lateral_m(self) -> float:
        """RMS lateral deviation from the best-fit line, m."""
        return float(math.sqrt(np.mean(self.lateral_m ** 2)))

    @property
    def max_abs_start_lateral_m(self) -> float:
        """max |lateral deviation from the start line|, m."""
        return float(np.max(np.abs(self.start_lateral_m)))

    @property
    def rms_start_lateral_m(self) -> float:
        """RMS lateral deviation from the start line, m."""
        return float(math.sqrt(np.mean(self.start_lateral_m ** 2)))


def principal_axis(x_m: np.ndarray, y_m: np.ndarray) -> tuple[float, float, float, float]:
    """Total-least-squares line through points: (centroid x, centroid y, direction rad
    oriented from the first point towards the last, extent along it m)."""
    xy = np.column_stack([x_m, y_m]).astype(np.float64)
    c = xy.mean(axis=0)
    d = xy - c
    _, _, vt = np.linalg.svd(d, full_matrices=False)
    u = vt[0]
    if float(np.dot(xy[-1] - xy[0], u)) < 0.0:
        u = -u
    along = d @ u
    return float(c[0]), float(c[1]), math.atan2(float(u[1]), float(u[0])), float(np.ptp(along))


def straight_run(track: PoseTrack, initial_window_s: float = 0.25) -> StraightRun:
    """Heading error and lateral deviations of a straight run (module docstring)."""
    if len(track) < 3:
        raise MeasureError(f"straight run: needs at least 3 measured frames, got {len(track)}")
    init = pose_stats(track, float(track.t_s[0]), float(track.t_s[0]) + initial_window_s)
    cx, cy, direction, length = principal_axis(track.x_m, track.y_m)
    # Left normal of a direction φ is (−sin φ, cos φ).
    lateral = -(track.x_m - cx) * math.sin(direction) + (track.y_m - cy) * math.cos(direction)
    h0 = init.theta_rad
    start_lateral = (-(track.x_m - init.x_m) * math.sin(h0)
                     + (track.y_m - init.y_m) * math.cos(h0))
    return StraightRun(h0, init.x_m, init.y_m, cx, cy, direction, length,
                       track.theta_rad - h0, lateral, start_lateral)


def choose_kind(track: PoseTrack, config: MeasureConfig) -> str:
    """"straight" or "turns" from the track's shape (module docstring)."""
    if len(track) < 3:
        return "turns"
    length = principal_axis(track.x_m, track.y_m)[3]
    span = float(np.ptp(track.theta_rad))
    straight = (length >= config.straight_min_length_m
                and span <= config.straight_max_heading_span_rad)
    return "straight" if straight else "turns"
