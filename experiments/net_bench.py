"""``smallsize bench net`` (the simulator's half): what ``sim serve`` sustains.

* ``detection_packets_per_s`` — detection frames of 12 robots and the ball built,
  serialized and sent (unicast to a loopback socket) per wall second:
  :meth:`sim2d.server.SimServer.publish_frame` alone, no physics.
* ``commands_per_s`` — ``RobotControl`` datagrams (6 robots, local velocity) sent from a
  loopback client to the blue port, decoded, applied and answered per wall second.
* ``rtf_serve_max_speed`` — simulated seconds per wall second of the server at
  ``--max-speed`` for 6 v 6 with the ball (vision published every frame; with and
  without our referee in the loop), against the same-run reference
  ``reference.rtf_world_alone``: the same World (12 robots + ball) stepped with nothing
  attached. Target (issue): ≥ 5×.

All traffic is on 127.0.0.1; the server's ports are chosen by the system.
"""

from __future__ import annotations

import socket
import time
from dataclasses import dataclass

from experiments.serve import RefereeLoop, kickoff_positions
from sim2d.server import ServerConfig, SimServer
from sim2d.world import World
from sslproto.messages import RobotControl
from sslproto.udp import Address, UdpSender
from vision.field import Field

_SIM_SECONDS = 5.0
_PUBLISH_FRAMES = 3000
_COMMAND_DATAGRAMS = 5000
_BATCH = 200


@dataclass(frozen=True)
class NetBench:
    """The figures (module docstring)."""

    detection_packets_per_s: float
    commands_per_s: float
    robot_commands_per_s: float
    rtf_serve_max_speed: float
    rtf_serve_max_speed_referee: float
    rtf_world_alone: float

    def as_json(self) -> dict[str, object]:
        """``{"simulator": {...}}`` (another half, "vision", joins beside it)."""
        return {"simulator": {
            "detection_packets_per_s": round(self.detection_packets_per_s, 1),
            "commands_per_s": round(self.commands_per_s, 1),
            "robot_commands_per_s": round(self.robot_commands_per_s, 1),
            "rtf_serve_max_speed": round(self.rtf_serve_max_speed, 2),
            "rtf_serve_max_speed_referee": round(self.rtf_serve_max_speed_referee, 2),
            "reference": {"rtf_world_alone": round(self.rtf_world_alone, 2)},
        }}


def _server(speed: float | None, sink_port: int) -> SimServer:
    field_ = Field.division_b()
    config = ServerConfig(field=field_, speed=speed, vision=Address("127.0.0.1", sink_port),
                          control_port=0, blue_port=0, yellow_port=0)
    return SimServer(config, kickoff_positions(field_, field_.team_count_max))


def _sink() -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    return sock


def _publish_rate(sink_port: int) -> float:
    with _server(None, sink_port) as server:
        server.world.step(14)  # start the world (arrays, first frame)
        t0 = time.perf_counter()
        for _ in range(_PUBLISH_FRAMES):
            server.publish_frame()
        return _PUBLISH_FRAMES / (time.perf_counter() - t0)


def _command_rate(sink_port: int) -> tuple[float, float]:
    message = RobotControl()
    for rid in range(6):
        move = message.robot_commands.add(id=rid).move_command.local_velocity
        move.forward, move.left, move.angular = 0.5, 0.1, 1.0
    payload = message.SerializeToString()
    with _server(None, sink_port) as server:
        server.world.step(14)
        client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        client.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
        client.bind(("127.0.0.1", 0))
        client.setblocking(False)
        target = ("127.0.0.1", server.port("blue"))
        t0 = time.perf_counter()
        sent = 0
        deadline = t0 + 20.0
        while sent < _COMMAND_DATAGRAMS and time.perf_counter() < deadline:
            for _ in range(_BATCH):
                client.sendto(payload, target)
            sent += _BATCH
            while server.counters.robot_controls < sent and time.perf_counter() < deadline:
                if server.poll(0.01) == 0:
                    break
            while True:  # drain the replies
                try:
                    client.recv(65535)
                except BlockingIOError:
                    break
        wall = time.perf_counter() - t0
        client.close()
        c = server.counters
        return c.robot_controls / wall, c.robot_commands / wall


def _serve_rtf(sink_port: int, referee: bool) -> float:
    with _server(None, sink_port) as server:
        sender = None
        if referee:
            sender = UdpSender(Address("127.0.0.1", sink_port))
            server.add_frame_hook(RefereeLoop(server, sender))
        server.world.step(14)
        t0 = time.perf_counter()
        server.run(_SIM_SECONDS)
        wall = time.perf_counter() - t0
        if sender is not None:
            sender.close()
        return _SIM_SECONDS / wall


def _world_rtf() -> float:
    field_ = Field.division_b()
    world = World(field_, seed=0, log=False)
    for (team, rid), (x, y, th) in kickoff_positions(field_, field_.team_count_max).items():
        world.add_robot(team, rid, x, y, th)
    world.add_ball(0.0, 0.0)
    world.step(14)
    t0 = time.perf_counter()
    world.run_for(_SIM_SECONDS)
    return _SIM_SECONDS / (time.perf_counter() - t0)


def bench_net() -> NetBench:
    """Measure the figures (a few seconds; loopback only)."""
    sink = _sink()
    try:
        port = int(sink.getsockname()[1])
        publish = _publish_rate(port)
        datagrams, commands = _command_rate(port)
        world = _world_rtf()
        serve = _serve_rtf(port, referee=False)
        serve_ref = _serve_rtf(port, referee=True)
    finally:
        sink.close()
    return NetBench(publish, datagrams, commands, serve, serve_ref, world)


__all__ = ["NetBench", "bench_net"]
