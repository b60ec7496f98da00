"""STOP fouls: robot speed and distance to the ball during STOP (§5.1.1, §8.4.3).

=======================================  =========  ======
what                                     figure     rule
=======================================  =========  ======
robot speed during STOP                  < 1.5 m/s  §5.1.1
robot centre to the ball centre          ≥ 0.5 m    §5.1.1
grace after STOP / once per robot, STOP  2 s        §8.4.3
=======================================  =========  ======

``"foul_stop_speed"`` / ``"foul_stop_distance"``, recorded only: a violation
counts from ``stop_grace_s`` after the STOP began and must last
``stop_violation_persist_s`` (so one noisy sample is no foul); each robot
fouls each way at most once per STOP. The rules sanction the distance only by
the referee's judgement (§8.4.3 note).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from strategy.referee.config import RefereeConfig
from strategy.referee.verdict import EPS_S, NOTHING, Verdict
from strategy.types import BallObservation, GameEvent, RobotObservation


@dataclass(frozen=True, slots=True)
class StopFoulConfig:
    """Limits during STOP (m/s, m) and their timing (s); see :class:`RefereeConfig`."""

    stop_speed_limit_mps: float
    stop_ball_distance_m: float
    stop_grace_s: float
    stop_violation_persist_s: float

    @classmethod
    def from_config(cls, cfg: RefereeConfig) -> StopFoulConfig:
        return cls(cfg.stop_speed_limit_mps, cfg.stop_ball_distance_m, cfg.stop_grace_s,
                   cfg.stop_violation_persist_s)


class StopFoulDetector:
    """Robots too fast, or too close to the ball, during STOP."""

    def __init__(self, config: StopFoulConfig) -> None:
        self._cfg = config
        self._since: dict[tuple[str, str, int], float] = {}
        self._recorded: dict[tuple[str, str, int], bool] = {}

    def reset(self) -> None:
        """A new STOP: every robot may foul again."""
        self._since.clear()
        self._recorded.clear()

    def check(self, t: float, t_stop: float, ball: BallObservation | None,
              robots: list[RobotObservation]) -> Verdict:
        """One STOP frame (the STOP began at ``t_stop``)."""
        cfg = self._cfg
        grace_end = t_stop + cfg.stop_grace_s
        events: list[GameEvent] = []
        for r in robots:
            speed = math.hypot(r.vx_mps, r.vy_mps)
            distance = (math.hypot(r.x_m - ball.x_m, r.y_m - ball.y_m)
                        if ball is not None else math.inf)
            checks = (
                ("foul_stop_speed", speed > cfg.stop_speed_limit_mps,
                 f"{speed:.2f} m/s during STOP (limit {cfg.stop_speed_limit_mps} m/s)"),
                ("foul_stop_distance", distance < cfg.stop_ball_distance_m,
                 f"{distance:.2f} m from the ball during STOP "
                 f"(minimum {cfg.stop_ball_distance_m} m)"),
            )
            for kind, violating, detail in checks:
                key = (kind, r.team, r.robot_id)
                if key in self._recorded:
                    continue
                if not violating:
                    self._since.pop(key, None)
                    continue
                since = self._since.setdefault(key, t)
                if t >= max(since, grace_end) + cfg.stop_violation_persist_s - EPS_S:
                    self._recorded[key] = True
                    events.append(GameEvent(t, kind, r.team, r.robot_id, r.x_m, r.y_m, detail))
        return Verdict(tuple(events)) if events else NOTHING
