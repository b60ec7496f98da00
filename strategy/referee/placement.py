"""Where a restart is taken: the valid free-kick position (SSL rules 2024 §5.3.3).

Valid means at least ``line_clearance_m`` (0.2 m) inside every field line and
at least ``defense_area_clearance_m`` (1 m) from either defense area; throw-ins
(§6.1.1), goal kicks (§6.2.1) and corner kicks (§6.2.2) start from a spot on
a line and are moved to the nearest valid position as well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vision.field import TEAMS, Field, Point


def clamp(value: float, low: float, high: float) -> float:
    """``value`` limited to [low, high]."""
    return low if value < low else high if value > high else value


def sign(value: float) -> float:
    """+1 for value >= 0, else −1 (ties go to +y / +x)."""
    return 1.0 if value >= 0.0 else -1.0


def free_kick_position(field: Field, x_m: float, y_m: float, line_clearance_m: float = 0.2,
                       defense_area_clearance_m: float = 1.0) -> Point:
    """The valid free-kick position nearest to (x_m, y_m) (SSL rules 2024 §5.3.3), m.

    Valid means at least ``line_clearance_m`` inside every field line and at
    least ``defense_area_clearance_m`` from either defense area. The point is
    first clamped into the field less the line clearance; then, if it lies
    closer than the clearance to a defense area, it moves to the nearest point
    at that distance: straight away from the area's nearest point when outside
    the area, through the nearer of the front or side edges when inside (never
    towards the goal line); finally it is clamped into the field again (which
    only matters on a field too small for both clearances).
    """
    hx = field.half_length_m - line_clearance_m
    hy = field.half_width_m - line_clearance_m
    x, y = clamp(x_m, -hx, hx), clamp(y_m, -hy, hy)
    if field.has_defense_areas and defense_area_clearance_m > 0.0:
        for team in TEAMS:
            area = field.defense_area(team)
            if area is None:
                continue
            depth, half_w = area.u_max_m, area.half_width_m
            u, v = area.local(x, y)
            qu, qv = area.nearest_local(u, v)
            d = math.hypot(u - qu, v - qv)
            if d >= defense_area_clearance_m:
                continue
            if d > 0.0:
                scale = defense_area_clearance_m / d
                u, v = qu + (u - qu) * scale, qv + (v - qv) * scale
            elif depth + defense_area_clearance_m - u <= half_w + defense_area_clearance_m - abs(v):
                u = depth + defense_area_clearance_m
            else:
                v = sign(v) * (half_w + defense_area_clearance_m)
            x, y = area.to_world(u, v)
        x, y = clamp(x, -hx, hx), clamp(y, -hy, hy)
    return (float(x), float(y))


@dataclass(frozen=True, slots=True)
class RestartSpots:
    """The valid free-kick positions of one field with the referee's clearances (m)."""

    field: Field
    line_clearance_m: float
    defense_area_clearance_m: float

    def nearest(self, x_m: float, y_m: float) -> Point:
        """The valid free-kick position nearest to (x_m, y_m), m (§5.3.3)."""
        return free_kick_position(self.field, x_m, y_m, self.line_clearance_m,
                                  self.defense_area_clearance_m)
