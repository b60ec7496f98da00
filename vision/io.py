"""Vision input and output: video frames in, pose and truth CSV files in and out.

* :class:`VideoReader` iterates ``(frame_index, t_s, frame_bgr)`` over a
  video file with ``cv2.VideoCapture``; the frame index keeps counting through
  frames it leaves out, so ``t_s = frame_index / fps`` stays on the camera's
  clock. What it leaves out or doubts is counted per iteration in
  :class:`MediaCounts` (``reader.counts``):

  - *skipped* (not handed on): decoder errors (a read that fails part-way
    through), frames the container announced but a truncated file no longer
    holds, frames of another size or type than the video's, frames with a
    *frozen region* and *garbled* frames (below);
  - *suspect* (handed on, counted): frames whose container timestamp jumps
    (differs from the previous one by more than half a frame period from
    ``1 / fps``), when the container's timestamps were consistent at the start.

  Frozen region: a block of an :data:`SANITY_GRID` × :data:`SANITY_GRID` grid
  that is bit-identical to the previous frame and textured, while it changed
  in at least half its values in the frames before and at least
  :data:`FROZEN_MIN_CHANGE` of the frame changed now (or a frame that repeats
  one with a frozen region, stale region and all). That is what the FFV1 decoder's
  error concealment leaves (a damaged slice is copied from the last frame; a
  camera's noise never repeats bit for bit), and it is checked only on
  lossless codecs (:data:`LOSSLESS_FOURCCS`): a lossy codec legitimately
  repeats static blocks. Garbled: more than :data:`GARBLED_SHARE` of the
  values (pixels × channels) differ by more than :data:`GARBLED_LEVEL` (of 255) from both the
  previous frame and the last frame handed on (a frame of garbage; a lasting
  change of the scene costs one frame).
* Pose CSV (the tracker's output), header exactly
  ``frame,t_s,team,robot_id,x_m,y_m,theta_rad,confidence``; truth CSV (from
  the simulator), header exactly ``frame,t_s,team,robot_id,x_m,y_m,theta_rad``.
  SI units (DESIGN.md §3); readers accept the columns in any order and
  ignore extra ones. Cells are checked: integers for ``frame`` (≥ 0) and
  ``robot_id`` (0–15), finite numbers elsewhere, ``team`` blue or yellow,
  ``confidence`` in 0–1, one truth row per (frame, team, robot_id).

Every failure to read raises a :class:`vision.errors.InputError`:
:class:`MediaError` for images and videos, :class:`TableError` for CSV files
(both name the file; CSV errors also the line and column).
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from vision.calibration import MAX_IMAGE_SIDE_PX
from vision.errors import InputError, MissingInputError
from vision.pattern import TEAM_COLORS
from vision.types import TrackedRobot

DEFAULT_FPS = 60.0
"""Frame rate assumed when the container does not state one (SSL-Vision's capture rate)."""

POSE_COLUMNS: tuple[str, ...] = ("frame", "t_s", "team", "robot_id", "x_m", "y_m", "theta_rad",
                                 "confidence")
TRUTH_COLUMNS: tuple[str, ...] = ("frame", "t_s", "team", "robot_id", "x_m", "y_m", "theta_rad")

MAX_ROBOT_ID = 15
"""Largest robot ID of the SSL pattern's table."""

SANITY_GRID = 16
"""Blocks per image side of the frozen-region check."""

FROZEN_MIN_CHANGE = 0.25
"""A frame is checked for frozen regions only when at least this share of its values
changed (not a repeated frame, nor the few changes that end a freeze)."""

GARBLED_LEVEL = 48
"""A value (one channel of one pixel) changed "strongly" when it moved by more than this."""

GARBLED_SHARE = 0.5
"""A frame is garbled when more than this share of its values changed strongly."""

LOSSLESS_FOURCCS = frozenset({"ffv1", "hfyu", "ffvh", "png ", "mpng", "ulrg", "ulra", "uly0",
                              "uly2", "uly4", "ulh0", "ulh2", "ulh4"})
"""Codecs (lower-case FourCC) whose frames are checked for frozen regions."""


class MediaError(InputError, OSError):
    """A video or image file that is missing or cannot be decoded (the message names it)."""


class TableError(InputError):
    """A pose, truth or other CSV table that cannot be used (names the file, line, column)."""


# -------------------------------------------------------------------- images


def read_image(path: str | Path) -> np.ndarray:
    """A BGR image (H, W, 3) uint8; MediaError naming the file when missing or unreadable."""
    p = Path(path)
    if not p.is_file():
        raise MediaError(f"{path}: no such file")
    try:
        image = cv2.imread(str(p), cv2.IMREAD_COLOR)
    except cv2.error as exc:
        raise MediaError(f"{path}: cannot read as an image ({exc.err})") from None
    if image is None:
        raise MediaError(f"{path}: cannot read as an image")
    return image


# --------------------------------------------------------------------- video


@dataclass(frozen=True, slots=True)
class MediaCounts:
    """What one pass over a video used, left out and doubted (see the module docstring).

    Attributes:
        used: frames handed on.
        decode_errors: reads that failed part-way through the video.
        lost_at_end: frames the container announced that a truncated file does not hold.
        wrong_size: frames of another shape or type than the video's.
        frozen: frames with a frozen region (decoder error concealment).
        garbled: frames of which most changed strongly at once.
        timestamp_jumps: frames handed on whose container timestamp jumps.
    """

    used: int = 0
    decode_errors: int = 0
    lost_at_end: int = 0
    wrong_size: int = 0
    frozen: int = 0
    garbled: int = 0
    timestamp_jumps: int = 0

    @property
    def skipped(self) -> int:
        """Frames left out: decode errors, lost at the end, wrong size, frozen, garbled."""
        return (self.decode_errors + self.lost_at_end + self.wrong_size + self.frozen
                + self.garbled)

    @property
    def suspect(self) -> int:
        """Frames handed on but doubted (timestamp jumps)."""
        return self.timestamp_jumps

    @property
    def bad(self) -> int:
        """Skipped and suspect frames."""
        return self.skipped + self.suspect

    @property
    def total(self) -> int:
        """Frames of the video: used and skipped."""
        return self.used + self.skipped

    @property
    def bad_share(self) -> float:
        """bad / total (0 for no frames)."""
        return self.bad / self.total if self.total else 0.0

    def summary(self) -> str:
        """One line: ``"N skipped (a decode errors, b frozen regions), M suspect (c timestamp
        jumps)"``; the suspect part only when there are suspect frames."""
        parts = [(self.decode_errors, "decode errors"), (self.lost_at_end, "lost at the end"),
                 (self.wrong_size, "of the wrong size"), (self.frozen, "frozen regions"),
                 (self.garbled, "garbled")]
        why = ", ".join(f"{n} {name}" for n, name in parts if n)
        text = f"{self.skipped} skipped" + (f" ({why})" if why else "")
        if self.suspect:
            text += f", {self.suspect} suspect ({self.timestamp_jumps} timestamp jumps)"
        return text


class _FrameCheck:
    """The sanity checks of one pass (frozen regions, garbled frames, timestamp jumps)."""

    def __init__(self, fps: float, lossless: bool) -> None:
        self.period_ms = 1000.0 / fps
        self.lossless = lossless
        self.previous: np.ndarray | None = None   # the last frame decoded
        self.accepted: np.ndarray | None = None   # the last frame handed on
        self.reference: np.ndarray | None = None  # usual share of changed pixels per block
        self.last_ms: float | None = None
        self.last_index = -1
        self.timestamps = True                    # until the container proves otherwise
        self.frozen_before = False                # the last frame had a frozen region

    def timestamp_jump(self, index: int, pos_ms: float) -> bool:
        """True when the container's time of frame ``index`` jumps from the last one."""
        if not self.timestamps:
            return False
        if not math.isfinite(pos_ms) or pos_ms < 0.0:
            self.timestamps = False
            return False
        last, last_index = self.last_ms, self.last_index
        self.last_ms, self.last_index = pos_ms, index
        if last is None:
            return False
        expected = (index - last_index) * self.period_ms
        jump = abs(pos_ms - last - expected) > 0.5 * self.period_ms
        if jump and last_index == 0 and index == 1:  # inconsistent from the start: ignore
            self.timestamps = False
            return False
        return jump

    def verdict(self, frame: np.ndarray) -> str | None:
        """"frozen", "garbled" or None (fine) for the next decoded frame."""
        previous, self.previous = self.previous, frame
        if previous is None:
            self.accepted = frame
            return None
        h, w = frame.shape[:2]
        diff = cv2.absdiff(frame, previous).reshape(h, w * 3)  # channels counted apiece
        if _strong_share(diff) > GARBLED_SHARE and self.accepted is not None:
            since = cv2.absdiff(frame, self.accepted).reshape(h, w * 3)
            if _strong_share(since) > GARBLED_SHARE:
                return "garbled"
        self.frozen_before = self.lossless and self._frozen(frame, diff)
        if self.frozen_before:
            return "frozen"
        self.accepted = frame
        return None

    def _frozen(self, frame: np.ndarray, diff: np.ndarray) -> bool:
        g = SANITY_GRID
        h, w = frame.shape[:2]
        bh, bw = h // g, 3 * (w // g)
        if bh < 4 or bw < 12:
            return False
        nonzero = cv2.compare(diff[: bh * g, : bw * g], 0, cv2.CMP_GT)
        integral = cv2.integral(nonzero, sdepth=cv2.CV_32S)
        corners = integral[np.ix_(np.arange(g + 1) * bh, np.arange(g + 1) * bw)]
        sums = corners[1:, 1:] - corners[:-1, 1:] - corners[1:, :-1] + corners[:-1, :-1]
        changed = sums / (255.0 * bh * bw)  # share of changed values per block
        if float(changed.mean()) < FROZEN_MIN_CHANGE:
            # A repeated frame, or the few changes that end a freeze: a repeat of a frozen
            # frame keeps its stale region, anything else is fine.
            return self.frozen_before
        ref = self.reference
        if ref is not None:
            still = (changed == 0.0) & (ref >= 0.5)
            if still.any():
                values = frame[: bh * g].reshape(bh * g, w * 3)[:, : bw * g]
                values = values.reshape(g, bh, g, bw)
                texture = values.max(axis=(1, 3)).astype(np.int16) - values.min(axis=(1, 3))
                if np.any(still & (texture > 4)):
                    return True
        self.reference = changed if ref is None else 0.9 * ref + 0.1 * changed
        return False


def _strong_share(diff: np.ndarray) -> float:
    """Share of the values of an absolute difference above GARBLED_LEVEL."""
    return cv2.countNonZero(cv2.compare(diff, GARBLED_LEVEL, cv2.CMP_GT)) / diff.size


class VideoReader:
    """Frames of a video file: ``for frame_index, t_s, frame_bgr in VideoReader(path)``.

    Attributes:
        path: the file.
        fps: frame rate from the container (``DEFAULT_FPS`` when it gives none).
        width, height: frame size, px.
        frame_count: frames announced by the container (0 when unknown).
        fourcc: the codec's FourCC, lower case ("" when unknown).
        counts: :class:`MediaCounts` of the last (or running) iteration.

    Each iteration reopens the file and starts from the first frame. Frames are
    left out or doubted as the module docstring says; the iteration stops after
    ``max_consecutive_failures`` failed reads in a row.

    Raises:
        MediaError: the file is missing, is not a video, has frames larger than
            :data:`vision.calibration.MAX_IMAGE_SIDE_PX` a side or not of 8-bit colour,
            or has no decodable frame.
    """

    def __init__(self, path: str | Path, max_consecutive_failures: int = 50) -> None:
        self.path = Path(path)
        self.max_consecutive_failures = int(max_consecutive_failures)
        self.counts = MediaCounts()
        if not self.path.is_file():
            raise MediaError(f"{path}: no such file")
        cap = self._open()
        try:
            fps = cap.get(cv2.CAP_PROP_FPS)
            self.fps = float(fps) if math.isfinite(fps) and 0.0 < fps <= 1e4 else DEFAULT_FPS
            count = cap.get(cv2.CAP_PROP_FRAME_COUNT)
            self.frame_count = int(count) if math.isfinite(count) and 0 < count < 1e9 else 0
            self.width = _side(cap.get(cv2.CAP_PROP_FRAME_WIDTH))
            self.height = _side(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
            self.fourcc = _fourcc(cap.get(cv2.CAP_PROP_FOURCC))
            if max(self.width, self.height) > MAX_IMAGE_SIDE_PX:
                raise MediaError(f"{path}: frames of {self.width}×{self.height} px (at most "
                                 f"{MAX_IMAGE_SIDE_PX} px a side)")
            first = None
            for _ in range(self.max_consecutive_failures + 1):
                ok, frame = _read(cap)
                if ok and frame is not None:
                    first = frame
                    break
            if first is None:
                raise MediaError(f"{path}: no decodable video frame")
            if first.ndim != 3 or first.shape[2] != 3 or first.dtype != np.uint8:
                raise MediaError(f"{path}: frames are not 8-bit colour images (shape "
                                 f"{first.shape}, {first.dtype})")
            if self.width <= 0 or self.height <= 0:
                self.height, self.width = first.shape[:2]
        finally:
            cap.release()

    def _open(self) -> cv2.VideoCapture:
        try:
            cap = cv2.VideoCapture(str(self.path))
        except cv2.error as exc:
            raise MediaError(f"{self.path}: cannot open as a video ({exc.err})") from None
        if not cap.isOpened():
            cap.release()
            raise MediaError(f"{self.path}: cannot open as a video")
        return cap

    @property
    def size(self) -> tuple[int, int]:
        """(width, height), px."""
        return (self.width, self.height)

    @property
    def skipped_frames(self) -> int:
        """Frames of the last iteration that were not handed on (:attr:`MediaCounts.skipped`)."""
        return self.counts.skipped

    @property
    def suspect_frames(self) -> int:
        """Frames of the last iteration handed on but doubted (:attr:`MediaCounts.suspect`)."""
        return self.counts.suspect

    def __iter__(self) -> Iterator[tuple[int, float, np.ndarray]]:
        n = dict.fromkeys(("used", "decode_errors", "lost_at_end", "wrong_size", "frozen",
                           "garbled", "timestamp_jumps"), 0)
        self.counts = MediaCounts()
        expected_shape = (self.height, self.width, 3)
        check = _FrameCheck(self.fps, self.fourcc in LOSSLESS_FOURCCS)
        cap = self._open()
        index = 0      # index of the next frame the container holds
        pending = 0    # failed reads not yet followed by a good frame
        try:
            while self.frame_count == 0 or index < self.frame_count:
                ok, frame = _read(cap)
                if not ok or frame is None:
                    pending += 1
                    index += 1
                    if pending > self.max_consecutive_failures:
                        break
                    continue
                n["decode_errors"] += pending
                pending = 0
                if frame.shape != expected_shape or frame.dtype != np.uint8:
                    n["wrong_size"] += 1
                    self.counts = MediaCounts(**n)
                    index += 1
                    continue
                jump = check.timestamp_jump(index, _position_ms(cap))
                verdict = check.verdict(frame)
                if verdict is not None:
                    n[verdict] += 1
                    self.counts = MediaCounts(**n)
                    index += 1
                    continue
                n["used"] += 1
                n["timestamp_jumps"] += int(jump)
                self.counts = MediaCounts(**n)
                yield index, index / self.fps, frame
                index += 1
        finally:
            cap.release()
            if self.frame_count:
                # Failures at the end and frames never reached count as lost when the
                # container announced them (a truncated file); otherwise it was the end.
                n["lost_at_end"] += max(0, self.frame_count - (index - pending))
            self.counts = MediaCounts(**n)


def _read(cap: cv2.VideoCapture) -> tuple[bool, np.ndarray | None]:
    """One ``cap.read()``; an OpenCV exception counts as a failed read."""
    try:
        return cap.read()
    except cv2.error:
        return False, None


def _position_ms(cap: cv2.VideoCapture) -> float:
    try:
        return float(cap.get(cv2.CAP_PROP_POS_MSEC))
    except cv2.error:
        return math.nan


def _side(value: float) -> int:
    return int(value) if math.isfinite(value) and 0 < value < 1e6 else 0


def _fourcc(value: float) -> str:
    if not math.isfinite(value) or value <= 0:
        return ""
    code = int(value).to_bytes(4, "little", signed=False) if value < 2 ** 32 else b""
    return code.decode("latin-1").lower() if code.isascii() else ""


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
    blank lines skipped.

    Raises:
        vision.errors.MissingInputError: the file does not exist.
        TableError: naming the file (and line): not UTF-8 text, not CSV (a NUL byte, a
            cell beyond the csv module's size limit), no header or a missing column.
    """
    p = Path(path)
    if not p.is_file():
        raise MissingInputError(f"{path}: no such file")
    line = 1
    try:
        with open(p, newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            header = reader.fieldnames
            if header is None:
                raise TableError(f"{path}: empty file, expected the header {','.join(columns)}")
            present = {name.strip() for name in header}
            for name in columns:
                if name not in present:
                    raise TableError(f"{path}: missing column '{name}' (header must be "
                                     f"{','.join(columns)})")
            for record in reader:
                line = reader.line_num
                clean = {k.strip(): (v or "").strip() for k, v in record.items()
                         if isinstance(k, str) and isinstance(v, str)}
                if not any(clean.values()):
                    continue  # blank line
                yield line, clean
    except UnicodeDecodeError as exc:
        raise TableError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except csv.Error as exc:
        raise TableError(f"{path}:{line}: not CSV ({exc})") from None


_INTEGER = re.compile(r"[+-]?[0-9]{1,19}")
"""An integer cell (at most 19 digits: any 64-bit count)."""


def _parse_int(path: str | Path, line: int, record: dict[str, str], name: str,
               lo: int, hi: int) -> int:
    text = record.get(name, "")
    if _INTEGER.fullmatch(text) is None:
        raise TableError(f"{path}:{line}: column '{name}': cannot read {text[:40]!r} as an "
                         "integer")
    value = int(text)
    if not lo <= value <= hi:
        raise TableError(f"{path}:{line}: column '{name}': must be in {lo}–{hi}, got {value}")
    return value


def _parse_float(path: str | Path, line: int, record: dict[str, str], name: str,
                 lo: float = -math.inf, hi: float = math.inf) -> float:
    text = record.get(name, "")
    try:
        value = float(text)
    except ValueError:
        raise TableError(f"{path}:{line}: column '{name}': cannot read {text[:40]!r} as a "
                         "number") from None
    if not math.isfinite(value):
        raise TableError(f"{path}:{line}: column '{name}': {text[:40]!r} is not finite")
    if not lo <= value <= hi:
        raise TableError(f"{path}:{line}: column '{name}': must be in {lo:g}–{hi:g}, got "
                         f"{value:g}")
    return value


def _parse_truth(path: str | Path, line: int, record: dict[str, str]) -> TruthRow:
    team = record.get("team", "")
    if team not in TEAM_COLORS:
        raise TableError(f"{path}:{line}: column 'team': expected one of {TEAM_COLORS}, "
                         f"got {team[:40]!r}")
    return TruthRow(frame=_parse_int(path, line, record, "frame", 0, 2 ** 63 - 1),
                    t_s=_parse_float(path, line, record, "t_s"),
                    team=team,
                    robot_id=_parse_int(path, line, record, "robot_id", 0, MAX_ROBOT_ID),
                    x_m=_parse_float(path, line, record, "x_m"),
                    y_m=_parse_float(path, line, record, "y_m"),
                    theta_rad=_parse_float(path, line, record, "theta_rad"))


def read_poses_csv(path: str | Path) -> tuple[PoseRow, ...]:
    """Rows of a pose CSV; TableError naming the file and the missing column or bad cell
    (MissingInputError when there is no file)."""
    rows = []
    for line, record in read_table(path, POSE_COLUMNS):
        t = _parse_truth(path, line, record)
        rows.append(PoseRow(t.frame, t.t_s, t.team, t.robot_id, t.x_m, t.y_m, t.theta_rad,
                            _parse_float(path, line, record, "confidence", 0.0, 1.0)))
    return tuple(rows)


def read_truth_csv(path: str | Path) -> tuple[TruthRow, ...]:
    """Rows of a truth CSV; TableError naming the file and the missing column, bad cell or
    a second row of one (frame, team, robot_id) (MissingInputError when there is no file)."""
    rows = []
    seen: dict[tuple[int, str, int], int] = {}
    for line, record in read_table(path, TRUTH_COLUMNS):
        row = _parse_truth(path, line, record)
        key = (row.frame, row.team, row.robot_id)
        if key in seen:
            raise TableError(f"{path}:{line}: a second truth row for frame {row.frame}, "
                             f"{row.team} robot {row.robot_id} (the first is on line "
                             f"{seen[key]})")
        seen[key] = line
        rows.append(row)
    return tuple(rows)
