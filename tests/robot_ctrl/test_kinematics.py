import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_ctrl import OmniKinematics, RobotParams


def _matmul_pinv_d(kin):
    n = kin.wheel_count
    return [[sum(kin.D_pinv[i][k] * kin.D[k][j] for k in range(n)) for j in range(3)]
            for i in range(3)]


def test_default_rows_by_hand():
    kin = OmniKinematics.from_params(RobotParams())
    # Wheel 1 at α = 60°: φ = 150°, row [-sin 150°, cos 150°, R] = [-0.5, -√3/2, 0.08].
    assert kin.D[0] == pytest.approx((-0.5, -math.sqrt(3) / 2, 0.08), abs=1e-12)
    # Wheel 2 at α = 135°: φ = 225°, row [√2/2, -√2/2, 0.08].
    assert kin.D[1] == pytest.approx((math.sqrt(0.5), -math.sqrt(0.5), 0.08), abs=1e-12)
    assert kin.D[2] == pytest.approx((math.sqrt(0.5), math.sqrt(0.5), 0.08), abs=1e-12)
    assert kin.D[3] == pytest.approx((-0.5, math.sqrt(3) / 2, 0.08), abs=1e-12)


def test_pure_rotation_and_forward_by_hand():
    kin = OmniKinematics((60, 135, 225, 300), 0.08)
    assert kin.wheel_speeds(0.0, 0.0, 2.0) == pytest.approx((0.16,) * 4)
    # Forward at 1 m/s: wheel speed cos φ: front wheels ∓√3/2, rear ∓√2/2.
    assert kin.wheel_speeds(0.0, 1.0, 0.0) == pytest.approx(
        (-math.sqrt(3) / 2, -math.sqrt(0.5), math.sqrt(0.5), math.sqrt(3) / 2))
    # ω row of D⁺ for equal R sums to 1/R (pure rotation read back exactly).
    assert sum(kin.D_pinv[2]) == pytest.approx(1 / 0.08)


def test_pinv_times_d_is_identity_default():
    kin = OmniKinematics.from_params(RobotParams())
    ident = _matmul_pinv_d(kin)
    for i in range(3):
        for j in range(3):
            assert ident[i][j] == pytest.approx(1.0 if i == j else 0.0, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-4.0, 4.0), min_size=4, max_size=4),
       st.lists(st.floats(0.07, 0.09), min_size=4, max_size=4))
def test_pinv_times_d_is_identity_perturbed(angle_errors_deg, distances):
    angles = [a + e for a, e in zip((60, 135, 225, 300), angle_errors_deg, strict=True)]
    kin = OmniKinematics(angles, distances)
    ident = _matmul_pinv_d(kin)
    for i in range(3):
        for j in range(3):
            assert ident[i][j] == pytest.approx(1.0 if i == j else 0.0, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-10, 10))
def test_round_trip_body_velocity(vx, vy, w):
    kin = OmniKinematics((60, 135, 225, 300), (0.078, 0.08, 0.081, 0.079))
    assert kin.body_velocity(kin.wheel_speeds(vx, vy, w)) == pytest.approx(
        (vx, vy, w), abs=1e-9)


def test_least_squares_of_inconsistent_speeds():
    # Four wheels over-determine three velocities; an inconsistent set has
    # a residual orthogonal to D's columns.
    kin = OmniKinematics((60, 135, 225, 300), 0.08)
    m = (0.1, 0.0, 0.0, 0.0)
    v = kin.body_velocity(m)
    residual = [mi - ri for mi, ri in zip(m, kin.wheel_speeds(*v), strict=True)]
    for col in range(3):
        assert sum(kin.D[i][col] * residual[i] for i in range(4)) == pytest.approx(0.0, abs=1e-12)


def test_bad_geometry_raises():
    with pytest.raises(ValueError, match="wheel_angles_deg"):
        OmniKinematics((0, 90), 0.08)
    with pytest.raises(ValueError, match="wheel_distances_m"):
        OmniKinematics((60, 135, 225, 300), (0.08, 0.08))
    with pytest.raises(ValueError, match="singular"):
        OmniKinematics((0, 0, 0), 0.08)
