import math
import random
import statistics

import pytest

from robot_ctrl import EstimatorConfig, OmniKinematics, RobotParams, SensorSample, make_estimator
from robot_ctrl.estimators import (
    ComplementaryHeading,
    EncoderOdometry,
    GyroEncoderFusion,
    inverse_variance_weights,
)

DT = 1.0 / 140.0
KIN = OmniKinematics.from_params(RobotParams())


def _wheels_for_rate(omega):
    return KIN.wheel_speeds(0.0, 0.0, omega)


def test_weights_eq3_by_hand():
    # σ = 1 and 2: 1/σ² = 1 and 1/4, λ = 2/1.25 = 1.6, w = 1.6/2 = 0.8 and 1.6/8 = 0.2.
    w1, w2 = inverse_variance_weights((1.0, 2.0))
    assert (w1, w2) == pytest.approx((0.8, 0.2), abs=1e-12)
    assert sum(inverse_variance_weights((0.3, 0.7, 1.1))) == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(ValueError, match="sigmas"):
        inverse_variance_weights((1.0, 0.0))


def test_weighted_rate_variance_monte_carlo():
    sg, se = 0.01, 0.02
    fusion = GyroEncoderFusion(KIN, sg, se, DT, gyro_range_rad_s=10.0)
    rng = random.Random(7)
    true = 0.5
    out = []
    for _ in range(40000):
        g = true + rng.gauss(0, sg)
        e = true + rng.gauss(0, se)
        out.append(fusion.update(SensorSample(_wheels_for_rate(e), g, None)))
    var = statistics.pvariance(out)
    expected = 1.0 / (1 / sg**2 + 1 / se**2)
    assert var == pytest.approx(expected, rel=0.05)
    assert var < sg**2 and var < se**2
    assert statistics.fmean(out) == pytest.approx(true, abs=1e-3)


def test_fusion_falls_back_to_the_usable_sensor():
    fusion = GyroEncoderFusion(KIN, 0.01, 0.02, DT, gyro_range_rad_s=5.0)
    assert fusion.update(SensorSample(None, 0.3, None)) == pytest.approx(0.3)
    assert fusion.update(SensorSample(_wheels_for_rate(0.2), None, None)) == pytest.approx(0.2)
    # Saturated gyro (≥ 99 % of range) is not trusted.
    assert fusion.update(SensorSample(_wheels_for_rate(0.4), 4.99, None)) == pytest.approx(0.4)
    assert fusion.update(SensorSample(None, float("nan"), None)) == pytest.approx(0.4)
    d = fusion.diagnostics
    assert (d.rejected_gyro, d.rejected_encoder) == (3, 2)


def test_encoder_odometry_integrates_eq2():
    est = EncoderOdometry(KIN, DT)
    est.reset(0.0)
    for _ in range(140):
        est.update(SensorSample(_wheels_for_rate(1.0), None, None))
    assert est.heading_rad == pytest.approx(1.0, abs=1e-12)


def _complementary(gain=1.0):
    rate = GyroEncoderFusion(KIN, 0.01, 0.03, DT, gyro_range_rad_s=10.0)
    est = ComplementaryHeading(rate, gain, DT)
    est.reset(0.0)
    return est


def test_zero_order_hold_at_140_over_20_hz():
    k = 2.0
    est = _complementary(k)
    compass = 0.1
    theta = 0.0
    for step in range(21):
        if step % 7 == 0:
            held = compass - theta  # error computed only when the sample arrives
        new = est.update(SensorSample((0.0,) * 4, 0.0, compass if step % 7 == 0 else None))
        # θ[k] = θ[k-1] + dt·K·e_held, e_held constant for 7 steps.
        assert new == pytest.approx(theta + DT * k * held, abs=1e-15)
        theta = new


def test_held_error_expires_when_compass_stops():
    est = _complementary(1.0)
    est.update(SensorSample((0.0,) * 4, 0.0, 0.5))
    for _ in range(200):
        est.update(SensorSample((0.0,) * 4, 0.0, None))
    frozen = est.heading_rad
    for _ in range(100):
        est.update(SensorSample((0.0,) * 4, 0.0, None))
    assert est.heading_rad == frozen
    assert frozen < 0.5 * 0.15 * 1.0 + 1e-9  # at most hold_max_s of correction


def _gain_at(freq_hz, k):
    """Amplitude ratio θ̂/θmag for a sinusoidal compass input and zero rate."""
    est = _complementary(k)
    amp = 0.05
    n = round(12 / freq_hz / DT)
    start = n // 3  # skip the transient
    s_sum = c_sum = 0.0
    count = 0
    for step in range(n):
        t = step * DT
        compass = amp * math.sin(2 * math.pi * freq_hz * t) if step % 7 == 0 else None
        theta = est.update(SensorSample((0.0,) * 4, 0.0, compass))
        if step >= start:
            s_sum += theta * math.sin(2 * math.pi * freq_hz * t)
            c_sum += theta * math.cos(2 * math.pi * freq_hz * t)
            count += 1
    return 2.0 * math.hypot(s_sum, c_sum) / count / amp


def test_complementary_minus_3db_at_k_over_2pi():
    k = 1.0
    fr = k / (2 * math.pi)
    freqs = [fr * f for f in (0.6, 0.8, 0.9, 1.0, 1.1, 1.25, 1.6)]
    gains = [_gain_at(f, k) for f in freqs]
    target = 1 / math.sqrt(2)
    crossing = None
    for (f0, g0), (f1, g1) in zip(zip(freqs, gains, strict=True),
                                  zip(freqs[1:], gains[1:], strict=True), strict=False):
        if g0 >= target > g1:
            a = (g0 - target) / (g0 - g1)
            crossing = math.exp(math.log(f0) + a * (math.log(f1) - math.log(f0)))
    assert crossing is not None
    assert crossing == pytest.approx(fr, rel=0.05)


def test_complementary_tracks_a_turn_with_biased_gyro():
    # Gyro bias b leaves a steady offset b/K; the compass keeps it bounded.
    est = make_estimator("fusion", RobotParams(), EstimatorConfig(), dt_s=DT)
    bias = math.radians(0.5)
    true = 0.0
    for step in range(140 * 60):
        true += 0.2 * DT
        compass = math.atan2(math.sin(true), math.cos(true)) if step % 7 == 0 else None
        # encoder sees the true rate here: only the gyro is biased
        est.update(SensorSample(_wheels_for_rate(0.2), 0.2 + bias, compass))
    cfg = EstimatorConfig()
    w_g = inverse_variance_weights((cfg.gyro_noise_rad_s, cfg.encoder_rate_noise_rad_s))[0]
    expected_offset = w_g * bias / cfg.complementary_gain_per_s
    err = math.atan2(math.sin(est.heading_rad - true), math.cos(est.heading_rad - true))
    assert err == pytest.approx(expected_offset, rel=0.1)


def test_headings_crossing_pi_never_jump():
    est = make_estimator("fusion", RobotParams(), EstimatorConfig(), dt_s=DT)
    est.reset(math.radians(170.0))
    prev = est.heading_rad
    for _ in range(140 * 3):
        theta = est.update(SensorSample(_wheels_for_rate(0.5), 0.5, None))
        step = math.atan2(math.sin(theta - prev), math.cos(theta - prev))
        assert abs(step) < 0.5 * DT * 1.01
        assert -math.pi <= theta < math.pi
        prev = theta


def test_cutoff_documented():
    assert EstimatorConfig(complementary_gain_per_s=2 * math.pi).cutoff_hz == pytest.approx(1.0)


@pytest.mark.parametrize("mode", ["fusion", "kalman"])
@pytest.mark.parametrize("truth_deg", [179.0, 179.9, -179.9, -179.0])
def test_compass_readings_across_pi_pull_the_short_way(mode, truth_deg):
    """A robot standing at ±180° reads compass samples on both sides of the wrap
    (noise of ±0.5° around the truth): the compass error must be wrapped
    (wrap(θmag − θ̂)), or a sample on the far side pulls the estimate 360° the
    wrong way (an unwrapped error kept fusion 180° off for seconds).

    Measured: max |estimate − truth| 0.12° for fusion (it averages the ±0.5°
    readings), 0.00° for kalman (at rest with a still gyro it keeps the reset
    heading); bound 1°. With the error unwrapped, fusion at ±179.9° fails.
    """
    est = make_estimator(mode, RobotParams(), EstimatorConfig(), dt_s=DT)
    truth = math.radians(truth_deg)
    est.reset(truth)
    rng = random.Random(11)
    worst = 0.0
    for k in range(140 * 10):
        compass = None
        if k % 7 == 0:  # 20 Hz
            reading = truth + math.radians(rng.uniform(-0.5, 0.5))
            compass = math.atan2(math.sin(reading), math.cos(reading))
        theta = est.update(SensorSample(_wheels_for_rate(0.0), 0.0, compass))
        assert -math.pi <= theta < math.pi
        worst = max(worst, abs(math.atan2(math.sin(theta - truth), math.cos(theta - truth))))
    assert math.degrees(worst) < 1.0


def test_turning_through_pi_with_the_compass_on_stays_on_the_truth():
    """Turn at 0.5 rad/s through ±π for 12 s with a perfect compass at 20 Hz: the
    estimate follows the truth across the wrap (measured max 3e-12°; bound 0.2°)."""
    est = make_estimator("fusion", RobotParams(), EstimatorConfig(), dt_s=DT)
    truth = math.radians(150.0)
    est.reset(truth)
    worst = 0.0
    for k in range(140 * 12):
        truth += 0.5 * DT
        wrapped = math.atan2(math.sin(truth), math.cos(truth))
        compass = wrapped if k % 7 == 0 else None
        theta = est.update(SensorSample(_wheels_for_rate(0.5), 0.5, compass))
        worst = max(worst, abs(math.atan2(math.sin(theta - wrapped), math.cos(theta - wrapped))))
    assert math.degrees(worst) < 0.2
