"""The SSL standard pattern ("butterfly" marker) and its ID table (DESIGN.md §5).

This module owns the pattern's meaning: the simulator's camera draws it from
here and the vision pipeline detects it from here.

Geometry in the robot's top plane, metres, in the (forward, left) frame
(forward = the robot's heading, left = 90° counter-clockwise of it):

* centre dot Ø 50 mm in the team colour (blue or yellow) at the origin;
* four corner dots Ø 40 mm, pink or green, 65 mm from the centre: front pair
  at (35, ±54.772) mm, back pair at (−54.772, ±35) mm, i.e. at ±57.4° and
  ±147.4° from the heading;
* a dark matte top with a flat front 55 mm ahead of the centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vision.field import TEAMS

CENTER_DOT_RADIUS_M = 0.025
CORNER_DOT_RADIUS_M = 0.020
CORNER_DISTANCE_M = 0.065
FRONT_FLAT_M = 0.055

TEAM_COLORS: tuple[str, ...] = TEAMS
CORNER_COLORS: tuple[str, ...] = ("pink", "green")

CORNER_NAMES: tuple[str, ...] = ("front_left", "front_right", "back_left", "back_right")
"""Corner order used by :data:`CORNER_OFFSETS_M` and :data:`ID_TABLE` (left/right as seen
by the robot)."""

CORNER_OFFSETS_M: tuple[tuple[float, float], ...] = (
    (0.035, 0.054772),    # front left
    (0.035, -0.054772),   # front right
    (-0.054772, 0.035),   # back left
    (-0.054772, -0.035),  # back right
)
"""Corner dot centres in the (forward, left) frame, m."""

CORNER_ANGLES_RAD: tuple[float, ...] = tuple(math.atan2(left, fwd)
                                             for fwd, left in CORNER_OFFSETS_M)
"""Direction of each corner dot from the centre, counter-clockwise from the heading, rad
(+57.4°, −57.4°, +147.4°, −147.4°)."""

_P, _G = "pink", "green"
ID_TABLE: dict[int, tuple[str, str, str, str]] = {
    0: (_P, _P, _G, _P), 1: (_G, _P, _G, _P), 2: (_G, _G, _G, _P), 3: (_P, _G, _G, _P),
    4: (_P, _P, _P, _G), 5: (_G, _P, _P, _G), 6: (_G, _G, _P, _G), 7: (_P, _G, _P, _G),
    8: (_G, _G, _G, _G), 9: (_P, _P, _P, _P), 10: (_P, _P, _G, _G), 11: (_G, _G, _P, _P),
    12: (_G, _P, _G, _G), 13: (_G, _P, _P, _P), 14: (_P, _G, _G, _G), 15: (_P, _G, _P, _P),
}
"""Robot ID → corner colours (front left, front right, back left, back right)."""

COLORS_TO_ID: dict[tuple[str, str, str, str], int] = {v: k for k, v in ID_TABLE.items()}
"""Corner colours (front left, front right, back left, back right) → robot ID."""


@dataclass(frozen=True, slots=True)
class Dot:
    """One dot of a pattern, placed in the world.

    Attributes:
        color: "blue" | "yellow" | "pink" | "green".
        x_m, y_m: centre on the marker plane, world frame, m.
        radius_m: dot radius, m.
    """

    color: str
    x_m: float
    y_m: float
    radius_m: float


def pattern_dots(team: str, robot_id: int, x_m: float, y_m: float,
                 theta_rad: float) -> tuple[Dot, ...]:
    """The five dots of robot ``robot_id`` of ``team`` at a pose (world frame, marker plane).

    Order: centre, then the corners in :data:`CORNER_NAMES` order.
    """
    if team not in TEAM_COLORS:
        raise ValueError(f"team: must be one of {TEAM_COLORS}, got {team!r}")
    if robot_id not in ID_TABLE:
        raise ValueError(f"robot_id: must be 0–15, got {robot_id!r}")
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    dots = [Dot(team, x_m, y_m, CENTER_DOT_RADIUS_M)]
    for color, (fwd, left) in zip(ID_TABLE[robot_id], CORNER_OFFSETS_M, strict=True):
        dots.append(Dot(color, x_m + c * fwd - s * left, y_m + s * fwd + c * left,
                        CORNER_DOT_RADIUS_M))
    return tuple(dots)
