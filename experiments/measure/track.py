"""One robot's measured poses: a :class:`PoseTrack`, from CSV rows or tracked from a video.

Headings are unwrapped from sample to sample (``θu[k] = θu[k−1] +
wrap(θ[k] − θu[k−1])``, :func:`robot_ctrl.angles.unwrap_step`), so a segment
after a full counter-clockwise turn reads 360°, not 0°. This holds while the
robot turns less than 180° between two measured samples; gaps longer than
``max_gap_s`` are listed in the result.

:func:`track_robot` runs :func:`vision.track.track_video` over a video and
keeps one robot in the frames in which the tracker had a measurement of it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from experiments.measure.config import MeasureError
from robot_ctrl.angles import unwrap_step
from vision.io import PoseRow, TruthRow
from vision.pattern import TEAM_COLORS
from vision.track import track_video


@dataclass(frozen=True)
class PoseTrack:
    """One robot's measured poses, one sample per frame it was measured in.

    Attributes:
        frame: frame indices, strictly increasing (N,).
        t_s: frame times, s, strictly increasing (N,).
        x_m, y_m: centre on the marker plane, world frame, m (N,).
        theta_rad: heading, unwrapped (continuous through turns), rad (N,).
    """

    frame: np.ndarray
    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    theta_rad: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.t_s)
        for name in ("frame", "x_m", "y_m", "theta_rad"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"PoseTrack.{name}: length {len(getattr(self, name))}, "
                                 f"t_s has {n}")
        if n and not all(np.all(np.isfinite(getattr(self, name)))
                         for name in ("t_s", "x_m", "y_m", "theta_rad")):
            raise ValueError("PoseTrack: values must be finite")
        if n > 1 and np.any(np.diff(self.t_s) <= 0.0):
            raise ValueError("PoseTrack.t_s: must be strictly increasing")

    def __len__(self) -> int:
        return len(self.t_s)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample, s."""
        return float(self.t_s[-1] - self.t_s[0]) if len(self) else 0.0


def unwrap_headings(theta_rad: Sequence[float] | np.ndarray) -> np.ndarray:
    """Headings made continuous: ``θu[0] = θ[0]``, ``θu[k] = θu[k−1] + wrap(θ[k] − θu[k−1])``.

    Right while the heading changes by less than π between samples.
    """
    values = np.asarray(theta_rad, dtype=np.float64)
    out = np.empty_like(values)
    previous = math.nan
    for k, value in enumerate(values):
        previous = float(value) if k == 0 else unwrap_step(previous, float(value))
        out[k] = previous
    return out


def make_track(frame: Sequence[int] | np.ndarray, t_s: Sequence[float] | np.ndarray,
               x_m: Sequence[float] | np.ndarray, y_m: Sequence[float] | np.ndarray,
               theta_rad: Sequence[float] | np.ndarray) -> PoseTrack:
    """A :class:`PoseTrack` from per-frame samples with wrapped (or unwrapped) headings."""
    return PoseTrack(np.asarray(frame, dtype=np.int64), np.asarray(t_s, dtype=np.float64),
                     np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64),
                     unwrap_headings(theta_rad))


def track_from_rows(rows: Sequence[PoseRow | TruthRow], team: str,
                    robot_id: int) -> PoseTrack:
    """The track of (team, robot_id) from pose or truth CSV rows (in frame order)."""
    mine = sorted((r for r in rows if r.team == team and r.robot_id == robot_id),
                  key=lambda r: r.frame)
    return make_track([r.frame for r in mine], [r.t_s for r in mine], [r.x_m for r in mine],
                      [r.y_m for r in mine], [r.theta_rad for r in mine])


def parse_robot(text: str) -> tuple[str, int]:
    """``TEAM:ID`` (e.g. ``blue:3``) → ("blue", 3); ValueError naming the problem."""
    parts = text.strip().split(":")
    if len(parts) != 2:
        raise ValueError(f"expected TEAM:ID such as blue:3, got {text!r}")
    team, rid = parts[0].strip().lower(), parts[1].strip()
    if team not in TEAM_COLORS:
        raise ValueError(f"team must be one of {', '.join(TEAM_COLORS)}, got {parts[0]!r} "
                         f"in {text!r}")
    if not rid.isdigit() or not 0 <= int(rid) <= 15:
        raise ValueError(f"robot ID must be an integer 0-15, got {parts[1]!r} in {text!r}")
    return team, int(rid)


@dataclass(frozen=True)
class VideoTrack:
    """One robot tracked through a video.

    Attributes:
        team, robot_id: the robot.
        rows: the tracker's output for it in every frame it was measured in.
        track: the same as a :class:`PoseTrack` (headings unwrapped).
        frames: frames processed.
        skipped_frames: frames the reader could not decode.
        fps: the video's frame rate.
        duration_s: frames / fps, s.
        wall_time_s: wall time of reading, detecting and tracking, s.
    """

    team: str
    robot_id: int
    rows: tuple[PoseRow, ...]
    track: PoseTrack
    frames: int
    skipped_frames: int
    fps: float
    duration_s: float
    wall_time_s: float


def track_robot(video: str | Path, calibration_path: str | Path, team: str, robot_id: int, *,
                colors: str | Path | None = None, robot_height_m: float = 0.14,
                undistort: str = "points", timeout_s: float = 0.5) -> VideoTrack:
    """Track every frame of a video (:func:`vision.track.track_video`, frames decoded
    ahead); keep (team, robot_id) in the frames where it was measured.

    Raises:
        OSError: a missing calibration or colour profile file.
        vision.io.MediaError: a missing or undecodable video.
        vision.calibration.CalibrationError: a bad calibration or a video of another size.
        MeasureError: the robot was never seen.
    """
    tracking = track_video(video, calibration_path, colors=colors,
                           robot_height_m=robot_height_m, undistort=undistort,
                           timeout_s=timeout_s, prefetch=True)
    rows: list[PoseRow] = []
    start = time.perf_counter()  # wall clock for the report only
    for frame in tracking:
        rows += [PoseRow.from_tracked(frame.frame_index, frame.t_s, robot)
                 for robot in frame.robots
                 if robot.team == team and robot.robot_id == robot_id
                 and robot.frames_missed == 0]
    wall = time.perf_counter() - start
    frames = tracking.frames
    if not rows:
        raise MeasureError(f"{video}: {team} {robot_id} was never seen in {frames} frames "
                           "(check --robot, the colours and the calibration)")
    track = track_from_rows(rows, team, robot_id)
    duration = (frames + tracking.skipped_frames) / tracking.fps
    return VideoTrack(team, robot_id, tuple(rows), track, frames, tracking.skipped_frames,
                      tracking.fps, duration, wall)
