"""sim2d.firmware.FirmwareController: HeadingController's interface over the C step."""

from __future__ import annotations

import math

import pytest

from robot_ctrl import HeadingController, MotionCommand, SensorSample
from sim2d.firmware import FirmwareController
from tests.integration.firmware.stimulus import CONFIGS, DT_S, Scenario


@pytest.mark.parametrize("mode", ["encoder", "fusion", "kalman"])
def test_double_controller_equals_heading_controller(rc_double, mode):
    """Through the Python types (SensorSample in, WheelCommand out), 20 s of stimulus."""
    cfg = CONFIGS["default"]
    ref = HeadingController(mode, cfg.robot, cfg.estimator, DT_S, cfg.gains)
    fw = FirmwareController(mode, cfg.robot, cfg.estimator, DT_S, cfg.gains,
                            library=rc_double)
    scenario = Scenario(ref, seed=9, seconds=20.0)
    for step in scenario.steps():
        if step.reset_rad is not None:
            if math.isfinite(step.reset_rad):
                ref.reset(step.reset_rad)
                fw.reset(step.reset_rad)
            else:
                with pytest.raises(ValueError):
                    fw.reset(step.reset_rad)
        a = ref.step(step.sample, step.command)
        b = fw.step(step.sample, step.command)
        scenario.advance(a.speeds_mps)
        assert a == b
        assert (ref.heading_rad, ref.heading_unwrapped_rad, ref.rejected_commands) == (
            fw.heading_rad, fw.heading_unwrapped_rad, fw.rejected_commands)
        assert ref.estimator.diagnostics == fw.diagnostics


def test_float32_controller_holds_and_turns(rc_float):
    """A smoke test of the float32 build through the same interface (not tier B):
    a held heading stays put and a commanded turn arrives."""
    cfg = CONFIGS["default"]
    fw = FirmwareController("fusion", cfg.robot, cfg.estimator, DT_S, cfg.gains,
                            precision="float32", library=rc_float)
    fw.reset(0.5)
    assert fw.heading_rad == pytest.approx(0.5, abs=1e-6)
    speeds = (0.0,) * 4
    heading = 0.5
    for k in range(700):  # 5 s: turn to 2.0 rad with a perfect gyro and compass
        omega = sum(p * s for p, s in zip(fw_pinv_row(fw), speeds, strict=True))
        heading += omega * DT_S
        out = fw.step(SensorSample(speeds, omega,
                                   heading if k % 7 == 0 else None),
                      MotionCommand(0.0, 0.0, 2.0) if k == 0 else None)
        speeds = out.speeds_mps
    assert fw.heading_rad == pytest.approx(2.0, abs=0.01)
    assert all(abs(v) <= cfg.robot.supply_voltage_v for v in out.voltages_v)


def fw_pinv_row(fw: FirmwareController) -> list[float]:
    row = fw.c_params.kin.d_pinv[2]
    return [float(row[i]) for i in range(fw.params.wheel_count)]
