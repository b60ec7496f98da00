"""Configuration of the on-robot controller: geometry, motors, estimators, gains.

Every parameter is SI with its unit in the name. Defaults are nominal values
of a typical four-wheel SSL robot (DESIGN.md §4) and of 2011-era sensors; a
team overrides them with one TOML file per robot (:func:`robot_ctrl.config_file.load_config`).

Two levels of checks. The dataclasses themselves refuse what no controller
can run with (non-finite or non-positive values, a wheel geometry whose DᵀD
is singular, an integral band of 0 that the PID refuses). A configuration
read from TOML (:mod:`robot_ctrl.config_file`, ``smallsize config check``)
must in addition lie within :data:`robot_ctrl.limits.LIMITS`, the physically
sensible range of every key, with the reason for each bound, and pass the
geometry checks of :func:`robot_ctrl.limits.check_config`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from robot_ctrl.kinematics import condition_number

_DEG = math.pi / 180.0


def _require(condition: bool, name: str, message: str) -> None:
    if not condition:
        raise ValueError(f"{name}: {message}")


def _finite_positive(name: str, value: float) -> None:
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0,
             name, f"must be a finite number > 0, got {value!r}")


def _finite_nonnegative(name: str, value: float) -> None:
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0,
             name, f"must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True)
class RobotParams:
    """Nominal geometry and drive of the robot, as the controller knows it.

    The simulator's "as built" robot differs from these by a few percent;
    the controller only ever sees these values.

    Attributes:
        wheel_angles_deg: position angle αi of each wheel centre,
            counter-clockwise from robot forward (DESIGN.md §3). The paper's
            φi = αi + 90°. Default butterfly 60/135/225/300° (grSim, TIGERs).
        wheel_distance_m: distance R from the robot centre to the wheel
            contact, one value for all wheels or one per wheel (a calibrated
            geometry). 0.08 m is typical for SSL.
        wheel_radius_m: omni-wheel radius (RoboJackets: 0.0285 m).
        gear_ratio: motor turns per wheel turn (3:1).
        encoder_counts_per_rev: encoder counts per motor revolution (2048).
        max_wheel_speed_mps: wheel surface-speed limit; setpoints above it are
            scaled down together (≈ 4 m/s, rSim / ER-Force).
        max_accel_mps2: slew limit of the commanded translation velocity.
            3 m/s² stays well below the traction limit μ·g ≈ 7.8 m/s² of one
            wheel pair, so the controller itself does not make the wheels slip.
        max_yaw_rate_rad_s: limit of the heading loop's rate command. 4 rad/s
            (229 °/s) keeps the robot inside the ±300 °/s range of an
            ADXRS610-class gyro with margin.
        max_yaw_accel_rad_s2: slew limit of the rate command; 20 rad/s² means
            1.6 m/s² at the wheels for R = 0.08 m.
        supply_voltage_v: motor supply (4S LiPo, 14.8 V).
        motor_torque_constant_nm_per_a: kt of the drive motor; the back-EMF
            constant in V·s/rad is the same number in SI. 0.0255 N·m/A is of
            the order of a 50 W flat brushless motor's 12 V winding, which
            many SSL teams use.
        motor_resistance_ohm: winding (terminal) resistance.
        motor_current_limit_a: the driver's current limit; the controller
            keeps its estimated current within it.
        compass_offset_rad: the raw compass reading of a robot facing the
            field's +x axis (magnetic north to field x). The hardware driver
            turns raw readings into world-frame headings as
            ``wrap(raw − compass_offset_rad)``; the controller itself never
            uses it.
    """

    wheel_angles_deg: tuple[float, ...] = (60.0, 135.0, 225.0, 300.0)
    wheel_distance_m: float | tuple[float, ...] = 0.08
    wheel_radius_m: float = 0.0285
    gear_ratio: float = 3.0
    encoder_counts_per_rev: int = 2048
    max_wheel_speed_mps: float = 4.0
    max_accel_mps2: float = 3.0
    max_yaw_rate_rad_s: float = 4.0
    max_yaw_accel_rad_s2: float = 20.0
    supply_voltage_v: float = 14.8
    motor_torque_constant_nm_per_a: float = 0.0255
    motor_resistance_ohm: float = 0.8
    motor_current_limit_a: float = 10.0
    compass_offset_rad: float = 0.0

    def __post_init__(self) -> None:
        angles = tuple(float(a) for a in self.wheel_angles_deg)
        _require(len(angles) >= 3, "wheel_angles_deg", "needs at least 3 wheels")
        _require(all(math.isfinite(a) for a in angles), "wheel_angles_deg",
                 "must be finite")
        object.__setattr__(self, "wheel_angles_deg", angles)
        distances = self.wheel_distances_m
        _require(len(distances) == len(angles), "wheel_distance_m",
                 f"needs one value or {len(angles)} values, got {len(distances)}")
        for d in distances:
            _finite_positive("wheel_distance_m", d)
        if not isinstance(self.wheel_distance_m, (int, float)):
            object.__setattr__(self, "wheel_distance_m", distances)
        _require(math.isfinite(condition_number(angles, distances)), "wheel_angles_deg",
                 "the wheels cannot produce every body velocity (vx, vy, ω): eq. 1's D has "
                 "rank < 3, so DᵀD is singular and eq. 2 has no solution (all wheels at one "
                 f"angle, or only two drive directions), got {angles}")
        for name in ("wheel_radius_m", "gear_ratio", "max_wheel_speed_mps", "max_accel_mps2",
                     "max_yaw_rate_rad_s", "max_yaw_accel_rad_s2", "supply_voltage_v",
                     "motor_torque_constant_nm_per_a", "motor_resistance_ohm",
                     "motor_current_limit_a"):
            _finite_positive(name, getattr(self, name))
        _require(isinstance(self.encoder_counts_per_rev, int) and self.encoder_counts_per_rev > 0,
                 "encoder_counts_per_rev", "must be a positive integer")
        _require(math.isfinite(self.compass_offset_rad), "compass_offset_rad", "must be finite")

    @property
    def wheel_count(self) -> int:
        """Number of wheels."""
        return len(self.wheel_angles_deg)

    @property
    def wheel_distances_m(self) -> tuple[float, ...]:
        """R per wheel, m."""
        d = self.wheel_distance_m
        if isinstance(d, (int, float)):
            return (float(d),) * len(self.wheel_angles_deg)
        return tuple(float(x) for x in d)

    @property
    def volts_per_mps(self) -> float:
        """Back-EMF per wheel surface speed, V/(m/s): ``kt·gear / r``."""
        return self.motor_torque_constant_nm_per_a * self.gear_ratio / self.wheel_radius_m


@dataclass(frozen=True)
class EstimatorConfig:
    """Sensor models and tuning of the heading estimators.

    Noise figures are standard deviations per control-period sample.

    Attributes:
        gyro_noise_rad_s: white noise of one gyro sample. 0.05 °/s/√Hz
            (ADXRS610 class) at 140 Hz: 0.05·√140 ≈ 0.59 °/s.
        encoder_rate_noise_rad_s: σ of the encoder yaw rate used by the
            paper's weighting (eq. 3). Quantisation alone gives ≈ 0.4 °/s, but
            in motion the encoder error is dominated by mechanical scale error
            (≈ 3 % of ω, 7 °/s at 4 rad/s) and slip, so 2 °/s is used: the
            fused rate then is 92 % gyro.
        complementary_gain_per_s: K of eq. 5, cut-off fr = K/2π. The noise
            optimum K* = Ng·√fc/σm (DESIGN.md §4) is ≈ 0.75 /s for
            Ng = 0.05 °/s/√Hz, fc = 20 Hz, σm = 0.3 °; 1.0 /s (fr = 0.16 Hz)
            costs little noise on that flat optimum and shrinks the gyro-bias
            offset b/K by a quarter.
        gyro_range_rad_s: gyro full scale; a reading at 99 % of it or beyond
            is saturated and not used (ADXRS610: ±300 °/s).
        wheel_speed_limit_mps: a wheel-speed reading beyond this is a fault
            and not used (the motors' no-load speed is ≈ 5.5 m/s).
        gyro_bias_walk_rad_s2_rthz: Kalman process noise of the gyro bias
            (rate random walk), rad/s per √s.
        gyro_bias_initial_rad_s: Kalman prior σ of the turn-on gyro bias.
        encoder_quantisation_noise_rad_s: Kalman σ of the encoder yaw rate
            at rest (count quantisation).
        encoder_scale_uncertainty: Kalman: relative error of the encoder
            yaw rate (wheel radius and R errors), σ = this·|ω|.
        encoder_translation_coupling_rad_per_m: Kalman: false encoder yaw
            rate per m/s of translation from mounting and radius errors
            (≈ 4 % / R = 0.5 rad/m for R = 0.08 m).
        encoder_error_correlation_s: Kalman: how long the systematic encoder
            error stays the same (the length of a motion), s.
        slip_gate_rad_s: Kalman: an encoder rate that differs from the gyro
            (bias removed) by more than this plus 3σ is slip and dropped.
        compass_noise_rad: Kalman σ of the white part of a compass heading
            (magnetometer noise 0.13 µT on 30 µT ≈ 0.25°, 0.1° output steps).
        compass_deviation_noise_rad: Kalman σ of the compass deviation left
            after correction (uncorrected ±2° curve ⇒ ≈ 1.4° RMS; after
            swinging the compass, the fit's residual).
        compass_deviation_correlation_rad: Kalman: heading change over which
            the deviation changes (it is a curve of the heading: readings taken
            closer together than this share it).
        compass_deviation_correlation_s: Kalman: longest time over which
            readings at one heading are counted as sharing the deviation.
        gyro_scale_uncertainty: Kalman: relative scale-factor error of the
            gyro (ADXRS610 class ≈ 0.5 %), σ = this·|ω| of the rate.
        gyro_scale_correlation_s: Kalman: how long that error stays the
            same (the length of a turn), s.
        compass_gate_sigma: Kalman: reject a compass reading whose innovation
            exceeds this many σ of the innovation.
        compass_reacquire_count: Kalman: after this many consecutive gated
            compass readings, accept the next one (recover from a wrong start).
        compass_current_sensitivity_rad_per_a: Kalman: extra compass σ per
            ampere of total motor current, since motor currents disturb the
            field the compass sees: ≈ 0.3 µT per A at the compass (1 µT at
            ≈ 3.3 A, DESIGN.md §4) on a 30 µT horizontal field is
            atan(0.3/30) ≈ 0.57° per A. Calibrate on the robot.
        compass_current_limit_a: Kalman: above this total motor current the
            compass reading is not used at all.
        compass_deviation: the robot's compass deviation harmonics
            (a0, a1, b1, a2, b2), rad, removed from every reading before any
            estimator uses it (:mod:`robot_ctrl.compass`); empty: uncorrected.
    """

    gyro_noise_rad_s: float = 0.05 * _DEG * math.sqrt(140.0)
    encoder_rate_noise_rad_s: float = 2.0 * _DEG
    complementary_gain_per_s: float = 1.0
    gyro_range_rad_s: float = 300.0 * _DEG
    wheel_speed_limit_mps: float = 10.0
    gyro_bias_walk_rad_s2_rthz: float = 0.005 * _DEG
    gyro_bias_initial_rad_s: float = 0.5 * _DEG
    encoder_quantisation_noise_rad_s: float = 0.4 * _DEG
    encoder_scale_uncertainty: float = 0.04
    encoder_translation_coupling_rad_per_m: float = 0.5
    encoder_error_correlation_s: float = 1.0
    slip_gate_rad_s: float = 0.1
    compass_noise_rad: float = 0.3 * _DEG
    compass_deviation_noise_rad: float = 1.4 * _DEG
    compass_deviation_correlation_rad: float = 30.0 * _DEG
    compass_deviation_correlation_s: float = 10.0
    gyro_scale_uncertainty: float = 0.005
    gyro_scale_correlation_s: float = 1.0
    compass_gate_sigma: float = 4.0
    compass_reacquire_count: int = 40
    compass_current_sensitivity_rad_per_a: float = 0.57 * _DEG
    compass_current_limit_a: float = 15.0
    compass_deviation: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        for name in ("gyro_noise_rad_s", "encoder_rate_noise_rad_s", "gyro_range_rad_s",
                     "wheel_speed_limit_mps", "encoder_quantisation_noise_rad_s",
                     "compass_noise_rad",
                     "compass_gate_sigma", "gyro_bias_initial_rad_s", "slip_gate_rad_s",
                     "compass_current_limit_a"):
            _finite_positive(name, getattr(self, name))
        for name in ("complementary_gain_per_s", "gyro_bias_walk_rad_s2_rthz",
                     "encoder_scale_uncertainty", "compass_current_sensitivity_rad_per_a",
                     "encoder_translation_coupling_rad_per_m", "encoder_error_correlation_s",
                     "compass_deviation_noise_rad", "compass_deviation_correlation_rad",
                     "compass_deviation_correlation_s", "gyro_scale_uncertainty",
                     "gyro_scale_correlation_s"):
            _finite_nonnegative(name, getattr(self, name))
        dev = tuple(float(v) for v in self.compass_deviation)
        _require(len(dev) in (0, 5) and all(math.isfinite(v) and abs(v) < 0.5 for v in dev),
                 "compass_deviation", "needs 0 or 5 finite coefficients (rad, each < 0.5)")
        object.__setattr__(self, "compass_deviation", dev)
        _require(isinstance(self.compass_reacquire_count, int)
                 and self.compass_reacquire_count >= 1,
                 "compass_reacquire_count", "must be an integer >= 1")

    @property
    def cutoff_hz(self) -> float:
        """Complementary filter cut-off fr = K / 2π, Hz."""
        return self.complementary_gain_per_s / (2.0 * math.pi)


@dataclass(frozen=True)
class ControllerGains:
    """Gains of the heading loop and of the per-wheel motor speed loops.

    Attributes:
        heading_kp_per_s: rad/s of rate command per rad of heading error.
        heading_ki_per_s2: integral gain, rad/s per rad·s.
        heading_kd: derivative gain on the measured heading, rad/s per rad/s.
        heading_derivative_tau_s: first-order filter on the derivative term.
        heading_integral_limit_rad_s: bound of the integral's contribution.
        heading_integral_band_rad: the integral only runs while the heading
            error is below this (integral separation).
        wheel_kp_v_per_mps: motor speed loop proportional gain, V per m/s.
        wheel_ki_v_per_m: motor speed loop integral gain, V per m.
        wheel_feedforward: fraction of the back-EMF feedforward
            (``RobotParams.volts_per_mps``) applied; 1 = full.
    """

    heading_kp_per_s: float = 6.0
    heading_ki_per_s2: float = 1.0
    heading_kd: float = 0.15
    heading_derivative_tau_s: float = 0.02
    heading_integral_limit_rad_s: float = 0.5
    heading_integral_band_rad: float = 0.1
    wheel_kp_v_per_mps: float = 6.0
    wheel_ki_v_per_m: float = 60.0
    wheel_feedforward: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            _finite_nonnegative(f.name, getattr(self, f.name))
        # The PID refuses a zero band (its integral could never run).
        _finite_positive("heading_integral_band_rad", self.heading_integral_band_rad)


@dataclass(frozen=True)
class ControllerConfig:
    """Everything a robot needs: one file per robot
    (see :func:`robot_ctrl.config_file.load_config`)."""

    robot: RobotParams = field(default_factory=RobotParams)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    gains: ControllerGains = field(default_factory=ControllerGains)
