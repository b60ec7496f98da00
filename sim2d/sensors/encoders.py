"""Incremental wheel encoders, vectorised over robots and wheels.

An encoder counts the rotation of the motor shaft, so it measures wheel
rotation, not ground speed: wheel slip is invisible to it. With
``c = counts_per_motor_rev · gear_ratio`` counts per wheel revolution and
φ the accumulated true wheel angle (rad), the counter holds::

    n(φ) = floor(φ · c / 2π)

and a read returns ``Δn[k] = n(φ[k]) − n(φ[k−1])``. The counter is computed
from the absolute angle every time, so the sum of all deltas is exactly
``n(φ_last) − n(φ_0)``: the fractional remainder is carried and no count is
ever lost. The true angle is known to within one count, ``2π / c`` rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

__all__ = ["EncoderBank", "EncoderParams", "counts_to_speed_mps"]


@dataclass(frozen=True, slots=True)
class EncoderParams:
    """Encoder and gear parameters (RoboJackets-class drive, DESIGN.md §4).

    Attributes:
        counts_per_motor_rev: quadrature counts per motor revolution (counts),
            >= 1; default 2048 (a 512-line encoder read on all four edges).
        gear_ratio: motor revolutions per wheel revolution (dimensionless), > 0;
            default 3.0 (3:1 reduction).
    """

    counts_per_motor_rev: int = 2048
    gear_ratio: float = 3.0

    def __post_init__(self) -> None:
        counts = self.counts_per_motor_rev
        if isinstance(counts, bool) or not isinstance(counts, int) or counts < 1:
            raise ValueError(f"counts_per_motor_rev must be an int >= 1, got {counts!r}")
        if not (math.isfinite(self.gear_ratio) and self.gear_ratio > 0.0):
            raise ValueError(f"gear_ratio must be finite and > 0, got {self.gear_ratio!r}")

    @property
    def counts_per_wheel_rev(self) -> float:
        """Counts per wheel revolution c = counts_per_motor_rev · gear_ratio (6144 by default)."""
        return self.counts_per_motor_rev * self.gear_ratio

    @property
    def rad_per_count(self) -> float:
        """Wheel rotation of one count (rad): 2π / c."""
        return 2.0 * math.pi / self.counts_per_wheel_rev


@njit(cache=True)
def _read_counts(angle: np.ndarray, counts_per_rad: float, counts: np.ndarray,
                 delta: np.ndarray) -> bool:  # pragma: no cover - compiled
    """``n = floor(φ·c/2π)``, ``Δn = n − n_prev``, in place; False (nothing changed) on
    a non-finite angle."""
    for i in range(angle.shape[0]):
        for j in range(angle.shape[1]):
            if not np.isfinite(angle[i, j]):
                return False
    for i in range(angle.shape[0]):
        for j in range(angle.shape[1]):
            n = np.int64(np.floor(angle[i, j] * counts_per_rad))
            delta[i, j] = n - counts[i, j]
            counts[i, j] = n
    return True


class EncoderBank:
    """Encoders on every wheel of ``n_robots`` robots (see the module docstring).

    The counters start from a wheel angle of 0 rad (or the angle given to
    :meth:`reset`).
    """

    __slots__ = ("_counts", "_counts_per_rad", "_n", "_params", "_wheels")

    def __init__(self, params: EncoderParams, n_robots: int, n_wheels: int = 4) -> None:
        """Create the counters, all at zero.

        Args:
            params: encoder parameters.
            n_robots: number of robots (>= 1).
            n_wheels: wheels per robot (>= 1).
        """
        for name, value in (("n_robots", n_robots), ("n_wheels", n_wheels)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an int >= 1, got {value!r}")
        self._params = params
        self._n = n_robots
        self._wheels = n_wheels
        self._counts_per_rad = params.counts_per_wheel_rev / (2.0 * math.pi)
        self._counts: NDArray[np.int64] = np.zeros((n_robots, n_wheels), dtype=np.int64)

    @property
    def params(self) -> EncoderParams:
        """The encoder parameters."""
        return self._params

    @property
    def counts_per_wheel_rev(self) -> float:
        """Counts per wheel revolution c."""
        return self._params.counts_per_wheel_rev

    @property
    def position_counts(self) -> NDArray[np.int64]:
        """Absolute counter values n(φ) at the last read (counts), shape (n, wheels); a copy."""
        return self._counts.copy()

    def _count(self, wheel_angle_rad: NDArray[np.float64]) -> NDArray[np.int64]:
        """n(φ) = floor(φ · c / 2π) for a checked (n, wheels) angle array."""
        angle = np.asarray(wheel_angle_rad, dtype=np.float64)
        if angle.shape != self._counts.shape:
            raise ValueError(
                f"wheel_angle_rad must have shape {self._counts.shape}, got {angle.shape}"
            )
        if not np.all(np.isfinite(angle)):
            raise ValueError("wheel_angle_rad must be finite")
        return np.floor(angle * self._counts_per_rad).astype(np.int64)

    def reset(self, wheel_angle_rad: NDArray[np.float64]) -> None:
        """Take ``wheel_angle_rad`` (rad, shape (n, wheels)) as the reference of the next read."""
        self._counts = self._count(wheel_angle_rad)

    def read(self, wheel_angle_rad: NDArray[np.float64]) -> NDArray[np.int64]:
        """Count deltas since the previous read.

        Args:
            wheel_angle_rad: accumulated true wheel rotation φ (rad, counter-clockwise
                about the wheel axle as the motor turns forward), shape (n, wheels).

        Returns:
            ``Δn = n(φ) − n(φ_prev)`` (counts, int64), shape (n, wheels).
        """
        angle = np.asarray(wheel_angle_rad, dtype=np.float64)
        if angle.shape != self._counts.shape:
            raise ValueError(
                f"wheel_angle_rad must have shape {self._counts.shape}, got {angle.shape}"
            )
        delta = np.empty_like(self._counts)
        if not _read_counts(angle, self._counts_per_rad, self._counts, delta):
            raise ValueError("wheel_angle_rad must be finite")
        return delta


def counts_to_speed_mps(
    delta_counts: ArrayLike,
    wheel_radius_m: float,
    counts_per_wheel_rev: float,
    period_s: float,
) -> NDArray[np.float64]:
    """Wheel surface speed from count deltas.

    ``v = Δn · 2π·r / (c · T)`` (m/s), with r the wheel radius (m), c the counts
    per wheel revolution and T the period over which Δn was counted (s). One
    count per period is the speed resolution (0.0041 m/s for r = 0.0285 m,
    c = 6144, T = 1/140 s).
    """
    if not (math.isfinite(wheel_radius_m) and wheel_radius_m > 0.0):
        raise ValueError(f"wheel_radius_m must be finite and > 0, got {wheel_radius_m!r}")
    if not (math.isfinite(counts_per_wheel_rev) and counts_per_wheel_rev > 0.0):
        raise ValueError(
            f"counts_per_wheel_rev must be finite and > 0, got {counts_per_wheel_rev!r}"
        )
    if not (math.isfinite(period_s) and period_s > 0.0):
        raise ValueError(f"period_s must be finite and > 0, got {period_s!r}")
    metres_per_count = 2.0 * math.pi * wheel_radius_m / counts_per_wheel_rev
    return np.asarray(delta_counts, dtype=np.float64) * (metres_per_count / period_s)
