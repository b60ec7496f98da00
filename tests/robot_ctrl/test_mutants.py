"""Tests that kill surviving mutants of robot_ctrl's decision code (docs/testing.md).

Each test pins one rule that a mutant run (``mutmut run "robot_ctrl*"``) showed no
other test pinned: a boundary (inclusive or exclusive), a counter, a state after
construction or reset, a default, or the exact weight of one update. The numbers
are computed by hand from the documented formulas; a boundary test feeds the
exact floating-point value the code compares against.
"""

from __future__ import annotations

import copy
import dataclasses
import math

import pytest

from robot_ctrl import (
    PID,
    ControllerGains,
    EstimatorConfig,
    HeadingController,
    MotionCommand,
    OmniKinematics,
    RobotParams,
    SensorSample,
    make_estimator,
    wrap,
)
from robot_ctrl.compass import deviation_rad
from robot_ctrl.estimators import (
    ComplementaryHeading,
    EncoderOdometry,
    EstimatorDiagnostics,
    GyroEncoderFusion,
    KalmanHeading,
)
from robot_ctrl.estimators.base import usable_wheel_speeds
from robot_ctrl.types import WheelCommand

DT = 1.0 / 140.0
KIN = OmniKinematics.from_params(RobotParams())
STILL = (0.0,) * 4
NOTHING_READ = SensorSample(None, None, None)


def _wheels_for_rate(omega: float) -> tuple[float, ...]:
    return KIN.wheel_speeds(0.0, 0.0, omega)


# ------------------------------------------------------------------ input checks (base)


def test_wheel_speed_limit_is_inclusive_and_finite_readings_beyond_it_are_rejected() -> None:
    assert usable_wheel_speeds((10.0, -10.0, 10.0, 0.0), 4, 10.0)
    assert not usable_wheel_speeds((10.0, 0.0, 0.0, 10.5), 4, 10.0)
    assert not usable_wheel_speeds((0.0, -10.5, 0.0, 0.0), 4, 10.0)
    assert not usable_wheel_speeds((0.0, math.nan, 0.0, 0.0), 4, 10.0)
    assert not usable_wheel_speeds((0.0, 0.0, 0.0), 4, 10.0)


def test_gyro_at_exactly_99_percent_of_its_range_is_saturated() -> None:
    fusion = GyroEncoderFusion(KIN, 0.01, 0.02, DT, gyro_range_rad_s=5.0)
    limit = 0.99 * 5.0
    assert fusion.update(SensorSample(None, limit, None)) == 0.0  # rejected: rate held at 0
    assert fusion.rejected_gyro == 1
    below = math.nextafter(limit, 0.0)
    assert fusion.update(SensorSample(None, below, None)) == below
    assert fusion.rejected_gyro == 1


def test_compass_beyond_two_pi_or_non_finite_is_rejected_and_counted_once_each() -> None:
    est = make_estimator("fusion", RobotParams(), EstimatorConfig(), DT)
    assert est.diagnostics == EstimatorDiagnostics()
    # ±2π exactly is still a heading (0): accepted, pulls nowhere.
    est.update(SensorSample(STILL, 0.0, 2.0 * math.pi))
    est.update(SensorSample(STILL, 0.0, -2.0 * math.pi))
    assert est.rejected_compass == 0
    assert abs(est.heading_rad) < 1e-12
    # 7 rad (beyond 2π, below 3π), NaN, inf: rejected, counted, and the heading stays.
    for bad in (7.0, -7.0, math.nan, math.inf):
        est.update(SensorSample(STILL, 0.0, bad))
    assert est.rejected_compass == 4
    assert abs(est.heading_rad) < 1e-12


# ------------------------------------------------------------------ construction and reset


@pytest.mark.parametrize("build", [
    lambda: EncoderOdometry(KIN, DT),
    lambda: GyroEncoderFusion(KIN, 0.01, 0.02, DT, gyro_range_rad_s=5.0),
], ids=["encoder", "rate-fusion"])
def test_an_estimator_used_without_reset_starts_at_rest_at_zero(build) -> None:
    est = build()
    assert (est.heading_rad, est.rate_rad_s) == (0.0, 0.0)
    assert est.diagnostics == EstimatorDiagnostics()
    est.update(NOTHING_READ)  # nothing usable: the (zero) rate is held
    assert est.heading_rad == 0.0


def test_complementary_used_without_reset_integrates_from_zero() -> None:
    rate = GyroEncoderFusion(KIN, 0.01, 0.03, DT, gyro_range_rad_s=10.0)
    est = ComplementaryHeading(rate, 1.0, DT)
    assert est.wheel_count == KIN.wheel_count == 4
    theta = est.update(SensorSample(STILL, 0.3, None))
    fused = rate.weight_gyro * 0.3
    assert est.rate_rad_s == pytest.approx(fused, abs=1e-15)
    assert theta == pytest.approx(DT * fused, abs=1e-15)


@pytest.mark.parametrize("mode", ["encoder", "fusion", "kalman"])
def test_reset_forgets_the_rate_so_nothing_read_holds_the_heading(mode: str) -> None:
    est = make_estimator(mode, RobotParams(), EstimatorConfig(), DT)
    assert est.heading_rad == 0.0
    for _ in range(20):
        est.update(SensorSample(_wheels_for_rate(1.0), 1.0, None))
    assert est.rate_rad_s == pytest.approx(1.0, abs=1e-6)
    est.reset(0.5)
    assert (est.heading_rad, est.rate_rad_s) == (0.5, 0.0)
    for _ in range(10):
        est.update(NOTHING_READ)
    assert est.heading_rad == pytest.approx(0.5, abs=1e-15)


def test_rate_fusion_keeps_the_plain_integral_of_its_rate() -> None:
    fusion = GyroEncoderFusion(KIN, 0.01, 0.02, DT, gyro_range_rad_s=5.0)
    for _ in range(140):
        fusion.update(SensorSample(None, 0.5, None))
    assert fusion.heading_rad == pytest.approx(0.5, abs=1e-12)


def test_default_and_configured_wheel_speed_limits() -> None:
    fast = SensorSample((10.5, 0.0, 0.0, 0.0), 0.0, None)  # beyond the 10 m/s default
    fault = SensorSample((3.0, 0.0, 0.0, 0.0), 0.0, None)  # beyond a configured 2 m/s
    for est in (EncoderOdometry(KIN, DT), GyroEncoderFusion(KIN, 0.01, 0.02, DT, 5.0)):
        est.update(fast)
        assert est.rejected_encoder == 1
    for est in (EncoderOdometry(KIN, DT, wheel_speed_limit_mps=2.0),
                GyroEncoderFusion(KIN, 0.01, 0.02, DT, 5.0, wheel_speed_limit_mps=2.0),
                KalmanHeading(KIN, EstimatorConfig(wheel_speed_limit_mps=2.0), DT)):
        est.update(fault)
        assert est.rejected_encoder == 1


@pytest.mark.parametrize("mode", ["encoder", "fusion", "kalman"])
def test_make_estimator_passes_the_configured_limits(mode: str) -> None:
    cfg = EstimatorConfig(wheel_speed_limit_mps=2.0, gyro_range_rad_s=20.0)
    est = make_estimator(mode, RobotParams(), cfg, DT)
    est.update(SensorSample((3.0, 0.0, 0.0, 0.0), 15.0, None))
    d = est.diagnostics
    assert (d.rejected_encoder, d.rejected_gyro) == (1, 0)
    if mode != "encoder":  # 15 rad/s is inside the configured 20 rad/s range: used
        assert est.rate_rad_s == pytest.approx(15.0, rel=1e-12)


@pytest.mark.parametrize("dt_s", [0.0, -0.01, 1.0, 1.5, 2.0])
def test_make_estimator_rejects_a_period_outside_0_1_s(dt_s: float) -> None:
    with pytest.raises(ValueError, match="dt_s"):
        make_estimator("fusion", RobotParams(), EstimatorConfig(), dt_s)


def test_make_estimator_rejects_an_unknown_mode() -> None:
    with pytest.raises(ValueError, match="mode"):
        make_estimator("gyro", RobotParams(), EstimatorConfig(), DT)


# ------------------------------------------------------------------ complementary filter hold


def test_complementary_error_is_held_for_exactly_hold_max_s() -> None:
    """hold_max_s = 0.15 s is 21 periods: the sample's period and 20 more get the correction."""
    k, c = 2.0, 0.1
    rate = GyroEncoderFusion(KIN, 0.01, 0.03, DT, gyro_range_rad_s=10.0)
    est = ComplementaryHeading(rate, k, DT)
    est.reset(0.0)
    headings = [est.update(SensorSample(STILL, 0.0, c))]
    for _ in range(30):
        headings.append(est.update(SensorSample(STILL, 0.0, None)))
    step = DT * k * c
    assert headings[19] == pytest.approx(20 * step, rel=1e-12)
    assert headings[20] == pytest.approx(21 * step, rel=1e-12)
    assert headings[30] == pytest.approx(21 * step, rel=1e-12)


def test_complementary_hold_shorter_than_a_period_corrects_only_on_the_sample() -> None:
    k, c = 2.0, 0.1
    rate = GyroEncoderFusion(KIN, 0.01, 0.03, DT, gyro_range_rad_s=10.0)
    est = ComplementaryHeading(rate, k, DT, hold_max_s=0.0)
    est.reset(0.0)
    first = est.update(SensorSample(STILL, 0.0, c))
    assert first == pytest.approx(DT * k * c, rel=1e-12)
    for _ in range(5):
        est.update(SensorSample(STILL, 0.0, None))
    assert est.heading_rad == first


# ------------------------------------------------------------------ Kalman filter


def test_kalman_reacquires_after_exactly_compass_reacquire_count_gated_readings() -> None:
    """40 readings far off are gated; the 41st restarts the heading from the compass.
    The count starts at 0 after a reset, after a re-acquisition and after an accepted
    reading, and each re-acquisition is counted once."""
    cfg = EstimatorConfig()
    n = cfg.compass_reacquire_count
    est = KalmanHeading(KIN, cfg, DT)
    assert est.reacquisitions == 0

    def far_off_run(target: float, expected_reacquisitions: int) -> None:
        start = est.heading_rad
        gated = est.gated_compass
        for _ in range(n):
            est.update(SensorSample(STILL, 0.0, target))
        assert est.gated_compass == gated + n
        assert est.reacquisitions == expected_reacquisitions - 1
        assert est.heading_rad == pytest.approx(start, abs=1e-6)
        est.update(SensorSample(STILL, 0.0, target))
        assert est.gated_compass == gated + n
        assert est.reacquisitions == expected_reacquisitions
        assert est.heading_rad == pytest.approx(target, abs=1e-12)

    far_off_run(1.5, 1)   # after the reset
    far_off_run(0.0, 2)   # straight after a re-acquisition
    est.update(SensorSample(STILL, 0.0, 0.0))  # accepted: the run of rejections ends
    assert est.gated_compass == 2 * n
    far_off_run(1.5, 3)


def test_kalman_compass_is_used_up_to_the_current_limit_and_each_gated_one_counts() -> None:
    cfg = EstimatorConfig()
    est = KalmanHeading(KIN, cfg, DT)
    est.observe_motor_current(cfg.compass_current_limit_a)  # at the limit: still used
    est.update(SensorSample(STILL, 0.0, 0.0))
    assert est.gated_compass == 0
    est.observe_motor_current(cfg.compass_current_limit_a + 1.0)
    est.update(SensorSample(STILL, 0.0, 0.0))
    est.update(SensorSample(STILL, 0.0, 0.0))
    assert est.gated_compass == 2


def test_kalman_first_compass_reading_has_one_readings_variance_at_zero_current() -> None:
    """The first reading stands alone (n = 1: R = R₁) and, before any current is
    reported, R₁ has no current term: θ = θ⁻ + P00⁻/(P00⁻ + R₁)·ν."""
    cfg = EstimatorConfig()
    est = KalmanHeading(KIN, cfg, DT)
    for _ in range(280):  # 2 s on the gyro alone: P00 grows through the bias prior
        est.update(SensorSample(None, 0.0, None))
    predicted = copy.deepcopy(est)
    predicted.update(SensorSample(None, 0.0, None))
    r_one = cfg.compass_noise_rad ** 2 + cfg.compass_deviation_noise_rad ** 2
    c = 0.02
    gain = predicted.p00 / (predicted.p00 + r_one)
    assert 0.2 < gain < 0.5  # the reading matters
    est.update(SensorSample(None, 0.0, c))
    expected = predicted.heading_rad + gain * (c - predicted.heading_rad)
    assert est.heading_rad == pytest.approx(expected, rel=1e-9)


def test_kalman_gyro_scale_noise_grows_with_its_correlation_time() -> None:
    """Q00 = (σ_g·dt)² + s_g²·ω²·dt·τ_g, checked with τ_g = 2 s on the first prediction."""
    cfg = EstimatorConfig(gyro_scale_correlation_s=2.0)
    est = KalmanHeading(KIN, cfg, DT)
    est.update(SensorSample(None, 1.0, None))
    expected = (DT * DT * cfg.gyro_bias_initial_rad_s ** 2 + (cfg.gyro_noise_rad_s * DT) ** 2
                + cfg.gyro_scale_uncertainty ** 2 * DT * 2.0 * 1.0 ** 2)
    assert est.p00 == pytest.approx(expected, rel=1e-12)


def test_kalman_heading_variance_without_gyro() -> None:
    """Encoders as input: P00 += (σ_enc·dt)² per period; nothing usable: 4·(σ_enc·dt)²."""
    cfg = EstimatorConfig()
    est = KalmanHeading(KIN, cfg, DT)
    q = (cfg.encoder_rate_noise_rad_s * DT) ** 2
    for _ in range(10):
        est.update(SensorSample(_wheels_for_rate(0.5), None, None))
    assert est.p00 == pytest.approx(10 * q, rel=1e-12)
    assert est.p01 == 0.0
    assert est.heading_rad == pytest.approx(10 * DT * 0.5, rel=1e-12)
    for _ in range(10):
        est.update(NOTHING_READ)
    assert est.p00 == pytest.approx(50 * q, rel=1e-12)
    assert est.heading_rad == pytest.approx(20 * DT * 0.5, rel=1e-12)


def test_kalman_slip_gate_edge() -> None:
    """At rest the gate is slip_gate + 3·√(P11⁻ + σ_q² + σ_g²): an innovation equal to
    it is used, the next float above it is slip."""
    cfg = EstimatorConfig()
    est = KalmanHeading(KIN, cfg, DT)
    predicted = copy.deepcopy(est)
    predicted.update(SensorSample(None, 0.0, None))
    gate = cfg.slip_gate_rad_s + 0.0 + 3.0 * math.sqrt(
        predicted.p11 + (cfg.encoder_quantisation_noise_rad_s ** 2 + cfg.gyro_noise_rad_s ** 2))
    on_edge = copy.deepcopy(est)
    on_edge.update(SensorSample(STILL, gate, None))
    assert on_edge.gated_encoder == 0
    assert on_edge.bias_rad_s > 0.0  # the reading moved the bias estimate
    beyond = copy.deepcopy(est)
    beyond.update(SensorSample(STILL, math.nextafter(gate, math.inf), None))
    assert beyond.gated_encoder == 1
    assert beyond.bias_rad_s == 0.0


def test_kalman_compass_gate_edge() -> None:
    """|ν| equal to gate·√(P00⁻ + R₁) is used. The gate σ is nudged (within 1e-12 of 4)
    to a value for which that threshold is exactly an innovation the filter can form."""
    cfg = EstimatorConfig()
    predicted = KalmanHeading(KIN, cfg, DT)
    predicted.update(SensorSample(None, 0.0, None))
    assert predicted.heading_rad == 0.0
    r_one = (cfg.compass_noise_rad ** 2 + cfg.compass_deviation_noise_rad ** 2
             + (cfg.compass_current_sensitivity_rad_per_a * 0.0) ** 2)
    root = math.sqrt(predicted.p00 + r_one)
    sigma = cfg.compass_gate_sigma
    while wrap(sigma * root) != sigma * root:
        sigma = math.nextafter(sigma, math.inf)
    assert sigma == pytest.approx(cfg.compass_gate_sigma, abs=1e-12)
    threshold = sigma * root
    edge_cfg = dataclasses.replace(cfg, compass_gate_sigma=sigma)
    on_edge = KalmanHeading(KIN, edge_cfg, DT)
    on_edge.update(SensorSample(None, 0.0, threshold))
    assert on_edge.gated_compass == 0
    assert on_edge.heading_rad > 0.0
    beyond = KalmanHeading(KIN, edge_cfg, DT)
    beyond.update(SensorSample(None, 0.0, threshold * (1.0 + 1e-9)))
    assert beyond.gated_compass == 1


# ------------------------------------------------------------------ compass, kinematics


def test_no_deviation_coefficients_mean_no_deviation() -> None:
    assert deviation_rad(0.3, ()) == 0.0


@pytest.mark.parametrize("distance", [0.0, -0.08, math.inf, math.nan])
def test_wheel_distances_must_be_finite_and_positive(distance: float) -> None:
    with pytest.raises(ValueError, match="wheel_distances_m"):
        OmniKinematics((60.0, 135.0, 225.0, 300.0), distance)


# ------------------------------------------------------------------ PID


def _pid(**kw) -> PID:
    args = {"kp": 1.0, "ki": 1.0, "kd": 0.0, "dt_s": 0.1, "output_limit": 1.0,
            "integral_limit": 5.0}
    args.update(kw)
    return PID(**args)


def test_pid_integral_band_must_be_positive() -> None:
    with pytest.raises(ValueError, match="integral_band"):
        _pid(integral_band=0.0)


def test_pid_first_step_has_no_derivative_and_reset_seeds_the_measurement() -> None:
    pid = _pid(kd=1.0, output_limit=100.0)
    assert pid.step(0.5, 3.0) == pytest.approx(0.5 + 0.1 * 0.5, abs=1e-15)
    assert pid.derivative == 0.0
    pid.reset(0.0)
    assert (pid.integral, pid.derivative) == (0.0, 0.0)
    pid.step(0.0, 0.1)  # the measurement moved 0.1 in one period since the seed
    assert pid.derivative == pytest.approx(1.0, rel=1e-12)


def test_pid_derivative_low_pass_accumulates() -> None:
    """ḋ[k] = ḋ[k-1] + α·(raw − ḋ[k-1]), α = dt/(τ + dt) = 0.5 for τ = dt."""
    pid = _pid(kd=1.0, derivative_tau_s=0.1, output_limit=100.0)
    pid.reset(0.0)
    pid.step(0.0, 0.1)  # raw 1.0
    assert pid.derivative == pytest.approx(0.5, rel=1e-12)
    pid.step(0.0, 0.2)  # raw 1.0 again
    assert pid.derivative == pytest.approx(0.75, rel=1e-12)


def _integral_after(pid: PID, error: float, measurement: float = 0.0,
                    integral: float = 0.0, derivative: float = 0.0) -> float:
    pid.reset(measurement)
    pid.integral, pid.derivative = integral, derivative
    pid.step(error, measurement)
    return pid.integral


def test_pid_conditional_integration_cases() -> None:
    """The integral advances unless the output is saturated and the error drives it
    further in (u = kp·e + I − kd·ḋ against ±limit), and only while |e| < band."""
    dt = 0.1
    # exactly at the limit is not saturated: integrates
    assert _integral_after(_pid(), 1.0) == pytest.approx(dt * 1.0, rel=1e-12)
    # saturated high by P alone, error > 0 (also 0 < e < 1): holds
    assert _integral_after(_pid(kp=2.0), 0.8) == 0.0
    # the derivative term pulls u back inside: integrates
    pid = _pid(kd=1.0)
    pid.reset(0.0)
    pid.step(0.0, 0.1)  # ḋ = 1 from a rising measurement
    pid.step(1.5, 0.2)  # u = 1.5 − 1 = 0.5 < 1
    assert pid.integral == pytest.approx(dt * 1.5, rel=1e-12)
    # a falling measurement pushes u out: holds (u = 0.5 + 1 > 1)
    pid = _pid(kd=1.0)
    pid.reset(0.0)
    pid.step(0.0, -0.1)
    pid.step(0.5, -0.2)
    assert pid.integral == 0.0
    # a positive integral already saturates u: holds
    assert _integral_after(_pid(), 0.8, integral=0.3) == 0.3
    # saturated low, error < 0: holds; exactly at −limit: integrates
    assert _integral_after(_pid(), -2.0) == 0.0
    assert _integral_after(_pid(), -1.0) == pytest.approx(-dt * 1.0, rel=1e-12)
    # not saturated, small negative error: integrates
    assert _integral_after(_pid(), -0.5) == pytest.approx(-dt * 0.5, rel=1e-12)
    # saturated low by the integral, error > 0 drives out of saturation: integrates
    assert _integral_after(_pid(), 0.5, integral=-2.0) == pytest.approx(-2.0 + dt * 0.5,
                                                                         rel=1e-12)
    # integral separation: |e| equal to the band does not integrate
    assert _integral_after(_pid(integral_band=0.1), 0.1) == 0.0
    assert _integral_after(_pid(integral_band=0.1), 0.09) == pytest.approx(dt * 0.09,
                                                                           rel=1e-12)


# ------------------------------------------------------------------ heading controller

PARAMS = RobotParams()
KV = PARAMS.volts_per_mps  # back-EMF, V per m/s
WINDOW_V = PARAMS.motor_current_limit_a * PARAMS.motor_resistance_ohm  # 8 V
VMAX = PARAMS.supply_voltage_v
GAINS = ControllerGains()
KI_DT = GAINS.wheel_ki_v_per_m * DT


def _controller(gains: ControllerGains | None = None, **params) -> HeadingController:
    return HeadingController("fusion", RobotParams(**params), EstimatorConfig(), dt_s=DT,
                             gains=gains)


def test_controller_keeps_its_configuration() -> None:
    cfg = EstimatorConfig()
    gains = ControllerGains(heading_kp_per_s=4.0, wheel_kp_v_per_mps=3.0)
    ctrl = HeadingController("kalman", PARAMS, cfg, dt_s=DT, gains=gains)
    assert (ctrl.mode, ctrl.config, ctrl.gains) == ("kalman", cfg, gains)
    pid = ctrl.heading_pid
    assert (pid.kp, pid.integral_limit, pid.integral_band) == (
        4.0, gains.heading_integral_limit_rad_s, gains.heading_integral_band_rad)
    assert pid._alpha == pytest.approx(DT / (gains.heading_derivative_tau_s + DT), rel=1e-12)
    # the wheel loop uses the given proportional gain: 3 V per m/s of error
    volts = ctrl._wheel_loops((0.0,) * 4, (0.1, 0.0, 0.0, 0.0))
    assert volts[0] == pytest.approx(-3.0 * 0.1, rel=1e-12)


def test_controller_state_after_reset_is_at_rest() -> None:
    ctrl = _controller()
    for _ in range(20):
        ctrl.step(SensorSample(_wheels_for_rate(1.0), 1.0, None),
                  MotionCommand(1.0, 0.5, 2.0))
    ctrl.reset(0.25)
    assert ctrl.command == MotionCommand(0.0, 0.0, 0.25)
    assert (ctrl.heading_error_rad, ctrl.motor_current_a) == (0.0, 0.0)
    assert ctrl.last_output == WheelCommand((0.0,) * 4, (0.0,) * 4)
    assert ctrl._wheel_integral_v == [0.0] * 4
    # standing still at the held heading: nothing moves, no voltage
    out = ctrl.step(SensorSample(STILL, 0.0, None))
    assert (ctrl.vx_ref_mps, ctrl.vy_ref_mps, ctrl.omega_ref_rad_s) == (0.0, 0.0, 0.0)
    assert out == WheelCommand((0.0,) * 4, (0.0,) * 4)


def test_heading_pid_is_seeded_with_the_reset_heading() -> None:
    ctrl = _controller()
    ctrl.reset(0.0)
    ctrl.step(SensorSample(None, 1.0, None))  # turning at 1 rad/s from the reset heading
    alpha = DT / (GAINS.heading_derivative_tau_s + DT)
    rate = ctrl.heading_unwrapped_rad / DT
    assert rate == pytest.approx(1.0, rel=1e-12)
    assert ctrl.heading_pid.derivative == pytest.approx(alpha * rate, rel=1e-12)
    assert ctrl.heading_error_rad == pytest.approx(-ctrl.heading_rad, rel=1e-12)


def test_translation_slew_limit_is_on_the_norm_and_reaches_the_command() -> None:
    ctrl = _controller()
    dv = PARAMS.max_accel_mps2 * DT
    ctrl.step(SensorSample(STILL, 0.0, None), MotionCommand(0.6, 0.8, 0.0))
    assert (ctrl.vx_ref_mps, ctrl.vy_ref_mps) == pytest.approx((0.6 * dv, 0.8 * dv), rel=1e-12)
    ctrl.step(SensorSample(STILL, 0.0, None))
    assert (ctrl.vx_ref_mps, ctrl.vy_ref_mps) == pytest.approx((1.2 * dv, 1.6 * dv), rel=1e-12)
    small = _controller()
    for _ in range(3):  # a command within one period's slew is reached and held
        small.step(SensorSample(STILL, 0.0, None), MotionCommand(0.01, -0.01, 0.0))
    assert (small.vx_ref_mps, small.vy_ref_mps) == pytest.approx((0.01, -0.01), rel=1e-12)


def test_yaw_rate_command_slew_limit() -> None:
    ctrl = _controller()
    ctrl.step(SensorSample(STILL, 0.0, None), MotionCommand(0.0, 0.0, 1.0))
    assert ctrl.omega_ref_rad_s == pytest.approx(PARAMS.max_yaw_accel_rad_s2 * DT, rel=1e-12)


def test_wheel_setpoints_are_scaled_together_to_the_wheel_speed_limit() -> None:
    ctrl = _controller(max_wheel_speed_mps=0.5, max_accel_mps2=1000.0)
    out = ctrl.step(SensorSample(STILL, 0.0, None), MotionCommand(0.8, 0.0, 0.0))
    raw = KIN.wheel_speeds(0.8, 0.0, ctrl.omega_ref_rad_s)
    peak = max(abs(s) for s in raw)
    assert 0.5 < peak < 1.0
    assert out.speeds_mps == pytest.approx([s * 0.5 / peak for s in raw], rel=1e-12)


def test_step_feeds_the_measured_wheel_speeds_to_the_wheel_loops() -> None:
    ctrl = _controller()
    measured = KIN.wheel_speeds(0.05, 0.0, 0.0)  # a push sideways: no yaw
    out = ctrl.step(SensorSample(measured, 0.0, None))
    assert out.speeds_mps == pytest.approx((0.0,) * 4, abs=1e-12)
    assert out.voltages_v == pytest.approx([-GAINS.wheel_kp_v_per_mps * m for m in measured],
                                           rel=1e-9)


def _expected_wheel(sp: float, m: float | None, integral: float,
                    gains: ControllerGains = GAINS) -> tuple[float, float]:
    """(V, new integral) of one wheel from the class docstring's formula."""
    speed, err = (sp, 0.0) if m is None else (m, sp - m)
    u = gains.wheel_feedforward * KV * sp + gains.wheel_kp_v_per_mps * err + integral
    emf = KV * speed
    lo, hi = max(emf - WINDOW_V, -VMAX), min(emf + WINDOW_V, VMAX)
    if lo > hi:
        lo = hi = VMAX if emf > 0 else -VMAX
    if u > hi:
        return hi, integral + (gains.wheel_ki_v_per_m * DT * err if err < 0 else 0.0)
    if u < lo:
        return lo, integral + (gains.wheel_ki_v_per_m * DT * err if err > 0 else 0.0)
    return u, integral + gains.wheel_ki_v_per_m * DT * err


def test_wheel_loop_voltages_integrals_and_current_inside_the_window() -> None:
    ctrl = _controller()
    sp, m = (1.0, -1.0, 0.5, 0.0), (0.9, -1.05, 0.5, 0.1)
    integral = [0.0] * 4
    for _ in range(3):
        volts = ctrl._wheel_loops(sp, m)
        expected = [_expected_wheel(s, w, i) for s, w, i in zip(sp, m, integral, strict=True)]
        assert volts == pytest.approx([v for v, _ in expected], rel=1e-12)
        integral = [i for _, i in expected]
        assert ctrl._wheel_integral_v == pytest.approx(integral, rel=1e-12)
        current = sum(abs(v - KV * w) for v, w in zip(volts, m, strict=True))
        assert ctrl.motor_current_a == pytest.approx(current / PARAMS.motor_resistance_ohm,
                                                     rel=1e-12)
    # without a usable reading: feedforward only, no current beyond the back-EMF's
    volts = ctrl._wheel_loops(sp, None)
    assert volts == pytest.approx([KV * s + i for s, i in zip(sp, integral, strict=True)],
                                  rel=1e-12)
    assert ctrl._wheel_integral_v == pytest.approx(integral, rel=1e-12)


@pytest.mark.parametrize(("sp", "m", "integral"), [
    (4.0, 0.0, 0.0),     # current window, high side: 8 V, no integration (e > 0)
    (-4.0, 0.0, 0.0),    # current window, low side
    (1.0, 1.2, 14.0),    # clamped high by the integral, e < 0: integrates
    (1.0, 0.5, 12.0),    # clamped high, 0 < e < 1: holds
    (-1.0, -1.2, -14.0),  # clamped low by the integral, 0 < e < 1: integrates
    (-1.0, -0.5, -12.0),  # clamped low, e < 0: holds
    (-4.0, -3.0, 0.0),   # supply clamp on the low side (emf − 8 V < −14.8 V)
    (-3.0, -3.0, 0.0),   # inside the supply-clamped window
    (3.0, 3.0, 0.0),     # inside, the high bound at the supply
    (4.0, 9.0, 0.0),     # back-EMF beyond the supply: at +supply
    (-4.0, -9.0, 0.0),   # ... at −supply
])
def test_wheel_loop_clamps(sp: float, m: float, integral: float) -> None:
    ctrl = _controller()
    ctrl._wheel_integral_v[0] = integral
    volts = ctrl._wheel_loops((sp, 0.0, 0.0, 0.0), (m, 0.0, 0.0, 0.0))
    v, i = _expected_wheel(sp, m, integral)
    assert volts[0] == pytest.approx(v, rel=1e-12)
    assert ctrl._wheel_integral_v[0] == pytest.approx(i, rel=1e-12, abs=1e-15)
    assert ctrl.motor_current_a == pytest.approx(abs(v - KV * m) / PARAMS.motor_resistance_ohm,
                                                 rel=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_wheel_integral_is_bounded_by_the_supply(sign: float) -> None:
    gains = ControllerGains(wheel_kp_v_per_mps=0.0, wheel_ki_v_per_m=600.0,
                            wheel_feedforward=0.0)
    ctrl = _controller(gains)
    ki_dt = 600.0 * DT
    history = []
    for _ in range(5):
        ctrl._wheel_loops((sign * 4.0, 0.0, 0.0, 0.0), (sign * 3.0, 0.0, 0.0, 0.0))
        history.append(ctrl._wheel_integral_v[0])
    expected = [sign * min(VMAX, k * ki_dt) for k in range(1, 6)]
    assert history == pytest.approx(expected, rel=1e-12)
    assert history[-1] == sign * VMAX


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_wheel_voltage_exactly_on_the_current_window_still_integrates(side: float) -> None:
    """With feedforward and P off the voltage is the integral alone; an integral exactly
    on the window's edge (emf ± I_max·R) is inside it, so the error still integrates."""
    gains = ControllerGains(wheel_kp_v_per_mps=0.0, wheel_feedforward=0.0)
    ctrl = _controller(gains)
    m = side * 1.0
    edge = KV * m + side * WINDOW_V
    ctrl._wheel_integral_v[0] = edge
    sp = m + side * 0.5                      # the error pushes further out
    volts = ctrl._wheel_loops((sp, 0.0, 0.0, 0.0), (m, 0.0, 0.0, 0.0))
    assert volts[0] == edge
    assert ctrl._wheel_integral_v[0] == pytest.approx(edge + KI_DT * side * 0.5, rel=1e-12)
