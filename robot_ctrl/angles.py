"""The one wrap function, and unwrapping of heading sequences.

Every difference of headings in the project goes through :func:`wrap`.
"""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi


def wrap(angle_rad: float) -> float:
    """Wrap an angle to [-π, π).

    ``wrap(a) = ((a + π) mod 2π) − π``, with the exact floating-point
    remainder (``math.fmod``), so even huge inputs land in range. Non-finite
    input comes back unchanged (NaN stays NaN) so that callers can reject it.
    """
    if not math.isfinite(angle_rad):
        return angle_rad
    r = math.fmod(angle_rad + math.pi, TWO_PI)
    if r < 0.0:
        r += TWO_PI
    wrapped = r - math.pi
    # Rounding can land exactly on +π; the interval is half-open.
    if wrapped >= math.pi:
        wrapped -= TWO_PI
    return wrapped


def angle_diff(a_rad: float, b_rad: float) -> float:
    """Signed smallest difference ``a - b`` wrapped to [-π, π)."""
    return wrap(a_rad - b_rad)


def unwrap_step(previous_unwrapped_rad: float, wrapped_rad: float) -> float:
    """Continue an unwrapped heading with a new wrapped sample.

    ``θu[k] = θu[k-1] + wrap(θ[k] - θu[k-1])``: valid while the true heading
    changes by less than π between samples.
    """
    return previous_unwrapped_rad + wrap(wrapped_rad - previous_unwrapped_rad)


def is_wrapped(angle_rad: float) -> bool:
    """True when the angle is a canonical heading in [-π, π)."""
    return -math.pi <= angle_rad < math.pi
