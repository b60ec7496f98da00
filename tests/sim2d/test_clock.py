"""Tests for sim2d.clock: tick rates, periodic events, the scheduler, time without drift."""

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
    Scheduler,
    tick_time_s,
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


def test_scheduler_says_which_parts_are_due_in_declaration_order() -> None:
    schedule = Scheduler()
    control = schedule.declare("controller", CONTROL_PERIOD_TICKS)
    compass = schedule.declare("compass", COMPASS_PERIOD_TICKS)
    camera = schedule.declare("camera", CAMERA_PERIOD_TICKS, offset_ticks=3)
    assert schedule.parts == (control, compass, camera)
    assert schedule.due(0) == (control, compass)
    assert schedule.due(3) == (camera,)
    assert schedule.due(1) == ()
    assert schedule.due(42) == (control, compass)
    assert schedule.due(45) == (camera,)
    counts = {part.name: 0 for part in schedule.parts}
    for tick in range(TEN_SECONDS_TICKS):
        for part in schedule.due(tick):
            assert part.rate.fires(tick)
            counts[part.name] += 1
    assert counts == {"controller": 1400, "compass": 200, "camera": 600}


def test_scheduler_parts_are_handles_compared_by_identity() -> None:
    schedule = Scheduler()
    a = schedule.declare("camera", 14)
    b = schedule.declare("camera", 14)
    assert a is not b and a != b
    assert schedule.due(14) == (a, b)
    assert "camera" in repr(a) and "period_ticks=14" in repr(a)


def test_scheduler_validation() -> None:
    schedule = Scheduler()
    with pytest.raises(ValueError, match="name"):
        schedule.declare("", 6)
    with pytest.raises(ValueError, match="offset_ticks"):
        schedule.declare("camera", 14, offset_ticks=14)
    schedule.declare("controller", 6)
    with pytest.raises(ValueError, match="tick must be >= 0"):
        schedule.due(-1)


def test_within_means_every_firing_is_also_a_firing_of_the_other() -> None:
    control = Periodic(CONTROL_PERIOD_TICKS)
    assert Periodic(COMPASS_PERIOD_TICKS).within(control)
    assert Periodic(COMPASS_PERIOD_TICKS, 12).within(control)
    assert not Periodic(COMPASS_PERIOD_TICKS, 1).within(control)
    assert not Periodic(CAMERA_PERIOD_TICKS).within(control)
    assert Periodic(12, 7).within(Periodic(6, 1))
    for event, other in [(Periodic(42, 12), control), (Periodic(14), control),
                         (Periodic(12, 7), Periodic(6, 1))]:
        brute = all(other.fires(t) for t in range(420) if event.fires(t))
        assert event.within(other) == brute


def test_tick_time_s_is_one_division_for_ints_and_arrays() -> None:
    np = pytest.importorskip("numpy")
    assert tick_time_s(8400) == 10.0
    assert tick_time_s(6) == 6 / BASE_RATE_HZ
    ticks = np.arange(0, 10 * BASE_RATE_HZ, 7, dtype=np.int64)
    assert np.array_equal(tick_time_s(ticks), ticks / BASE_RATE_HZ)
    assert Clock(8400).time_s == tick_time_s(8400)
