"""No progress in running play (§8.1, App. D).

==============================================  =====================  ============
what                                            figure                 rule
==============================================  =====================  ============
no progress while both teams may play the ball  10 s Div B, 5 s Div A  §8.1, App. D
==============================================  =====================  ============

While the ball is in play, a ball that stays within ``no_progress_radius_m``
(our choice) of one point for ``no_progress_time_s`` → ``"no_progress"``
(team None), STOP with the ball placed where it lies (moved to the nearest
valid free-kick position, §5.3.3), then FORCE_START. A kick-off or free kick
not taken in time is the game controller's
(:meth:`GameController.check_ball_in_play`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from strategy.referee.config import RefereeConfig
from strategy.referee.placement import RestartSpots
from strategy.referee.verdict import EPS_S, NOTHING, Stoppage, Verdict
from strategy.types import BallObservation, Command, GameEvent
from vision.field import Point


@dataclass(frozen=True, slots=True)
class NoProgressConfig:
    """How long (s) the ball may stay how near one point (m); see :class:`RefereeConfig`."""

    no_progress_time_s: float
    no_progress_radius_m: float

    @classmethod
    def from_config(cls, cfg: RefereeConfig) -> NoProgressConfig:
        return cls(cfg.no_progress_time_s, cfg.no_progress_radius_m)


class NoProgressDetector:
    """The ball stuck near one point while it is in play."""

    def __init__(self, config: NoProgressConfig, spots: RestartSpots) -> None:
        self._cfg = config
        self._spots = spots
        self._anchor: Point | None = None
        self._since = 0.0

    def start(self, t: float, anchor: Point) -> None:
        """The ball is in play from ``t`` on, lying at ``anchor`` (m)."""
        self._anchor, self._since = anchor, t

    def reset(self) -> None:
        """Play stopped."""
        self._anchor = None

    def check(self, t: float, ball: BallObservation | None) -> Verdict:
        """One in-play frame."""
        cfg = self._cfg
        if ball is not None and (self._anchor is None or math.hypot(
                ball.x_m - self._anchor[0], ball.y_m - self._anchor[1])
                > cfg.no_progress_radius_m):
            self._anchor, self._since = (ball.x_m, ball.y_m), t
        if self._anchor is None or t < self._since + cfg.no_progress_time_s - EPS_S:
            return NOTHING
        x, y = (ball.x_m, ball.y_m) if ball is not None else self._anchor
        placement = self._spots.nearest(x, y)
        event = GameEvent(t, "no_progress", None, None, x, y,
                          f"ball within {cfg.no_progress_radius_m:g} m for "
                          f"{cfg.no_progress_time_s:g} s -> STOP, FORCE_START at "
                          f"({placement[0]:.3f}, {placement[1]:.3f})")
        return Verdict((event,), stoppage=Stoppage(placement, Command.FORCE_START))
