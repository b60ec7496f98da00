"""The SSL ball: size, mass, carpet friction (sliding, then rolling), bounces."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from vision.field import BALL_MASS_KG, BALL_RADIUS_M
from vision.field import MAX_BALL_SPEED_MPS as MAX_BALL_SPEED_MPS

# MAX_BALL_SPEED_MPS (6.5 m/s, re-exported from vision.field): the rules' cap on the
# ball's speed after a kick; sim2d.actuators caps every kick to it.

MAX_KICK_SPEED_MPS = 10.0
"""Fastest kick a script may ask of a kicker (``World.kick``), m/s.

The rules cap the ball at 6.5 m/s, so a kick between 6.5 and 10 m/s is
accepted and capped (a team may arm its kicker at full power); SSL solenoid
kickers reach about 8–10 m/s before teams limit them in firmware, so a request
above 10 m/s is no kick any robot can give and is rejected (ValueError).
"""

MAX_PLACED_BALL_SPEED_MPS = 10.0
"""Fastest ball a script may place (``World.add_ball``, ``World.place_ball``), m/s.

Faster than a legal kick on purpose, so a script can stage an illegal shot
(6.5–10 m/s) for the referee to detect, but no faster than the hardest kick
any SSL robot produces (≈ 10 m/s, see :data:`MAX_KICK_SPEED_MPS`). The bound
also keeps the simulation sound: at 10 m/s the ball moves 12 mm a tick, less
than its 21.5 mm radius, so it cannot pass through a wall or a robot between
two ticks (1000 m/s moved 1.2 m a tick and left the field).
"""


BALL_LIMITS: dict[str, tuple[float, float, str]] = {
    "radius_m": (0.01, 0.05, " m"),
    "mass_kg": (0.01, 0.5, " kg"),
    "mu_slide": (0.0, 2.0, ""),
    "roll_decel_mps2": (0.0, 5.0, " m/s²"),
    "elasticity": (0.0, 1.0, ""),
}
"""Allowed range (inclusive) and unit of each :class:`BallParams` field (reasons there)."""


@dataclass(frozen=True)
class BallParams:
    """Ball of the SSL rules with carpet friction as ER-Force's simulator models it.

    Limits (ValueError outside them, naming the field): any ball a robot can
    kick and a carpet can carry, with a wide margin around the SSL ball.

    ==================  =====================  ==========================================
    field               allowed                why
    ==================  =====================  ==========================================
    radius_m            0.01 – 0.05 m          golf ball 21.5 mm; a larger ball fits no
                                               dribbler; a smaller one at the 10 m/s speed
                                               limit (12 mm a tick) could skip through a
                                               5 mm wall between two ticks
    mass_kg             0.01 – 0.5 kg          golf ball 46 g; a football is 0.43 kg
    mu_slide            0 – 2                  carpet ≈ 0.35; no dry contact of a ball on
                                               carpet reaches μ = 2
    roll_decel_mps2     0 – 5 m/s²             carpet ≈ 0.35 m/s²; 5 m/s² stops a 6.5 m/s
                                               ball within 4 m, as only sand would
    elasticity          0 – 1                  restitution above 1 would create energy at
                                               every bounce (the ball speeds up without end)
    ==================  =====================  ==========================================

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
        for name in ("radius_m", "mass_kg", "mu_slide", "roll_decel_mps2", "elasticity"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"{name}: must be a number, got {value!r}")
        for name in ("radius_m", "mass_kg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
        for name in ("mu_slide", "roll_decel_mps2", "elasticity"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")
        for name, (lo, hi, unit) in BALL_LIMITS.items():
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise ValueError(f"{name}: must be within [{lo:g}, {hi:g}]{unit} "
                                 f"(see BallParams), got {value!r}")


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
