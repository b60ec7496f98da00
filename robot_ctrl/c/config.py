"""``rc_config.h``: the controller's constants, computed once by the Python reference.

Every constant the C step needs (eq. 1's D and eq. 2's D⁺, the eq. 3 weights,
the complementary gain times dt, the Kalman noise terms, the PID and motor
loop gains, slew and wheel limits) is taken from the Python objects a
:class:`~robot_ctrl.controller.HeadingController` builds, or computed here with
exactly the expression the Python step uses, in double. The header writes each
as a C99 hex float (``float.hex``), so the firmware does no matrix solve or
trigonometry at start-up and the host's double build starts from bit-identical
constants. A float32 build rounds each once (``RC_HEX``).

Standard library only (this module is part of ``robot_ctrl``).
"""

from __future__ import annotations

import math
from pathlib import Path

from robot_ctrl import ControllerConfig, HeadingController, config_to_toml
from robot_ctrl.estimators import ComplementaryHeading, KalmanHeading

Value = float | int | tuple[float, ...] | tuple[tuple[float, ...], ...]

MODES = {"encoder": 0, "fusion": 1, "kalman": 2}
"""The estimator modes and their C values (``RC_MODE_*``)."""


def firmware_constants(config: ControllerConfig | None = None,
                       dt_s: float = 1.0 / 140.0) -> dict[str, dict[str, Value]]:
    """Every field of the C ``rc_params`` struct, by sub-struct, as Python numbers.

    The top-level entries (``dt_s``, ``pi``, ``two_pi``) are under the key ``""``.
    Matrices are tuples of rows over the configured wheels only.

    Args:
        config: the robot's controller configuration; defaults when None.
        dt_s: control period, s.
    """
    cfg = config if config is not None else ControllerConfig()
    robot, est, gains = cfg.robot, cfg.estimator, cfg.gains
    fusion_ctrl = HeadingController("fusion", robot, est, dt_s, gains)
    kalman_ctrl = HeadingController("kalman", robot, est, dt_s, gains)
    comp = fusion_ctrl.estimator
    kal = kalman_ctrl.estimator
    assert isinstance(comp, ComplementaryHeading) and isinstance(kal, KalmanHeading)
    rate = comp.rate_source
    kin = fusion_ctrl.kinematics
    pid = fusion_ctrl.heading_pid
    c = fusion_ctrl  # the drive constants are the same for every mode
    sigma_enc = est.encoder_rate_noise_rad_s * dt_s
    deviation2 = est.compass_deviation_noise_rad ** 2
    dev = est.compass_deviation
    return {
        "": {"dt_s": dt_s, "pi": math.pi, "two_pi": 2.0 * math.pi},
        "kin": {
            "wheel_count": kin.wheel_count,
            "d": kin.D,
            "d_pinv": kin.D_pinv,
        },
        "check": {
            "gyro_limit_rad_s": rate._gyro_limit,
            "wheel_speed_limit_mps": rate._wheel_limit,
            "compass_max_abs_rad": 2.0 * math.pi,
            "compass_correction": 1 if dev else 0,
            "compass_deviation": dev if dev else (0.0,) * 5,
        },
        "fusion": {
            "weight_gyro": rate.weight_gyro,
            "weight_encoder": rate.weight_encoder,
            "dt_gain": comp._dt * comp._k,
            "hold_steps": comp._hold_steps,
        },
        "kalman": {
            "q_theta": kal._q_theta,
            "q_scale": kal._q_scale,
            "q_bias": kal._q_bias,
            "two_dt": 2.0 * dt_s,
            "dt_dt": dt_s * dt_s,
            "p11_initial": est.gyro_bias_initial_rad_s ** 2,
            "q_encoder_input": sigma_enc * sigma_enc,
            "q_hold_input": 4.0 * sigma_enc * sigma_enc,
            "r_enc_base": kal._r_enc_base,
            "r_enc_systematic_scale": kal._r_enc_systematic_scale,
            "encoder_scale_uncertainty": est.encoder_scale_uncertainty,
            "encoder_translation_coupling_rad_per_m": est.encoder_translation_coupling_rad_per_m,
            "slip_gate_rad_s": est.slip_gate_rad_s,
            "compass_current_limit_a": est.compass_current_limit_a,
            "compass_deviation_correlation_s": est.compass_deviation_correlation_s,
            "compass_deviation_correlation_rad": est.compass_deviation_correlation_rad,
            "compass_deviation2": deviation2,
            "compass_white_deviation2": est.compass_noise_rad ** 2 + deviation2,
            "compass_current_sensitivity_rad_per_a": est.compass_current_sensitivity_rad_per_a,
            "compass_gate_sigma": est.compass_gate_sigma,
            "compass_reacquire_count": est.compass_reacquire_count,
        },
        "pid": {
            "kp": pid.kp,
            "ki_dt": pid.ki * pid.dt_s,
            "kd": pid.kd,
            "alpha": pid._alpha,
            "dt_s": pid.dt_s,
            "output_limit": pid.output_limit,
            "integral_limit": pid.integral_limit,
            "integral_band": pid.integral_band,
            "rate_lead_rad": c.RATE_TARGET_LEAD_RAD,
        },
        "drive": {
            "dv_max": c._dv_max,
            "dw_max": c._dw_max,
            "max_wheel_speed_mps": robot.max_wheel_speed_mps,
            "kv": c._kv,
            "ff_v_per_mps": c._ff_v_per_mps,
            "kp_v_per_mps": c._kp_v_per_mps,
            "ki_dt_v_per_m": c._ki_dt_v_per_m,
            "vmax": c._vmax,
            "current_window_v": c._current_window_v,
            "inv_resistance": c._inv_resistance,
        },
    }


INT_FIELDS = frozenset({"wheel_count", "compass_correction", "hold_steps",
                        "compass_reacquire_count"})
"""Fields of ``rc_params`` that are ``int32_t``; every other one is ``rc_real``."""


def c_real(value: float) -> str:
    """A double as an exact C99 literal: ``RC_HEX(0x1.921fb54442d18p+1)``."""
    value = float(value)
    if math.isnan(value):
        raise ValueError("a firmware constant is NaN")
    if math.isinf(value):
        return "((RC_REAL)INFINITY)" if value > 0 else "(-(RC_REAL)INFINITY)"
    return f"RC_HEX({value.hex()})"


def _initializer(name: str, value: Value, indent: str) -> str:
    if name in INT_FIELDS:
        return f"{indent}.{name} = {int(value)},"  # type: ignore[arg-type]
    if isinstance(value, tuple):
        if value and isinstance(value[0], tuple):
            rows = ", ".join("{" + ", ".join(c_real(v) for v in row) + "}"
                             for row in value)  # type: ignore[union-attr]
            return f"{indent}.{name} = {{{rows}}},"
        return f"{indent}.{name} = {{" + ", ".join(c_real(v) for v in value) + "},"  # type: ignore[arg-type]
    return f"{indent}.{name} = {c_real(value)},"  # type: ignore[arg-type]


def render_config_header(config: ControllerConfig | None = None, dt_s: float = 1.0 / 140.0,
                         source: str = "defaults") -> str:
    """The text of ``rc_config.h`` for a configuration (see :func:`firmware_constants`).

    It defines ``RC_CONFIG_WHEEL_COUNT``, ``RC_CONFIG_DT_S`` and ``RC_CONFIG_INIT``, a
    designated initializer of ``rc_params``: ``static const rc_params p = RC_CONFIG_INIT;``.
    The configuration it was made from is repeated in a comment as TOML.

    Args:
        config: the robot's configuration; defaults when None.
        dt_s: control period, s.
        source: where the configuration came from (a file name), for the comment.
    """
    cfg = config if config is not None else ControllerConfig()
    constants = firmware_constants(cfg, dt_s)
    n = constants["kin"]["wheel_count"]
    toml = "\n".join(" * " + line if line else " *" for line in config_to_toml(cfg).splitlines())
    lines = [
        "/* rc_config.h - generated by `smallsize firmware config`; do not edit.",
        " *",
        f" * Constants of the heading controller for {source}, control period {dt_s!r} s,",
        " * computed once in double by the Python reference (robot_ctrl.c.config) and",
        " * written as exact hex floats. Use: static const rc_params params = RC_CONFIG_INIT;",
        " *",
        " * The configuration:",
        " *",
        toml.replace("*/", "* /"),
        " */",
        "#ifndef RC_CONFIG_H",
        "#define RC_CONFIG_H",
        "",
        '#include <math.h>',
        '#include "rc.h"',
        "",
        f"#define RC_CONFIG_WHEEL_COUNT {n}",
        f"#define RC_CONFIG_DT_S {c_real(dt_s)}",
        "",
        "#if RC_MAX_WHEELS < RC_CONFIG_WHEEL_COUNT",
        "#error \"rc_config.h: this robot has more wheels than RC_MAX_WHEELS\"",
        "#endif",
        "",
        "#define RC_CONFIG_INIT { \\",
    ]
    body: list[str] = []
    for group, fields in constants.items():
        if group == "":
            body.extend(_initializer(k, v, "    ") for k, v in fields.items())
            continue
        body.append(f"    .{group} = {{")
        body.extend(_initializer(k, v, "        ") for k, v in fields.items())
        body.append("    },")
    lines.extend(line + " \\" for line in body)
    lines.extend(["}", "", "#endif /* RC_CONFIG_H */", ""])
    return "\n".join(lines)


def write_config_header(config: ControllerConfig | None, path: str | Path,
                        dt_s: float = 1.0 / 140.0, source: str = "defaults") -> Path:
    """Write ``rc_config.h`` (:func:`render_config_header`) to ``path``; returns the path."""
    out = Path(path)
    out.write_text(render_config_header(config, dt_s, source), encoding="utf-8")
    return out
