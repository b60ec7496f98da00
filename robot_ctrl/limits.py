"""The physically sensible range of every controller configuration key, and the
geometry checks a configuration read from a file must pass.

:data:`LIMITS` gives, per ``[section].key``, the range and the reason for it
(the physics or the part behind the bound); :func:`check_config` applies them
with the wheel-geometry checks (3–8 wheels, no two overlapping, condition
number of eq. 1's D at most :data:`MAX_CONDITION_NUMBER`); ``describe_limits()``
prints the table. The dataclasses of :mod:`robot_ctrl.params` refuse only what no
controller can run with; these limits are what a real robot can be.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot_ctrl.kinematics import condition_number
from robot_ctrl.params import ControllerConfig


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

Applied by :func:`check_config` to everything
:func:`robot_ctrl.config_file.config_from_toml` reads (a tuple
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
