"""Defense-area fouls (§8.4.1, §8.4.2): touching, staying inside, coming too close.

=================================================  ==========================  ======
what                                               figure                      rule
=================================================  ==========================  ======
defense area includes its lines; robot distances
    from its nearest side (radius 0.09 m)          line width 0.01 m           §2.1.3
non-keeper entirely inside its own defense area
    touching the ball (multiple defenders)         stops play                  §8.4.1
    while the ball is in play (no touch)           recorded only               §8.4.1
attacker touching the ball while partially inside
    the opponent defense area                      non-stopping foul           §8.4.2
attacker partly inside the opponent defense area
    while the ball is in play (no touch)           recorded only (our choice)  §8.4.2
STOP / free kick until the ball is in play: robot
    to the opponent defense area                   ≥ 0.2 m; 2 s grace; stops   §8.4.1
=================================================  ==========================  ======

Every event is ``"foul_defense_area"``; each episode once, not again within
``foul_cooldown_s``. The three detectors, (a)–(d) of docs/referee.md:
:class:`DefenseAreaTouchDetector` (a, b), :class:`DefenseAreaPresenceDetector`
(c), :class:`DefenseAreaDistanceDetector` (d).
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import dataclass

from strategy.referee.config import RefereeConfig
from strategy.referee.placement import RestartSpots
from strategy.referee.verdict import (
    EPS_S,
    KICKOFF_COMMANDS,
    NOTHING,
    Cooldown,
    Stoppage,
    Verdict,
    free_kick_command,
)
from strategy.types import BallObservation, Command, GameEvent, RobotObservation, other_team
from vision.field import TEAMS, DefenseArea, Field, Point

RoleKey = tuple[str, str, int]
"""(role "defender" / "attacker", team, robot id)."""


@dataclass(frozen=True, slots=True)
class DefenseAreaConfig:
    """The defense-area rules' figures (m, s) and switches; see :class:`RefereeConfig`."""

    robot_radius_m: float
    keeper_id: int
    foul_cooldown_s: float
    defender_foul_stops_play: bool
    defense_area_distance_m: float
    defense_distance_foul_stops_play: bool
    stop_grace_s: float
    stop_violation_persist_s: float

    @classmethod
    def from_config(cls, cfg: RefereeConfig) -> DefenseAreaConfig:
        return cls(cfg.robot_radius_m, cfg.keeper_id, cfg.foul_cooldown_s,
                   cfg.defender_foul_stops_play, cfg.defense_area_distance_m,
                   cfg.defense_distance_foul_stops_play, cfg.stop_grace_s,
                   cfg.stop_violation_persist_s)


class RobotInAreas:
    """A robot disc of ``robot_radius_m`` against both defense areas, lines included (§2.1.3)."""

    def __init__(self, field: Field, robot_radius_m: float) -> None:
        self._areas = {team: field.defense_area(team) for team in TEAMS}
        margin = 0.5 * field.line_width_m - robot_radius_m
        self._inner: dict[str, DefenseArea | None] = {
            team: None if area is None else area.grown(margin)
            for team, area in self._areas.items()}
        self._half_line_m = 0.5 * field.line_width_m
        self._radius_m = robot_radius_m

    def gap(self, team: str, x_m: float, y_m: float) -> float:
        """Distance from the robot's nearest side to ``team``'s area, m; < 0: partly
        inside; inf on a field without defense areas.

        gap = d(centre, rectangle of line centres) − line_width/2 − radius.
        """
        area = self._areas[team]
        if area is None:
            return math.inf
        return area.distance(x_m, y_m) - self._half_line_m - self._radius_m

    def entirely_inside(self, team: str, x_m: float, y_m: float) -> bool:
        """True if the whole robot disc lies in ``team``'s area, its lines included."""
        inner = self._inner[team]
        return inner is not None and inner.contains(x_m, y_m)


class DefenseAreaTouchDetector:
    """(a) a non-keeper touching the ball entirely inside its own area (§8.4.1, stops
    play: free kick for the attackers); (b) an attacker touching it partly inside
    the opponent area (§8.4.2, non-stopping). Runs while a team may play the ball."""

    def __init__(self, config: DefenseAreaConfig, areas: RobotInAreas,
                 spots: RestartSpots) -> None:
        self._cfg = config
        self._areas = areas
        self._spots = spots
        self._active: dict[RoleKey, bool] = {}
        self._cooldown: Cooldown[RoleKey] = Cooldown(config.foul_cooldown_s)

    @property
    def active(self) -> Collection[RoleKey]:
        """The (role, team, id) touching the ball in an area in the last frame."""
        return self._active.keys()

    def reset(self) -> None:
        """Play stopped: touching episodes end."""
        self._active = {}

    def check(self, t: float, touching: list[RobotObservation],
              ball: BallObservation | None) -> Verdict:
        """One frame; ``touching``: the robots touching the ball."""
        cfg, areas = self._cfg, self._areas
        active: dict[RoleKey, bool] = {}
        events: list[GameEvent] = []
        fouled: list[str] = []
        stop_for: tuple[RobotObservation, str] | None = None
        for r in touching:
            opponent = other_team(r.team)
            defender = (r.robot_id != cfg.keeper_id
                        and areas.entirely_inside(r.team, r.x_m, r.y_m))
            attacker = areas.gap(opponent, r.x_m, r.y_m) < 0.0
            for role, violating in (("defender", defender), ("attacker", attacker)):
                if not violating:
                    continue
                key = (role, r.team, r.robot_id)
                active[key] = True
                if key in self._active or not self._cooldown.ready(key, t):
                    continue
                self._cooldown.mark(key, t)
                if role == "defender":
                    detail = (f"multiple defenders: {r.team} {r.robot_id} (not the keeper) "
                              f"touched the ball entirely inside its own defense area")
                    if cfg.defender_foul_stops_play and stop_for is None:
                        stop_for = (r, detail)
                        continue
                else:
                    detail = (f"attacker touched ball in defense area: {r.team} {r.robot_id} "
                              f"touched the ball inside {opponent}'s defense area (non-stopping)")
                    fouled.append(r.team)
                events.append(GameEvent(t, "foul_defense_area", r.team, r.robot_id,
                                        r.x_m, r.y_m, detail))
        self._active = active
        if stop_for is None:
            return Verdict(tuple(events), tuple(fouled)) if events else NOTHING
        r, detail = stop_for
        bx, by = (ball.x_m, ball.y_m) if ball is not None else (r.x_m, r.y_m)
        placement = self._spots.nearest(bx, by)
        kicker = other_team(r.team)
        events.append(GameEvent(t, "foul_defense_area", r.team, r.robot_id, r.x_m, r.y_m,
                                f"{detail} -> free kick for {kicker} at "
                                f"({placement[0]:.3f}, {placement[1]:.3f})"))
        return Verdict(tuple(events), tuple(fouled),
                       stoppage=Stoppage(placement, free_kick_command(kicker)))


class DefenseAreaPresenceDetector:
    """(c) Robots inside a defense area while the ball is in play; recorded only.

    Attacker: partly inside the opponent area (the extent of §8.4.2's "partially
    or fully inside"). Defender: a non-keeper entirely inside its own (§8.4.1,
    multiple defenders). One event per stay; a stay that begins while the robot
    touches the ball there is covered by the touch foul.
    """

    def __init__(self, config: DefenseAreaConfig, areas: RobotInAreas) -> None:
        self._cfg = config
        self._areas = areas
        self._active: dict[RoleKey, bool] = {}
        self._cooldown: Cooldown[RoleKey] = Cooldown(config.foul_cooldown_s)

    def reset(self) -> None:
        """Play stopped: stays end."""
        self._active = {}

    def check(self, t: float, robots: list[RobotObservation],
              touching_inside: Collection[RoleKey]) -> Verdict:
        """One in-play frame; ``touching_inside``: :attr:`DefenseAreaTouchDetector.active`."""
        cfg, areas = self._cfg, self._areas
        active: dict[RoleKey, bool] = {}
        events: list[GameEvent] = []
        for r in robots:
            opponent = other_team(r.team)
            gap = areas.gap(opponent, r.x_m, r.y_m)
            checks = (
                ("attacker", gap < 0.0,
                 f"attacker in defense area: {r.team} {r.robot_id} partly inside {opponent}'s "
                 f"defense area ({-gap:.3f} m in) while the ball is in play (recorded only)"),
                ("defender", r.robot_id != cfg.keeper_id
                 and areas.entirely_inside(r.team, r.x_m, r.y_m),
                 f"multiple defenders: {r.team} {r.robot_id} (not the keeper) entirely inside "
                 f"its own defense area while the ball is in play (recorded only)"),
            )
            for role, violating, detail in checks:
                if not violating:
                    continue
                key = (role, r.team, r.robot_id)
                active[key] = True
                if key in self._active or not self._cooldown.ready(key, t):
                    continue
                self._cooldown.mark(key, t)
                if key in touching_inside:  # touching the ball there: that foul covers it
                    continue
                events.append(GameEvent(t, "foul_defense_area", r.team, r.robot_id,
                                        r.x_m, r.y_m, detail))
        self._active = active
        return Verdict(tuple(events)) if events else NOTHING


class DefenseAreaDistanceDetector:
    """(d) STOP and free kicks before the ball is in play: a robot (keepers too)
    closer than ``defense_area_distance_m`` to the opponent area (§8.4.1).

    Counted from ``stop_grace_s`` after the STOP began and lasting
    ``stop_violation_persist_s``; one event per stay, even across the STOP it
    causes; the stay ends when the robot keeps the distance or the ball enters
    play. When ``defense_distance_foul_stops_play``: in a free kick, STOP and a
    free kick for the other team at the valid position nearest the ball; in
    STOP, the pending restart becomes that free kick (placement unchanged),
    unless it is a kick-off, which stands (§5.3.2).
    """

    def __init__(self, config: DefenseAreaConfig, areas: RobotInAreas,
                 spots: RestartSpots) -> None:
        self._cfg = config
        self._areas = areas
        self._spots = spots
        self._since: dict[tuple[str, int], float] = {}
        self._handled: dict[tuple[str, int], bool] = {}
        self._cooldown: Cooldown[tuple[str, int]] = Cooldown(config.foul_cooldown_s)

    def reset(self) -> None:
        """The ball is in play (or HALT): the distance is free again."""
        self._since.clear()
        self._handled.clear()

    def check(self, t: float, command: Command, pending: Command | None, t_stop: float,
              ball: BallObservation | None, ball_fallback: Point,
              robots: list[RobotObservation]) -> Verdict:
        """One frame of STOP (``pending``: its restart) or of a free kick not yet in
        play; ``t_stop``: when the last STOP began; ``ball_fallback``: where the ball
        lay at the restart (m), used when it is not seen."""
        cfg, areas = self._cfg, self._areas
        grace_end = t_stop + cfg.stop_grace_s
        events: list[GameEvent] = []
        new_pending: Command | None = None
        for r in robots:
            opponent = other_team(r.team)
            key = (r.team, r.robot_id)
            gap = areas.gap(opponent, r.x_m, r.y_m)
            if gap >= cfg.defense_area_distance_m:
                self._since.pop(key, None)
                self._handled.pop(key, None)
                continue
            since = self._since.setdefault(key, t)
            if (key in self._handled
                    or t < max(since, grace_end) + cfg.stop_violation_persist_s - EPS_S):
                continue
            self._handled[key] = True
            if not self._cooldown.ready(key, t):
                continue
            self._cooldown.mark(key, t)
            what = "STOP" if command is Command.STOP else "the free kick"
            detail = (f"robot too close to opponent defense area: {r.team} {r.robot_id} "
                      f"{max(gap, 0.0):.3f} m from {opponent}'s defense area during {what} "
                      f"(minimum {cfg.defense_area_distance_m:g} m)")
            kicker = other_team(r.team)
            restart = free_kick_command(kicker)
            if not cfg.defense_distance_foul_stops_play:
                detail += " (recorded only)"
            elif command is not Command.STOP:
                bx, by = (ball.x_m, ball.y_m) if ball is not None else ball_fallback
                placement = self._spots.nearest(bx, by)
                events.append(GameEvent(t, "foul_defense_area", r.team, r.robot_id, r.x_m, r.y_m,
                                        f"{detail} -> STOP, free kick for {kicker} at "
                                        f"({placement[0]:.3f}, {placement[1]:.3f})"))
                return Verdict(tuple(events), stoppage=Stoppage(placement, restart))
            elif pending in KICKOFF_COMMANDS:
                detail += " (the kick-off stands)"
            elif pending is not None:
                detail += f" -> free kick for {kicker}"
                pending = new_pending = restart
            events.append(GameEvent(t, "foul_defense_area", r.team, r.robot_id,
                                    r.x_m, r.y_m, detail))
        if not events:
            return NOTHING
        return Verdict(tuple(events), pending=new_pending)
