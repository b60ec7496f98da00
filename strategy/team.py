"""The team AI: one :class:`Team` per team, called once per camera frame (TeamAI protocol).

Each frame: the referee state picks a play (:func:`strategy.plays.select_play`);
the keeper (robot 0, or the lowest id when 0 is missing) keeps goal; the
field players get the play's role slots by minimum total distance to the
slots' spots (Hungarian method with hysteresis, :func:`strategy.roles.assign_roles`;
each slot's role object from :func:`make_role`),
the one with a slow ball on its dribbler (:func:`strategy.roles.ball_holder`)
always the attacker;
every robot's role produces its :class:`RobotAction`. Each robot has one
:class:`~strategy.navigation.Navigator` for the whole match, so its motion
stays smooth across role changes. Robots of the team that are not seen are
told to stop. Everything is deterministic given the inputs and the ``rng``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from robot_ctrl import MotionCommand
from strategy.navigation import NavConfig, Navigator
from strategy.plays import RUNNING_SLOTS, PlaySpec, RoleKind, Slot, center_keepout_m, select_play
from strategy.roles import (
    Attacker,
    Defender,
    Goalkeeper,
    Kicker,
    Role,
    Supporter,
    TeamContext,
    assign_roles,
    ball_holder,
)
from strategy.types import (
    Command,
    RefereeState,
    RobotAction,
    RobotObservation,
    WorldState,
    other_team,
)
from vision.field import Field

_HOLDER_BONUS_M = 100.0
"""Cost, m, taken off the attacker slot for the robot that holds the ball (it always gets it)."""
_RESTARTS = (Command.PREPARE_KICKOFF_BLUE, Command.PREPARE_KICKOFF_YELLOW,
             Command.DIRECT_FREE_BLUE, Command.DIRECT_FREE_YELLOW)


MAX_FIELD_PLAYERS = len(RUNNING_SLOTS)
"""Field players a team can have (every play has this many slots or none)."""


def make_role(slot: Slot, nav: Navigator, defenders: int) -> Role:
    """The role object for ``slot`` (the slot → role mapping), driving through ``nav``;
    ``defenders`` is the number of defender slots in the play (they space by it)."""
    kind = slot.kind
    if kind is RoleKind.ATTACKER:
        return Attacker(nav)
    if kind is RoleKind.KICKER:
        return Kicker(nav)
    if kind is RoleKind.DEFENDER:
        return Defender(nav, slot.index, defenders)
    if kind is RoleKind.SUPPORTER:
        return Supporter(nav, slot.index)
    raise ValueError(f"unknown role kind {kind!r}")


class Team:
    """One team's strategy (implements :class:`strategy.types.TeamAI`).

    Args:
        team: "blue" or "yellow".
        field: the field.
        robot_ids: the team's robot ids (at most ``MAX_FIELD_PLAYERS`` + 1: the keeper).
        rng: seeds the navigators' random sub-destinations (default seed 0).
        nav_config: motion-planner settings (the robot's shape, frame period,
            latency, clearances); the roles use its ``shape`` too.
        hysteresis_m: extra distance a role change must save.
    """

    def __init__(self, team: str, field: Field, robot_ids: Sequence[int],
                 rng: np.random.Generator | None = None, nav_config: NavConfig | None = None,
                 hysteresis_m: float = 0.6) -> None:
        other_team(team)  # validates
        self.team = team
        self.field = field
        self.robot_ids = tuple(int(i) for i in robot_ids)
        if len(self.robot_ids) > MAX_FIELD_PLAYERS + 1:
            raise ValueError(f"robot_ids: at most {MAX_FIELD_PLAYERS + 1} robots (the plays' "
                             f"slots and the keeper), got {len(self.robot_ids)}")
        self.nav_config = nav_config = nav_config if nav_config is not None else NavConfig()
        self._center_keepout_m = center_keepout_m(nav_config.shape.radius_m)
        rng = rng if rng is not None else np.random.default_rng(0)
        seeds = rng.integers(0, 2**63 - 1, size=max(1, len(self.robot_ids))).tolist()
        self.navigators = {rid: Navigator(field, team, config=nav_config,
                                          rng=np.random.default_rng(seed))
                           for rid, seed in zip(self.robot_ids, seeds, strict=False)}
        self.keeper_id = 0 if 0 in self.robot_ids else min(self.robot_ids, default=0)
        self.hysteresis_m = hysteresis_m
        self._keeper = Goalkeeper(self.navigators[self.keeper_id]) if self.robot_ids else None
        self._roles: dict[int, tuple[Slot, Role]] = {}
        self._restart: Command | None = None
        self._counter: int | None = None
        self._heading: dict[int, float] = {}
        self.play: PlaySpec | None = None

    def roles(self) -> dict[int, str]:
        """Current role of every robot assigned one ("keeper", "attacker", "defender0", ...)."""
        out = {self.keeper_id: "keeper"} if self._keeper is not None else {}
        out.update({rid: slot.key for rid, (slot, _) in self._roles.items()})
        return out

    def step(self, state: WorldState, referee: RefereeState) -> dict[int, RobotAction]:
        """Actions for every robot of the team (module docstring)."""
        if referee.command_counter != self._counter:
            self._counter = referee.command_counter
            if referee.command in _RESTARTS:
                self._restart = referee.command
            elif referee.command in (Command.STOP, Command.HALT, Command.FORCE_START):
                self._restart = None
        play = select_play(self.team, referee, self._restart)
        self.play = play
        ids = self.robot_ids
        friends = tuple(r for r in state.robots if r.team == self.team and r.robot_id in ids)
        opponents = tuple(r for r in state.robots if r.team != self.team)
        seen = {r.robot_id: r for r in friends}
        actions: dict[int, RobotAction] = {}
        for rid in ids:
            if rid not in seen:
                actions[rid] = RobotAction(MotionCommand(0.0, 0.0, self._heading.get(rid, 0.0)))
        if play.name == "halt":
            for rid, me in seen.items():
                actions[rid] = RobotAction(self.navigators[rid].stop(me))
                self._heading[rid] = me.theta_rad
            return actions
        ball = state.ball
        keepout = ((ball.x_m, ball.y_m, play.keepout_m)
                   if ball is not None and play.keepout_m > 0.0 else None)
        ctx = TeamContext(self.team, self.field, state, friends, opponents, self.keeper_id,
                          play.limits, keepout, play.may_touch_ball, play.own_half_only,
                          self._center_keepout_m if play.own_half_only else 0.0,
                          speed_capped=play.speed_capped, shape=self.nav_config.shape)
        if self._keeper is not None and self.keeper_id in seen:
            me = seen[self.keeper_id]
            actions[self.keeper_id] = self._keeper.step(ctx, me)
        players = [seen[rid] for rid in ids if rid in seen and rid != self.keeper_id]
        if players:
            self._assign(ctx, play, players)
            for me in players:
                _, role = self._roles[me.robot_id]
                actions[me.robot_id] = role.step(ctx, me)
        for rid, a in actions.items():
            self._heading[rid] = a.command.heading_rad
        return actions

    def _assign(self, ctx: TeamContext, play: PlaySpec, players: list[RobotObservation]
                ) -> None:
        n = len(players)
        slots = list(play.slots[:n])  # n <= MAX_FIELD_PLAYERS (checked in __init__)
        defenders = sum(1 for s in slots if s.kind is RoleKind.DEFENDER)
        # One role object per slot computes the slot's spot (held roles keep their state).
        by_slot = {slot: role for slot, role in self._roles.values()}
        spots = []
        for slot in slots:
            role = by_slot.get(slot)
            if role is None or (isinstance(role, Defender) and role.count != defenders):
                role = make_role(slot, self.navigators[players[0].robot_id], defenders)
                by_slot[slot] = role
            spots.append(role.spot(ctx))
        costs = [[math.hypot(me.x_m - x, me.y_m - y) for x, y in spots] for me in players]
        holder = ball_holder(ctx, players) if Slot.ATTACKER in slots else None
        if holder is not None:
            # The robot that has the ball on its dribbler (a received pass) plays it.
            costs[players.index(holder)][slots.index(Slot.ATTACKER)] = -_HOLDER_BONUS_M
        current = []
        for me in players:
            held = self._roles.get(me.robot_id)
            current.append(slots.index(held[0]) if held is not None and held[0] in slots
                           else None)
        choice = assign_roles(costs, current, self.hysteresis_m)
        new_roles: dict[int, tuple[Slot, Role]] = {}
        for me, j in zip(players, choice, strict=True):
            slot = slots[j]
            held = self._roles.get(me.robot_id)
            if held is not None and held[0] is slot and (
                    not isinstance(held[1], Defender) or held[1].count == defenders):
                new_roles[me.robot_id] = held
                continue
            nav = self.navigators[me.robot_id]
            role = by_slot.get(slot)
            if role is not None and role.nav is nav:
                new_roles[me.robot_id] = (slot, role)
            else:
                new_roles[me.robot_id] = (slot, make_role(slot, nav, defenders))
        self._roles = new_roles


__all__ = ["MAX_FIELD_PLAYERS", "Team", "make_role"]
