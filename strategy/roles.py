"""Roles: what one robot does for the team (goalkeeper, attacker, supporter, defender),
the geometry they decide with, and role assignment by the Hungarian method.

Geometry (world frame, ball at b):

* **Open angle** of a target point T from b past the robots R (radius r):
  for each robot between b and T, ``gap = |∠(T − b, R − b)| − atan2(r + r_ball, |R − b|)``;
  the point's openness is the smallest gap (robots behind the ball or beyond
  T do not count). The attacker shoots at the goal-mouth sample with the
  largest openness.
* **Keeper arc**: the keeper stands on the ray from the goal centre g to the
  ball, ``p = g + r_arc·(b − g)/|b − g|``, kept in front of the goal line and
  within the posts; when the ball rolls at the goal (its line crosses the goal
  line within the mouth) it moves onto that line at the point nearest to it
  (or where the line crosses ``x = x_goal + s·0.12``, s = +1 for the −x goal,
  if that nearest point is too close to the goal line), dribbler on. A slow
  ball in the defense area — or up to 0.4 m outside it, where field players,
  kept 0.14 m off the area, cannot get behind it — is cleared: the keeper
  first gets between ball and goal (around the ball), takes a rebound just
  in front onto the dribbler, and kicks it away from the goal along g → b;
  meanwhile the attacker waits beside that line and the defenders step 0.35 m
  off it.
* **Defenders** stand where the line g → b leaves the defense area grown by
  a margin, side by side across that line, 0.24 m apart (outside each
  other's 0.22 m avoidance radius).
* **Supporters** score sample points of the attacking half: open angle of
  the pass from the ball, open angle of the goal from the point, distance
  from the ball within [1.2, 4] m, away from teammates (at a kickoff only
  points a pass can reach, ≥ 1 m from the ball). A ball rolling at a
  supporter (its line within 0.4 m) is received: onto the line, facing the
  ball, dribbler on. Supporters and defenders go around a slow ball.

Assignment: ``cost[i][j]`` = distance of robot i to role slot j's spot; the
minimum-cost one-to-one assignment (``scipy.optimize.linear_sum_assignment``,
the Hungarian method) with every robot's current slot made cheaper by
``hysteresis_m`` so roles switch only when it clearly pays; the robot with a
slow ball on its dribbler (a received pass) always gets the attacker slot
(:mod:`strategy.team`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

from scipy.optimize import linear_sum_assignment

from robot_ctrl import wrap
from strategy.navigation import MotionLimits, Navigator
from strategy.skills import (
    ROLL_DECEL_MPS2,
    Intercept,
    KickTo,
    Pass,
    ball_at_front,
    kick_speed_for,
)
from strategy.types import (
    BallObservation,
    RobotAction,
    RobotObservation,
    RobotShape,
    WorldState,
    other_team,
)
from vision.field import BALL_RADIUS_M, Field

SHOT_SPEED_MPS = 6.0
PASS_RANGE_M = (1.0, 5.0)
"""Ball-to-receiver distances a pass is played over, m."""
RECEIVE_REACH_M = 0.4
"""A supporter steps onto the line of a ball passing within this distance, m."""


@dataclass(frozen=True, slots=True)
class TeamContext:
    """Everything a role needs to decide, for one team at one frame.

    Attributes:
        team: "blue" or "yellow".
        field: the field.
        state: the observation.
        friends: own robots seen; opponents: the other team's.
        keeper_id: the goalkeeper's robot id.
        limits: motion limits in force (STOP: 1.2 m/s).
        keepout: (cx, cy, r) circle around the ball own robots stay out of, or None.
        may_touch_ball: False while the opponents restart or the game is stopped.
        own_half_only: keep to the own half (kickoffs), with ``center_keepout_m``.
        center_keepout_m: radius around the centre spot to stay out of, m (0: none).
        speed_capped: ``limits`` are a speed rule (STOP) that binds the keeper too.
        shape: the team's robot (radius, dribbler zone).
    """

    team: str
    field: Field
    state: WorldState
    friends: tuple[RobotObservation, ...]
    opponents: tuple[RobotObservation, ...]
    keeper_id: int
    limits: MotionLimits
    keepout: tuple[float, float, float] | None = None
    may_touch_ball: bool = True
    own_half_only: bool = False
    center_keepout_m: float = 0.0
    speed_capped: bool = False
    shape: RobotShape = dataclasses.field(default_factory=RobotShape)

    @property
    def ball(self) -> BallObservation | None:
        """The ball, or None."""
        return self.state.ball

    @property
    def sign(self) -> float:
        """+1 when attacking +x (blue), −1 otherwise."""
        return 1.0 if self.team == "blue" else -1.0


# ------------------------------------------------------------------ geometry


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


# ------------------------------------------------------------------ assignment


def assign_roles(costs: Sequence[Sequence[float]], current: Sequence[int | None],
                 hysteresis: float) -> list[int]:
    """Slot for each robot (row): the minimum-total-cost assignment (Hungarian method),
    with ``current[i]``'s cost lowered by ``hysteresis`` (no flicker on small changes).

    ``costs`` is robots × slots with at least as many slots as robots.
    """
    rows = [list(r) for r in costs]
    for i, j in enumerate(current):
        if j is not None and 0 <= j < len(rows[i]):
            rows[i][j] -= hysteresis
    r, c = linear_sum_assignment(rows)
    out = [0] * len(rows)
    for i, j in zip(r.tolist(), c.tolist(), strict=True):
        out[i] = j
    return out


# ------------------------------------------------------------------ roles


class Role:
    """A robot's job. ``spot(ctx)`` is where it wants to be (for assignment);
    ``step(ctx, me)`` is the action."""

    name = "role"

    def __init__(self, nav: Navigator, index: int = 0) -> None:
        self.nav = nav
        self.index = index

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        """Where the role wants its robot (m)."""
        raise NotImplementedError

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        """This frame's action."""
        raise NotImplementedError

    def _goto(self, ctx: TeamContext, me: RobotObservation, x: float, y: float,
              heading: float, limits: MotionLimits | None = None,
              avoid_ball_m: float = 0.0) -> RobotAction:
        x, y = _restrict(ctx, x, y)
        cmd = self.nav.drive(ctx.state, me, x, y, heading, limits or ctx.limits,
                             avoid_ball_m=avoid_ball_m, keepout=ctx.keepout)
        return RobotAction(cmd)


def _restrict(ctx: TeamContext, x: float, y: float) -> tuple[float, float]:
    """Kickoff restrictions: own half and outside the centre circle."""
    if ctx.own_half_only:
        s = ctx.sign
        if s * x > -0.12:
            x = -s * 0.12
        r = ctx.center_keepout_m
        d = math.hypot(x, y)
        if r > 0.0 and d < r:
            if d < 1e-6:
                x, y, d = -s, 0.0, 1.0
            x, y = x * r / d, y * r / d
    return x, y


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


def _slow_ball_clearance(ctx: TeamContext) -> float:
    """Ball obstacle radius, m, for robots that are not to play the ball: 0.15 m around
    a slow ball (< 1 m/s: one a teammate is about to play, or the keeper's), so they
    go around it, not through it; 0 for a rolling ball (they block it)."""
    b = ctx.ball
    if b is None or math.hypot(b.vx_mps, b.vy_mps) >= 1.0:
        return 0.0
    return 0.15


def _face_ball(ctx: TeamContext, x: float, y: float) -> float:
    b = ctx.ball
    if b is None:
        return 0.0 if ctx.sign > 0 else math.pi
    return math.atan2(b.y_m - y, b.x_m - x)


def keeper_clears(ctx: TeamContext) -> bool:
    """True when the ball is the keeper's to clear although it lies outside the own
    defense area: slow (< 1 m/s), in play for us, within
    :data:`Goalkeeper.clear_margin_m` of the area and on no field player's dribbler.
    Field players keep 0.14 m off the area and approach a ball from 0.22 m behind it,
    so they cannot get behind a ball there."""
    b = ctx.ball
    if b is None or not ctx.may_touch_ball or math.hypot(b.vx_mps, b.vy_mps) >= 1.0:
        return False
    if not ctx.field.in_defense_area(ctx.team, b.x_m, b.y_m,
                           Goalkeeper.clear_margin_m):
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
                cmd = self.nav.drive(ctx.state, me, x, y, _face_ball(ctx, x, y), fast,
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
        return RobotAction(self.nav.drive(ctx.state, me, x, y, _face_ball(ctx, x, y), fast,
                                          keepout=ctx.keepout))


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
            return self._goto(ctx, me, x, y, _face_ball(ctx, x, y))
        if keeper_clears(ctx):
            # The keeper's ball: wait beside the line it will be cleared along.
            self._kick = self._pass = self._intercept = None
            self.decision = "keeper clears"
            x, y = _beside_clearance(ctx, b, 0.8, 0.5)
            return self._goto(ctx, me, x, y, _face_ball(ctx, x, y), avoid_ball_m=0.2)
        speed = math.hypot(b.vx_mps, b.vy_mps)
        if speed > 1.0 and not ball_at_front(me, b, ctx.shape) and (self._kick is None
                                                          or not self._kick.armed):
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
            x, y = _restrict(ctx, x, y)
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
        return self._goto(ctx, me, x, y, _face_ball(ctx, x, y),
                          avoid_ball_m=_slow_ball_clearance(ctx))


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
        radius = ctx.shape.radius_m
        depth = f.defense_area_depth_m + radius + self.margin_m
        half = 0.5 * f.defense_area_width_m + radius + self.margin_m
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
        return self._goto(ctx, me, x, y, _face_ball(ctx, x, y),
                          avoid_ball_m=_slow_ball_clearance(ctx))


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


class Halted(Role):
    """Stands still (HALT)."""

    name = "halted"

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        return 0.0, 0.0

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        return RobotAction(self.nav.stop(me))


class FixedSpot(Role):
    """Goes to a given spot facing the ball (kickoff formations)."""

    name = "spot"

    def __init__(self, nav: Navigator, index: int = 0,
                 xy: tuple[float, float] = (0.0, 0.0)) -> None:
        super().__init__(nav, index)
        self.xy = xy

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        return self.xy

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        x, y = self.xy
        return self._goto(ctx, me, x, y, _face_ball(ctx, x, y))


__all__ = [
    "Attacker",
    "Defender",
    "FixedSpot",
    "Goalkeeper",
    "Halted",
    "Kicker",
    "Role",
    "Supporter",
    "TeamContext",
    "assign_roles",
    "best_receiver",
    "best_shot",
    "goal_samples",
    "goal_visible_angle",
    "open_angle",
]
