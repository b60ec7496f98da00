"""Everything measured on one track: still segments, turns against targets, straight run."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from experiments.measure.config import KINDS, RELATIVE_TO, MeasureConfig, MeasureError
from experiments.measure.segments import (
    Rates,
    StillSegment,
    find_still_segments,
    track_gaps,
    track_rates,
)
from experiments.measure.straight import StraightRun, choose_kind, straight_run
from experiments.measure.track import PoseTrack
from experiments.measure.turns import TurnReport, turn_errors


@dataclass(frozen=True)
class Measurement:
    """Everything measured on one track.

    Attributes:
        kind: "turns" or "straight" (as decided).
        kind_requested: "auto", "turns" or "straight".
        segments: still segments.
        turns: turns against targets (kind "turns" with targets), else None.
        straight: the straight run (kind "straight"), else None.
        gaps: (before, after) times of gaps in the track longer than ``max_gap_s``, s.
        rates: per-sample rates (for plots).
        warnings: things the user should know (unmatched counts, gaps, ignored targets).
    """

    kind: str
    kind_requested: str
    segments: tuple[StillSegment, ...]
    turns: TurnReport | None
    straight: StraightRun | None
    gaps: tuple[tuple[float, float], ...]
    rates: Rates
    warnings: tuple[str, ...] = field(default=())


def measure_track(track: PoseTrack, config: MeasureConfig | None = None, kind: str = "auto",
                  targets_rad: Sequence[float] | None = None,
                  relative_to: str = "first") -> Measurement:
    """Still segments, turns against targets and/or the straight run of one track.

    Raises:
        MeasureError: an empty track, or kind "turns" without any still segment.
        ValueError: an unknown ``kind`` or ``relative_to``.
    """
    config = config if config is not None else MeasureConfig()
    if kind not in KINDS:
        raise ValueError(f"kind: must be one of {KINDS}, got {kind!r}")
    if relative_to not in RELATIVE_TO:
        raise ValueError(f"relative_to: must be one of {RELATIVE_TO}, got {relative_to!r}")
    if len(track) == 0:
        raise MeasureError("the robot was never seen")
    targets = tuple(float(v) for v in targets_rad) if targets_rad is not None else ()
    rates = track_rates(track, config)
    segments = find_still_segments(track, config, rates)
    decided = choose_kind(track, config) if kind == "auto" else kind
    gaps = track_gaps(track, config.max_gap_s)
    warnings = [f"robot unseen for {b - a:.2f} s from {a:.2f} s: a turn of more than 180° "
                "there would be miscounted" for a, b in gaps]
    turns = None
    straight = None
    if decided == "turns":
        if not segments:
            raise MeasureError(
                f"no still segments: the robot never stood still for {config.min_duration_s:g} "
                f"s (speed ≤ {config.max_speed_mps:g} m/s and yaw rate ≤ "
                f"{math.degrees(config.max_yaw_rate_rad_s):g} °/s); raise the thresholds or "
                "use --kind straight")
        if targets:
            turns = turn_errors([s.pose.theta_rad for s in segments], targets, relative_to)
            if turns.unmatched_segments:
                warnings.append(f"{len(segments)} still segments for {len(targets)} "
                                f"targets: segments {list(turns.unmatched_segments)} have no "
                                "target")
            if turns.unmatched_targets_rad:
                warnings.append(f"{len(segments)} still segments for {len(targets)} "
                                f"targets: {len(turns.unmatched_targets_rad)} target(s) "
                                "without a segment")
    else:
        straight = straight_run(track, config.initial_window_s)
        if targets:
            warnings.append("targets ignored: the track is a straight run")
    return Measurement(decided, kind, segments, turns, straight, gaps, rates, tuple(warnings))
