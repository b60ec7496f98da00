"""Tests for sim2d.sensors.encoders: quantisation, no lost counts, speed conversion."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim2d.sensors import EncoderBank, EncoderParams, counts_to_speed_mps

COUNTS_PER_WHEEL_REV = 2048 * 3
STEP_RAD = 2.0 * math.pi / COUNTS_PER_WHEEL_REV


def test_counts_per_wheel_rev() -> None:
    params = EncoderParams()
    assert params.counts_per_wheel_rev == COUNTS_PER_WHEEL_REV
    assert EncoderBank(params, 2).counts_per_wheel_rev == COUNTS_PER_WHEEL_REV
    assert params.rad_per_count == pytest.approx(STEP_RAD)


def test_quantisation_step_is_one_count() -> None:
    bank = EncoderBank(EncoderParams(), 1, 4)
    # Half-way into counts 0, 1, 7 and -1 (the counter floors, both directions).
    angle = np.array([[0.5, 1.5, 7.5, -0.5]]) * STEP_RAD
    delta = bank.read(angle)
    assert delta.dtype == np.int64
    np.testing.assert_array_equal(delta, [[0, 1, 7, -1]])
    # Just short of the next edge: no new count; just past it: one count.
    np.testing.assert_array_equal(
        bank.read(np.array([[0.999, 1.999, 7.999, -0.001]]) * STEP_RAD), [[0, 0, 0, 0]]
    )
    np.testing.assert_array_equal(
        bank.read(np.array([[1.001, 2.001, 8.001, -1.001]]) * STEP_RAD), [[1, 1, 1, -1]]
    )
    # One full wheel turn is exactly 6144 counts.
    bank.reset(np.zeros((1, 4)))
    np.testing.assert_array_equal(
        bank.read(np.full((1, 4), 2.0 * math.pi + 0.1 * STEP_RAD)), COUNTS_PER_WHEEL_REV
    )


def test_never_loses_counts_over_many_random_reads() -> None:
    rng = np.random.default_rng(0)
    n_robots, n_wheels = 8, 4
    bank = EncoderBank(EncoderParams(), n_robots, n_wheels)
    angle = np.zeros((n_robots, n_wheels))
    total = np.zeros((n_robots, n_wheels), dtype=np.int64)
    scale = COUNTS_PER_WHEEL_REV / (2.0 * math.pi)
    for _ in range(3000):
        # Mix of sub-count jitter, reversals and fast spins (up to ~50 counts a read).
        size = rng.choice([0.3, 3.0, 30.0])
        angle += rng.normal(0.0, size * STEP_RAD, (n_robots, n_wheels))
        total += bank.read(angle)
        np.testing.assert_array_equal(total, np.floor(angle * scale).astype(np.int64))
    assert np.all(np.abs(total * STEP_RAD - angle) < STEP_RAD)
    np.testing.assert_array_equal(bank.position_counts, total)


def test_constant_speed_carries_the_remainder() -> None:
    bank = EncoderBank(EncoderParams(), 1, 1)
    counts_per_read = 10.3
    deltas = [
        int(bank.read(np.array([[k * counts_per_read * STEP_RAD]]))[0, 0]) for k in range(1, 1001)
    ]
    assert set(deltas) == {10, 11}
    assert sum(deltas) == math.floor(1000 * counts_per_read + 1e-9)
    assert np.mean(deltas) == pytest.approx(counts_per_read, abs=1e-3)


def test_counts_to_speed_mps() -> None:
    period_s = 1.0 / 140.0
    one = counts_to_speed_mps(1, 0.0285, COUNTS_PER_WHEEL_REV, period_s)
    assert float(one) == pytest.approx(2.0 * math.pi * 0.0285 / COUNTS_PER_WHEEL_REV * 140.0)
    assert float(one) == pytest.approx(0.00408, abs=1e-5)
    speeds = counts_to_speed_mps(np.array([[0, -10, 100, 6144]]), 0.0285, 6144.0, period_s)
    assert speeds.shape == (1, 4)
    np.testing.assert_allclose(speeds, np.array([[0, -10, 100, 6144]]) * float(one))
    # A full wheel turn per second is 2*pi*r m/s.
    assert float(counts_to_speed_mps(6144, 0.0285, 6144.0, 1.0)) == pytest.approx(
        2.0 * math.pi * 0.0285
    )


def test_reset_takes_a_new_reference() -> None:
    bank = EncoderBank(EncoderParams(), 2, 4)
    bank.reset(np.full((2, 4), 100.0 * STEP_RAD + 0.2 * STEP_RAD))
    np.testing.assert_array_equal(bank.read(np.full((2, 4), 103.5 * STEP_RAD)), 3)


@pytest.mark.parametrize(
    ("name", "value"),
    [("counts_per_motor_rev", 0), ("counts_per_motor_rev", 2.5), ("gear_ratio", 0.0)],
)
def test_params_validation_names_the_parameter(name: str, value: float) -> None:
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(EncoderParams(), **{name: value})


def test_bank_and_speed_validation() -> None:
    with pytest.raises(ValueError, match="n_robots"):
        EncoderBank(EncoderParams(), 0)
    with pytest.raises(ValueError, match="n_wheels"):
        EncoderBank(EncoderParams(), 1, 0)
    bank = EncoderBank(EncoderParams(), 2, 4)
    with pytest.raises(ValueError, match="wheel_angle_rad"):
        bank.read(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="wheel_angle_rad"):
        bank.read(np.full((2, 4), math.nan))
    with pytest.raises(ValueError, match="wheel_radius_m"):
        counts_to_speed_mps(1, 0.0, 6144.0, 0.01)
    with pytest.raises(ValueError, match="counts_per_wheel_rev"):
        counts_to_speed_mps(1, 0.03, -1.0, 0.01)
    with pytest.raises(ValueError, match="period_s"):
        counts_to_speed_mps(1, 0.03, 6144.0, 0.0)
