import math

import pytest

from robot_ctrl import EstimatorConfig, RobotParams, SensorSample, make_estimator
from robot_ctrl.compass import corrected_rad, deviation_rad


def test_deviation_harmonics_by_hand():
    coeffs = (0.01, 0.02, -0.03, 0.004, 0.005)
    c = 0.7
    expected = 0.01 + 0.02 * math.cos(c) - 0.03 * math.sin(c) + 0.004 * math.cos(1.4) \
        + 0.005 * math.sin(1.4)
    assert deviation_rad(c, coeffs) == pytest.approx(expected, abs=1e-15)
    assert corrected_rad(c, coeffs) == pytest.approx(c - expected, abs=1e-15)
    assert corrected_rad(c, ()) == c


def test_estimators_use_the_corrected_compass():
    dev = (0.0, 0.03, 0.0, 0.0, 0.0)  # 1.7° once-per-turn deviation
    for mode in ("fusion", "kalman"):
        est = make_estimator(mode, RobotParams(), EstimatorConfig(compass_deviation=dev), 1 / 140)
        truth = 0.0
        reading = truth + deviation_rad(truth, dev)  # what the distorted compass says
        for k in range(140 * 30):
            est.update(SensorSample((0.0,) * 4, 0.0, reading if k % 7 == 0 else None))
        assert abs(est.heading_rad - truth) < math.radians(0.05), mode


def test_bad_deviation_coefficients():
    with pytest.raises(ValueError, match="compass_deviation"):
        EstimatorConfig(compass_deviation=(0.1, 0.2))
    with pytest.raises(ValueError, match="compass_deviation"):
        EstimatorConfig(compass_deviation=(0.0, 0.0, float("nan"), 0.0, 0.0))
