"""The kicker: takes a restart (kickoff, free kick) for the team."""

from __future__ import annotations

import math

from strategy.navigation import Navigator
from strategy.roles.base import Role, TeamContext
from strategy.roles.geometry import SHOT_SPEED_MPS, best_receiver, best_shot
from strategy.skills import KickTo, kick_speed_for
from strategy.types import RobotAction, RobotObservation


class Kicker(Role):
    """Takes a restart (kickoff, free kick): waits behind the ball facing the opponent
    goal while ``may_touch_ball`` is False, then shoots or passes.

    It passes when the goal is blocked or over 4 m away (always at a kickoff, the
    goal being a half-length away). At a kickoff the receiver is one at most
    ``kickoff_max_back_m`` behind the ball — at the halfway line, since everyone
    starts in the own half — so the ball goes sideways or forward, never back to
    the defenders in front of the own defense area; with nobody there it shoots."""

    name = "kicker"
    kickoff_max_back_m = 1.0

    def __init__(self, nav: Navigator, index: int = 0) -> None:
        super().__init__(nav, index)
        self._kick: KickTo | None = None

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        b = ctx.ball
        if b is None:
            return 0.0, 0.0
        return b.x_m - ctx.sign * 0.25, b.y_m

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        b = ctx.ball
        if b is None:
            return RobotAction(self.nav.stop(me))
        target, openness = best_shot(ctx, b.x_m, b.y_m, me)
        if not ctx.may_touch_ball:
            h = math.atan2(target[1] - b.y_m, target[0] - b.x_m)
            x = b.x_m - math.cos(h) * 0.25
            y = b.y_m - math.sin(h) * 0.25
            cmd = self.nav.drive(ctx.state, me, x, y, h, ctx.limits, avoid_ball_m=0.15)
            return RobotAction(cmd)
        gx, _ = ctx.field.opponent_goal_center(ctx.team)
        if self._kick is None:
            dist_goal = math.hypot(gx - b.x_m, b.y_m)
            max_back = self.kickoff_max_back_m if ctx.own_half_only else math.inf
            mate = best_receiver(ctx, me, b, max_back) if (
                openness < math.radians(2.0) or dist_goal > 4.0) else None
            if mate is not None:
                d = math.hypot(mate.x_m - b.x_m, mate.y_m - b.y_m)
                speed = kick_speed_for(max(d - ctx.shape.hold_distance_m, 0.1), 1.8)
                self._kick = KickTo(self.nav, mate.x_m, mate.y_m, speed, ctx.limits)
            else:
                self._kick = KickTo(self.nav, target[0], target[1], SHOT_SPEED_MPS, ctx.limits)
        return self._kick.step(ctx.state, me)


__all__ = ["Kicker"]
