"""Kickoff formation: where a team's robots stand when a simulated match starts."""

from __future__ import annotations

import math

from robot_ctrl import wrap
from vision.field import Field, attack_sign


def kickoff_formation(field_: Field, team: str, n: int) -> list[tuple[float, float, float]]:
    """Start poses (x_m, y_m, theta_rad) of ``n`` robots of ``team`` in their own half.

    Robot 0 stands on its goal line's centre 0.2 m into the field (keeper);
    the others stand in up to three per column on columns between 15 % and
    75 % of the half length from the halfway line (outside the centre
    circle), spread over ±35 % of the field width; all face the opponent goal.
    """
    sign = -attack_sign(team)  # the side of the own half
    theta = wrap(0.0 if sign < 0 else math.pi)
    poses = [(sign * (field_.half_length_m - 0.2), 0.0, theta)]
    players = n - 1
    if players <= 0:
        return poses[:n]
    columns = math.ceil(players / 3)
    per_column = [players // columns + (1 if c < players % columns else 0)
                  for c in range(columns)]
    hl, hw = field_.half_length_m, field_.half_width_m
    for c, count in enumerate(per_column):
        f = 0.15 if columns == 1 else 0.15 + 0.6 * c / (columns - 1)
        x = sign * max(f * hl, field_.center_circle_radius_m + 0.15)
        for j in range(count):
            y = 0.0 if count == 1 else -0.35 * field_.width_m + 0.7 * field_.width_m * j / (
                count - 1)
            poses.append((x, min(max(y, -hw + 0.2), hw - 0.2), theta))
    return poses


__all__ = ["kickoff_formation"]
