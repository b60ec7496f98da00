"""The simulated robot "as built": chassis, drive motors, wheels, mechanical errors.

The controller on the robot knows only the nominal :class:`robot_ctrl.RobotParams`;
the simulator builds each robot from those values plus the deviations of a
real build (:class:`AsBuiltErrors`), which are what make encoder-only heading
drift (the paper's weakness 2).

Robot body frame used here: (forward, left), i.e. the paper's (Y, −X). Wheel
i at position angle αi counter-clockwise from forward sits at
``p = R·(cos α, sin α)`` and drives along ``d = (−sin α, cos α)`` (positive
speed turns the robot counter-clockwise); its rollers let it move freely
along ``e = (cos α, sin α)`` up to a small roller friction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robot_ctrl import RobotParams

GRAVITY_MPS2 = 9.81


def _positive(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")


def _nonnegative(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True)
class ChassisParams:
    """Rigid chassis of an SSL robot (DESIGN.md §4).

    Attributes:
        mass_kg: total mass (UBC Thunderbots measured 2.5 kg).
        radius_m: chassis radius (SSL rules: ≤ 0.09 m).
        front_flat_m: distance of the flat front (dribbler face) from the
            centre (the SSL standard pattern's top has it 55 mm ahead).
        height_m: height of the top, where the pattern (marker plane) is
            (SSL-Vision's default robot height 140 mm).
        yaw_inertia_kgm2: moment of inertia about the vertical axis. A
            uniform disc of 2.5 kg and 0.09 m has ½·m·r² = 0.0101 kg·m²; the
            motors and battery sit inside the wheel circle, so 0.8 of that is
            used.
        elasticity: restitution of chassis contacts (hard plastic and
            aluminium shells bounce little); pymunk multiplies the two
            bodies' values, and walls carry 1.0.
        friction: Coulomb friction of chassis-to-chassis and chassis-to-wall
            contacts.
    """

    mass_kg: float = 2.5
    radius_m: float = 0.09
    front_flat_m: float = 0.055
    height_m: float = 0.14
    yaw_inertia_kgm2: float = 0.8 * 0.5 * 2.5 * 0.09**2
    elasticity: float = 0.3
    friction: float = 0.4

    def __post_init__(self) -> None:
        for name in ("mass_kg", "radius_m", "front_flat_m", "height_m", "yaw_inertia_kgm2"):
            _positive(name, getattr(self, name))
        if self.front_flat_m >= self.radius_m:
            raise ValueError("front_flat_m: must be smaller than radius_m")
        _nonnegative("elasticity", self.elasticity)
        _nonnegative("friction", self.friction)


@dataclass(frozen=True)
class DriveParams:
    """Drive train of one wheel, as built (the same for the four wheels).

    A 50 W-class flat brushless motor with a 12 V winding through a 3:1 gear
    (DESIGN.md §4; RoboJackets / TIGERs-class drives).

    Attributes:
        torque_constant_nm_per_a: kt; the back-EMF constant in V·s/rad is the
            same number.
        resistance_ohm: winding resistance.
        current_limit_a: the motor driver's current limit.
        gear_ratio: motor turns per wheel turn.
        supply_v: battery voltage (4S LiPo).
        rotor_inertia_kgm2: rotor inertia (135 g·cm²), seen at the wheel
            multiplied by gear².
        wheel_inertia_kgm2: omni wheel with rollers, ≈ 40 g at 28.5 mm.
        viscous_nms: viscous friction of gear and bearings at the wheel.
        coulomb_nm: dry friction of gear and bearings at the wheel.
        mu_drive: carpet friction along the drive direction (grSim: 0.8).
        mu_lateral: friction along the roller axis (grSim: 0.05).
    """

    torque_constant_nm_per_a: float = 0.0255
    resistance_ohm: float = 0.8
    current_limit_a: float = 10.0
    gear_ratio: float = 3.0
    supply_v: float = 14.8
    rotor_inertia_kgm2: float = 1.35e-5
    wheel_inertia_kgm2: float = 1.6e-5
    viscous_nms: float = 2e-4
    coulomb_nm: float = 0.005
    mu_drive: float = 0.8
    mu_lateral: float = 0.05

    def __post_init__(self) -> None:
        for name in ("torque_constant_nm_per_a", "resistance_ohm", "current_limit_a",
                     "gear_ratio", "supply_v", "rotor_inertia_kgm2", "wheel_inertia_kgm2",
                     "mu_drive"):
            _positive(name, getattr(self, name))
        for name in ("viscous_nms", "coulomb_nm", "mu_lateral"):
            _nonnegative(name, getattr(self, name))

    @property
    def inertia_at_wheel_kgm2(self) -> float:
        """``J_w = g²·J_rotor + J_wheel``, kg·m²."""
        return self.gear_ratio**2 * self.rotor_inertia_kgm2 + self.wheel_inertia_kgm2


@dataclass(frozen=True)
class AsBuiltErrors:
    """How a built robot differs from its drawing (systematic means and per-wheel spread).

    Defaults and their physical reasons:

    * ``radius_mean``: +1.5 %. The nominal 28.5 mm is the drawing radius of
      the wheel; the rollers' rubber and their diameter tolerance make the
      rolling envelope about 0.4 mm larger.
    * ``distance_mean``: −1.8 %. The contact of a double-row omni wheel
      alternates between its two roller rows, a few millimetres either side
      of the nominal wheel plane; with the chassis plate flexing under the
      load the inner row carries more, so the mean contact sits ≈ 1.5 mm
      inside the nominal R = 80 mm.
    * ``radius_std`` 0.3 %, ``distance_std`` 0.6 %, ``angle_std_deg`` 0.5°:
      per-wheel scatter from machining and mounting.

    Together the means make the robot turn ``(1 + 0.015)/(1 − 0.018) − 1 ≈
    3.4 %`` more than its encoders report, so an encoder-only robot
    over-rotates by about 3–3.5 % of each commanded angle, as the paper's
    Table 1 shows (2.42° at 90° … 12.6° at 360°). Translation is disturbed
    too: scatter of radius and angle between wheels couples straight motion
    into rotation.
    """

    radius_mean: float = 0.015
    radius_std: float = 0.003
    distance_mean: float = -0.018
    distance_std: float = 0.006
    angle_std_deg: float = 0.5

    def __post_init__(self) -> None:
        for name in ("radius_mean", "distance_mean"):
            value = getattr(self, name)
            if not (math.isfinite(value) and abs(value) < 0.5):
                raise ValueError(f"{name}: must be finite and within ±0.5, got {value!r}")
        for name in ("radius_std", "distance_std", "angle_std_deg"):
            _nonnegative(name, getattr(self, name))

    @classmethod
    def none(cls) -> AsBuiltErrors:
        """A perfect robot: exactly the nominal geometry."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class RobotBuild:
    """One robot as built: the true per-wheel geometry the physics uses.

    Attributes:
        wheel_angles_deg: true position angles αi, degrees.
        wheel_distances_m: true contact distances Ri, m.
        wheel_radii_m: true effective rolling radii ri, m.
    """

    wheel_angles_deg: tuple[float, ...]
    wheel_distances_m: tuple[float, ...]
    wheel_radii_m: tuple[float, ...]

    @classmethod
    def draw(cls, nominal: RobotParams, errors: AsBuiltErrors,
             rng: np.random.Generator) -> RobotBuild:
        """Draw a build: nominal values with systematic means plus per-wheel scatter."""
        n = nominal.wheel_count
        angles = (np.asarray(nominal.wheel_angles_deg)
                  + errors.angle_std_deg * rng.standard_normal(n))
        dist = np.asarray(nominal.wheel_distances_m) * (
            1.0 + errors.distance_mean + errors.distance_std * rng.standard_normal(n))
        radii = nominal.wheel_radius_m * (
            1.0 + errors.radius_mean + errors.radius_std * rng.standard_normal(n))
        return cls(tuple(angles.tolist()), tuple(dist.tolist()), tuple(radii.tolist()))

    @property
    def wheel_count(self) -> int:
        """Number of wheels."""
        return len(self.wheel_angles_deg)

    def rotation_gain(self) -> float:
        """True yaw rate per encoder-believed yaw rate in a pure rotation (≈ 1.034).

        For equal nominal R and r: ``mean(r_true/r_nom) / mean(R_true/R_nom)``
        to first order; computed exactly by the caller from eq. 2 when needed.
        """
        return float(np.mean(self.wheel_radii_m) / np.mean(self.wheel_distances_m))


@dataclass(frozen=True)
class SimRobotSpec:
    """Everything the simulator needs to build one robot.

    Attributes:
        chassis: the rigid body.
        drive: motors, gears, wheel inertia, traction.
        errors: mechanical deviations of the build.
    """

    chassis: ChassisParams = field(default_factory=ChassisParams)
    drive: DriveParams = field(default_factory=DriveParams)
    errors: AsBuiltErrors = field(default_factory=AsBuiltErrors)


def wheel_geometry_rows(build: RobotBuild, drive: DriveParams,
                        chassis: ChassisParams) -> np.ndarray:
    """Rows of :mod:`sim2d.kernels`' ``geom`` array for one robot, shape (w, 7).

    Static load sharing: each wheel carries ``m·g / w``.
    """
    rows = np.zeros((build.wheel_count, 7))
    normal = chassis.mass_kg * GRAVITY_MPS2 / build.wheel_count
    for j, (a_deg, dist, rad) in enumerate(zip(build.wheel_angles_deg, build.wheel_distances_m,
                                               build.wheel_radii_m, strict=True)):
        a = math.radians(a_deg)
        rows[j] = (-math.sin(a), math.cos(a), dist * math.cos(a), dist * math.sin(a), rad,
                   drive.inertia_at_wheel_kgm2, normal)
    return rows


def drive_row(chassis: ChassisParams, drive: DriveParams) -> np.ndarray:
    """Row of :mod:`sim2d.kernels`' ``drive`` array for one robot, shape (11,)."""
    return np.array([chassis.mass_kg, chassis.yaw_inertia_kgm2, drive.torque_constant_nm_per_a,
                     drive.resistance_ohm, drive.current_limit_a, drive.gear_ratio,
                     drive.supply_v, drive.viscous_nms, drive.coulomb_nm, drive.mu_drive,
                     drive.mu_lateral])


def chassis_outline(chassis: ChassisParams, segments: int = 32) -> list[tuple[float, float]]:
    """Convex outline in the body frame (forward = +x, left = +y): circle with a flat front."""
    r = chassis.radius_m
    half = math.acos(chassis.front_flat_m / r)  # half-angle of the cut-off arc
    pts = []
    for k in range(segments + 1):
        a = half + (2.0 * math.pi - 2.0 * half) * k / segments
        pts.append((r * math.cos(a), r * math.sin(a)))
    return pts
