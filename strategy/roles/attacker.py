"""The attacker: gets the ball and shoots, or passes when the shot is blocked.

It catches a rolling ball first (:class:`strategy.skills.Intercept`), then
shoots at the most open goal-mouth sample (:func:`~strategy.roles.geometry.best_shot`)
or, with less than 2° open and more than 2 m to the goal, passes to the best
receiver (:func:`~strategy.roles.geometry.best_receiver`). While the ball may
not be touched it waits between ball and own goal, outside the keep-out
circle; while the keeper clears (:func:`~strategy.roles.keeper.keeper_clears`)
it waits beside the clearance line.
"""

from __future__ import annotations

import math

from strategy.navigation import Navigator
from strategy.roles.base import Role, TeamContext, face_ball
from strategy.roles.geometry import SHOT_SPEED_MPS, best_receiver, best_shot
from strategy.roles.keeper import keeper_clears
from strategy.skills import Intercept, KickTo, Pass, ball_at_front
from strategy.types import BallObservation, RobotAction, RobotObservation


def _beside_clearance(ctx: TeamContext, b: BallObservation, ahead_m: float,
                      side_m: float) -> tuple[float, float]:
    """A point ``ahead_m`` beyond the ball on the line own goal → ball (the keeper's
    clearance) and ``side_m`` to the side of it facing the field's long axis, m."""
    gx, gy = ctx.field.own_goal_center(ctx.team)
    dx, dy = b.x_m - gx, b.y_m - gy
    d = math.hypot(dx, dy) or 1.0
    ux, uy = dx / d, dy / d
    nx, ny = -uy, ux
    if ny * b.y_m > 0.0:  # the side towards y = 0
        nx, ny = -nx, -ny
    return b.x_m + ux * ahead_m + nx * side_m, b.y_m + uy * ahead_m + ny * side_m


class Attacker(Role):
    """Gets the ball and shoots at the most open point of the goal mouth, or passes to
    the most open teammate when the shot is blocked."""

    name = "attacker"
    shoot_open_rad = math.radians(2.0)

    def __init__(self, nav: Navigator, index: int = 0) -> None:
        super().__init__(nav, index)
        self._kick: KickTo | None = None
        self._pass: Pass | None = None
        self._intercept: Intercept | None = None
        self.decision = "none"

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        b = ctx.ball
        if b is None:
            return 0.0, 0.0
        return b.x_m, b.y_m

    def _wait_spot(self, ctx: TeamContext) -> tuple[float, float]:
        """Between ball and own goal, outside the keep-out circle."""
        b = ctx.ball
        assert b is not None
        gx, gy = ctx.field.own_goal_center(ctx.team)
        dx, dy = gx - b.x_m, gy - b.y_m
        d = math.hypot(dx, dy) or 1.0
        r = (ctx.keepout[2] + 0.1) if ctx.keepout is not None else 0.7
        return b.x_m + dx / d * r, b.y_m + dy / d * r

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        b = ctx.ball
        if b is None:
            return RobotAction(self.nav.stop(me))
        if not ctx.may_touch_ball:
            self._kick = self._pass = self._intercept = None
            x, y = self._wait_spot(ctx)
            return self._goto(ctx, me, x, y, face_ball(ctx, x, y))
        if keeper_clears(ctx):
            # The keeper's ball: wait beside the line it will be cleared along.
            self._kick = self._pass = self._intercept = None
            self.decision = "keeper clears"
            x, y = _beside_clearance(ctx, b, 0.8, 0.5)
            return self._goto(ctx, me, x, y, face_ball(ctx, x, y), avoid_ball_m=0.2)
        speed = math.hypot(b.vx_mps, b.vy_mps)
        if (speed > 1.0 and not ball_at_front(me, b, ctx.shape)
                and (self._kick is None or not self._kick.armed)):
            # A rolling ball: catch it first.
            if self._intercept is None:
                self._intercept = Intercept(self.nav, ctx.limits)
            self._kick = self._pass = None
            self.decision = "intercept"
            return self._intercept.step(ctx.state, me)
        self._intercept = None
        if self._pass is not None and not self._pass.done:
            return self._pass.step(ctx.state, me)
        target, openness = best_shot(ctx, b.x_m, b.y_m, me)
        gx, _ = ctx.field.opponent_goal_center(ctx.team)
        dist_goal = math.hypot(gx - b.x_m, b.y_m)
        if openness < self.shoot_open_rad and dist_goal > 2.0 and self._kick is None:
            mate = best_receiver(ctx, me, b)
            if mate is not None:
                self._pass = Pass(self.nav, mate.robot_id)
                self.decision = f"pass {mate.robot_id}"
                return self._pass.step(ctx.state, me)
        if self._kick is None or self._kick.done:
            self._kick = KickTo(self.nav, target[0], target[1], SHOT_SPEED_MPS, ctx.limits)
        elif not self._kick.armed:
            self._kick.retarget(target[0], target[1])
        self.decision = "shoot"
        return self._kick.step(ctx.state, me)


__all__ = ["Attacker"]
