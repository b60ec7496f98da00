"""Role assignment: robots to role slots by the Hungarian method, with hysteresis.

``cost[i][j]`` = distance of robot i to role slot j's spot; the minimum-cost
one-to-one assignment (``scipy.optimize.linear_sum_assignment``, the Hungarian
method) with every robot's current slot made cheaper by ``hysteresis`` so
roles switch only when it clearly pays (:mod:`strategy.team` builds the costs).
"""

from __future__ import annotations

from collections.abc import Sequence

from scipy.optimize import linear_sum_assignment


def assign_roles(costs: Sequence[Sequence[float]], current: Sequence[int | None],
                 hysteresis: float) -> list[int]:
    """Slot for each robot (row): the minimum-total-cost assignment (Hungarian method),
    with ``current[i]``'s cost lowered by ``hysteresis`` (no flicker on small changes).

    ``costs`` is robots × slots with at least as many slots as robots.
    """
    rows = [list(r) for r in costs]
    for i, j in enumerate(current):
        if j is not None and 0 <= j < len(rows[i]):
            rows[i][j] -= hysteresis
    r, c = linear_sum_assignment(rows)
    out = [0] * len(rows)
    for i, j in zip(r.tolist(), c.tolist(), strict=True):
        out[i] = j
    return out


__all__ = ["assign_roles"]
