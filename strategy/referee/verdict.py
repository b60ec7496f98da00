"""What a detector reports each frame, and the command groups the referee reasons with.

A detector never changes the game itself: it answers with a :class:`Verdict`
(the events it found, the teams that fouled, the call it makes) and the
engine carries that out through the game controller.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from typing import Generic, TypeVar

from strategy.types import Command, GameEvent
from vision.field import Point

EPS_S = 1e-9
"""Tolerance on time comparisons (s), so a deadline that falls on a frame time
is met on that frame despite floating-point rounding."""

CENTRE: Point = (0.0, 0.0)
"""The field centre, where kick-offs are taken (§5.3.2), m."""

PLAY_COMMANDS = (
    Command.NORMAL_START,
    Command.FORCE_START,
    Command.DIRECT_FREE_BLUE,
    Command.DIRECT_FREE_YELLOW,
)
"""Commands during which a team may touch the ball."""

KICKOFF_COMMANDS = (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW)
FREE_KICK_COMMANDS = (Command.DIRECT_FREE_BLUE, Command.DIRECT_FREE_YELLOW)


def kickoff_command(team: str) -> Command:
    """PREPARE_KICKOFF_<team>."""
    return Command.PREPARE_KICKOFF_BLUE if team == "blue" else Command.PREPARE_KICKOFF_YELLOW


def free_kick_command(team: str) -> Command:
    """DIRECT_FREE_<team> (every free kick is direct in the 2024 rules)."""
    return Command.DIRECT_FREE_BLUE if team == "blue" else Command.DIRECT_FREE_YELLOW


@dataclass(frozen=True, slots=True)
class Stoppage:
    """Stop play: STOP with the ball to be placed at ``placement`` (m), then ``restart``."""

    placement: Point
    restart: Command


@dataclass(frozen=True, slots=True)
class Verdict:
    """What one detector found in one frame.

    Attributes:
        events: the game events, in the order they are recorded.
        fouled: teams that committed a non-stopping foul (§8.4.2) in this frame;
            a goal of theirs within ``foul_invalidates_goal_s`` is invalid (§7).
        goal_for: a valid goal for this team (the score goes up by one).
        stoppage: play stops (after the goal, if any, unless it ends the match).
        pending: during STOP, the restart to issue instead of the pending one.
    """

    events: tuple[GameEvent, ...] = ()
    fouled: tuple[str, ...] = ()
    goal_for: str | None = None
    stoppage: Stoppage | None = None
    pending: Command | None = None


NOTHING = Verdict()
"""The verdict of a frame with nothing to report."""

KeyT = TypeVar("KeyT", bound=Hashable)


class Cooldown(Generic[KeyT]):
    """The same foul of the same robot (pair) is not recorded again within ``cooldown_s``."""

    def __init__(self, cooldown_s: float) -> None:
        self._cooldown_s = cooldown_s
        self._last_t: dict[KeyT, float] = {}

    def ready(self, key: KeyT, t: float) -> bool:
        """True if ``key`` was never marked, or at least ``cooldown_s`` before ``t``."""
        last = self._last_t.get(key)
        return last is None or t - last >= self._cooldown_s - EPS_S

    def mark(self, key: KeyT, t: float) -> None:
        """``key`` fouled at ``t``."""
        self._last_t[key] = t
