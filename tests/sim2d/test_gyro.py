"""Tests for sim2d.sensors.gyro and the Allan deviation in sim2d.sensors.allan."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim2d.sensors import GyroModel, GyroParams, allan_deviation

PERIOD_S = 1.0 / 140.0


def _noise_only() -> GyroParams:
    return dataclasses.replace(
        GyroParams.ideal(), noise_density_rad_s_rthz=GyroParams().noise_density_rad_s_rthz
    )


def _run_at_rest(model: GyroModel, n_samples: int) -> np.ndarray:
    """Samples (n_samples, n_robots) of a gyro bank at zero true rate."""
    zero = np.zeros(model.n_robots)
    return np.stack([model.sample(zero) for _ in range(n_samples)])


def test_default_parameters_match_the_design() -> None:
    p = GyroParams()
    assert p.noise_density_rad_s_rthz == pytest.approx(math.radians(0.05))
    assert p.saturation_rad_s == pytest.approx(math.radians(300.0))
    assert p.sample_period_s == pytest.approx(PERIOD_S, rel=1e-12)
    assert p.scale_factor_error_std == 0.005
    assert p.turn_on_bias_std_rad_s == pytest.approx(math.radians(0.2))
    # Bias instability (minimum of the Allan curve) of order 0.01-0.05 deg/s.
    taus = np.logspace(0, 2, 200)
    minimum_deg_s = math.degrees(min(p.allan_deviation_rad_s(t) for t in taus))
    assert 0.01 <= minimum_deg_s <= 0.05


def test_ideal_gyro_returns_the_true_rate() -> None:
    model = GyroModel(GyroParams.ideal(), 5, np.random.default_rng(0))
    rate = np.array([-20.0, -1.0, 0.0, 0.3, 50.0])
    for _ in range(10):
        np.testing.assert_array_equal(model.sample(rate), rate)


def test_white_noise_std_matches_noise_density() -> None:
    params = _noise_only()
    model = GyroModel(params, 500, np.random.default_rng(1))
    samples = _run_at_rest(model, 400)
    expected = params.noise_density_rad_s_rthz / math.sqrt(PERIOD_S)
    assert params.white_noise_std_rad_s == pytest.approx(expected)
    assert samples.std() == pytest.approx(expected, rel=0.03)
    assert abs(samples.mean()) < 4.0 * expected / math.sqrt(samples.size)


def test_allan_deviation_matches_noise_density_and_random_walk() -> None:
    params = GyroParams()
    model = GyroModel(params, 100, np.random.default_rng(2))
    samples = _run_at_rest(model, 90 * 140)
    taus = np.array([PERIOD_S, 2 * PERIOD_S, 10 * PERIOD_S, 1.0, 30.0])
    taus_used, adev = allan_deviation(samples, PERIOD_S, taus)
    np.testing.assert_allclose(taus_used, taus, rtol=1e-9)
    # Pool the robots: RMS of the per-robot Allan deviations.
    pooled = np.sqrt(np.mean(adev**2, axis=1))
    # Short tau: white noise dominates, sigma(tau0) * sqrt(tau0) = N within 10 %.
    noise_density = pooled[0] * math.sqrt(PERIOD_S)
    assert noise_density == pytest.approx(params.noise_density_rad_s_rthz, rel=0.10)
    for tau, value in zip(taus[:4], pooled[:4], strict=True):
        assert value == pytest.approx(params.allan_deviation_rad_s(tau), rel=0.10)
    # Long tau: the bias random walk lifts the curve above N / sqrt(tau).
    # At 30 s: N^2/tau = 8.3e-5, K^2 tau/3 = 2.5e-4 (deg/s)^2, twice the white-only value.
    assert pooled[4] == pytest.approx(params.allan_deviation_rad_s(30.0), rel=0.20)
    assert pooled[4] > 1.5 * params.noise_density_rad_s_rthz / math.sqrt(30.0)


def test_bias_random_walk_grows_as_configured() -> None:
    params = dataclasses.replace(
        GyroParams.ideal(), bias_random_walk_rad_s_rts=GyroParams().bias_random_walk_rad_s_rts
    )
    model = GyroModel(params, 2000, np.random.default_rng(3))
    samples = _run_at_rest(model, 1400)
    k = params.bias_random_walk_rad_s_rts
    for n_samples in (140, 700, 1400):
        expected = k * math.sqrt(n_samples * PERIOD_S)
        assert samples[n_samples - 1].std() == pytest.approx(expected, rel=0.10)
    np.testing.assert_array_equal(model.random_walk_bias_rad_s, samples[-1])
    np.testing.assert_array_equal(model.bias_rad_s, samples[-1])
    assert params.bias_step_std_rad_s == pytest.approx(k * math.sqrt(PERIOD_S))


def test_constant_bias_and_scale_error_statistics() -> None:
    params = GyroParams()
    n = 20_000
    model = GyroModel(params, n, np.random.default_rng(4))
    scale = model.scale_error
    bias = model.constant_bias_rad_s
    assert scale.std() == pytest.approx(0.005, rel=0.03)
    assert abs(scale.mean()) < 4.0 * 0.005 / math.sqrt(n)
    assert bias.std() == pytest.approx(math.radians(0.2), rel=0.03)
    assert abs(bias.mean()) < 4.0 * math.radians(0.2) / math.sqrt(n)
    # The measurement is (1 + s) * rate + b exactly when noise and walk are off.
    quiet = dataclasses.replace(
        params, noise_density_rad_s_rthz=0.0, bias_random_walk_rad_s_rts=0.0
    )
    quiet_model = GyroModel(quiet, 50, np.random.default_rng(5))
    rate = np.linspace(-3.0, 3.0, 50)
    expected = (1.0 + quiet_model.scale_error) * rate + quiet_model.constant_bias_rad_s
    np.testing.assert_allclose(quiet_model.sample(rate), expected, rtol=0, atol=1e-15)


def test_saturation_clips_at_300_deg_s() -> None:
    saturation = math.radians(300.0)
    model = GyroModel(GyroParams(), 4, np.random.default_rng(6))
    measured = model.sample(np.array([10.0, -10.0, 100.0, -6.0]))
    np.testing.assert_array_equal(measured, [saturation, -saturation, saturation, -saturation])
    clean = GyroModel(
        dataclasses.replace(GyroParams.ideal(), saturation_rad_s=saturation),
        3,
        np.random.default_rng(7),
    )
    np.testing.assert_array_equal(clean.sample(np.array([5.0, -5.0, 5.3])), [5.0, -5.0, saturation])


def test_same_seed_gives_identical_samples() -> None:
    def run(seed: int) -> np.ndarray:
        model = GyroModel(GyroParams(), 6, np.random.default_rng(seed))
        rate = np.linspace(-1.0, 1.0, 6)
        return np.stack([model.sample(rate) for _ in range(50)])

    np.testing.assert_array_equal(run(11), run(11))
    assert not np.array_equal(run(11), run(12))


@pytest.mark.parametrize(
    "name",
    [
        "noise_density_rad_s_rthz",
        "bias_random_walk_rad_s_rts",
        "turn_on_bias_std_rad_s",
        "scale_factor_error_std",
        "saturation_rad_s",
        "sample_period_s",
    ],
)
def test_params_validation_names_the_parameter(name: str) -> None:
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(GyroParams(), **{name: -1.0})
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(GyroParams(), **{name: math.nan})


def test_model_validation() -> None:
    with pytest.raises(ValueError, match="n_robots"):
        GyroModel(GyroParams(), 0, np.random.default_rng(0))
    model = GyroModel(GyroParams(), 3, np.random.default_rng(0))
    with pytest.raises(ValueError, match="true_rate_rad_s"):
        model.sample(np.zeros(4))
    with pytest.raises(ValueError, match="tau_s"):
        GyroParams().allan_deviation_rad_s(0.0)


def test_allan_deviation_of_synthetic_series() -> None:
    rng = np.random.default_rng(8)
    sigma = 0.3
    white = rng.normal(5.0, sigma, (20_000, 4))
    taus_used, adev = allan_deviation(white, 0.01, [0.01, 0.1, 1.0])
    np.testing.assert_allclose(taus_used, [0.01, 0.1, 1.0])
    assert adev.shape == (3, 4)
    # White noise: sigma(m * tau0) = sigma / sqrt(m).
    expected = sigma / np.sqrt([1.0, 10.0, 100.0])
    np.testing.assert_allclose(np.sqrt(np.mean(adev**2, axis=1)), expected, rtol=0.10)
    # One column alone gives the same numbers as the 2-D call.
    _, single = allan_deviation(white[:, 0], 0.01, [0.01, 0.1, 1.0])
    np.testing.assert_allclose(single, adev[:, 0], rtol=1e-12)
    # A constant rate has zero Allan deviation; taus round to multiples of tau0.
    taus_used, flat = allan_deviation(np.full(100, 2.5), 0.1, [0.26])
    np.testing.assert_allclose(taus_used, [0.3])
    np.testing.assert_allclose(flat, [0.0], atol=1e-12)


def test_allan_deviation_validation() -> None:
    with pytest.raises(ValueError, match="sample_period_s"):
        allan_deviation(np.zeros(10), 0.0, [0.1])
    with pytest.raises(ValueError, match="taus_s"):
        allan_deviation(np.zeros(10), 0.1, [0.6])
    with pytest.raises(ValueError, match="taus_s"):
        allan_deviation(np.zeros(10), 0.1, [0.01])
    with pytest.raises(ValueError, match="samples"):
        allan_deviation(np.zeros((2, 2, 2)), 0.1, [0.1])
