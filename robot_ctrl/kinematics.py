"""Omni-wheel kinematics: the paper's eq. 1 (decomposition) and eq. 2 (synthesis).

Robot frame (DESIGN.md §3): X right, Y forward, ω counter-clockwise. Wheel i
sits at position angle αi counter-clockwise from forward; the paper measures
its angle from X, φi = αi + 90°, and its drive direction is (-sin φi, cos φi).
"""

from __future__ import annotations

import math
from collections.abc import Sequence


def _solve3(a: list[list[float]], b: list[float]) -> list[float]:
    """Solve a 3×3 system by Gaussian elimination with partial pivoting."""
    m = [[*row, b[i]] for i, row in enumerate(a)]
    for col in range(3):
        pivot = max(range(col, 3), key=lambda r: abs(m[r][col]))
        if abs(m[pivot][col]) < 1e-12:
            raise ValueError("wheel geometry: DᵀD is singular (wheels cannot span vx, vy, ω)")
        m[col], m[pivot] = m[pivot], m[col]
        for r in range(col + 1, 3):
            f = m[r][col] / m[col][col]
            for c in range(col, 4):
                m[r][c] -= f * m[col][c]
    x = [0.0, 0.0, 0.0]
    for r in (2, 1, 0):
        x[r] = (m[r][3] - sum(m[r][c] * x[c] for c in range(r + 1, 3))) / m[r][r]
    return x


class OmniKinematics:
    """Decomposition ``m = D v`` (eq. 1) and synthesis ``v = D⁺ m`` (eq. 2).

    ``D`` has one row per wheel, ``[-sin φi, cos φi, Ri]`` with φi = αi + 90°,
    mapping the body velocity ``v = [vx, vy, ω]`` (m/s, m/s, rad/s) to wheel
    surface speeds ``m`` (m/s). ``D⁺ = (DᵀD)⁻¹Dᵀ`` is the least-squares
    inverse, precomputed once; ``D⁺D = I``.

    Args:
        wheel_angles_deg: position angles αi from robot forward, degrees.
        wheel_distances_m: Ri, one value for all wheels or one per wheel, m.
    """

    def __init__(self, wheel_angles_deg: Sequence[float],
                 wheel_distances_m: float | Sequence[float]) -> None:
        angles = [float(a) for a in wheel_angles_deg]
        if len(angles) < 3:
            raise ValueError("wheel_angles_deg: needs at least 3 wheels")
        if isinstance(wheel_distances_m, (int, float)):
            distances = [float(wheel_distances_m)] * len(angles)
        else:
            distances = [float(d) for d in wheel_distances_m]
        if len(distances) != len(angles):
            raise ValueError(f"wheel_distances_m: needs {len(angles)} values")
        if not all(math.isfinite(d) and d > 0 for d in distances):
            raise ValueError("wheel_distances_m: must be finite and > 0")
        rows = []
        for alpha_deg, r in zip(angles, distances, strict=True):
            phi = math.radians(alpha_deg + 90.0)
            rows.append((-math.sin(phi), math.cos(phi), r))
        self.D: tuple[tuple[float, float, float], ...] = tuple(rows)
        # DᵀD (3×3) and D⁺ = (DᵀD)⁻¹Dᵀ (3×n), column by column.
        dtd = [[sum(row[i] * row[j] for row in rows) for j in range(3)] for i in range(3)]
        columns = [_solve3(dtd, list(row)) for row in rows]
        self.D_pinv: tuple[tuple[float, ...], ...] = tuple(
            tuple(col[i] for col in columns) for i in range(3))
        self.wheel_count = len(rows)

    @classmethod
    def from_params(cls, params: object) -> OmniKinematics:
        """Build from a :class:`~robot_ctrl.params.RobotParams`."""
        return cls(params.wheel_angles_deg, params.wheel_distances_m)  # type: ignore[attr-defined]

    def wheel_speeds(self, vx_mps: float, vy_mps: float,
                     omega_rad_s: float) -> tuple[float, ...]:
        """Eq. 1: wheel surface speeds (m/s) for a body velocity."""
        return tuple([a * vx_mps + b * vy_mps + r * omega_rad_s for a, b, r in self.D])

    def body_velocity(self, wheel_speeds_mps: Sequence[float]) -> tuple[float, float, float]:
        """Eq. 2: least-squares body velocity ``(vx, vy, ω)`` from wheel speeds."""
        px, py, pw = self.D_pinv
        vx = vy = w = 0.0
        for i, m in enumerate(wheel_speeds_mps):
            vx += px[i] * m
            vy += py[i] * m
            w += pw[i] * m
        return (vx, vy, w)

    def yaw_rate(self, wheel_speeds_mps: Sequence[float]) -> float:
        """ω row of eq. 2 alone, rad/s."""
        pw = self.D_pinv[2]
        w = 0.0
        for i, m in enumerate(wheel_speeds_mps):
            w += pw[i] * m
        return w
