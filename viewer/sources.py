"""Where the viewer's frames come from: the network, or a recorded file.

* :class:`MulticastListener` — a thread receiving SSL-Vision (detections, geometry), the
  game controller's ``Referee`` and our ``HeadingEstimates`` on their UDP addresses,
  folding them in a :class:`viewer.state.LiveState` and handing every new frame (and a
  changed field) to a callback.
* :func:`read_recording` — a whole file as a :class:`Recording` for the page's transport
  (play, pause, scrub, step, jump to events): an SSL log file (``.log``, ``.log.gz``:
  vision and referee; other record types skipped, as league readers do) or the
  project's JSON-lines match log (``.jsonl``: simulator truth with the believed
  heading of every robot, ``smallsize match --log``).

:func:`timeline_events` finds the points to jump to: goals (a score changes), fouls
(a free kick or penalty is awarded, named by the referee's last game event), other
command changes, and kicks (the ball's speed between two frames jumps by more than
:data:`KICK_SPEED_JUMP_MPS`).
"""

from __future__ import annotations

import json
import math
import select
import threading
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from sslproto.logfile import LogFormatError, LogReader
from sslproto.udp import LOOPBACK_INTERFACE, Address, UdpReceiver
from viewer.frames import (
    BallView,
    FieldView,
    Frame,
    RefereeView,
    RobotView,
    TeamView,
    TimelineEvent,
    field_from_geometry,
    wrap_rad,
)
from viewer.state import ESTIMATES_TYPE, REFEREE_TYPE, VISION_TYPE, LiveState
from vision.field import Field
from vision.wire import field_size

MIN_FRAME_INTERVAL_S = 1.0 / 65.0
"""An SSL log's merged frames closer together than this are not kept (several cameras
each send 60 Hz: the recording keeps about 60 frames a second), s."""
KICK_SPEED_JUMP_MPS = 1.5
"""A ball whose speed grows by more than this between two frames was kicked, m/s."""
KICK_REFRACTORY_S = 0.5
"""Kicks closer together than this count once, s."""
FOUL_COMMANDS = frozenset({"DIRECT_FREE_BLUE", "DIRECT_FREE_YELLOW", "INDIRECT_FREE_BLUE",
                           "INDIRECT_FREE_YELLOW", "PREPARE_PENALTY_BLUE",
                           "PREPARE_PENALTY_YELLOW"})
"""Commands that follow a foul (or another infringement the referee punishes)."""


class RecordingError(ValueError):
    """A file that cannot be read as a recording; the message is one line."""


@dataclass(frozen=True)
class Recording:
    """A whole recorded file: the field, every frame in order, the events to jump to."""

    source: str
    field: FieldView | None
    frames: tuple[Frame, ...]
    events: tuple[TimelineEvent, ...]

    def to_json(self) -> dict[str, object]:
        """The page's recording document."""
        return {"source": self.source,
                "field": None if self.field is None else self.field.to_json(),
                "frames": [f.to_json() for f in self.frames],
                "events": [e.to_json() for e in self.events]}


# ------------------------------------------------------------------- timeline


def timeline_events(frames: Iterable[Frame]) -> list[TimelineEvent]:
    """Goals, fouls, command changes and kicks of ``frames`` (module docstring)."""
    out: list[TimelineEvent] = []
    last_ref: RefereeView | None = None
    last_ball: tuple[float, float, float] | None = None  # t_s, x_m, y_m
    last_speed = 0.0
    last_kick_s = -math.inf
    for index, frame in enumerate(frames):
        ref = frame.referee
        if ref is not None and last_ref is not None:
            for team, now, before in (("blue", ref.blue, last_ref.blue),
                                      ("yellow", ref.yellow, last_ref.yellow)):
                if now.score > before.score:
                    out.append(TimelineEvent(index, frame.t_s, "goal",
                                             f"goal {team} ({ref.blue.score}:"
                                             f"{ref.yellow.score})"))
            if ref.command_counter != last_ref.command_counter:
                if ref.command in FOUL_COMMANDS:
                    why = ref.events[-1] if ref.events else "foul"
                    out.append(TimelineEvent(index, frame.t_s, "foul",
                                             f"{why} → {ref.command}"))
                else:
                    out.append(TimelineEvent(index, frame.t_s, "command", ref.command))
        elif ref is not None:
            out.append(TimelineEvent(index, frame.t_s, "command", ref.command))
        if ref is not None:
            last_ref = ref
        if frame.balls:
            b = frame.balls[0]
            if last_ball is not None and frame.t_s > last_ball[0]:
                speed = math.hypot(b.x_m - last_ball[1], b.y_m - last_ball[2]) / (
                    frame.t_s - last_ball[0])
                if (speed - last_speed > KICK_SPEED_JUMP_MPS
                        and frame.t_s - last_kick_s >= KICK_REFRACTORY_S):
                    out.append(TimelineEvent(index, frame.t_s, "kick",
                                             f"kick {speed:.1f} m/s"))
                    last_kick_s = frame.t_s
                last_speed = speed
            last_ball = (frame.t_s, b.x_m, b.y_m)
    return out


# ------------------------------------------------------------------- files


def read_ssl_log(path: Path) -> Recording:
    """An SSL log file: a frame per detection (geometry, referee folded in), at most one
    per :data:`MIN_FRAME_INTERVAL_S` of capture time."""
    state = LiveState()
    frames: list[Frame] = []
    last_t_s = -math.inf
    try:
        with LogReader(path) as reader:
            for record in reader:
                if record.message_type not in (VISION_TYPE, REFEREE_TYPE):
                    continue  # tracker, legacy, index, other teams' types: skipped
                frame = state.packet(int(record.message_type), record.payload)
                if frame is not None and frame.t_s - last_t_s >= MIN_FRAME_INTERVAL_S:
                    frames.append(frame)
                    last_t_s = frame.t_s
    except LogFormatError as exc:
        raise RecordingError(str(exc)) from None
    if not frames:
        raise RecordingError(f"{path}: no vision detection frame in the log")
    return Recording(str(path), state.field, tuple(frames), tuple(timeline_events(frames)))


def _jsonl_frame(doc: dict) -> Frame:
    robots = []
    for r in doc["robots"]:
        theta, est = float(r["theta_rad"]), float(r["theta_est_rad"])
        robots.append(RobotView(str(r["team"]), int(r["id"]), float(r["x_m"]),
                                float(r["y_m"]), theta, est, wrap_rad(est - theta)))
    ball = doc["ball"]
    ref = doc["referee"]
    referee = RefereeView(
        stage=str(ref["stage"]), command=str(ref["command"]),
        stage_time_left_s=float(ref["time_left_s"]),
        blue=TeamView("Blue", int(ref["blue"]), 0, 0, 0),
        yellow=TeamView("Yellow", int(ref["yellow"]), 0, 0, 0),
        next_command="", events=(), command_counter=0)
    return Frame(t_s=float(doc["t_s"]), frame_number=int(doc["frame"]), robots=tuple(robots),
                 balls=() if ball is None else (BallView(float(ball["x_m"]),
                                                         float(ball["y_m"])),),
                 referee=referee)


def _with_counters(frames: list[Frame]) -> list[Frame]:
    """The JSON-lines log has no command counter: count the command changes."""
    out, counter, last = [], 0, None
    for f in frames:
        ref = f.referee
        if ref is not None:
            if last is not None and ref.command != last:
                counter += 1
            last = ref.command
            f = Frame(f.t_s, f.frame_number, f.robots, f.balls,
                      RefereeView(ref.stage, ref.command, ref.stage_time_left_s, ref.blue,
                                  ref.yellow, ref.next_command, ref.events, counter))
        out.append(f)
    return out


def read_jsonl(path: Path) -> Recording:
    """The project's JSON-lines match log (``smallsize match --log``; simulator truth).
    It has no geometry: the field is Division A's when a team has more than 6 robots,
    else Division B's."""
    frames: list[Frame] = []
    try:
        with path.open(encoding="utf-8") as f:
            for n, line in enumerate(f, start=1):
                if not line.strip():
                    continue
                try:
                    frames.append(_jsonl_frame(json.loads(line)))
                except (ValueError, KeyError, TypeError) as exc:
                    raise RecordingError(f"{path}:{n}: not a match log line "
                                         f"({type(exc).__name__}: {exc})") from None
    except UnicodeDecodeError:
        raise RecordingError(f"{path}: not a text file (a JSON-lines match log is "
                             "UTF-8 text)") from None
    if not frames:
        raise RecordingError(f"{path}: no frame in the log")
    per_team = max(sum(1 for r in frames[0].robots if r.team == t) for t in ("blue", "yellow"))
    preset = Field.division_a() if per_team > 6 else Field.division_b()
    frames = _with_counters(frames)
    return Recording(str(path), field_from_geometry(field_size(preset)), tuple(frames),
                     tuple(timeline_events(frames)))


def read_recording(path: str | Path) -> Recording:
    """A ``.jsonl`` match log or an SSL log file (``.log``, ``.log.gz``, anything else);
    raises OSError (missing, unreadable) or :class:`RecordingError` (one line)."""
    p = Path(path)
    if p.is_dir():
        raise IsADirectoryError(21, "is a folder, not a log file", str(p))
    if p.suffix == ".jsonl":
        return read_jsonl(p)
    return read_ssl_log(p)


# ------------------------------------------------------------------- network


class MulticastListener:
    """Receives vision, referee and estimates on their addresses, in a thread.

    Args:
        vision, referee, estimates: the addresses (multicast groups or unicast); None
            leaves that stream out.
        on_frame: called (in the listener's thread) with every new :class:`Frame`.
        on_field: called with the field whenever a geometry packet changes it.
        interface: the interface (IPv4 address) the groups are joined on.

    Opening raises :class:`sslproto.udp.PortInUseError` or OSError (one line).
    """

    def __init__(self, vision: Address | None, referee: Address | None,
                 estimates: Address | None, on_frame: Callable[[Frame], None],
                 on_field: Callable[[FieldView], None],
                 interface: str = LOOPBACK_INTERFACE) -> None:
        self.state = LiveState()
        self.on_frame = on_frame
        self.on_field = on_field
        self.packets = 0
        self._receivers: dict[int, UdpReceiver] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        try:
            for kind, address in ((VISION_TYPE, vision), (REFEREE_TYPE, referee),
                                  (ESTIMATES_TYPE, estimates)):
                if address is not None:
                    self._receivers[kind] = UdpReceiver(address, interface)
        except BaseException:
            self.close()
            raise

    def start(self) -> None:
        """Start receiving (a daemon thread)."""
        self._thread = threading.Thread(target=self._run, name="viewer-listener",
                                        daemon=True)
        self._thread.start()

    def _run(self) -> None:
        by_fd = {r.fileno(): (kind, r) for kind, r in self._receivers.items()}
        while not self._stop.is_set():
            ready, _, _ = select.select(list(by_fd), [], [], 0.1)
            for fd in ready:
                kind, receiver = by_fd[fd]
                while (datagram := receiver.receive(0.0)) is not None:
                    self.packets += 1
                    self._handle(kind, datagram.payload)

    def _handle(self, kind: int, payload: bytes) -> None:
        field_before = self.state.field
        frame = self.state.packet(kind, payload)
        if self.state.field is not None and self.state.field != field_before:
            self.on_field(self.state.field)
        if frame is not None:
            self.on_frame(frame)

    def close(self) -> None:
        """Stop the thread and close the sockets."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        for r in self._receivers.values():
            r.close()
        self._receivers.clear()


__all__ = [
    "FOUL_COMMANDS",
    "KICK_SPEED_JUMP_MPS",
    "MIN_FRAME_INTERVAL_S",
    "MulticastListener",
    "Recording",
    "RecordingError",
    "read_jsonl",
    "read_recording",
    "read_ssl_log",
    "timeline_events",
]
