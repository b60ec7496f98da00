"""Compass deviation correction: the result of "swinging the compass", applied on the robot.

Residual hard and soft iron make a compass reading c differ from the true
heading by a deviation that repeats once and twice per turn. Its harmonics,
fitted once per robot against a reference (``smallsize`` does it against
the overhead camera), are removed from every reading::

    dev(c) = a0 + a1·cos c + b1·sin c + a2·cos 2c + b2·sin 2c
    θ = wrap(c − dev(c))
"""

from __future__ import annotations

import math

from robot_ctrl.angles import wrap

HARMONIC_TERMS = 5
"""Coefficients of a deviation curve: a0, a1, b1, a2, b2 (rad)."""


def deviation_rad(compass_rad: float, coeffs: tuple[float, ...]) -> float:
    """dev(c) for a reading c (rad); 0 for an empty coefficient tuple."""
    if not coeffs:
        return 0.0
    a0, a1, b1, a2, b2 = coeffs
    return (a0 + a1 * math.cos(compass_rad) + b1 * math.sin(compass_rad)
            + a2 * math.cos(2.0 * compass_rad) + b2 * math.sin(2.0 * compass_rad))


def corrected_rad(compass_rad: float, coeffs: tuple[float, ...]) -> float:
    """The reading with its deviation removed, ``wrap(c − dev(c))``."""
    return wrap(compass_rad - deviation_rad(compass_rad, coeffs)) if coeffs else compass_rad
