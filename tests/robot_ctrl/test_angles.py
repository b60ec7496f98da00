import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from robot_ctrl.angles import angle_diff, is_wrapped, unwrap_step, wrap


@pytest.mark.parametrize(("angle", "expected"), [
    (0.0, 0.0), (math.pi, -math.pi), (-math.pi, -math.pi), (3 * math.pi / 2, -math.pi / 2),
    (2 * math.pi, 0.0), (-3 * math.pi / 2, math.pi / 2), (7.0, 7.0 - 2 * math.pi),
])
def test_wrap_known_values(angle, expected):
    assert wrap(angle) == pytest.approx(expected, abs=1e-12)


@given(st.floats(min_value=-1e6, max_value=1e6))
def test_wrap_range_and_equivalence(angle):
    w = wrap(angle)
    assert -math.pi <= w < math.pi
    assert math.cos(w) == pytest.approx(math.cos(angle), abs=1e-6)
    assert math.sin(w) == pytest.approx(math.sin(angle), abs=1e-6)


def test_wrap_passes_nan_through():
    assert math.isnan(wrap(float("nan")))


def test_angle_diff_across_pi_is_small():
    a, b = math.radians(179.0), math.radians(-179.0)
    assert math.degrees(angle_diff(a, b)) == pytest.approx(-2.0, abs=1e-9)
    assert math.degrees(angle_diff(b, a)) == pytest.approx(2.0, abs=1e-9)


def test_unwrap_step_continues_through_many_turns():
    unwrapped = 0.0
    true = 0.0
    for _ in range(2000):
        true += 0.05
        unwrapped = unwrap_step(unwrapped, wrap(true))
    assert unwrapped == pytest.approx(true, abs=1e-9)


def test_is_wrapped_half_open():
    assert is_wrapped(-math.pi)
    assert not is_wrapped(math.pi)
    assert not is_wrapped(2 * math.pi)
