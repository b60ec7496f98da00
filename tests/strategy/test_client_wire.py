"""The team client's conversions, camera merge, world model and referee (numbers)."""

from __future__ import annotations

import math

import pytest

from robot_ctrl import MotionCommand
from sslproto.messages import Referee, SSL_DetectionFrame
from strategy.client_merge import CameraMerge
from strategy.client_referee import BallInPlay, RefereeWatch, referee_state
from strategy.client_wire import (
    ControlConfig,
    RobotSighting,
    camera_frame,
    heading_rate,
    local_velocity,
    robot_command,
)
from strategy.client_world import NetworkWorldModel, turned_action, turned_state
from strategy.types import (
    BallObservation,
    Command,
    RobotAction,
    RobotObservation,
    Stage,
    WorldState,
    world_to_robot_velocity,
)


def _detection(camera_id=0, t=100.0, frame=1, robots=(), balls=()):
    f = SSL_DetectionFrame(frame_number=frame, t_capture=t, t_sent=t + 0.002,
                           camera_id=camera_id)
    for team, rid, x, y, th, conf in robots:
        group = f.robots_blue if team == "blue" else f.robots_yellow
        r = group.add(confidence=conf, robot_id=rid, x=x, y=y, pixel_x=1.0, pixel_y=2.0)
        if th is not None:
            r.orientation = th
    for x, y, conf in balls:
        f.balls.add(confidence=conf, x=x, y=y, pixel_x=0.0, pixel_y=0.0)
    return f


# ------------------------------------------------------------------ wire


def test_camera_frame_converts_mm_to_m_and_keeps_ids_headings_confidence():
    msg = _detection(2, 123.5, 9, robots=[("blue", 3, 1234.5, -500.0, 0.5, 0.9),
                                          ("yellow", 8, -2000.0, 250.0, None, 0.4)],
                     balls=[(100.0, -43.0, 0.8)])
    msg.robots_blue.add(confidence=1.0, x=0.0, y=0.0, pixel_x=0.0, pixel_y=0.0)  # no id
    f = camera_frame(msg)
    assert (f.camera_id, f.frame_number, f.t_capture_s) == (2, 9, 123.5)
    blue, yellow = f.robots
    assert (blue.team, blue.robot_id, blue.x_m, blue.y_m) == ("blue", 3, pytest.approx(1.2345),
                                                              pytest.approx(-0.5))
    assert blue.theta_rad == pytest.approx(0.5) and blue.confidence == pytest.approx(0.9)
    assert (yellow.robot_id, yellow.x_m, yellow.theta_rad) == (8, -2.0, None)
    assert (f.balls[0].x_m, f.balls[0].y_m) == (pytest.approx(0.1), pytest.approx(-0.043))


def test_go_right_while_facing_plus_y_is_a_negative_left_command():
    """Hand-computed: a robot at heading +90° (facing world +y) that must go to a ball at
    world +x. World velocity (1, 0) is, in our robot frame (x right, y forward),
    right = vx·sin θ − vy·cos θ = 1, forward = vx·cos θ + vy·sin θ = 0; in the league's
    local frame forward = 0 and left = −1 (the robot's left is world −x). Its heading
    target 0 is 90° clockwise: rate = 6/s · (−π/2) = −9.42 rad/s, bounded to −4."""
    theta = math.pi / 2
    right, forward = world_to_robot_velocity(1.0, 0.0, theta)
    assert (right, forward) == (pytest.approx(1.0), pytest.approx(0.0, abs=1e-12))
    action = RobotAction(MotionCommand(right, forward, 0.0), kick_speed_mps=3.5, dribble=True)
    cmd = robot_command(4, action, theta, ControlConfig())
    move = cmd.move_command.local_velocity
    assert cmd.id == 4
    assert move.forward == pytest.approx(0.0, abs=1e-6)
    assert move.left == pytest.approx(-1.0)
    assert move.angular == pytest.approx(-4.0)
    assert (cmd.kick_speed, cmd.kick_angle, cmd.dribbler_speed) == (3.5, 0.0, 1000.0)
    # Back to the world: forward·(cos θ, sin θ) + left·(−sin θ, cos θ) = (1, 0).
    wx = move.forward * math.cos(theta) - move.left * math.sin(theta)
    wy = move.forward * math.sin(theta) + move.left * math.cos(theta)
    assert (wx, wy) == (pytest.approx(1.0), pytest.approx(0.0, abs=1e-6))


def test_heading_rate_is_proportional_inside_the_bound_and_wraps():
    cfg = ControlConfig(heading_kp_per_s=6.0, max_angular_rad_s=4.0)
    assert heading_rate(0.1, 0.0, cfg) == pytest.approx(0.6)
    assert heading_rate(-3.0, 3.0, cfg) == pytest.approx(6.0 * (2 * math.pi - 6.0))
    assert heading_rate(2.0, 0.0, cfg) == 4.0


def test_local_velocity_caps_the_speed_and_refuses_nan():
    assert local_velocity(3.0, 4.0, 1.0) == (pytest.approx(0.8), pytest.approx(-0.6))
    assert local_velocity(float("nan"), 1.0) == (0.0, 0.0)


# ----------------------------------------------------------------- merge


def test_two_cameras_are_merged_by_confidence_and_circular_heading():
    merge = CameraMerge(window_s=1 / 60)
    merge.add(camera_frame(_detection(0, 100.0, robots=[
        ("blue", 3, 1000.0, 0.0, math.radians(179.0), 1.0)], balls=[(500.0, 0.0, 0.9)])))
    merge.add(camera_frame(_detection(1, 100.004, robots=[
        ("blue", 3, 1020.0, 30.0, math.radians(-179.0), 0.5),
        ("yellow", 1, -100.0, 0.0, 0.0, 0.7)], balls=[(530.0, 0.0, 0.3), (-2000.0, 0.0, 0.6)])))
    m = merge.merged()
    assert m.camera_ids == (0, 1) and m.t_capture_s == 100.004
    blue = next(r for r in m.robots if r.sighting.team == "blue")
    assert blue.cameras == 2 and blue.t_capture_s == 100.004
    assert blue.sighting.x_m == pytest.approx((1.0 * 1.0 + 0.5 * 1.02) / 1.5)
    assert blue.sighting.y_m == pytest.approx(0.5 * 0.03 / 1.5)
    assert abs(blue.sighting.theta_rad) == pytest.approx(math.pi, abs=math.radians(0.5))
    assert [(round(b.x_m, 4), b.confidence) for b in m.balls] == [
        (round((0.9 * 0.5 + 0.3 * 0.53) / 1.2, 4), pytest.approx(0.9)),
        (-2.0, pytest.approx(0.6))]


def test_a_frame_older_than_one_period_is_not_merged_and_a_stale_one_is_forgotten():
    merge = CameraMerge(window_s=1 / 60, max_age_s=0.1)
    merge.add(camera_frame(_detection(0, 100.0, robots=[("blue", 1, 0.0, 0.0, 0.0, 1.0)])))
    merge.add(camera_frame(_detection(1, 100.05, robots=[("blue", 2, 0.0, 0.0, 0.0, 1.0)])))
    assert [r.sighting.robot_id for r in merge.merged().robots] == [2]
    merge.add(camera_frame(_detection(1, 100.2, robots=[("blue", 2, 0.0, 0.0, 0.0, 1.0)])))
    assert merge.merged().camera_ids == (1,)
    assert not merge.add(camera_frame(_detection(1, 100.1)))   # a reordered datagram


# ----------------------------------------------------------------- world


def test_world_model_fits_velocities_and_drops_lost_robots():
    merge, world = CameraMerge(), NetworkWorldModel()
    state = None
    for k in range(10):
        t = 50.0 + k / 60.0
        x_mm = 1000.0 * (0.5 + 1.5 * (k / 60.0))
        balls = [(0.0, 1000.0 * (-0.3 * k / 60.0), 1.0)]
        merge.add(camera_frame(_detection(0, t, k, robots=[
            ("blue", 0, x_mm, 200.0, 0.1 + 2.0 * k / 60.0, 1.0)], balls=balls)))
        state = world.update(merge.merged())
    r = state.robot("blue", 0)
    assert state.t_s == pytest.approx(9 / 60.0)
    assert (r.vx_mps, r.vy_mps) == (pytest.approx(1.5, abs=1e-3), pytest.approx(0.0, abs=1e-6))
    assert r.omega_rad_s == pytest.approx(2.0, abs=1e-3)
    assert state.ball.vy_mps == pytest.approx(-0.3, abs=1e-3)
    merge.add(camera_frame(_detection(0, 50.0 + 0.8, 99)))  # nobody seen for 0.65 s
    later = world.update(merge.merged())
    assert later.robots == () and later.ball is None


def test_the_half_turn_of_state_and_action():
    s = WorldState(1.0, (RobotObservation("blue", 1, 1.0, -0.5, 0.25, 0.3, 0.4, 1.5),),
                   BallObservation(2.0, 1.0, -1.0, 0.5))
    t = turned_state(s)
    r = t.robots[0]
    assert (r.x_m, r.y_m, r.vx_mps, r.vy_mps, r.omega_rad_s) == (-1.0, 0.5, -0.3, -0.4, 1.5)
    assert r.theta_rad == pytest.approx(0.25 - math.pi)
    assert (t.ball.x_m, t.ball.y_m, t.ball.vx_mps) == (-2.0, -1.0, 1.0)
    a = turned_action(RobotAction(MotionCommand(0.2, 1.0, 3.0), 4.0, False, (4.5, 0.2)))
    assert (a.command.vx_mps, a.command.vy_mps) == (0.2, 1.0)
    assert a.command.heading_rad == pytest.approx(3.0 - math.pi)
    assert a.kick_target_xy == (-4.5, -0.2)


# --------------------------------------------------------------- referee


def _referee(command="STOP", counter=3, stamp=1, **extra):
    msg = Referee(packet_timestamp=stamp, stage=Referee.Stage.Value("NORMAL_FIRST_HALF"),
                  command=Referee.Command.Value(command), command_counter=counter,
                  command_timestamp=stamp, stage_time_left=123_456_789, **extra)
    for team in (msg.blue, msg.yellow):
        team.name, team.red_cards, team.yellow_cards = "t", 0, 0
        team.timeouts, team.timeout_time, team.goalkeeper = 4, 300_000_000, 0
    msg.blue.score, msg.yellow.score = 2, 1
    return msg


def test_referee_message_to_state_units_and_commands():
    msg = _referee("DIRECT_FREE_YELLOW", 7)
    msg.designated_position.x, msg.designated_position.y = 1500.0, -250.0
    s = referee_state(msg, 12.5, ball_in_play=True)
    assert (s.t_s, s.stage, s.command, s.command_counter) == (12.5, Stage.NORMAL_FIRST_HALF,
                                                             Command.DIRECT_FREE_YELLOW, 7)
    assert (s.blue_goals, s.yellow_goals, s.ball_in_play) == (2, 1, True)
    assert s.ball_placement_xy == (1.5, -0.25)
    assert s.stage_time_left_s == pytest.approx(123.456789)
    for league, ours in (("BALL_PLACEMENT_BLUE", Command.STOP),
                         ("INDIRECT_FREE_BLUE", Command.DIRECT_FREE_BLUE),
                         ("TIMEOUT_YELLOW", Command.HALT)):
        assert referee_state(_referee(league), 0.0).command is ours


def test_silence_for_one_second_means_halt():
    watch = RefereeWatch(timeout_s=1.0)
    assert watch.state(0.0, 0.0, None).command is Command.HALT          # none yet
    watch.receive(_referee("FORCE_START", 4, stamp=10), now_s=5.0)
    assert watch.state(5.9, 1.0, None).command is Command.FORCE_START
    halted = watch.state(6.01, 1.1, None)
    assert halted.command is Command.HALT and halted.command_counter == -5
    watch.receive(_referee("FORCE_START", 4, stamp=5), now_s=6.1)     # older: ignored
    assert watch.state(6.1, 1.2, None).command is Command.HALT


def test_ball_in_play_after_five_centimetres():
    bip = BallInPlay()
    at = BallObservation
    assert not bip.update(Command.NORMAL_START, 1, at(0.0, 0.0))
    assert not bip.update(Command.NORMAL_START, 1, at(0.049, 0.0))
    assert bip.update(Command.NORMAL_START, 1, at(0.0, 0.051))
    assert bip.update(Command.NORMAL_START, 1, at(0.0, 0.0))           # stays in play
    assert not bip.update(Command.STOP, 2, at(0.0, 0.0))
    assert bip.update(Command.FORCE_START, 3, at(0.0, 0.0))


def test_robot_sighting_is_frozen():
    s = RobotSighting("blue", 1, 0.0, 0.0, None, 1.0)
    with pytest.raises(AttributeError):
        s.x_m = 1.0  # type: ignore[misc]
