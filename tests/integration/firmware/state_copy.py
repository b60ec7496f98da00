"""The Python reference's full state as a C ``rc_state``, and inputs rounded to float32.

Tier B starts every C step from the reference's state: :func:`copy_state` writes
each state variable of a :class:`~robot_ctrl.HeadingController` (controller,
heading PID, estimator, counters) into an ``rc_state``. Assigning a double to a
cffi ``float`` field rounds it to nearest, so a float32 state is the reference's
rounded once (``|f32(x) − x| ≤ 2⁻²⁴·|x|``); a double build gets it exactly, which
:func:`copy_state` is tested by (tier A with the state copied in every step).

Where the two representations differ:

* whole turns (float32 build): the reference's unwrapped ``θu`` becomes
  ``heading_turns`` n = round((θu − θ)/2π) and the remainder r = θu − 2π·n, and
  the PID's previous measurement is written in the same frame (``y − 2π·n``);
* fusion: the C keeps one rate (the eq. 3 source's, which holds when both
  sensors are unusable) and not the source's diagnostic integral;
* Kalman: ``since_compass_s`` may be ``inf`` (no compass reading yet), kept.
"""

from __future__ import annotations

import math
import struct
from typing import Any

from robot_ctrl import HeadingController, MotionCommand, SensorSample
from robot_ctrl.c.config import MODES
from robot_ctrl.estimators import ComplementaryHeading, KalmanHeading

TWO_PI = 2.0 * math.pi


def f32(x: float) -> float:
    """``x`` rounded to the nearest float32, as a double (NaN and ±inf kept)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def round_sample(sample: SensorSample) -> SensorSample:
    """The sample with every present reading rounded to float32 (None stays None)."""
    ws = sample.wheel_speeds_mps
    wheels = None if ws is None else tuple(None if v is None else f32(v) for v in ws)
    gyro = None if sample.gyro_rad_s is None else f32(sample.gyro_rad_s)
    compass = None if sample.compass_rad is None else f32(sample.compass_rad)
    return SensorSample(wheels, gyro, compass)  # type: ignore[arg-type]


def round_command(command: MotionCommand | None) -> MotionCommand | None:
    """The command with its three reals rounded to float32."""
    if command is None:
        return None
    return MotionCommand(f32(command.vx_mps), f32(command.vy_mps), f32(command.heading_rad),
                         command.heading_unwrapped)


def turns_of(ref: HeadingController) -> int:
    """Whole turns n of the reference's unwrapped heading: ``θu = 2π·n + θ``."""
    return round((ref.heading_unwrapped_rad - ref.heading_rad) / TWO_PI)


def copy_state(ref: HeadingController, s: Any, split_turns: bool) -> None:
    """Write the reference's state into the ``rc_state`` ``s`` (cffi struct pointer).

    Args:
        ref: the Python reference controller.
        s: ``rc_state *`` of a double or float32 build.
        split_turns: True for the float32 build (whole turns apart, see the module
            docstring); False keeps ``heading_turns = 0`` and ``θu`` itself.
    """
    est = ref.estimator
    s.mode = MODES[ref.mode]
    s.heading_rad = est.heading_rad
    s.rate_rad_s = est.rate_rad_s
    s.estimator_current_a = est._motor_current_a
    if isinstance(est, ComplementaryHeading):
        s.rate_rad_s = est.rate_source.rate_rad_s
        s.compass_error_rad = est._error_rad
        s.compass_error_age = est._error_age
    if isinstance(est, KalmanHeading):
        s.bias_rad_s = est.bias_rad_s
        s.p00, s.p01, s.p11 = est.p00, est.p01, est.p11
        s.since_compass_s = est._since_compass_s
        s.compass_rejections_in_row = est._compass_rejections_in_row
    diag = est.diagnostics
    c = s.counters
    c.rejected_gyro = diag.rejected_gyro
    c.rejected_encoder = diag.rejected_encoder
    c.rejected_compass = diag.rejected_compass
    c.gated_encoder = diag.gated_encoder
    c.gated_compass = diag.gated_compass
    c.reacquisitions = getattr(est, "reacquisitions", 0)
    c.rejected_commands = ref.rejected_commands

    pid = ref.heading_pid
    turns = turns_of(ref) if split_turns else 0
    offset = TWO_PI * turns
    s.heading_turns = turns
    s.heading_unwrapped_rad = ref.heading_unwrapped_rad - offset
    s.pid.integral = pid.integral
    s.pid.derivative = pid.derivative
    s.pid.has_previous = 0 if pid._previous is None else 1
    s.pid.previous = 0.0 if pid._previous is None else pid._previous - offset
    s.heading_error_rad = ref.heading_error_rad
    s.vx_ref_mps = ref.vx_ref_mps
    s.vy_ref_mps = ref.vy_ref_mps
    s.omega_ref_rad_s = ref.omega_ref_rad_s
    s.motor_current_a = ref.motor_current_a
    cmd = ref.command
    s.command.vx_mps = cmd.vx_mps
    s.command.vy_mps = cmd.vy_mps
    s.command.heading_rad = cmd.heading_rad
    s.command.heading_unwrapped = 1 if cmd.heading_unwrapped else 0
    for i, v in enumerate(ref._wheel_integral_v):
        s.wheel_integral_v[i] = v
