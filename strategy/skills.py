"""Skills: the smallest robot behaviours, stateful, one :meth:`step` per frame.

Every skill takes the robot's :class:`~strategy.navigation.Navigator` (its
motion planner, shared by the skills the robot runs one after another), and
each frame ``step(state, me) -> RobotAction`` with ``me`` the robot's own
observation; ``done`` says whether it has finished. World-frame velocities
become robot-frame commands with the observed heading
(:func:`strategy.types.world_to_robot_velocity`, inside the navigator); the
heading in every command is an absolute world heading that the robot holds
with its own estimator — the skills never close the heading loop through
vision.

Ball model (``sim2d.ball``, ER-Force's carpet): a flat kick leaves the ball
sliding, decelerating by ``μ_s·g`` (μ_s = 0.35: 3.43 m/s²) until it rolls at
5/7 of its speed, after ``t_s = v₀/(3.5·μ_s·g)`` and
``d_s = v₀·t_s − ½·μ_s·g·t_s²`` (= 0.0713·v₀² m); then it rolls with
``d_r = 0.35 m/s²``. A rolling ball at speed v is at

    p(t) = p₀ + û·(v·t − ½·d_r·t²)   for t ≤ v/d_r

Robot–ball geometry (the team's :class:`~strategy.types.RobotShape`, reached
through the navigator; the defaults are this project's robot): the ball
touches the flat front when its centre is
``front_flat_m + ball radius = 0.055 + 0.0215 = 0.0765 m`` ahead of the robot
centre (``RobotShape.hold_distance_m``); kicker and dribbler reach
``dribbler_reach_m`` = 2 cm further, ±``dribbler_half_width_m`` = 3.5 cm sideways.
"""

from __future__ import annotations

import math

from robot_ctrl import wrap
from strategy.navigation import MotionLimits, Navigator
from strategy.trajectory import quick_travel_time
from strategy.types import (
    BallObservation,
    RobotAction,
    RobotObservation,
    RobotShape,
    WorldState,
)

ROLL_DECEL_MPS2 = 0.35
SLIDE_DECEL_MPS2 = 0.35 * 9.81
MAX_KICK_MPS = 6.5

_DRIBBLE_LIMITS = MotionLimits(a_max_mps2=1.2, v_max_mps=0.8)
_CLOSE_LIMITS = MotionLimits(a_max_mps2=2.0, v_max_mps=0.8)


# ------------------------------------------------------------------ ball model


def ball_at_front(me: RobotObservation, ball: BallObservation | None, shape: RobotShape,
                  slack_m: float = 0.01) -> bool:
    """True when the ball is in the kicker/dribbler zone of a robot of ``shape`` (plus
    ``slack_m`` for vision noise and latency)."""
    if ball is None:
        return False
    c, s = math.cos(me.theta_rad), math.sin(me.theta_rad)
    dx, dy = ball.x_m - me.x_m, ball.y_m - me.y_m
    fwd = c * dx + s * dy
    left = -s * dx + c * dy
    hold = shape.hold_distance_m
    return (hold - 0.015 - slack_m <= fwd
            <= hold + shape.dribbler_reach_m + slack_m
            and abs(left) <= shape.dribbler_half_width_m + slack_m)


def rolling_ball_position(ball: BallObservation, t_s: float,
                          decel_mps2: float = ROLL_DECEL_MPS2) -> tuple[float, float]:
    """Where a rolling ball is after ``t_s`` (it stops at ``v/d``), m."""
    v = math.hypot(ball.vx_mps, ball.vy_mps)
    if v < 1e-6:
        return ball.x_m, ball.y_m
    t = min(t_s, v / decel_mps2)
    s = v * t - 0.5 * decel_mps2 * t * t
    return ball.x_m + ball.vx_mps / v * s, ball.y_m + ball.vy_mps / v * s


def ball_speed_after(distance_m: float, kick_speed_mps: float) -> float:
    """Speed of a flat-kicked ball after ``distance_m`` (slide, then roll), m/s; 0 if it
    stops before."""
    v0 = kick_speed_mps
    d_slide = 0.0713 * v0 * v0
    if distance_m <= d_slide:
        return math.sqrt(max(0.0, v0 * v0 - 2.0 * SLIDE_DECEL_MPS2 * distance_m))
    vr = v0 * 5.0 / 7.0
    return math.sqrt(max(0.0, vr * vr - 2.0 * ROLL_DECEL_MPS2 * (distance_m - d_slide)))


def kick_speed_for(distance_m: float, arrive_speed_mps: float) -> float:
    """Flat-kick speed that arrives at ``distance_m`` with ``arrive_speed_mps``, m/s.

    With the slide then roll of the module docstring,
    ``d = 0.0713·v₀² + ((5/7·v₀)² − v_a²)/(2·d_r)``, so
    ``v₀ = √((d + v_a²/(2·d_r)) / (0.0713 + (5/7)²/(2·d_r)))``; capped at 6.5 m/s.
    """
    k = 0.0713 + (25.0 / 49.0) / (2.0 * ROLL_DECEL_MPS2)
    v0 = math.sqrt((distance_m + arrive_speed_mps ** 2 / (2.0 * ROLL_DECEL_MPS2)) / k)
    if ball_speed_after(distance_m, v0) <= 0.0 or 0.0713 * v0 * v0 > distance_m:
        # Arrives still sliding: v_a² = v₀² − 2·μg·d.
        v0 = math.sqrt(arrive_speed_mps ** 2 + 2.0 * SLIDE_DECEL_MPS2 * distance_m)
    return min(v0, MAX_KICK_MPS)


# ------------------------------------------------------------------ skills


class Skill:
    """Base of the skills: a navigator, a ``done`` flag, ``step`` per frame."""

    def __init__(self, nav: Navigator) -> None:
        self.nav = nav
        self._done = False

    @property
    def done(self) -> bool:
        """True once the skill has achieved its goal."""
        return self._done

    def step(self, state: WorldState, me: RobotObservation) -> RobotAction:
        """The action for this frame."""
        raise NotImplementedError


class GoTo(Skill):
    """Drive to a pose (x, y, heading) avoiding robots; done within tolerance and at rest.

    Args:
        nav: the robot's navigator.
        x_m, y_m, heading_rad: target pose (world frame).
        limits: planning limits.
        position_tolerance_m, heading_tolerance_rad: ``done`` thresholds
            (observed pose; ≤ 0.1 m/s).
        avoid_ball_m: keep this far from the ball (centre to centre), 0: no.
        keepout: (cx, cy, r) circle to stay out of.
        dribble: run the dribbler.
    """

    def __init__(self, nav: Navigator, x_m: float, y_m: float, heading_rad: float,
                 limits: MotionLimits | None = None, position_tolerance_m: float = 0.02,
                 heading_tolerance_rad: float = math.radians(2.0), avoid_ball_m: float = 0.0,
                 keepout: tuple[float, float, float] | None = None,
                 dribble: bool = False) -> None:
        super().__init__(nav)
        self.x_m, self.y_m, self.heading_rad = x_m, y_m, heading_rad
        self.limits = limits
        self.position_tolerance_m = position_tolerance_m
        self.heading_tolerance_rad = heading_tolerance_rad
        self.avoid_ball_m = avoid_ball_m
        self.keepout = keepout
        self.dribble = dribble

    def retarget(self, x_m: float, y_m: float, heading_rad: float) -> None:
        """Move the goal (keeps the planner's state)."""
        self.x_m, self.y_m, self.heading_rad = x_m, y_m, heading_rad
        self._done = False

    def step(self, state: WorldState, me: RobotObservation) -> RobotAction:
        tx, ty = self.nav.legal_target(self.x_m, self.y_m, self.keepout)
        dist = math.hypot(tx - me.x_m, ty - me.y_m)
        self._done = (dist < self.position_tolerance_m
                      and abs(wrap(self.heading_rad - me.theta_rad)) < self.heading_tolerance_rad
                      and math.hypot(me.vx_mps, me.vy_mps) < 0.1)
        cmd = self.nav.drive(state, me, tx, ty, self.heading_rad, self.limits,
                             self.avoid_ball_m, self.keepout)
        return RobotAction(cmd, dribble=self.dribble)


class TurnTo(Skill):
    """Turn in place to an absolute heading (position held where the skill started)."""

    def __init__(self, nav: Navigator, heading_rad: float,
                 tolerance_rad: float = math.radians(2.0)) -> None:
        super().__init__(nav)
        self.heading_rad = heading_rad
        self.tolerance_rad = tolerance_rad
        self._hold: tuple[float, float] | None = None

    def step(self, state: WorldState, me: RobotObservation) -> RobotAction:
        if self._hold is None:
            self._hold = (me.x_m, me.y_m)
        self._done = (abs(wrap(self.heading_rad - me.theta_rad)) < self.tolerance_rad
                      and abs(me.omega_rad_s) < 0.2)
        cmd = self.nav.drive(state, me, self._hold[0], self._hold[1], self.heading_rad)
        return RobotAction(cmd)


def _approach_still_ball(nav: Navigator, state: WorldState, me: RobotObservation,
                         ball: BallObservation, heading: float,
                         limits: MotionLimits | None = None) -> RobotAction:
    """Get a (nearly) still ball onto the front, facing ``heading``: first to a point
    0.2 m behind it on that line (around the ball), then straight in, dribbler on."""
    ux, uy = math.cos(heading), math.sin(heading)
    dx, dy = me.x_m - ball.x_m, me.y_m - ball.y_m
    behind = dx * ux + dy * uy          # < 0: behind the ball (the good side)
    lateral = abs(-dx * uy + dy * ux)
    aligned = abs(wrap(heading - me.theta_rad)) < 0.2
    if behind < -0.04 and lateral < 0.03 + 0.15 * (-behind) and aligned:
        hold = nav.shape.hold_distance_m
        tx = ball.x_m - ux * (hold - 0.01)
        ty = ball.y_m - uy * (hold - 0.01)
        cmd = nav.drive(state, me, tx, ty, heading, _CLOSE_LIMITS)
    else:
        tx, ty = ball.x_m - ux * 0.22, ball.y_m - uy * 0.22
        avoid = 0.16 if math.hypot(dx, dy) > 0.12 else 0.0
        cmd = nav.drive(state, me, tx, ty, heading, limits, avoid_ball_m=avoid)
    return RobotAction(cmd, dribble=math.hypot(dx, dy) < 0.4)


class Intercept(Skill):
    """Get the ball: a moving ball at the earliest point of its path the robot can reach
    in time, facing it with the dribbler on; a still ball from the robot's side.

    For samples ``t_k`` along the rolling path ``p(t)`` (module docstring) the robot
    centre must be at ``p(t_k) + û·0.0765`` (ball at the front, robot facing −û);
    the first ``t_k`` whose bang-bang travel time (+ ``margin_s``) is ≤ ``t_k``
    is the target — unless the robot is already ahead of the ball near its line
    and can reach the nearest point of the line in time: then that point (the
    least motion). ``done`` once the ball has been at the front for 3 frames.
    """

    def __init__(self, nav: Navigator, limits: MotionLimits | None = None,
                 margin_s: float = 0.3) -> None:
        super().__init__(nav)
        self.limits = limits if limits is not None else MotionLimits()
        self.margin_s = margin_s
        self._held = 0
        self.target: tuple[float, float] | None = None

    def step(self, state: WorldState, me: RobotObservation) -> RobotAction:
        ball = state.ball
        if ball is None:
            return RobotAction(self.nav.stop(me))
        shape = self.nav.shape
        self._held = self._held + 1 if ball_at_front(me, ball, shape) else 0
        self._done = self._held >= 3
        speed = math.hypot(ball.vx_mps, ball.vy_mps)
        if speed < 0.3 or self._held:
            heading = math.atan2(ball.y_m - me.y_m, ball.x_m - me.x_m)
            if self._held:
                heading = me.theta_rad if speed < 0.3 else math.atan2(-ball.vy_mps,
                                                                      -ball.vx_mps)
            return _approach_still_ball(self.nav, state, me, ball, heading, self.limits)
        ux, uy = ball.vx_mps / speed, ball.vy_mps / speed
        x0, y0, vx0, vy0 = self.nav.now_state(me)
        lim = self.limits
        hold = shape.hold_distance_m
        t_stop = speed / ROLL_DECEL_MPS2
        reach = speed * t_stop - 0.5 * ROLL_DECEL_MPS2 * t_stop * t_stop
        target = None
        # Already near the line ahead of the ball: the nearest point of the line, if the
        # robot gets there before the ball (least motion, most time to settle).
        along = (x0 - ball.x_m) * ux + (y0 - ball.y_m) * uy - hold
        if 0.0 < along < reach:
            t_ball = (speed - math.sqrt(max(0.0, speed * speed
                                            - 2.0 * ROLL_DECEL_MPS2 * along))) / ROLL_DECEL_MPS2
            rx = ball.x_m + ux * (along + hold)
            ry = ball.y_m + uy * (along + hold)
            need = quick_travel_time(x0, y0, vx0, vy0, rx, ry, lim.a_max_mps2, lim.v_max_mps)
            if need + min(self.margin_s, 0.5 * need) <= t_ball:
                target = (rx, ry)
        def slack(t: float) -> tuple[float, float, float]:
            """(time to spare, robot target x, y) for meeting the ball at time t."""
            bx, by = rolling_ball_position(ball, t)
            rx, ry = bx + ux * hold, by + uy * hold
            need = quick_travel_time(x0, y0, vx0, vy0, rx, ry, lim.a_max_mps2, lim.v_max_mps)
            return t - need - self.margin_s, rx, ry

        if target is None:
            # Coarse scan (0.1 s, then 0.25 s steps, up to 5 s), then two bisections.
            t_prev, t = 0.0, 0.0
            t_end = min(t_stop, 5.0)
            while t <= t_end:
                sl, rx, ry = slack(t)
                if sl >= 0.0:
                    lo, hi = t_prev, t
                    for _ in range(2):
                        mid = 0.5 * (lo + hi)
                        sm, mx, my = slack(mid)
                        if sm >= 0.0:
                            hi, rx, ry = mid, mx, my
                        else:
                            lo = mid
                    target = (rx, ry)
                    break
                t_prev = t
                t += 0.1 if t < 1.0 else 0.25
        if target is None:
            bx, by = rolling_ball_position(ball, t_stop)
            target = (bx + ux * hold, by + uy * hold)
        self.target = target
        heading = math.atan2(-uy, -ux)
        cmd = self.nav.drive(state, me, target[0], target[1], heading, lim)
        return RobotAction(cmd, dribble=True)


class Dribble(Skill):
    """Carry the ball to a point with the dribbler on, slowly (1.2 m/s², 0.8 m/s).

    The robot keeps the heading from the ball to the point it had when it
    started carrying (turning with the ball loses it). Without the ball at the
    front it fetches it first. ``done`` when the ball is within ``tolerance_m``.
    """

    def __init__(self, nav: Navigator, x_m: float, y_m: float,
                 tolerance_m: float = 0.08) -> None:
        super().__init__(nav)
        self.x_m, self.y_m = x_m, y_m
        self.tolerance_m = tolerance_m
        self._heading: float | None = None

    def step(self, state: WorldState, me: RobotObservation) -> RobotAction:
        ball = state.ball
        if ball is None:
            return RobotAction(self.nav.stop(me), dribble=True)
        self._done = math.hypot(ball.x_m - self.x_m, ball.y_m - self.y_m) < self.tolerance_m
        if not ball_at_front(me, ball, self.nav.shape, slack_m=0.02):
            self._heading = None
            heading = math.atan2(self.y_m - ball.y_m, self.x_m - ball.x_m)
            return _approach_still_ball(self.nav, state, me, ball, heading)
        if self._heading is None:
            self._heading = math.atan2(self.y_m - ball.y_m, self.x_m - ball.x_m)
        h = self._heading
        hold = self.nav.shape.hold_distance_m
        tx = self.x_m - math.cos(h) * hold
        ty = self.y_m - math.sin(h) * hold
        if self._done:
            return RobotAction(self.nav.stop(me, h), dribble=True)
        cmd = self.nav.drive(state, me, tx, ty, h, _DRIBBLE_LIMITS, avoid=True)
        return RobotAction(cmd, dribble=True)


class KickTo(Skill):
    """Kick the ball to a point: behind the ball on the line to the target, facing it
    (commanded heading ``atan2(target − ball)``), then in with the kicker armed.

    ``kick_target_xy`` is set while armed; the armed speed is ``speed_mps``
    less the robot's own approach speed (the ball leaves at the robot's
    velocity plus the kick). The kicker fires along the robot's
    actual heading, so the heading estimator decides the shot. ``done`` once
    the ball leaves at > 1 m/s roughly towards the target. A ball rolling
    faster than 0.5 m/s is aimed at where it will be in 0.3 s.
    """

    def __init__(self, nav: Navigator, x_m: float, y_m: float, speed_mps: float,
                 limits: MotionLimits | None = None) -> None:
        super().__init__(nav)
        self.x_m, self.y_m = x_m, y_m
        self.speed_mps = min(speed_mps, MAX_KICK_MPS)
        self.limits = limits
        self.kicked = False
        self.armed = False

    def retarget(self, x_m: float, y_m: float, speed_mps: float | None = None) -> None:
        """Aim somewhere else (before the kick)."""
        self.x_m, self.y_m = x_m, y_m
        if speed_mps is not None:
            self.speed_mps = min(speed_mps, MAX_KICK_MPS)

    def step(self, state: WorldState, me: RobotObservation) -> RobotAction:
        ball = state.ball
        if ball is None:
            return RobotAction(self.nav.stop(me))
        speed = math.hypot(ball.vx_mps, ball.vy_mps)
        bx, by = ball.x_m, ball.y_m
        if self.armed and speed > 1.0:
            h = math.atan2(self.y_m - by, self.x_m - bx)
            if abs(wrap(math.atan2(ball.vy_mps, ball.vx_mps) - h)) < 0.5:
                self.kicked = True
        if self.kicked:
            self._done = True
            return RobotAction(self.nav.stop(me))
        if speed > 0.5:
            bx, by = rolling_ball_position(ball, 0.3)
            ball = BallObservation(bx, by, ball.vx_mps, ball.vy_mps)
        heading = math.atan2(self.y_m - by, self.x_m - bx)
        action = _approach_still_ball(self.nav, state, me, ball, heading, self.limits)
        ux, uy = math.cos(heading), math.sin(heading)
        dx, dy = me.x_m - bx, me.y_m - by
        close = dx * ux + dy * uy < -0.03 and abs(-dx * uy + dy * ux) < 0.03
        aligned = abs(wrap(heading - me.theta_rad)) < math.radians(6.0)
        self.armed = close and aligned and math.hypot(dx, dy) < 0.2
        if self.armed:
            # The ball leaves at the robot's velocity plus the kick: subtract the approach.
            _, _, vx, vy = self.nav.now_state(me)
            kick = max(0.5, self.speed_mps - max(0.0, vx * ux + vy * uy))
            return RobotAction(action.command, kick_speed_mps=kick, dribble=False,
                               kick_target_xy=(self.x_m, self.y_m))
        return RobotAction(action.command, dribble=False)


class Pass(Skill):
    """Pass to a teammate: lead the receiver by its velocity over the ball's travel time,
    kick so the ball arrives at ``arrive_speed_mps`` (:func:`kick_speed_for`)."""

    def __init__(self, nav: Navigator, receiver_id: int, arrive_speed_mps: float = 1.8,
                 target_xy: tuple[float, float] | None = None) -> None:
        super().__init__(nav)
        self.receiver_id = receiver_id
        self.arrive_speed_mps = arrive_speed_mps
        self.target_xy = target_xy
        self._kick: KickTo | None = None

    @property
    def kicked(self) -> bool:
        """True once the ball has left."""
        return self._kick is not None and self._kick.kicked

    def step(self, state: WorldState, me: RobotObservation) -> RobotAction:
        ball = state.ball
        mate = state.robot(me.team, self.receiver_id)
        if ball is None or (mate is None and self.target_xy is None):
            return RobotAction(self.nav.stop(me))
        if self.target_xy is not None:
            tx, ty = self.target_xy
        else:
            assert mate is not None
            tx, ty = mate.x_m, mate.y_m
            for _ in range(2):  # lead: where the receiver will be when the ball arrives
                d = math.hypot(tx - ball.x_m, ty - ball.y_m)
                v0 = kick_speed_for(d, self.arrive_speed_mps)
                t = 2.0 * d / (v0 * 5.0 / 7.0 + self.arrive_speed_mps)
                tx = mate.x_m + mate.vx_mps * min(t, 1.0)
                ty = mate.y_m + mate.vy_mps * min(t, 1.0)
        d = math.hypot(tx - ball.x_m, ty - ball.y_m)
        speed = kick_speed_for(max(d - self.nav.shape.hold_distance_m, 0.1),
                               self.arrive_speed_mps)
        if self._kick is None:
            self._kick = KickTo(self.nav, tx, ty, speed)
        elif not self._kick.armed:
            self._kick.retarget(tx, ty, speed)
        action = self._kick.step(state, me)
        self._done = self._kick.done
        return action


class Receive(Skill):
    """Receive a pass: stand on the ball's line nearest the receiving spot, face the
    ball, dribbler on. ``done`` when the ball is at the front and slow (3 frames).

    Args:
        nav: navigator.
        x_m, y_m: where to receive (default: where the robot is at the first step).
    """

    def __init__(self, nav: Navigator, x_m: float | None = None,
                 y_m: float | None = None) -> None:
        super().__init__(nav)
        self._spot = (x_m, y_m) if x_m is not None and y_m is not None else None
        self._held = 0

    def step(self, state: WorldState, me: RobotObservation) -> RobotAction:
        if self._spot is None:
            self._spot = (me.x_m, me.y_m)
        ball = state.ball
        if ball is None:
            return RobotAction(self.nav.stop(me), dribble=True)
        sx, sy = self._spot
        speed = math.hypot(ball.vx_mps, ball.vy_mps)
        at_front = ball_at_front(me, ball, self.nav.shape)
        self._held = self._held + 1 if at_front and speed < 1.0 else 0
        self._done = self._held >= 3
        if at_front:
            return RobotAction(self.nav.stop(me, me.theta_rad), dribble=True)
        if speed > 0.3:
            ux, uy = ball.vx_mps / speed, ball.vy_mps / speed
            along = (sx - ball.x_m) * ux + (sy - ball.y_m) * uy
            if along > 0.0:
                qx, qy = ball.x_m + ux * along, ball.y_m + uy * along
                heading = math.atan2(-uy, -ux)
                cmd = self.nav.drive(state, me, qx, qy, heading)
                return RobotAction(cmd, dribble=True)
        heading = math.atan2(ball.y_m - sy, ball.x_m - sx)
        return RobotAction(self.nav.drive(state, me, sx, sy, heading), dribble=True)


__all__ = [
    "MAX_KICK_MPS",
    "ROLL_DECEL_MPS2",
    "SLIDE_DECEL_MPS2",
    "Dribble",
    "GoTo",
    "Intercept",
    "KickTo",
    "Pass",
    "Receive",
    "Skill",
    "TurnTo",
    "ball_at_front",
    "ball_speed_after",
    "kick_speed_for",
    "rolling_ball_position",
]
