"""Defenders: block the shooting lane between ball and own goal, just outside the area.

Defenders stand where the line g → b (own goal centre to ball) leaves the
defense area grown by the robot radius and a margin, side by side across
that line, 0.24 m apart (outside each other's 0.22 m avoidance radius); while
the keeper clears they step 0.35 m further off the line. They go around a
slow ball.
"""

from __future__ import annotations

import math

from strategy.navigation import Navigator
from strategy.roles.base import Role, TeamContext, face_ball, slow_ball_clearance
from strategy.roles.keeper import keeper_clears
from strategy.types import RobotAction, RobotObservation
from vision.field import DefenseArea, Field, attack_sign


def _own_area(field: Field, team: str) -> DefenseArea:
    """``team``'s defense area; on a field without one, the point at its goal centre."""
    area = field.defense_area(team)
    if area is None:
        return DefenseArea(team, field.half_length_m, attack_sign(team), 0.0, 0.0, 0.0)
    return area


class Defender(Role):
    """Blocks the shooting lane between ball and own goal just outside the defense
    area; ``index`` 0/1 stand left/right of the lane."""

    name = "defender"
    margin_m = 0.2
    corridor_m = 0.35
    """Extra side step off the line g → b while the keeper clears, m."""

    def __init__(self, nav: Navigator, index: int = 0, count: int = 2) -> None:
        super().__init__(nav, index)
        self.count = count

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        f = ctx.field
        gx, gy = f.own_goal_center(ctx.team)
        s = ctx.sign
        b = ctx.ball
        bx, by = (b.x_m, b.y_m) if b is not None else (0.0, 0.0)
        dx, dy = bx - gx, by - gy
        d = math.hypot(dx, dy) or 1.0
        ux, uy = dx / d, dy / d
        # The area grown by the robot radius (a centre outside it keeps the hull off the
        # area), then by the margin; its far side lies ``depth`` in front of the goal line.
        grown = _own_area(f, ctx.team).grown(ctx.shape.radius_m).grown(self.margin_m)
        depth = grown.u_max_m
        half = grown.half_width_m
        # Leave the grown rectangle: smallest t with |t·ux| = depth or |t·uy| = half.
        tx = depth / abs(ux) if abs(ux) > 1e-6 else math.inf
        ty = half / abs(uy) if abs(uy) > 1e-6 else math.inf
        t = min(tx, ty) if s * ux > 0.0 else (ty if math.isfinite(ty) else depth)
        px, py = gx + ux * t, gy + uy * t
        offset = 0.0 if self.count == 1 else (self.index - 0.5 * (self.count - 1)) * 0.24
        if keeper_clears(ctx):
            # Open a corridor for the keeper's clearance along g → b.
            offset += math.copysign(self.corridor_m, offset if offset != 0.0 else 1.0)
        px += -uy * offset
        py += ux * offset
        return px, py

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        x, y = self.spot(ctx)
        return self._goto(ctx, me, x, y, face_ball(ctx, x, y),
                          avoid_ball_m=slow_ball_clearance(ctx))


__all__ = ["Defender"]
