"""``smallsize sim serve``: our simulator as an SSL simulator, with our referee in the loop.

Wires :class:`sim2d.server.SimServer` (the simulation protocol, vision publishing) with
what sim2d may not import (DESIGN.md §8): the kick-off formation of
:mod:`experiments.formation`, and with ``referee`` our automatic referee
(:class:`strategy.referee.Referee`) publishing the league's ``Referee`` messages.

The referee in the loop (:class:`RefereeLoop`), every camera frame (60 Hz of simulated
time):

1. the world model observes the present robots and the ball (truth + noise + latency,
   :class:`experiments.worlds.FastWorldModel`, as in the in-process match);
2. the referee updates on that observation;
3. STOP with a placement spot: the server puts the ball there
   (:class:`experiments.placement.BallPlacer`, as the in-process match runner does: our
   teams do not place the ball themselves);
4. a ``Referee`` message (:func:`strategy.referee.wire.referee_message`) goes to the
   referee address when the command changes and otherwise every
   :data:`REFEREE_EVERY_FRAMES` frames (10 Hz); it carries the game events recorded since
   the last command (the reason for it), ``command_timestamp`` of that command, and
   ``next_command`` NORMAL_START during PREPARE_KICKOFF_*. Timestamps map the simulated
   time onto the wall clock as the vision does (``epoch + simulated time``).

``estimates`` (on by default, ``224.5.23.2:10040``): every frame each robot's true heading
and the one its estimator holds (``HeadingEstimates``, our own message, not recorded),
for ``smallsize view`` (docs/viewer.md).

``record``: every published packet (vision as type 4, referee as type 3) is written to an
SSL log file (:class:`sslproto.logfile.LogWriter`, atomic: a temporary file renamed on
close). The run ends after ``duration_s`` of simulated time or when ``should_stop()``
is true (the CLI's Ctrl-C); either way the log is closed — what was recorded is kept.
"""

from __future__ import annotations

import contextlib
import math
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from experiments.formation import kickoff_formation
from experiments.placement import BallPlacer
from experiments.worlds import FastWorldModel
from sim2d.server import ServerConfig, SimServer
from sim2d.world import World
from sslproto.defaults import ESTIMATES, REFEREE, SIMULATOR_VISION
from sslproto.logfile import LogWriter, MessageType
from sslproto.udp import LOOPBACK_INTERFACE, Address, PortInUseError, UdpSender
from strategy.referee import Referee, RefereeConfig
from strategy.referee.wire import TeamDetails, referee_message
from strategy.types import Command, GameEvent, RefereeState
from vision.field import TEAMS, Field

DIVISIONS = {"B": Field.division_b, "A": Field.division_a}
"""Division letter → field."""
REFEREE_EVERY_FRAMES = 6
"""Referee messages between command changes: one every 6 camera frames (10 Hz)."""
HALF_DURATION_S = 300.0
"""Each half of a served match, s (the rules' 5 minutes)."""
_SEED_TAG = 0x524546  # "REF": the referee's world model apart from the server's streams
_KICKOFF = (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW)


@dataclass(frozen=True)
class ServeOptions:
    """What ``sim serve`` runs.

    Attributes:
        division: "B" (6 robots a team) or "A" (11).
        seed: seeds the world, the vision noise and the referee's world model.
        speed: simulated s per wall s, or None for as fast as possible.
        vision: vision address (multicast group or unicast).
        control_port, blue_port, yellow_port: the simulation protocol's ports.
        referee: run our automatic referee and publish its messages.
        referee_address: where the referee messages go.
        record: SSL log file to write every published packet to, or None.
        duration_s: simulated seconds to serve, or None until stopped.
        multicast_interface, ttl: where multicast leaves, and how far it goes.
        listen_host: the address the ports are bound to.
        mode: the robots' heading estimator.
        controller: "python" or "firmware" (the C99 controller in the loop).
        estimates: where each frame's true and believed headings go (our own
            ``HeadingEstimates``, for ``smallsize view``), or None for none.
    """

    division: str = "B"
    seed: int = 0
    speed: float | None = 1.0
    vision: Address = SIMULATOR_VISION
    control_port: int = 10300
    blue_port: int = 10301
    yellow_port: int = 10302
    referee: bool = True
    referee_address: Address = REFEREE
    record: Path | None = None
    duration_s: float | None = None
    multicast_interface: str = LOOPBACK_INTERFACE
    ttl: int = 0
    listen_host: str = "127.0.0.1"
    mode: str = "fusion"
    controller: str = "python"
    estimates: Address | None = ESTIMATES

    def field(self) -> Field:
        """The division's field."""
        return DIVISIONS[self.division]()

    def server_config(self) -> ServerConfig:
        """The simulator server's configuration."""
        return ServerConfig(field=self.field(), seed=self.seed, speed=self.speed,
                            vision=self.vision, multicast_interface=self.multicast_interface,
                            ttl=self.ttl, listen_host=self.listen_host,
                            control_port=self.control_port, blue_port=self.blue_port,
                            yellow_port=self.yellow_port, mode=self.mode,
                            controller=self.controller, estimates=self.estimates)


def kickoff_positions(field_: Field, n: int) -> dict[tuple[str, int], tuple[float, float, float]]:
    """Start pose of every robot: the in-process match's kick-off formation."""
    return {(team, rid): pose for team in TEAMS
            for rid, pose in enumerate(kickoff_formation(field_, team, n))}


class LogSink:
    """:class:`sim2d.server.PacketSink` writing an SSL log file (see :class:`LogWriter`)."""

    def __init__(self, writer: LogWriter) -> None:
        self.writer = writer

    def packet(self, message_type: int, payload: bytes, time_ns: int) -> None:
        """Append one record (receive time = send time, ns since the unix epoch)."""
        self.writer.write(time_ns, message_type, payload)


class _PresentView:
    """What a world model reads of the served world: the robots on the field only."""

    def __init__(self, server: SimServer) -> None:
        self._server = server

    @property
    def time_s(self) -> float:
        return self._server.world.time_s

    def robot_poses(self) -> list[tuple[str, int, float, float, float]]:
        return self._server.present_poses()

    def ball_truth(self) -> object:
        return self._server.world.ball_truth()


class RefereeLoop:
    """Our referee on the served world, publishing ``Referee`` messages (module docstring).

    Args:
        server: the simulator server (its world, clock and recorder).
        sender: where the messages go.
        half_duration_s: each half, s.
        division: "B" or "A" (the referee's thresholds).
        seed: seeds the referee's world model.
    """

    def __init__(self, server: SimServer, sender: UdpSender | None,
                 half_duration_s: float = HALF_DURATION_S, division: str = "B",
                 seed: int = 0) -> None:
        self.server = server
        self.sender = sender
        config = RefereeConfig.division_a() if division == "A" else RefereeConfig()
        self.referee = Referee(server.field, half_duration_s=half_duration_s, config=config)
        rng = np.random.default_rng(np.random.SeedSequence([seed, _SEED_TAG]))
        self.world_model = FastWorldModel(server.field, rng)
        self.placer = BallPlacer()
        self.view = _PresentView(server)
        self.teams = {t: TeamDetails(name=t.capitalize(), goalkeeper=0) for t in TEAMS}
        self.last: RefereeState | None = None
        self.messages = 0
        self._frames = 0
        self._counter = -1
        self._command_time_s = 0.0
        self._reason: list[GameEvent] = []
        self.events: list[GameEvent] = []

    def __call__(self, server: SimServer) -> None:
        """One camera frame (a :meth:`SimServer.add_frame_hook` hook)."""
        state = self.world_model.observe(self.view)  # type: ignore[arg-type]
        ref = self.referee.update(state)
        new = self.referee.drain_events()
        self.events.extend(new)
        changed = ref.command_counter != self._counter
        if changed:
            self._counter = ref.command_counter
            self._command_time_s = server.world.time_s
            self._reason = list(new)
        else:
            self._reason.extend(new)
        self.last = ref
        world: World = server.world
        if ref.command is Command.STOP and ref.ball_placement_xy is not None:
            self.placer.place(world, ref.ball_placement_xy)
        else:
            self.placer.reset()
        if changed or self._frames % REFEREE_EVERY_FRAMES == 0:
            self.publish(ref)
        self._frames += 1

    def publish(self, ref: RefereeState) -> None:
        """Send (and record) the message of ``ref``."""
        epoch = self.server.epoch_s
        now_s = epoch + self.server.world.time_s
        msg = referee_message(
            ref, packet_timestamp_us=round(now_s * 1e6),
            command_timestamp_us=round((epoch + self._command_time_s) * 1e6),
            blue=self.teams["blue"], yellow=self.teams["yellow"], events=self._reason,
            next_command=Command.NORMAL_START if ref.command in _KICKOFF else None,
            epoch_s=epoch)
        payload = msg.SerializeToString()
        if self.sender is not None:
            self.server.emit(self.sender, MessageType.SSL_REFBOX_2013, payload)
        elif self.server.recorder is not None:
            self.server.recorder.packet(MessageType.SSL_REFBOX_2013, payload, time.time_ns())
        self.messages += 1


@dataclass(frozen=True)
class ServeResult:
    """What a served run did: simulated time, wall time, counters, referee messages,
    the recording (path and packets) and the last referee state."""

    sim_time_s: float
    wall_time_s: float
    counters: dict[str, int]
    referee_messages: int
    record: Path | None
    recorded: int
    last_command: str | None
    score: tuple[int, int]

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf


def serve(options: ServeOptions, should_stop: Callable[[], bool] = lambda: False,
          on_ready: Callable[[SimServer], None] | None = None) -> ServeResult:
    """Run ``sim serve`` (module docstring) until ``duration_s`` or ``should_stop()``.

    Raises :class:`sslproto.udp.PortInUseError` when a port is taken, OSError when a
    socket or the log cannot be opened (before anything is served).
    """
    field_ = options.field()
    n = field_.team_count_max
    writer = None
    referee_sender = None
    loop = None
    t0 = time.perf_counter()
    server = SimServer(options.server_config(), kickoff_positions(field_, n))
    try:
        if options.record is not None:  # after the ports: a taken port leaves no file
            writer = LogWriter(options.record, overwrite=True)
            server.recorder = LogSink(writer)
        if options.referee:
            referee_sender = UdpSender(options.referee_address, options.multicast_interface,
                                       options.ttl)
            loop = RefereeLoop(server, referee_sender, division=options.division,
                               seed=options.seed)
            server.add_frame_hook(loop)
        if on_ready is not None:
            on_ready(server)
        t0 = time.perf_counter()
        server.run(options.duration_s, should_stop)
    finally:
        wall = time.perf_counter() - t0
        server.close()
        if referee_sender is not None:
            referee_sender.close()
        if writer is not None:
            writer.close()  # what was recorded is kept, also after an interrupt
    last = loop.last if loop is not None else None
    return ServeResult(
        sim_time_s=server.world.time_s, wall_time_s=wall, counters=server.counters.as_dict(),
        referee_messages=loop.messages if loop is not None else 0,
        record=options.record, recorded=writer.records_written if writer is not None else 0,
        last_command=last.command.value if last is not None else None,
        score=(last.blue_goals, last.yellow_goals) if last is not None else (0, 0))


@contextlib.contextmanager
def _stop_on_signals() -> Iterator[Callable[[], bool]]:
    """SIGINT and SIGTERM set a flag the serve loop checks (it then ends its frame, closes
    the sockets and finalises the log) instead of raising KeyboardInterrupt mid-write."""
    caught: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield lambda: False
        return

    def hold(signum: int, frame: object) -> None:
        caught.append(signum)

    previous = {sig: signal.signal(sig, hold) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield lambda: bool(caught)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


EXIT_INTERRUPTED = 130


def _recorded(result: ServeResult) -> str:
    if result.record is None:
        return "nothing recorded"
    return f"{result.recorded} packets recorded to {result.record} (finalised)"


def run_cli(options: ServeOptions) -> int:
    """``smallsize sim serve``: serve, print one line at the start (where everything is)
    and one at the end; exit status 0, 2 (a port taken, a socket that cannot be opened:
    one line) or 130 after Ctrl-C / SIGTERM (one line; the log is finalised)."""
    prog = "smallsize sim serve"

    def ready(server: SimServer) -> None:
        pace = "max speed" if options.speed is None else f"speed {options.speed:g}"
        referee = (f"; referee -> {options.referee_address}" if options.referee
                   else "; no referee")
        if options.estimates is not None:
            referee += f"; estimates -> {options.estimates}"
        print(f"serving Division {options.division} ({server.config.team_size} v "
              f"{server.config.team_size}, {pace}): control {server.port('control')}, blue "
              f"{server.port('blue')}, yellow {server.port('yellow')} on {options.listen_host}; "
              f"vision -> {options.vision}{referee}", flush=True)

    with _stop_on_signals() as stopped:
        try:
            result = serve(options, stopped, on_ready=ready)
        except PortInUseError as exc:
            print(f"{prog}: {exc.strerror}", file=sys.stderr)
            return 2
        except OSError as exc:
            print(f"{prog}: {' '.join(str(exc.strerror or exc).split())}", file=sys.stderr)
            return 2
        interrupted = stopped()
    c = result.counters
    summary = (f"{result.sim_time_s:.2f} s simulated in {result.wall_time_s:.2f} s "
               f"({result.real_time_factor:.1f}x): {c['frames']} frames, "
               f"{c['robot_commands']} robot commands ({c['command_errors']} refused), "
               f"{c['simulator_commands']} simulator commands, {c['decode_errors']} "
               f"undecodable datagrams, {result.referee_messages} referee messages; "
               f"{_recorded(result)}")
    if interrupted:
        print(f"{prog}: interrupted after {summary}", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"served {summary}")
    return 0


__all__ = [
    "DIVISIONS",
    "EXIT_INTERRUPTED",
    "REFEREE_EVERY_FRAMES",
    "LogSink",
    "RefereeLoop",
    "ServeOptions",
    "ServeResult",
    "kickoff_positions",
    "run_cli",
    "serve",
]
