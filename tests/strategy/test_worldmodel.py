"""Filters on observations: the line-fit velocity."""

import pytest

from strategy.worldmodel import LineFitVelocity


def test_line_fit_restarts_on_a_kick():
    f = LineFitVelocity(10, 0.03)
    for k in range(10):
        f.update(k / 60, 0.0, 0.0)
    for k in range(10, 13):
        _, vx, _ = f.update(k / 60, 4.0 * (k - 9) / 60, 0.0)
    assert vx == pytest.approx(4.0, rel=1e-6)  # two frames after the kick, not ten
