"""Who touches the ball: the robots touching it this frame, and the last toucher.

Touches decide the last toucher (ball out, §6; who scored, §7) and the
defense-area touch fouls (§8.4.1, §8.4.2); the engine asks only while a team
may play the ball. A robot touches the ball in a frame if

* the centre distance is at most ``robot_radius_m + ball_radius_m + touch_margin_m``, or
* the ball's velocity changed by at least ``deflection_speed_change_mps`` since
  its last sighting and the robot lies within that distance plus
  ``deflection_reach_m`` of the ball's path between the two sightings (a fast
  deflection).

The closest touching robot becomes the last toucher; a restart forgets it.
Double touch and excessive dribbling are not implemented (docs/referee.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from strategy.referee.config import RefereeConfig
from strategy.referee.placement import clamp
from strategy.types import BallObservation, RobotObservation


def point_segment_distance(px: float, py: float, ax: float, ay: float,
                           bx: float, by: float) -> float:
    """Distance from P to the segment AB, m."""
    dx, dy = bx - ax, by - ay
    length_sq = dx * dx + dy * dy
    s = 0.0 if length_sq == 0.0 else clamp(((px - ax) * dx + (py - ay) * dy) / length_sq, 0.0, 1.0)
    return math.hypot(px - (ax + s * dx), py - (ay + s * dy))


@dataclass(frozen=True, slots=True)
class TouchConfig:
    """Touch distances (m) and the deflection threshold (m/s); see :class:`RefereeConfig`."""

    robot_radius_m: float
    ball_radius_m: float
    touch_margin_m: float
    deflection_speed_change_mps: float
    deflection_reach_m: float

    @classmethod
    def from_config(cls, cfg: RefereeConfig) -> TouchConfig:
        return cls(cfg.robot_radius_m, cfg.ball_radius_m, cfg.touch_margin_m,
                   cfg.deflection_speed_change_mps, cfg.deflection_reach_m)


class TouchDetector:
    """The robots touching the ball, and the last toucher since the last restart."""

    def __init__(self, config: TouchConfig) -> None:
        self._cfg = config
        self._last: RobotObservation | None = None

    @property
    def last_toucher(self) -> RobotObservation | None:
        """The robot that touched the ball last since the restart, or None."""
        return self._last

    def forget(self) -> None:
        """A restart: nobody has touched the ball since."""
        self._last = None

    def update(self, ball: BallObservation | None, ball_prev: BallObservation | None,
               robots: list[RobotObservation]) -> list[RobotObservation]:
        """The robots touching ``ball`` this frame (``ball_prev``: its last sighting)."""
        if ball is None:
            return []
        cfg = self._cfg
        reach = cfg.robot_radius_m + cfg.ball_radius_m + cfg.touch_margin_m
        prev = ball_prev
        deflected = prev is not None and (math.hypot(ball.vx_mps - prev.vx_mps,
                                                     ball.vy_mps - prev.vy_mps)
                                          >= cfg.deflection_speed_change_mps)
        touching: list[RobotObservation] = []
        best: RobotObservation | None = None
        best_d = math.inf
        for r in robots:
            d = math.hypot(r.x_m - ball.x_m, r.y_m - ball.y_m)
            touches = d <= reach
            if not touches and deflected and prev is not None:
                d = point_segment_distance(r.x_m, r.y_m, prev.x_m, prev.y_m, ball.x_m, ball.y_m)
                touches = d <= reach + cfg.deflection_reach_m
            if touches:
                touching.append(r)
                if d < best_d:
                    best, best_d = r, d
        if best is not None:
            self._last = best
        return touching
