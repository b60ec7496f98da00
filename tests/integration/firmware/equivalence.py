"""Lock-step comparison of the Python reference and a C build, bit for bit."""

from __future__ import annotations

import math
import struct
from collections import Counter
from dataclasses import dataclass
from typing import Any

from robot_ctrl import ControllerConfig, HeadingController
from robot_ctrl.c.config import MODES, firmware_constants
from sim2d.firmware import FirmwareLibrary, fill_params, set_command, set_sample
from tests.integration.firmware.stimulus import DT_S, Scenario

COMMON = ("heading_rad", "heading_unwrapped_rad", "heading_error_rad", "vx_ref_mps",
          "vy_ref_mps", "omega_ref_rad_s", "motor_current_a", "pid.integral",
          "pid.derivative", "pid.previous", "command.vx_mps", "command.vy_mps",
          "command.heading_rad", "command.heading_unwrapped", "rejected_commands",
          "estimator.rate_rad_s", "estimator.motor_current_a", "rejected_gyro",
          "rejected_encoder", "rejected_compass", "gated_encoder", "gated_compass")
FUSION = ("compass_error_rad", "compass_error_age")
KALMAN = ("bias_rad_s", "p00", "p01", "p11", "since_compass_s", "compass_rejections_in_row",
          "reacquisitions")


def field_names(mode: str, n: int) -> tuple[str, ...]:
    """Names of the compared values, in snapshot order."""
    wheels = tuple(f"{kind}[{i}]" for kind in ("speed_mps", "voltage_v", "wheel_integral_v")
                   for i in range(n))
    extra = FUSION if mode == "fusion" else KALMAN if mode == "kalman" else ()
    return COMMON + wheels + extra


def python_snapshot(ctrl: HeadingController) -> tuple[float, ...]:
    """Every output, counter and state variable of the reference, as floats."""
    est = ctrl.estimator
    diag = est.diagnostics
    pid = ctrl.heading_pid
    cmd = ctrl.command
    values: list[float] = [
        ctrl.heading_rad, ctrl.heading_unwrapped_rad, ctrl.heading_error_rad, ctrl.vx_ref_mps,
        ctrl.vy_ref_mps, ctrl.omega_ref_rad_s, ctrl.motor_current_a, pid.integral,
        pid.derivative, pid._previous, cmd.vx_mps, cmd.vy_mps, cmd.heading_rad,
        float(cmd.heading_unwrapped), ctrl.rejected_commands, est.rate_rad_s,
        est._motor_current_a, diag.rejected_gyro, diag.rejected_encoder, diag.rejected_compass,
        diag.gated_encoder, diag.gated_compass,
        *ctrl.last_output.speeds_mps, *ctrl.last_output.voltages_v, *ctrl._wheel_integral_v,
    ]
    if ctrl.mode == "fusion":
        values += [est._error_rad, est._error_age]
    elif ctrl.mode == "kalman":
        values += [est.bias_rad_s, est.p00, est.p01, est.p11, est._since_compass_s,
                   est._compass_rejections_in_row, est.reacquisitions]
    return tuple(float(v) for v in values)


def c_snapshot(mode: str, s: Any, out: Any, n: int) -> tuple[float, ...]:
    """The same values from the C ``rc_state`` and ``rc_output``."""
    c = s.counters
    values: list[float] = [
        s.heading_rad, s.heading_unwrapped_rad, s.heading_error_rad, s.vx_ref_mps,
        s.vy_ref_mps, s.omega_ref_rad_s, s.motor_current_a, s.pid.integral, s.pid.derivative,
        s.pid.previous, s.command.vx_mps, s.command.vy_mps, s.command.heading_rad,
        s.command.heading_unwrapped, c.rejected_commands, s.rate_rad_s, s.estimator_current_a,
        c.rejected_gyro, c.rejected_encoder, c.rejected_compass, c.gated_encoder,
        c.gated_compass, *out.speeds_mps[0:n], *out.voltages_v[0:n],
        *s.wheel_integral_v[0:n],
    ]
    if mode == "fusion":
        values += [s.compass_error_rad, s.compass_error_age]
    elif mode == "kalman":
        values += [s.bias_rad_s, s.p00, s.p01, s.p11, s.since_compass_s,
                   s.compass_rejections_in_row, c.reacquisitions]
    return tuple(float(v) for v in values)


def ulps(a: float, b: float) -> int:
    """Distance of two doubles in units in the last place (ordered integer mapping)."""
    def key(x: float) -> int:
        i = struct.unpack("<q", struct.pack("<d", x))[0]
        return i if i >= 0 else -(i & 0x7FFFFFFFFFFFFFFF)
    return abs(key(a) - key(b))


@dataclass
class RunResult:
    """What a lock-step run compared."""

    steps: int
    values_per_step: int
    events: Counter[str]
    counters: dict[str, int]
    mismatch: str | None


def run_lockstep(built: FirmwareLibrary, mode: str, config: ControllerConfig, seed: int,
                 seconds: float) -> RunResult:
    """Drive the reference and the C build with one closed-loop stimulus; compare every step.

    Stops at the first step whose snapshot differs in any bit and describes it.
    """
    ffi, lib = built.ffi, built.lib
    ref = HeadingController(mode, config.robot, config.estimator, DT_S, config.gains)
    n = ref.params.wheel_count
    params = fill_params(built, firmware_constants(config, DT_S))
    state = ffi.new("rc_state *")
    sample = ffi.new("rc_sample *")
    command = ffi.new("rc_command *")
    out = ffi.new("rc_output *")
    assert lib.rc_init(state, params, MODES[mode]) == lib.RC_OK
    names = field_names(mode, n)
    scenario = Scenario(ref, seed, seconds)
    packer = struct.Struct(f"<{len(names)}d")
    steps = 0
    for k, step in enumerate(scenario.steps()):
        if step.reset_rad is not None:
            before = bytes(ffi.buffer(state))
            rc = lib.rc_reset(state, params, step.reset_rad)
            try:
                ref.reset(step.reset_rad)
                assert rc == lib.RC_OK, f"step {k}: rc_reset refused {step.reset_rad!r}"
            except ValueError:
                assert rc == lib.RC_ERR_ARG, f"step {k}: rc_reset took {step.reset_rad!r}"
                assert bytes(ffi.buffer(state)) == before, f"step {k}: refused reset changed state"
        set_sample(sample, step.sample, n)
        if step.command is None:
            c_cmd = ffi.NULL
        else:
            set_command(command, step.command)
            c_cmd = command
        result = ref.step(step.sample, step.command)
        lib.rc_step(state, params, sample, c_cmd, out)
        scenario.advance(result.speeds_mps)
        py = python_snapshot(ref)
        cv = c_snapshot(mode, state, out, n)
        steps += 1
        if packer.pack(*py) != packer.pack(*cv):
            diffs = [f"{name}: python {a!r} ({float(a).hex()}) C {b!r} ({float(b).hex()}), "
                     f"{ulps(a, b) if math.isfinite(a) and math.isfinite(b) else '-'} ulp"
                     for name, a, b in zip(names, py, cv, strict=True)
                     if struct.pack("<d", a) != struct.pack("<d", b)]
            return RunResult(steps, len(names), scenario.events, {},
                             f"mode {mode}, seed {seed}, step {k} (t = {k * DT_S:.4f} s): "
                             + "; ".join(diffs))
    c = state.counters
    counters = {name: int(getattr(c, name)) for name in (
        "rejected_gyro", "rejected_encoder", "rejected_compass", "gated_encoder",
        "gated_compass", "reacquisitions", "rejected_commands")}
    return RunResult(steps, len(names), scenario.events, counters, None)
