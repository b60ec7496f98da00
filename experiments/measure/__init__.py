"""`smallsize measure`: the paper's measurements on a team's own robot, from a video.

One robot is tracked through :mod:`vision` (:func:`vision.track.track_video`:
``VisionPipeline`` → ``RobotTracker``) in a video of a real or rendered robot;
its measured poses (the frames in which the tracker had a measurement of it)
form a :class:`PoseTrack`, and pure functions turn that track into the paper's
figures. One module per step, each with its method in its docstring:

* :mod:`.config` — :class:`MeasureConfig` (the thresholds), :class:`MeasureError`;
* :mod:`.track` — :class:`PoseTrack` (headings unwrapped), :func:`track_robot`
  (one robot from a video, a :class:`VideoTrack`);
* :mod:`.segments` — still segments and their mean poses;
* :mod:`.turns` — turns between still segments against targets (Table 1);
* :mod:`.straight` — the straight run (Fig. 4) and the "auto" kind;
* :mod:`.measurement` — :func:`measure_track`: all of the above on one track;
* :mod:`.report` — the measure.json document (:data:`SCHEMA`) and the table;
* :mod:`.plots` — heading and straight-run figures.

SI units inside (m, s, rad); degrees and mm only in :func:`measurement_document`
(the measure.json schema, :data:`SCHEMA`) and :func:`format_report`. The
command line is :mod:`experiments.cli.measure`.
"""

from __future__ import annotations

from experiments.measure.config import KINDS, RELATIVE_TO, MeasureConfig, MeasureError
from experiments.measure.measurement import Measurement, measure_track
from experiments.measure.plots import plot_heading, plot_straight
from experiments.measure.report import SCHEMA, format_report, measurement_document
from experiments.measure.segments import (
    OUTLIER_ROBUST_SIGMAS,
    PoseStats,
    Rates,
    StillSegment,
    find_still_segments,
    local_slopes,
    pose_stats,
    robust_inliers,
    running_median,
    still_spans,
    track_gaps,
    track_rates,
)
from experiments.measure.straight import StraightRun, choose_kind, principal_axis, straight_run
from experiments.measure.track import (
    PoseTrack,
    VideoTrack,
    make_track,
    parse_robot,
    track_from_rows,
    track_robot,
    unwrap_headings,
)
from experiments.measure.turns import TurnReport, TurnRow, turn_errors

__all__ = [
    "KINDS",
    "OUTLIER_ROBUST_SIGMAS",
    "RELATIVE_TO",
    "SCHEMA",
    "MeasureConfig",
    "MeasureError",
    "Measurement",
    "PoseStats",
    "PoseTrack",
    "Rates",
    "StillSegment",
    "StraightRun",
    "TurnReport",
    "TurnRow",
    "VideoTrack",
    "choose_kind",
    "find_still_segments",
    "format_report",
    "local_slopes",
    "make_track",
    "measure_track",
    "measurement_document",
    "parse_robot",
    "plot_heading",
    "plot_straight",
    "pose_stats",
    "principal_axis",
    "robust_inliers",
    "running_median",
    "still_spans",
    "straight_run",
    "track_from_rows",
    "track_gaps",
    "track_rates",
    "track_robot",
    "turn_errors",
    "unwrap_headings",
]
