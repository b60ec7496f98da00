import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_ctrl import (
    EstimatorConfig,
    HeadingController,
    MotionCommand,
    OmniKinematics,
    RobotParams,
    SensorSample,
)
from tests.robot_ctrl.plant import KinematicPlant, heading_error_deg

DT = 1.0 / 140.0


def _ctrl(mode="fusion", **params):
    return HeadingController(mode, RobotParams(**params), EstimatorConfig(), dt_s=DT)


@pytest.mark.parametrize("mode", ["encoder", "fusion", "kalman"])
@pytest.mark.parametrize("target_deg", [90.0, 180.0, 270.0, 360.0])
def test_counter_clockwise_turns_complete_on_unwrapped_targets(mode, target_deg):
    plant = KinematicPlant(_ctrl(mode))
    plant.run(MotionCommand(0.0, 0.0, math.radians(target_deg)), 4.0)
    # The true robot turned counter-clockwise by the target (it did not stand
    # still at 360° nor turn clockwise at 180° / 270°).
    assert math.degrees(plant.theta_unwrapped) == pytest.approx(target_deg, abs=0.3)


def test_turn_is_rate_limited_and_settles_without_large_overshoot():
    plant = KinematicPlant(_ctrl())
    peak = 0.0
    rates = []
    for _ in range(int(4.0 / DT)):
        before = plant.theta_unwrapped
        plant.step(MotionCommand(0.0, 0.0, 2 * math.pi))
        rates.append((plant.theta_unwrapped - before) / DT)
        peak = max(peak, plant.theta_unwrapped)
    assert max(abs(r) for r in rates) <= RobotParams().max_yaw_rate_rad_s + 1e-9
    assert math.degrees(peak - 2 * math.pi) < 2.0


def test_wrapped_target_takes_the_short_way_across_180():
    plant = KinematicPlant(_ctrl(), heading_rad=math.radians(170.0))
    plant.run(MotionCommand(0.0, 0.0, math.radians(-170.0)), 2.0)
    assert math.degrees(plant.theta_unwrapped) == pytest.approx(190.0, abs=0.3)


def test_mechanical_error_misleads_encoder_mode_but_not_gyro_modes():
    # As built: contact distance 3 % larger than nominal, so the same wheel
    # speeds turn the body 3 % less than the encoders believe.
    true_kin = OmniKinematics((60, 135, 225, 300), 0.08 * 1.03)
    misses = {}
    for mode in ("encoder", "fusion", "kalman"):
        plant = KinematicPlant(_ctrl(mode), true_kinematics=true_kin)
        plant.run(MotionCommand(0.0, 0.0, 2 * math.pi), 5.0)
        misses[mode] = math.degrees(plant.theta_unwrapped) - 360.0
    assert misses["encoder"] == pytest.approx(-360.0 * (1 - 1 / 1.03), abs=0.5)
    assert abs(misses["fusion"]) < 1.0
    assert abs(misses["kalman"]) < 0.5


def test_wheel_setpoints_scaled_together_keep_direction():
    ctrl = _ctrl(max_accel_mps2=1e6)
    out = ctrl.step(SensorSample((0.0,) * 4, 0.0, None), MotionCommand(3.0, 10.0, 0.0))
    ideal = ctrl.kinematics.wheel_speeds(3.0, 10.0, 0.0)
    k = out.speeds_mps[0] / ideal[0]
    assert max(abs(s) for s in out.speeds_mps) == pytest.approx(4.0)
    assert out.speeds_mps == pytest.approx(tuple(k * s for s in ideal), rel=1e-9)
    vx, vy, _ = ctrl.kinematics.body_velocity(out.speeds_mps)
    assert math.atan2(vy, vx) == pytest.approx(math.atan2(10.0, 3.0), abs=1e-9)


def test_translation_is_slew_limited():
    ctrl = _ctrl()
    for _ in range(14):
        ctrl.step(SensorSample((0.0,) * 4, 0.0, None), MotionCommand(0.0, 2.0, 0.0))
    assert ctrl.vy_ref_mps == pytest.approx(3.0 * 14 * DT)


def test_voltage_within_supply_and_current_limit():
    p = RobotParams()
    ctrl = _ctrl()
    # Commanded fast, measured stalled: the current limit caps the voltage.
    out = ctrl.step(SensorSample((0.0,) * 4, 0.0, None), MotionCommand(0.0, 0.0, 3.0))
    for v in out.voltages_v:
        assert abs(v) <= p.motor_current_limit_a * p.motor_resistance_ohm + 1e-12
    assert ctrl.motor_current_a <= 4 * p.motor_current_limit_a + 1e-9


def test_non_finite_command_is_rejected_and_counted():
    ctrl = _ctrl()
    good = MotionCommand(0.0, 0.5, 0.0)
    ctrl.step(SensorSample((0.0,) * 4, 0.0, None), good)
    ctrl.step(SensorSample((0.0,) * 4, 0.0, None), MotionCommand(float("nan"), 0.0, 0.0))
    ctrl.step(SensorSample((0.0,) * 4, 0.0, None), MotionCommand(0.0, 0.0, float("inf")))
    assert ctrl.command == good
    assert ctrl.rejected_commands == 2


readings = st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True, width=64))


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(["encoder", "fusion", "kalman"]),
       st.lists(st.tuples(st.one_of(st.none(), st.lists(readings, min_size=3, max_size=5)),
                          readings, readings,
                          st.floats(-20, 20), st.floats(-20, 20), st.floats(-50, 50)),
                min_size=1, max_size=30))
def test_any_input_gives_finite_bounded_output(mode, steps):
    p = RobotParams()
    ctrl = _ctrl(mode)
    for wheels, gyro, compass, vx, vy, heading in steps:
        sample = SensorSample(None if wheels is None else tuple(wheels), gyro, compass)
        out = ctrl.step(sample, MotionCommand(vx, vy, heading))
        assert len(out.speeds_mps) == 4 and len(out.voltages_v) == 4
        for s in out.speeds_mps:
            assert math.isfinite(s) and abs(s) <= p.max_wheel_speed_mps + 1e-9
        for v in out.voltages_v:
            assert math.isfinite(v) and abs(v) <= p.supply_voltage_v + 1e-9
        assert math.isfinite(ctrl.heading_rad) and -math.pi <= ctrl.heading_rad < math.pi


def test_reset_holds_the_given_heading():
    plant = KinematicPlant(_ctrl("kalman"), heading_rad=1.0)
    plant.run(MotionCommand(0.0, 0.0, 1.0), 1.0)
    assert abs(heading_error_deg(plant.theta, 1.0)) < 0.1


def test_explicit_unwrapped_target_turns_counter_clockwise_near_180():
    # From a start just below 0, "start + π" lies inside [-π, π): as a plain target the
    # shortest way is ambiguous (error exactly ±π); flagged unwrapped it turns CCW.
    plant = KinematicPlant(_ctrl(), heading_rad=-0.001)
    start = plant.ctrl.heading_unwrapped_rad
    plant.run(MotionCommand(0.0, 0.0, start + math.pi, heading_unwrapped=True), 3.0)
    assert math.degrees(plant.theta_unwrapped - start) == pytest.approx(180.0, abs=0.3)
