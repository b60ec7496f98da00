"""Vision input and output: video frames in, pose and truth CSV files in and out.

* :class:`VideoReader` iterates ``(frame_index, t_s, frame_bgr)`` over a
  video file with ``cv2.VideoCapture``. Frames that fail to decode part-way
  through, or come out with another shape than the video's, are skipped and
  counted in ``skipped_frames``; the frame index keeps counting through them,
  so ``t_s = frame_index / fps`` stays on the camera's clock.
* Pose CSV (the tracker's output), header exactly
  ``frame,t_s,team,robot_id,x_m,y_m,theta_rad,confidence``; truth CSV (from
  the simulator), header exactly ``frame,t_s,team,robot_id,x_m,y_m,theta_rad``.
  SI units (DESIGN.md §3); readers accept the columns in any order and
  ignore extra ones.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from vision.pattern import TEAM_COLORS
from vision.types import TrackedRobot

DEFAULT_FPS = 60.0
"""Frame rate assumed when the container does not state one (SSL-Vision's capture rate)."""

POSE_COLUMNS: tuple[str, ...] = ("frame", "t_s", "team", "robot_id", "x_m", "y_m", "theta_rad",
                                 "confidence")
TRUTH_COLUMNS: tuple[str, ...] = ("frame", "t_s", "team", "robot_id", "x_m", "y_m", "theta_rad")


class MediaError(OSError):
    """A video or image file that is missing or cannot be decoded (the message names it)."""


# -------------------------------------------------------------------- images


def read_image(path: str | Path) -> np.ndarray:
    """A BGR image (H, W, 3) uint8; MediaError naming the file when missing or unreadable."""
    p = Path(path)
    if not p.is_file():
        raise MediaError(f"{path}: no such file")
    image = cv2.imread(str(p), cv2.IMREAD_COLOR)
    if image is None:
        raise MediaError(f"{path}: cannot read as an image")
    return image


# --------------------------------------------------------------------- video


class VideoReader:
    """Frames of a video file: ``for frame_index, t_s, frame_bgr in VideoReader(path)``.

    Attributes:
        path: the file.
        fps: frame rate from the container (``DEFAULT_FPS`` when it gives none).
        width, height: frame size, px.
        frame_count: frames announced by the container (0 when unknown).
        skipped_frames: frames of the last iteration that could not be used:
            decode failures, frames of the wrong shape, and frames the
            container announced but a truncated file no longer holds.

    Each iteration reopens the file and starts from the first frame.

    Raises:
        MediaError: the file is missing, is not a video, or has no decodable frame.
    """

    def __init__(self, path: str | Path, max_consecutive_failures: int = 50) -> None:
        self.path = Path(path)
        self.max_consecutive_failures = int(max_consecutive_failures)
        self.skipped_frames = 0
        if not self.path.is_file():
            raise MediaError(f"{path}: no such file")
        cap = self._open()
        try:
            fps = cap.get(cv2.CAP_PROP_FPS)
            self.fps = float(fps) if math.isfinite(fps) and fps > 0.0 else DEFAULT_FPS
            count = cap.get(cv2.CAP_PROP_FRAME_COUNT)
            self.frame_count = int(count) if math.isfinite(count) and count > 0 else 0
            self.width = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH))
            self.height = int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
            first = None
            for _ in range(self.max_consecutive_failures + 1):
                ok, frame = cap.read()
                if ok and frame is not None:
                    first = frame
                    break
            if first is None:
                raise MediaError(f"{path}: no decodable video frame")
            if self.width <= 0 or self.height <= 0:
                self.height, self.width = first.shape[:2]
        finally:
            cap.release()

    def _open(self) -> cv2.VideoCapture:
        cap = cv2.VideoCapture(str(self.path))
        if not cap.isOpened():
            cap.release()
            raise MediaError(f"{self.path}: cannot open as a video")
        return cap

    @property
    def size(self) -> tuple[int, int]:
        """(width, height), px."""
        return (self.width, self.height)

    def __iter__(self) -> Iterator[tuple[int, float, np.ndarray]]:
        self.skipped_frames = 0
        expected_shape = (self.height, self.width, 3)
        cap = self._open()
        index = 0      # index of the next frame the container holds
        pending = 0    # failed reads not yet followed by a good frame
        try:
            while self.frame_count == 0 or index < self.frame_count:
                ok, frame = cap.read()
                if not ok or frame is None:
                    pending += 1
                    index += 1
                    if pending > self.max_consecutive_failures:
                        break
                    continue
                self.skipped_frames += pending
                pending = 0
                if frame.shape != expected_shape:
                    self.skipped_frames += 1
                    index += 1
                    continue
                yield index, index / self.fps, frame
                index += 1
        finally:
            cap.release()
        if self.frame_count:
            # Failures at the end and frames never reached count as lost when the
            # container announced them (a truncated file); otherwise it was the end.
            self.skipped_frames += max(0, self.frame_count - (index - pending))


# ----------------------------------------------------------------------- CSV


@dataclass(frozen=True, slots=True)
class PoseRow:
    """One tracked robot in one frame (a row of the pose CSV).

    Attributes:
        frame: frame index in the video.
        t_s: frame time, s.
        team: "blue" or "yellow".
        robot_id: 0–15.
        x_m, y_m: position on the marker plane, world frame, m.
        theta_rad: heading in [-π, π), rad.
        confidence: 0–1.
    """

    frame: int
    t_s: float
    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float
    confidence: float

    @classmethod
    def from_tracked(cls, frame: int, t_s: float, robot: TrackedRobot) -> PoseRow:
        """The row of a tracker output in frame ``frame`` at ``t_s``."""
        return cls(frame, t_s, robot.team, robot.robot_id, robot.x_m, robot.y_m,
                   robot.theta_rad, robot.confidence)


@dataclass(frozen=True, slots=True)
class TruthRow:
    """A robot's true pose in one frame (a row of the truth CSV); fields as :class:`PoseRow`."""

    frame: int
    t_s: float
    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float


def _format_pose(row: PoseRow) -> list[str]:
    return [str(row.frame), f"{row.t_s:.6f}", row.team, str(row.robot_id), f"{row.x_m:.6f}",
            f"{row.y_m:.6f}", f"{row.theta_rad:.6f}", f"{row.confidence:.4f}"]


def write_poses_csv(path: str | Path, rows: Iterable[PoseRow]) -> int:
    """Write the pose CSV (header, then one line per row); returns the number of rows.

    ``rows`` may be a generator: rows are written as they come. Positions,
    times and headings carry 6 decimals (1 µm, 1 µs, 1 µrad).
    """
    n = 0
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(POSE_COLUMNS)
        for row in rows:
            writer.writerow(_format_pose(row))
            n += 1
    return n


def write_truth_csv(path: str | Path, rows: Iterable[TruthRow]) -> int:
    """Write the truth CSV (header, then one line per row); returns the number of rows."""
    n = 0
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(TRUTH_COLUMNS)
        for r in rows:
            writer.writerow([str(r.frame), f"{r.t_s:.6f}", r.team, str(r.robot_id),
                             f"{r.x_m:.6f}", f"{r.y_m:.6f}", f"{r.theta_rad:.6f}"])
            n += 1
    return n


def read_table(path: str | Path, columns: tuple[str, ...]) -> Iterator[tuple[int, dict[str, str]]]:
    """Rows of a CSV file with (at least) ``columns``: (line number, stripped cells),
    blank lines skipped; ValueError naming the file and a missing column."""
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames
        if header is None:
            raise ValueError(f"{path}: empty file, expected the header {','.join(columns)}")
        present = {name.strip() for name in header}
        for name in columns:
            if name not in present:
                raise ValueError(f"{path}: missing column '{name}' (header must be "
                                 f"{','.join(columns)})")
        for record in reader:
            clean = {k.strip(): (v or "").strip() for k, v in record.items() if k is not None}
            if not any(clean.values()):
                continue  # blank line
            yield reader.line_num, clean


def _parse_int(path: str | Path, line: int, record: dict[str, str], name: str) -> int:
    text = record.get(name, "")
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{path}:{line}: column '{name}': cannot read {text!r} as an "
                         "integer") from None


def _parse_float(path: str | Path, line: int, record: dict[str, str], name: str) -> float:
    text = record.get(name, "")
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{path}:{line}: column '{name}': cannot read {text!r} as a "
                         "number") from None
    if not math.isfinite(value):
        raise ValueError(f"{path}:{line}: column '{name}': {text!r} is not finite")
    return value


def _parse_truth(path: str | Path, line: int, record: dict[str, str]) -> TruthRow:
    team = record.get("team", "")
    if team not in TEAM_COLORS:
        raise ValueError(f"{path}:{line}: column 'team': expected one of {TEAM_COLORS}, "
                         f"got {team!r}")
    return TruthRow(frame=_parse_int(path, line, record, "frame"),
                    t_s=_parse_float(path, line, record, "t_s"),
                    team=team,
                    robot_id=_parse_int(path, line, record, "robot_id"),
                    x_m=_parse_float(path, line, record, "x_m"),
                    y_m=_parse_float(path, line, record, "y_m"),
                    theta_rad=_parse_float(path, line, record, "theta_rad"))


def read_poses_csv(path: str | Path) -> tuple[PoseRow, ...]:
    """Rows of a pose CSV; ValueError naming the file and the missing column or bad cell."""
    rows = []
    for line, record in read_table(path, POSE_COLUMNS):
        t = _parse_truth(path, line, record)
        rows.append(PoseRow(t.frame, t.t_s, t.team, t.robot_id, t.x_m, t.y_m, t.theta_rad,
                            _parse_float(path, line, record, "confidence")))
    return tuple(rows)


def read_truth_csv(path: str | Path) -> tuple[TruthRow, ...]:
    """Rows of a truth CSV; ValueError naming the file and the missing column or bad cell."""
    return tuple(_parse_truth(path, line, record)
                 for line, record in read_table(path, TRUTH_COLUMNS))
