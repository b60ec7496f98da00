"""Fuzz targets for what arrives over the network or in league files (``smallsize fuzz``).

* ``sim-packets`` — :meth:`sim2d.server.SimServer.handle`, the datagram handler of
  ``sim serve``'s three ports: random bytes, truncated and bit-flipped valid messages,
  valid messages with absurd numbers (NaN, ±inf, 1e30, unknown ids), each sent to the
  control, blue or yellow port. Contract: always an answer (a serialized response that
  parses), never an exception; the server's world stays finite.
* ``ssl-log`` — :class:`sslproto.logfile.LogReader` and :func:`sslproto.logfile.decode`
  over a valid small log with bytes changed, records cut or sizes broken. Allowed:
  ``LogFormatError`` and ``LogDecodeError`` (one line each, what ``log info`` reports).
* ``referee-message`` — :func:`strategy.referee.wire.referee_state` (the team client's
  reading of the game controller) on mutated ``Referee`` messages. Allowed:
  ``google.protobuf.message.DecodeError`` and ``ValueError``.
"""

from __future__ import annotations

import contextlib
import math
from functools import cache
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

from vision.fuzzing import KIND, SEED, FuzzTarget, Gen

_PORTS = ("control", "blue", "yellow")
_ABSURD = (math.nan, math.inf, -math.inf, 1e30, -1e30, 0.0, 1e-45)


def _identity(data: Any) -> bytes:
    return data if isinstance(data, bytes) else bytes(data)


# ---------------------------------------------------------------- sim-packets


@cache
def _server() -> Any:
    from sim2d.server import ServerConfig, SimServer
    from sim2d.server_protocol import VisionNoise

    class _Drop:
        def send(self, payload: bytes) -> None:
            pass

    config = ServerConfig(speed=None, control_port=0, blue_port=0, yellow_port=0,
                          noise=VisionNoise.none(), seed=0)
    return SimServer(config, vision_sender=_Drop(), recorder=None)


def _valid_packets() -> list[bytes]:
    from sslproto.messages import RobotControl, SimulatorCommand, Team

    robot = RobotControl()
    for rid, kind in ((0, "local_velocity"), (1, "global_velocity"), (2, "wheel_velocity")):
        cmd = robot.robot_commands.add(id=rid, kick_speed=1.0, dribbler_speed=100.0)
        move = getattr(cmd.move_command, kind)
        for f in move.DESCRIPTOR.fields:
            setattr(move, f.name, 0.3)
    sim = SimulatorCommand()
    sim.control.teleport_ball.x, sim.control.teleport_ball.y = 0.5, 0.5
    tr = sim.control.teleport_robot.add()
    tr.id.id, tr.id.team, tr.x, tr.y = 1, Team.Value("BLUE"), 1.0, 1.0
    sim.control.simulation_speed = 1.0
    return [robot.SerializeToString(), sim.SerializeToString()]


@st.composite
def _sim_packet(draw: st.DrawFn) -> bytes:
    """(port index byte) + payload: random, cut, flipped, or valid with absurd values."""
    kind, g = draw(KIND), Gen(draw(SEED))
    port = g.randrange(3)
    if kind == 0:
        payload = bytes(g.randrange(256) for _ in range(g.randint(0, 200)))
    else:
        from sslproto.messages import RobotControl

        payload = _valid_packets()[0 if port else 1]
        if kind < 8:  # absurd numbers in a valid robot command
            msg = RobotControl()
            cmd = msg.robot_commands.add(id=g.randint(0, 40))
            move = cmd.move_command.local_velocity
            move.forward, move.left, move.angular = (g.choice(_ABSURD) for _ in range(3))
            cmd.kick_speed = g.choice(_ABSURD)
            cmd.kick_angle = g.choice(_ABSURD)
            cmd.dribbler_speed = g.choice(_ABSURD)
            payload = msg.SerializeToString()
        elif kind < 12:
            payload = payload[:g.randint(0, len(payload))]
        else:
            payload = g.mutate(payload)
    return bytes([port]) + payload


def _check_sim_packet(data: bytes, workdir: Path) -> None:
    from sslproto.messages import RobotControlResponse, SimulatorResponse

    server = _server()
    port = _PORTS[data[0] % 3] if data else "control"
    reply = server.handle(port, data[1:])
    parsed = (SimulatorResponse if port == "control" else RobotControlResponse).FromString(reply)
    assert parsed is not None
    for _, _, x, y, theta in server.world.robot_poses():
        assert math.isfinite(x) and math.isfinite(y) and math.isfinite(theta)


# -------------------------------------------------------------------- ssl-log


@cache
def _valid_log() -> bytes:
    import tempfile

    from sim2d.server_protocol import SeenRobot, detection_frame, detection_packet
    from sslproto.logfile import LogWriter, MessageType
    from sslproto.messages import Referee

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "small.log"
        with LogWriter(path) as writer:
            for k in range(4):
                frame = detection_frame([SeenRobot("blue", 1, 0.1 * k, 0.2, 0.3)], (0.0, 0.0),
                                        frame_number=k, t_capture_s=k / 60, t_sent_s=k / 60,
                                        t_capture_camera_s=k / 60, robot_height_m=0.15)
                writer.write(k * 16_666_667, MessageType.SSL_VISION_2014,
                             detection_packet(frame).SerializeToString())
            writer.write(70_000_000, MessageType.SSL_REFBOX_2013,
                         Referee(packet_timestamp=1, stage=0, command=0, command_counter=0,
                                 command_timestamp=1).SerializePartialToString())
        return path.read_bytes()


@st.composite
def _ssl_log(draw: st.DrawFn) -> bytes:
    kind, g = draw(KIND), Gen(draw(SEED))
    data = _valid_log()
    if kind == 0:
        return bytes(g.randrange(256) for _ in range(g.randint(0, 120)))
    if kind < 6:
        return data[:g.randint(0, len(data))]
    if kind < 10:  # a record header's size or type broken
        b = bytearray(data)
        at = 16 + g.randrange(max(1, len(data) - 16))
        b[at:at + 4] = bytes(g.randrange(256) for _ in range(4))
        return bytes(b)
    return g.mutate(data)


def _check_ssl_log(data: bytes, workdir: Path) -> None:
    from sslproto.logfile import LogDecodeError, LogReader, decode

    path = workdir / "fuzz.log"
    path.write_bytes(data)
    with LogReader(path) as reader:
        for record in reader:
            with contextlib.suppress(LogDecodeError):
                decode(record)


# ------------------------------------------------------------ referee-message


@st.composite
def _referee_message(draw: st.DrawFn) -> bytes:
    from sslproto.messages import Referee

    kind, g = draw(KIND), Gen(draw(SEED))
    msg = Referee(packet_timestamp=g.randint(0, 2**62),
                  stage=g.choice(Referee.Stage.values()),
                  command=g.choice(Referee.Command.values()),
                  command_counter=g.randint(0, 2**31),
                  command_timestamp=g.randint(0, 2**62),
                  stage_time_left=g.randint(-2**40, 2**40))
    msg.blue.name, msg.yellow.name = "B", "Y"
    if g.randrange(2):
        msg.designated_position.x = g.choice(_ABSURD)
        msg.designated_position.y = g.choice(_ABSURD)
    data = msg.SerializePartialToString()   # required team fields left out: a reader's case
    if kind == 0:
        return bytes(g.randrange(256) for _ in range(g.randint(0, 80)))
    if kind >= 12:
        data = g.mutate(data)
    return data


def _check_referee_message(data: bytes, workdir: Path) -> None:
    from sslproto.messages import Referee
    from strategy.referee.wire import referee_state

    referee_state(Referee.FromString(data))


def targets() -> list[FuzzTarget]:
    """The network and league-file targets (registered by :mod:`experiments.fuzz`)."""
    from google.protobuf.message import DecodeError

    from sslproto.logfile import LogDecodeError, LogFormatError

    return [
        FuzzTarget("sim-packets", "sim serve's datagram handler (SimServer.handle)",
                   _sim_packet, _check_sim_packet, (), _identity, ".bin"),
        FuzzTarget("ssl-log", "SSL log files (sslproto LogReader + decode)",
                   _ssl_log, _check_ssl_log, (LogFormatError, LogDecodeError), _identity,
                   ".log"),
        FuzzTarget("referee-message", "Referee messages (strategy.referee.wire.referee_state)",
                   _referee_message, _check_referee_message, (DecodeError, ValueError),
                   _identity, ".bin"),
    ]
