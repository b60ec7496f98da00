"""Plays: what the team as a whole does for each referee situation.

A play fixes the role slots of the field players (in priority order: the
first slots are filled first when robots are missing) and the rules every
role keeps (SSL rules, DESIGN.md §6):

* HALT: every robot stops.
* STOP: attacker (waits between ball and own goal), defenders, supporters;
  every robot, the keeper too, < 1.5 m/s (planned with 1.2 m/s) and ≥ 0.5 m
  from the ball (robot centres kept 0.75 m away, paths go around that circle).
* Kickoff, ours, while preparing: kicker behind the ball, defenders,
  supporters; own half, outside the centre circle (the kicker excepted); the
  ball is not touched. At NORMAL_START the kicker passes sideways to a
  teammate at the halfway line (or shoots when there is none); the others
  keep the kickoff restrictions until the ball is in play.
* Kickoff, theirs: attacker (waits), defenders, supporters; own half,
  outside the centre circle, ≥ 0.5 m from the ball.
* Free kick, ours: the kicker takes it, the others play normally.
* Free kick, theirs: attacker (waits), defenders, supporters; ≥ 0.5 m from
  the ball (0.7 m kept) until it is in play.
* Running (FORCE_START, or a restart once the ball is in play): attacker,
  defender, supporter, defender, supporter (more supporters for bigger teams).

The keeper (robot 0) is outside the slots and always keeps goal. A slot
(:class:`Slot`) names a role kind (:class:`RoleKind`) and its index among the
slots of that kind; :func:`strategy.team.make_role` maps it to the role object.
Each play is one :class:`PlaySpec` constant below, its rules given by keyword.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from strategy.navigation import MotionLimits
from strategy.types import Command, RefereeState

NORMAL_LIMITS = MotionLimits(a_max_mps2=2.5, v_max_mps=2.5)
STOP_LIMITS = MotionLimits(a_max_mps2=2.0, v_max_mps=1.2)
STOP_KEEPOUT_M = 0.75
"""Ball to robot centre kept during STOP (rule: 0.5 m; + robot radius + margin)."""
FREE_KICK_KEEPOUT_M = 0.7


def center_keepout_m(robot_radius_m: float) -> float:
    """Centre spot to robot centre kept at kickoffs, m (circle radius 0.5 m + the robot
    radius ``robot_radius_m`` + 0.1 m margin)."""
    return 0.5 + robot_radius_m + 0.1


class RoleKind(enum.Enum):
    """The role a field player's slot stands for (:mod:`strategy.roles`)."""

    ATTACKER = "attacker"
    KICKER = "kicker"
    DEFENDER = "defender"
    SUPPORTER = "supporter"


class Slot(enum.Enum):
    """A field player's place in a play: a role kind and its index among the slots of
    that kind (a defender's place across the lane, a supporter's half of the field).
    Eleven in all, one more than Division A's ten field players (11 robots, the keeper
    outside the slots)."""

    ATTACKER = (RoleKind.ATTACKER, 0)
    KICKER = (RoleKind.KICKER, 0)
    DEFENDER_0 = (RoleKind.DEFENDER, 0)
    DEFENDER_1 = (RoleKind.DEFENDER, 1)
    DEFENDER_2 = (RoleKind.DEFENDER, 2)
    SUPPORTER_0 = (RoleKind.SUPPORTER, 0)
    SUPPORTER_1 = (RoleKind.SUPPORTER, 1)
    SUPPORTER_2 = (RoleKind.SUPPORTER, 2)
    SUPPORTER_3 = (RoleKind.SUPPORTER, 3)
    SUPPORTER_4 = (RoleKind.SUPPORTER, 4)
    SUPPORTER_5 = (RoleKind.SUPPORTER, 5)
    SUPPORTER_6 = (RoleKind.SUPPORTER, 6)

    @property
    def kind(self) -> RoleKind:
        """The role the slot stands for."""
        return self.value[0]

    @property
    def index(self) -> int:
        """Its index among the slots of its kind (0 for the attacker and the kicker)."""
        return self.value[1]

    @property
    def key(self) -> str:
        """Its name: "attacker", "kicker", "defender0", "supporter3", ..."""
        if self.kind in (RoleKind.ATTACKER, RoleKind.KICKER):
            return self.kind.value
        return f"{self.kind.value}{self.index}"


RUNNING_SLOTS: tuple[Slot, ...] = (
    Slot.ATTACKER, Slot.DEFENDER_0, Slot.SUPPORTER_0, Slot.DEFENDER_1, Slot.SUPPORTER_1,
    Slot.SUPPORTER_2, Slot.SUPPORTER_3, Slot.DEFENDER_2, Slot.SUPPORTER_4, Slot.SUPPORTER_5,
    Slot.SUPPORTER_6)
"""Field players' slots in open play, in priority order."""
RESTART_SLOTS: tuple[Slot, ...] = (Slot.KICKER, *RUNNING_SLOTS[1:])
"""Our restarts: the kicker in the attacker's place."""


@dataclass(frozen=True, slots=True, kw_only=True)
class PlaySpec:
    """One play: slots and constraints (see the module table), all given by keyword.

    Attributes:
        name: "halt", "stop", "kickoff_ours", "kickoff_theirs", "free_kick_ours",
            "free_kick_theirs", "running".
        slots: role slots for the field players, in priority order.
        limits: motion limits.
        keepout_m: keep robot centres this far from the ball (0: no rule).
        may_touch_ball: the attacker/kicker may play the ball.
        own_half_only: kickoff restriction (own half, outside the centre circle).
        speed_capped: ``limits`` are a rule (STOP: < 1.5 m/s) that every robot, the
            keeper included, plans with; otherwise they are the field players' normal
            limits and the keeper may go faster.
    """

    name: str
    slots: tuple[Slot, ...]
    limits: MotionLimits = NORMAL_LIMITS
    keepout_m: float = 0.0
    may_touch_ball: bool = True
    own_half_only: bool = False
    speed_capped: bool = False


HALT = PlaySpec(name="halt", slots=())
STOP = PlaySpec(name="stop", slots=RUNNING_SLOTS, limits=STOP_LIMITS, keepout_m=STOP_KEEPOUT_M,
                may_touch_ball=False, speed_capped=True)
KICKOFF_OURS_PREPARE = PlaySpec(name="kickoff_ours", slots=RESTART_SLOTS,
                                may_touch_ball=False, own_half_only=True)
"""Our kickoff before NORMAL_START: the kicker waits behind the ball."""
KICKOFF_OURS = PlaySpec(name="kickoff_ours", slots=RESTART_SLOTS, own_half_only=True)
"""Our kickoff after NORMAL_START, until the ball is in play: the kicker plays it."""
KICKOFF_THEIRS = PlaySpec(name="kickoff_theirs", slots=RUNNING_SLOTS, keepout_m=STOP_KEEPOUT_M,
                          may_touch_ball=False, own_half_only=True)
FREE_KICK_OURS = PlaySpec(name="free_kick_ours", slots=RESTART_SLOTS)
FREE_KICK_THEIRS = PlaySpec(name="free_kick_theirs", slots=RUNNING_SLOTS,
                            keepout_m=FREE_KICK_KEEPOUT_M, may_touch_ball=False)
RUNNING = PlaySpec(name="running", slots=RUNNING_SLOTS)

_KICKOFFS = (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW)
_FREE_KICKS = (Command.DIRECT_FREE_BLUE, Command.DIRECT_FREE_YELLOW)


def select_play(team: str, referee: RefereeState, restart: Command | None) -> PlaySpec:
    """The play for ``team`` under ``referee``; ``restart`` is the last kickoff or free-kick
    command (PREPARE_KICKOFF_*, DIRECT_FREE_*) seen, which NORMAL_START continues."""
    cmd = referee.command
    if cmd is Command.HALT:
        return HALT
    if cmd is Command.STOP:
        return STOP
    if cmd in _KICKOFFS:
        return KICKOFF_OURS_PREPARE if cmd.team == team else KICKOFF_THEIRS
    if cmd in _FREE_KICKS and not referee.ball_in_play:
        return FREE_KICK_OURS if cmd.team == team else FREE_KICK_THEIRS
    if cmd is Command.NORMAL_START and not referee.ball_in_play and restart is not None:
        if restart in _KICKOFFS:
            return KICKOFF_OURS if restart.team == team else KICKOFF_THEIRS
        if restart in _FREE_KICKS:
            return FREE_KICK_OURS if restart.team == team else FREE_KICK_THEIRS
    return RUNNING


__all__ = [
    "FREE_KICK_KEEPOUT_M",
    "FREE_KICK_OURS",
    "FREE_KICK_THEIRS",
    "HALT",
    "KICKOFF_OURS",
    "KICKOFF_OURS_PREPARE",
    "KICKOFF_THEIRS",
    "NORMAL_LIMITS",
    "RESTART_SLOTS",
    "RUNNING",
    "RUNNING_SLOTS",
    "STOP",
    "STOP_KEEPOUT_M",
    "STOP_LIMITS",
    "PlaySpec",
    "RoleKind",
    "Slot",
    "center_keepout_m",
    "select_play",
]
