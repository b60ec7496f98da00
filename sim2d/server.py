"""Our simulator as an SSL simulator: the league's simulation protocol over UDP.

:class:`SimServer` owns a :class:`sim2d.World` (Division B: 6 robots a team, A: 11;
robots 0 … n−1 of each team at the start poses it is given, the ball on the centre
mark) and three UDP ports, as the league's simulators offer them:

* control (default 10300): ``SimulatorCommand`` → ``SimulatorResponse`` (teleport ball,
  teleport robot with ``present`` to take a robot off the field or put it back,
  ``simulation_speed``; ``config`` is answered with an error: not supported);
* blue (10301) and yellow (10302): ``RobotControl`` → ``RobotControlResponse`` with one
  ``RobotFeedback`` (id, ``dribbler_ball_contact``) per robot commanded and a
  ``SimulatorError`` per refused command (:mod:`sim2d.server_protocol` says what is
  refused and what the robot's own controller clamps).

Every reply goes to the datagram's sender from the port it arrived on. Datagrams that do
not decode are answered with an error (code ``DECODE_ERROR``) and counted
(:class:`ServerCounters`); nothing a client sends ends the server.

Every simulated robot runs its on-robot controller (``robot_ctrl``): a velocity command
with an angular rate becomes a *rate* command (``MotionCommand.yaw_rate_rad_s``), so the
robot turns on its estimated heading with its real drift and slip. A robot that has had
no command for ``command_timeout_s`` (0.1 s of simulated time, checked every camera
frame) is stopped — zero velocity, zero yaw rate, dribbler off — as the league's
simulators do; this is apart from robot_ctrl's own radio watchdog.

Vision: every camera frame (14 ticks, 60 Hz of simulated time) an ``SSL_WrapperPacket``
with the detection frame (truth + :class:`~sim2d.server_protocol.VisionNoise`; present
robots only; camera 0; ``frame_number`` counting up), and a geometry packet at the start
and every ``geometry_period_s`` (3 s) of simulated time. Times: ``t_capture`` = the wall
clock (unix s) at the start plus the simulated time (simulated seconds *are* seconds, so
velocities from ``t_capture`` differences are right at any speed; at speed 1 it is the
wall clock), ``t_capture_camera`` = the simulated time, ``t_sent`` = the wall clock at
sending.

Pacing: ``speed`` simulated seconds per wall second (``None``: as fast as possible);
``simulation_speed`` from a client changes it (0 pauses). The world is stepped one
camera frame at a time, datagrams are read between frames, and a server that falls more
than ``max_lag_s`` behind its schedule drops the backlog (counted in
``schedule_resets``) instead of sprinting.

Heading estimates (``estimates``: an address, None by default here; ``sim serve`` turns
them on): after every detection frame a ``HeadingEstimates`` datagram (our own message,
:func:`~sim2d.server_protocol.estimates_message`) with each present robot's true heading
and the one its onboard estimator holds, so that a viewer can show the heading error.
It is not recorded: a recording stays a league log.

Hooks: :meth:`add_frame_hook` runs a callable after every published frame (the referee
of ``experiments.serve``); :meth:`emit` sends a packet through a sender and hands it to
the recorder (anything with ``packet(message_type, payload, time_ns)``, e.g. an SSL log
writer adapter), so every published packet is recorded.
"""

from __future__ import annotations

import dataclasses
import errno
import math
import select
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Protocol

import numpy as np

from robot_ctrl import MotionCommand, OmniKinematics
from sim2d.clock import BASE_RATE_HZ, CAMERA_PERIOD_TICKS, ticks_for
from sim2d.server_protocol import (
    TEAM_OF,
    CommandError,
    HeadingBelief,
    VisionNoise,
    ball_at_dribbler,
    detection_frame,
    detection_packet,
    estimates_message,
    geometry_packet,
    noisy_robots,
    robot_request,
    simulator_error,
)
from sim2d.world import World
from sslproto.defaults import SIMULATOR_VISION
from sslproto.messages import (
    DecodeError,
    RobotControl,
    RobotControlResponse,
    SimulatorCommand,
    SimulatorResponse,
)
from sslproto.udp import LOOPBACK_INTERFACE, Address, PortInUseError, UdpSender
from vision.field import TEAMS, Field

VISION_MESSAGE_TYPE = 4
"""SSL log message type of an ``SSL_WrapperPacket`` (SSL_VISION_2014)."""
_RECEIVE_BUFFER_BYTES = 4 << 20
"""Socket receive buffer asked for: a burst of 10 000 small datagrams fits."""
_MAX_DATAGRAMS_PER_TURN = 512
"""Datagrams read per port between two frames (the rest wait in the kernel's buffer)."""
_MAX_DATAGRAM_BYTES = 65535


class PacketSink(Protocol):
    """Where published packets are recorded (an SSL log writer adapter)."""

    def packet(self, message_type: int, payload: bytes, time_ns: int) -> None: ...


class Sender(Protocol):
    """Something that sends one datagram (:class:`sslproto.udp.UdpSender`)."""

    def send(self, payload: bytes) -> int: ...


@dataclass(frozen=True)
class ServerConfig:
    """What the server simulates and where it listens and publishes.

    Attributes:
        field: the field (``Field.division_b()`` or ``Field.division_a()``).
        robots_per_team: robots 0 … n−1 of each team (default: the field's maximum).
        seed: seeds the world and the vision noise.
        speed: simulated seconds per wall second (> 0), or None for as fast as possible.
        vision: where detections and geometry go (multicast group or unicast).
        multicast_interface: the interface (IPv4 address) multicast leaves through.
        ttl: multicast time-to-live (0: never beyond this host).
        listen_host: the address the three ports are bound to (127.0.0.1: this host
            only; "0.0.0.0" to accept teams from other machines).
        control_port, blue_port, yellow_port: UDP ports (0: any free port, for tests).
        noise: vision noise.
        command_timeout_s: a robot without a command for this long stops (simulated s).
        geometry_period_s: geometry packet period (simulated s).
        max_lag_s: fall this far behind the schedule and the backlog is dropped (wall s).
        mode: the robots' heading estimator.
        controller: what the robots' controllers run on, "python" (robot_ctrl) or
            "firmware" (the C99 controller, double build: the same robots bit for bit).
        estimates: where each frame's ``HeadingEstimates`` go, or None (not published).
    """

    field: Field = dataclasses.field(default_factory=Field.division_b)
    robots_per_team: int | None = None
    seed: int = 0
    speed: float | None = 1.0
    vision: Address = SIMULATOR_VISION
    multicast_interface: str = LOOPBACK_INTERFACE
    ttl: int = 0
    listen_host: str = "127.0.0.1"
    control_port: int = 10300
    blue_port: int = 10301
    yellow_port: int = 10302
    noise: VisionNoise = dataclasses.field(default_factory=VisionNoise)
    command_timeout_s: float = 0.1
    geometry_period_s: float = 3.0
    max_lag_s: float = 0.25
    mode: str = "fusion"
    controller: str = "python"
    estimates: Address | None = None

    def __post_init__(self) -> None:
        if self.controller not in ("python", "firmware"):
            raise ValueError("controller: must be 'python' or 'firmware', "
                             f"got {self.controller!r}")
        n = self.team_size
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 16:
            raise ValueError(f"robots_per_team: must be an integer 1–16, got {n!r}")
        if self.speed is not None and not (math.isfinite(self.speed) and self.speed > 0):
            raise ValueError(f"speed: must be a finite number > 0 (or None), got {self.speed!r}")
        for name in ("command_timeout_s", "geometry_period_s", "max_lag_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be finite and > 0, got {value!r}")

    @property
    def team_size(self) -> int:
        """Robots a team."""
        return (self.robots_per_team if self.robots_per_team is not None
                else self.field.team_count_max)


def default_positions(field_: Field, team: str, n: int) -> list[tuple[float, float, float]]:
    """A simple legal start: ``n`` robots of ``team`` in a row across their own half
    (blue at −x), at 45 % of the half length from the halfway line, facing the other
    goal. (``experiments.formation.kickoff_formation`` is the match's formation.)"""
    sign = -1.0 if team == "blue" else 1.0
    x = sign * max(0.45 * field_.half_length_m, field_.center_circle_radius_m + 0.2)
    theta = 0.0 if team == "blue" else -math.pi
    span = 0.8 * field_.width_m
    return [(x, -0.5 * span + span * (k + 0.5) / n, theta) for k in range(n)]


@dataclass
class ServerCounters:
    """What the server has received, answered, refused and published.

    Every datagram is counted once in ``received_*`` and then in exactly one of
    ``decode_errors`` or the handled messages; refused parts are counted in the error
    counters (a datagram with three bad robot commands adds 3 to ``command_errors``).
    """

    received_control: int = 0
    received_blue: int = 0
    received_yellow: int = 0
    decode_errors: int = 0
    robot_controls: int = 0
    robot_commands: int = 0
    command_errors: int = 0
    simulator_commands: int = 0
    simulator_errors: int = 0
    responses_sent: int = 0
    send_errors: int = 0
    frames: int = 0
    vision_packets: int = 0
    geometry_packets: int = 0
    estimate_packets: int = 0
    packets_recorded: int = 0
    timeouts: int = 0
    schedule_resets: int = 0

    def as_dict(self) -> dict[str, int]:
        """The counters by name."""
        return {f.name: int(getattr(self, f.name)) for f in fields(self)}


def bind_udp(host: str, port: int) -> socket.socket:
    """A non-blocking UDP socket bound to (host, port) with a large receive buffer;
    :class:`sslproto.udp.PortInUseError` (one line) when the port is taken."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, _RECEIVE_BUFFER_BYTES)
        try:
            sock.bind((host, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise PortInUseError(errno.EADDRINUSE,
                                     f"UDP {host}:{port} is already in use by another "
                                     "program") from None
            raise
        sock.setblocking(False)
    except BaseException:
        sock.close()
        raise
    return sock


class SimServer:
    """An SSL simulator over the simulation protocol (see the module docstring).

    Args:
        config: what to simulate, where to listen and publish.
        positions: start pose (x_m, y_m, theta_rad) of every robot by (team, id); a
            robot left out starts at :func:`default_positions`.
        recorder: receives every published packet (None: nothing recorded).
        vision_sender: sends the vision packets (default: a :class:`UdpSender` to
            ``config.vision``; tests may pass their own).
    """

    def __init__(self, config: ServerConfig,
                 positions: dict[tuple[str, int], tuple[float, float, float]] | None = None,
                 recorder: PacketSink | None = None,
                 vision_sender: Sender | None = None) -> None:
        self.config = config
        self.field = config.field
        self.counters = ServerCounters()
        self.recorder = recorder
        n = config.team_size
        ss = np.random.SeedSequence([config.seed, 0x534552])  # "SER": apart from the World's
        self._rng = np.random.default_rng(ss)
        world = World(config.field, seed=config.seed, log=False)
        positions = dict(positions or {})
        for team in TEAMS:
            defaults = default_positions(config.field, team, n)
            for rid in range(n):
                x, y, th = positions.get((team, rid), defaults[rid])
                world.add_robot(team, rid, x, y, th, mode=config.mode,
                                controller=config.controller)
        world.add_ball(0.0, 0.0)
        self.world = world
        self.keys = list(world.robots())
        self._kinematics = {key: OmniKinematics.from_params(world.robot_controller(*key).params)
                            for key in self.keys}
        self._front_m = {key: world.robot_spec(*key).chassis.front_flat_m for key in self.keys}
        self._height_m = world.robot_spec(*self.keys[0]).chassis.height_m
        self._commanded_tick: dict[tuple[str, int], int] = {}
        self._timeout_ticks = ticks_for(config.command_timeout_s)
        self._geometry_ticks = max(1, ticks_for(config.geometry_period_s))
        self._next_geometry_tick = 0
        self._frame_hooks: list[Callable[[SimServer], None]] = []
        self._geometry_payload = geometry_packet(config.field).SerializeToString()
        self.speed: float | None = config.speed
        self.paused = False
        self.frame_number = 0
        self.epoch_s = time.time()
        """Unix time of simulated time 0 (``t_capture = epoch_s + simulated time``)."""
        self._anchor_wall = time.monotonic()
        self._anchor_tick = 0
        self._sockets: dict[str, socket.socket] = {}
        self._owned_sender: UdpSender | None = None
        self._estimate_sender: UdpSender | None = None
        try:
            for name, port in (("control", config.control_port), ("blue", config.blue_port),
                               ("yellow", config.yellow_port)):
                self._sockets[name] = bind_udp(config.listen_host, port)
            if vision_sender is None:
                self._owned_sender = UdpSender(config.vision, config.multicast_interface,
                                               config.ttl)
                vision_sender = self._owned_sender
            if config.estimates is not None:
                self._estimate_sender = UdpSender(config.estimates, config.multicast_interface,
                                                  config.ttl)
        except BaseException:
            self.close()
            raise
        self.vision_sender: Sender = vision_sender
        world.add_periodic(CAMERA_PERIOD_TICKS, self._on_camera, name="server camera")

    # ------------------------------------------------------------------ set-up

    def port(self, name: str) -> int:
        """The bound port of "control", "blue" or "yellow"."""
        return int(self._sockets[name].getsockname()[1])

    def add_frame_hook(self, hook: Callable[[SimServer], None]) -> None:
        """Run ``hook(server)`` after every published camera frame (in the world's tick)."""
        self._frame_hooks.append(hook)

    def close(self) -> None:
        """Close the sockets (and the vision sender the server made)."""
        for sock in self._sockets.values():
            sock.close()
        self._sockets.clear()
        if self._owned_sender is not None:
            self._owned_sender.close()
            self._owned_sender = None
        if self._estimate_sender is not None:
            self._estimate_sender.close()
            self._estimate_sender = None

    def __enter__(self) -> SimServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- publishing

    def emit(self, sender: Sender, message_type: int, payload: bytes) -> None:
        """Send ``payload`` through ``sender`` and record it (``message_type`` as in SSL
        log files); a failed send is counted, the packet is still recorded."""
        now_ns = time.time_ns()
        try:
            sender.send(payload)
        except OSError:
            self.counters.send_errors += 1
        if self.recorder is not None:
            self.recorder.packet(message_type, payload, now_ns)
            self.counters.packets_recorded += 1

    def present_poses(self) -> list[tuple[str, int, float, float, float]]:
        """Truth (team, id, x_m, y_m, theta_rad) of the robots on the field."""
        w = self.world
        return [p for p in w.robot_poses() if w.robot_present(p[0], p[1])]

    def _on_camera(self, world: World) -> None:
        """Every camera period: timeouts, the frame, geometry when due, the hooks."""
        k = world.tick
        self._check_timeouts(k)
        if k >= self._next_geometry_tick:
            self.emit(self.vision_sender, VISION_MESSAGE_TYPE, self._geometry_payload)
            self.counters.geometry_packets += 1
            self._next_geometry_tick = k + self._geometry_ticks
        self.publish_frame()
        for hook in self._frame_hooks:
            hook(self)

    def publish_frame(self) -> None:
        """Publish (and record) the detection frame of the world as it is now."""
        world = self.world
        noise = self.config.noise
        robots = noisy_robots(self.present_poses(), noise, self._rng)
        ball = world.ball_truth()
        ball_xy = None
        if ball is not None:
            bx, by = ball.x_m, ball.y_m
            if noise.ball_sigma_m:
                zx, zy = self._rng.standard_normal(2).tolist()
                bx, by = bx + noise.ball_sigma_m * zx, by + noise.ball_sigma_m * zy
            ball_xy = (bx, by)
        t_sim = world.time_s
        frame = detection_frame(robots, ball_xy, frame_number=self.frame_number,
                                t_capture_s=self.epoch_s + t_sim, t_sent_s=time.time(),
                                t_capture_camera_s=t_sim, robot_height_m=self._height_m)
        self.emit(self.vision_sender, VISION_MESSAGE_TYPE,
                  detection_packet(frame).SerializeToString())
        if self._estimate_sender is not None:
            self.publish_estimates(self.epoch_s + t_sim)
        self.frame_number += 1
        self.counters.frames += 1
        self.counters.vision_packets += 1

    def publish_estimates(self, t_capture_s: float) -> None:
        """Send the ``HeadingEstimates`` of the present robots (truth and belief; reads the
        world, draws no random number, so the run is the same with or without it)."""
        w = self.world
        beliefs = [HeadingBelief(team, rid, th, w.robot_estimate(team, rid),
                                 w.robot_controller(team, rid).mode)
                   for team, rid, _, _, th in self.present_poses()]
        payload = estimates_message(beliefs, frame_number=self.frame_number,
                                    t_capture_s=t_capture_s).SerializeToString()
        try:
            self._estimate_sender.send(payload)  # type: ignore[union-attr]
            self.counters.estimate_packets += 1
        except OSError:
            self.counters.send_errors += 1

    def _check_timeouts(self, tick: int) -> None:
        """Stop every robot whose last command is older than the timeout (once)."""
        stale = [key for key, t in self._commanded_tick.items()
                 if tick - t > self._timeout_ticks]
        for key in stale:
            del self._commanded_tick[key]
            self._stop_robot(key)
            self.counters.timeouts += 1

    def _stop_robot(self, key: tuple[str, int]) -> None:
        w = self.world
        w.command(*key, MotionCommand(0.0, 0.0, 0.0, yaw_rate_rad_s=0.0))
        if w.robot_present(*key):
            w.kick(*key, 0.0)
            w.dribble(*key, False)

    # ------------------------------------------------------------------ receiving

    def poll(self, timeout_s: float = 0.0) -> int:
        """Handle the datagrams waiting on the three ports (up to a bound per port),
        waiting at most ``timeout_s`` for the first; returns how many were handled."""
        socks = list(self._sockets.items())
        if not socks:
            return 0
        if timeout_s > 0:
            select.select([s for _, s in socks], [], [], timeout_s)
        handled = 0
        for name, sock in socks:
            for _ in range(_MAX_DATAGRAMS_PER_TURN):
                try:
                    payload, sender = sock.recvfrom(_MAX_DATAGRAM_BYTES)
                except (BlockingIOError, InterruptedError):
                    break
                except OSError:  # e.g. ICMP port unreachable reported on a UDP socket
                    continue
                handled += 1
                reply = self.handle(name, payload)
                try:
                    sock.sendto(reply, sender)
                    self.counters.responses_sent += 1
                except OSError:
                    self.counters.send_errors += 1
        return handled

    def handle(self, port_name: str, payload: bytes) -> bytes:
        """One datagram that arrived on ``port_name`` ("control", "blue", "yellow") →
        the serialized reply (a response message, with errors when refused)."""
        c = self.counters
        if port_name == "control":
            c.received_control += 1
            return self._handle_control(payload).SerializeToString()
        if port_name not in TEAMS:
            raise ValueError(f"port_name: must be control, blue or yellow, got {port_name!r}")
        if port_name == "blue":
            c.received_blue += 1
        else:
            c.received_yellow += 1
        return self._handle_robot_control(port_name, payload).SerializeToString()

    def _handle_robot_control(self, team: str, payload: bytes) -> RobotControlResponse:
        c = self.counters
        response = RobotControlResponse()
        message = RobotControl()
        try:
            message.ParseFromString(payload)
        except (DecodeError, ValueError, TypeError, RuntimeError) as exc:
            c.decode_errors += 1
            response.errors.append(simulator_error(
                "DECODE_ERROR", f"not a RobotControl: {' '.join(str(exc).split())}"))
            return response
        c.robot_controls += 1
        w = self.world
        ball = w.ball_truth()
        for command in message.robot_commands:
            c.robot_commands += 1
            key = (team, int(command.id))
            if key not in self._kinematics:
                c.command_errors += 1
                response.errors.append(simulator_error(
                    "UNKNOWN_ROBOT", f"no {team} robot {command.id} (robots 0–"
                                     f"{self.config.team_size - 1})"))
                continue
            if not w.robot_present(*key):
                c.command_errors += 1
                response.errors.append(simulator_error(
                    "ROBOT_NOT_PRESENT", f"{team} robot {command.id} is off the field "
                                         "(teleport it with present = true)"))
                continue
            try:
                request = robot_request(command, self._kinematics[key], w.robot_estimate(*key))
                if request.motion is not None:
                    w.command(*key, request.motion)
                if request.kick_speed_mps is not None:
                    w.kick(*key, request.kick_speed_mps)
                if request.dribbler_on is not None:
                    w.dribble(*key, request.dribbler_on)
            except CommandError as exc:
                c.command_errors += 1
                response.errors.append(simulator_error(exc.code, f"{team} robot {command.id}: "
                                                                 f"{exc}"))
                continue
            except ValueError as exc:
                c.command_errors += 1
                response.errors.append(simulator_error("INVALID_COMMAND",
                                                       f"{team} robot {command.id}: {exc}"))
                continue
            if request.chip_requested:
                response.errors.append(simulator_error(
                    "CHIP_UNSUPPORTED", "a 2-D simulator cannot chip: kicked flat at "
                                        "kick_speed·cos(kick_angle)"))
            if request.motion is not None:
                self._commanded_tick[key] = w.tick
            pose = w.robot_truth(*key)
            contact = ball is not None and ball_at_dribbler(
                pose.x_m, pose.y_m, pose.theta_rad, self._front_m[key], ball.x_m, ball.y_m)
            response.feedback.add(id=int(command.id), dribbler_ball_contact=bool(contact))
        return response

    def _handle_control(self, payload: bytes) -> SimulatorResponse:
        c = self.counters
        response = SimulatorResponse()
        message = SimulatorCommand()
        try:
            message.ParseFromString(payload)
        except (DecodeError, ValueError, TypeError, RuntimeError) as exc:
            c.decode_errors += 1
            response.errors.append(simulator_error(
                "DECODE_ERROR", f"not a SimulatorCommand: {' '.join(str(exc).split())}"))
            return response
        c.simulator_commands += 1
        errors = []
        if message.HasField("config"):
            errors.append(("UNSUPPORTED", "SimulatorConfig is not supported: the field and "
                                          "robots are set on the command line"))
        if message.HasField("control"):
            control = message.control
            if control.HasField("teleport_ball"):
                errors.extend(self._teleport_ball(control.teleport_ball))
            for teleport in control.teleport_robot:
                errors.extend(self._teleport_robot(teleport))
            if control.HasField("simulation_speed"):
                errors.extend(self._set_speed(control.simulation_speed))
        for code, text in errors:
            c.simulator_errors += 1
            response.errors.append(simulator_error(code, text))
        return response

    # ------------------------------------------------------------------ control

    def _teleport_ball(self, tb: object) -> list[tuple[str, str]]:
        errors: list[tuple[str, str]] = []
        w = self.world
        ball = w.ball_truth()
        assert ball is not None
        x = tb.x if tb.HasField("x") else ball.x_m  # type: ignore[attr-defined]
        y = tb.y if tb.HasField("y") else ball.y_m  # type: ignore[attr-defined]
        vx = tb.vx if tb.HasField("vx") else 0.0  # type: ignore[attr-defined]
        vy = tb.vy if tb.HasField("vy") else 0.0  # type: ignore[attr-defined]
        for name in ("z", "vz"):
            if tb.HasField(name) and getattr(tb, name) != 0.0:  # type: ignore[attr-defined]
                errors.append(("UNSUPPORTED", f"teleport_ball.{name}: the simulator is 2-D; "
                                              "ignored"))
        for name in ("teleport_safely", "by_force"):
            if getattr(tb, name):
                errors.append(("UNSUPPORTED", f"teleport_ball.{name} is not supported; "
                                              "teleported directly"))
        try:
            w.place_ball(float(x), float(y), float(vx), float(vy))
        except ValueError as exc:
            errors.append(("INVALID_TELEPORT", f"teleport_ball: {exc}"))
        return errors

    def _teleport_robot(self, tr: object) -> list[tuple[str, str]]:
        w = self.world
        rid = tr.id  # type: ignore[attr-defined]
        team = TEAM_OF.get(rid.team)
        key = (team, int(rid.id)) if team is not None else None
        if key is None or key not in self._kinematics:
            return [("UNKNOWN_ROBOT", f"teleport_robot: no robot {rid.id} of team "
                                      f"{rid.team} (robots 0–{self.config.team_size - 1} "
                                      "of BLUE = 2 and YELLOW = 1)")]
        errors: list[tuple[str, str]] = []
        if tr.by_force:  # type: ignore[attr-defined]
            errors.append(("UNSUPPORTED", "teleport_robot.by_force is not supported; "
                                          "teleported directly"))
        if tr.HasField("present") and not tr.present:  # type: ignore[attr-defined]
            self._stop_robot(key)
            self._commanded_tick.pop(key, None)
            w.set_robot_present(*key, False)
            return errors
        pose = w.robot_truth(*key)
        x = tr.x if tr.HasField("x") else pose.x_m  # type: ignore[attr-defined]
        y = tr.y if tr.HasField("y") else pose.y_m  # type: ignore[attr-defined]
        th = (tr.orientation if tr.HasField("orientation")  # type: ignore[attr-defined]
              else pose.theta_rad)
        moved = any(tr.HasField(n) for n in ("x", "y", "orientation", "v_x", "v_y",  # type: ignore[attr-defined]
                                             "v_angular"))
        try:
            if moved or not w.robot_present(*key):
                w.teleport_robot(*key, float(x), float(y), float(th), float(tr.v_x),  # type: ignore[attr-defined]
                                 float(tr.v_y), float(tr.v_angular))  # type: ignore[attr-defined]
                self._stop_robot(key)
                self._commanded_tick.pop(key, None)
        except ValueError as exc:
            errors.append(("INVALID_TELEPORT", f"teleport_robot {key[0]} {key[1]}: {exc}"))
            return errors
        if tr.HasField("present") and tr.present:  # type: ignore[attr-defined]
            w.set_robot_present(*key, True)
        return errors

    def _set_speed(self, speed: float) -> list[tuple[str, str]]:
        if not (math.isfinite(speed) and 0.0 <= speed <= 1000.0):
            return [("INVALID_SPEED", f"simulation_speed must be in [0, 1000], got {speed!r}")]
        self._reanchor()
        if speed == 0.0:
            self.paused = True
        else:
            self.paused = False
            self.speed = float(speed)
        return []

    # ------------------------------------------------------------------ running

    def _reanchor(self) -> None:
        self._anchor_wall = time.monotonic()
        self._anchor_tick = self.world.tick

    def due_tick(self, now_s: float) -> int:
        """The tick the schedule says the world should have reached at monotonic time
        ``now_s`` (as fast as possible or paused: the present tick)."""
        if self.speed is None or self.paused:
            return self.world.tick
        return self._anchor_tick + math.floor((now_s - self._anchor_wall) * self.speed
                                              * BASE_RATE_HZ)

    def run(self, duration_s: float | None = None,
            should_stop: Callable[[], bool] = lambda: False) -> None:
        """Serve until ``duration_s`` of simulated time have passed (None: until
        ``should_stop()`` is true), reading datagrams between camera frames."""
        w = self.world
        end_tick = None if duration_s is None else w.tick + ticks_for(duration_s)
        self._reanchor()
        frame = CAMERA_PERIOD_TICKS
        while not should_stop():
            if end_tick is not None and w.tick >= end_tick:
                break
            if self.speed is None and not self.paused:
                self.poll(0.0)
                w.step(frame if end_tick is None else min(frame, end_tick - w.tick))
                continue
            now = time.monotonic()
            due = self.due_tick(now)
            if self.paused or due < w.tick + frame:
                # wait for the next frame's time, or a datagram, whichever comes first
                if self.paused:
                    wait = 0.05
                else:
                    wait = (w.tick + frame - due) / (self.speed * BASE_RATE_HZ)  # type: ignore[operator]
                self.poll(min(0.05, max(0.0, wait)))
                continue
            if (due - w.tick) / BASE_RATE_HZ / (self.speed or 1.0) > self.config.max_lag_s:
                self.counters.schedule_resets += 1  # behind: drop the backlog
                self._reanchor()
            self.poll(0.0)
            w.step(frame if end_tick is None else min(frame, end_tick - w.tick))


__all__ = [
    "VISION_MESSAGE_TYPE",
    "PacketSink",
    "ServerConfig",
    "ServerCounters",
    "SimServer",
    "bind_udp",
    "default_positions",
]
