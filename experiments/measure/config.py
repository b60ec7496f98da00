"""What ``smallsize measure`` can be asked for, and its thresholds (SI units)."""

from __future__ import annotations

import math
from dataclasses import dataclass

KINDS: tuple[str, ...] = ("auto", "turns", "straight")
RELATIVE_TO: tuple[str, ...] = ("first", "previous")


class MeasureError(ValueError):
    """The video cannot give the requested measurement (the message says why)."""



@dataclass(frozen=True)
class MeasureConfig:
    """Thresholds of :func:`measure_track` (SI units; defaults for 60 fps SSL cameras).

    Attributes:
        max_speed_mps: a still robot's centre moves slower than this, m/s (1 cm/s:
            ≈ 13σ of the slope of 0.3 mm position noise over 19 samples at 60 fps,
            σ = 0.3 mm · 60 /s / √(19·(19² − 1)/12) ≈ 0.75 mm/s; 5× below the
            paper's 0.05 m/s straight run).
        max_yaw_rate_rad_s: a still robot turns slower than this, rad/s (3 °/s:
            ≈ 2.4σ for the tracker's assumed 0.5° heading noise, ≈ 9σ for the
            0.13° the pipeline measures on the simulated camera; a settling turn
            creeps at a few °/s).
        min_duration_s: shortest still segment, s.
        rate_window_s: time window of the rate slopes, s (19 samples at 60 fps).
        max_gap_s: still samples closer in time than this share a segment, s
            (bridges up to 8 missed or noisy frames at 60 fps; must be below
            ``rate_window_s``).
        median_samples: running median length before the slopes (odd, 1 = none).
        initial_window_s: the straight run's initial heading and position are
            the mean over this first part of the track, s.
        straight_min_length_m: "auto" takes a track extending at least this far
            along its principal axis for a straight run, m.
        straight_max_heading_span_rad: ... and whose heading spans at most this, rad.
    """

    max_speed_mps: float = 0.01
    max_yaw_rate_rad_s: float = math.radians(3.0)
    min_duration_s: float = 0.5
    rate_window_s: float = 0.3
    max_gap_s: float = 0.15
    median_samples: int = 5
    initial_window_s: float = 0.25
    straight_min_length_m: float = 0.1
    straight_max_heading_span_rad: float = math.radians(45.0)

    def __post_init__(self) -> None:
        for name in ("max_speed_mps", "max_yaw_rate_rad_s", "min_duration_s", "rate_window_s",
                     "max_gap_s", "initial_window_s", "straight_min_length_m",
                     "straight_max_heading_span_rad"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be a positive number, got {value!r}")
        if self.max_gap_s >= self.rate_window_s:
            raise ValueError(f"max_gap_s ({self.max_gap_s}) must be below rate_window_s "
                             f"({self.rate_window_s}): real motion keeps the rates high for "
                             "about one rate window, and a gap that long could hide it")
        if self.min_duration_s <= self.rate_window_s:
            raise ValueError(f"min_duration_s ({self.min_duration_s}) must exceed "
                             f"rate_window_s ({self.rate_window_s}): a segment's mean is "
                             "taken half a window inside both of its ends")
        if (isinstance(self.median_samples, bool) or not isinstance(self.median_samples, int)
                or self.median_samples < 1 or self.median_samples % 2 == 0):
            raise ValueError(f"median_samples: must be an odd integer >= 1, got "
                             f"{self.median_samples!r}")
