"""Ball placement by the match runner: the ball is put on the referee's spot during STOP.

Real teams place the ball with a robot; the simulated match puts it there
(``World.place_ball``, at rest) — a documented deviation. While a robot
stands on the spot the runner waits up to :data:`PLACEMENT_WAIT_S`, then
places the ball at the nearest free point on rings of
:data:`PLACEMENT_NUDGE_STEP_M` around the spot (8 directions per ring, up to
0.5 m); the referee's placement tolerance decides whether that is accepted.
"""

from __future__ import annotations

import math

import numpy as np

from sim2d import World
from sim2d.clock import BASE_RATE_HZ, CAMERA_PERIOD_TICKS

PLACEMENT_TOLERANCE_M = 0.02
"""The ball counts as placed within this distance of the spot (and below 0.05 m/s)."""
PLACEMENT_WAIT_S = 0.5
"""How long to wait for a robot to leave the placement spot before nudging, s."""
PLACEMENT_NUDGE_STEP_M = 0.05
"""Ring spacing of the nudged placement candidates, m (8 directions per ring, up to 0.5 m)."""
STANDING_SPEED_MPS = 0.05
"""The ball counts as at rest below this speed, m/s."""


class BallPlacer:
    """Places the ball for the referee, one call per camera frame (module docstring).

    State: the frames waited so far for the spot to clear.
    """

    def __init__(self) -> None:
        self.wait_frames = 0
        self._wait_limit = round(PLACEMENT_WAIT_S * BASE_RATE_HZ / CAMERA_PERIOD_TICKS)

    def reset(self) -> None:
        """No placement pending: forget the wait."""
        self.wait_frames = 0

    def place(self, world: World, spot: tuple[float, float]) -> bool:
        """Put the ball on ``spot`` (x_m, y_m) if it is not there yet; True when the
        ball was put down this frame (a restart: nobody has touched it since)."""
        ball = world.ball_truth()
        if ball is None:
            return False
        px, py = spot
        if (math.hypot(ball.x_m - px, ball.y_m - py) <= PLACEMENT_TOLERANCE_M
                and math.hypot(ball.vx_mps, ball.vy_mps) <= STANDING_SPEED_MPS):
            self.wait_frames = 0
            return False
        candidates = [(px, py)]
        if self.wait_frames >= self._wait_limit:
            for ring in range(1, round(0.5 / PLACEMENT_NUDGE_STEP_M) + 1):
                r = ring * PLACEMENT_NUDGE_STEP_M
                candidates += [(px + r * math.cos(a), py + r * math.sin(a))
                               for a in np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)]
        for x, y in candidates:
            try:
                world.place_ball(float(x), float(y))
            except ValueError:
                continue
            self.wait_frames = 0
            return True
        self.wait_frames += 1
        return False


__all__ = [
    "PLACEMENT_NUDGE_STEP_M",
    "PLACEMENT_TOLERANCE_M",
    "PLACEMENT_WAIT_S",
    "STANDING_SPEED_MPS",
    "BallPlacer",
]
