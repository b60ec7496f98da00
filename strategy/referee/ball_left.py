"""Goal and ball out: the ball fully across a goal line or touch line (§6, §7).

===================================================  ===============  ======
what                                                 figure           rule
===================================================  ===============  ======
goal: ball fully enters the goal between the posts   —                §7
goal invalid after a non-stopping foul of the team   2 s              §7
throw-in: from the touch line / from goal lines      0.2 m / ≥ 0.2 m  §6.1.1
goal kick: from the touch line / from the goal line  0.2 m / 1 m      §6.2.1
corner kick: from the touch line / goal line         0.2 m / 0.2 m    §6.2.2
===================================================  ===============  ======

A line is *fully* crossed when the ball centre lies beyond its centre by half
the line width plus the ball radius. A goal: the ball seen inside the goal, or
its straight path between two sightings crossing the goal line between the
posts (:meth:`vision.field.Field.goal_containing`). Goal → kick-off for the
team that conceded; a team's goal within ``foul_invalidates_goal_s`` of one of
its non-stopping fouls is ``"invalid_goal"`` and treated as ball out. Ball
out → DIRECT_FREE for the opponent of the last toucher at the throw-in /
goal-kick / corner-kick spot; nobody touched it since the restart: touch
line → FORCE_START, goal line → goal kick.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from strategy.referee.config import RefereeConfig
from strategy.referee.placement import RestartSpots, clamp, sign
from strategy.referee.verdict import (
    CENTRE,
    EPS_S,
    NOTHING,
    Stoppage,
    Verdict,
    free_kick_command,
    kickoff_command,
)
from strategy.types import (
    BallObservation,
    Command,
    GameEvent,
    RobotObservation,
    attack_sign,
    other_team,
)
from vision.field import Field, Point


def crossing_fraction(a0: float, a1: float, line: float) -> float:
    """Fraction s ∈ [0, 1] of the way a0 → a1 at which the coordinate reaches ``line``."""
    if a1 == a0:
        return 0.0
    return clamp((line - a0) / (a1 - a0), 0.0, 1.0)


CROSSING_LOOKBACK_FRAMES = 10.0
"""How far back along the last frame's path the centre's crossing may be put, frames."""


def centre_crossing_fraction(a0: float, a1: float, line: float) -> float:
    """Fraction s ≤ 1 of the way a0 → a1 at which the ball centre crossed ``line``.

    Unlike :func:`crossing_fraction` it may be negative: when the ball is first
    seen wholly over the line, its centre may have crossed before the previous
    sighting (a ball nearly parallel to the line crosses its centre-line long
    before it is wholly over), and the crossing point lies back along the path,
    ``s = (line − a0) / (a1 − a0)``; bounded at −CROSSING_LOOKBACK_FRAMES so a
    ball barely moving across the line does not put it far away.
    """
    if a1 == a0:
        return 0.0
    return clamp((line - a0) / (a1 - a0), -CROSSING_LOOKBACK_FRAMES, 1.0)


def _toucher_text(toucher: RobotObservation | None) -> str:
    return "nobody" if toucher is None else f"{toucher.team} {toucher.robot_id}"


@dataclass(frozen=True, slots=True)
class BallLeftConfig:
    """Ball radius, restart spots (m) and the invalid-goal window (s); see RefereeConfig."""

    ball_radius_m: float
    line_clearance_m: float
    goal_kick_distance_m: float
    foul_invalidates_goal_s: float

    @classmethod
    def from_config(cls, cfg: RefereeConfig) -> BallLeftConfig:
        return cls(cfg.ball_radius_m, cfg.line_clearance_m, cfg.goal_kick_distance_m,
                   cfg.foul_invalidates_goal_s)


class BallLeftFieldDetector:
    """Goals, invalid goals and balls out of the field, while the ball is in play."""

    def __init__(self, field: Field, config: BallLeftConfig, spots: RestartSpots) -> None:
        self._field = field
        self._cfg = config
        self._spots = spots

    def check(self, t: float, ball: BallObservation | None, ball_prev: BallObservation | None,
              toucher: RobotObservation | None, goals: tuple[int, int],
              fouled_at: Mapping[str, float]) -> Verdict:
        """One in-play frame; ``toucher``: the last toucher, ``goals``: (blue, yellow)
        before this frame, ``fouled_at``: each team's last non-stopping foul, s."""
        if ball is None:
            return NOTHING
        field = self._field
        margin = 0.5 * field.line_width_m + self._cfg.ball_radius_m
        full_x = field.half_length_m + margin
        full_y = field.half_width_m + margin
        x1, y1 = ball.x_m, ball.y_m
        beyond_x, beyond_y = abs(x1) > full_x, abs(y1) > full_y
        if not (beyond_x or beyond_y):
            return NOTHING
        x0, y0 = (ball_prev.x_m, ball_prev.y_m) if ball_prev is not None else (x1, y1)
        sx, sy = sign(x1), sign(y1)
        # fraction of the path prev → now at which the ball fully crossed each line
        s_goal = crossing_fraction(x0, x1, sx * full_x) if beyond_x else math.inf
        s_touch = crossing_fraction(y0, y1, sy * full_y) if beyond_y else math.inf
        if beyond_x and s_goal <= s_touch:
            y_full = y0 + s_goal * (y1 - y0)
            conceding = field.goal_containing(x1 - sx * margin, y_full)
            if (conceding is None and field.has_goals
                    and abs(x1) <= field.half_length_m + field.goal_depth_m):
                conceding = field.goal_containing(x1 - sx * margin, y1)  # seen in the goal
            s_line = centre_crossing_fraction(x0, x1, sx * field.half_length_m)
            crossing = (sx * field.half_length_m, y0 + s_line * (y1 - y0))
            if conceding is not None:
                return self._goal(t, conceding, crossing, toucher, goals, fouled_at)
            return self._goal_line_out(t, sx, crossing, toucher, "ball_out")
        s_line = centre_crossing_fraction(y0, y1, sy * field.half_width_m)
        crossing = (x0 + s_line * (x1 - x0), sy * field.half_width_m)
        return self._touch_line_out(t, crossing, toucher)

    def _goal(self, t: float, conceding: str, crossing: Point, toucher: RobotObservation | None,
              goals: tuple[int, int], fouled_at: Mapping[str, float]) -> Verdict:
        """A goal for the opponent of ``conceding``, unless invalid (§7)."""
        scorer = other_team(conceding)
        foul_t = fouled_at.get(scorer)
        window = self._cfg.foul_invalidates_goal_s
        if foul_t is not None and window > 0.0 and t - foul_t <= window + EPS_S:
            return self._goal_line_out(t, -attack_sign(conceding), crossing, toucher,
                                       "invalid_goal", f"goal for {scorer} invalid: {scorer} "
                                       f"fouled {t - foul_t:.2f} s before; ", scorer)
        blue = goals[0] + (scorer == "blue")
        yellow = goals[1] + (scorer == "yellow")
        robot_id = toucher.robot_id if toucher is not None and toucher.team == scorer else None
        detail = (f"{scorer} scores ({blue}:{yellow} blue:yellow), "
                  f"last touched by {_toucher_text(toucher)}")
        event = GameEvent(t, "goal", scorer, robot_id, crossing[0], crossing[1], detail)
        return Verdict((event,), goal_for=scorer,
                       stoppage=Stoppage(CENTRE, kickoff_command(conceding)))

    def _goal_line_out(self, t: float, side_x: float, crossing: Point,
                       toucher: RobotObservation | None, kind: str, prefix: str = "",
                       event_team: str | None = None) -> Verdict:
        """Ball over the goal line at ``side_x`` (±1): goal kick or corner kick (§6.2).

        The event's team is the last toucher's, or ``event_team`` if given (the
        would-be scorer of an invalid goal); its robot is the last toucher if of
        that team.
        """
        field, cfg = self._field, self._cfg
        defending = "blue" if side_x < 0.0 else "yellow"
        attacking = other_team(defending)
        side_y = sign(crossing[1])
        if toucher is None or toucher.team == attacking:
            kicker, what = defending, "goal kick"
            x = side_x * (field.half_length_m - cfg.goal_kick_distance_m)
        else:
            kicker, what = attacking, "corner kick"
            x = side_x * (field.half_length_m - cfg.line_clearance_m)
        y = side_y * (field.half_width_m - cfg.line_clearance_m)
        placement = self._spots.nearest(x, y)
        detail = (f"{prefix}over {defending}'s goal line, last touched by "
                  f"{_toucher_text(toucher)} -> {what} for {kicker} at "
                  f"({placement[0]:.3f}, {placement[1]:.3f})")
        team = event_team if event_team is not None else (toucher.team if toucher else None)
        robot_id = toucher.robot_id if toucher is not None and toucher.team == team else None
        event = GameEvent(t, kind, team, robot_id, crossing[0], crossing[1], detail)
        return Verdict((event,), stoppage=Stoppage(placement, free_kick_command(kicker)))

    def _touch_line_out(self, t: float, crossing: Point,
                        toucher: RobotObservation | None) -> Verdict:
        """Ball over a touch line: throw-in for the opponent of the last toucher (§6.1.1)."""
        field, cfg = self._field, self._cfg
        hx = field.half_length_m - cfg.line_clearance_m
        x = clamp(crossing[0], -hx, hx)
        y = sign(crossing[1]) * (field.half_width_m - cfg.line_clearance_m)
        placement = self._spots.nearest(x, y)
        if toucher is None:
            pending, what = Command.FORCE_START, "FORCE_START"
        else:
            kicker = other_team(toucher.team)
            pending, what = free_kick_command(kicker), f"throw-in for {kicker}"
        detail = (f"over the touch line, last touched by {_toucher_text(toucher)} -> {what} at "
                  f"({placement[0]:.3f}, {placement[1]:.3f})")
        event = GameEvent(t, "ball_out", toucher.team if toucher else None,
                          toucher.robot_id if toucher else None,
                          crossing[0], crossing[1], detail)
        return Verdict((event,), stoppage=Stoppage(placement, pending))
