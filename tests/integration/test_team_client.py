"""Our team client against a fake simulator on 127.0.0.1 (unicast): scripted detection,
geometry and Referee packets in, the client's RobotControl out, answered with feedback.

Bounded: one client thread for 2.4 s, the scene at 60 Hz for 2.2 s, waits of 2 s.
"""

from __future__ import annotations

import math
import socket
import threading
import time

import pytest

from experiments.cli import main
from sslproto.messages import RobotControl, RobotControlResponse
from sslproto.udp import Address, UdpReceiver, UdpSender
from strategy.client import ClientConfig, run_team_client
from tests.strategy.test_client import BALL, ROBOTS, geometry_packet, referee, vision_packet

PHASES = (("FORCE_START", 0.9), ("STOP", 0.6), ("HALT", 0.5))


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_team_client_answers_a_scripted_scene():
    vport, rport, cport = free_udp_port(), free_udp_port(), free_udp_port()
    config = ClientConfig(team="blue", vision_address=Address("127.0.0.1", vport),
                          referee_address=Address("127.0.0.1", rport),
                          control_address=Address("127.0.0.1", cport))
    result = {}
    sim = UdpReceiver(Address("127.0.0.1", cport))
    client = threading.Thread(
        target=lambda: result.setdefault("stats", run_team_client(config, duration_s=2.6)),
        daemon=True)
    client.start()
    time.sleep(0.2)  # the client binds its ports
    commands: list[tuple[str, float, RobotControl]] = []
    answer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        with UdpSender(config.vision_address) as vision, \
                UdpSender(config.referee_address) as ref:
            vision.send(geometry_packet().SerializeToString())
            k, stamp = 0, 1
            for counter, (command, length_s) in enumerate(PHASES, start=1):
                phase_start = time.monotonic()
                while (elapsed := time.monotonic() - phase_start) < length_s:
                    vision.send(vision_packet(k, t0=time.time()).SerializeToString())
                    ref.send(referee(command, counter, stamp).SerializeToString())
                    k, stamp = k + 1, stamp + 1
                    deadline = time.monotonic() + 1 / 60
                    while (left := deadline - time.monotonic()) > 0:
                        d = sim.receive(left)
                        if d is None:
                            break
                        commands.append((command, elapsed, RobotControl.FromString(d.payload)))
                        fb = RobotControlResponse()
                        fb.feedback.add(id=1, dribbler_ball_contact=False)
                        answer.sendto(fb.SerializeToString(), (d.sender.host, d.sender.port))
        client.join(timeout=5.0)
    finally:
        sim.close()
        answer.close()
    assert not client.is_alive()
    stats = result["stats"]
    assert stats.geometry_packets == 1 and stats.bad_packets == 0
    assert stats.feedback_packets > 10 and stats.controls_sent >= len(commands) > 60

    theta = dict(((t, i), th) for t, i, _, _, th in ROBOTS)
    # Running: the field player (robot 1, facing +y at (−1, 1)) is sent towards the ball.
    late_running = [c for cmd, t, c in commands if cmd == "FORCE_START" and t > 0.5]
    assert late_running
    for control in late_running:
        assert {c.id for c in control.robot_commands} == {0, 1}
        move = next(c for c in control.robot_commands if c.id == 1).move_command.local_velocity
        th = theta[("blue", 1)]
        vx = move.forward * math.cos(th) - move.left * math.sin(th)
        vy = move.forward * math.sin(th) + move.left * math.cos(th)
        to_ball = (BALL[0] + 1.0, BALL[1] - 1.0)
        cos = (vx * to_ball[0] + vy * to_ball[1]) / (math.hypot(vx, vy) * math.hypot(*to_ball))
        assert cos > 0.8 and move.left < 0.0
    # STOP: every commanded speed within the rule's 1.5 m/s.
    stop = [c for cmd, _, c in commands if cmd == "STOP"]
    assert stop
    for control in stop:
        for c in control.robot_commands:
            v = c.move_command.local_velocity
            assert math.hypot(v.forward, v.left) <= 1.5
    # HALT (once the client has seen it): everything zero.
    halt = [c for cmd, t, c in commands if cmd == "HALT" and t > 0.1]
    assert halt
    for control in halt:
        for c in control.robot_commands:
            v = c.move_command.local_velocity
            assert (v.forward, v.left, v.angular, c.kick_speed, c.dribbler_speed) == (
                0.0, 0.0, 0.0, 0.0, 0.0)


def test_team_command_line_runs_and_reports_a_port_in_use(capsys):
    vport, rport, cport = free_udp_port(), free_udp_port(), free_udp_port()
    common = ["team", "--color", "yellow", "--referee-address", f"127.0.0.1:{rport}",
              "--control", f"127.0.0.1:{cport}", "--duration", "0.3"]
    assert main([*common, "--vision-address", f"127.0.0.1:{vport}"]) == 0
    out = capsys.readouterr().out
    assert "RobotControl sent" in out
    with UdpReceiver(Address("127.0.0.1", vport)):
        code = main([*common, "--vision-address", f"127.0.0.1:{vport}"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.strip() == f"smallsize team: UDP 127.0.0.1:{vport} is already in use by " \
                          "another program"


@pytest.mark.parametrize("bad", ["--color=green", "--vision-address=1.2.3:4"])
def test_team_bad_arguments_exit_2(bad, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["team", bad])
    assert exc.value.code == 2
