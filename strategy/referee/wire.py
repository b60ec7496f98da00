"""The referee's output as the league's ``Referee`` message, and back.

Two functions, shared by whoever publishes our referee (``experiments.serve``) and
whoever listens to a game controller (the team client):

* :func:`referee_message` — :class:`strategy.types.RefereeState` (+ what the state does
  not carry: timestamps, team details, events, next command) → ``Referee``;
* :func:`referee_state` — ``Referee`` (ours or the official game controller's) →
  :class:`RefereeState`.

Units at the boundary are the league's: times in µs (``packet_timestamp`` and
``command_timestamp`` unix time; ``stage_time_left`` a duration), the designated
position in mm, game-event locations in m; inside, SI (s, m).

Stages and commands have the same names in both; what our enums lack maps to the nearest
regular one in :func:`referee_state` (:data:`STAGE_FROM_WIRE`, :data:`COMMAND_FROM_WIRE`):
extra time and the shoot-out to the regular halves and break, ``INDIRECT_FREE_*`` to
``DIRECT_FREE_*`` (the 2024 rules have only direct free kicks), ``BALL_PLACEMENT_*``,
``PREPARE_PENALTY_*`` and the deprecated ``GOAL_*`` to ``STOP`` (our team does not
place the ball or take penalties: it keeps its STOP distance), ``TIMEOUT_*`` to ``HALT``.
``ball_in_play`` is not on the wire: it is True under FORCE_START and False otherwise (a
client that needs it after NORMAL_START or a free kick watches the ball move 0.05 m).

Game events (:func:`game_event_message`): our kinds → the league's ``GameEvent`` oneof
and type — ``goal`` → ``goal``, ``invalid_goal`` → ``invalid_goal``, ``ball_out`` →
``ball_left_field_touch_line`` / ``_goal_line`` (by the detail's "touch line"),
``foul_crash`` → ``bot_crash_unique`` (``bot_crash_drawn`` for a drawn crash),
``foul_defense_area`` → ``attacker_touched_ball_in_defense_area`` /
``defender_in_defense_area`` / ``attacker_too_close_to_defense_area`` (by the rule in
the detail), ``foul_stop_speed`` → ``bot_too_fast_in_stop``, ``foul_stop_distance`` →
``defender_too_close_to_kick_point`` (the league's nearest event for keeping distance),
``no_progress`` → ``no_progress_in_game``. Other kinds (the match runner's ``kick``,
``shot``) are not referee events and are left out.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from sslproto.messages import GameEvent as WireGameEvent
from sslproto.messages import MatchType, Referee, Team
from strategy.types import Command, GameEvent, RefereeState, Stage

US_PER_S = 1_000_000
MM_PER_M = 1000.0
SOURCE_IDENTIFIER = "smallsize automatic referee"
"""``Referee.source_identifier`` of our messages."""

_WIRE_STAGE = Referee.Stage
_WIRE_COMMAND = Referee.Command

STAGE_FROM_WIRE: dict[str, Stage] = {
    **{s.value: s for s in Stage},
    "EXTRA_TIME_BREAK": Stage.NORMAL_HALF_TIME,
    "EXTRA_FIRST_HALF_PRE": Stage.NORMAL_FIRST_HALF_PRE,
    "EXTRA_FIRST_HALF": Stage.NORMAL_FIRST_HALF,
    "EXTRA_HALF_TIME": Stage.NORMAL_HALF_TIME,
    "EXTRA_SECOND_HALF_PRE": Stage.NORMAL_SECOND_HALF_PRE,
    "EXTRA_SECOND_HALF": Stage.NORMAL_SECOND_HALF,
    "PENALTY_SHOOTOUT_BREAK": Stage.NORMAL_HALF_TIME,
    "PENALTY_SHOOTOUT": Stage.NORMAL_SECOND_HALF,
}
"""The league's stage names → ours (the nearest regular stage where we have none)."""

COMMAND_FROM_WIRE: dict[str, Command] = {
    **{c.value: c for c in Command},
    "PREPARE_PENALTY_YELLOW": Command.STOP,
    "PREPARE_PENALTY_BLUE": Command.STOP,
    "INDIRECT_FREE_YELLOW": Command.DIRECT_FREE_YELLOW,
    "INDIRECT_FREE_BLUE": Command.DIRECT_FREE_BLUE,
    "TIMEOUT_YELLOW": Command.HALT,
    "TIMEOUT_BLUE": Command.HALT,
    "GOAL_YELLOW": Command.STOP,
    "GOAL_BLUE": Command.STOP,
    "BALL_PLACEMENT_YELLOW": Command.STOP,
    "BALL_PLACEMENT_BLUE": Command.STOP,
}
"""The league's command names → ours (see the module docstring)."""

_TEAM = {"blue": Team.Value("BLUE"), "yellow": Team.Value("YELLOW")}


@dataclass(frozen=True, slots=True)
class TeamDetails:
    """What ``TeamInfo`` carries that :class:`RefereeState` does not.

    Attributes:
        name: the team's name ("" when not known).
        goalkeeper: the keeper's pattern id.
        yellow_cards, red_cards: cards so far (our referee gives none).
        timeouts: timeouts left (rules: 4 per team in regular time).
        timeout_time_s: timeout time left, s (rules: 300 s).
    """

    name: str = ""
    goalkeeper: int = 0
    yellow_cards: int = 0
    red_cards: int = 0
    timeouts: int = 4
    timeout_time_s: float = 300.0


def _us(seconds: float) -> int:
    return round(seconds * US_PER_S)


def _fill_team(info: Referee.TeamInfo, details: TeamDetails, score: int) -> None:
    info.name = details.name
    info.score = int(score)
    info.red_cards = int(details.red_cards)
    info.yellow_cards = int(details.yellow_cards)
    info.timeouts = int(details.timeouts)
    info.timeout_time = _us(details.timeout_time_s)
    info.goalkeeper = int(details.goalkeeper)


def _location(event: GameEvent) -> tuple[float, float] | None:
    if math.isfinite(event.x_m) and math.isfinite(event.y_m):
        return (event.x_m, event.y_m)
    return None


def _set_common(body: object, event: GameEvent, bot_field: str | None = "by_bot",
                location_field: str = "location") -> None:
    body.by_team = _TEAM.get(event.team or "", Team.Value("UNKNOWN"))  # type: ignore[attr-defined]
    if bot_field is not None and event.robot_id is not None:
        setattr(body, bot_field, int(event.robot_id))
    xy = _location(event)
    if xy is not None:
        loc = getattr(body, location_field)
        loc.x, loc.y = xy


def game_event_message(event: GameEvent, epoch_s: float = 0.0) -> WireGameEvent | None:
    """One of our :class:`GameEvent`\\ s as the league's ``GameEvent`` (locations in m,
    ``created_timestamp`` = (epoch_s + t_s) in µs, ``origin`` ours), or None for a kind
    that is not a referee event."""
    out = WireGameEvent()
    kind, detail = event.kind, event.detail
    if kind in ("goal", "invalid_goal"):
        body = out.goal if kind == "goal" else out.invalid_goal
        _set_common(body, event, "kicking_bot")
        body.message = detail
        out.type = WireGameEvent.GOAL if kind == "goal" else WireGameEvent.INVALID_GOAL
    elif kind == "ball_out":
        if "touch line" in detail:
            _set_common(out.ball_left_field_touch_line, event)
            out.type = WireGameEvent.BALL_LEFT_FIELD_TOUCH_LINE
        else:
            _set_common(out.ball_left_field_goal_line, event)
            out.type = WireGameEvent.BALL_LEFT_FIELD_GOAL_LINE
    elif kind == "foul_crash":
        if detail.startswith("drawn"):
            body = out.bot_crash_drawn
            if event.robot_id is not None:
                if event.team == "blue":
                    body.bot_blue = int(event.robot_id)
                elif event.team == "yellow":
                    body.bot_yellow = int(event.robot_id)
            xy = _location(event)
            if xy is not None:
                body.location.x, body.location.y = xy
            out.type = WireGameEvent.BOT_CRASH_DRAWN
        else:
            _set_common(out.bot_crash_unique, event, "violator")
            out.type = WireGameEvent.BOT_CRASH_UNIQUE
    elif kind == "foul_defense_area":
        if detail.startswith("attacker touched"):
            _set_common(out.attacker_touched_ball_in_defense_area, event)
            out.type = WireGameEvent.ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA
        elif detail.startswith("multiple defenders"):
            _set_common(out.defender_in_defense_area, event)
            out.type = WireGameEvent.DEFENDER_IN_DEFENSE_AREA
        else:
            _set_common(out.attacker_too_close_to_defense_area, event)
            out.type = WireGameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA
    elif kind == "foul_stop_speed":
        _set_common(out.bot_too_fast_in_stop, event)
        out.type = WireGameEvent.BOT_TOO_FAST_IN_STOP
    elif kind == "foul_stop_distance":
        _set_common(out.defender_too_close_to_kick_point, event)
        out.type = WireGameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT
    elif kind == "no_progress":
        body = out.no_progress_in_game
        xy = _location(event)
        if xy is not None:
            body.location.x, body.location.y = xy
        out.type = WireGameEvent.NO_PROGRESS_IN_GAME
    else:
        return None
    out.origin.append(SOURCE_IDENTIFIER)
    out.created_timestamp = max(0, _us(epoch_s + event.t_s))
    return out


def referee_message(state: RefereeState, *, packet_timestamp_us: int,
                    command_timestamp_us: int, blue: TeamDetails = TeamDetails(),
                    yellow: TeamDetails = TeamDetails(), events: Iterable[GameEvent] = (),
                    next_command: Command | None = None, epoch_s: float = 0.0) -> Referee:
    """The ``Referee`` message of one referee state.

    Args:
        state: the referee's output (stage, command, counter, score, placement, time).
        packet_timestamp_us: when the packet is sent, unix µs.
        command_timestamp_us: when ``state.command`` was issued, unix µs.
        blue, yellow: team details the state does not carry.
        events: the game events to attach (those since the last command: the reason
            for it), converted by :func:`game_event_message`.
        next_command: the command that will follow (e.g. NORMAL_START after
            PREPARE_KICKOFF), when known.
        epoch_s: unix time of the referee's t = 0 (for the events' timestamps).
    """
    msg = Referee(packet_timestamp=int(packet_timestamp_us),
                  stage=_WIRE_STAGE.Value(state.stage.value),
                  stage_time_left=_us(state.stage_time_left_s),
                  command=_WIRE_COMMAND.Value(state.command.value),
                  command_counter=int(state.command_counter),
                  command_timestamp=int(command_timestamp_us),
                  blue_team_on_positive_half=False,
                  source_identifier=SOURCE_IDENTIFIER,
                  match_type=MatchType.Value("FRIENDLY"))
    _fill_team(msg.blue, blue, state.blue_goals)
    _fill_team(msg.yellow, yellow, state.yellow_goals)
    if state.ball_placement_xy is not None:
        x, y = state.ball_placement_xy
        msg.designated_position.x = x * MM_PER_M
        msg.designated_position.y = y * MM_PER_M
    if next_command is not None:
        msg.next_command = _WIRE_COMMAND.Value(next_command.value)
    for event in events:
        wire = game_event_message(event, epoch_s)
        if wire is not None:
            msg.game_events.append(wire)
    return msg


def referee_state(msg: Referee) -> RefereeState:
    """A ``Referee`` message (ours or the game controller's) as a :class:`RefereeState`:
    ``t_s`` = ``packet_timestamp`` in s (unix time), the nearest of our stages and
    commands (module docstring), the designated position in m while it is set."""
    stage = STAGE_FROM_WIRE[_WIRE_STAGE.Name(msg.stage)]
    command = COMMAND_FROM_WIRE[_WIRE_COMMAND.Name(msg.command)]
    placement = None
    if msg.HasField("designated_position"):
        placement = (msg.designated_position.x / MM_PER_M, msg.designated_position.y / MM_PER_M)
    return RefereeState(
        t_s=msg.packet_timestamp / US_PER_S,
        stage=stage,
        command=command,
        command_counter=int(msg.command_counter),
        blue_goals=int(msg.blue.score),
        yellow_goals=int(msg.yellow.score),
        ball_placement_xy=placement,
        ball_in_play=command is Command.FORCE_START,
        stage_time_left_s=msg.stage_time_left / US_PER_S,
    )


__all__ = [
    "COMMAND_FROM_WIRE",
    "SOURCE_IDENTIFIER",
    "STAGE_FROM_WIRE",
    "TeamDetails",
    "game_event_message",
    "referee_message",
    "referee_state",
]
