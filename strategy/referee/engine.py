"""The engine: one :class:`Referee` runs the game controller and the detectors per frame.

Priority order of one frame (the first call that stops play ends it)::

    touches                      while a team may play the ball
    crash                        unless HALT
    ball in play?                kick-off / free kick (game controller)
    in play:     ball left field → defense-area touch → presence → no progress
    free kick:   defense-area touch → distance to the defense area
    STOP:        STOP fouls → distance to the defense area → end of STOP
    PREPARE_KICKOFF:             NORMAL_START after the preparation time
"""

from __future__ import annotations

import math

from strategy.referee.ball_left import BallLeftConfig, BallLeftFieldDetector
from strategy.referee.config import RefereeConfig
from strategy.referee.crash import CrashConfig, CrashDetector
from strategy.referee.defense_area import (
    DefenseAreaConfig,
    DefenseAreaDistanceDetector,
    DefenseAreaPresenceDetector,
    DefenseAreaTouchDetector,
    RobotInAreas,
)
from strategy.referee.game_controller import GameConfig, GameController
from strategy.referee.no_progress import NoProgressConfig, NoProgressDetector
from strategy.referee.placement import RestartSpots
from strategy.referee.stop_fouls import StopFoulConfig, StopFoulDetector
from strategy.referee.touches import TouchConfig, TouchDetector
from strategy.referee.verdict import FREE_KICK_COMMANDS, KICKOFF_COMMANDS, PLAY_COMMANDS, Verdict
from strategy.types import (
    TEAMS,
    BallObservation,
    Command,
    GameEvent,
    RefereeState,
    RobotObservation,
    Stage,
    WorldState,
)
from vision.field import Field, Point

_DIVISION_B = RefereeConfig()
"""The default thresholds (Division B)."""


class _Detectors:
    """Every detector of one match, and what each forgets when the game changes phase
    (the game controller's :class:`~strategy.referee.game_controller.PhaseListener`)."""

    def __init__(self, field: Field, cfg: RefereeConfig) -> None:
        spots = RestartSpots(field, cfg.line_clearance_m, cfg.defense_area_clearance_m)
        area_cfg = DefenseAreaConfig.from_config(cfg)
        areas = RobotInAreas(field, cfg.robot_radius_m)
        self.touches = TouchDetector(TouchConfig.from_config(cfg))
        self.crash = CrashDetector(CrashConfig.from_config(cfg))
        self.ball_left = BallLeftFieldDetector(field, BallLeftConfig.from_config(cfg), spots)
        self.area_touch = DefenseAreaTouchDetector(area_cfg, areas, spots)
        self.area_presence = DefenseAreaPresenceDetector(area_cfg, areas)
        self.area_distance = DefenseAreaDistanceDetector(area_cfg, areas, spots)
        self.stop_fouls = StopFoulDetector(StopFoulConfig.from_config(cfg))
        self.no_progress = NoProgressDetector(NoProgressConfig.from_config(cfg), spots)

    def stopped(self) -> None:
        self.no_progress.reset()
        self.area_touch.reset()
        self.area_presence.reset()
        self.stop_fouls.reset()

    def halted(self) -> None:
        self.no_progress.reset()
        self.area_touch.reset()
        self.area_presence.reset()
        self.area_distance.reset()

    def restarted(self) -> None:
        self.touches.forget()

    def ball_in_play(self, t: float, anchor: Point) -> None:
        self.area_distance.reset()
        self.no_progress.start(t, anchor)


class Referee:
    """Automatic referee for one match (SSL game-controller semantics).

    Args:
        field: the field played on (goal, defense-area and line geometry).
        half_duration_s: playing time of each half, s (> 0; rules 300 s).
        config: thresholds; :meth:`RefereeConfig.division_a` for Division A.

    Call :meth:`update` once per camera frame, in time order. See
    :mod:`strategy.referee` and docs/referee.md for the stages, commands,
    events and rule figures.

    Raises:
        ValueError: on an invalid field, duration or config.
    """

    def __init__(self, field: Field, half_duration_s: float = 300.0,
                 config: RefereeConfig = _DIVISION_B) -> None:
        if not isinstance(field, Field):
            raise ValueError(f"field must be a vision.field.Field, got {type(field).__name__}")
        if (isinstance(half_duration_s, bool) or not isinstance(half_duration_s, int | float)
                or not math.isfinite(half_duration_s) or half_duration_s <= 0.0):
            raise ValueError(f"half_duration_s must be finite and > 0, got {half_duration_s!r}")
        if not isinstance(config, RefereeConfig):
            raise ValueError(f"config must be a RefereeConfig, got {type(config).__name__}")
        self._cfg = config
        self._detectors = _Detectors(field, config)
        self._game = GameController(float(half_duration_s), GameConfig.from_config(config),
                                    self._detectors)
        self._events: list[GameEvent] = []
        self._drained = 0
        self._t_prev: float | None = None
        self._ball_prev: BallObservation | None = None
        self._robots_prev: dict[tuple[str, int], RobotObservation] = {}
        self._fouled_at: dict[str, float] = {}
        """Each team's last non-stopping foul, s (§7: it may invalidate a goal)."""

    # ------------------------------------------------------------------ public

    @property
    def config(self) -> RefereeConfig:
        """The thresholds in use."""
        return self._cfg

    @property
    def events(self) -> list[GameEvent]:
        """Every event recorded so far, in order (a copy)."""
        return list(self._events)

    def drain_events(self) -> list[GameEvent]:
        """The events recorded since the previous call (all of them the first time)."""
        new = self._events[self._drained:]
        self._drained = len(self._events)
        return new

    def update(self, state: WorldState) -> RefereeState:
        """Referee one frame; returns the stage, command, score and placement.

        The first frame starts the match (STOP, ball to the centre, at
        ``state.t_s``; command_counter 0). After POST_GAME nothing changes: every
        call returns HALT, the final score and the same counter (``t_s`` follows
        the frames).

        Raises:
            ValueError: if ``state.t_s`` is not finite or earlier than the previous frame's.
        """
        t = float(state.t_s)
        if not math.isfinite(t):
            raise ValueError(f"state.t_s must be finite, got {state.t_s!r}")
        if self._t_prev is not None and t < self._t_prev:
            raise ValueError(f"state.t_s went back in time: {t} < {self._t_prev}")
        game = self._game
        if game.stage is Stage.POST_GAME:
            self._t_prev = t
            return game.output(t)
        ball = state.ball
        if ball is not None and not (math.isfinite(ball.x_m) and math.isfinite(ball.y_m)):
            ball = None
        robots = [r for r in state.robots
                  if r.team in TEAMS and math.isfinite(r.x_m) and math.isfinite(r.y_m)]
        if self._t_prev is None:
            game.begin(t)
        if not game.advance_stage(t):
            self._referee_frame(t, ball, robots)
        game.set_clock(t)
        self._t_prev = t
        if ball is not None:
            self._ball_prev = ball
        self._robots_prev = {(r.team, r.robot_id): r for r in robots}
        return game.output(t)

    # ------------------------------------------------------------- one frame

    def _referee_frame(self, t: float, ball: BallObservation | None,
                       robots: list[RobotObservation]) -> None:
        """Everything but the stage clock, in priority order."""
        game, d = self._game, self._detectors
        playing = game.command in PLAY_COMMANDS
        touching = d.touches.update(ball, self._ball_prev, robots) if playing else []
        if game.command is not Command.HALT:
            self._apply(t, d.crash.check(t, robots, self._robots_prev))
        if playing:
            if not game.in_play:
                event = game.check_ball_in_play(t, ball)
                if event is not None:
                    self._events.append(event)
            if game.in_play:
                if (self._apply(t, d.ball_left.check(t, ball, self._ball_prev,
                                                     d.touches.last_toucher, game.goals,
                                                     self._fouled_at))
                        or self._apply(t, d.area_touch.check(t, touching, ball))):
                    return
                self._apply(t, d.area_presence.check(t, robots, d.area_touch.active))
                self._apply(t, d.no_progress.check(t, ball))
            elif (not self._apply(t, d.area_touch.check(t, touching, ball))
                  and game.command in FREE_KICK_COMMANDS):
                self._apply(t, d.area_distance.check(t, game.command, game.pending, game.t_stop,
                                                     ball, game.in_play_ref, robots))
        elif game.command is Command.STOP:
            self._apply(t, d.stop_fouls.check(t, game.t_stop, ball, robots))
            self._apply(t, d.area_distance.check(t, game.command, game.pending, game.t_stop,
                                                 ball, game.in_play_ref, robots))
            game.check_stop_done(t, ball, robots)
        elif game.command in KICKOFF_COMMANDS:
            game.check_kickoff_ready(t, ball)

    def _apply(self, t: float, verdict: Verdict) -> bool:
        """Record a detector's events and carry out its call; True if play stopped."""
        self._events.extend(verdict.events)
        for team in verdict.fouled:
            self._fouled_at[team] = t
        if verdict.pending is not None:
            self._game.replace_pending(verdict.pending)
        if verdict.goal_for is not None and self._game.score(t, verdict.goal_for):
            return True  # the match ended early (§4.4.3)
        if verdict.stoppage is not None:
            self._game.stop(t, verdict.stoppage.placement, verdict.stoppage.restart)
            return True
        return False
