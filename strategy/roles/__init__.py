"""Roles: what one robot does for the team, one role per module.

A **role** is a robot's job for as long as the play gives it that slot: an
object with a :meth:`~strategy.roles.base.Role.spot` (where it wants its
robot, m — the team assigns robots to slots by the distance to it) and a
:meth:`~strategy.roles.base.Role.step` (this frame's
:class:`~strategy.types.RobotAction`, from the team's view of the frame, a
:class:`~strategy.roles.base.TeamContext`). A role keeps state across frames
(the kick or pass it is taking, the spot it chose) and drives its robot
through the robot's :class:`~strategy.navigation.Navigator` and the skills
(:mod:`strategy.skills`); the rules of the play in force (keep-out circle,
kickoff half, may the ball be touched) come in the context.

Modules:

* :mod:`~strategy.roles.base` — :class:`TeamContext`, :class:`Role`, the
  kickoff restriction and the facing / slow-ball rules all roles keep.
* :mod:`~strategy.roles.geometry` — open lanes, the best shot and receiver,
  a ball rolling at a robot, the ball's holder.
* :mod:`~strategy.roles.assignment` — robots to slots by the Hungarian method
  with hysteresis; the robot with a slow ball on its dribbler (a received
  pass) always gets the attacker slot (:mod:`strategy.team`).
* :mod:`~strategy.roles.keeper` — :class:`Goalkeeper` (arc, blocks,
  clearances, :func:`keeper_clears`).
* :mod:`~strategy.roles.attacker` — :class:`Attacker` (shoots or passes).
* :mod:`~strategy.roles.supporter` — :class:`Supporter` (gets open, receives).
* :mod:`~strategy.roles.defender` — :class:`Defender` (blocks the lane to goal).
* :mod:`~strategy.roles.kicker` — :class:`Kicker` (takes our restarts).

Which slots a situation has is the play's (:mod:`strategy.plays`); which
role a slot stands for is the team's (:func:`strategy.team.make_role`).
"""

from strategy.roles.assignment import assign_roles
from strategy.roles.attacker import Attacker
from strategy.roles.base import Role, TeamContext
from strategy.roles.defender import Defender
from strategy.roles.geometry import (
    PASS_RANGE_M,
    RECEIVE_REACH_M,
    SHOT_SPEED_MPS,
    ball_holder,
    best_receiver,
    best_shot,
    goal_samples,
    goal_visible_angle,
    incoming_ball_point,
    open_angle,
)
from strategy.roles.keeper import Goalkeeper, keeper_clears
from strategy.roles.kicker import Kicker
from strategy.roles.supporter import Supporter

__all__ = [
    "PASS_RANGE_M",
    "RECEIVE_REACH_M",
    "SHOT_SPEED_MPS",
    "Attacker",
    "Defender",
    "Goalkeeper",
    "Kicker",
    "Role",
    "Supporter",
    "TeamContext",
    "assign_roles",
    "ball_holder",
    "best_receiver",
    "best_shot",
    "goal_samples",
    "goal_visible_angle",
    "incoming_ball_point",
    "keeper_clears",
    "open_angle",
]
