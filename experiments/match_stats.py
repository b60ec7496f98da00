"""Match statistics per team: goals, shots, shots on target, possession, fouls and
the shot-direction error that the robots' heading accuracy decides.

Definitions (all measured on the simulator's truth by the match runner, as an
overhead ground-truth camera would, never on what the team AIs believe):

* **kick**: the simulator reports a ``"kick"`` event from a robot
  (:class:`sim2d.Event` with ``body_a = "team/id"``).
* **shot**: a kick whose intended target — the ``kick_target_xy`` of the last
  :class:`~strategy.types.RobotAction` sent to that robot — lies in the
  opponent's goal mouth (:func:`is_goal_target`).
* **shot on target**: a shot whose ball, on its straight line right after the
  kick, crosses the opponent's goal line with the whole ball between the
  posts (:func:`crosses_goal_mouth`); whether it gets there (friction, a
  goalkeeper) does not matter.
* **shot-direction error**: the signed angle from the intended direction
  (robot centre → ``kick_target_xy``) to the ball's actual direction right
  after the kick (its velocity one tick later), :func:`direction_error_rad`.
  The reported mean is the mean of the absolute errors over a team's shots,
  in degrees. A flat kick leaves along the robot's heading plus the robot's
  own velocity, so this is where the onboard heading estimator shows.
* **possession**: the fraction of in-play frames (the referee says the ball
  is in play and the game is running) in which the team's robot was the last
  to touch the ball. A touch is a ball–robot contact or a kick reported by the
  simulator, or — checked every frame — the ball centre within
  :data:`REACH_M` of the closest robot's centre (dribbling touches only
  lightly). Until the first touch after a restart nobody possesses the ball,
  so the two teams' fractions add up to at most 1.
* **fouls**: referee events whose kind starts with ``"foul"``, counted for the
  event's team.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from robot_ctrl import wrap
from sim2d import BallParams, ChassisParams
from sim2d.actuators import DRIBBLER_REACH_M
from strategy.types import GameEvent
from vision.field import TEAMS, Field, attack_sign

BALL_RADIUS_M = BallParams().radius_m
"""SSL ball radius (43 mm ball), m: the simulator's ball."""

REACH_M = ChassisParams().radius_m + BALL_RADIUS_M + DRIBBLER_REACH_M
"""Robot-centre to ball-centre distance at which a robot counts as touching
the ball: chassis radius 0.09 m + ball radius + 0.02 m (the dribbler's reach),
the simulator's values."""

GOAL_TARGET_TOLERANCE_M = 0.1
"""How far in front of the goal line a kick target may lie and still count as
aimed at the goal (teams aim at the line or at a point just inside), m."""


# ------------------------------------------------------------------ pure geometry


def is_goal_target(field_: Field, team: str, target_xy: tuple[float, float] | None) -> bool:
    """True if ``team``'s kick target lies in the mouth of the goal it attacks.

    The target must be within the posts (``|y| ≤ goal_width/2``) and, along x,
    between :data:`GOAL_TARGET_TOLERANCE_M` in front of the opponent's goal
    line and the goal's back wall.
    """
    if target_xy is None or not field_.has_goals:
        return False
    x, y = target_xy
    if not (math.isfinite(x) and math.isfinite(y)):
        return False
    depth = attack_sign(team) * x - field_.half_length_m  # > 0 behind the goal line
    return (-GOAL_TARGET_TOLERANCE_M <= depth <= field_.goal_depth_m
            and abs(y) <= 0.5 * field_.goal_width_m)


def crosses_goal_mouth(field_: Field, team: str, x_m: float, y_m: float, vx_mps: float,
                       vy_mps: float, ball_radius_m: float = BALL_RADIUS_M) -> bool:
    """True if a ball at (x_m, y_m) moving along (vx_mps, vy_mps) crosses the goal
    line ``team`` attacks with the whole ball between the posts.

    Straight line ``p(s) = p0 + s·v``, ``s ≥ 0``: it reaches the goal line
    ``x = ±L/2`` at ``s* = (x_goal − x0)/vx`` and must then have
    ``|y(s*)| ≤ goal_width/2 − ball_radius``. A ball already past the line
    counts if it is inside the mouth.
    """
    if not field_.has_goals:
        return False
    sign = attack_sign(team)
    x_goal = sign * field_.half_length_m
    half_mouth = 0.5 * field_.goal_width_m - ball_radius_m
    ahead = sign * (x_goal - x_m)  # distance still to go along the attack direction
    if ahead <= 0.0:
        return abs(y_m) <= half_mouth
    along = sign * vx_mps
    if along <= 0.0:
        return False
    y_cross = y_m + vy_mps * (ahead / along)
    return abs(y_cross) <= half_mouth


def direction_error_rad(from_xy: tuple[float, float], target_xy: tuple[float, float],
                        vx_mps: float, vy_mps: float) -> float:
    """Signed angle from the intended direction (``from_xy`` → ``target_xy``) to the
    ball's direction of motion (vx, vy), wrapped to [−π, π), rad; NaN if either
    direction is undefined."""
    dx, dy = target_xy[0] - from_xy[0], target_xy[1] - from_xy[1]
    if math.hypot(dx, dy) < 1e-9 or math.hypot(vx_mps, vy_mps) < 1e-9:
        return math.nan
    return wrap(math.atan2(vy_mps, vx_mps) - math.atan2(dy, dx))


# ------------------------------------------------------------------ results


@dataclass(frozen=True, slots=True)
class TeamStats:
    """One team's statistics over a match (definitions in the module docstring).

    Attributes:
        team: "blue" or "yellow".
        mode: the heading estimator its robots ran.
        goals: goals scored (the referee's score).
        kicks: kicks of any kind.
        shots: kicks aimed at the opponent's goal mouth.
        shots_on_target: shots whose ball line crossed the goal line in the mouth.
        possession: fraction of in-play frames, 0–1.
        fouls: fouls the referee gave against the team.
        shot_direction_errors_deg: signed error of every shot, degrees, in order.
    """

    team: str
    mode: str
    goals: int
    kicks: int
    shots: int
    shots_on_target: int
    possession: float
    fouls: int
    shot_direction_errors_deg: tuple[float, ...] = ()

    @property
    def shot_direction_error_deg(self) -> float:
        """Mean |shot-direction error| over the shots, degrees (NaN without shots)."""
        errs = [abs(e) for e in self.shot_direction_errors_deg if math.isfinite(e)]
        return sum(errs) / len(errs) if errs else math.nan

    def to_json(self) -> dict[str, object]:
        """The ``stats.<team>`` object of the match JSON (NaN → null)."""
        err = self.shot_direction_error_deg
        return {
            "goals": self.goals,
            "shots": self.shots,
            "shots_on_target": self.shots_on_target,
            "possession": round(self.possession, 6),
            "fouls": self.fouls,
            "shot_direction_error_deg": round(err, 6) if math.isfinite(err) else None,
            "kicks": self.kicks,
        }


@dataclass
class _TeamTally:
    kicks: int = 0
    shots: int = 0
    on_target: int = 0
    fouls: int = 0
    possessed_frames: int = 0
    errors_deg: list[float] = field(default_factory=list)


class MatchStats:
    """Accumulates a match's statistics, frame by frame and event by event.

    Args:
        field_: the field (goal geometry).
        modes: estimator mode per team, for the report.
    """

    def __init__(self, field_: Field, modes: dict[str, str]) -> None:
        self.field = field_
        self.modes = dict(modes)
        self._tally = {t: _TeamTally() for t in TEAMS}
        self._in_play_frames = 0
        self.last_touch: str | None = None
        self.events: list[GameEvent] = []

    def touch(self, team: str) -> None:
        """A robot of ``team`` touched the ball."""
        self.last_touch = team

    def reset_touch(self) -> None:
        """A restart: nobody possesses the ball until the next touch."""
        self.last_touch = None

    def frame(self, in_play: bool) -> None:
        """Count one frame for possession (``in_play``: the game is running)."""
        if not in_play:
            return
        self._in_play_frames += 1
        if self.last_touch is not None:
            self._tally[self.last_touch].possessed_frames += 1

    def kick(self, t_s: float, team: str, robot_id: int, robot_xy: tuple[float, float],
             ball_xy: tuple[float, float], ball_v: tuple[float, float],
             target_xy: tuple[float, float] | None, kick_speed_mps: float) -> GameEvent:
        """Record a kick (state right after it); returns its "kick" or "shot" event."""
        tally = self._tally[team]
        tally.kicks += 1
        self.touch(team)
        speed = math.hypot(*ball_v)
        if not is_goal_target(self.field, team, target_xy):
            aim = ("" if target_xy is None
                   else f", aimed at ({target_xy[0]:.2f}, {target_xy[1]:.2f})")
            event = GameEvent(t_s, "kick", team, robot_id, ball_xy[0], ball_xy[1],
                              f"ball {speed:.2f} m/s (kicker armed {kick_speed_mps:.2f})" + aim)
        else:
            assert target_xy is not None
            tally.shots += 1
            on = crosses_goal_mouth(self.field, team, ball_xy[0], ball_xy[1], *ball_v)
            tally.on_target += int(on)
            err_deg = math.degrees(direction_error_rad(robot_xy, target_xy, *ball_v))
            tally.errors_deg.append(err_deg)
            event = GameEvent(t_s, "shot", team, robot_id, ball_xy[0], ball_xy[1],
                              f"{'on' if on else 'off'} target, direction error "
                              f"{err_deg:+.2f}°, ball {speed:.2f} m/s, aimed at "
                              f"({target_xy[0]:.2f}, {target_xy[1]:.2f})")
        self.events.append(event)
        return event

    def referee_event(self, event: GameEvent) -> None:
        """Record a referee event (fouls are counted for the event's team)."""
        self.events.append(event)
        if event.kind.startswith("foul") and event.team in self._tally:
            self._tally[event.team].fouls += 1

    def team_stats(self, team: str, goals: int) -> TeamStats:
        """The statistics of ``team`` so far."""
        tally = self._tally[team]
        frames = self._in_play_frames
        return TeamStats(
            team=team,
            mode=self.modes.get(team, ""),
            goals=goals,
            kicks=tally.kicks,
            shots=tally.shots,
            shots_on_target=tally.on_target,
            possession=tally.possessed_frames / frames if frames else 0.0,
            fouls=tally.fouls,
            shot_direction_errors_deg=tuple(tally.errors_deg),
        )

    def sorted_events(self) -> tuple[GameEvent, ...]:
        """Every recorded event, ordered by time (ties keep recording order)."""
        return tuple(sorted(self.events, key=lambda e: e.t_s))


__all__ = [
    "BALL_RADIUS_M",
    "GOAL_TARGET_TOLERANCE_M",
    "REACH_M",
    "MatchStats",
    "TeamStats",
    "crosses_goal_mouth",
    "direction_error_rad",
    "is_goal_target",
]
