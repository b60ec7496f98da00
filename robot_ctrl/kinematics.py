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


def _symmetric_eigenvalues(a: list[list[float]]) -> tuple[float, float, float]:
    """Eigenvalues of a symmetric 3×3 matrix, largest first (closed form, Smith 1961)."""
    p1 = a[0][1] ** 2 + a[0][2] ** 2 + a[1][2] ** 2
    if p1 == 0.0:
        d = sorted((a[0][0], a[1][1], a[2][2]), reverse=True)
        return (d[0], d[1], d[2])
    q = (a[0][0] + a[1][1] + a[2][2]) / 3.0
    p = math.sqrt(((a[0][0] - q) ** 2 + (a[1][1] - q) ** 2 + (a[2][2] - q) ** 2
                   + 2.0 * p1) / 6.0)
    b = [[(a[i][j] - (q if i == j else 0.0)) / p for j in range(3)] for i in range(3)]
    det = (b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
           - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
           + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]))
    phi = math.acos(max(-1.0, min(1.0, det / 2.0))) / 3.0
    e1 = q + 2.0 * p * math.cos(phi)
    e3 = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    return (e1, 3.0 * q - e1 - e3, e3)


def condition_number(wheel_angles_deg: Sequence[float],
                     wheel_distances_m: float | Sequence[float]) -> float:
    """Condition number of eq. 1's ``D`` with its ω column divided by the mean R.

    The ratio of the largest to the smallest singular value: how much eq. 2
    (``v = D⁺ m``) can amplify a relative error of the wheel speeds. Scaling
    the ω column by the mean R makes it independent of the robot's size
    (rad/s against m/s). Butterfly and 3-wheel SSL layouts give 1.4–2.5;
    ``inf`` when ``DᵀD`` is singular (the wheels cannot produce every body
    velocity, e.g. all at one angle, or pairs on one line).
    """
    angles = [float(a) for a in wheel_angles_deg]
    if isinstance(wheel_distances_m, (int, float)):
        distances = [float(wheel_distances_m)] * len(angles)
    else:
        distances = [float(d) for d in wheel_distances_m]
    if len(distances) != len(angles) or not angles:
        raise ValueError(f"wheel_distances_m: needs {len(angles)} values")
    if not all(math.isfinite(v) for v in (*angles, *distances)):
        return math.inf
    mean_r = sum(distances) / len(distances)
    rows = []
    for alpha_deg, r in zip(angles, distances, strict=True):
        phi = math.radians(alpha_deg + 90.0)
        rows.append((-math.sin(phi), math.cos(phi), r / mean_r))
    dtd = [[sum(row[i] * row[j] for row in rows) for j in range(3)] for i in range(3)]
    largest, _, smallest = _symmetric_eigenvalues(dtd)
    if not largest > 0.0 or smallest <= 1e-12 * largest:
        return math.inf
    return math.sqrt(largest / smallest)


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
        if not all(math.isfinite(a) for a in angles):
            raise ValueError(f"wheel_angles_deg: must be finite, got {tuple(angles)}")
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
