"""Navigation: drive one robot to a target along a collision-free bang-bang trajectory.

Per frame, for one robot (:meth:`Navigator.drive`):

1. **Where am I now.** Vision is ``L`` frames old (latency). The robot has
   since moved with the velocities we commanded in those frames, so

       p_now = p_obs + T_f · Σ_{k=1..L} v_cmd[−k],     v_now = v_cmd[−1]

   (``T_f`` the frame period; ``p_now = p_obs`` without latency, as from the
   camera world model). The commanded velocity is a better start for the
   plan than the measured one, which lags by the latency plus the velocity
   filter; when they differ by more than ``velocity_trust_mps`` (the robot was
   pushed or blocked) the measured velocity is used.
2. **Where may I go.** The target is kept inside the field, out of the defense
   areas (the keeper's own one allowed) grown by the robot radius and a
   margin, and out of a keep-out circle around the ball (STOP, free kicks);
   where the circle reaches beyond the field or into an area (a ball at a
   corner) it is the nearest allowed point of the circle
   (:meth:`Navigator.legal_target`, :mod:`strategy.legality`).
3. **Straight trajectory.** The synchronised 2-D bang-bang trajectory
   ``p(t)`` (:mod:`strategy.trajectory`) is checked against every obstacle,
   robots moving at constant velocity ``o(t) = o_now + v_o·t``, at
   ``t_k = k·Δt`` up to ``horizon_s``: a collision is
   ``|p(t_k) − o(t_k)| < r_o`` with ``r_o`` the sum of the two radii plus
   ``clearance_m``; static regions (defense areas, the ball's circle) the same
   way. Obstacles far from the straight segment (further than
   ``r_o + |v_o|·T + |v_now|²/(2a)``) are skipped without sampling.
4. **Sub-destinations.** If the straight trajectory collides, candidates
   ``s`` are tried (the last frame's choice first, then points beside the
   first obstacle hit, left and right of the path at two distances, then
   seeded random points around the robot); a candidate is acceptable when
   leg 1 (to ``s``) is collision-free and leg 2 (``s`` → target, from rest,
   obstacles predicted ``T₁`` later) is; its cost is ``T₁ + T₂``. The cheapest
   acceptable one is driven to; if none is, the candidate whose first
   collision comes latest. Each frame the straight path is checked again
   first, so the robot turns to the target as soon as it is clear.
5. **Command.** The trajectory's velocity one frame ahead of now, turned into the
   robot frame with the heading it will have (observed heading advanced by
   the observed yaw rate over the latency),
   ``v_right = vx·sin θ − vy·cos θ``, ``v_fwd = vx·cos θ + vy·sin θ``
   (:func:`strategy.types.world_to_robot_velocity`); the heading target is
   absolute and goes to the robot unchanged. Unless driving straight
   (``avoid=False``), the velocity towards a robot that covers the target
   (ignored by the plan, step 3: a ball on its dribbler) is first capped so
   that it brakes to ``contact_speed_mps`` relative to it by contact.
6. **Following.** Planning (steps 3–4) runs at most every ``replan_frames``
   frames: in between, the last plan is followed (its velocity at the
   elapsed time plus one frame) as long as the target and settings are the
   same and the robot is within ``deviation_m`` of where the plan puts it;
   any change or deviation re-plans at once.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from robot_ctrl import MotionCommand, wrap
from strategy.legality import Box, defense_boxes, legal_point
from strategy.trajectory import BangBang2D
from strategy.types import (
    RobotObservation,
    RobotShape,
    WorldState,
    attack_sign,
    world_to_robot_velocity,
)
from vision.field import Field

FRAME_S = 1.0 / 60.0
"""Default strategy step, s (one command per camera frame at 60 Hz):
:attr:`NavConfig.frame_period_s` unless the team is configured otherwise."""


@dataclass(frozen=True, slots=True)
class MotionLimits:
    """Limits a trajectory is planned with (the robot's own slew limit is 3 m/s²).

    Attributes:
        a_max_mps2: acceleration norm, m/s².
        v_max_mps: speed, m/s.
    """

    a_max_mps2: float = 2.5
    v_max_mps: float = 2.5


@dataclass(frozen=True, slots=True)
class NavConfig:
    """Settings of :class:`Navigator` (SI units).

    Attributes:
        shape: the team's own robot (its radius is every robot's: SSL ≤ 0.09 m).
        frame_period_s: one strategy step, s (a command per step).
        clearance_m: gap kept between two robots' hulls.
        horizon_s: how far ahead trajectories are checked.
        check_dt_s: sampling step of the collision check.
        defense_margin_m: extra margin around a forbidden defense area (beyond
            the robot radius).
        field_margin_m: targets are kept this far inside the field lines (may
            be negative: beyond them).
        latency_s: vision delay the position is advanced by.
        velocity_trust_mps: largest |v_cmd − v_obs| for which the commanded
            velocity starts the plan.
        candidates: random sub-destination candidates per search.
        finish_gain_per_s: proportional gain on the remaining distance in the
            last centimetres (keeps the end of a move from chattering on noise).
        replan_frames: a plan is followed for at most this many frames.
        retarget_m: a target that moved further than this forces a new plan.
        deviation_m: a robot further than this from where its plan puts it
            forces a new plan.
        contact_speed_mps: largest speed towards another robot at contact (SSL
            crash rule: 1.5 m/s relative), m/s.
        contact_decel_mps2: deceleration the approach to another robot is capped
            with, m/s² (below the planning limit: the robot follows its commands
            with the latency and its slew limiter).
    """

    shape: RobotShape = field(default_factory=RobotShape)
    frame_period_s: float = FRAME_S
    clearance_m: float = 0.04
    horizon_s: float = 1.5
    check_dt_s: float = 0.1
    defense_margin_m: float = 0.05
    field_margin_m: float = 0.0
    latency_s: float = 2.0 * FRAME_S
    velocity_trust_mps: float = 0.6
    candidates: int = 6
    finish_gain_per_s: float = 3.0
    replan_frames: int = 6
    retarget_m: float = 0.02
    deviation_m: float = 0.03
    contact_speed_mps: float = 1.0
    contact_decel_mps2: float = 1.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.frame_period_s) and self.frame_period_s > 0.0):
            raise ValueError(f"frame_period_s: must be > 0, got {self.frame_period_s!r}")

    @property
    def robot_radius_m(self) -> float:
        """Radius of every robot, m (``shape.radius_m``)."""
        return self.shape.radius_m


# An obstacle: (x, y, vx, vy, radius) — a disc moving at constant velocity.
Obstacle = tuple[float, float, float, float, float]


class Navigator:
    """One robot's motion planner (state: commands sent, the current sub-destination).

    Args:
        field: the field (sizes, defense areas).
        team: the robot's team ("blue"/"yellow").
        is_keeper: may enter its own defense area.
        config: planner settings.
        rng: seeds the random sub-destination candidates (default: seed 0).
    """

    def __init__(self, field: Field, team: str, is_keeper: bool = False,
                 config: NavConfig | None = None, rng: np.random.Generator | None = None) -> None:
        self.field = field
        self.team = team
        self.is_keeper = is_keeper
        self.config = c = config if config is not None else NavConfig()
        rng = rng if rng is not None else np.random.default_rng(0)
        # Pre-drawn candidate offsets (unit disc samples), reused cyclically: no per-frame numpy.
        pts = rng.uniform(-1.0, 1.0, size=(64, 2)).tolist()
        self._random = [(x, y) for x, y in pts]
        self._random_index = 0
        self._frame_s = c.frame_period_s
        self._latency_frames = max(0, round(c.latency_s / self._frame_s))
        self._history: deque[tuple[float, float]] = deque(maxlen=max(1, self._latency_frames))
        self.subdestination: tuple[float, float] | None = None
        self._frame = 0
        self._tick = 0
        self._follow: tuple | None = None
        self._boxes_cache: tuple | None = None
        self.last_trajectory: BangBang2D | None = None
        self.blocked = False
        self._hl = field.half_length_m
        self._hw = field.half_width_m
        self._sign = attack_sign(team)

    @property
    def shape(self) -> RobotShape:
        """The robot's body (from the configuration), for the skills that drive it."""
        return self.config.shape

    # ------------------------------------------------------------ state

    def reset(self) -> None:
        """Forget the command history and the sub-destination."""
        self._history.clear()
        self.subdestination = None
        self.last_trajectory = None
        self._follow = None

    def now_state(self, me: RobotObservation) -> tuple[float, float, float, float]:
        """(x, y, vx, vy) of the robot now: the observation advanced over the latency
        with the commanded velocities (module docstring, step 1)."""
        h = self._history
        if not h:
            lat = self.config.latency_s
            return me.x_m + me.vx_mps * lat, me.y_m + me.vy_mps * lat, me.vx_mps, me.vy_mps
        sx = sy = 0.0
        for vx, vy in h:
            sx += vx
            sy += vy
        vx0, vy0 = h[-1]
        if math.hypot(vx0 - me.vx_mps, vy0 - me.vy_mps) > self.config.velocity_trust_mps:
            lat = self.config.latency_s
            return me.x_m + me.vx_mps * lat, me.y_m + me.vy_mps * lat, me.vx_mps, me.vy_mps
        if self._latency_frames == 0:
            # No latency: the observation is now (the one command kept gives v_now only).
            return me.x_m, me.y_m, vx0, vy0
        frame_s = self._frame_s
        return me.x_m + sx * frame_s, me.y_m + sy * frame_s, vx0, vy0

    # ------------------------------------------------------------ legality

    def _defense_boxes(self) -> list[Box]:
        """Forbidden defense areas (:func:`strategy.legality.defense_boxes`), grown by
        radius + margin (computed once per field, side, role and configuration)."""
        key = (self.is_keeper, self.config)
        cached = self._boxes_cache
        if cached is not None and cached[0] == key:
            return cached[1]
        c = self.config
        boxes = defense_boxes(self.field, self.team, self.is_keeper,
                              c.robot_radius_m + c.defense_margin_m)
        self._boxes_cache = (key, boxes)
        return boxes

    def legal_target(self, x: float, y: float, keepout: tuple[float, float, float] | None = None
                     ) -> tuple[float, float]:
        """The nearest allowed point to (x, y): inside the field (``field_margin_m``
        inside the lines), out of forbidden defense areas, outside the ``keepout``
        circle (cx, cy, r), m (:func:`strategy.legality.legal_point`)."""
        c = self.config
        return legal_point(x, y, self._hl - c.field_margin_m, self._hw - c.field_margin_m,
                           self._defense_boxes(), keepout, self._sign)

    # ------------------------------------------------------------ collision check

    def _obstacles(self, state: WorldState, me: RobotObservation, ball_radius_m: float
                   ) -> list[Obstacle]:
        c = self.config
        lat = c.latency_s
        r = 2.0 * c.robot_radius_m + c.clearance_m
        obs: list[Obstacle] = []
        for o in state.robots:
            if o.robot_id == me.robot_id and o.team == me.team:
                continue
            obs.append((o.x_m + o.vx_mps * lat, o.y_m + o.vy_mps * lat, o.vx_mps, o.vy_mps, r))
        b = state.ball
        if ball_radius_m > 0.0 and b is not None:
            obs.append((b.x_m, b.y_m, 0.0, 0.0, ball_radius_m))
        return obs

    def _relevant(self, x0: float, y0: float, v0: float, xt: float, yt: float,
                  horizon: float, obstacles: list[Obstacle], a_max: float) -> list[Obstacle]:
        """Obstacles that can come near the straight segment within the horizon."""
        dx, dy = xt - x0, yt - y0
        seg2 = dx * dx + dy * dy
        bulge = v0 * v0 / (2.0 * a_max)
        out = []
        for o in obstacles:
            ox, oy, vx, vy, r = o
            if seg2 > 1e-12:
                t = ((ox - x0) * dx + (oy - y0) * dy) / seg2
                t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
                px, py = x0 + t * dx, y0 + t * dy
            else:
                px, py = x0, y0
            reach = r + math.hypot(vx, vy) * horizon + bulge
            if math.hypot(ox - px, oy - py) < reach:
                out.append(o)
        return out

    def _first_hit(self, traj: BangBang2D, obstacles: list[Obstacle], boxes: list[Box],
                   t_offset: float, dt: float, horizon: float, target: tuple[float, float],
                   ignore_at_target: bool = True) -> tuple[float, Obstacle | None] | None:
        """(time, obstacle) of the first collision of ``traj`` (None: free).

        An obstacle that already overlaps the start only forbids getting closer
        (the robot must be able to leave); one that covers the target is
        ignored when ``ignore_at_target`` (the robot cannot do better than
        approach a blocked target). A box hit returns obstacle None.
        """
        total = min(traj.total_time_s, horizon)
        n = max(1, math.ceil(total / dt))
        xs, ys = traj.positions(dt, n)
        x0, y0 = traj.position(0.0)
        tx, ty = target
        active = []
        for o in obstacles:
            ox, oy, vx, vy, r = o
            ox += vx * t_offset
            oy += vy * t_offset
            if ignore_at_target and math.hypot(tx - ox, ty - oy) < r:
                continue
            d0 = math.hypot(x0 - ox, y0 - oy)
            if d0 < r:
                # Already too close: only forbid getting closer still (so it can leave).
                r = d0 - 0.005
                if r <= 0.0:
                    continue
            active.append((ox, oy, vx, vy, r * r, o))
        # Boxes that the trajectory's bounding box (start, target, braking bulge) can touch.
        vx0, vy0 = traj.velocity(0.0)
        bulge = (vx0 * vx0 + vy0 * vy0) / 2.0 + 0.05  # a ≥ 1 m/s²
        lo_x, hi_x = min(x0, tx) - bulge, max(x0, tx) + bulge
        lo_y, hi_y = min(y0, ty) - bulge, max(y0, ty) + bulge
        act_boxes = [b for b in boxes if not (b[0] < x0 < b[1] and b[2] < y0 < b[3])
                     and not (b[0] < tx < b[1] and b[2] < ty < b[3])
                     and b[0] < hi_x and b[1] > lo_x and b[2] < hi_y and b[3] > lo_y]
        if not active and not act_boxes:
            return None
        for k in range(n):
            t = (k + 1) * dt
            px, py = xs[k], ys[k]
            for ox, oy, vx, vy, r2, o in active:
                ex = px - ox - vx * t
                ey = py - oy - vy * t
                if ex * ex + ey * ey < r2:
                    return t, o
            for bx0, bx1, by0, by1 in act_boxes:
                if bx0 < px < bx1 and by0 < py < by1:
                    return t, None
        return None

    def _leg_if_free(self, x0: float, y0: float, vx0: float, vy0: float,
                     sub: tuple[float, float], xt: float, yt: float, limits: MotionLimits,
                     obstacles: list[Obstacle], boxes: list[Box]
                     ) -> tuple[float, BangBang2D] | None:
        """(cost, leg 1) of the two-leg path via ``sub``: cost ``T₁ + T₂`` (+1 s when leg 2
        collides); when leg 1 itself collides, ``(−t_hit, leg 1)`` (a negative cost marks
        a fallback: later hits are better)."""
        c = self.config
        a, vmax = limits.a_max_mps2, limits.v_max_mps
        sx, sy = sub
        leg1 = BangBang2D(x0, y0, vx0, vy0, sx, sy, a, vmax)
        t1 = leg1.total_time_s
        v0 = math.hypot(vx0, vy0)
        rel1 = self._relevant(x0, y0, v0, sx, sy, min(t1, c.horizon_s), obstacles, a)
        h1 = self._first_hit(leg1, rel1, boxes, 0.0, c.check_dt_s, c.horizon_s, (sx, sy),
                             ignore_at_target=False)
        if h1 is not None:
            return -h1[0], leg1
        leg2 = BangBang2D(sx, sy, 0.0, 0.0, xt, yt, a, vmax)
        h2_horizon = max(0.0, c.horizon_s - t1) + 0.5
        rel2 = self._relevant(sx, sy, 0.0, xt, yt, h2_horizon + t1, obstacles, a)
        h2 = self._first_hit(leg2, rel2, boxes, t1, 2.0 * c.check_dt_s, h2_horizon, (xt, yt))
        cost = t1 + leg2.total_time_s + (1.0 if h2 is not None else 0.0)
        if self.subdestination is not None and sub == self.subdestination:
            cost -= 0.15  # hysteresis: keep last frame's choice unless clearly worse
        return cost, leg1

    @staticmethod
    def _point_free(x: float, y: float, obstacles: list[Obstacle],
                    boxes: list[Box]) -> bool:
        """True when (x, y) is outside every obstacle (now) and every box."""
        for ox, oy, _, _, r in obstacles:
            if math.hypot(x - ox, y - oy) < r:
                return False
        return all(not (x0 < x < x1 and y0 < y < y1) for x0, x1, y0, y1 in boxes)

    # ------------------------------------------------------------ the plan

    def plan(self, x0: float, y0: float, vx0: float, vy0: float, xt: float, yt: float,
             limits: MotionLimits, obstacles: list[Obstacle],
             boxes: list[Box]) -> BangBang2D:
        """The trajectory to follow now (module docstring, steps 3–4)."""
        c = self.config
        a, vmax = limits.a_max_mps2, limits.v_max_mps
        direct = BangBang2D(x0, y0, vx0, vy0, xt, yt, a, vmax)
        v0 = math.hypot(vx0, vy0)
        horizon = min(direct.total_time_s, c.horizon_s)
        relevant = self._relevant(x0, y0, v0, xt, yt, horizon, obstacles, a)
        hit = self._first_hit(direct, relevant, boxes, 0.0, c.check_dt_s, c.horizon_s,
                              (xt, yt))
        if hit is None:
            self.subdestination = None
            self.blocked = False
            return direct
        self.blocked = True
        self._frame += 1
        previous = self.subdestination
        if previous is not None:
            leg = self._leg_if_free(x0, y0, vx0, vy0, previous, xt, yt, limits, obstacles,
                                    boxes)
            if leg[0] >= 0.0:
                return leg[1]
            if self._frame % 2:
                # Search every other frame only; in between keep heading for the old one.
                return BangBang2D(x0, y0, vx0, vy0, previous[0], previous[1], a, vmax)
        candidates: list[tuple[float, float]] = []
        t_hit, ob = hit
        dx, dy = xt - x0, yt - y0
        d = math.hypot(dx, dy) or 1.0
        ux, uy = dx / d, dy / d
        if ob is not None:
            ox, oy, ovx, ovy, r = ob
            cx, cy = ox + ovx * t_hit, oy + ovy * t_hit
            for side in (1.0, -1.0):
                for extra in (0.12, 0.4):
                    s = side * (r + extra)
                    candidates.append((cx - uy * s, cy + ux * s))
        else:
            for side in (1.0, -1.0):
                for dist in (0.6, 1.2):
                    candidates.append((x0 + 0.5 * dx - uy * side * dist,
                                       y0 + 0.5 * dy + ux * side * dist))
        rnd = self._random
        for _ in range(c.candidates):
            rx, ry = rnd[self._random_index]
            self._random_index = (self._random_index + 1) % len(rnd)
            candidates.append((x0 + 1.5 * rx, y0 + 1.5 * ry))
        best: tuple[float, float, float, BangBang2D] | None = None  # cost, sx, sy, leg 1
        fallback: tuple[float, float, float, BangBang2D] | None = None  # -t_hit, ...
        for sx, sy in candidates:
            sx, sy = self.legal_target(sx, sy)
            if not self._point_free(sx, sy, obstacles, boxes):
                continue
            leg = self._leg_if_free(x0, y0, vx0, vy0, (sx, sy), xt, yt, limits, obstacles,
                                    boxes)
            if leg[0] < 0.0:
                if fallback is None or leg[0] < fallback[0]:
                    fallback = (leg[0], sx, sy, leg[1])
                continue
            if best is None or leg[0] < best[0]:
                best = (leg[0], sx, sy, leg[1])
        if best is not None:
            self.subdestination = (best[1], best[2])
            return best[3]
        if fallback is not None and -fallback[0] > t_hit:
            self.subdestination = (fallback[1], fallback[2])
            return fallback[3]
        self.subdestination = None
        if t_hit < 0.4:
            # Nothing free and a collision soon: brake where we are.
            return BangBang2D(x0, y0, vx0, vy0, x0, y0, a, vmax)
        return direct

    def drive(self, state: WorldState, me: RobotObservation, x_m: float, y_m: float,
              heading_rad: float, limits: MotionLimits | None = None, avoid_ball_m: float = 0.0,
              keepout: tuple[float, float, float] | None = None, avoid: bool = True
              ) -> MotionCommand:
        """The command that takes ``me`` towards (x_m, y_m) facing ``heading_rad``.

        Args:
            state: the frame's observation (other robots are obstacles).
            me: this robot's observation.
            x_m, y_m: target position (made legal first), m.
            heading_rad: absolute world heading to hold, rad.
            limits: planning limits (default :class:`MotionLimits`).
            avoid_ball_m: > 0 treats the ball as a disc obstacle of this radius
                (ball centre to robot centre), m.
            keepout: (cx, cy, r) circle the target must be outside of and the path
                may not cross (STOP, opponents' free kicks), m.
            avoid: False drives straight (no obstacles; dribbling into a tackle).
        """
        c = self.config
        lim = limits if limits is not None else MotionLimits()
        x0, y0, vx0, vy0 = self.now_state(me)
        tx, ty = self.legal_target(x_m, y_m, keepout)
        ex, ey = tx - x0, ty - y0
        dist = math.hypot(ex, ey)
        self._tick += 1
        if dist < 0.02 and math.hypot(vx0, vy0) < 0.1:
            # At the target: hold it (no plan, nothing to avoid).
            self.subdestination = None
            self.blocked = False
            self._follow = None
            k = c.finish_gain_per_s
            return self.command(me, k * ex, k * ey, heading_rad)
        traj = self._followed(x0, y0, tx, ty, (lim, avoid_ball_m, keepout, avoid))
        if traj is None:
            if avoid:
                obstacles = self._obstacles(state, me, avoid_ball_m)
                if keepout is not None:
                    obstacles.append((keepout[0], keepout[1], 0.0, 0.0,
                                      keepout[2] - 0.02))
                boxes = self._defense_boxes()
            else:
                obstacles, boxes = [], []
            traj = self.plan(x0, y0, vx0, vy0, tx, ty, lim, obstacles, boxes)
            self._follow = (traj, self._tick, tx, ty, (lim, avoid_ball_m, keepout, avoid))
        self.last_trajectory = traj
        follow = self._follow
        assert follow is not None  # just planned, or kept by _followed
        elapsed = (self._tick - follow[1]) * self._frame_s
        vx, vy = traj.velocity(elapsed + self._frame_s)
        if self.subdestination is None and dist < 0.03 and math.hypot(vx0, vy0) < 0.2:
            # Last centimetres, slow: proportional, so noise does not make bang-bang chatter.
            k = c.finish_gain_per_s
            vx, vy = k * ex, k * ey
        speed = math.hypot(vx, vy)
        if speed > lim.v_max_mps:
            vx, vy = vx * lim.v_max_mps / speed, vy * lim.v_max_mps / speed
        if avoid:
            vx, vy = self._limit_closing(state, me, x0, y0, vx, vy, tx, ty)
        return self.command(me, vx, vy, heading_rad)

    def _limit_closing(self, state: WorldState, me: RobotObservation, x0: float, y0: float,
                       vx: float, vy: float, tx: float, ty: float) -> tuple[float, float]:
        """(vx, vy) with the speed towards each robot that covers the target (tx, ty)
        capped (module docstring, step 5). The plan ignores such a robot (a target
        inside it cannot be reached anyway: a ball on an opponent's dribbler), so it
        would be hit at full speed. With n the unit vector to it, g the gap between
        the hulls and v_o its velocity, ``v·n ≤ max(0, v_o·n + √(v_c² + 2·a_c·g))``,
        v_c = ``contact_speed_mps``, a_c = ``contact_decel_mps2``. A robot no faster
        than v_c is left alone (it cannot be the faster one of a crash)."""
        c = self.config
        vc2 = c.contact_speed_mps * c.contact_speed_mps
        v2 = vx * vx + vy * vy
        if v2 <= vc2:
            return vx, vy
        lat = c.latency_s
        hull = 2.0 * c.robot_radius_m
        cover = hull + c.clearance_m
        two_a = 2.0 * c.contact_decel_mps2
        reach = hull + (v2 - vc2) / two_a  # beyond it the cap cannot bind
        for o in state.robots:
            ox = o.x_m + o.vx_mps * lat
            oy = o.y_m + o.vy_mps * lat
            if abs(ox - tx) > cover or abs(oy - ty) > cover or (o.robot_id == me.robot_id
                                                                and o.team == me.team):
                continue
            if math.hypot(ox - tx, oy - ty) >= cover:
                continue
            dx, dy = ox - x0, oy - y0
            d = math.hypot(dx, dy)
            if d > reach or d < 1e-6:
                continue
            nx, ny = dx / d, dy / d
            allowed = max(0.0, o.vx_mps * nx + o.vy_mps * ny
                          + math.sqrt(vc2 + two_a * max(0.0, d - hull)))
            along = vx * nx + vy * ny
            if along > allowed:
                vx -= (along - allowed) * nx
                vy -= (along - allowed) * ny
        return vx, vy

    def _followed(self, x0: float, y0: float, tx: float, ty: float, key: tuple
                  ) -> BangBang2D | None:
        """The trajectory planned a few frames ago, if it still holds (module docstring,
        step 6): same target (± ``retarget_m``) and settings, the robot within
        ``deviation_m`` of where the plan puts it, fewer than ``replan_frames`` old."""
        f = self._follow
        if f is None:
            return None
        traj, tick0, ftx, fty, fkey = f
        c = self.config
        age = self._tick - tick0
        if age >= c.replan_frames or fkey != key:
            return None
        if math.hypot(tx - ftx, ty - fty) > c.retarget_m:
            return None
        px, py = traj.position(age * self._frame_s)
        if math.hypot(px - x0, py - y0) > c.deviation_m:
            return None
        return traj

    def command(self, me: RobotObservation, vx: float, vy: float,
                heading_rad: float) -> MotionCommand:
        """World velocity → robot-frame MotionCommand (remembered for step 1)."""
        self._history.append((vx, vy))
        omega = max(-4.0, min(4.0, me.omega_rad_s))
        theta = me.theta_rad + omega * (self.config.latency_s + 0.5 * self._frame_s)
        v_right, v_forward = world_to_robot_velocity(vx, vy, theta)
        return MotionCommand(v_right, v_forward, wrap(heading_rad))

    def stop(self, me: RobotObservation, heading_rad: float | None = None) -> MotionCommand:
        """Zero velocity, holding ``heading_rad`` (default: the observed heading)."""
        self.subdestination = None
        return self.command(me, 0.0, 0.0, me.theta_rad if heading_rad is None else heading_rad)


__all__ = ["FRAME_S", "MotionLimits", "NavConfig", "Navigator", "Obstacle"]
