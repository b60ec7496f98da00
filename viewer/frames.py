"""What the page draws, as frozen dataclasses, and the one place the league's mm become m.

Every source (multicast vision and referee, our heading estimates, SSL log files, the
project's JSON-lines match logs, the in-process match) ends in these types; the web page
receives their :meth:`to_json` and nothing else. Units: m and rad in the world frame of
SSL-Vision (origin at the field centre, x along the length, heading counter-clockwise
from +x); times in s.

Conversions from the wire (mm → m: ``x_m = x_mm / 1000``):

* :func:`field_from_geometry` — ``SSL_GeometryFieldSize`` → :class:`FieldView`;
* :func:`robots_from_detection`, :func:`balls_from_detection` — ``SSL_DetectionFrame``;
* :func:`referee_from_message` — ``Referee`` → :class:`RefereeView`;
* :func:`beliefs_from_estimates` — ``HeadingEstimates`` → believed heading by robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sslproto.messages import (
    GameEvent,
    HeadingEstimates,
    Referee,
    SSL_DetectionFrame,
    SSL_GeometryFieldSize,
    Team,
)

M_PER_MM = 1e-3
"""Metres per millimetre (the league's geometry and detections are in mm)."""
US_PER_S = 1e6
"""Microseconds per second (the referee's times are in µs)."""
TEAM_NAMES = {Team.Value("BLUE"): "blue", Team.Value("YELLOW"): "yellow"}
"""The league's ``Team`` enum → our team names."""
REFEREE_EVENTS_SHOWN = 5
"""The last game events the referee panel lists."""


def _r(value: float, digits: int = 4) -> float | None:
    """``value`` rounded for the page (0.1 mm, 1e-4 rad); None when not finite."""
    return round(value, digits) if math.isfinite(value) else None


@dataclass(frozen=True, slots=True)
class LineView:
    """One field line: end points (m), thickness (m) and the league's name."""

    x1_m: float
    y1_m: float
    x2_m: float
    y2_m: float
    thickness_m: float
    name: str


@dataclass(frozen=True, slots=True)
class ArcView:
    """One field arc: centre (m), radius (m), from angle ``a1_rad`` to ``a2_rad``
    counter-clockwise, thickness (m) and name."""

    cx_m: float
    cy_m: float
    radius_m: float
    a1_rad: float
    a2_rad: float
    thickness_m: float
    name: str


@dataclass(frozen=True, slots=True)
class FieldView:
    """The field as the geometry packet describes it (m).

    Attributes:
        length_m, width_m: playing area (touch line, goal line).
        goal_width_m, goal_depth_m: each goal's mouth and depth.
        boundary_width_m: run-off beyond the lines.
        defense_depth_m, defense_width_m: each defense area (0 when not sent).
        lines, arcs: the drawn markings.
    """

    length_m: float
    width_m: float
    goal_width_m: float
    goal_depth_m: float
    boundary_width_m: float
    defense_depth_m: float
    defense_width_m: float
    lines: tuple[LineView, ...]
    arcs: tuple[ArcView, ...]

    def to_json(self) -> dict[str, object]:
        """The page's field object."""
        return {
            "length_m": self.length_m, "width_m": self.width_m,
            "goal_width_m": self.goal_width_m, "goal_depth_m": self.goal_depth_m,
            "boundary_width_m": self.boundary_width_m,
            "defense_depth_m": self.defense_depth_m, "defense_width_m": self.defense_width_m,
            "lines": [[ln.x1_m, ln.y1_m, ln.x2_m, ln.y2_m, ln.thickness_m, ln.name]
                      for ln in self.lines],
            "arcs": [[a.cx_m, a.cy_m, a.radius_m, a.a1_rad, a.a2_rad, a.thickness_m, a.name]
                     for a in self.arcs],
        }


@dataclass(frozen=True, slots=True)
class RobotView:
    """One robot: team ("blue" | "yellow"), pattern id, position (m), heading as seen
    (rad), the heading its own estimator believes (rad; None when nobody publishes it),
    the heading error ``wrap(believed − true)`` in [−π, π) against the *true* heading
    (rad; None without a belief; the seen heading carries vision noise, so the error
    comes from the source that knows the truth) and the estimator's name ("" unknown)."""

    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float
    believed_rad: float | None = None
    heading_error_rad: float | None = None
    estimator: str = ""

    def to_json(self) -> dict[str, object]:
        """The page's robot object (``th``: heading seen, ``est``: believed)."""
        return {"team": self.team, "id": self.robot_id, "x": _r(self.x_m), "y": _r(self.y_m),
                "th": _r(self.theta_rad),
                "est": None if self.believed_rad is None else _r(self.believed_rad),
                "err": (None if self.heading_error_rad is None
                        else _r(self.heading_error_rad, 5)),
                "estimator": self.estimator}


@dataclass(frozen=True, slots=True)
class BallView:
    """One ball's position (m)."""

    x_m: float
    y_m: float


@dataclass(frozen=True, slots=True)
class TeamView:
    """One team as the referee reports it."""

    name: str
    score: int
    yellow_cards: int
    red_cards: int
    timeouts_left: int

    def to_json(self) -> dict[str, object]:
        """The page's team object."""
        return {"name": self.name, "score": self.score, "yellow_cards": self.yellow_cards,
                "red_cards": self.red_cards, "timeouts_left": self.timeouts_left}


@dataclass(frozen=True, slots=True)
class RefereeView:
    """The referee state as the game controller's UI shows it.

    Attributes:
        stage, command: the league's names (``NORMAL_FIRST_HALF``, ``STOP``...).
        stage_time_left_s: time left in the stage, s (negative in overtime).
        blue, yellow: the teams.
        next_command: the league's name of the command that follows, or "".
        events: the last game events' type names, newest last.
        command_counter: increments with every new command.
    """

    stage: str
    command: str
    stage_time_left_s: float
    blue: TeamView
    yellow: TeamView
    next_command: str
    events: tuple[str, ...]
    command_counter: int

    def to_json(self) -> dict[str, object]:
        """The page's referee object."""
        return {"stage": self.stage, "command": self.command,
                "time_left_s": round(self.stage_time_left_s, 3),
                "blue": self.blue.to_json(), "yellow": self.yellow.to_json(),
                "next_command": self.next_command, "events": list(self.events),
                "counter": self.command_counter}


@dataclass(frozen=True, slots=True)
class Frame:
    """One drawn frame: time (s), frame number, robots, balls, the referee (or None)."""

    t_s: float
    frame_number: int
    robots: tuple[RobotView, ...]
    balls: tuple[BallView, ...]
    referee: RefereeView | None

    def to_json(self) -> dict[str, object]:
        """The page's frame message."""
        return {"type": "frame", "t_s": round(self.t_s, 4), "frame": self.frame_number,
                "robots": [r.to_json() for r in self.robots],
                "balls": [[_r(b.x_m), _r(b.y_m)] for b in self.balls],
                "referee": None if self.referee is None else self.referee.to_json()}


@dataclass(frozen=True, slots=True)
class TimelineEvent:
    """A point of a recording to jump to: frame index, time (s), kind ("goal", "foul",
    "kick", "command") and a short text."""

    index: int
    t_s: float
    kind: str
    text: str

    def to_json(self) -> dict[str, object]:
        """The page's event object."""
        return {"index": self.index, "t_s": round(self.t_s, 3), "kind": self.kind,
                "text": self.text}


# ------------------------------------------------------------------ from the wire


def field_from_geometry(size: SSL_GeometryFieldSize) -> FieldView:
    """The field of a geometry packet, mm → m."""
    lines = tuple(LineView(ln.p1.x * M_PER_MM, ln.p1.y * M_PER_MM, ln.p2.x * M_PER_MM,
                           ln.p2.y * M_PER_MM, ln.thickness * M_PER_MM, ln.name)
                  for ln in size.field_lines)
    arcs = tuple(ArcView(a.center.x * M_PER_MM, a.center.y * M_PER_MM, a.radius * M_PER_MM,
                         a.a1, a.a2, a.thickness * M_PER_MM, a.name) for a in size.field_arcs)
    return FieldView(
        length_m=size.field_length * M_PER_MM, width_m=size.field_width * M_PER_MM,
        goal_width_m=size.goal_width * M_PER_MM, goal_depth_m=size.goal_depth * M_PER_MM,
        boundary_width_m=size.boundary_width * M_PER_MM,
        defense_depth_m=size.penalty_area_depth * M_PER_MM,
        defense_width_m=size.penalty_area_width * M_PER_MM, lines=lines, arcs=arcs)


def robots_from_detection(frame: SSL_DetectionFrame) -> list[tuple[float, RobotView]]:
    """(confidence, robot) of every robot of one camera's detection frame, mm → m."""
    out = []
    for team, robots in (("blue", frame.robots_blue), ("yellow", frame.robots_yellow)):
        for r in robots:
            if not r.HasField("robot_id"):
                continue  # SSL-Vision may report a robot it could not identify
            theta = r.orientation if r.HasField("orientation") else math.nan
            out.append((r.confidence, RobotView(team, int(r.robot_id), r.x * M_PER_MM,
                                                r.y * M_PER_MM, theta)))
    return out


def balls_from_detection(frame: SSL_DetectionFrame) -> list[tuple[float, BallView]]:
    """(confidence, ball) of every ball of one camera's detection frame, mm → m."""
    return [(b.confidence, BallView(b.x * M_PER_MM, b.y * M_PER_MM)) for b in frame.balls]


def _team(info: Referee.TeamInfo) -> TeamView:
    return TeamView(name=info.name, score=int(info.score), yellow_cards=int(info.yellow_cards),
                    red_cards=int(info.red_cards), timeouts_left=int(info.timeouts))


def _event_name(event: GameEvent) -> str:
    return GameEvent.Type.Name(event.type) if event.HasField("type") else "GAME_EVENT"


def referee_from_message(msg: Referee) -> RefereeView:
    """The panel's state of one ``Referee`` message (µs → s)."""
    return RefereeView(
        stage=Referee.Stage.Name(msg.stage), command=Referee.Command.Name(msg.command),
        stage_time_left_s=msg.stage_time_left / US_PER_S,
        blue=_team(msg.blue), yellow=_team(msg.yellow),
        next_command=(Referee.Command.Name(msg.next_command)
                      if msg.HasField("next_command") else ""),
        events=tuple(_event_name(e) for e in msg.game_events)[-REFEREE_EVENTS_SHOWN:],
        command_counter=int(msg.command_counter))


def wrap_rad(angle_rad: float) -> float:
    """``angle`` wrapped to [−π, π)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True, slots=True)
class Belief:
    """What one robot believes: its heading (rad), its error ``wrap(believed − true)``
    (rad) and its estimator's name."""

    believed_rad: float
    error_rad: float
    estimator: str


def beliefs_from_estimates(msg: HeadingEstimates) -> dict[tuple[str, int], Belief]:
    """:class:`Belief` by (team, id) of one ``HeadingEstimates``."""
    out = {}
    for r in msg.robots:
        team = TEAM_NAMES.get(r.robot_id.team)
        if team is not None:
            believed = float(r.believed_heading)
            out[(team, int(r.robot_id.id))] = Belief(
                believed, wrap_rad(believed - float(r.true_heading)), r.estimator)
    return out


__all__ = [
    "M_PER_MM",
    "REFEREE_EVENTS_SHOWN",
    "TEAM_NAMES",
    "ArcView",
    "BallView",
    "Belief",
    "FieldView",
    "Frame",
    "LineView",
    "RefereeView",
    "RobotView",
    "TeamView",
    "TimelineEvent",
    "balls_from_detection",
    "beliefs_from_estimates",
    "field_from_geometry",
    "referee_from_message",
    "robots_from_detection",
    "wrap_rad",
]
