"""The game controller's ``Referee`` message → the :class:`strategy.types.RefereeState`
the team plays by.

The conversion itself is :func:`strategy.referee.wire.referee_state` (shared with our
referee's publisher): the league's stages and commands onto ours, what our team has no
play for onto STOP (ball placement, penalties) or HALT (timeouts), µs → s, mm → m.
:func:`referee_state` here stamps it with the world-state time and the client's own
``ball_in_play``.

``ball_in_play`` is not in the message (each team decides it from vision): :class:`BallInPlay`
sets it at once for FORCE_START and once the ball has moved 0.05 m from where it lay when
a NORMAL_START or DIRECT_FREE_* command began (rules: a kicked ball is in play once it
moved 0.05 m).

Silence: :class:`RefereeWatch` turns the newest message into the state the team plays by,
and when no message arrived for ``timeout_s`` (1 s; or none yet) it says HALT — robots
stop — as a real field's robots must when the game controller's link is lost.
"""

from __future__ import annotations

import math
from dataclasses import replace

from sslproto.messages import Referee
from strategy.referee.wire import referee_state as wire_referee_state
from strategy.types import BallObservation, Command, RefereeState, Stage

BALL_IN_PLAY_DISTANCE_M = 0.05
"""A restarted ball is in play once it moved this far (rules), m."""
REFEREE_TIMEOUT_S = 1.0
"""Without a Referee message for this long the client assumes HALT, s."""

def referee_state(msg: Referee, t_s: float, ball_in_play: bool = False) -> RefereeState:
    """The :class:`RefereeState` of one message (:func:`strategy.referee.wire.referee_state`)
    at time ``t_s`` (s) with the given ``ball_in_play``."""
    return replace(wire_referee_state(msg), t_s=float(t_s), ball_in_play=bool(ball_in_play))


class BallInPlay:
    """Whether the ball is in play under the current command (module docstring)."""

    def __init__(self) -> None:
        self._counter: int | None = None
        self._start: tuple[float, float] | None = None
        self._in_play = False

    def update(self, command: Command, command_counter: int,
               ball: BallObservation | None) -> bool:
        """In play after this frame?"""
        if command_counter != self._counter:
            self._counter = command_counter
            self._start = None if ball is None else (ball.x_m, ball.y_m)
            self._in_play = command is Command.FORCE_START
        if command in (Command.HALT, Command.STOP) or command.name.startswith("PREPARE"):
            self._in_play = False
        elif command is Command.FORCE_START:
            self._in_play = True
        elif not self._in_play and ball is not None:
            if self._start is None:
                self._start = (ball.x_m, ball.y_m)
            moved = math.hypot(ball.x_m - self._start[0], ball.y_m - self._start[1])
            self._in_play = moved >= BALL_IN_PLAY_DISTANCE_M
        return self._in_play


class RefereeWatch:
    """The newest Referee message, and the state the team plays by (module docstring).

    Args:
        timeout_s: silence after which the state is HALT, s.
    """

    def __init__(self, timeout_s: float = REFEREE_TIMEOUT_S) -> None:
        self.timeout_s = float(timeout_s)
        self.message: Referee | None = None
        self.received_s = -math.inf
        self.ball_in_play = BallInPlay()

    def receive(self, msg: Referee, now_s: float) -> None:
        """A message arrived at ``now_s`` (any monotonic clock, s); an older one than held
        (a lower ``packet_timestamp``) is ignored."""
        held = self.message
        if held is not None and msg.packet_timestamp < held.packet_timestamp:
            return
        self.message = msg
        self.received_s = float(now_s)

    def stale(self, now_s: float) -> bool:
        """True when no message arrived within ``timeout_s`` before ``now_s``."""
        return now_s - self.received_s > self.timeout_s

    def blue_on_positive_half(self) -> bool:
        """The newest message's ``blue_team_on_positive_half`` (False without one)."""
        m = self.message
        return bool(m is not None and m.HasField("blue_team_on_positive_half")
                    and m.blue_team_on_positive_half)

    def state(self, now_s: float, t_s: float, ball: BallObservation | None) -> RefereeState:
        """What the team plays by at ``now_s`` (clock of :meth:`receive`); ``t_s`` is the
        world-state time it is stamped with, ``ball`` the ball seen (for ball_in_play)."""
        if self.message is None or self.stale(now_s):
            # A counter of our own (negative, unlike any real one), so the team notices
            # the change to HALT and, when messages resume, the change back.
            counter = -1 if self.message is None else -1 - int(self.message.command_counter)
            stage = (Stage.NORMAL_FIRST_HALF_PRE if self.message is None
                     else wire_referee_state(self.message).stage)
            return RefereeState(t_s=float(t_s), stage=stage, command=Command.HALT,
                                command_counter=counter)
        state = wire_referee_state(self.message)
        in_play = self.ball_in_play.update(state.command, state.command_counter, ball)
        return replace(state, t_s=float(t_s), ball_in_play=in_play)


__all__ = [
    "BALL_IN_PLAY_DISTANCE_M",
    "REFEREE_TIMEOUT_S",
    "BallInPlay",
    "RefereeWatch",
    "referee_state",
]
