"""Trajectories, navigation geometry and the skills' ball model, without a simulator."""

import dataclasses
import math
import random

import numpy as np
import pytest

from strategy.legality import defense_boxes
from strategy.navigation import FRAME_S, NavConfig, Navigator
from strategy.skills import ball_speed_after, kick_speed_for
from strategy.trajectory import (
    BangBang1D,
    BangBang2D,
    bang_bang_time_1d,
    quick_travel_time,
    travel_time,
)
from strategy.types import RobotObservation, RobotShape
from vision.field import Field

FIELD = Field.division_b()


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


# ------------------------------------------------------------------ navigation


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


def test_defense_boxes_are_the_areas_grown_on_their_field_sides_bit_for_bit():
    # The navigator's boxes come from vision.field.DefenseArea (stretch moved by grow_m
    # in world coordinates, 1 m behind the goal line); they must equal its former
    # arithmetic on the field's numbers exactly, for any field, side, role and growth.
    def arithmetic(field_, team, keeper, g):
        if not field_.has_defense_areas:
            return []
        hl, d = field_.half_length_m, field_.defense_area_depth_m
        hw = 0.5 * field_.defense_area_width_m
        out = []
        for side in (-1.0, 1.0):
            if keeper and side == (-1.0 if team == "blue" else 1.0):
                continue
            if side < 0:
                out.append((-hl - 1.0, -hl + d + g, -hw - g, hw + g))
            else:
                out.append((hl - d - g, hl + 1.0, -hw - g, hw + g))
        return out

    rng = random.Random(8)
    fields = [Field.division_a(), Field.division_b(), Field.lab()]
    for _ in range(3000):
        length, width = rng.uniform(3.0, 14.0), rng.uniform(2.0, 10.0)
        fields.append(dataclasses.replace(
            Field.division_b(), length_m=length, width_m=width,
            goal_width_m=min(1.0, 0.5 * width),
            defense_area_width_m=rng.uniform(0.2, width),
            defense_area_depth_m=rng.uniform(0.1, 0.5 * length - 0.01)))
    for field_ in fields:
        for team in ("blue", "yellow"):
            for keeper in (False, True):
                g = rng.uniform(0.0, 0.5)
                assert defense_boxes(field_, team, keeper, g) == arithmetic(field_, team,
                                                                           keeper, g)
    nav = Navigator(FIELD, "yellow")
    grow = nav.config.robot_radius_m + nav.config.defense_margin_m
    assert nav.legal_target(3.5, 0.2) == (4.5 - 1.0 - grow - 1e-3, 0.2)  # out by the front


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


def test_robot_shape_hold_distance_and_checks():
    shape = RobotShape()
    # the ball touches the flat front 0.055 m + the ball radius 0.0215 m ahead of the centre
    assert shape.hold_distance_m == pytest.approx(0.0765, abs=1e-12)
    assert RobotShape(front_flat_m=0.07).hold_distance_m == pytest.approx(0.0915, abs=1e-12)
    with pytest.raises(ValueError, match="front_flat_m"):
        RobotShape(radius_m=0.05, front_flat_m=0.06)
    with pytest.raises(ValueError, match="dribbler_reach_m"):
        RobotShape(dribbler_reach_m=0.0)


def test_navigator_takes_its_frame_period_and_shape_from_the_config():
    me = RobotObservation("blue", 1, 0.5, -0.2, 0.0, 1.0, 0.0, 0.0)
    slow = Navigator(FIELD, "blue", config=NavConfig(frame_period_s=0.02, latency_s=0.04))
    slow.command(me, 1.0, 0.0, 0.0)
    slow.command(me, 1.0, 0.0, 0.0)
    assert slow.now_state(me) == pytest.approx((0.5 + 2 * 0.02, -0.2, 1.0, 0.0), abs=1e-12)
    big = NavConfig(shape=RobotShape(radius_m=0.1))
    assert Navigator(FIELD, "blue", config=big).shape.radius_m == big.robot_radius_m == 0.1
    with pytest.raises(ValueError, match="frame_period_s"):
        NavConfig(frame_period_s=0.0)

