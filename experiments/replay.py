"""Recording a match for replay: a JSON-lines frame log and a schematic overhead video.

Both are fed the same :class:`FrameRecord` (one per camera frame, simulator
truth), so a log can be turned into the same video afterwards
(:func:`render_log`).

Log format (``--log OUT.jsonl``): one JSON object per line, one line per
frame, keys::

    {"frame": 0, "t_s": 0.0,
     "robots": [{"team": "blue", "id": 0, "x_m": -4.2, "y_m": 0.0,
                 "theta_rad": 0.0, "theta_est_rad": 0.0}, ...],
     "ball": {"x_m": 0.0, "y_m": 0.0, "vx_mps": 0.0, "vy_mps": 0.0} | null,
     "referee": {"stage": "NORMAL_FIRST_HALF", "command": "NORMAL_START",
                 "blue": 0, "yellow": 0, "time_left_s": 299.98}}

Positions in m (rounded to 0.1 mm), angles in rad (1e-5), world frame of
DESIGN.md §3; ``theta_est_rad`` is the heading the robot's own estimator
believes, so the log shows the heading error as it happens.

Video (``--video OUT.mp4``): a clean top view drawn with OpenCV — carpet,
field lines, goals and walls, each robot as a disc in its team colour with a
heading tick and its ID, the ball, the last second of tracks, and a header
with the score, stage, command and time. The camera renderer of
``sim2d.camera`` is not used: one 780 × 580 camera does not cover a 9 × 6 m
field, and its frames are made for the vision pipeline, not for people.
"""

from __future__ import annotations

import json
import math
import queue
import threading
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import cv2
import numpy as np

from sim2d import BallParams, ChassisParams
from vision.field import Field

# BGR colours of the schematic view.
_CARPET = (40, 100, 35)
_OUTSIDE = (30, 70, 28)
_LINE = (235, 235, 235)
_WALL = (20, 20, 20)
_GOAL = (200, 200, 200)
_BLUE = (215, 110, 20)
_YELLOW = (30, 220, 240)
_BALL = (0, 130, 255)
_HEADER = (25, 25, 25)
_TEXT = (240, 240, 240)
TEAM_COLORS_BGR = {"blue": _BLUE, "yellow": _YELLOW}
"""Team colours in the video (BGR)."""

ROBOT_RADIUS_M = ChassisParams().radius_m
"""Drawn robot radius, m (the simulator's chassis)."""
BALL_DRAW_RADIUS_M = BallParams().radius_m
"""Drawn ball radius, m (the simulator's ball)."""
TRAIL_FRAMES = 60
"""Length of the drawn tracks, frames (one second at 60 Hz)."""


@dataclass(frozen=True, slots=True)
class RobotRecord:
    """One robot in one frame: identity, true pose (m, rad) and believed heading (rad)."""

    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float
    theta_est_rad: float


@dataclass(frozen=True, slots=True)
class BallRecord:
    """The ball in one frame: position (m) and velocity (m/s)."""

    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float


@dataclass(frozen=True, slots=True)
class FrameRecord:
    """Everything a replay needs of one frame (simulator truth plus the referee).

    Attributes:
        frame: frame index from 0 (60 Hz).
        t_s: simulated time, s.
        robots: every robot.
        ball: the ball, or None.
        stage, command: the referee's stage and command names.
        blue_goals, yellow_goals: score.
        time_left_s: time left in the current half, s.
    """

    frame: int
    t_s: float
    robots: tuple[RobotRecord, ...]
    ball: BallRecord | None
    stage: str
    command: str
    blue_goals: int
    yellow_goals: int
    time_left_s: float

    def to_json(self) -> dict[str, object]:
        """The log line's object (see the module docstring)."""
        return {
            "frame": self.frame,
            "t_s": round(self.t_s, 6),
            "robots": [{"team": r.team, "id": r.robot_id, "x_m": round(r.x_m, 4),
                        "y_m": round(r.y_m, 4), "theta_rad": round(r.theta_rad, 5),
                        "theta_est_rad": round(r.theta_est_rad, 5)} for r in self.robots],
            "ball": (None if self.ball is None else
                     {"x_m": round(self.ball.x_m, 4), "y_m": round(self.ball.y_m, 4),
                      "vx_mps": round(self.ball.vx_mps, 4),
                      "vy_mps": round(self.ball.vy_mps, 4)}),
            "referee": {"stage": self.stage, "command": self.command, "blue": self.blue_goals,
                        "yellow": self.yellow_goals, "time_left_s": round(self.time_left_s, 3)},
        }

    @classmethod
    def from_json(cls, doc: dict) -> FrameRecord:
        """Inverse of :meth:`to_json` (values as rounded in the log)."""
        ball = doc["ball"]
        ref = doc["referee"]
        return cls(
            frame=int(doc["frame"]),
            t_s=float(doc["t_s"]),
            robots=tuple(RobotRecord(r["team"], int(r["id"]), float(r["x_m"]), float(r["y_m"]),
                                     float(r["theta_rad"]), float(r["theta_est_rad"]))
                         for r in doc["robots"]),
            ball=(None if ball is None else
                  BallRecord(float(ball["x_m"]), float(ball["y_m"]), float(ball["vx_mps"]),
                             float(ball["vy_mps"]))),
            stage=str(ref["stage"]),
            command=str(ref["command"]),
            blue_goals=int(ref["blue"]),
            yellow_goals=int(ref["yellow"]),
            time_left_s=float(ref["time_left_s"]),
        )


# ------------------------------------------------------------------------- log


class FrameLog:
    """Writes one JSON line per frame to ``path`` (created with its folder)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: TextIO | None = self.path.open("w", encoding="utf-8")
        self.lines = 0

    def write(self, record: FrameRecord) -> None:
        """Append one frame."""
        if self._file is None:
            raise ValueError(f"{self.path}: the log is closed")
        self._file.write(json.dumps(record.to_json(), separators=(",", ":")))
        self._file.write("\n")
        self.lines += 1

    def close(self) -> None:
        """Flush and close the file."""
        if self._file is not None:
            self._file.close()
            self._file = None


def read_log(path: str | Path) -> Iterator[FrameRecord]:
    """The frames of a log written by :class:`FrameLog`, in order."""
    with Path(path).open(encoding="utf-8") as f:
        for n, line in enumerate(f, start=1):
            if not line.strip():
                continue
            try:
                yield FrameRecord.from_json(json.loads(line))
            except (ValueError, KeyError, TypeError) as exc:
                raise ValueError(f"{path}:{n}: not a match log line ({exc})") from None


# ----------------------------------------------------------------------- video


HEADER_FONT = cv2.FONT_HERSHEY_SIMPLEX
"""Font of the header line."""
HEADER_MARGIN_PX = 8
"""Space left and right of the header line, and least gap between two labels, px."""


@dataclass(frozen=True, slots=True)
class HeaderLabel:
    """One label of the header line, in the forms it may take.

    Attributes:
        variants: its texts from the fullest to the shortest; an empty last text means the
            label may be left out when the line is too narrow.
        rank: importance, 0 the most important; the least important labels are shortened
            (and then left out) first.
        right: drawn at the right end of the line (else after the labels before it).
        scale: font scale (:data:`HEADER_FONT`).
        color_bgr: text colour.
    """

    variants: tuple[str, ...]
    rank: int
    right: bool = False
    scale: float = 0.5
    color_bgr: tuple[int, int, int] = _TEXT


@dataclass(frozen=True, slots=True)
class PlacedLabel:
    """A header label as drawn: its text, left edge and width (px), and its style."""

    text: str
    x_px: int
    width_px: int
    scale: float
    color_bgr: tuple[int, int, int]


def header_labels(record: FrameRecord, title: str = "") -> tuple[HeaderLabel, ...]:
    """The header of one frame: score, stage and command, match time, time left, title.

    Most important first: the score, the time left in the half, the stage and command,
    the title, and last the match time (the video's own clock shows it).
    """
    minutes, seconds = divmod(max(0.0, record.time_left_s), 60.0)
    clock = f"{int(minutes)}:{int(seconds):02d}"
    stage = record.stage.replace("NORMAL_", "")
    labels = [
        HeaderLabel((f"BLUE {record.blue_goals} : {record.yellow_goals} YELLOW",
                     f"B {record.blue_goals}:{record.yellow_goals} Y"), rank=0),
        HeaderLabel((f"{stage}  {record.command}", record.command, ""), rank=2),
        HeaderLabel((f"t {record.t_s:6.1f} s", ""), rank=4),
        HeaderLabel((f"left {clock}", clock), rank=1),
    ]
    if title:
        parts = title.split("   ")
        shorter = tuple("   ".join(parts[k:]) for k in range(1, len(parts)))
        labels.append(HeaderLabel((title, *shorter, ""), rank=3, right=True, scale=0.45,
                                  color_bgr=(180, 180, 180)))
    return tuple(labels)


def _text_width_px(text: str, scale: float) -> int:
    return cv2.getTextSize(text, HEADER_FONT, scale, 1)[0][0] if text else 0


def header_layout(labels: tuple[HeaderLabel, ...], width_px: int) -> tuple[PlacedLabel, ...]:
    """The labels placed on a line ``width_px`` wide so that no two overlap.

    Left labels run from :data:`HEADER_MARGIN_PX` in order, separated by a gap of at
    least the margin (three spaces' width when there is room); right labels end
    :data:`HEADER_MARGIN_PX` from the right edge. While the line does not fit (widths
    measured with ``cv2.getTextSize``), the least important label that has a shorter,
    non-empty form takes it; when none has, the least important label that may be left
    out is. The most important label is kept in its shortest form whatever the width.
    """
    choice = [0] * len(labels)

    def widths() -> list[int]:
        return [_text_width_px(lab.variants[c], lab.scale) for lab, c in zip(labels, choice,
                                                                          strict=True)]

    gap = max(HEADER_MARGIN_PX, _text_width_px("   ", 0.5))

    def needed(w: list[int], gap_px: int) -> int:
        shown = [x for x in w if x > 0]
        return 2 * HEADER_MARGIN_PX + sum(shown) + gap_px * max(0, len(shown) - 1)

    by_rank = sorted(range(len(labels)), key=lambda i: -labels[i].rank)
    while needed(widths(), HEADER_MARGIN_PX) > width_px:
        shorter = [i for i in by_rank if choice[i] + 1 < len(labels[i].variants)]
        kept = [i for i in shorter if labels[i].variants[choice[i] + 1]]
        if not shorter:
            break
        choice[(kept or shorter)[0]] += 1
    w = widths()
    if needed(w, gap) > width_px:
        gap = HEADER_MARGIN_PX
    placed = []
    x = HEADER_MARGIN_PX
    for lab, c, wi in zip(labels, choice, w, strict=True):
        if wi == 0 or lab.right:
            continue
        placed.append(PlacedLabel(lab.variants[c], x, wi, lab.scale, lab.color_bgr))
        x += wi + gap
    x = width_px - HEADER_MARGIN_PX
    for lab, c, wi in reversed(list(zip(labels, choice, w, strict=True))):
        if wi == 0 or not lab.right:
            continue
        placed.append(PlacedLabel(lab.variants[c], x - wi, wi, lab.scale, lab.color_bgr))
        x -= wi + gap
    return tuple(placed)


class TopView:
    """Draws schematic top views of a field: background once, then frames.

    Args:
        field_: the field to draw.
        px_per_m: scale (80 px/m gives 768 × 568 for Division B).
        header_px: height of the text band above the field.
    """

    def __init__(self, field_: Field, px_per_m: float = 80.0, header_px: int = 40) -> None:
        if not (math.isfinite(px_per_m) and px_per_m > 5.0):
            raise ValueError(f"px_per_m: must be > 5, got {px_per_m!r}")
        self.field = field_
        self.scale = float(px_per_m)
        self.header_px = int(header_px)
        margin = 0.05
        self._x0 = field_.wall_half_length_m + margin
        self._y0 = field_.wall_half_width_m + margin
        w = math.ceil(2.0 * self._x0 * self.scale)
        h = math.ceil(2.0 * self._y0 * self.scale) + self.header_px
        self.width_px = w + (w % 2)   # even sizes keep every video codec happy
        self.height_px = h + (h % 2)
        self._background = self._draw_background()
        self._trails: dict[tuple[str, int] | str, deque[tuple[int, int]]] = {}

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in pixels."""
        return self.width_px, self.height_px

    def _px(self, x_m: float, y_m: float) -> tuple[int, int]:
        """World point → pixel (x right, y up in the world; image rows go down)."""
        return (round((x_m + self._x0) * self.scale),
                round(self.header_px + (self._y0 - y_m) * self.scale))

    def _draw_background(self) -> np.ndarray:
        f = self.field
        img = np.empty((self.height_px, self.width_px, 3), np.uint8)
        img[:] = _OUTSIDE
        img[: self.header_px] = _HEADER
        wx, wy = f.wall_half_length_m, f.wall_half_width_m
        cv2.rectangle(img, self._px(-wx, wy), self._px(wx, -wy), _CARPET, -1)
        thick = max(1, round(max(f.line_width_m, 0.01) * self.scale))
        for (x0, y0), (x1, y1) in f.line_segments():
            cv2.line(img, self._px(x0, y0), self._px(x1, y1), _LINE, thick, cv2.LINE_AA)
        circle = f.center_circle()
        if circle is not None:
            (cx, cy), r = circle
            cv2.circle(img, self._px(cx, cy), round(r * self.scale), _LINE, thick,
                       cv2.LINE_AA)
        segments = f.wall_segments()
        for k, ((x0, y0), (x1, y1)) in enumerate(segments):
            colour = _WALL if k < 4 else _GOAL
            cv2.line(img, self._px(x0, y0), self._px(x1, y1), colour, max(2, thick + 1),
                     cv2.LINE_AA)
        return img

    def track(self, record: FrameRecord) -> None:
        """Extend the tracks with one frame (without drawing it)."""
        for r in record.robots:
            self._trail((r.team, r.robot_id)).append(self._px(r.x_m, r.y_m))
        if record.ball is not None:
            self._trail("ball").append(self._px(record.ball.x_m, record.ball.y_m))

    def draw(self, record: FrameRecord, title: str = "") -> np.ndarray:
        """The image (BGR, ``size``) of one frame; the tracks grow by it first."""
        self.track(record)
        img = self._background.copy()
        s = self.scale
        for key, trail in self._trails.items():
            if len(trail) < 2:
                continue
            colour = _BALL if key == "ball" else TEAM_COLORS_BGR.get(key[0], _TEXT)
            pts = np.array(trail, np.int32).reshape(-1, 1, 2)
            cv2.polylines(img, [pts], False, tuple(int(0.6 * c) for c in colour), 1, cv2.LINE_AA)
        rr = max(3, round(ROBOT_RADIUS_M * s))
        font = HEADER_FONT
        for r in record.robots:
            colour = TEAM_COLORS_BGR.get(r.team, _TEXT)
            c = self._px(r.x_m, r.y_m)
            cv2.circle(img, c, rr, colour, -1, cv2.LINE_AA)
            cv2.circle(img, c, rr, (20, 20, 20), 1, cv2.LINE_AA)
            ct, st = math.cos(r.theta_rad), math.sin(r.theta_rad)
            rim = self._px(r.x_m + ROBOT_RADIUS_M * ct, r.y_m + ROBOT_RADIUS_M * st)
            tip = self._px(r.x_m + 1.8 * ROBOT_RADIUS_M * ct, r.y_m + 1.8 * ROBOT_RADIUS_M * st)
            cv2.line(img, rim, tip, _TEXT, 2, cv2.LINE_AA)
            ink = (10, 10, 10) if r.team == "yellow" else _TEXT
            cv2.putText(img, str(r.robot_id), (c[0] - 3, c[1] + 4), font, 0.33, ink, 1,
                        cv2.LINE_AA)
        if record.ball is not None:
            cv2.circle(img, self._px(record.ball.x_m, record.ball.y_m),
                       max(3, round(BALL_DRAW_RADIUS_M * s)), _BALL, -1, cv2.LINE_AA)
        y = int(0.65 * self.header_px)
        for label in header_layout(header_labels(record, title), self.width_px):
            cv2.putText(img, label.text, (label.x_px, y), HEADER_FONT, label.scale,
                        label.color_bgr, 1, cv2.LINE_AA)
        return img

    def _trail(self, key: tuple[str, int] | str) -> deque[tuple[int, int]]:
        trail = self._trails.get(key)
        if trail is None:
            trail = self._trails[key] = deque(maxlen=TRAIL_FRAMES)
        return trail


class MatchVideo:
    """Writes the top view of every ``every``-th frame to an mp4 (``mp4v``).

    Tracks are updated on every frame, drawn on the written ones. Frames are
    drawn in the caller's thread and encoded in a background thread (OpenCV
    releases the GIL while encoding), so a second core takes most of the
    cost; the file does not depend on the threading.

    Args:
        path: output file (its folder is created).
        field_: the field.
        every: write one frame in ``every`` (2 → 30 fps of a 60 Hz match).
        title: text at the top right (e.g. the estimator modes).
        px_per_m: scale of the drawing.
    """

    def __init__(self, path: str | Path, field_: Field, every: int = 2, title: str = "",
                 px_per_m: float = 80.0) -> None:
        if isinstance(every, bool) or not isinstance(every, int) or every < 1:
            raise ValueError(f"every: must be an integer >= 1, got {every!r}")
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.view = TopView(field_, px_per_m)
        self.every = every
        self.title = title
        self.fps = 60.0 / every
        self.frames = 0
        self._seen = 0
        writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*"mp4v"), self.fps,
                                 self.view.size)
        if not writer.isOpened():
            raise OSError(f"{self.path}: cannot open an mp4v video writer")
        self._writer: cv2.VideoWriter | None = writer
        self._queue: queue.Queue[np.ndarray | None] = queue.Queue(maxsize=32)
        self._thread = threading.Thread(target=self._encode, name="match-video", daemon=True)
        self._thread.start()

    def _encode(self) -> None:
        writer = self._writer
        assert writer is not None
        while True:
            image = self._queue.get()
            if image is None:
                return
            writer.write(image)

    def write(self, record: FrameRecord) -> None:
        """Take one match frame (every frame; only every ``every``-th is encoded)."""
        if self._writer is None:
            raise ValueError(f"{self.path}: the video is closed")
        write = self._seen % self.every == 0
        self._seen += 1
        if not write:
            self.view.track(record)  # keep the tracks continuous
            return
        self._queue.put(self.view.draw(record, self.title))
        self.frames += 1

    def close(self) -> None:
        """Encode what is queued and finish the file."""
        if self._writer is not None:
            self._queue.put(None)
            self._thread.join()
            self._writer.release()
            self._writer = None


def render_log(log_path: str | Path, video_path: str | Path, field_: Field, every: int = 2,
               title: str = "") -> int:
    """Replay a frame log as a top-view video; returns the number of frames written.

    The video is encoded beside ``video_path`` and renamed onto it when complete
    (:class:`experiments.outputs.OutputSet`); ``video_path`` must not be the log."""
    from experiments.outputs import OutputSet

    with OutputSet(inputs=(log_path,), force=True) as outputs:
        video = MatchVideo(outputs.file(video_path, "video_path"), field_, every=every,
                           title=title)
        try:
            for record in read_log(log_path):
                video.write(record)
        finally:
            video.close()
    return video.frames


__all__ = [
    "TEAM_COLORS_BGR",
    "TRAIL_FRAMES",
    "BallRecord",
    "FrameLog",
    "FrameRecord",
    "HeaderLabel",
    "MatchVideo",
    "PlacedLabel",
    "RobotRecord",
    "TopView",
    "header_labels",
    "header_layout",
    "read_log",
    "render_log",
]
