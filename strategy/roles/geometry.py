"""The geometry roles decide with: open lanes, the best shot and the best receiver, a
ball rolling at a robot, the robot holding the ball (world frame, ball at b).

**Open angle** of a target point T from b past the robots R (radius r): for
each robot between b and T,
``gap = |∠(T − b, R − b)| − asin((r + r_ball)/|R − b|)``; the point's openness is
the smallest gap (robots behind the ball or beyond T do not count). The
attacker shoots at the goal-mouth sample with the largest openness
(:func:`best_shot`); a pass goes to the teammate with the best mix of lane
openness, goal angle and progress (:func:`best_receiver`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from robot_ctrl import wrap
from strategy.roles.base import TeamContext
from strategy.skills import ROLL_DECEL_MPS2, ball_at_front
from strategy.types import BallObservation, RobotObservation
from vision.field import BALL_RADIUS_M, Field

SHOT_SPEED_MPS = 6.0
"""Kick speed of a shot at the goal, m/s."""
PASS_RANGE_M = (1.0, 5.0)
"""Ball-to-receiver distances a pass is played over, m."""
RECEIVE_REACH_M = 0.4
"""A supporter steps onto the line of a ball passing within this distance, m."""


def open_angle(bx: float, by: float, tx: float, ty: float,
               robots: Sequence[RobotObservation], robot_radius_m: float,
               skip: RobotObservation | None = None, cap_rad: float = 0.5) -> float:
    """Smallest angular clearance, rad, of the lane b → t past ``robots`` of radius
    ``robot_radius_m`` (module docstring); ``cap_rad`` when the lane is clear.
    Negative: blocked."""
    dx, dy = tx - bx, ty - by
    dist = math.hypot(dx, dy)
    if dist < 1e-6:
        return cap_rad
    ux, uy = dx / dist, dy / dist
    gap = cap_rad
    rr = robot_radius_m + BALL_RADIUS_M
    for r in robots:
        if r is skip:
            continue
        vx, vy = r.x_m - bx, r.y_m - by
        along = vx * ux + vy * uy
        if along <= 0.0 or along > dist + rr:
            continue
        d = math.hypot(vx, vy)
        if d < rr:
            return -1.0
        cross = abs(vx * uy - vy * ux)
        g = math.atan2(cross, along) - math.asin(min(1.0, rr / d))
        if g < gap:
            gap = g
    return gap


def goal_samples(field: Field, team: str, n: int = 7) -> list[tuple[float, float]]:
    """``n`` points across the mouth of the goal ``team`` attacks (inside the posts)."""
    gx, _ = field.opponent_goal_center(team)
    half = 0.5 * field.goal_width_m - 0.06
    return [(gx, -half + 2.0 * half * k / (n - 1)) for k in range(n)]


def best_shot(ctx: TeamContext, bx: float, by: float, shooter: RobotObservation | None
              ) -> tuple[tuple[float, float], float]:
    """(target, openness rad) of the best goal-mouth sample from (bx, by)."""
    robots = ctx.state.robots
    best = ((0.0, 0.0), -math.inf)
    for tx, ty in goal_samples(ctx.field, ctx.team):
        g = open_angle(bx, by, tx, ty, robots, ctx.shape.radius_m, shooter) - 0.02 * abs(ty)
        if g > best[1]:
            best = ((tx, ty), g)
    return best


def goal_visible_angle(ctx: TeamContext, x: float, y: float) -> float:
    """Angle the opponent goal mouth spans from (x, y), rad."""
    gx, _ = ctx.field.opponent_goal_center(ctx.team)
    half = 0.5 * ctx.field.goal_width_m
    a1 = math.atan2(half - y, gx - x)
    a2 = math.atan2(-half - y, gx - x)
    return abs(wrap(a1 - a2))


def best_receiver(ctx: TeamContext, me: RobotObservation, b: BallObservation,
                  max_back_m: float = math.inf) -> RobotObservation | None:
    """The teammate (not the keeper) 1–5 m from the ball with the best score of pass-lane
    openness + 0.3·goal angle + progress towards the goal; None below 4° of lane.
    Teammates more than ``max_back_m`` behind the ball (towards the own goal, m) are
    not considered."""
    best, best_score = None, math.radians(4.0)
    s = ctx.sign
    for r in ctx.friends:
        if r.robot_id == me.robot_id or r.robot_id == ctx.keeper_id:
            continue
        if s * (b.x_m - r.x_m) > max_back_m:
            continue
        d = math.hypot(r.x_m - b.x_m, r.y_m - b.y_m)
        if not PASS_RANGE_M[0] <= d <= PASS_RANGE_M[1]:
            continue
        lane = open_angle(b.x_m, b.y_m, r.x_m, r.y_m, ctx.opponents, ctx.shape.radius_m)
        score = lane + 0.3 * goal_visible_angle(ctx, r.x_m, r.y_m) + 0.05 * s * (
            r.x_m - b.x_m)
        if score > best_score:
            best, best_score = r, score
    return best


def incoming_ball_point(ctx: TeamContext, me: RobotObservation,
                        reach_m: float = RECEIVE_REACH_M) -> tuple[float, float] | None:
    """Where ``me`` meets a ball rolling at it, or None: the point of the ball's line
    nearest the robot, when the ball (faster than 0.5 m/s, in play for us) is
    coming (the robot more than 0.15 m ahead along its line, within ``reach_m`` of
    the line) and rolls that far (``v²/(2·d_r)``, module :mod:`strategy.skills`)."""
    b = ctx.ball
    if b is None or not ctx.may_touch_ball:
        return None
    v = math.hypot(b.vx_mps, b.vy_mps)
    if v < 0.5:
        return None
    ux, uy = b.vx_mps / v, b.vy_mps / v
    dx, dy = me.x_m - b.x_m, me.y_m - b.y_m
    along = dx * ux + dy * uy
    if along < 0.15 or abs(dx * uy - dy * ux) > reach_m:
        return None
    if v * v / (2.0 * ROLL_DECEL_MPS2) < along - ctx.shape.hold_distance_m:
        return None
    return b.x_m + ux * along, b.y_m + uy * along


def ball_holder(ctx: TeamContext, robots: Sequence[RobotObservation]
                ) -> RobotObservation | None:
    """The robot of ``robots`` with a slow ball (< 1 m/s) in its kicker/dribbler zone
    (:func:`strategy.skills.ball_at_front`), or None."""
    b = ctx.ball
    if b is None or math.hypot(b.vx_mps, b.vy_mps) >= 1.0:
        return None
    for r in robots:
        if (abs(r.x_m - b.x_m) < 0.2 and abs(r.y_m - b.y_m) < 0.2
                and ball_at_front(r, b, ctx.shape)):
            return r
    return None


__all__ = [
    "PASS_RANGE_M",
    "RECEIVE_REACH_M",
    "SHOT_SPEED_MPS",
    "ball_holder",
    "best_receiver",
    "best_shot",
    "goal_samples",
    "goal_visible_angle",
    "incoming_ball_point",
    "open_angle",
]
