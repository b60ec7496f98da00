"""The SSL ball: size, mass, carpet friction (sliding, then rolling), bounces."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vision.field import BALL_MASS_KG, BALL_RADIUS_M

MAX_BALL_SPEED_MPS = 6.5
"""SSL rules: the ball may not be kicked faster than 6.5 m/s."""


@dataclass(frozen=True)
class BallParams:
    """Ball of the SSL rules with carpet friction as ER-Force's simulator models it.

    Attributes:
        radius_m: 43 mm diameter golf ball.
        mass_kg: 46 g.
        mu_slide: sliding friction on carpet (≈ 0.35) while the ball slips,
            e.g. right after a flat kick.
        roll_decel_mps2: deceleration while rolling (≈ 0.35 m/s²).
        elasticity: restitution against walls and robots.
    """

    radius_m: float = BALL_RADIUS_M
    mass_kg: float = BALL_MASS_KG
    mu_slide: float = 0.35
    roll_decel_mps2: float = 0.35
    elasticity: float = 0.6

    def __post_init__(self) -> None:
        for name in ("radius_m", "mass_kg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
        for name in ("mu_slide", "roll_decel_mps2", "elasticity"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True, slots=True)
class BallState:
    """The ball's physical truth (world frame).

    Attributes:
        x_m, y_m: centre position, m.
        vx_mps, vy_mps: centre velocity, m/s.
        rolling: True when the ball rolls without slipping.
    """

    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float
    rolling: bool
