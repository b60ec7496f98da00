"""The game controller's state machine: stages, commands, the half's clock, restarts.

Stages (§4.4.1, early end §4.4.3)::

    NORMAL_FIRST_HALF_PRE  STOP (ball to the centre) → PREPARE_KICKOFF_<first> → NORMAL_START
    NORMAL_FIRST_HALF      play; every stoppage is STOP (+ placement) → restart
    NORMAL_HALF_TIME       HALT for ``half_time_break_s``
    NORMAL_SECOND_HALF_PRE STOP → PREPARE_KICKOFF_<other> → NORMAL_START
    NORMAL_SECOND_HALF     play
    POST_GAME              HALT; nothing changes any more

STOP ends with the pending restart once ``stop_min_duration_s`` have passed
and the ball is placed (within ``placement_tolerance_m``, slower than
``ball_stationary_speed_mps``, robots ``restart_clearance_m`` away; §5.2), or
after ``stop_max_duration_s``. A kick-off goes on with NORMAL_START
``kickoff_preparation_s`` after PREPARE_KICKOFF. After a kick-off or free
kick the ball is in play once it moved ``ball_in_play_distance_m`` (§5.4,
§8.2); not taken within the rule time (App. D) → ``"no_progress"`` and
FORCE_START. Details: docs/referee.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from strategy.referee.config import RefereeConfig
from strategy.referee.verdict import (
    CENTRE,
    EPS_S,
    KICKOFF_COMMANDS,
    PLAY_COMMANDS,
    kickoff_command,
)
from strategy.types import (
    BallObservation,
    Command,
    GameEvent,
    RefereeState,
    RobotObservation,
    Stage,
    other_team,
)
from vision.field import Point

_HALVES = (Stage.NORMAL_FIRST_HALF, Stage.NORMAL_SECOND_HALF)


class PhaseListener(Protocol):
    """What the detectors are told when the game changes phase (they forget episodes)."""

    def stopped(self) -> None:
        """STOP was issued."""

    def halted(self) -> None:
        """HALT was issued."""

    def restarted(self) -> None:
        """A team may play the ball again (NORMAL_START, DIRECT_FREE_*, FORCE_START)."""

    def ball_in_play(self, t: float, anchor: Point) -> None:
        """The ball is in play from ``t`` on; ``anchor``: where it lies (m)."""


@dataclass(frozen=True, slots=True)
class GameConfig:
    """The game controller's slice of :class:`RefereeConfig` (s, m, m/s)."""

    first_kickoff_team: str
    half_time_break_s: float
    clock_stops_in_stoppages: bool
    stop_min_duration_s: float
    stop_max_duration_s: float
    kickoff_preparation_s: float
    placement_tolerance_m: float
    ball_stationary_speed_mps: float
    restart_clearance_m: float
    ball_in_play_distance_m: float
    kickoff_timeout_s: float
    free_kick_timeout_s: float
    early_termination_goals: int

    @classmethod
    def from_config(cls, cfg: RefereeConfig) -> GameConfig:
        return cls(cfg.first_kickoff_team, cfg.half_time_break_s, cfg.clock_stops_in_stoppages,
                   cfg.stop_min_duration_s, cfg.stop_max_duration_s, cfg.kickoff_preparation_s,
                   cfg.placement_tolerance_m, cfg.ball_stationary_speed_mps,
                   cfg.restart_clearance_m, cfg.ball_in_play_distance_m, cfg.kickoff_timeout_s,
                   cfg.free_kick_timeout_s, cfg.early_termination_goals)


class GameController:
    """Stage, command, score, placement and clock of one match.

    Args:
        half_duration_s: playing time of each half, s.
        config: the timings.
        listener: told of every STOP, HALT, restart and ball-in-play moment.
    """

    def __init__(self, half_duration_s: float, config: GameConfig,
                 listener: PhaseListener) -> None:
        self._half_s = half_duration_s
        self._cfg = config
        self._listener = listener
        self._stage = Stage.NORMAL_FIRST_HALF_PRE
        self._command = Command.HALT
        self._counter = -1
        self._t_command = 0.0
        self._t_stop = 0.0
        self._goals = {"blue": 0, "yellow": 0}
        self._placement: Point | None = None
        self._pending: Command | None = None
        self._kickoff_team = config.first_kickoff_team
        self._in_play = False
        self._in_play_ref: Point = CENTRE
        # clocks: play time used before the current run, and where the run began
        self._clock_used_s = 0.0
        self._clock_run_from: float | None = None
        self._break_from = 0.0

    # ------------------------------------------------------------------ state

    @property
    def stage(self) -> Stage:
        return self._stage

    @property
    def command(self) -> Command:
        return self._command

    @property
    def pending(self) -> Command | None:
        """The restart that follows the current STOP, or None."""
        return self._pending

    @property
    def in_play(self) -> bool:
        """True once the ball is in play after the last restart (§5.4)."""
        return self._in_play

    @property
    def in_play_ref(self) -> Point:
        """Where the ball lay at the last restart, m."""
        return self._in_play_ref

    @property
    def t_stop(self) -> float:
        """When the last STOP began, s."""
        return self._t_stop

    @property
    def goals(self) -> tuple[int, int]:
        """(blue, yellow) goals."""
        return self._goals["blue"], self._goals["yellow"]

    # ------------------------------------------------------------- stages, clock

    def begin(self, t: float) -> None:
        """The first frame: STOP, ball to the centre, then the first kick-off."""
        self.stop(t, CENTRE, kickoff_command(self._kickoff_team))

    def _clock_runs(self) -> bool:
        """True while the half's clock runs (§4.4.1)."""
        if self._stage not in _HALVES:
            return False
        return (not self._cfg.clock_stops_in_stoppages) or self._command in PLAY_COMMANDS

    def set_clock(self, t: float) -> None:
        """Start or stop the half's clock after this frame's decisions."""
        runs = self._clock_runs()
        if runs and self._clock_run_from is None:
            self._clock_run_from = t
        elif not runs and self._clock_run_from is not None:
            self._clock_used_s += t - self._clock_run_from
            self._clock_run_from = None

    def _half_time_left(self, t: float) -> float:
        used = self._clock_used_s
        if self._clock_run_from is not None:
            used += t - self._clock_run_from
        return self._half_s - used

    def advance_stage(self, t: float) -> bool:
        """End of a half or of the half-time break; True if the stage changed."""
        if self._stage in _HALVES and self._half_time_left(t) <= EPS_S:
            if self._stage is Stage.NORMAL_FIRST_HALF:
                self._stage = Stage.NORMAL_HALF_TIME
                self._break_from = t
                self._clock_used_s, self._clock_run_from = self._half_s, None
                self.halt(t)
            else:
                self._end_match(t)
            return True
        if (self._stage is Stage.NORMAL_HALF_TIME
                and t >= self._break_from + self._cfg.half_time_break_s - EPS_S):
            self._stage = Stage.NORMAL_SECOND_HALF_PRE
            self._clock_used_s, self._clock_run_from = 0.0, None
            self._kickoff_team = other_team(self._cfg.first_kickoff_team)
            self.stop(t, CENTRE, kickoff_command(self._kickoff_team))
            return True
        return False

    def _end_match(self, t: float) -> None:
        self._stage = Stage.POST_GAME
        self._clock_used_s, self._clock_run_from = self._half_s, None
        self.halt(t)

    def score(self, t: float, scorer: str) -> bool:
        """A goal for ``scorer``; True if it ends the match (§4.4.3)."""
        self._goals[scorer] += 1
        target = self._cfg.early_termination_goals
        blue, yellow = self._goals["blue"], self._goals["yellow"]
        if target > 0 and max(blue, yellow) >= target and abs(blue - yellow) > 1:
            self._end_match(t)
            return True
        return False

    def output(self, t: float) -> RefereeState:
        """What the game controller says at ``t``."""
        if self._stage in _HALVES:
            left = max(0.0, self._half_time_left(t))
        elif self._stage in (Stage.NORMAL_FIRST_HALF_PRE, Stage.NORMAL_SECOND_HALF_PRE):
            left = self._half_s
        elif self._stage is Stage.NORMAL_HALF_TIME:
            left = max(0.0, self._break_from + self._cfg.half_time_break_s - t)
        else:
            left = 0.0
        return RefereeState(
            t_s=t,
            stage=self._stage,
            command=self._command,
            command_counter=self._counter,
            blue_goals=self._goals["blue"],
            yellow_goals=self._goals["yellow"],
            ball_placement_xy=self._placement,
            ball_in_play=self._in_play and self._command in PLAY_COMMANDS,
            stage_time_left_s=left,
        )

    # --------------------------------------------------------------- commands

    def _issue(self, t: float, command: Command) -> None:
        self._command = command
        self._counter += 1
        self._t_command = t

    def halt(self, t: float) -> None:
        """HALT: no placement, no pending restart."""
        self._issue(t, Command.HALT)
        self._placement = None
        self._pending = None
        self._in_play = False
        self._listener.halted()

    def stop(self, t: float, placement: Point, pending: Command) -> None:
        """STOP with the ball to be placed at ``placement``, then ``pending``."""
        self._issue(t, Command.STOP)
        self._placement = placement
        self._pending = pending
        self._in_play = False
        self._t_stop = t
        self._listener.stopped()

    def replace_pending(self, pending: Command) -> None:
        """During STOP: restart with ``pending`` instead (placement unchanged)."""
        self._pending = pending

    def _start_restart(self, t: float, command: Command, ball: BallObservation | None,
                       fallback_xy: Point) -> None:
        """Issue NORMAL_START, DIRECT_FREE_* or FORCE_START: a team may play the ball."""
        self._issue(t, command)
        self._in_play_ref = (ball.x_m, ball.y_m) if ball is not None else fallback_xy
        self._listener.restarted()
        self._in_play = False
        if command is Command.FORCE_START:
            self._set_in_play(t, ball)

    def _set_in_play(self, t: float, ball: BallObservation | None) -> None:
        self._in_play = True
        self._listener.ball_in_play(t, (ball.x_m, ball.y_m) if ball is not None
                                    else self._in_play_ref)

    # ------------------------------------------------------------------ flow

    def check_stop_done(self, t: float, ball: BallObservation | None,
                        robots: list[RobotObservation]) -> None:
        """Issue the pending restart once the ball is placed and the robots clear (§5.2)."""
        cfg = self._cfg
        elapsed = t - self._t_command
        if elapsed < cfg.stop_min_duration_s - EPS_S or self._pending is None:
            return
        ready = elapsed >= cfg.stop_max_duration_s - EPS_S
        if not ready and ball is not None and self._placement is not None:
            placed = (math.hypot(ball.x_m - self._placement[0], ball.y_m - self._placement[1])
                      <= cfg.placement_tolerance_m
                      and math.hypot(ball.vx_mps, ball.vy_mps) <= cfg.ball_stationary_speed_mps)
            clear = all(math.hypot(r.x_m - ball.x_m, r.y_m - ball.y_m) >= cfg.restart_clearance_m
                        for r in robots)
            ready = placed and clear
        if not ready:
            return
        pending, placement = self._pending, self._placement or CENTRE
        self._pending = None
        self._placement = None
        if pending in KICKOFF_COMMANDS:
            self._kickoff_team = "blue" if pending is Command.PREPARE_KICKOFF_BLUE else "yellow"
            self._issue(t, pending)
            self._in_play = False
        else:
            self._start_restart(t, pending, ball, placement)

    def check_kickoff_ready(self, t: float, ball: BallObservation | None) -> None:
        """PREPARE_KICKOFF → NORMAL_START after ``kickoff_preparation_s``; a half begins."""
        if t < self._t_command + self._cfg.kickoff_preparation_s - EPS_S:
            return
        if self._stage is Stage.NORMAL_FIRST_HALF_PRE:
            self._stage = Stage.NORMAL_FIRST_HALF
        elif self._stage is Stage.NORMAL_SECOND_HALF_PRE:
            self._stage = Stage.NORMAL_SECOND_HALF
        self._start_restart(t, Command.NORMAL_START, ball, CENTRE)

    def check_ball_in_play(self, t: float, ball: BallObservation | None) -> GameEvent | None:
        """Kick-off / free kick: in play after 0.05 m, FORCE_START after the timeout (§5.4).

        Returns the ``"no_progress"`` event of a restart not taken, else None.
        """
        cfg = self._cfg
        if ball is not None and (math.hypot(ball.x_m - self._in_play_ref[0],
                                            ball.y_m - self._in_play_ref[1])
                                 >= cfg.ball_in_play_distance_m):
            self._set_in_play(t, ball)
            return None
        if self._command is Command.NORMAL_START:
            team, timeout, what = self._kickoff_team, cfg.kickoff_timeout_s, "kick-off"
        else:
            team, timeout, what = self._command.team, cfg.free_kick_timeout_s, "free kick"
        if t < self._t_command + timeout - EPS_S:
            return None
        x, y = (ball.x_m, ball.y_m) if ball is not None else self._in_play_ref
        event = GameEvent(t, "no_progress", team, None, x, y,
                          f"{what} for {team} not taken within {timeout:g} s -> FORCE_START")
        self._issue(t, Command.FORCE_START)
        self._listener.restarted()
        self._set_in_play(t, ball)
        return event
