"""Tests for sim2d.sensors.compass: deviation curve, quantisation, disturbance, noise."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim2d.sensors import CompassModel, CompassParams

STEP_RAD = math.radians(0.1)
HEADINGS = np.linspace(-math.pi, math.pi, 3600, endpoint=False)


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _harmonic_amplitudes_rad(curve: np.ndarray) -> np.ndarray:
    """Amplitudes of the 0th..3rd harmonics of a curve sampled on HEADINGS (rad)."""
    spectrum = np.fft.rfft(curve) / curve.size
    amplitudes = 2.0 * np.abs(spectrum[:4])
    amplitudes[0] /= 2.0
    return amplitudes


def test_deviation_curve_amplitude_is_as_configured() -> None:
    model = CompassModel(CompassParams(), 100, np.random.default_rng(0))
    peaks = np.array([np.abs(model.deviation_curve(i, HEADINGS)).max() for i in range(100)])
    np.testing.assert_allclose(np.degrees(peaks), 2.0, rtol=0.10)
    curve = model.deviation_curve(3, HEADINGS)
    assert abs(np.degrees(curve.mean())) < 0.05
    amplitude_3 = dataclasses.replace(CompassParams(), deviation_amplitude_deg=3.0)
    model_3 = CompassModel(amplitude_3, 20, np.random.default_rng(1))
    peaks_3 = [np.abs(model_3.deviation_curve(i, HEADINGS)).max() for i in range(20)]
    np.testing.assert_allclose(np.degrees(peaks_3), 3.0, rtol=0.10)


def test_hard_iron_is_once_per_turn_and_soft_iron_twice() -> None:
    amplitude = math.radians(2.0)
    hard = CompassModel(
        dataclasses.replace(CompassParams(), hard_iron_fraction=1.0), 10, np.random.default_rng(2)
    )
    for i in range(10):
        harmonics = _harmonic_amplitudes_rad(hard.deviation_curve(i, HEADINGS))
        assert harmonics[1] == pytest.approx(amplitude, rel=0.02)
        assert harmonics[2] < 0.05 * amplitude
    # Peak deviation of a hard-iron offset h is asin(|h| / B).
    ratio = np.linalg.norm(hard.hard_iron_ut, axis=1) / 30.0
    np.testing.assert_allclose(np.arcsin(ratio), amplitude, rtol=1e-3)
    np.testing.assert_allclose(hard.soft_iron, np.broadcast_to(np.eye(2), (10, 2, 2)))

    soft = CompassModel(
        dataclasses.replace(CompassParams(), hard_iron_fraction=0.0), 10, np.random.default_rng(3)
    )
    np.testing.assert_array_equal(soft.hard_iron_ut, 0.0)
    for i in range(10):
        harmonics = _harmonic_amplitudes_rad(soft.deviation_curve(i, HEADINGS))
        assert harmonics[2] == pytest.approx(amplitude, rel=0.02)
        assert harmonics[1] < 0.05 * amplitude
    # Soft iron is symmetric with eigenvalues 1 +/- sin(A).
    matrices = soft.soft_iron
    np.testing.assert_allclose(matrices, np.transpose(matrices, (0, 2, 1)))
    np.testing.assert_allclose(
        np.linalg.eigvalsh(matrices),
        np.tile([1.0 - math.sin(amplitude), 1.0 + math.sin(amplitude)], (10, 1)),
        rtol=1e-3,
    )


def test_output_is_quantised_to_a_tenth_of_a_degree_and_wrapped() -> None:
    model = CompassModel(CompassParams(), 200, np.random.default_rng(4))
    rng = np.random.default_rng(5)
    for _ in range(20):
        heading = rng.uniform(-4.0 * math.pi, 4.0 * math.pi, 200)
        measured = model.sample(heading, rng.uniform(0.0, 5.0, 200))
        units = measured / STEP_RAD
        np.testing.assert_allclose(units, np.round(units), rtol=0, atol=1e-6)
        assert np.all(measured >= -math.pi)
        assert np.all(measured < math.pi)


def test_noise_free_sample_follows_the_deviation_curve() -> None:
    params = dataclasses.replace(CompassParams(), noise_ut=0.0)
    model = CompassModel(params, 30, np.random.default_rng(6))
    heading = np.random.default_rng(7).uniform(-math.pi, math.pi, 30)
    measured = model.sample(heading, np.zeros(30))
    expected = np.array([model.deviation_curve(i, heading[i : i + 1])[0] for i in range(30)])
    error = _wrap(measured - heading - expected)
    assert np.abs(error).max() <= 0.5 * STEP_RAD + 1e-12


def test_ideal_compass_reads_the_world_heading() -> None:
    heading = np.linspace(-3.0, 3.0, 13)
    for north in (0.0, 0.7, -2.0):
        model = CompassModel(CompassParams.ideal(north), 13, np.random.default_rng(8))
        measured = model.sample(heading, np.full(13, 10.0))
        np.testing.assert_allclose(_wrap(measured - heading), 0.0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(model.last_field_ut, axis=1), 30.0)
    model = CompassModel(CompassParams.ideal(), 1, np.random.default_rng(9))
    assert model.sample(np.array([math.pi]), np.zeros(1))[0] == pytest.approx(-math.pi)


def test_motor_current_disturbance_shifts_heading_by_the_expected_amount() -> None:
    params = dataclasses.replace(
        CompassParams(), deviation_amplitude_deg=0.0, noise_ut=0.0, output_step_rad=0.0
    )
    assert params.disturbance_ut_per_a == pytest.approx(0.3)
    n = 40
    model = CompassModel(params, n, np.random.default_rng(10))
    current = np.full(n, 1.0 / 0.3)  # 3.3 A -> 1 uT
    # Heading at which u_i is 90 deg counter-clockwise of the earth field in the
    # body frame: the field turns by atan(1/30) and the reading falls by as much.
    beta = np.arctan2(model.disturbance_direction[:, 1], model.disturbance_direction[:, 0])
    heading = _wrap(math.pi / 2.0 - beta)
    shift = _wrap(model.sample(heading, current) - heading)
    np.testing.assert_allclose(shift, -math.atan(1.0 / 30.0), rtol=1e-9)
    assert math.degrees(math.atan(1.0 / 30.0)) == pytest.approx(1.91, abs=0.01)
    # Over a full turn the largest shift is asin(1/30), half of it at 0.5 uT.
    for amps, field_ut in ((1.0 / 0.3, 1.0), (0.5 / 0.3, 0.5)):
        worst = np.zeros(n)
        for theta in np.linspace(-math.pi, math.pi, 720, endpoint=False):
            heading = np.full(n, theta)
            shift = _wrap(model.sample(heading, np.full(n, amps)) - heading)
            worst = np.maximum(worst, np.abs(shift))
        np.testing.assert_allclose(worst, math.asin(field_ut / 30.0), rtol=1e-3)
    # No current, no shift.
    heading = np.linspace(-3.0, 3.0, n)
    np.testing.assert_allclose(_wrap(model.sample(heading, np.zeros(n)) - heading), 0.0, atol=1e-12)


def test_heading_noise_std_is_as_configured() -> None:
    params = dataclasses.replace(
        CompassParams(), deviation_amplitude_deg=0.0, disturbance_ut_per_a=0.0
    )
    n = 1000
    model = CompassModel(params, n, np.random.default_rng(11))
    heading = np.random.default_rng(12).uniform(-math.pi, math.pi, n)
    errors = np.stack([_wrap(model.sample(heading, np.zeros(n)) - heading) for _ in range(40)])
    expected = params.heading_noise_std_rad
    assert math.degrees(expected) == pytest.approx(0.25, abs=0.01)
    assert errors.std() == pytest.approx(expected, rel=0.10)
    assert abs(errors.mean()) < 4.0 * expected / math.sqrt(errors.size)


def test_same_seed_gives_identical_samples() -> None:
    def run(seed: int) -> np.ndarray:
        model = CompassModel(CompassParams(), 5, np.random.default_rng(seed))
        heading = np.linspace(-2.0, 2.0, 5)
        current = np.linspace(0.0, 4.0, 5)
        return np.stack([model.sample(heading + 0.01 * k, current) for k in range(30)])

    np.testing.assert_array_equal(run(21), run(21))
    assert not np.array_equal(run(21), run(22))


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("horizontal_field_ut", 0.0),
        ("north_angle_rad", math.inf),
        ("deviation_amplitude_deg", -1.0),
        ("deviation_amplitude_deg", 25.0),
        ("hard_iron_fraction", 1.5),
        ("noise_ut", -0.1),
        ("output_step_rad", -0.1),
        ("disturbance_ut_per_a", math.nan),
        ("sample_period_s", 0.0),
    ],
)
def test_params_validation_names_the_parameter(name: str, value: float) -> None:
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(CompassParams(), **{name: value})


def test_model_validation() -> None:
    with pytest.raises(ValueError, match="n_robots"):
        CompassModel(CompassParams(), 0, np.random.default_rng(0))
    model = CompassModel(CompassParams(), 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="true_heading_rad"):
        model.sample(np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="motor_current_a"):
        model.sample(np.zeros(2), np.zeros(3))
    with pytest.raises(ValueError, match="robot_index"):
        model.deviation_curve(2, HEADINGS)
