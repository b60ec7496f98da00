"""Ball: carpet friction (sliding then rolling), bounces, kicker, dribbler."""

import math

import pytest

from robot_ctrl import MotionCommand
from sim2d import BallParams, Field, World


def _speed(w):
    b = w.ball_truth()
    return math.hypot(b.vx_mps, b.vy_mps)


def test_rolling_ball_decelerates_at_roll_decel():
    w = World(Field.lab(), seed=0)
    w.add_ball(-1.0, 0.0, 2.0, 0.0)
    w.run_for(1.0)
    assert _speed(w) == pytest.approx(2.0 - 0.35, abs=0.01)
    assert w.ball_truth().rolling
    w.run_for(10.0)
    assert _speed(w) == 0.0  # stopped, not crawling backwards


def _kicked_world(speed):
    w = World(Field.lab(), seed=0)
    w.add_robot("blue", 0, -1.5, 0.0, 0.0, perfect=True)
    w.add_ball(-1.5 + 0.055 + 0.0215 + 0.002, 0.0)
    w.kick("blue", 0, speed)
    w.step(1)
    return w


def test_flat_kick_slides_then_rolls_at_five_sevenths():
    w = _kicked_world(4.0)
    kicks = [e for e in w.events if e.kind == "kick"]
    assert len(kicks) == 1 and kicks[0].body_a == "blue/0"
    v0 = _speed(w)
    assert v0 == pytest.approx(4.0, abs=0.02)
    assert not w.ball_truth().rolling
    # Sliding: deceleration μ·g for 2/7·v0/(μ·g) seconds ≈ 0.33 s.
    w.run_for(0.1)
    assert (v0 - _speed(w)) / 0.1 == pytest.approx(0.35 * 9.81, rel=0.03)
    slide_s = (2.0 / 7.0) * v0 / (0.35 * 9.81)
    w.run_for(slide_s)
    assert w.ball_truth().rolling
    assert _speed(w) == pytest.approx(5.0 / 7.0 * v0 - 0.35 * 0.1, abs=0.05)


def test_kick_speed_is_capped_at_6_5():
    w = _kicked_world(10.0)
    assert _speed(w) == pytest.approx(6.5, abs=0.02)


def test_ball_bounces_off_a_wall_with_its_restitution():
    w = World(Field.lab(), seed=0, ball=BallParams(roll_decel_mps2=0.0))
    w.add_ball(2.0, 0.0, 2.0, 0.0)
    while not w.events:
        w.step(1)
    w.step(2)
    event = w.events[0]
    assert event.kind == "collision" and {"ball", "wall"} == {event.body_a, event.body_b}
    # Right after the bounce: restitution 0.6. The ball keeps its rolling spin,
    # so it then slides and carpet friction slows it further (topspin).
    assert w.ball_truth().vx_mps == pytest.approx(-0.6 * 2.0, rel=0.05)
    w.run_for(1.0)
    assert w.ball_truth().vx_mps == pytest.approx((5 * -1.2 + 2 * 2.0) / 7, abs=0.02)


def test_dribbler_holds_the_ball_while_the_robot_turns():
    w = World(Field.lab(), seed=0)
    w.add_robot("blue", 0, 0.0, 0.0, 0.0)
    w.add_ball(0.055 + 0.0215 + 0.001, 0.0)
    w.dribble("blue", 0, True)
    w.command("blue", 0, MotionCommand(0.0, 0.3, 1.0))
    w.run_for(2.0)
    pose = w.robot_truth("blue", 0)
    b = w.ball_truth()
    fwd = (b.x_m - pose.x_m) * math.cos(pose.theta_rad) + (b.y_m - pose.y_m) * math.sin(
        pose.theta_rad)
    assert fwd == pytest.approx(0.055 + 0.0215, abs=0.01)
    w.dribble("blue", 0, False)


def test_bad_ball_input():
    w = World(Field.lab(), seed=0)
    with pytest.raises(ValueError, match="x_m"):
        w.add_ball(3.0, 0.0)
    w.add_ball(0.0, 0.0)
    with pytest.raises(ValueError, match="already"):
        w.add_ball(1.0, 0.0)
    with pytest.raises(ValueError, match="radius_m"):
        BallParams(radius_m=0.0)


def test_kick_from_a_moving_robot_stays_within_the_rules_and_recoils():
    w = World(Field.lab(), seed=0)
    w.add_robot("blue", 0, -2.0, 0.0, 0.0, perfect=True)
    w.add_ball(-2.0 + 0.055 + 0.0215 + 0.002, 0.0)
    w.dribble("blue", 0, True)
    w.command("blue", 0, MotionCommand(0.0, 2.0, 0.0))
    w.run_for(1.0)
    w.dribble("blue", 0, False)
    robot_vx = w.robot_velocity("blue", 0)[0]
    assert robot_vx > 1.5
    w.kick("blue", 0, 6.5)
    w.step(2)
    assert _speed(w) == pytest.approx(6.5, abs=0.05)   # the ball's speed is capped, not the kick
    assert [e.kind for e in w.events].count("kick") == 1
    kick = next(e for e in w.events if e.kind == "kick")
    assert kick.impulse_ns == pytest.approx(0.046 * (6.5 - robot_vx), rel=0.1)
