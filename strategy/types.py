"""Typed boundaries of the team AI: what it sees, what the referee says, what it sends,
and the body of the robot it plays with.

Everything here is a frozen dataclass or an enum (DESIGN.md §3): a world
model produces a :class:`WorldState` at the camera rate (60 Hz), the referee
turns it into a :class:`RefereeState`, each team's :class:`TeamAI` answers
with one :class:`RobotAction` per robot, and whoever runs the team (a match
runner, a real field's radio link) hands those to the robots
(``MotionCommand`` to their onboard ``HeadingController``). The team is told
what its robots look like (:class:`RobotShape`), as a team configures its own
robot; the league's facts (field, ball radius) come from :mod:`vision.field`.

Sides: blue defends the goal at −x, yellow the goal at +x, for the whole
match (no change of ends at half time; the field is symmetric).

Heading is the robot's job, as in the paper: a ``MotionCommand`` carries an
absolute world heading that the robot holds with its own estimator. The team
AI converts its world-frame velocity to the robot frame with the heading it
observes; it does not close the heading loop through vision, so the onboard
estimator decides where the robot faces and where its kicks go.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Protocol

from robot_ctrl import MotionCommand
from vision.field import BALL_RADIUS_M, MAX_ROBOT_RADIUS_M
from vision.field import TEAMS as TEAMS
from vision.field import attack_sign as attack_sign
from vision.field import other_team as other_team


def world_to_robot_velocity(vx_world_mps: float, vy_world_mps: float,
                            theta_rad: float) -> tuple[float, float]:
    """World-frame velocity → robot frame (x right, y forward), m/s.

    Robot forward in the world is (cos θ, sin θ), right is (sin θ, −cos θ), so
    ``v_right = vx·sin θ − vy·cos θ`` and ``v_forward = vx·cos θ + vy·sin θ``.
    """
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    return (vx_world_mps * s - vy_world_mps * c, vx_world_mps * c + vy_world_mps * s)


@dataclass(frozen=True, slots=True)
class RobotShape:
    """The body of the team's own robots, as the team AI plans with it (robot frame, m).

    The defaults describe the robot this project builds (the one ``sim2d``
    simulates); a harness fills it from its robot's parameters.

    Attributes:
        radius_m: chassis radius (SSL rules: ≤ 0.09 m); every robot, opponents
            included, is planned around as a disc of this radius.
        front_flat_m: robot centre to the flat front (dribbler face).
        dribbler_reach_m: how far beyond touching the flat front the kicker and
            dribbler still reach the ball.
        dribbler_half_width_m: half the width of the kicker/dribbler zone, sideways.
    """

    radius_m: float = MAX_ROBOT_RADIUS_M
    front_flat_m: float = 0.055
    dribbler_reach_m: float = 0.02
    dribbler_half_width_m: float = 0.035

    def __post_init__(self) -> None:
        for name in ("radius_m", "front_flat_m", "dribbler_reach_m", "dribbler_half_width_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name}: must be finite and > 0, got {value!r}")
        if self.front_flat_m >= self.radius_m:
            raise ValueError("front_flat_m: must be smaller than radius_m")

    @property
    def hold_distance_m(self) -> float:
        """Robot centre to ball centre when the ball touches the flat front, m
        (``front_flat_m`` + the league's ball radius)."""
        return self.front_flat_m + BALL_RADIUS_M


@dataclass(frozen=True, slots=True)
class RobotObservation:
    """One robot as the world model sees it (world frame, SI units).

    Attributes:
        team, robot_id: identity ("blue"/"yellow", 0–15).
        x_m, y_m, theta_rad: pose; theta wrapped to [−π, π).
        vx_mps, vy_mps, omega_rad_s: world-frame velocity.
    """

    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float
    vx_mps: float = 0.0
    vy_mps: float = 0.0
    omega_rad_s: float = 0.0


@dataclass(frozen=True, slots=True)
class BallObservation:
    """The ball as the world model sees it (world frame, m and m/s)."""

    x_m: float
    y_m: float
    vx_mps: float = 0.0
    vy_mps: float = 0.0


@dataclass(frozen=True, slots=True)
class WorldState:
    """What the team AI and the referee see at one camera frame.

    Attributes:
        t_s: time of the observation (simulated), s.
        robots: every robot seen, in a fixed order.
        ball: the ball, or None when it is not seen.
    """

    t_s: float
    robots: tuple[RobotObservation, ...]
    ball: BallObservation | None

    def team(self, team: str) -> tuple[RobotObservation, ...]:
        """The robots of ``team`` that are seen."""
        return tuple(r for r in self.robots if r.team == team)

    def robot(self, team: str, robot_id: int) -> RobotObservation | None:
        """One robot, or None when it is not seen."""
        for r in self.robots:
            if r.team == team and r.robot_id == robot_id:
                return r
        return None


class Command(enum.Enum):
    """SSL game-controller commands (the subset an automatic referee issues)."""

    HALT = "HALT"
    STOP = "STOP"
    NORMAL_START = "NORMAL_START"
    FORCE_START = "FORCE_START"
    PREPARE_KICKOFF_BLUE = "PREPARE_KICKOFF_BLUE"
    PREPARE_KICKOFF_YELLOW = "PREPARE_KICKOFF_YELLOW"
    DIRECT_FREE_BLUE = "DIRECT_FREE_BLUE"
    DIRECT_FREE_YELLOW = "DIRECT_FREE_YELLOW"

    @property
    def team(self) -> str | None:
        """The team a kickoff or free kick is for, else None."""
        if self.name.endswith("_BLUE"):
            return "blue"
        if self.name.endswith("_YELLOW"):
            return "yellow"
        return None


class Stage(enum.Enum):
    """SSL game-controller stages (regular time only)."""

    NORMAL_FIRST_HALF_PRE = "NORMAL_FIRST_HALF_PRE"
    NORMAL_FIRST_HALF = "NORMAL_FIRST_HALF"
    NORMAL_HALF_TIME = "NORMAL_HALF_TIME"
    NORMAL_SECOND_HALF_PRE = "NORMAL_SECOND_HALF_PRE"
    NORMAL_SECOND_HALF = "NORMAL_SECOND_HALF"
    POST_GAME = "POST_GAME"


@dataclass(frozen=True, slots=True)
class GameEvent:
    """Something the referee (or the match runner) recorded.

    Attributes:
        t_s: when, s.
        kind: "goal", "ball_out", "foul_crash", "foul_defense_area",
            "foul_stop_speed", "foul_stop_distance", "no_progress", "kick", "shot", ...
        team: the team the event is about (scorer, fouling team, kicker), or None.
        robot_id: the robot, or None.
        x_m, y_m: where (ball or robot position), m.
        detail: free text for people (e.g. "over the touch line, last touched by yellow").
    """

    t_s: float
    kind: str
    team: str | None = None
    robot_id: int | None = None
    x_m: float = math.nan
    y_m: float = math.nan
    detail: str = ""


@dataclass(frozen=True, slots=True)
class RefereeState:
    """The referee's output at one frame.

    Attributes:
        t_s: time, s.
        stage: game stage.
        command: current command.
        command_counter: increments with every new command.
        blue_goals, yellow_goals: score.
        ball_placement_xy: where the ball must be placed for the pending
            restart (the match runner places it during STOP), or None.
        ball_in_play: True once the ball is in play (after a kickoff or free
            kick the ball moved 0.05 m; after FORCE_START at once).
        stage_time_left_s: time left in the current half, s.
    """

    t_s: float
    stage: Stage
    command: Command
    command_counter: int
    blue_goals: int = 0
    yellow_goals: int = 0
    ball_placement_xy: tuple[float, float] | None = None
    ball_in_play: bool = False
    stage_time_left_s: float = 0.0


@dataclass(frozen=True, slots=True)
class RobotAction:
    """What the team AI sends one robot for the next frame.

    Attributes:
        command: velocity (robot frame) and absolute heading for robot_ctrl.
        kick_speed_mps: arm the kicker with this ball speed (0 disarms).
        dribble: dribbler on.
        kick_target_xy: the point the armed kick is aimed at (world frame, m),
            for shot statistics; None when not kicking.
    """

    command: MotionCommand
    kick_speed_mps: float = 0.0
    dribble: bool = False
    kick_target_xy: tuple[float, float] | None = None


class TeamAI(Protocol):
    """One team's strategy: called once per camera frame."""

    team: str

    def step(self, state: WorldState, referee: RefereeState) -> dict[int, RobotAction]:
        """Actions for the team's robots (robots left out keep their last action)."""
        ...
