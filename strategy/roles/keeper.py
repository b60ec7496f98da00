"""The goalkeeper: keeps goal on an arc, blocks shots, clears slow balls near its area.

**Keeper arc**: the keeper stands on the ray from the goal centre g to the
ball, ``p = g + r_arc·(b − g)/|b − g|``, kept in front of the goal line and
within the posts; when the ball rolls at the goal (its line crosses the goal
line within the mouth) it moves onto that line at the point nearest to it
(or where the line crosses ``x = x_goal + s·0.12``, s = +1 for the −x goal,
if that nearest point is too close to the goal line), dribbler on. A slow
ball in the defense area — or up to 0.4 m outside it, where field players,
kept 0.14 m off the area, cannot get behind it (:func:`keeper_clears`) — is
cleared: the keeper first gets between ball and goal (around the ball), takes
a rebound just in front onto the dribbler, and kicks it away from the goal
along g → b; meanwhile the attacker waits beside that line and the defenders
step 0.35 m off it.
"""

from __future__ import annotations

import math

from strategy.navigation import MotionLimits, Navigator
from strategy.roles.base import Role, TeamContext, face_ball
from strategy.roles.geometry import ball_holder
from strategy.skills import KickTo, ball_at_front
from strategy.types import RobotAction, RobotObservation


def keeper_clears(ctx: TeamContext) -> bool:
    """True when the ball is the keeper's to clear although it lies outside the own
    defense area: slow (< 1 m/s), in play for us, within
    :data:`Goalkeeper.clear_margin_m` of the area and on no field player's dribbler.
    Field players keep 0.14 m off the area and approach a ball from 0.22 m behind it,
    so they cannot get behind a ball there."""
    b = ctx.ball
    if b is None or not ctx.may_touch_ball or math.hypot(b.vx_mps, b.vy_mps) >= 1.0:
        return False
    if not ctx.field.in_defense_area(ctx.team, b.x_m, b.y_m, Goalkeeper.clear_margin_m):
        return False
    players = [r for r in ctx.friends if r.robot_id != ctx.keeper_id]
    return ball_holder(ctx, players) is None


class Goalkeeper(Role):
    """Stays on the goal arc between ball and goal centre; moves onto a shot's line;
    clears a slow ball inside its own defense area, or just outside it where field
    players cannot play it (:func:`keeper_clears`; module docstring)."""

    name = "keeper"
    arc_radius_m = 0.35
    line_offset_m = 0.12
    clear_margin_m = 0.4
    """Reach beyond the defense area for clearing, m (> 0.14 m + 0.22 m, see
    :func:`keeper_clears`)."""

    def __init__(self, nav: Navigator, index: int = 0) -> None:
        super().__init__(nav, index)
        nav.is_keeper = True
        self._clear: KickTo | None = None

    def block_point(self, ctx: TeamContext, me: RobotObservation | None = None
                    ) -> tuple[float, float] | None:
        """Where to stand to block a ball rolling at our goal, or None.

        The point of the ball's line nearest the keeper (the least motion), or,
        if that lies less than ``line_offset_m`` in front of the goal line,
        where the line crosses ``x = x_goal + s·line_offset_m``.
        """
        b = ctx.ball
        if b is None:
            return None
        gx, _ = ctx.field.own_goal_center(ctx.team)
        s = ctx.sign
        v = math.hypot(b.vx_mps, b.vy_mps)
        if v < 0.15 or b.vx_mps * s >= -0.1:
            return None
        y_goal = b.y_m + b.vy_mps * (gx - b.x_m) / b.vx_mps
        half = 0.5 * ctx.field.goal_width_m
        if abs(y_goal) > half + 0.15:
            return None
        x_line = gx + s * self.line_offset_m
        if me is not None:
            ux, uy = b.vx_mps / v, b.vy_mps / v
            along = (me.x_m - b.x_m) * ux + (me.y_m - b.y_m) * uy
            qx, qy = b.x_m + ux * along, b.y_m + uy * along
            if along > 0.0 and s * (qx - gx) >= self.line_offset_m:
                return qx, max(-half, min(half, qy))
        t = (x_line - b.x_m) / b.vx_mps
        if t < 0.0:
            return None
        y = b.y_m + b.vy_mps * t
        return x_line, max(-half, min(half, y))

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        gx, gy = ctx.field.own_goal_center(ctx.team)
        s = ctx.sign
        b = ctx.ball
        if b is None:
            return gx + s * self.line_offset_m, 0.0
        dx, dy = b.x_m - gx, b.y_m - gy
        d = math.hypot(dx, dy) or 1.0
        x = gx + self.arc_radius_m * dx / d
        y = gy + self.arc_radius_m * dy / d
        if s * (x - gx) < self.line_offset_m:
            x = gx + s * self.line_offset_m
        lim = 0.5 * ctx.field.goal_width_m - 0.05
        return x, max(-lim, min(lim, y))

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        b = ctx.ball
        if ctx.speed_capped:
            # A speed rule (STOP) binds the keeper like everyone else.
            fast = block_limits = ctx.limits
        else:
            fast = MotionLimits(a_max_mps2=3.0, v_max_mps=min(3.0, ctx.limits.v_max_mps + 0.5))
            # Planned a little below the robot's 3 m/s² slew limit so that it follows the
            # plan exactly (no overshoot).
            block_limits = MotionLimits(2.6, 3.0)
        in_area = (b is not None and math.hypot(b.vx_mps, b.vy_mps) < 1.0
                   and ctx.field.in_defense_area(ctx.team, b.x_m, b.y_m, 0.1))
        slow_in_area = in_area or keeper_clears(ctx)
        block = self.block_point(ctx, me)
        if block is not None and not slow_in_area:
            self._clear = None
            heading = math.atan2(-b.vy_mps, -b.vx_mps) if b is not None else 0.0
            # Dribbler on to kill the rebound.
            cmd = self.nav.drive(ctx.state, me, block[0], block[1], heading, block_limits,
                                 avoid=False)
            return RobotAction(cmd, dribble=True)
        if slow_in_area:
            assert b is not None
            gx, gy = ctx.field.own_goal_center(ctx.team)
            goal_side = (math.hypot(me.x_m - gx, me.y_m - gy)
                         < math.hypot(b.x_m - gx, b.y_m - gy) - 0.05)
            if not goal_side:
                # Get between ball and goal first, around the ball (never push it in).
                self._clear = None
                dx, dy = b.x_m - gx, b.y_m - gy
                d = math.hypot(dx, dy) or 1.0
                r = max(self.line_offset_m, d - 0.25)
                x, y = gx + dx / d * r, gy + dy / d * r
                if ctx.sign * (x - gx) < 0.1:
                    x = gx + ctx.sign * 0.1
                cmd = self.nav.drive(ctx.state, me, x, y, face_ball(ctx, x, y), fast,
                                     avoid_ball_m=0.17)
                return RobotAction(cmd)
            if ctx.may_touch_ball:
                if ball_at_front(me, b, ctx.shape):
                    # Caught (e.g. by the dribbler after a block): kick it out straight away,
                    # along the heading (the keeper faces away from its goal).
                    hx, hy = math.cos(me.theta_rad), math.sin(me.theta_rad)
                    return RobotAction(self.nav.stop(me, me.theta_rad), kick_speed_mps=4.0,
                                       dribble=True,
                                       kick_target_xy=(b.x_m + 3.0 * hx, b.y_m + 3.0 * hy))
                hx, hy = math.cos(me.theta_rad), math.sin(me.theta_rad)
                ahead = (b.x_m - me.x_m) * hx + (b.y_m - me.y_m) * hy
                side = abs(-(b.x_m - me.x_m) * hy + (b.y_m - me.y_m) * hx)
                if 0.0 < ahead < 0.35 and side < 0.05:
                    # Just in front (a block's rebound): take it onto the dribbler as it is.
                    self._clear = None
                    hold = ctx.shape.hold_distance_m
                    cmd = self.nav.drive(ctx.state, me, b.x_m - hx * hold,
                                         b.y_m - hy * hold, me.theta_rad,
                                         MotionLimits(1.5, 0.8), avoid=False)
                    return RobotAction(cmd, dribble=True)
                if self._clear is None or self._clear.done:
                    # Away from the goal along goal → ball: the approach point lies
                    # between goal and ball, so the keeper never crosses the ball's path.
                    dx, dy = b.x_m - gx, b.y_m - gy
                    d = math.hypot(dx, dy) or 1.0
                    self._clear = KickTo(self.nav, b.x_m + 3.0 * dx / d, b.y_m + 3.0 * dy / d,
                                         4.0, ctx.limits)
                return self._clear.step(ctx.state, me)
        self._clear = None
        x, y = self.spot(ctx)
        return RobotAction(self.nav.drive(ctx.state, me, x, y, face_ball(ctx, x, y), fast,
                                          keepout=ctx.keepout))


__all__ = ["Goalkeeper", "keeper_clears"]
