"""Trajectories, navigation and skills, in a real sim2d World (Division B, fusion robots,
FastWorldModel, 60 Hz strategy via world.add_periodic(14, ...)). Numbers are simulator truth."""

import itertools
import math
import random

import numpy as np
import pytest

from sim2d import Field, World
from strategy.navigation import FRAME_S, NavConfig, Navigator
from strategy.skills import (
    HOLD_DISTANCE_M,
    GoTo,
    Intercept,
    KickTo,
    Pass,
    Receive,
    TurnTo,
    ball_speed_after,
    kick_speed_for,
)
from strategy.trajectory import (
    BangBang1D,
    BangBang2D,
    bang_bang_time_1d,
    quick_travel_time,
    travel_time,
)
from strategy.types import RobotObservation
from strategy.worldmodel import FastWorldModel

FIELD = Field.division_b()


class Harness:
    """Runs skills at 60 Hz on a world through the FastWorldModel; logs truth per frame."""

    def __init__(self, world: World, seed: int = 0) -> None:
        self.world = world
        self.wm = FastWorldModel(world.field, np.random.default_rng(seed))
        self.skills: dict[tuple[str, int], object] = {}
        self.log: list[tuple[float, dict, object]] = []
        world.add_periodic(14, self._frame)

    def _frame(self, world: World) -> None:
        state = self.wm.observe(world)
        for (team, rid), skill in self.skills.items():
            action = skill.step(state, state.robot(team, rid))
            world.command(team, rid, action.command)
            world.kick(team, rid, action.kick_speed_mps)
            world.dribble(team, rid, action.dribble)
        self.log.append((world.time_s, {k: world.robot_truth(*k) for k in self.skills},
                         world.ball_truth()))

    def run_until(self, condition, seconds: float) -> float | None:
        """Run frame by frame until ``condition()``; the time it first held, or None."""
        for _ in range(round(seconds * 60)):
            self.world.step(14)
            if condition():
                return self.world.time_s
        return None


def _robot_collisions(world: World) -> list:
    return [e for e in world.events if e.kind == "collision"
            and "/" in e.body_a and "/" in e.body_b]


# ------------------------------------------------------------------ trajectories


def test_bang_bang_1d_reaches_the_target_at_rest_within_limits():
    rng = random.Random(1)
    for _ in range(2000):
        x0, xt = rng.uniform(-3, 3), rng.uniform(-3, 3)
        v0, a, vm = rng.uniform(-4, 4), rng.uniform(0.5, 4), rng.uniform(0.5, 3)
        tr = BangBang1D(x0, v0, xt, a, vm)
        assert tr.total_time_s == pytest.approx(bang_bang_time_1d(xt - x0, v0, a, vm), abs=1e-12)
        assert tr.position(tr.total_time_s - 1e-9) == pytest.approx(xt, abs=1e-6)
        assert abs(tr.velocity(tr.total_time_s - 1e-9)) < 1e-6
        # after the first phase (which may start above v_max) the speed stays within v_max
        t = np.linspace(0, tr.total_time_s, 50)
        v = [abs(tr.velocity(x)) for x in t]
        assert max(v[len(v) // 2:]) <= max(vm, abs(v0)) + 1e-9


def test_rest_to_rest_time_is_the_textbook_one():
    # triangle: 2√(d/a); trapezoid: d/v + v/a
    assert bang_bang_time_1d(0.5, 0.0, 2.0, 3.0) == pytest.approx(2 * math.sqrt(0.25))
    assert bang_bang_time_1d(4.0, 0.0, 2.0, 2.0) == pytest.approx(4.0 / 2.0 + 2.0 / 2.0)
    # from rest the 2-D trajectory is the straight line at full limits
    assert travel_time(0, 0, 0, 0, 3.0, 4.0, 2.0, 2.0) == pytest.approx(5 / 2 + 1, rel=0.02)


def test_2d_axes_arrive_together():
    rng = random.Random(2)
    for _ in range(2000):
        x0, y0, xt, yt = (rng.uniform(-3, 3) for _ in range(4))
        vx, vy = rng.uniform(-2, 2), rng.uniform(-2, 2)
        t = BangBang2D(x0, y0, vx, vy, xt, yt, 2.5, 2.5)
        assert abs(t.x.total_time_s - t.y.total_time_s) <= max(0.01, 0.03 * t.total_time_s)
        px, py = t.position(t.total_time_s)
        assert (px, py) == pytest.approx((xt, yt), abs=1e-9)


def test_quick_travel_time_is_the_documented_estimate():
    # T ≈ T_1D(d, v∥) + v⊥/(2a): exact from rest, half the sideways braking time added.
    assert quick_travel_time(0, 0, 0, 0, 3.0, 4.0, 2.0, 2.0) == pytest.approx(
        travel_time(0, 0, 0, 0, 3.0, 4.0, 2.0, 2.0), rel=1e-3)
    t = quick_travel_time(0.0, 0.0, 1.0, 1.5, 2.0, 0.0, 2.5, 2.5)  # v∥ = 1.0, v⊥ = 1.5
    assert t == pytest.approx(bang_bang_time_1d(2.0, 1.0, 2.5, 2.5) + 1.5 / 2.5 / 2.0,
                              abs=1e-12)
    rng = random.Random(3)
    errors = []
    for _ in range(2000):
        x0, y0, xt, yt = (rng.uniform(-3, 3) for _ in range(4))
        vx, vy = rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5)
        errors.append(quick_travel_time(x0, y0, vx, vy, xt, yt, 2.5, 2.5)
                      - travel_time(x0, y0, vx, vy, xt, yt, 2.5, 2.5))
    assert sum(abs(e) for e in errors) / len(errors) < 0.15   # docstring: 0.12 s
    assert abs(sum(errors) / len(errors)) < 0.1               # docstring: 0.05 s early


def test_kick_speed_model_round_trips():
    for d in (0.5, 1.5, 3.0, 5.0):
        v0 = kick_speed_for(d, 1.8)
        assert ball_speed_after(d, v0) == pytest.approx(1.8, abs=0.02)


# ------------------------------------------------------------------ skills in the sim


def test_goto_reaches_the_pose_in_about_the_bang_bang_time():
    w = World(FIELD, seed=1, log=False)
    w.add_robot("blue", 1, -2.0, -1.0, 0.0)
    h = Harness(w)
    skill = GoTo(Navigator(FIELD, "blue"), 1.0, 0.5, math.pi / 2)
    h.skills[("blue", 1)] = skill

    def arrived() -> bool:
        p = w.robot_truth("blue", 1)
        return (math.hypot(p.x_m - 1.0, p.y_m - 0.5) < 0.03
                and abs(math.remainder(p.theta_rad - math.pi / 2, 2 * math.pi))
                < math.radians(2))

    t = h.run_until(arrived, 5.0)
    predicted = travel_time(-2.0, -1.0, 0.0, 0.0, 1.0, 0.5, 2.5, 2.5)  # 2.34 s
    assert t is not None
    assert predicted - 0.3 < t < predicted + 0.4
    h.run_until(lambda: skill.done, 2.0)
    assert skill.done
    w.run_for(0.5)
    p = w.robot_truth("blue", 1)
    assert math.hypot(p.x_m - 1.0, p.y_m - 0.5) < 0.01
    assert abs(math.degrees(math.remainder(p.theta_rad - math.pi / 2, 2 * math.pi))) < 2.0


def test_goto_drives_around_robots_without_touching_them():
    w = World(FIELD, seed=2, log=False)
    w.add_robot("blue", 1, -2.0, 0.0, 0.0)
    w.add_robot("yellow", 2, -0.5, 0.02, 0.0)
    w.add_robot("yellow", 3, 0.6, -0.3, 0.0)
    h = Harness(w)
    h.skills[("blue", 1)] = GoTo(Navigator(FIELD, "blue"), 1.5, 0.0, 0.0)
    t = h.run_until(lambda: math.hypot(w.robot_truth("blue", 1).x_m - 1.5,
                                       w.robot_truth("blue", 1).y_m) < 0.03, 6.0)
    assert t is not None and t < 4.5
    assert _robot_collisions(w) == []
    closest = min(math.hypot(d[("blue", 1)].x_m + 0.5, d[("blue", 1)].y_m - 0.02)
                  for _, d, _ in h.log)
    assert closest > 0.2  # > two radii (0.18 m): never touched


def _forbidden_boxes(field, team: str, keeper: bool, grow_m: float) -> list[tuple]:
    """Defense areas a robot of ``team`` may not enter, grown by ``grow_m``: (x0, x1, y0, y1)."""
    hl, d, hw = field.half_length_m, field.defense_area_depth_m, 0.5 * field.defense_area_width_m
    own = -1.0 if team == "blue" else 1.0
    out = []
    for side in (-1.0, 1.0):
        if side == own and keeper:
            continue
        x_in = side * (hl - d - grow_m)
        out.append((min(x_in, side * hl * 2), max(x_in, side * hl * 2), -hw - grow_m,
                    hw + grow_m))
    return out


@pytest.mark.parametrize("field_", [Field.division_b(), Field.division_a()])
def test_legal_target_near_walls_is_in_the_field_and_out_of_the_keepout_circle(field_):
    # Balls at the four corner spots (0.2 m from both lines) and along the touch lines
    # (on them and 0.2 m inside), keep-out radius 0.75 m (STOP): every target must end in
    # the field, outside the circle, outside forbidden boxes, and be the allowed point of
    # the circle nearest to the (clamped) wish, as a 0.1°-sampled circle says (± 1 mm).
    hl, hw, r = field_.half_length_m, field_.half_width_m, 0.75
    balls = [(sx * (hl - 0.2), sy * (hw - 0.2)) for sx in (-1, 1) for sy in (-1, 1)]
    balls += [(x, sy * y) for x in np.linspace(-hl + 0.2, hl - 0.2, 13) for sy in (-1, 1)
              for y in (hw, hw - 0.2)]
    phi = np.linspace(0.0, 2.0 * math.pi, 3600, endpoint=False)
    tol = 1e-9
    for team, keeper in (("blue", False), ("blue", True), ("yellow", False), ("yellow", True)):
        nav = Navigator(field_, team, is_keeper=keeper)
        g = nav.config.robot_radius_m + nav.config.defense_margin_m
        boxes = _forbidden_boxes(field_, team, keeper, g)
        for bx, by in balls:
            circle_x, circle_y = bx + r * np.cos(phi), by + r * np.sin(phi)
            ok = (np.abs(circle_x) <= hl) & (np.abs(circle_y) <= hw)
            for x0, x1, y0, y1 in boxes:
                ok &= ~((circle_x > x0) & (circle_x < x1) & (circle_y > y0) & (circle_y < y1))
            wishes = [(bx, by), (bx + 0.3, by), (bx - 0.3, by), (bx, by + 0.3), (bx, by - 0.3),
                      (bx + 0.5, by + 0.5), (bx - 0.5, by - 0.5), (bx + 1.0, by + 1.0),
                      (bx - 1.0, by - 1.0)]
            for wx, wy in wishes:
                x, y = nav.legal_target(wx, wy, (bx, by, r))
                assert abs(x) <= hl + tol and abs(y) <= hw + tol, (team, bx, by, wx, wy, x, y)
                assert math.hypot(x - bx, y - by) >= r - 1e-6, (team, bx, by, wx, wy, x, y)
                for x0, x1, y0, y1 in boxes:
                    assert not (x0 + tol < x < x1 - tol and y0 + tol < y < y1 - tol)
                qx, qy = nav.legal_target(wx, wy)  # the wish clamped, out of boxes
                if 1e-3 < math.hypot(qx - bx, qy - by) < r:
                    best = np.min(np.hypot(circle_x[ok] - qx, circle_y[ok] - qy))
                    assert math.hypot(x - qx, y - qy) <= best + 1e-3


def test_legal_target_at_the_corner_spot_stays_on_the_circle_inside_the_field():
    nav = Navigator(FIELD, "blue")
    x, y = nav.legal_target(-4.3, 2.8, (-4.3, 2.8, 0.75))
    # Pushed straight back (−x) it would leave the field: the circle crosses x = −4.5 at
    # y = 2.8 − √(0.75² − 0.2²) = 2.0772 m.
    assert (x, y) == pytest.approx((-4.5, 2.8 - math.sqrt(0.75**2 - 0.2**2)), abs=1e-9)
    # Where the radial push is allowed it is unchanged: straight out to r.
    assert nav.legal_target(0.3, 0.0, (0.0, 0.0, 0.75)) == pytest.approx((0.75, 0.0), abs=1e-12)


def test_heading_command_is_wrapped_into_the_half_open_interval():
    # −π − 1 ulp used to wrap to +π, which MotionCommand takes as a target on the
    # unwrapped heading (a half turn the other way); robot_ctrl.wrap gives −π.
    nav = Navigator(FIELD, "blue")
    me = RobotObservation("blue", 1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for heading in (math.nextafter(-math.pi, -4.0), math.pi, 3.0 * math.pi, -math.pi):
        cmd = nav.command(me, 0.0, 0.0, heading)
        assert -math.pi <= cmd.heading_rad < math.pi
        assert cmd.heading_rad == pytest.approx(-math.pi, abs=1e-12)


def test_without_latency_the_observed_position_is_the_present_one():
    # NavConfig(latency_s=0): the camera world model delivers frames undelayed, so
    # nothing is added to the observed position (it used to add one frame of commands).
    me = RobotObservation("blue", 1, 0.5, -0.2, 0.0, 1.0, 0.0, 0.0)
    nav = Navigator(FIELD, "blue", config=NavConfig(latency_s=0.0))
    nav.command(me, 1.0, 0.0, 0.0)
    assert nav.now_state(me) == pytest.approx((0.5, -0.2, 1.0, 0.0), abs=1e-12)
    lagged = Navigator(FIELD, "blue")  # default: 2 frames of latency, advanced by the commands
    lagged.command(me, 1.0, 0.0, 0.0)
    lagged.command(me, 1.0, 0.0, 0.0)
    assert lagged.now_state(me) == pytest.approx((0.5 + 2 * FRAME_S, -0.2, 1.0, 0.0), abs=1e-12)


def test_goto_into_a_robot_on_the_target_meets_it_gently():
    # The target lies 0.2 m behind a standing robot (inside its obstacle disc, which the
    # plan therefore ignores): the approach is capped to meet it at ≈ 1 m/s instead of the
    # 1.44 m/s the plan alone gives (SSL crash rule: 1.5 m/s).
    w = World(FIELD, seed=9, log=False)
    w.add_robot("blue", 1, -2.0, 0.0, 0.0)
    w.add_robot("yellow", 2, 0.5, 0.0, math.pi)
    h = Harness(w, seed=9)
    h.skills[("blue", 1)] = GoTo(Navigator(FIELD, "blue"), 0.7, 0.0, 0.0)
    w.run_for(2.5)
    contact = next(e.t_s for e in _robot_collisions(w))
    track = [(t, d[("blue", 1)].x_m) for t, d, _ in h.log]
    before = [(t, x) for t, x in track if t <= contact]
    (t0, x0), (t1, x1) = before[-3], before[-1]
    assert (x1 - x0) / (t1 - t0) < 1.15
    peak = max((b[1] - a[1]) / (b[0] - a[0]) for a, b in itertools.pairwise(track))
    assert peak > 2.0  # full speed on the way there


def test_goto_keeps_out_of_the_defense_area():
    w = World(FIELD, seed=4, log=False)
    w.add_robot("blue", 1, -3.0, -1.6, 0.0)
    h = Harness(w)
    nav = Navigator(FIELD, "blue")  # not the keeper
    h.skills[("blue", 1)] = GoTo(nav, -3.0, 1.6, 0.0)
    h.run_until(lambda: False, 4.0)
    inside = [d[("blue", 1)] for _, d, _ in h.log
              if d[("blue", 1)].x_m < -FIELD.half_length_m + FIELD.defense_area_depth_m + 0.09
              and abs(d[("blue", 1)].y_m) < 0.5 * FIELD.defense_area_width_m + 0.09]
    assert inside == []
    p = w.robot_truth("blue", 1)
    assert math.hypot(p.x_m + 3.0, p.y_m - 1.6) < 0.03


def test_turn_to_reaches_the_heading():
    w = World(FIELD, seed=3, log=False)
    w.add_robot("blue", 0, 0.0, 0.0, 0.0)
    h = Harness(w)
    skill = TurnTo(Navigator(FIELD, "blue"), math.radians(170.0))
    h.skills[("blue", 0)] = skill
    t = h.run_until(lambda: skill.done, 3.0)
    assert t is not None and t < 2.0
    w.run_for(0.3)
    p = w.robot_truth("blue", 0)
    assert abs(math.degrees(math.remainder(p.theta_rad - math.radians(170), 2 * math.pi))) < 2.0
    assert math.hypot(p.x_m, p.y_m) < 0.02


def test_intercept_gets_a_rolling_ball():
    w = World(FIELD, seed=5, log=False)
    w.add_robot("blue", 1, 0.0, -1.0, 1.5)
    w.add_ball(-1.5, 0.6, 1.8, 0.0)
    h = Harness(w, seed=5)
    skill = Intercept(Navigator(FIELD, "blue"))
    h.skills[("blue", 1)] = skill
    t = h.run_until(lambda: skill.done, 5.0)
    assert t is not None and t < 4.5
    w.run_for(0.3)
    p, b = w.robot_truth("blue", 1), w.ball_truth()
    ahead = (b.x_m - p.x_m) * math.cos(p.theta_rad) + (b.y_m - p.y_m) * math.sin(p.theta_rad)
    assert ahead == pytest.approx(HOLD_DISTANCE_M, abs=0.02)  # on the dribbler
    assert math.hypot(b.vx_mps - 0.0, b.vy_mps) < 0.3


@pytest.mark.parametrize("start", [(0.5, -0.8, 2.0), (2.0, 1.0, -1.0)])
def test_kick_to_scores_in_an_empty_goal_from_3_m(start):
    w = World(FIELD, seed=7, log=False)
    w.add_robot("blue", 1, *start)
    w.add_ball(1.5, 0.3)  # 3.0 m from the goal line
    h = Harness(w, seed=7)
    skill = KickTo(Navigator(FIELD, "blue"), FIELD.half_length_m, 0.0, 5.0)
    h.skills[("blue", 1)] = skill
    t = h.run_until(lambda: FIELD.goal_containing(w.ball_truth().x_m,
                                               w.ball_truth().y_m) == "yellow", 6.0)
    assert t is not None
    assert skill.done
    kicks = [e for e in w.events if e.kind == "kick"]
    assert len(kicks) == 1


def test_pass_and_receive():
    w = World(FIELD, seed=0, log=False)
    w.add_robot("blue", 1, -1.0, -0.5, 0.3)
    w.add_robot("blue", 2, 1.5, 1.0, -2.5)
    w.add_ball(-0.7, -0.4)
    h = Harness(w)
    passer = Pass(Navigator(FIELD, "blue"), 2, arrive_speed_mps=1.8)
    receiver = Receive(Navigator(FIELD, "blue"))
    h.skills[("blue", 1)] = passer
    h.skills[("blue", 2)] = receiver
    t = h.run_until(lambda: receiver.done, 5.0)
    assert t is not None and t < 3.0
    assert passer.kicked
    # The ball arrived at ≈ 1.8 m/s (0.3 m before the receiver).
    kick_t = next(e.t_s for e in w.events if e.kind == "kick")
    arrival = next(math.hypot(b.vx_mps, b.vy_mps) for tt, d, b in h.log
                   if tt > kick_t and math.hypot(b.x_m - d[("blue", 2)].x_m,
                                                 b.y_m - d[("blue", 2)].y_m) < 0.3)
    assert arrival == pytest.approx(1.8, abs=0.4)
    r, b = w.robot_truth("blue", 2), w.ball_truth()
    assert math.hypot(r.x_m - b.x_m, r.y_m - b.y_m) < 0.1
    assert math.hypot(r.x_m - 1.5, r.y_m - 1.0) < 0.3  # received where it stood
