"""``smallsize sim serve`` end to end: the CLI as a subprocess on loopback unicast, a
client driving robots with each move kind, teleports, the recording and the referee."""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sslproto.logfile import LogReader, MessageType, decode
from sslproto.messages import (
    Referee,
    RobotControl,
    SimulatorCommand,
    SSL_WrapperPacket,
    Team,
)
from tests.integration.ports import free_ports

SMALLSIZE = [sys.executable, "-c", "import sys; from experiments.cli import main; sys.exit(main())"]


def _udp(port: int = 0) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
    s.bind(("127.0.0.1", port))
    s.setblocking(False)
    return s


def _start(args: list[str]) -> subprocess.Popen:
    proc = subprocess.Popen([*SMALLSIZE, "sim", "serve", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()  # the "serving ..." line: the ports are bound
    assert line.startswith("serving"), line + proc.stderr.read()
    return proc


class Vision:
    """Latest detections by (team, id), from the unicast vision socket."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.robots: dict[tuple[str, int], tuple[float, float, float]] = {}
        self.frames = 0
        self.t_capture = 0.0

    def drain(self) -> None:
        while True:
            try:
                packet = SSL_WrapperPacket.FromString(self.sock.recv(65535))
            except BlockingIOError:
                return
            if packet.HasField("detection"):
                d = packet.detection
                self.frames += 1
                self.t_capture = d.t_capture
                self.robots = {}
                for team, robots in (("blue", d.robots_blue), ("yellow", d.robots_yellow)):
                    for r in robots:
                        self.robots[(team, r.robot_id)] = (r.x / 1000.0, r.y / 1000.0,
                                                           r.orientation)

    def wait(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            time.sleep(0.005)
            self.drain()


def _commands() -> tuple[bytes, bytes]:
    blue = RobotControl()
    local = blue.robot_commands.add(id=1).move_command.local_velocity
    local.forward, local.left, local.angular = 0.0, 0.4, 0.0  # left = world +y at heading 0
    wheel = blue.robot_commands.add(id=2).move_command.wheel_velocity
    wheel.front_right = wheel.back_right = wheel.back_left = wheel.front_left = 0.08  # spin
    yellow = RobotControl()
    glob = yellow.robot_commands.add(id=1).move_command.global_velocity
    glob.vel_x, glob.vel_y, glob.vel_angular = -0.4, 0.0, 0.0
    return blue.SerializeToString(), yellow.SerializeToString()


def test_sim_serve_end_to_end(tmp_path: Path) -> None:
    control, blue_port, yellow_port, vision_port, referee_port = free_ports(5)
    log = tmp_path / "serve.log"
    vision = Vision(_udp(vision_port))
    referee = _udp(referee_port)
    proc = _start(["--duration", "12", "--speed", "2", "--seed", "2",
                   "--control-port", str(control), "--blue-port", str(blue_port),
                   "--yellow-port", str(yellow_port), "--vision-address",
                   f"127.0.0.1:{vision_port}", "--referee-address", f"127.0.0.1:{referee_port}",
                   "--record", str(log)])
    client = _udp()
    try:
        deadline = time.monotonic() + 15.0   # a loaded machine may take a while to start
        while len(vision.robots) < 12 and time.monotonic() < deadline:
            vision.wait(0.05)
        start = dict(vision.robots)
        assert len(start) == 12
        blue_cmd, yellow_cmd = _commands()
        t_start = vision.t_capture
        end = time.monotonic() + 1.0  # 2 s simulated: commands every 10 ms wall
        while time.monotonic() < end:
            client.sendto(blue_cmd, ("127.0.0.1", blue_port))
            client.sendto(yellow_cmd, ("127.0.0.1", yellow_port))
            vision.wait(0.01)
        moved = dict(vision.robots)
        dt = vision.t_capture - t_start
        assert dt == pytest.approx(2.0, abs=0.25)  # t_capture runs in simulated seconds
        # local: left 0.4 m/s for a robot facing +x moves it along +y
        dx = moved[("blue", 1)][0] - start[("blue", 1)][0]
        dy = moved[("blue", 1)][1] - start[("blue", 1)][1]
        assert dy == pytest.approx(0.4 * dt, abs=0.12) and abs(dx) < 0.05
        # global: x −0.4 m/s for a yellow robot facing −x is its forward
        dx = moved[("yellow", 1)][0] - start[("yellow", 1)][0]
        assert dx == pytest.approx(-0.4 * dt, abs=0.12)
        # wheels all +0.08 m/s: a turn in place at 0.08 / R = 1 rad/s counter-clockwise
        turned = math.remainder(moved[("blue", 2)][2] - start[("blue", 2)][2], 2 * math.pi)
        assert turned == pytest.approx(1.0 * dt, abs=0.3)
        assert math.hypot(moved[("blue", 2)][0] - start[("blue", 2)][0],
                          moved[("blue", 2)][1] - start[("blue", 2)][1]) < 0.05
        # teleport and take a robot away
        cmd = SimulatorCommand()
        tr = cmd.control.teleport_robot.add()
        tr.id.id, tr.id.team, tr.x, tr.y = 3, Team.Value("YELLOW"), 1.0, -1.0
        gone = cmd.control.teleport_robot.add()
        gone.id.id, gone.id.team, gone.present = 4, Team.Value("BLUE"), False
        client.sendto(cmd.SerializeToString(), ("127.0.0.1", control))
        deadline = time.monotonic() + 5.0
        while ((("blue", 4) in vision.robots or ("yellow", 3) not in vision.robots
                or abs(vision.robots[("yellow", 3)][0] - 1.0) > 0.02)
               and time.monotonic() < deadline):
            vision.wait(0.05)
        assert ("blue", 4) not in vision.robots
        assert vision.robots[("yellow", 3)][:2] == pytest.approx((1.0, -1.0), abs=0.02)
        # one response, checked independently of our decoder: protoc --decode_raw
        client.setblocking(True)
        client.settimeout(2.0)
        while True:  # drop the replies so far
            try:
                client.setblocking(False)
                client.recv(65535)
            except BlockingIOError:
                break
        bad = RobotControl()
        bad.robot_commands.add(id=1).move_command.local_velocity.forward = 0.1
        bad.robot_commands.add(id=13)
        bad.robot_commands[0].move_command.local_velocity.left = 0.0
        bad.robot_commands[0].move_command.local_velocity.angular = 0.0
        client.settimeout(2.0)
        client.setblocking(True)
        client.sendto(bad.SerializeToString(), ("127.0.0.1", blue_port))
        reply = client.recv(65535)
        raw = subprocess.run([sys.executable, "-m", "grpc_tools.protoc", "--decode_raw"],
                             input=reply, capture_output=True, timeout=30, check=True).stdout
        text = raw.decode()
        # errors = 1 {code = 1, message = 2}, feedback = 2 {id = 1, dribbler_ball_contact = 2}
        assert '1 {\n  1: "UNKNOWN_ROBOT"' in text
        assert "2 {\n  1: 1\n  2: 0\n}" in text
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        client.close()
        vision.sock.close()
    assert proc.returncode == 0, err
    assert "served 12.00 s simulated" in out
    # the recording: every vision frame and referee message, readable by LogReader
    types: dict[int, int] = {}
    commands: list[str] = []
    frames = []
    with LogReader(log) as reader:
        for record in reader:
            types[record.message_type] = types.get(record.message_type, 0) + 1
            msg = decode(record)
            if record.message_type == MessageType.SSL_REFBOX_2013:
                name = Referee.Command.Name(msg.command)
                if not commands or commands[-1] != name:
                    commands.append(name)
            elif msg.HasField("detection"):
                frames.append(msg.detection.frame_number)
        assert not reader.truncated
    assert types[MessageType.SSL_VISION_2014] == 720 + 4  # 12 s at 60 Hz, geometry every 3 s
    assert frames == list(range(720))
    assert commands[:3] == ["STOP", "PREPARE_KICKOFF_BLUE", "NORMAL_START"]
    # the live referee socket got decodable messages too
    got = 0
    while True:
        try:
            msg = Referee.FromString(referee.recv(65535))
        except BlockingIOError:
            break
        got += 1
        assert msg.blue.name == "Blue" and msg.source_identifier
    referee.close()
    assert got == types[MessageType.SSL_REFBOX_2013]


def test_sim_serve_pacing_interrupt_and_taken_port(tmp_path: Path) -> None:
    control, blue_port, yellow_port, vision_port = free_ports(4)
    ports = ["--control-port", str(control), "--blue-port", str(blue_port),
             "--yellow-port", str(yellow_port), "--vision-address", f"127.0.0.1:{vision_port}",
             "--no-referee"]
    t0 = time.monotonic()
    done = subprocess.run([*SMALLSIZE, "sim", "serve", "--duration", "2", "--speed", "1",
                           *ports], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert 1.5 < time.monotonic() - t0 < 8.0  # 2 s at speed 1 (start-up included)
    log = tmp_path / "cut.log"
    proc = _start([*ports, "--record", str(log)])
    try:
        time.sleep(1.0)
        taken = subprocess.run([*SMALLSIZE, "sim", "serve", "--duration", "1", *ports],
                               capture_output=True, text=True, timeout=60)
        assert taken.returncode == 2
        assert taken.stderr.count("\n") == 1 and "already in use" in taken.stderr
        os.kill(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130
    assert err.count("\n") == 1 and "interrupted" in err and "finalised" in err
    with LogReader(log) as reader:
        records = list(reader)
        assert not reader.truncated
    assert len(records) > 30  # about a second of frames was kept
