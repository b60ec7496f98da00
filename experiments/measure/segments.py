"""Still segments of a track: where the robot stood, and its mean pose there (pure).

For every sample the position and
heading rates are the least-squares slopes over a centred time window of
``rate_window_s`` of the series after a running median of ``median_samples``
samples (which removes isolated vision outliers before the slopes)::

    v̂(k) = Σ (t_j − t̄)(s_j − s̄) / Σ (t_j − t̄)²,  |t_j − t_k| ≤ rate_window_s / 2

A sample is still when ``hypot(x̂', ŷ') ≤ max_speed_mps`` and
``|θ̂'| ≤ max_yaw_rate_rad_s``. Still samples less than ``max_gap_s`` apart
in time belong to one segment (so a few missed frames or a noise blip do not
split it; any real motion keeps the slopes high for at least about one rate
window, hence ``max_gap_s < rate_window_s``); segments shorter than
``min_duration_s`` are dropped. A segment's pose is the mean over its
interior, the segment shrunk by half a rate window at both ends, so the
settling tail at its edges does not bias it; samples more than
``OUTLIER_ROBUST_SIGMAS`` robust standard deviations from the interior's
median (in x, y or heading) are left out of the mean as vision outliers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from experiments.measure.config import MeasureConfig
from experiments.measure.track import PoseTrack


def running_median(values: np.ndarray, samples: int) -> np.ndarray:
    """Median over ``samples`` consecutive samples centred on each (edges repeat the end
    values); ``samples`` odd, 1 returns a copy."""
    values = np.asarray(values, dtype=np.float64)
    if samples <= 1 or len(values) == 0:
        return values.copy()
    half = samples // 2
    padded = np.pad(values, half, mode="edge")
    return np.median(np.lib.stride_tricks.sliding_window_view(padded, samples), axis=1)


def local_slopes(t_s: np.ndarray, values: np.ndarray, window_s: float) -> np.ndarray:
    """Least-squares slope of ``values`` against ``t_s`` over ``|t − t_k| ≤ window_s / 2``
    for every sample k (units of values per second); NaN with fewer than 3 samples in a
    window. Times need not be evenly spaced (missed frames)."""
    t = np.asarray(t_s, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    n = len(t)
    if n == 0:
        return np.empty(0)
    half = 0.5 * window_s + 1e-9
    lo = np.searchsorted(t, t - half, side="left")
    hi = np.searchsorted(t, t + half, side="right")
    width = int(np.max(hi - lo))
    idx = lo[:, None] + np.arange(width)[None, :]
    valid = idx < hi[:, None]
    idx = np.minimum(idx, n - 1)
    # Centred on each sample first (no cancellation however long the video).
    dt = np.where(valid, t[idx] - t[:, None], 0.0)
    dv = np.where(valid, v[idx] - v[:, None], 0.0)
    count = valid.sum(axis=1)
    dt_c = np.where(valid, dt - (dt.sum(axis=1) / count)[:, None], 0.0)
    dv_c = np.where(valid, dv - (dv.sum(axis=1) / count)[:, None], 0.0)
    sxx = np.sum(dt_c * dt_c, axis=1)
    sxy = np.sum(dt_c * dv_c, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = sxy / sxx
    slope[(count < 3) | ~(sxx > 0.0)] = np.nan
    return slope


@dataclass(frozen=True)
class Rates:
    """Per-sample rates of a track (see the module docstring).

    Attributes:
        speed_mps: centre speed, m/s (N,).
        yaw_rate_rad_s: heading rate, rad/s (N,).
        still: both below their thresholds (N,).
    """

    speed_mps: np.ndarray
    yaw_rate_rad_s: np.ndarray
    still: np.ndarray


def track_rates(track: PoseTrack, config: MeasureConfig) -> Rates:
    """Speed and yaw rate of every sample and whether it is still (module docstring)."""
    m, w = config.median_samples, config.rate_window_s
    vx = local_slopes(track.t_s, running_median(track.x_m, m), w)
    vy = local_slopes(track.t_s, running_median(track.y_m, m), w)
    om = local_slopes(track.t_s, running_median(track.theta_rad, m), w)
    speed = np.hypot(vx, vy)
    with np.errstate(invalid="ignore"):
        still = (speed <= config.max_speed_mps) & (np.abs(om) <= config.max_yaw_rate_rad_s)
    return Rates(speed, om, still)


OUTLIER_ROBUST_SIGMAS = 5.0
"""A sample farther than this many robust standard deviations (1.4826 × MAD) from the
median of its span, in x, y or heading, is a vision outlier and left out of the mean."""


@dataclass(frozen=True)
class PoseStats:
    """A robot's pose averaged over a time span.

    Attributes:
        start_s, end_s: the span averaged, s.
        samples: samples averaged (outliers left out).
        rejected: samples of the span left out as outliers (:data:`OUTLIER_ROBUST_SIGMAS`).
        x_m, y_m: mean position, m.
        theta_rad: mean unwrapped heading, rad.
        heading_std_rad: sample standard deviation of the heading, rad.
        position_std_m: RMS distance of the positions from their mean, m.
    """

    start_s: float
    end_s: float
    samples: int
    rejected: int
    x_m: float
    y_m: float
    theta_rad: float
    heading_std_rad: float
    position_std_m: float


def robust_inliers(values: np.ndarray, sigmas: float = OUTLIER_ROBUST_SIGMAS) -> np.ndarray:
    """Mask of the values within ``sigmas`` robust standard deviations (1.4826 × median
    absolute deviation) of their median; all of them when they scatter by less than 1e-9."""
    values = np.asarray(values, dtype=np.float64)
    if len(values) == 0:
        return np.zeros(0, dtype=bool)
    median = np.median(values)
    deviation = np.abs(values - median)
    limit = max(sigmas * 1.4826 * float(np.median(deviation)), 1e-9)
    return deviation <= limit


def pose_stats(track: PoseTrack, start_s: float, end_s: float) -> PoseStats:
    """Mean pose over the samples with ``start_s ≤ t ≤ end_s``, outliers left out (NaN
    where there are none); works on any track, e.g. the truth over a vision segment."""
    eps = 1e-9
    sel = (track.t_s >= start_s - eps) & (track.t_s <= end_s + eps)
    if not np.any(sel):
        nan = math.nan
        return PoseStats(start_s, end_s, 0, 0, nan, nan, nan, nan, nan)
    x, y, th = track.x_m[sel], track.y_m[sel], track.theta_rad[sel]
    keep = robust_inliers(x) & robust_inliers(y) & robust_inliers(th)
    x, y, th = x[keep], y[keep], th[keep]
    n = len(th)
    mx, my = float(np.mean(x)), float(np.mean(y))
    return PoseStats(float(start_s), float(end_s), n, int(np.count_nonzero(~keep)), mx, my,
                     float(np.mean(th)), float(np.std(th, ddof=1)) if n > 1 else 0.0,
                     float(math.sqrt(np.mean((x - mx) ** 2 + (y - my) ** 2))))


@dataclass(frozen=True)
class StillSegment:
    """A time span in which the robot stood still.

    Attributes:
        index: 0, 1, ... in time order.
        start_s, end_s: first and last still sample, s.
        first_frame, last_frame: their frame indices.
        samples: measured samples from the first to the last (bridged ones included).
        pose: the mean pose over the interior (half a rate window inside both ends).
        heading_rad: ``pose.theta_rad`` minus the first segment's, unwrapped, rad.
    """

    index: int
    start_s: float
    end_s: float
    first_frame: int
    last_frame: int
    samples: int
    pose: PoseStats
    heading_rad: float

    @property
    def duration_s(self) -> float:
        """end_s − start_s, s."""
        return self.end_s - self.start_s


def still_spans(t_s: np.ndarray, still: np.ndarray, max_gap_s: float,
                min_duration_s: float) -> list[tuple[int, int]]:
    """(first, last) sample indices of the still runs: still samples less than
    ``max_gap_s`` apart joined, runs shorter than ``min_duration_s`` dropped."""
    idx = np.flatnonzero(np.asarray(still, dtype=bool))
    if len(idx) == 0:
        return []
    t = np.asarray(t_s, dtype=np.float64)
    breaks = np.flatnonzero(np.diff(t[idx]) > max_gap_s + 1e-9)
    firsts = np.concatenate([[idx[0]], idx[breaks + 1]])
    lasts = np.concatenate([idx[breaks], [idx[-1]]])
    return [(int(a), int(b)) for a, b in zip(firsts, lasts, strict=True)
            if t[b] - t[a] >= min_duration_s - 1e-9]


def find_still_segments(track: PoseTrack, config: MeasureConfig,
                        rates: Rates | None = None) -> tuple[StillSegment, ...]:
    """The still segments of a track, in time order (module docstring)."""
    if len(track) == 0:
        return ()
    rates = rates if rates is not None else track_rates(track, config)
    trim = 0.5 * config.rate_window_s
    found: list[StillSegment] = []
    for a, b in still_spans(track.t_s, rates.still, config.max_gap_s, config.min_duration_s):
        t0, t1 = float(track.t_s[a]), float(track.t_s[b])
        stats = pose_stats(track, t0 + trim, t1 - trim)
        ref = found[0].pose.theta_rad if found else stats.theta_rad
        found.append(StillSegment(len(found), t0, t1, int(track.frame[a]),
                                  int(track.frame[b]), b - a + 1, stats,
                                  stats.theta_rad - ref))
    return tuple(found)


def track_gaps(track: PoseTrack, max_gap_s: float) -> tuple[tuple[float, float], ...]:
    """(last sample before, first sample after) of every gap longer than ``max_gap_s``, s."""
    if len(track) < 2:
        return ()
    dt = np.diff(track.t_s)
    return tuple((float(track.t_s[k]), float(track.t_s[k + 1]))
                 for k in np.flatnonzero(dt > max_gap_s + 1e-9))
