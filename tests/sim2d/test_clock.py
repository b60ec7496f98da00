"""Tests for sim2d.clock: tick rates, periodic events, time without drift."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim2d.clock import (
    BASE_RATE_HZ,
    CAMERA_PERIOD_TICKS,
    COMPASS_PERIOD_TICKS,
    CONTROL_PERIOD_TICKS,
    DT_S,
    STRATEGY_PERIOD_TICKS,
    Clock,
    Periodic,
    ticks_for,
)

TEN_SECONDS_TICKS = 10 * BASE_RATE_HZ


def test_base_rate_and_periods() -> None:
    assert BASE_RATE_HZ == 840
    assert DT_S == 1.0 / 840.0
    assert BASE_RATE_HZ / CONTROL_PERIOD_TICKS == 140.0
    assert BASE_RATE_HZ / CAMERA_PERIOD_TICKS == 60.0
    assert BASE_RATE_HZ / COMPASS_PERIOD_TICKS == 20.0
    assert BASE_RATE_HZ / STRATEGY_PERIOD_TICKS == 60.0


@pytest.mark.parametrize(
    ("period_ticks", "expected_in_10_s"),
    [
        (1, 8400),
        (CONTROL_PERIOD_TICKS, 1400),
        (CAMERA_PERIOD_TICKS, 600),
        (COMPASS_PERIOD_TICKS, 200),
        (STRATEGY_PERIOD_TICKS, 600),
    ],
)
def test_rates_fire_the_right_number_of_times_in_10_s(
    period_ticks: int, expected_in_10_s: int
) -> None:
    for offset_ticks in sorted({0, period_ticks // 2, period_ticks - 1}):
        event = Periodic(period_ticks, offset_ticks)
        clock = Clock()
        fired = 0
        while clock.tick < TEN_SECONDS_TICKS:
            fired += event.fires(clock.tick)
            clock.advance()
        assert fired == expected_in_10_s
        assert event.count_in(0, TEN_SECONDS_TICKS) == expected_in_10_s
    assert Periodic(period_ticks).rate_hz * 10.0 == pytest.approx(expected_in_10_s, rel=1e-12)


def test_fires_at_offset_plus_multiples_of_period() -> None:
    event = Periodic(period_ticks=42, offset_ticks=5)
    firing = [t for t in range(200) if event.fires(t)]
    assert firing == [5, 47, 89, 131, 173]
    assert event.next_fire(0) == 5
    assert event.next_fire(5) == 5
    assert event.next_fire(6) == 47
    assert event.period_s == pytest.approx(0.05, rel=1e-15)


@settings(max_examples=200, deadline=None)
@given(
    period=st.integers(min_value=1, max_value=50),
    offset_frac=st.floats(min_value=0.0, max_value=0.999),
    start=st.integers(min_value=0, max_value=300),
    length=st.integers(min_value=0, max_value=300),
)
def test_count_in_matches_brute_force(
    period: int, offset_frac: float, start: int, length: int
) -> None:
    event = Periodic(period, int(offset_frac * period))
    brute = sum(event.fires(t) for t in range(start, start + length))
    assert event.count_in(start, start + length) == brute


def test_time_is_tick_times_dt_without_drift() -> None:
    clock = Clock()
    for _ in range(TEN_SECONDS_TICKS):
        clock.advance()
    assert clock.tick == 8400
    assert clock.time_s == 10.0
    clock.advance(840 * 3600 - 8400)
    assert clock.time_s == 3600.0
    assert Clock(tick=6).time_s == pytest.approx(6 * DT_S, rel=1e-15)


def test_advance_returns_new_tick() -> None:
    clock = Clock(tick=10)
    assert clock.advance(4) == 14
    assert clock.advance(0) == 14
    assert clock.tick == 14


def test_ticks_for_rounds_to_nearest_tick() -> None:
    clock = Clock()
    assert clock.ticks_for(1.0 / 140.0) == 6
    assert clock.ticks_for(1.0 / 60.0) == 14
    assert clock.ticks_for(0.05) == 42
    assert ticks_for(10.0) == 8400
    assert ticks_for(0.0) == 0
    assert ticks_for(0.4 / 840.0) == 0
    assert ticks_for(0.6 / 840.0) == 1


@pytest.mark.parametrize("bad", [-0.001, math.nan, math.inf])
def test_ticks_for_rejects_bad_durations(bad: float) -> None:
    with pytest.raises(ValueError, match="seconds"):
        ticks_for(bad)


def test_periodic_validation_names_the_parameter() -> None:
    with pytest.raises(ValueError, match="period_ticks"):
        Periodic(0)
    with pytest.raises(ValueError, match="offset_ticks"):
        Periodic(6, 6)
    with pytest.raises(ValueError, match="offset_ticks"):
        Periodic(6, -1)
    with pytest.raises(TypeError, match="period_ticks"):
        Periodic(1.5)  # type: ignore[arg-type]
    event = Periodic(6)
    with pytest.raises(ValueError, match="end_tick"):
        event.count_in(10, 5)
    with pytest.raises(ValueError, match="start_tick"):
        event.count_in(-1, 5)
    with pytest.raises(ValueError, match="tick"):
        event.fires(-1)


def test_clock_validation_names_the_parameter() -> None:
    with pytest.raises(ValueError, match="tick"):
        Clock(tick=-1)
    with pytest.raises(ValueError, match="n must"):
        Clock().advance(-1)
