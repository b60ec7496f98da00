"""Supporters: get open for a pass in the attacking half, and receive it.

Supporters score sample points of the attacking half: open angle of the pass
from the ball, open angle of the goal from the point, distance from the ball
within [1.2, 4] m, away from teammates (at a kickoff only points a pass can
reach, ≥ 1 m from the ball). A ball rolling at a supporter (its line within
0.4 m) is received: onto the line, facing the ball, dribbler on. Supporters go
around a slow ball.
"""

from __future__ import annotations

import math

from strategy.navigation import Navigator
from strategy.roles.base import (
    Role,
    TeamContext,
    face_ball,
    kickoff_restricted,
    slow_ball_clearance,
)
from strategy.roles.geometry import (
    PASS_RANGE_M,
    goal_visible_angle,
    incoming_ball_point,
    open_angle,
)
from strategy.types import RobotAction, RobotObservation, other_team


class Supporter(Role):
    """Gets open for a pass in the attacking half (module docstring); faces the ball."""

    name = "supporter"
    rescore_frames = 20

    def __init__(self, nav: Navigator, index: int = 0) -> None:
        super().__init__(nav, index)
        self._spot: tuple[float, float] | None = None
        self._frames = 0

    def _candidates(self, ctx: TeamContext) -> list[tuple[float, float]]:
        f = ctx.field
        hl = f.half_length_m
        hw = f.half_width_m
        s = ctx.sign
        side = 1.0 if self.index % 2 == 0 else -1.0
        pts = []
        for i in range(5):
            x = s * (0.1 + (hl - 1.4) * i / 4.0)
            for j in range(4):
                y = side * (0.3 + (hw - 0.6) * j / 3.0)
                pts.append((x, y))
        return pts

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        # Re-scored every ``rescore_frames``, supporters staggered by their index.
        if self._spot is None or (self._frames + 7 * self.index) % self.rescore_frames == 0:
            self._spot = self._best(ctx)
        return self._spot

    def _best(self, ctx: TeamContext) -> tuple[float, float]:
        b = ctx.ball
        bx, by = (b.x_m, b.y_m) if b is not None else (0.0, 0.0)
        best, best_score = (0.0, 0.0), -math.inf
        for x, y in self._candidates(ctx):
            x, y = kickoff_restricted(ctx, x, y)
            if (ctx.field.in_defense_area(ctx.team, x, y, 0.3)
                    or ctx.field.in_defense_area(other_team(ctx.team), x, y, 0.3)):
                continue
            d = math.hypot(x - bx, y - by)
            if ctx.own_half_only and d < PASS_RANGE_M[0]:
                continue  # at a kickoff: only where the kicker's pass can go
            lane = open_angle(bx, by, x, y, ctx.opponents, ctx.shape.radius_m, cap_rad=0.3)
            score = (lane + 0.5 * goal_visible_angle(ctx, x, y)
                     - 0.3 * max(0.0, 1.2 - d) - 0.1 * max(0.0, d - 4.0))
            for o in ctx.opponents:
                od = math.hypot(o.x_m - x, o.y_m - y)
                if od < 0.6:
                    score -= 0.3 * (0.6 - od)
            if ctx.keepout is not None and d < ctx.keepout[2] + 0.1:
                score -= 1.0
            if self._spot is not None and math.hypot(x - self._spot[0], y - self._spot[1]) < 0.1:
                score += 0.05  # hysteresis
            if score > best_score:
                best, best_score = (x, y), score
        return best

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        self._frames += 1
        meet = incoming_ball_point(ctx, me)
        if meet is not None:
            # A pass (or any ball) rolling at me: step onto its line, face it, dribbler on.
            b = ctx.ball
            assert b is not None
            heading = math.atan2(-b.vy_mps, -b.vx_mps)
            cmd = self.nav.drive(ctx.state, me, meet[0], meet[1], heading, ctx.limits,
                                 keepout=ctx.keepout)
            return RobotAction(cmd, dribble=True)
        x, y = self.spot(ctx)
        return self._goto(ctx, me, x, y, face_ball(ctx, x, y),
                          avoid_ball_m=slow_ball_clearance(ctx))


__all__ = ["Supporter"]
