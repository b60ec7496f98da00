"""TeamClient on scripted packets, no sockets: what it commands under each referee state."""

from __future__ import annotations

import math

import pytest

from sslproto.messages import Referee, RobotControlResponse, SSL_WrapperPacket
from strategy.client import ClientConfig, TeamClient, default_control_address
from vision.field import Field
from vision.wire import field_size

BALL = (1.0, 1.0)
ROBOTS = [("blue", 0, 0.0, 0.0, 0.0), ("blue", 1, -1.0, 1.0, math.pi / 2),
          ("yellow", 0, 4.0, 0.0, math.pi), ("yellow", 1, 2.0, -1.5, math.pi)]


def vision_packet(k: int, t0: float = 1000.0) -> SSL_WrapperPacket:
    p = SSL_WrapperPacket()
    d = p.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = k, t0 + k / 60.0, t0 + k / 60.0, 0
    for team, rid, x, y, th in ROBOTS:
        group = d.robots_blue if team == "blue" else d.robots_yellow
        group.add(confidence=1.0, robot_id=rid, x=1000 * x, y=1000 * y, orientation=th,
                  pixel_x=0.0, pixel_y=0.0)
    d.balls.add(confidence=1.0, x=1000 * BALL[0], y=1000 * BALL[1], pixel_x=0.0, pixel_y=0.0)
    return p


def geometry_packet() -> SSL_WrapperPacket:
    p = SSL_WrapperPacket()
    p.geometry.field.CopyFrom(field_size(Field.division_b()))
    return p


def referee(command: str, counter: int, stamp: int, blue_positive: bool = False) -> Referee:
    msg = Referee(packet_timestamp=stamp, stage=Referee.Stage.Value("NORMAL_FIRST_HALF"),
                  command=Referee.Command.Value(command), command_counter=counter,
                  command_timestamp=stamp, blue_team_on_positive_half=blue_positive)
    for team in (msg.blue, msg.yellow):
        team.name, team.score, team.red_cards, team.yellow_cards = "t", 0, 0, 0
        team.timeouts, team.timeout_time, team.goalkeeper = 4, 0, 0
    return msg


def play(client: TeamClient, frames: int, command: str | None, counter: int = 1,
         start: int = 0, blue_positive: bool = False):
    """Feed ``frames`` frames at 60 Hz (with a Referee message each unless ``command`` is
    None) and tick after each; returns the last RobotControl."""
    control = None
    for k in range(start, start + frames):
        now = k / 60.0
        client.on_vision(vision_packet(k), now)
        if command is not None:
            client.on_referee(referee(command, counter, k + 1, blue_positive), now)
        control = client.tick(now)
    return control


def by_id(control):
    return {c.id: c.move_command.local_velocity for c in control.robot_commands}


def world_velocity(move, theta):
    return (move.forward * math.cos(theta) - move.left * math.sin(theta),
            move.forward * math.sin(theta) + move.left * math.cos(theta))


@pytest.fixture
def client():
    c = TeamClient(ClientConfig(team="blue"))
    c.on_vision(geometry_packet(), 0.0)
    return c


def test_the_attacker_is_sent_towards_the_ball_in_its_own_frame(client):
    control = play(client, 30, "FORCE_START")
    assert client.field == Field.division_b()
    moves = by_id(control)
    assert set(moves) == {0, 1}                     # our robots only
    vx, vy = world_velocity(moves[1], math.pi / 2)
    to_ball = (BALL[0] + 1.0, BALL[1] - 1.0)        # from (−1, 1): along +x
    cos = (vx * to_ball[0] + vy * to_ball[1]) / (math.hypot(vx, vy) * math.hypot(*to_ball))
    assert math.hypot(vx, vy) > 0.2 and cos > 0.8
    # Facing +y, a ball at world +x is to the robot's right: "left" is negative.
    assert moves[1].left < -0.2


def test_halt_and_referee_silence_command_zero(client):
    for command in ("HALT", None):
        c = TeamClient(ClientConfig(team="blue"))
        c.on_vision(geometry_packet(), 0.0)
        control = play(c, 10, command)
        for cmd in control.robot_commands:
            v = cmd.move_command.local_velocity
            assert (v.forward, v.left, v.angular, cmd.kick_speed, cmd.dribbler_speed) == (
                0.0, 0.0, 0.0, 0.0, 0.0)
        assert {cmd.id for cmd in control.robot_commands} == {0, 1}
    # Messages that stop for more than 1 s: HALT again.
    play(client, 10, "FORCE_START")
    control = play(client, 70, None, start=10)
    assert client.last_referee.command.name == "HALT"
    assert all(c.move_command.local_velocity.forward == 0.0 for c in control.robot_commands)


def test_stop_keeps_every_robot_below_the_rule_speed(client):
    for n in range(1, 40):
        control = play(client, 1, "STOP", start=n)
        for move in by_id(control).values():
            assert math.hypot(move.forward, move.left) <= 1.4 + 1e-6


def test_sides_follow_blue_team_on_positive_half():
    """The keeper, at the centre, heads for its own goal: −x normally, +x when blue plays
    on the positive half (the scene stands still, so the planner asks for its first
    acceleration step only: ≈ 0.1 m/s)."""
    for blue_positive, sign in ((False, -1.0), (True, 1.0)):
        c = TeamClient(ClientConfig(team="blue"))
        c.on_vision(geometry_packet(), 0.0)
        control = play(c, 30, "FORCE_START", blue_positive=blue_positive)
        vx, _ = world_velocity(by_id(control)[0], 0.0)
        assert sign * vx > 0.05


def test_feedback_is_read_and_the_default_ports_are_the_teams():
    c = TeamClient(ClientConfig(team="yellow"))
    msg = RobotControlResponse()
    msg.feedback.add(id=3, dribbler_ball_contact=True)
    msg.errors.add(code="UNKNOWN_ROBOT")
    c.on_feedback(msg)
    assert c.dribbler_contact == {3: True} and c.stats.simulator_errors == 1
    assert default_control_address("blue").port == 10301
    assert default_control_address("yellow").port == 10302
    assert c.config.control_target == default_control_address("yellow")


def test_without_geometry_it_waits_one_second_then_plays_division_b():
    c = TeamClient(ClientConfig(team="blue", geometry_wait_s=1.0))
    play(c, 30, "FORCE_START")
    assert c.team_ai is None
    play(c, 40, "FORCE_START", start=30)
    assert c.team_ai is not None and c.team_ai.field == Field.division_b()
