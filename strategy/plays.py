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

The keeper (robot 0) is outside the slots and always keeps goal.
"""

from __future__ import annotations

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


_RUNNING = ("attacker", "defender0", "supporter0", "defender1", "supporter1", "supporter2",
            "supporter3", "defender2", "supporter4", "supporter5", "supporter6")
_RESTART = ("kicker", *_RUNNING[1:])


@dataclass(frozen=True, slots=True)
class PlaySpec:
    """One play: slots and constraints (see the module table).

    Attributes:
        name: "halt", "stop", "kickoff_ours", "kickoff_theirs", "free_kick_ours",
            "free_kick_theirs", "running".
        slots: role slot keys for the field players, in priority order.
        limits: motion limits.
        keepout_m: keep robot centres this far from the ball (0: no rule).
        may_touch_ball: the attacker/kicker may play the ball.
        own_half_only: kickoff restriction (own half, outside the centre circle).
        speed_capped: ``limits`` are a rule (STOP: < 1.5 m/s) that every robot, the
            keeper included, plans with; otherwise they are the field players' normal
            limits and the keeper may go faster.
    """

    name: str
    slots: tuple[str, ...]
    limits: MotionLimits = NORMAL_LIMITS
    keepout_m: float = 0.0
    may_touch_ball: bool = True
    own_half_only: bool = False
    speed_capped: bool = False


def select_play(team: str, referee: RefereeState, restart: Command | None) -> PlaySpec:
    """The play for ``team`` under ``referee``; ``restart`` is the last kickoff or free-kick
    command (PREPARE_KICKOFF_*, DIRECT_FREE_*) seen, which NORMAL_START continues."""
    cmd = referee.command
    if cmd is Command.HALT:
        return PlaySpec("halt", ())
    if cmd is Command.STOP:
        return PlaySpec("stop", _RUNNING, STOP_LIMITS, STOP_KEEPOUT_M, may_touch_ball=False,
                        speed_capped=True)
    if cmd in (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW):
        if cmd.team == team:
            return PlaySpec("kickoff_ours", _RESTART, NORMAL_LIMITS, 0.0, False, True)
        return PlaySpec("kickoff_theirs", _RUNNING, NORMAL_LIMITS, STOP_KEEPOUT_M, False, True)
    if cmd in (Command.DIRECT_FREE_BLUE, Command.DIRECT_FREE_YELLOW) and not referee.ball_in_play:
        if cmd.team == team:
            return PlaySpec("free_kick_ours", _RESTART)
        return PlaySpec("free_kick_theirs", _RUNNING, NORMAL_LIMITS, FREE_KICK_KEEPOUT_M, False)
    if cmd is Command.NORMAL_START and not referee.ball_in_play and restart is not None:
        if restart in (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW):
            if restart.team == team:
                return PlaySpec("kickoff_ours", _RESTART, NORMAL_LIMITS, 0.0, True, True)
            return PlaySpec("kickoff_theirs", _RUNNING, NORMAL_LIMITS, STOP_KEEPOUT_M, False,
                            True)
        if restart in (Command.DIRECT_FREE_BLUE, Command.DIRECT_FREE_YELLOW):
            if restart.team == team:
                return PlaySpec("free_kick_ours", _RESTART)
            return PlaySpec("free_kick_theirs", _RUNNING, NORMAL_LIMITS, FREE_KICK_KEEPOUT_M,
                            False)
    return PlaySpec("running", _RUNNING)


__all__ = [
    "FREE_KICK_KEEPOUT_M",
    "NORMAL_LIMITS",
    "STOP_KEEPOUT_M",
    "STOP_LIMITS",
    "PlaySpec",
    "center_keepout_m",
    "select_play",
]
