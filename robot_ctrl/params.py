"""Configuration of the on-robot controller: geometry, motors, estimators, gains.

Every parameter is SI with its unit in the name. Defaults are nominal values
of a typical four-wheel SSL robot (DESIGN.md §4) and of 2011-era sensors; a
team overrides them with one TOML file per robot (:func:`load_config`).

Two levels of checks. The dataclasses themselves refuse what no controller
can run with (non-finite or non-positive values, a wheel geometry whose DᵀD
is singular, an integral band of 0 that the PID refuses). A configuration
read from TOML (:func:`config_from_toml`, ``smallsize config check``) must
in addition lie within :data:`LIMITS`, the physically sensible range of
every key, with the reason for each bound, and pass the geometry checks of
:func:`check_config` (3–8 wheels, no two wheels overlapping, condition
number of eq. 1's D at most :data:`MAX_CONDITION_NUMBER`). Errors name the
key as ``[section].key``. ``describe_limits()`` prints the table.
"""

from __future__ import annotations

import math
import tomllib
import typing
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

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
    """Everything a robot needs: one file per robot (see :func:`load_config`)."""

    robot: RobotParams = field(default_factory=RobotParams)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    gains: ControllerGains = field(default_factory=ControllerGains)


def _fmt(value: float) -> str:
    """A bound as written in a file: whole numbers without exponent, others with ``g``."""
    if float(value).is_integer() and abs(value) < 1e16:
        return str(int(value))
    return f"{value:g}"


@dataclass(frozen=True)
class Limit:
    """The physically sensible range of one configuration key.

    Attributes:
        low, high: bounds, in the key's unit.
        reason: why (the physics or the part behind the bounds).
        low_open: ``low < value`` instead of ``low <= value``.
        high_open: ``value < high`` instead of ``value <= high``.
    """

    low: float
    high: float
    reason: str
    low_open: bool = False
    high_open: bool = False

    def text(self, key: str) -> str:
        """The range as ``low ≤ key ≤ high``."""
        return (f"{_fmt(self.low)} {'<' if self.low_open else '≤'} {key} "
                f"{'<' if self.high_open else '≤'} {_fmt(self.high)}")

    def holds(self, value: float) -> bool:
        """True if ``value`` is within the range."""
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below


_TWO_PI = 2.0 * math.pi

MAX_WHEELS = 8
"""Most wheels a robot may have (SSL robots have 3 or 4)."""

MAX_CONDITION_NUMBER = 10.0
"""Largest condition number of eq. 1's D (ω column scaled by the mean R) a configuration
may have: SSL layouts have 1.4–2.5 (butterfly 60/135/225/300°: 1.68); above 10 one body
velocity is seen and driven 10 times worse than the others, and eq. 2 amplifies encoder
noise and mounting errors by as much."""

LIMITS: dict[str, dict[str, Limit]] = {
    "robot": {
        "wheel_angles_deg": Limit(-360.0, 360.0, "each angle within one turn either way; "
                                  "see also the wheel-count, overlap and condition checks"),
        "wheel_distance_m": Limit(0.02, 0.15, "SSL robots have R ≈ 0.06–0.085 m inside the "
                                  "rules' 0.09 m radius; 0.15 m leaves room for larger lab "
                                  "robots; per wheel when an array"),
        "wheel_radius_m": Limit(0.005, 0.075, "SSL omni wheels are 25–35 mm; a wheel must fit "
                                "under the rules' 0.15 m robot height", low_open=True),
        "gear_ratio": Limit(0.5, 50.0, "from direct drive (1) to 50:1 gearheads; SSL drives "
                            "use 1–5"),
        "encoder_counts_per_rev": Limit(1, 2**20, "up to a 20-bit (1 048 576 counts) encoder, "
                                        "the finest motor encoders made"),
        "max_wheel_speed_mps": Limit(0.0, 20.0, "SSL drives reach 4–6 m/s; no omni wheel "
                                     "runs at 20 m/s (72 km/h)", low_open=True),
        "max_accel_mps2": Limit(0.0, 50.0, "the traction limit μ·g ≈ 8 m/s²; up to 50 m/s² "
                                "for tests that make the wheels slip on purpose", low_open=True),
        "max_yaw_rate_rad_s": Limit(0.0, 100.0, "a robot cannot turn faster than its wheels "
                                    "allow (≈ 5 m/s / 0.08 m ≈ 60 rad/s)", low_open=True),
        "max_yaw_accel_rad_s2": Limit(0.0, 1000.0, "1000 rad/s² is 80 m/s² at the wheels, "
                                      "10 times the traction limit", low_open=True),
        "supply_voltage_v": Limit(0.0, 60.0, "SSL robots run on 12–25 V (3S–6S LiPo); 60 V is "
                                  "the extra-low-voltage safety limit", low_open=True),
        "motor_torque_constant_nm_per_a": Limit(0.0, 1.0, "SSL drive motors have "
                                                "0.01–0.05 N·m/A; 1 N·m/A is an industrial "
                                                "servo", low_open=True),
        "motor_resistance_ohm": Limit(0.01, 100.0, "small brushless windings have "
                                      "0.1–10 Ω"),
        "motor_current_limit_a": Limit(0.0, 100.0, "SSL motor drivers limit at 2–20 A",
                                       low_open=True),
        "compass_offset_rad": Limit(-_TWO_PI, _TWO_PI, "an angle: at most one turn either way"),
    },
    "estimator": {
        "gyro_noise_rad_s": Limit(0.0, 1.0, "σ per sample; an ADXRS610 gives 0.01 rad/s, "
                                  "1 rad/s (57 °/s) is no gyro", low_open=True),
        "encoder_rate_noise_rad_s": Limit(0.0, 10.0, "σ of the encoder yaw rate (default "
                                          "0.035 rad/s)", low_open=True),
        "complementary_gain_per_s": Limit(0.0, 20.0, "the compass error is held between its "
                                          "20 Hz samples, so each sample corrects K·0.05 s of "
                                          "it: above 20 /s the filter over-corrects and "
                                          "oscillates, above 40 /s it diverges"),
        "gyro_range_rad_s": Limit(0.0, 100.0, "MEMS yaw gyros reach ±2000 °/s (35 rad/s)",
                                  low_open=True),
        "wheel_speed_limit_mps": Limit(0.0, 50.0, "a fault threshold above the motors' "
                                       "≈ 5.5 m/s no-load speed", low_open=True),
        "gyro_bias_walk_rad_s2_rthz": Limit(0.0, 0.1, "MEMS rate random walk is of order "
                                            "1e-4 rad/s/√s"),
        "gyro_bias_initial_rad_s": Limit(0.0, 1.0, "turn-on bias of MEMS gyros is below "
                                         "0.1 rad/s (6 °/s)", low_open=True),
        "encoder_quantisation_noise_rad_s": Limit(0.0, 1.0, "one count per control period is "
                                                  "≈ 0.007 rad/s", low_open=True),
        "encoder_scale_uncertainty": Limit(0.0, 1.0, "a relative error: 1 = 100 %"),
        "encoder_translation_coupling_rad_per_m": Limit(0.0, 10.0, "≈ 4 % / R = 0.5 rad/m; "
                                                        "10 rad/m is an 80 % error"),
        "encoder_error_correlation_s": Limit(0.0, 3600.0, "the length of a motion; an hour "
                                             "at most"),
        "slip_gate_rad_s": Limit(0.0, 100.0, "a rate difference; 100 rad/s never gates",
                                 low_open=True),
        "compass_noise_rad": Limit(0.0, 1.0, "σ of one heading (HMC6352 ≈ 0.005 rad); 1 rad "
                                   "is no compass", low_open=True),
        "compass_deviation_noise_rad": Limit(0.0, 1.0, "σ of the deviation (±2° ⇒ "
                                             "0.024 rad)"),
        "compass_deviation_correlation_rad": Limit(0.0, _TWO_PI, "a heading change: at most "
                                                   "one turn"),
        "compass_deviation_correlation_s": Limit(0.0, 3600.0, "an hour at most"),
        "gyro_scale_uncertainty": Limit(0.0, 1.0, "a relative error: 1 = 100 %"),
        "gyro_scale_correlation_s": Limit(0.0, 3600.0, "an hour at most"),
        "compass_gate_sigma": Limit(0.0, 100.0, "a gate in σ (default 4)", low_open=True),
        "compass_reacquire_count": Limit(1, 10000, "readings in a row (10 000 at 20 Hz is "
                                         "8 minutes)"),
        "compass_current_sensitivity_rad_per_a": Limit(0.0, 1.0, "≈ 0.01 rad/A; 1 rad per "
                                                       "ampere is no compass"),
        "compass_current_limit_a": Limit(0.0, 1000.0, "total motor current; four SSL motors "
                                         "draw at most ≈ 80 A", low_open=True),
        "compass_deviation": Limit(-0.5, 0.5, "0 or 5 harmonics (a0, a1, b1, a2, b2), each "
                                   "below 0.5 rad (29°), beyond any compass deviation",
                                   low_open=True, high_open=True),
    },
    "gains": {
        "heading_kp_per_s": Limit(0.0, 140.0, "the 140 Hz loop closes at most 100 % of the "
                                  "error per period (kp·dt ≤ 1); above, the discrete loop "
                                  "overshoots every period"),
        "heading_ki_per_s2": Limit(0.0, 1000.0, "well above any heading loop (default 1)"),
        "heading_kd": Limit(0.0, 10.0, "derivative gain (default 0.15)"),
        "heading_derivative_tau_s": Limit(0.0, 10.0, "a filter time constant; 10 s filters "
                                          "everything"),
        "heading_integral_limit_rad_s": Limit(0.0, 100.0, "a yaw-rate share; the rate "
                                              "command itself stops at max_yaw_rate_rad_s"),
        "heading_integral_band_rad": Limit(0.0, _TWO_PI, "the PID needs a band > 0; one turn "
                                           "means always on", low_open=True),
        "wheel_kp_v_per_mps": Limit(0.0, 1000.0, "at 1000 V/(m/s) a 1.5 cm/s error (four "
                                    "encoder counts) already saturates a 14.8 V supply"),
        "wheel_ki_v_per_m": Limit(0.0, 100000.0, "integral gain (default 60 V/m)"),
        "wheel_feedforward": Limit(0.0, 2.0, "a fraction of the back-EMF; above 2 the "
                                   "feedforward alone over-drives the wheel"),
    },
}
"""Allowed range of every key of the controller's TOML file, by section, with the reason.

Applied by :func:`check_config` to everything :func:`config_from_toml` reads (a tuple
key: to each element). The dataclasses accept wider values when built in code
(experiments sweep gains and limits beyond these on purpose)."""


def check_config(config: ControllerConfig) -> None:
    """Raise ValueError (naming ``[section].key``) unless every value is within
    :data:`LIMITS` and the wheel geometry is buildable and well-conditioned.

    Geometry: 3 to :data:`MAX_WHEELS` wheels; no two wheels whose contact
    points are closer than one wheel diameter (they would overlap; this also
    refuses duplicate angles); condition number of eq. 1's D at most
    :data:`MAX_CONDITION_NUMBER` (:func:`robot_ctrl.kinematics.condition_number`).
    """
    for section, limits in LIMITS.items():
        part = getattr(config, section)
        for key, limit in limits.items():
            value = getattr(part, key)
            items = value if isinstance(value, tuple) else (value,)
            for item in items:
                if not limit.holds(item):
                    got = value if isinstance(value, tuple) else item
                    raise ValueError(f"[{section}].{key}: must be within {limit.text(key)} "
                                     f"({limit.reason}), got {got!r}")
    robot = config.robot
    angles, distances = robot.wheel_angles_deg, robot.wheel_distances_m
    n = len(angles)
    if not 3 <= n <= MAX_WHEELS:
        raise ValueError(f"[robot].wheel_angles_deg: needs 3 to {MAX_WHEELS} wheels, got {n}")
    diameter = 2.0 * robot.wheel_radius_m
    points = [(d * math.cos(math.radians(a)), d * math.sin(math.radians(a)))
              for a, d in zip(angles, distances, strict=True)]
    for i in range(n):
        for j in range(i + 1, n):
            gap = math.dist(points[i], points[j])
            if gap < diameter:
                raise ValueError(
                    f"[robot].wheel_angles_deg: wheels {i} and {j} (at {angles[i]:g}° and "
                    f"{angles[j]:g}°) touch the floor {1000 * gap:.0f} mm apart, less than one "
                    f"wheel diameter ({1000 * diameter:.0f} mm): they would overlap, got "
                    f"{angles}")
    cond = condition_number(angles, distances)
    if not cond <= MAX_CONDITION_NUMBER:
        raise ValueError(
            f"[robot].wheel_angles_deg: the wheel geometry is ill-conditioned: eq. 1's D has "
            f"condition number {cond:.3g} (SSL layouts 1.4–2.5, at most "
            f"{MAX_CONDITION_NUMBER:g}), so eq. 2 would amplify encoder noise and mounting "
            f"errors {cond:.3g}-fold in one direction of motion, got {angles}")


def describe_limits() -> str:
    """:data:`LIMITS` as a Markdown table (section, key, range, reason)."""
    rows = ["| key | allowed | why |", "|---|---|---|"]
    for section, limits in LIMITS.items():
        for key, limit in limits.items():
            rows.append(f"| [{section}].{key} | {limit.text('x')} | {limit.reason} |")
    return "\n".join(rows)


_SECTIONS: dict[str, type] = {
    "robot": RobotParams,
    "estimator": EstimatorConfig,
    "gains": ControllerGains,
}


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where}: expected a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{where}: the integer {value} is too large for a number") from None


def _convert(tp: Any, value: Any, where: str) -> Any:
    """A TOML value as the field type (``int``, ``float``, ``tuple[float, ...]`` or
    ``float | tuple[float, ...]``)."""
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{where}: expected an integer, got {value!r}")
        return value
    if tp is float:
        return _number(value, where)
    if typing.get_origin(tp) is tuple:
        if not isinstance(value, list):
            raise ValueError(f"{where}: expected an array of numbers, got {value!r}")
        return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))
    args = typing.get_args(tp)  # float | tuple[float, ...]
    if isinstance(value, list) and any(typing.get_origin(a) is tuple for a in args):
        return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))
    if float in args:
        return _number(value, where)
    raise ValueError(f"{where}: expected a number or an array of numbers, got {value!r}")


def _from_table(cls: type, table: Any, section: str) -> Any:
    if not isinstance(table, dict):
        raise ValueError(f"[{section}]: expected a table, got {table!r}")
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise ValueError(f"[{section}]: unknown key(s) {', '.join(unknown)}")
    hints = typing.get_type_hints(cls)
    values = {key: _convert(hints[key], value, f"[{section}].{key}")
              for key, value in table.items()}
    try:
        return cls(**values)
    except ValueError as exc:
        raise ValueError(f"[{section}].{exc}") from None


def config_from_toml(text: str) -> ControllerConfig:
    """Parse a controller configuration from TOML text.

    Sections ``[robot]``, ``[estimator]``, ``[gains]``; every key optional
    (missing keys keep their defaults). Unknown sections or keys, values of
    the wrong type, values a dataclass refuses and values outside
    :data:`LIMITS` or the geometry checks of :func:`check_config` raise
    ``ValueError`` naming the key (``[robot].wheel_angles_deg: ...``).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"not valid TOML: {exc}") from None
    unknown = sorted(set(data) - set(_SECTIONS))
    if unknown:
        raise ValueError(f"unknown section(s) {', '.join(unknown)}")
    parts = {name: _from_table(cls, data.get(name, {}), name) for name, cls in _SECTIONS.items()}
    config = ControllerConfig(**parts)
    check_config(config)
    return config


def load_config(path: str | Path) -> ControllerConfig:
    """Read a controller configuration TOML file (see :func:`config_from_toml`)."""
    return config_from_toml(Path(path).read_text(encoding="utf-8"))


def _toml_value(value: Any) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    return repr(float(value))


def config_to_toml(config: ControllerConfig) -> str:
    """Write a configuration as TOML that :func:`config_from_toml` reads back exactly."""
    lines: list[str] = []
    for name in _SECTIONS:
        part = getattr(config, name)
        lines.append(f"[{name}]")
        for f in fields(part):
            lines.append(f"{f.name} = {_toml_value(getattr(part, f.name))}")
        lines.append("")
    return "\n".join(lines)
