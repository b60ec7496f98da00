"""``smallsize match --ssl-log FILE.log``: an in-process match as an SSL log file.

Each camera frame the match records what a league tool would have seen on the wire:

* an ``SSL_WrapperPacket`` detection frame of the observations the team AIs received
  (the world model's robots and ball — simulator truth with vision-like noise and
  latency, or the vision pipeline's output with ``--vision camera``), mm and rad,
  camera 0, frame numbers from 0; a geometry packet first and every 3 s;
* a ``Referee`` message on every command change and otherwise at 10 Hz (stage, command,
  counter, score, time left, designated position, the game events that caused the
  command).

Times are simulated time from the epoch (t = 0 s is 1970-01-01T00:00:00Z): a match is
not played in real time, and a fixed epoch keeps the same seed's log byte-identical.
``smallsize log info`` and ``smallsize log play`` read it like any league log.

``smallsize match --view`` (:class:`MatchViewFeed`): the same messages, plus our
``HeadingEstimates`` (each robot's true heading and the one its estimator holds), go
to the web viewer (:class:`viewer.app.FeedView`) instead of a file, and the match is
paced to ``speed`` × real time while it is watched. The feed only reads the world and
sleeps: the match is the same, bit for bit, with or without it.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Protocol

from sim2d import World
from sim2d.server_protocol import (
    HeadingBelief,
    SeenRobot,
    detection_frame,
    detection_packet,
    estimates_message,
    geometry_packet,
)
from sslproto.logfile import LogWriter, MessageType
from strategy.referee.wire import TeamDetails, referee_message
from strategy.types import Command, GameEvent, RefereeState, WorldState
from vision.field import MAX_ROBOT_HEIGHT_M, TEAMS, Field

GEOMETRY_EVERY_S = 3.0
"""A geometry packet at the start and this often, s (as SSL-Vision sends it)."""

REFEREE_EVERY_FRAMES = 6
"""A Referee message at least every this many camera frames (10 Hz at 60 Hz)."""

_KICKOFF = (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW)


def _ns(t_s: float) -> int:
    return round(t_s * 1e9)


class RecordSink(Protocol):
    """Where the recorder's records go (:class:`sslproto.logfile.LogWriter`, or a feed)."""

    def write(self, receive_time_ns: int, message_type: int, payload: bytes) -> None: ...

    def close(self) -> object: ...

    def abort(self) -> None: ...


class SslLogRecorder:
    """Writes one match's frames and referee messages to an SSL log file.

    Args:
        path: the file (``.log`` or ``.log.gz``); written atomically on :meth:`close`.
        field: the match's field (for the geometry packets).
        sink: write the records here instead of a file at ``path``.
    """

    def __init__(self, path: Path | None, field: Field, sink: RecordSink | None = None) -> None:
        self.field = field
        if sink is None:
            if path is None:
                raise ValueError("an SSL log recorder needs a path or a sink")
            sink = LogWriter(path, overwrite=True)
        self.writer: RecordSink = sink
        self.frames = 0
        self.referee_messages = 0
        self._next_geometry_s = 0.0
        self._counter = -1
        self._command_time_s = 0.0
        self._reason: list[GameEvent] = []
        self._details = {t: TeamDetails(name=t.capitalize(), goalkeeper=0) for t in TEAMS}

    def frame(self, t_s: float, state: WorldState, ref: RefereeState,
              events: list[GameEvent]) -> None:
        """One camera frame at simulated time ``t_s``: what the teams saw, the referee's
        state after it, and the referee's events of this frame."""
        if t_s >= self._next_geometry_s:
            self.writer.write(_ns(t_s), MessageType.SSL_VISION_2014,
                              geometry_packet(self.field).SerializeToString())
            self._next_geometry_s = t_s + GEOMETRY_EVERY_S
        robots = [SeenRobot(r.team, r.robot_id, r.x_m, r.y_m, r.theta_rad)
                  for r in state.robots]
        ball = (state.ball.x_m, state.ball.y_m) if state.ball is not None else None
        frame = detection_frame(robots, ball, frame_number=self.frames, t_capture_s=state.t_s,
                                t_sent_s=t_s, t_capture_camera_s=state.t_s,
                                robot_height_m=MAX_ROBOT_HEIGHT_M)
        self.writer.write(_ns(t_s), MessageType.SSL_VISION_2014,
                          detection_packet(frame).SerializeToString())
        changed = ref.command_counter != self._counter
        if changed:
            self._counter = ref.command_counter
            self._command_time_s = t_s
            self._reason = list(events)
        else:
            self._reason.extend(events)
        if changed or self.frames % REFEREE_EVERY_FRAMES == 0:
            msg = referee_message(
                ref, packet_timestamp_us=round(t_s * 1e6),
                command_timestamp_us=round(self._command_time_s * 1e6),
                blue=self._details["blue"], yellow=self._details["yellow"],
                events=self._reason,
                next_command=Command.NORMAL_START if ref.command in _KICKOFF else None)
            self.writer.write(_ns(t_s), MessageType.SSL_REFBOX_2013, msg.SerializeToString())
            self.referee_messages += 1
        self.frames += 1

    def close(self) -> None:
        """Finish the file (renamed onto its path)."""
        self.writer.close()

    def abort(self) -> None:
        """Drop the file (nothing is left at its path)."""
        self.writer.abort()


class _FeedSink:
    """:class:`RecordSink` handing every record to a viewer feed (nothing to close)."""

    def __init__(self, feed: object) -> None:
        self.feed = feed

    def write(self, receive_time_ns: int, message_type: int, payload: bytes) -> None:
        self.feed.packet(int(message_type), payload)  # type: ignore[attr-defined]

    def close(self) -> None:
        return None

    def abort(self) -> None:
        return None


class MatchViewFeed:
    """The in-process match on the web viewer (module docstring).

    Args:
        field: the match's field.
        port: the viewer's TCP port on 127.0.0.1 (0: any free port).
        speed: simulated seconds per wall second while watched (> 0).
    Raises OSError (one line) when the port cannot be opened.
    """

    def __init__(self, field: Field, port: int, speed: float = 1.0) -> None:
        from viewer.app import FeedView
        from viewer.state import ESTIMATES_TYPE

        self.view = FeedView(port=port)
        self.view.start()
        self._estimates_type = ESTIMATES_TYPE
        self.recorder = SslLogRecorder(None, field, sink=_FeedSink(self.view))
        self.speed = float(speed)
        self._wall0: float | None = None
        self._t0_s = 0.0

    @property
    def url(self) -> str:
        """The page's address."""
        return self.view.server.url

    def frame(self, world: World, state: WorldState, ref: RefereeState,
              events: list[GameEvent]) -> None:
        """One camera frame: the robots' beliefs (truth beside them), then the frame
        as :meth:`SslLogRecorder.frame` writes it; then wait until its wall time."""
        beliefs = [HeadingBelief(team, rid, th, world.robot_estimate(team, rid),
                                 world.robot_controller(team, rid).mode)
                   for team, rid, _, _, th in world.robot_poses()]
        msg = estimates_message(beliefs, frame_number=self.recorder.frames,
                                t_capture_s=world.time_s)
        self.view.packet(self._estimates_type, msg.SerializeToString())
        self.recorder.frame(world.time_s, state, ref, events)
        now = time.monotonic()
        if self._wall0 is None:
            self._wall0, self._t0_s = now, world.time_s
        ahead_s = self._wall0 + (world.time_s - self._t0_s) / self.speed - now
        if ahead_s > 0:
            time.sleep(ahead_s)

    def close(self) -> None:
        """Stop the viewer."""
        self.view.close()
