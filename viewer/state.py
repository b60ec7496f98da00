"""Folding the wire's packets into drawn frames: one :class:`LiveState` per source.

The packets come one at a time, as SSL-Vision, the game controller and our simulator
send them (or as an SSL log file recorded them):

* a geometry packet replaces the field (:attr:`LiveState.field`);
* a detection frame of camera *c* replaces camera *c*'s robots and balls, and makes a
  :class:`~viewer.frames.Frame` of every camera seen within ``camera_timeout_s`` of it
  (a robot seen by two cameras: the more confident detection wins), with the latest
  referee state and the latest believed headings (when not older than the timeout);
* a ``Referee`` message replaces the referee state;
* a ``HeadingEstimates`` message replaces the believed headings.

Bytes that do not parse are counted (:attr:`LiveState.decode_errors`), never raised:
nothing a sender puts on the wire stops the viewer.
"""

from __future__ import annotations

from dataclasses import replace

from sslproto.messages import DecodeError, HeadingEstimates, Referee, SSL_WrapperPacket
from viewer.frames import (
    BallView,
    Belief,
    FieldView,
    Frame,
    RefereeView,
    RobotView,
    balls_from_detection,
    beliefs_from_estimates,
    field_from_geometry,
    referee_from_message,
    robots_from_detection,
)

VISION_TYPE = 4
"""SSL log message type of an ``SSL_WrapperPacket`` (SSL_VISION_2014)."""
REFEREE_TYPE = 3
"""SSL log message type of a ``Referee`` (SSL_REFBOX_2013)."""
ESTIMATES_TYPE = 1000
"""Our tag for a ``HeadingEstimates`` payload in :meth:`LiveState.packet` (the in-process
match's feed; not a league number, and not written to files)."""
CAMERA_TIMEOUT_S = 0.5
"""A camera (or the estimates) not heard of for this long, s, no longer counts."""


class LiveState:
    """The latest field, cameras, referee and beliefs of one source (module docstring)."""

    def __init__(self, camera_timeout_s: float = CAMERA_TIMEOUT_S) -> None:
        self.camera_timeout_s = camera_timeout_s
        self.field: FieldView | None = None
        self.referee: RefereeView | None = None
        self.decode_errors = 0
        self.frames = 0
        self._cameras: dict[int, tuple[float, list[tuple[float, RobotView]],
                                       list[tuple[float, BallView]]]] = {}
        self._beliefs: dict[tuple[str, int], Belief] = {}
        self._beliefs_t_s = float("-inf")

    def packet(self, message_type: int, payload: bytes) -> Frame | None:
        """One packet of type ``message_type`` (:data:`VISION_TYPE`,
        :data:`REFEREE_TYPE`, :data:`ESTIMATES_TYPE`; others are ignored); returns the
        new frame when it was a detection, else None."""
        if message_type == VISION_TYPE:
            return self.vision(payload)
        if message_type == REFEREE_TYPE:
            self.referee_packet(payload)
        elif message_type == ESTIMATES_TYPE:
            self.estimates(payload)
        return None

    def vision(self, payload: bytes) -> Frame | None:
        """An ``SSL_WrapperPacket``: geometry and/or a detection frame."""
        packet = SSL_WrapperPacket()
        try:
            packet.ParseFromString(payload)
        except DecodeError:
            self.decode_errors += 1
            return None
        if packet.HasField("geometry") and packet.geometry.HasField("field"):
            self.field = field_from_geometry(packet.geometry.field)
        if not packet.HasField("detection"):
            return None
        d = packet.detection
        t_s = float(d.t_capture)
        self._cameras[int(d.camera_id)] = (t_s, robots_from_detection(d),
                                           balls_from_detection(d))
        return self._frame(t_s, int(d.frame_number))

    def referee_packet(self, payload: bytes) -> None:
        """A ``Referee`` message."""
        msg = Referee()
        try:
            msg.ParseFromString(payload)
            self.referee = referee_from_message(msg)
        except (DecodeError, ValueError):
            self.decode_errors += 1

    def estimates(self, payload: bytes) -> None:
        """A ``HeadingEstimates`` message."""
        msg = HeadingEstimates()
        try:
            msg.ParseFromString(payload)
        except DecodeError:
            self.decode_errors += 1
            return
        self._beliefs = beliefs_from_estimates(msg)
        self._beliefs_t_s = float(msg.t_capture)

    def _frame(self, t_s: float, frame_number: int) -> Frame:
        horizon = t_s - self.camera_timeout_s
        for cam in [c for c, (seen, _, _) in self._cameras.items() if seen < horizon]:
            del self._cameras[cam]
        best: dict[tuple[str, int], tuple[float, RobotView]] = {}
        balls: list[BallView] = []
        for _, robots, cam_balls in sorted(self._cameras.values(), key=lambda c: c[0]):
            for confidence, robot in robots:
                key = (robot.team, robot.robot_id)
                if key not in best or confidence >= best[key][0]:
                    best[key] = (confidence, robot)
            balls.extend(b for _, b in cam_balls)
        beliefs = self._beliefs if self._beliefs_t_s >= horizon else {}
        robots_out = []
        for key in sorted(best):
            robot = best[key][1]
            belief = beliefs.get(key)
            if belief is not None:
                robot = replace(robot, believed_rad=belief.believed_rad,
                                heading_error_rad=belief.error_rad,
                                estimator=belief.estimator)
            robots_out.append(robot)
        self.frames += 1
        return Frame(t_s=t_s, frame_number=frame_number, robots=tuple(robots_out),
                     balls=tuple(balls), referee=self.referee)


__all__ = ["CAMERA_TIMEOUT_S", "ESTIMATES_TYPE", "REFEREE_TYPE", "VISION_TYPE", "LiveState"]
