import numpy as np
import pytest

from experiments.compass_cal import fit_deviation, swing_compass
from experiments.straight import run_straight_trial
from robot_ctrl import ControllerConfig, EstimatorConfig


def test_fit_recovers_known_harmonics():
    rng = np.random.default_rng(0)
    truth = rng.uniform(-np.pi, np.pi, 400)
    coeffs = np.array([0.01, 0.03, -0.02, 0.006, -0.004])
    c = truth.copy()
    for _ in range(20):  # readings c = θ + dev(c), solved by fixed point
        c = truth + coeffs @ np.vstack([np.ones_like(c), np.cos(c), np.sin(c), np.cos(2 * c),
                                        np.sin(2 * c)])
    cal = fit_deviation(c + rng.normal(0, 0.002, c.shape), truth)
    assert np.allclose(cal.coeffs, coeffs, atol=5e-4)
    assert cal.residual_rms_deg < 0.2 < cal.raw_rms_deg
    with pytest.raises(ValueError, match="20"):
        fit_deviation(c[:5], truth[:5])


def test_swinging_the_compass_against_the_camera_straightens_the_run():
    cal = swing_compass(seed=1)
    assert cal.samples > 250 and cal.residual_rms_deg < 0.5 * cal.raw_rms_deg  # 20 Hz, ≈ 14 s
    cfg = ControllerConfig(estimator=EstimatorConfig(compass_deviation=cal.coeffs))
    raw = run_straight_trial("fusion", 1, 20.0, vision=False)
    calibrated = run_straight_trial("fusion", 1, 20.0, vision=False, config=cfg)
    assert calibrated.truth_max_abs_heading_error_deg < 0.5 * raw.truth_max_abs_heading_error_deg
    assert calibrated.truth_max_lateral_m < 0.5 * raw.truth_max_lateral_m
