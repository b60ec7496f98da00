"""The SSL simulator server in-process, over loopback unicast sockets (bounded loops)."""

from __future__ import annotations

import math
import socket
import threading
import time

import numpy as np
import pytest

from sim2d.server import ServerConfig, SimServer
from sim2d.server_protocol import VisionNoise
from sslproto.messages import (
    RobotControl,
    RobotControlResponse,
    SimulatorCommand,
    SimulatorResponse,
    SSL_WrapperPacket,
    Team,
)

BLUE = Team.Value("BLUE")
YELLOW = Team.Value("YELLOW")


class Collect:
    """A vision sender that keeps the packets."""

    def __init__(self) -> None:
        self.packets: list[bytes] = []

    def send(self, payload: bytes) -> int:
        self.packets.append(payload)
        return len(payload)

    def last_detection(self) -> SSL_WrapperPacket:
        for payload in reversed(self.packets):
            packet = SSL_WrapperPacket.FromString(payload)
            if packet.HasField("detection"):
                return packet
        raise AssertionError("no detection published")


class Recorder:
    def __init__(self) -> None:
        self.records: list[tuple[int, bytes]] = []

    def packet(self, message_type: int, payload: bytes, time_ns: int) -> None:
        self.records.append((message_type, payload))


@pytest.fixture
def server() -> SimServer:
    config = ServerConfig(speed=None, control_port=0, blue_port=0, yellow_port=0,
                          noise=VisionNoise.none(), seed=3)
    s = SimServer(config, vision_sender=Collect(), recorder=Recorder())
    yield s
    s.close()


@pytest.fixture
def client() -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(2.0)
    yield sock
    sock.close()


def _ask(server: SimServer, client: socket.socket, port: str, payload: bytes) -> bytes:
    client.sendto(payload, ("127.0.0.1", server.port(port)))
    for _ in range(100):
        if server.poll(0.02):
            break
    return client.recv(65535)


def _local(rid: int, forward: float, left: float, angular: float) -> RobotControl:
    msg = RobotControl()
    m = msg.robot_commands.add(id=rid).move_command.local_velocity
    m.forward, m.left, m.angular = forward, left, angular
    return msg


def _keep_sending(server: SimServer, team: str, message: RobotControl) -> None:
    """A frame hook playing a team that re-sends its command every frame (in-process)."""
    payload = message.SerializeToString()
    server.add_frame_hook(lambda s: s.handle(team, payload))


def test_local_velocity_moves_the_robot_forward_and_turns_at_the_rate(server, client):
    reply = RobotControlResponse.FromString(
        _ask(server, client, "blue", _local(1, 0.5, 0.0, 0.0).SerializeToString()))
    assert [f.id for f in reply.feedback] == [1] and not reply.errors
    start = server.world.robot_truth("blue", 1)
    _keep_sending(server, "blue", _local(1, 0.5, 0.0, 0.0))
    server.run(2.0)
    end = server.world.robot_truth("blue", 1)
    # forward is the robot's heading (0 rad for blue at the start): +x, ≈ 0.5 m/s after
    # the 3 m/s² slew (0.17 s): 2·0.5 − 0.5·0.5·0.167 ≈ 0.96 m
    assert end.x_m - start.x_m == pytest.approx(0.96, abs=0.05)
    assert abs(end.y_m - start.y_m) < 0.03


def test_rate_command_turns_the_robot_on_its_own_controller(server, client):
    _keep_sending(server, "yellow", _local(2, 0.0, 0.0, 2.0))
    server.run(0.5)
    a = server.world.robot_heading_unwrapped("yellow", 2)
    server.run(1.0)
    b = server.world.robot_heading_unwrapped("yellow", 2)
    assert b - a == pytest.approx(2.0, abs=0.1)
    assert server.world.robot_controller("yellow", 2).rate_mode


def test_detections_follow_the_truth_in_mm(server):
    server.run(0.5)
    packet = server.vision_sender.last_detection()
    seen = {r.robot_id: r for r in packet.detection.robots_blue}
    truth = server.world.robot_truth("blue", 3)
    assert seen[3].x == pytest.approx(truth.x_m * 1000.0, abs=1.0)
    assert seen[3].orientation == pytest.approx(truth.theta_rad, abs=1e-3)
    assert len(packet.detection.robots_blue) == 6 and len(packet.detection.robots_yellow) == 6
    frames = [SSL_WrapperPacket.FromString(p) for p in server.vision_sender.packets]
    numbers = [f.detection.frame_number for f in frames if f.HasField("detection")]
    assert numbers == list(range(len(numbers))) and len(numbers) == 30
    assert sum(f.HasField("geometry") for f in frames) == 1
    assert len(server.recorder.records) == len(frames)  # everything published is recorded


def test_unknown_ids_and_bad_values_are_answered_with_errors(server, client):
    msg = _local(0, 0.1, 0.0, 0.0)
    msg.robot_commands.add(id=12)
    bad = msg.robot_commands.add(id=1).move_command.local_velocity
    bad.forward, bad.left, bad.angular = math.nan, 0.0, 0.0
    huge = msg.robot_commands.add(id=2).move_command.global_velocity
    huge.vel_x, huge.vel_y, huge.vel_angular = 1e9, 0.0, 0.0
    reply = RobotControlResponse.FromString(_ask(server, client, "blue",
                                                 msg.SerializeToString()))
    assert [f.id for f in reply.feedback] == [0]
    assert [e.code for e in reply.errors] == ["UNKNOWN_ROBOT", "NOT_FINITE", "OUT_OF_RANGE"]
    assert server.counters.command_errors == 3 and server.counters.robot_commands == 4


@pytest.mark.parametrize("port", ["control", "blue", "yellow"])
def test_random_bytes_truncated_and_wrong_messages_never_crash(server, client, port):
    rng = np.random.default_rng(11)
    good = _local(0, 0.1, 0.0, 0.0).SerializeToString()
    teleport = SimulatorCommand()
    teleport.control.teleport_ball.x = 1.0
    payloads = [rng.bytes(int(n)) for n in rng.integers(1, 200, 30)]
    payloads += [good[:k] for k in range(1, len(good))]
    payloads.append(teleport.SerializeToString() if port != "control" else good)
    for payload in payloads:
        reply = _ask(server, client, port, payload)
        assert isinstance(reply, bytes)
    c = server.counters
    received = {"control": c.received_control, "blue": c.received_blue,
                "yellow": c.received_yellow}[port]
    assert received == len(payloads) == c.responses_sent
    handled = c.decode_errors + (c.simulator_commands if port == "control" else c.robot_controls)
    assert handled == len(payloads)
    assert c.decode_errors >= 20
    server.run(0.2)  # still simulating
    assert server.counters.frames == 12


def test_teleport_ball_and_robot_and_present(server, client):
    cmd = SimulatorCommand()
    cmd.control.teleport_ball.x, cmd.control.teleport_ball.y = 1.5, -1.0
    tr = cmd.control.teleport_robot.add()
    tr.id.id, tr.id.team = 4, YELLOW
    tr.x, tr.y, tr.orientation = 1.0, 0.5, 1.0
    gone = cmd.control.teleport_robot.add()
    gone.id.id, gone.id.team, gone.present = 5, BLUE, False
    nobody = cmd.control.teleport_robot.add()
    nobody.id.id, nobody.id.team = 9, BLUE
    reply = SimulatorResponse.FromString(_ask(server, client, "control",
                                              cmd.SerializeToString()))
    assert [e.code for e in reply.errors] == ["UNKNOWN_ROBOT"]
    server.run(0.1)
    ball = server.world.ball_truth()
    assert (ball.x_m, ball.y_m) == pytest.approx((1.5, -1.0), abs=1e-6)
    pose = server.world.robot_truth("yellow", 4)
    assert (pose.x_m, pose.y_m, pose.theta_rad) == pytest.approx((1.0, 0.5, 1.0), abs=0.005)
    assert server.world.robot_estimate("yellow", 4) == pytest.approx(1.0, abs=0.01)
    packet = server.vision_sender.last_detection()
    assert 5 not in [r.robot_id for r in packet.detection.robots_blue]
    refused = RobotControlResponse.FromString(
        _ask(server, client, "blue", _local(5, 0.1, 0.0, 0.0).SerializeToString()))
    assert [e.code for e in refused.errors] == ["ROBOT_NOT_PRESENT"]
    back = SimulatorCommand()
    again = back.control.teleport_robot.add()
    again.id.id, again.id.team, again.present = 5, BLUE, True
    again.x, again.y = -1.0, 1.0
    assert not SimulatorResponse.FromString(
        _ask(server, client, "control", back.SerializeToString())).errors
    server.run(0.1)
    packet = server.vision_sender.last_detection()
    seen = {r.robot_id: r for r in packet.detection.robots_blue}
    assert (seen[5].x, seen[5].y) == pytest.approx((-1000.0, 1000.0), abs=5.0)


def test_a_robot_without_commands_stops_after_the_timeout(server):
    payload = _local(0, 1.0, 0.0, 0.0).SerializeToString()
    server.handle("blue", payload)
    server.run(1.0)  # one command only: it drives 0.1 s, then stops
    assert server.counters.timeouts == 1
    server.run(1.0)
    vx, vy, w = server.world.robot_velocity("blue", 0)
    assert math.hypot(vx, vy) < 0.01 and abs(w) < 0.05


def test_simulation_speed_pauses_and_paces(server, client):
    cmd = SimulatorCommand()
    cmd.control.simulation_speed = 0.0
    assert not SimulatorResponse.FromString(_ask(server, client, "control",
                                                 cmd.SerializeToString())).errors
    assert server.paused
    cmd.control.simulation_speed = 2.0
    _ask(server, client, "control", cmd.SerializeToString())
    assert server.speed == 2.0 and not server.paused
    t0 = time.monotonic()
    server.run(1.0)
    wall = time.monotonic() - t0
    assert 0.3 < wall < 2.0  # 1 s simulated at 2× ≈ 0.5 s wall (generous bounds)
    cmd.control.simulation_speed = math.nan
    reply = SimulatorResponse.FromString(_ask(server, client, "control",
                                              cmd.SerializeToString()))
    assert [e.code for e in reply.errors] == ["INVALID_SPEED"]


def test_a_flood_is_counted_and_the_pace_kept():
    """10 000 datagrams in about 2 s (random bytes and commands) on the blue port while
    the server runs at speed 1: every datagram is counted, frames keep coming."""
    config = ServerConfig(speed=1.0, control_port=0, blue_port=0, yellow_port=0, seed=1)
    recorder = Recorder()
    with SimServer(config, vision_sender=Collect(), recorder=recorder) as server:
        port = server.port("blue")
        thread = threading.Thread(target=server.run, args=(3.0,))
        t0 = time.monotonic()
        thread.start()
        rng = np.random.default_rng(2)
        good = _local(0, 0.2, 0.0, 0.5).SerializeToString()
        sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sent = 0
        for burst in range(100):
            for k in range(100):
                payload = good if k % 2 else rng.bytes(int(rng.integers(1, 64)))
                sender.sendto(payload, ("127.0.0.1", port))
                sent += 1
            time.sleep(max(0.0, t0 + 0.02 * (burst + 1) - time.monotonic()))
        sender.close()
        thread.join(timeout=30.0)
        wall = time.monotonic() - t0
        assert not thread.is_alive()
        c = server.counters
        assert sent == 10_000
        assert c.received_blue == sent
        assert c.decode_errors + c.robot_controls == sent
        assert c.frames == 180  # 3 s at 60 Hz: the simulation went on
        assert 2.0 < wall < 10.0
        assert len(recorder.records) == c.frames + c.geometry_packets
