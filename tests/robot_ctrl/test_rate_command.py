"""Rate mode of the heading controller (``MotionCommand.yaw_rate_rad_s``): a yaw-rate
command turns the robot at that rate on its own estimate, and heading mode takes over
again without a jump."""

from __future__ import annotations

import math

import pytest

from robot_ctrl import (
    EstimatorConfig,
    HeadingController,
    MotionCommand,
    RobotParams,
    SensorSample,
    wrap,
)
from tests.robot_ctrl.plant import KinematicPlant

DT_S = 1.0 / 140.0


def _controller(mode: str = "fusion") -> HeadingController:
    return HeadingController(mode, RobotParams(), EstimatorConfig(), dt_s=DT_S)


def _rate(rate_rad_s: float, vx_mps: float = 0.0, vy_mps: float = 0.0) -> MotionCommand:
    return MotionCommand(vx_mps, vy_mps, 0.0, yaw_rate_rad_s=rate_rad_s)


@pytest.mark.parametrize("rate_rad_s", [2.0, -2.0, 0.5])
def test_rate_command_turns_at_the_commanded_rate(rate_rad_s: float) -> None:
    plant = KinematicPlant(_controller())
    plant.run(_rate(rate_rad_s), 1.0)  # settle: the slew limit needs 0.1 s at 20 rad/s²
    start = plant.theta_unwrapped
    plant.run(_rate(rate_rad_s), 2.0)
    measured = (plant.theta_unwrapped - start) / 2.0
    assert measured == pytest.approx(rate_rad_s, abs=0.01 * abs(rate_rad_s))
    # the target leads the estimate by a small, bounded error
    assert abs(plant.ctrl.heading_error_rad) < 0.05


def test_rate_command_with_translation_keeps_both() -> None:
    ctrl = _controller()
    plant = KinematicPlant(ctrl)
    plant.run(_rate(1.0, vx_mps=0.3, vy_mps=0.5), 1.0)
    assert ctrl.vx_ref_mps == pytest.approx(0.3, abs=1e-9)
    assert ctrl.vy_ref_mps == pytest.approx(0.5, abs=1e-9)
    start = plant.theta_unwrapped
    plant.run(_rate(1.0, vx_mps=0.3, vy_mps=0.5), 1.0)
    assert plant.theta_unwrapped - start == pytest.approx(1.0, abs=0.01)


def test_switching_back_to_heading_mode_holds() -> None:
    ctrl = _controller()
    plant = KinematicPlant(ctrl)
    plant.run(_rate(2.0), 1.5)
    plant.run(_rate(0.0), 1.5)  # stop turning: rate 0 holds the ramp's end
    held = plant.theta_unwrapped
    assert held == pytest.approx(ctrl.rate_target_rad, abs=math.radians(1.0))
    plant.run(_rate(0.0), 1.0)
    assert plant.theta_unwrapped == pytest.approx(held, abs=math.radians(0.5))
    # heading mode at the present estimate: the robot keeps standing
    target = wrap(ctrl.heading_rad)
    plant.run(MotionCommand(0.0, 0.0, target), 2.0)
    assert abs(wrap(plant.theta - target)) < math.radians(0.5)
    assert abs(ctrl.omega_ref_rad_s) < 0.02
    assert not ctrl.rate_mode


def test_rate_mode_continues_from_the_previous_target() -> None:
    ctrl = _controller()
    plant = KinematicPlant(ctrl)
    plant.run(_rate(1.0), 1.0)
    target_before = ctrl.rate_target_rad
    plant.step(_rate(-1.0))
    assert ctrl.rate_target_rad == pytest.approx(target_before - DT_S, abs=1e-12)


def test_blocked_robot_does_not_wind_up_the_target() -> None:
    """The robot cannot turn (its wheels report nothing, the gyro reads 0): the target
    stays within the lead limit of the estimate."""
    ctrl = _controller("encoder")
    ctrl.reset(0.0)
    for _ in range(700):  # 5 s at 2 rad/s would be 10 rad ahead
        ctrl.step(SensorSample((0.0,) * 4, 0.0, None), _rate(2.0))
    assert ctrl.rate_target_rad - ctrl.heading_unwrapped_rad == pytest.approx(
        HeadingController.RATE_TARGET_LEAD_RAD, abs=1e-9)


def test_non_finite_rate_is_rejected() -> None:
    ctrl = _controller()
    sample = SensorSample((0.0,) * 4, 0.0, None)
    ctrl.step(sample, _rate(1.0))
    ctrl.step(sample, _rate(math.nan))
    ctrl.step(sample, _rate(math.inf))
    assert ctrl.rejected_commands == 2
    assert ctrl.command.yaw_rate_rad_s == 1.0


def test_heading_mode_is_unchanged_by_the_new_field() -> None:
    """Two controllers, one given commands with yaw_rate_rad_s=None explicitly: the same
    outputs bit for bit (the default path does not see rate mode)."""
    a, b = _controller(), _controller()
    pa, pb = KinematicPlant(a), KinematicPlant(b)
    for k in range(400):
        heading = 1.0 if k < 200 else -2.5
        pa.step(MotionCommand(0.2, 0.1, heading))
        pb.step(MotionCommand(0.2, 0.1, heading, yaw_rate_rad_s=None))
    assert pa.wheels == pb.wheels
    assert a.heading_unwrapped_rad == b.heading_unwrapped_rad
