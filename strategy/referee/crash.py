"""Crashes: collisions between robots of different teams (§8.4.2).

============================================  ============================  ======
what                                          figure                        rule
============================================  ============================  ======
crash: |Δv · n| between robots of both teams  > 1.5 m/s: faster one fouls   §8.4.2
both foul if | |v_a| − |v_b| |                < 0.3 m/s                     §8.4.2
the same pair is not raised again within      2 s                           §8.4.2
============================================  ============================  ======

``"foul_crash"``, non-stopping: at the first frame two robots of different
teams are in contact (centres within ``2·robot_radius_m +
crash_contact_margin_m``), the difference of their velocities *of the
previous frame* (before the impact changed them) projected on the line
between their centres exceeds ``crash_speed_mps``: the faster robot fouls;
if their speeds differ by less than ``crash_drawn_speed_difference_mps``,
both do (one event per team). The event lies at the midpoint of the robots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from strategy.referee.config import RefereeConfig
from strategy.referee.verdict import NOTHING, Cooldown, Verdict
from strategy.types import GameEvent, RobotObservation


@dataclass(frozen=True, slots=True)
class CrashConfig:
    """Contact distance (m), crash speeds (m/s) and the cooldown (s); see :class:`RefereeConfig`."""

    robot_radius_m: float
    crash_contact_margin_m: float
    crash_speed_mps: float
    crash_drawn_speed_difference_mps: float
    foul_cooldown_s: float

    @classmethod
    def from_config(cls, cfg: RefereeConfig) -> CrashConfig:
        return cls(cfg.robot_radius_m, cfg.crash_contact_margin_m, cfg.crash_speed_mps,
                   cfg.crash_drawn_speed_difference_mps, cfg.foul_cooldown_s)


class CrashDetector:
    """Crashes at the onset of contact between a blue and a yellow robot."""

    def __init__(self, config: CrashConfig) -> None:
        self._cfg = config
        self._contacts: dict[tuple[int, int], bool] = {}
        self._cooldown: Cooldown[tuple[int, int]] = Cooldown(config.foul_cooldown_s)

    def check(self, t: float, robots: list[RobotObservation],
              robots_prev: dict[tuple[str, int], RobotObservation]) -> Verdict:
        """One frame; ``robots_prev``: the previous frame's robots by (team, id)."""
        cfg = self._cfg
        contact_distance = 2.0 * cfg.robot_radius_m + cfg.crash_contact_margin_m
        blues = [r for r in robots if r.team == "blue"]
        yellows = [r for r in robots if r.team == "yellow"]
        contacts: dict[tuple[int, int], bool] = {}
        events: list[GameEvent] = []
        for b in blues:
            for y in yellows:
                dx, dy = y.x_m - b.x_m, y.y_m - b.y_m
                d = math.hypot(dx, dy)
                if d > contact_distance or d == 0.0:
                    continue
                pair = (b.robot_id, y.robot_id)
                contacts[pair] = True
                if pair in self._contacts:
                    continue
                events += self._judge(t, b, y, dx / d, dy / d, robots_prev)
        self._contacts = contacts
        if not events:
            return NOTHING
        return Verdict(tuple(events), fouled=tuple(e.team for e in events if e.team is not None))

    def _judge(self, t: float, blue: RobotObservation, yellow: RobotObservation,
               nx: float, ny: float,
               robots_prev: dict[tuple[str, int], RobotObservation]) -> list[GameEvent]:
        cfg = self._cfg
        pair = (blue.robot_id, yellow.robot_id)
        if not self._cooldown.ready(pair, t):
            return []
        # velocities just before the impact: the previous frame's, if seen
        b = robots_prev.get(("blue", blue.robot_id), blue)
        y = robots_prev.get(("yellow", yellow.robot_id), yellow)
        projected = abs((b.vx_mps - y.vx_mps) * nx + (b.vy_mps - y.vy_mps) * ny)
        if projected <= cfg.crash_speed_mps:
            return []
        self._cooldown.mark(pair, t)
        speed_b, speed_y = math.hypot(b.vx_mps, b.vy_mps), math.hypot(y.vx_mps, y.vy_mps)
        mx, my = 0.5 * (blue.x_m + yellow.x_m), 0.5 * (blue.y_m + yellow.y_m)
        if abs(speed_b - speed_y) < cfg.crash_drawn_speed_difference_mps:
            culprits = [(blue, yellow), (yellow, blue)]
            how = "drawn crash"
        elif speed_b > speed_y:
            culprits, how = [(blue, yellow)], "crash"
        else:
            culprits, how = [(yellow, blue)], "crash"
        return [GameEvent(
            t, "foul_crash", culprit.team, culprit.robot_id, mx, my,
            f"{how}: {culprit.team} {culprit.robot_id} into {victim.team} "
            f"{victim.robot_id}, {projected:.2f} m/s relative along the centre line "
            f"(speeds blue {speed_b:.2f}, yellow {speed_y:.2f} m/s)")
            for culprit, victim in culprits]
