"""Digital compass (HMC6352 class): 2-axis magnetometer → heading, vectorised over robots.

Frames. The world frame is SSL-Vision's (DESIGN.md §3). The sensor frame is
the robot's horizontal plane with axis 1 along robot forward and axis 2 along
robot left (the paper's robot frame (Y, −X)), so a vector at world angle α
appears at angle α − θ for a robot at heading θ.

Field model for robot i at heading θ (all µT)::

    B_w  = B_h · (cos ψ_n, sin ψ_n)                 earth field, world frame
    b    = S_i · R(−θ) · B_w + h_i + k·I·u_i + n     body-frame field

* ``ψ_n`` (``north_angle_rad``): world angle of magnetic north.
* ``h_i`` (hard iron): a constant body-frame vector from magnetised parts (the
  motors' magnets). It shifts the measured field by a fixed vector, giving a
  once-per-turn heading deviation whose peak is ``asin(|h|/B_h)``.
* ``S_i = I + ε_i·[[cos 2γ_i, sin 2γ_i], [sin 2γ_i, −cos 2γ_i]]`` (soft
  iron): induced magnetisation of steel parts, proportional to the ambient
  field, modelled by its symmetric, trace-free part (a uniform scale leaves
  the heading alone). It gives a twice-per-turn deviation whose peak is
  ``asin(ε_i)``.
* ``k·I·u_i``: field of the motor supply currents, ``I`` the total motor
  current (A), ``k`` = ``disturbance_ut_per_a``, ``u_i`` a fixed per-robot
  unit vector in the body frame. 1 µT across a 30 µT field is atan(1/30) ≈ 1.9°.
* ``n ~ N(0, σ²·I₂)``: magnetometer noise; heading noise ≈ σ/B_h rad.

Heading (what the part reports, as a world-frame angle)::

    θ_mag = −atan2(b_2, b_1)                        magnetic heading, CCW from north
    θ_out = wrap(q·round(θ_mag / q) + ψ_n)          q = output_step_rad (0.1°)

The HMC6352 itself reports 0–359.9° clockwise from north in 0.1° units;
this model hands over the same reading already converted to the world
convention (counter-clockwise, wrapped to [−π, π)).

Hard and soft iron per robot: the directions of ``h_i`` and the soft-iron
axis ``γ_i`` are uniform random; the magnitudes start at
``asin(|h|/B_h) = f·A`` and ``asin(ε) = (1 − f)·A`` (A =
``deviation_amplitude_deg``, f = ``hard_iron_fraction``) and are then scaled
together so that the peak of the noise-free deviation curve over a full turn
is exactly A for every robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sim2d.clock import BASE_RATE_HZ, COMPASS_PERIOD_TICKS

__all__ = ["CompassModel", "CompassParams"]

_Values = NDArray[np.float64] | float
"""An array of values or one value (broadcast)."""

_TWO_PI = 2.0 * math.pi
_MAX_DEVIATION_DEG = 20.0
_CALIBRATION_GRID = 1440
_CALIBRATION_ITERATIONS = 6


def _wrap(angle_rad: NDArray[np.float64]) -> NDArray[np.float64]:
    """Wrap angles to [−π, π) (rad)."""
    wrapped = np.mod(angle_rad + math.pi, _TWO_PI) - math.pi
    # np.mod can round up to exactly 2π for tiny negative arguments.
    return np.where(wrapped >= math.pi, wrapped - _TWO_PI, wrapped)


@dataclass(frozen=True, slots=True)
class CompassParams:
    """Parameters of the compass model (see the module docstring for the equations).

    Defaults (HMC6352-class part on an SSL robot):

    * ``horizontal_field_ut``: 30 µT, a mid-latitude horizontal earth field.
    * ``north_angle_rad``: 0, so an undistorted compass reads the world heading.
    * ``deviation_amplitude_deg``: 2.0°, the residual deviation after the
      part's hard-iron calibration (DESIGN.md §4), mostly once per turn
      (``hard_iron_fraction`` 0.75: motor magnets dominate, steel screws and
      battery contacts add a smaller twice-per-turn term).
    * ``noise_ut``: 0.13 µT per axis, i.e. 0.13/30 rad ≈ 0.25° heading noise
      (the HMC6352 quotes 0.5° resolution and 1° repeatability).
    * ``output_step_rad``: 0.1° (the HMC6352 output unit).
    * ``disturbance_ut_per_a``: 0.3 µT/A, so 3.3 A of total motor current
      (a hard acceleration of four SSL motors) gives 1 µT ≈ 1.9°.
    * ``sample_period_s``: 1/20 s (20 Hz).

    Attributes:
        horizontal_field_ut: horizontal earth field B_h (µT), > 0.
        north_angle_rad: world angle ψ_n of magnetic north (rad), finite.
        deviation_amplitude_deg: peak heading deviation A over a turn (°), 0 <= A < 20.
        hard_iron_fraction: share f of A given to the hard-iron term before
            normalisation (dimensionless), 0 <= f <= 1.
        noise_ut: magnetometer noise std σ per axis (µT), >= 0.
        output_step_rad: output quantum q (rad), >= 0 (0 = unquantised).
        disturbance_ut_per_a: motor-current field k (µT/A), >= 0.
        sample_period_s: sample period (s), > 0.
    """

    horizontal_field_ut: float = 30.0
    north_angle_rad: float = 0.0
    deviation_amplitude_deg: float = 2.0
    hard_iron_fraction: float = 0.75
    noise_ut: float = 0.13
    output_step_rad: float = math.radians(0.1)
    disturbance_ut_per_a: float = 0.3
    sample_period_s: float = COMPASS_PERIOD_TICKS / BASE_RATE_HZ

    def __post_init__(self) -> None:
        if not (math.isfinite(self.horizontal_field_ut) and self.horizontal_field_ut > 0.0):
            raise ValueError(
                f"horizontal_field_ut must be finite and > 0, got {self.horizontal_field_ut!r}"
            )
        if not math.isfinite(self.north_angle_rad):
            raise ValueError(f"north_angle_rad must be finite, got {self.north_angle_rad!r}")
        if not (0.0 <= self.deviation_amplitude_deg < _MAX_DEVIATION_DEG):
            raise ValueError(
                f"deviation_amplitude_deg must be in [0, {_MAX_DEVIATION_DEG}), "
                f"got {self.deviation_amplitude_deg!r}"
            )
        if not (0.0 <= self.hard_iron_fraction <= 1.0):
            raise ValueError(
                f"hard_iron_fraction must be in [0, 1], got {self.hard_iron_fraction!r}"
            )
        for attr in ("noise_ut", "output_step_rad", "disturbance_ut_per_a"):
            value = getattr(self, attr)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{attr} must be finite and >= 0, got {value!r}")
        if not (math.isfinite(self.sample_period_s) and self.sample_period_s > 0.0):
            raise ValueError(
                f"sample_period_s must be finite and > 0, got {self.sample_period_s!r}"
            )

    @classmethod
    def ideal(cls, north_angle_rad: float = 0.0) -> CompassParams:
        """A perfect compass: no deviation, noise, quantisation or current disturbance."""
        return cls(
            north_angle_rad=north_angle_rad,
            deviation_amplitude_deg=0.0,
            noise_ut=0.0,
            output_step_rad=0.0,
            disturbance_ut_per_a=0.0,
        )

    @property
    def deviation_amplitude_rad(self) -> float:
        """Peak heading deviation A (rad)."""
        return math.radians(self.deviation_amplitude_deg)

    @property
    def heading_noise_std_rad(self) -> float:
        """Approximate heading noise std (rad): ``√((σ/B_h)² + q²/12)``."""
        field_term = self.noise_ut / self.horizontal_field_ut
        return math.sqrt(field_term**2 + self.output_step_rad**2 / 12.0)


class CompassModel:
    """A bank of compasses, one per robot (see the module docstring for the model).

    Hard-iron vectors, soft-iron matrices and disturbance directions are drawn
    once from ``rng`` at construction; :meth:`sample` draws the noise.
    """

    __slots__ = (
        "_disturbance_dir",
        "_hard_iron_ut",
        "_last_field_ut",
        "_n",
        "_params",
        "_rng",
        "_soft_xx",
        "_soft_xy",
        "_soft_yy",
    )

    def __init__(self, params: CompassParams, n_robots: int, rng: np.random.Generator) -> None:
        """Draw the per-robot distortions.

        Args:
            params: sensor parameters.
            n_robots: number of robots (>= 1).
            rng: random generator owned by this model from now on.
        """
        if isinstance(n_robots, bool) or not isinstance(n_robots, int) or n_robots < 1:
            raise ValueError(f"n_robots must be an int >= 1, got {n_robots!r}")
        self._params = params
        self._n = n_robots
        self._rng = rng
        b_h = params.horizontal_field_ut
        amplitude = params.deviation_amplitude_rad
        f = params.hard_iron_fraction

        hard_angle = rng.uniform(-math.pi, math.pi, n_robots)
        soft_axis = rng.uniform(0.0, math.pi, n_robots)
        disturbance_angle = rng.uniform(-math.pi, math.pi, n_robots)

        # Starting magnitudes: asin(|h|/B_h) = f·A, asin(ε) = (1 − f)·A.
        hard_mag = np.full(n_robots, b_h * math.sin(f * amplitude))
        eps = np.full(n_robots, math.sin((1.0 - f) * amplitude))
        hard_dir = np.stack([np.cos(hard_angle), np.sin(hard_angle)], axis=1)
        cos2 = np.cos(2.0 * soft_axis)
        sin2 = np.sin(2.0 * soft_axis)

        if amplitude > 0.0:
            # Scale both terms together so that max_θ |δ(θ)| = A exactly; δ is
            # nearly linear in (|h|, ε) at these sizes, so a few rounds converge.
            grid = np.linspace(-math.pi, math.pi, _CALIBRATION_GRID, endpoint=False)
            for _ in range(_CALIBRATION_ITERATIONS):
                hard = hard_dir * hard_mag[:, None]
                dev = self._deviation(
                    grid[None, :],
                    hard[:, 0:1],
                    hard[:, 1:2],
                    1.0 + (eps * cos2)[:, None],
                    (eps * sin2)[:, None],
                    1.0 - (eps * cos2)[:, None],
                )
                scale = amplitude / np.max(np.abs(dev), axis=1)
                hard_mag = hard_mag * scale
                eps = eps * scale

        self._hard_iron_ut: NDArray[np.float64] = hard_dir * hard_mag[:, None]
        self._soft_xx: NDArray[np.float64] = 1.0 + eps * cos2
        self._soft_xy: NDArray[np.float64] = eps * sin2
        self._soft_yy: NDArray[np.float64] = 1.0 - eps * cos2
        self._disturbance_dir: NDArray[np.float64] = np.stack(
            [np.cos(disturbance_angle), np.sin(disturbance_angle)], axis=1
        )
        self._last_field_ut: NDArray[np.float64] = np.zeros((n_robots, 2))

    # --------------------------------------------------------------- internals

    def _earth_body(
        self, heading_rad: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Earth field in the sensor frame, ``R(−θ)·B_w`` (µT), as (b_1, b_2)."""
        p = self._params
        angle = p.north_angle_rad - heading_rad
        return p.horizontal_field_ut * np.cos(angle), p.horizontal_field_ut * np.sin(angle)

    def _heading_from_field(
        self, b1: NDArray[np.float64], b2: NDArray[np.float64], quantise: bool
    ) -> NDArray[np.float64]:
        """World heading from a sensor-frame field (rad): ``wrap(q·round(θ_mag/q) + ψ_n)``."""
        p = self._params
        magnetic = -np.arctan2(b2, b1)
        if quantise and p.output_step_rad > 0.0:
            magnetic = p.output_step_rad * np.round(magnetic / p.output_step_rad)
        return _wrap(magnetic + p.north_angle_rad)

    def _deviation(
        self,
        heading_rad: NDArray[np.float64],
        hard_1: _Values,
        hard_2: _Values,
        s_xx: _Values,
        s_xy: _Values,
        s_yy: _Values,
    ) -> NDArray[np.float64]:
        """Noise-free, unquantised deviation ``wrap(θ_out − θ)`` (rad), broadcasting."""
        e1, e2 = self._earth_body(heading_rad)
        b1 = s_xx * e1 + s_xy * e2 + hard_1
        b2 = s_xy * e1 + s_yy * e2 + hard_2
        return _wrap(self._heading_from_field(b1, b2, quantise=False) - heading_rad)

    # -------------------------------------------------------------- public API

    @property
    def params(self) -> CompassParams:
        """The sensor parameters."""
        return self._params

    @property
    def n_robots(self) -> int:
        """Number of robots."""
        return self._n

    @property
    def hard_iron_ut(self) -> NDArray[np.float64]:
        """Per-robot hard-iron vectors h_i in the sensor frame (µT), shape (n, 2); a copy."""
        return self._hard_iron_ut.copy()

    @property
    def soft_iron(self) -> NDArray[np.float64]:
        """Per-robot soft-iron matrices S_i (dimensionless), shape (n, 2, 2)."""
        row1 = np.stack([self._soft_xx, self._soft_xy], axis=1)
        row2 = np.stack([self._soft_xy, self._soft_yy], axis=1)
        return np.stack([row1, row2], axis=1)

    @property
    def disturbance_direction(self) -> NDArray[np.float64]:
        """Per-robot unit vectors u_i of the motor-current field, sensor frame, (n, 2); a copy."""
        return self._disturbance_dir.copy()

    @property
    def last_field_ut(self) -> NDArray[np.float64]:
        """Sensor-frame field b of the last sample (µT), shape (n, 2); a copy.

        Its magnitude lets an estimator reject samples taken in a disturbed field.
        """
        return self._last_field_ut.copy()

    def sample(
        self, true_heading_rad: NDArray[np.float64], motor_current_a: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Measure one heading per robot.

        Args:
            true_heading_rad: true world heading θ of each robot (rad), shape (n,).
            motor_current_a: total motor supply current I of each robot (A), shape (n,).

        Returns:
            Measured world headings (rad, in [−π, π)), shape (n,), quantised to
            ``output_step_rad`` in the magnetic frame.
        """
        heading = np.asarray(true_heading_rad, dtype=np.float64)
        current = np.asarray(motor_current_a, dtype=np.float64)
        if heading.shape != (self._n,):
            raise ValueError(f"true_heading_rad must have shape ({self._n},), got {heading.shape}")
        if current.shape != (self._n,):
            raise ValueError(f"motor_current_a must have shape ({self._n},), got {current.shape}")
        p = self._params
        noise = self._rng.standard_normal((2, self._n)) * p.noise_ut
        disturbance = p.disturbance_ut_per_a * current
        e1, e2 = self._earth_body(heading)
        # b = S·R(−θ)·B_w + h + k·I·u + n
        b1 = (
            self._soft_xx * e1
            + self._soft_xy * e2
            + self._hard_iron_ut[:, 0]
            + disturbance * self._disturbance_dir[:, 0]
            + noise[0]
        )
        b2 = (
            self._soft_xy * e1
            + self._soft_yy * e2
            + self._hard_iron_ut[:, 1]
            + disturbance * self._disturbance_dir[:, 1]
            + noise[1]
        )
        self._last_field_ut[:, 0] = b1
        self._last_field_ut[:, 1] = b2
        return self._heading_from_field(b1, b2, quantise=True)

    def deviation_curve(
        self, robot_index: int, headings_rad: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Noise-free, disturbance-free, unquantised deviation of one robot's compass.

        Args:
            robot_index: robot, ``0 <= robot_index < n_robots``.
            headings_rad: true world headings θ (rad), any shape.

        Returns:
            ``wrap(θ_out(θ) − θ)`` (rad), same shape as ``headings_rad``.
        """
        if not 0 <= robot_index < self._n:
            raise ValueError(f"robot_index must be in [0, {self._n}), got {robot_index}")
        i = robot_index
        return self._deviation(
            np.asarray(headings_rad, dtype=np.float64),
            float(self._hard_iron_ut[i, 0]),
            float(self._hard_iron_ut[i, 1]),
            float(self._soft_xx[i]),
            float(self._soft_xy[i]),
            float(self._soft_yy[i]),
        )
