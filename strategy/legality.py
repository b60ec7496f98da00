"""Where a robot may go: inside the field, out of the forbidden defense areas, out of a
keep-out circle around the ball (world frame, m).

* **Forbidden boxes** (:func:`defense_boxes`): each defense area
  (:meth:`vision.field.Field.defense_area`) a robot may not enter — both for a
  field player, the opponents' one for the keeper — grown by ``grow_m`` (robot
  radius + margin, so that the robot's hull stays off the area) on its three
  field sides and reaching 1 m behind the goal line, as a box
  ``(x_lo, x_hi, y_lo, y_hi)``. The stretch moves in world coordinates,
  ``x = x_stretch + s·grow_m`` (``s`` the area's attack sign), the sides to
  ``|y| = w/2 + grow_m``.
* **Legal target** (:func:`legal_point`): a point is clamped into the field
  (``|x| ≤ lim_x``, ``|y| ≤ lim_y``), leaves a box by its nearest field-side
  edge, then, inside the keep-out circle, goes radially out onto it,
  ``p = c + r·(q − c)/|q − c|``; where that ``p`` is not allowed (the circle
  reaches beyond a field line or into a box, e.g. a ball at a corner) the
  answer is the allowed point of the circle nearest to ``p``: the allowed arcs
  end where the circle crosses a field line or a box edge
  (:func:`circle_crossings`), so it is the nearest allowed one of those.
"""

from __future__ import annotations

import math

from vision.field import TEAMS, Field

Box = tuple[float, float, float, float]
"""A forbidden axis-aligned box (x_lo, x_hi, y_lo, y_hi), m."""

EDGE_TOL_M = 1e-9
"""Points this close to a field line or box edge count as on it (crossings are computed)."""

BEHIND_GOAL_LINE_M = 1.0
"""How far a forbidden box reaches behind the goal line, m (beyond the walls)."""


def defense_boxes(field: Field, team: str, is_keeper: bool, grow_m: float) -> list[Box]:
    """The defense areas a robot of ``team`` may not enter, grown by ``grow_m`` (module
    docstring): the −x (blue) area first, then the +x (yellow) one; the keeper may
    enter its own. Empty on a field without defense areas."""
    boxes = []
    for side in TEAMS:
        area = field.defense_area(side)
        if area is None or (is_keeper and side == team):
            continue
        x_behind, _ = area.to_world(-BEHIND_GOAL_LINE_M, 0.0)
        x_stretch, _ = area.to_world(area.u_max_m, 0.0)
        x_front = x_stretch + area.sign * grow_m
        half = area.half_width_m + grow_m
        boxes.append((min(x_behind, x_front), max(x_behind, x_front), -half, half))
    return boxes


def allowed(x: float, y: float, lim_x: float, lim_y: float, boxes: list[Box]) -> bool:
    """True when (x, y) is within the field limits (|x| ≤ lim_x, |y| ≤ lim_y) and not
    strictly inside any of ``boxes``, m."""
    t = EDGE_TOL_M
    if abs(x) > lim_x + t or abs(y) > lim_y + t:
        return False
    return all(not (x0 + t < x < x1 - t and y0 + t < y < y1 - t) for x0, x1, y0, y1 in boxes)


def circle_crossings(cx: float, cy: float, r: float, lim_x: float, lim_y: float,
                     boxes: list[Box]) -> list[tuple[float, float]]:
    """Points where the circle (cx, cy, r) crosses the field lines x = ±lim_x, y = ±lim_y
    and the lines of the boxes' edges: on a vertical line x = X,
    ``(X, cy ± √(r² − (X − cx)²))`` when |X − cx| ≤ r; likewise on horizontal ones."""
    xs = [-lim_x, lim_x]
    ys = [-lim_y, lim_y]
    for x0, x1, y0, y1 in boxes:
        xs += (x0, x1)
        ys += (y0, y1)
    out = []
    r2 = r * r
    for xl in xs:
        h2 = r2 - (xl - cx) ** 2
        if h2 >= 0.0:
            h = math.sqrt(h2)
            out += ((xl, cy + h), (xl, cy - h))
    for yl in ys:
        h2 = r2 - (yl - cy) ** 2
        if h2 >= 0.0:
            h = math.sqrt(h2)
            out += ((cx + h, yl), (cx - h, yl))
    return out


def legal_point(x: float, y: float, lim_x: float, lim_y: float, boxes: list[Box],
                keepout: tuple[float, float, float] | None, sign: float
                ) -> tuple[float, float]:
    """The nearest allowed point to (x, y) (module docstring), m.

    Args:
        x, y: the wish, m.
        lim_x, lim_y: the field limits, m.
        boxes: the forbidden boxes (:func:`defense_boxes`).
        keepout: (cx, cy, r) circle to stay out of, or None.
        sign: the team's attack sign; a wish at the circle's centre leaves it
            towards the own goal (−sign along x).

    The field clamp comes last (it only removes rounding, or decides if no point
    of the circle is allowed).
    """
    x = min(max(x, -lim_x), lim_x)
    y = min(max(y, -lim_y), lim_y)
    for x0, x1, y0, y1 in boxes:
        if x0 < x < x1 and y0 < y < y1:
            # Leave by the nearest field-side edge (front or the two sides).
            options = [(abs(y - y0), x, y0 - 1e-3), (abs(y1 - y), x, y1 + 1e-3)]
            if x0 > 0:
                options.append((abs(x - x0), x0 - 1e-3, y))
            else:
                options.append((abs(x1 - x), x1 + 1e-3, y))
            _, x, y = min(options)
    if keepout is None:
        return x, y
    cx, cy, r = keepout
    dx, dy = x - cx, y - cy
    d = math.hypot(dx, dy)
    if d >= r:
        return x, y
    if d < 1e-6:
        dx, dy, d = -sign, 0.0, 1.0
    px, py = cx + dx * r / d, cy + dy * r / d
    if not allowed(px, py, lim_x, lim_y, boxes):
        best, bx, by = math.inf, px, py
        for qx, qy in circle_crossings(cx, cy, r, lim_x, lim_y, boxes):
            e = (qx - px) ** 2 + (qy - py) ** 2
            if e < best and allowed(qx, qy, lim_x, lim_y, boxes):
                best, bx, by = e, qx, qy
        px, py = bx, by
    return min(max(px, -lim_x), lim_x), min(max(py, -lim_y), lim_y)


__all__ = [
    "BEHIND_GOAL_LINE_M",
    "EDGE_TOL_M",
    "Box",
    "allowed",
    "circle_crossings",
    "defense_boxes",
    "legal_point",
]
