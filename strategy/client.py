"""Our team AI as a network client: vision and referee in, robot commands out.

    SSL_WrapperPacket (detection, geometry) ─→ CameraMerge ─→ NetworkWorldModel ─→ WorldState ┐
    Referee ─→ RefereeWatch ─→ RefereeState ─────────────────────────────────────────────────┤
                                                                     strategy.team.Team.step ←┘
    RobotAction ─→ RobotCommand (MoveLocalVelocity, kick, dribbler) ─→ RobotControl ─→ simulator
    RobotControlResponse (errors, dribbler contact) ←─ simulator (read without blocking)

Any source of the league's packets will do: our ``sim serve`` or ``vision serve``, grSim,
the ER-Force simulator, a real field's SSL-Vision and game controller.

:class:`TeamClient` is the logic, without sockets or clocks of its own: feed it packets
(:meth:`~TeamClient.on_vision`, :meth:`~TeamClient.on_referee`,
:meth:`~TeamClient.on_feedback`) and ask it every strategy period
(:meth:`~TeamClient.tick`) for the ``RobotControl`` to send. :func:`run_team_client` is
the loop that does that over UDP.

Each tick with new detection frames since the last one:

1. the cameras' newest frames are merged (:mod:`strategy.client_merge`) and filtered into
   a :class:`~strategy.types.WorldState` (:mod:`strategy.client_world`);
2. the field comes from the geometry packets (:func:`vision.wire.field_from_geometry`);
   until one has arrived the client waits up to ``geometry_wait_s`` (1 s), then plays
   on ``default_field`` (Division B);
3. the newest Referee message becomes a :class:`~strategy.types.RefereeState`
   (:mod:`strategy.client_referee`); **without a message for 1 s (or none yet) the
   client assumes HALT**: every robot gets a zero-velocity command, kicker and dribbler
   off. HALT from the game controller does the same; the team AI is not asked;
4. the sides come from ``blue_team_on_positive_half``: when it puts our team's goal at
   +x the team AI sees the field turned by 180° and its actions are turned back;
5. :class:`strategy.team.Team` answers; each of our robots seen gets one
   ``RobotCommand`` (:func:`strategy.client_wire.robot_command`: ``forward = vy``,
   ``left = −vx``, the angular rate from a bounded P-controller on the observed heading);
   under STOP the commanded speed is also capped at ``stop_speed_mps`` (1.4 m/s, below
   the rules' 1.5 m/s).

Ticks without new frames send nothing, unless vision has been silent for
``vision_timeout_s`` (0.2 s): then the robots last seen get stop commands, so a robot
never drives on blind.

Robots: the team plays with the ids of its robots seen so far (at most the field's
``team_count_max``, and the team AI's limit); a new id rebuilds the team AI.
"""

from __future__ import annotations

import math
import select
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sslproto.defaults import REFEREE, SIMULATOR_BLUE_PORT, SIMULATOR_VISION, SIMULATOR_YELLOW_PORT
from sslproto.messages import (
    DecodeError,
    Referee,
    RobotControl,
    RobotControlResponse,
    SSL_WrapperPacket,
)
from sslproto.udp import LOOPBACK_INTERFACE, MAX_DATAGRAM_BYTES, Address, UdpReceiver
from strategy.client_merge import CameraMerge
from strategy.client_referee import REFEREE_TIMEOUT_S, RefereeWatch
from strategy.client_wire import ControlConfig, camera_frame, robot_command, stop_command
from strategy.client_world import NetworkWorldModel, turned_action, turned_state
from strategy.navigation import NavConfig
from strategy.team import MAX_FIELD_PLAYERS, Team
from strategy.types import Command, RefereeState, RobotObservation, WorldState, other_team
from vision.field import Field
from vision.wire import field_from_geometry

STOP_SPEED_MPS = 1.4
"""Cap of the commanded speed under STOP, m/s (rules: 1.5 m/s; a margin for tracking)."""


def default_control_address(team: str) -> Address:
    """The simulator's port of ``team`` on this host: 127.0.0.1:10301 (blue) / 10302."""
    other_team(team)  # validates
    return Address("127.0.0.1", SIMULATOR_BLUE_PORT if team == "blue" else SIMULATOR_YELLOW_PORT)


@dataclass(frozen=True)
class ClientConfig:
    """How the team client plays and where it listens and sends.

    Attributes:
        team: "blue" or "yellow".
        vision_address: detection and geometry packets (multicast group or unicast).
        referee_address: the game controller's Referee messages.
        control_address: the simulator's team port (None: 127.0.0.1 and the team's
            default port, :func:`default_control_address`).
        interface: IPv4 address of the interface multicast groups are joined on.
        period_s: strategy period, s (60 Hz).
        latency_s: vision delay the navigators advance what they see by, s.
        vision_timeout_s: vision silence after which the robots get stop commands, s.
        referee_timeout_s: referee silence after which the client assumes HALT, s.
        geometry_wait_s: how long to wait for a geometry packet before playing on
            ``default_field``, s.
        default_field: the field without a geometry packet.
        stop_speed_mps: speed cap under STOP, m/s.
        control: RobotAction → RobotCommand settings.
        mode: the heading estimator our robots run onboard (``robot_ctrl`` modes; a
            simulator's robots are configured on the simulator's side, so for a
            simulator this only labels the run).
        seed: seeds the team AI's navigators.
    """

    team: str
    vision_address: Address = SIMULATOR_VISION
    referee_address: Address = REFEREE
    control_address: Address | None = None
    interface: str = LOOPBACK_INTERFACE
    period_s: float = 1.0 / 60.0
    latency_s: float = 2.0 / 60.0
    vision_timeout_s: float = 0.2
    referee_timeout_s: float = REFEREE_TIMEOUT_S
    geometry_wait_s: float = 1.0
    default_field: Field = field(default_factory=Field.division_b)
    stop_speed_mps: float = STOP_SPEED_MPS
    control: ControlConfig = field(default_factory=ControlConfig)
    mode: str = "fusion"
    seed: int = 0

    def __post_init__(self) -> None:
        other_team(self.team)
        for name in ("period_s", "vision_timeout_s", "referee_timeout_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name}: must be > 0, got {value!r}")
        for name in ("latency_s", "geometry_wait_s", "stop_speed_mps"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name}: must be >= 0, got {value!r}")

    @property
    def control_target(self) -> Address:
        """Where the RobotControl datagrams go."""
        return self.control_address or default_control_address(self.team)


@dataclass
class ClientStats:
    """Counts of one client run."""

    ticks: int = 0
    vision_packets: int = 0
    geometry_packets: int = 0
    referee_packets: int = 0
    feedback_packets: int = 0
    bad_packets: int = 0
    controls_sent: int = 0
    send_errors: int = 0
    simulator_errors: int = 0


class TeamClient:
    """The team client's logic (module docstring); no sockets, no clock of its own.

    ``now_s`` arguments are one monotonic clock (any origin), s.
    """

    def __init__(self, config: ClientConfig) -> None:
        self.config = config
        self.team = config.team
        self.merge = CameraMerge(window_s=config.period_s)
        self.world = NetworkWorldModel()
        self.referee = RefereeWatch(config.referee_timeout_s)
        self.stats = ClientStats()
        self.field: Field | None = None
        self.team_ai: Team | None = None
        self.dribbler_contact: dict[int, bool] = {}
        """Per robot id: the simulator's last ``dribbler_ball_contact`` feedback."""
        self.last_state: WorldState | None = None
        self.last_referee: RefereeState | None = None
        self._started_s: float | None = None
        self._new_frames = 0
        self._last_vision_s = -math.inf
        self._known: set[int] = set()

    # ------------------------------------------------------------------ inputs

    def on_vision(self, packet: SSL_WrapperPacket, now_s: float) -> None:
        """A vision packet arrived (detection and/or geometry)."""
        self.stats.vision_packets += 1
        if packet.HasField("geometry"):
            self.stats.geometry_packets += 1
            try:
                f = field_from_geometry(packet.geometry.field)
            except ValueError:
                self.stats.bad_packets += 1
            else:
                if f != self.field:
                    self.field = f
                    self.team_ai = None  # rebuilt on the new field
        if packet.HasField("detection") and self.merge.add(camera_frame(packet.detection)):
            self._new_frames += 1
            self._last_vision_s = float(now_s)

    def on_referee(self, msg: Referee, now_s: float) -> None:
        """A Referee message arrived."""
        self.stats.referee_packets += 1
        self.referee.receive(msg, now_s)

    def on_feedback(self, msg: RobotControlResponse) -> None:
        """The simulator's answer to our commands (errors counted, dribbler contact kept)."""
        self.stats.feedback_packets += 1
        self.stats.simulator_errors += len(msg.errors)
        for fb in msg.feedback:
            if fb.HasField("dribbler_ball_contact"):
                self.dribbler_contact[int(fb.id)] = bool(fb.dribbler_ball_contact)

    # -------------------------------------------------------------------- tick

    def _stop_all(self) -> RobotControl | None:
        if not self._known:
            return None
        control = RobotControl()
        control.robot_commands.extend(stop_command(rid) for rid in sorted(self._known))
        return control

    def _team_ai(self, play_field: Field, ours: list[RobotObservation]) -> Team:
        cap = min(play_field.team_count_max, MAX_FIELD_PLAYERS + 1)
        seen = sorted({r.robot_id for r in ours} | set(self.team_ai.robot_ids
                                                      if self.team_ai is not None else ()))
        ids = seen[:cap] if seen else list(range(cap))
        if self.team_ai is None or tuple(ids) != self.team_ai.robot_ids:
            nav = NavConfig(frame_period_s=self.config.period_s,
                            latency_s=self.config.latency_s)
            self.team_ai = Team(self.team, play_field, ids,
                                rng=np.random.default_rng(self.config.seed), nav_config=nav)
        return self.team_ai

    def tick(self, now_s: float) -> RobotControl | None:
        """The RobotControl to send now, or None (nothing new to say)."""
        cfg = self.config
        self.stats.ticks += 1
        if self._started_s is None:
            self._started_s = float(now_s)
        if self._new_frames == 0:
            if now_s - self._last_vision_s > cfg.vision_timeout_s:
                return self._stop_all()
            return None
        self._new_frames = 0
        merged = self.merge.merged()
        assert merged is not None
        state = self.world.update(merged)
        self.last_state = state
        ours = list(state.team(self.team))
        self._known |= {r.robot_id for r in ours}
        play_field = self.field
        if play_field is None:
            if now_s - self._started_s < cfg.geometry_wait_s:
                return self._stop_all()
            play_field = cfg.default_field
        team_ai = self._team_ai(play_field, ours)
        # The team AI plays with blue at −x (yellow at +x): when the referee puts blue on
        # the positive half, both teams' sides are swapped and the field is turned.
        turned = self.referee.blue_on_positive_half()
        seen_by_ai = turned_state(state) if turned else state
        ref = self.referee.state(now_s, state.t_s, seen_by_ai.ball)
        if turned and ref.ball_placement_xy is not None:
            x, y = ref.ball_placement_xy
            ref = _with_placement(ref, (-x, -y))
        self.last_referee = ref
        control = RobotControl()
        if ref.command is Command.HALT:
            control.robot_commands.extend(stop_command(r.robot_id) for r in ours)
            return control
        actions = team_ai.step(seen_by_ai, ref)
        cap = cfg.stop_speed_mps if ref.command is Command.STOP else None
        for me in ours:
            action = actions.get(me.robot_id)
            if action is None:
                control.robot_commands.append(stop_command(me.robot_id))
                continue
            if turned:
                action = turned_action(action)
            control.robot_commands.append(robot_command(me.robot_id, action, me.theta_rad,
                                                        cfg.control, cap))
        return control

    def stop_commands(self) -> RobotControl | None:
        """Stop commands for every robot seen so far (for shutting down), or None."""
        return self._stop_all()


def _with_placement(ref: RefereeState, xy: tuple[float, float]) -> RefereeState:
    from dataclasses import replace

    return replace(ref, ball_placement_xy=xy)


# ---------------------------------------------------------------- the network


class ControlLink:
    """The UDP link to a simulator's team port: sends RobotControl, reads the answers
    without blocking (the answers come back to this socket's port)."""

    def __init__(self, address: Address) -> None:
        self.address = address
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        self._socket.setblocking(False)

    def fileno(self) -> int:
        """The socket's descriptor (for ``select``)."""
        return self._socket.fileno()

    def send(self, control: RobotControl) -> None:
        """Send one RobotControl datagram (raises OSError when it cannot)."""
        self._socket.sendto(control.SerializeToString(), (self.address.host, self.address.port))

    def receive(self) -> bytes | None:
        """One waiting answer, or None."""
        try:
            payload, _ = self._socket.recvfrom(MAX_DATAGRAM_BYTES)
        except (BlockingIOError, ConnectionRefusedError):
            return None
        return payload

    def close(self) -> None:
        """Close the socket."""
        self._socket.close()


MAX_DATAGRAMS_PER_WAKE = 256
"""Datagrams read from one socket before the loop looks at the clock again."""


def run_team_client(config: ClientConfig, duration_s: float | None = None,
                    clock: Callable[[], float] = time.monotonic,
                    on_tick: Callable[[TeamClient, RobotControl | None], None] | None = None
                    ) -> ClientStats:
    """Play over UDP until ``duration_s`` (None: until interrupted); returns the counts.

    Ticks run every ``config.period_s`` on ``clock`` (``start + k·period``, no drift);
    between ticks the loop waits in ``select`` for datagrams and reads what arrived.
    Undecodable datagrams are counted and dropped. On the way out (the end, Ctrl-C, an
    error) the robots seen get stop commands and the sockets close.

    Raises:
        sslproto.udp.PortInUseError: the vision or referee address is taken (unicast).
    """
    client = TeamClient(config)
    receivers: list[UdpReceiver] = []
    link = ControlLink(config.control_target)
    try:
        vision = UdpReceiver(config.vision_address, config.interface)
        receivers.append(vision)
        referee = UdpReceiver(config.referee_address, config.interface)
        receivers.append(referee)
        start = clock()
        k = 0
        while duration_s is None or clock() - start < duration_s:
            k += 1
            next_tick = start + k * config.period_s
            while True:
                wait = next_tick - clock()
                if wait <= 0.0:
                    break
                ready, _, _ = select.select([vision, referee, link], [], [], wait)
                for source in ready:
                    _drain(client, source, vision, referee, link, clock)
            control = client.tick(clock())
            if control is not None and len(control.robot_commands):
                try:
                    link.send(control)
                    client.stats.controls_sent += 1
                except OSError:
                    client.stats.send_errors += 1
            if on_tick is not None:
                on_tick(client, control)
    finally:
        final = client.stop_commands()
        if final is not None:
            try:
                link.send(final)
            except OSError:
                client.stats.send_errors += 1
        link.close()
        for r in receivers:
            r.close()
    return client.stats


def _drain(client: TeamClient, source: object, vision: UdpReceiver, referee: UdpReceiver,
           link: ControlLink, clock: Callable[[], float]) -> None:
    for _ in range(MAX_DATAGRAMS_PER_WAKE):
        if source is link:
            payload = link.receive()
        else:
            assert isinstance(source, UdpReceiver)
            datagram = source.receive(0.0)
            payload = None if datagram is None else datagram.payload
        if payload is None:
            return
        try:
            if source is vision:
                client.on_vision(SSL_WrapperPacket.FromString(payload), clock())
            elif source is referee:
                client.on_referee(Referee.FromString(payload), clock())
            else:
                client.on_feedback(RobotControlResponse.FromString(payload))
        except (DecodeError, ValueError):
            client.stats.bad_packets += 1


__all__ = [
    "STOP_SPEED_MPS",
    "ClientConfig",
    "ClientStats",
    "ControlLink",
    "TeamClient",
    "default_control_address",
    "run_team_client",
]
