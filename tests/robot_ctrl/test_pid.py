import pytest

from robot_ctrl import PID


def test_proportional_and_limits():
    pid = PID(kp=2.0, ki=0.0, kd=0.0, dt_s=0.01, output_limit=1.0, integral_limit=1.0)
    assert pid.step(0.3, 0.0) == pytest.approx(0.6)
    assert pid.step(5.0, 0.0) == 1.0
    assert pid.step(-5.0, 0.0) == -1.0


def test_derivative_on_measurement_has_no_setpoint_kick():
    pid = PID(kp=0.0, ki=0.0, kd=1.0, dt_s=0.01, output_limit=100.0, integral_limit=1.0)
    pid.reset(0.0)
    # The error steps (target changed) while the measurement stands: no output.
    assert pid.step(1.0, 0.0) == 0.0
    # Measurement moves 0.01 in 0.01 s: derivative 1, output −kd·1.
    assert pid.step(1.0, 0.01) == pytest.approx(-1.0)


def test_anti_windup_integral_does_not_grow_while_saturated():
    pid = PID(kp=1.0, ki=10.0, kd=0.0, dt_s=0.01, output_limit=1.0, integral_limit=10.0)
    for _ in range(1000):
        pid.step(5.0, 0.0)  # saturated high the whole time
    assert pid.integral < 1.0
    # Once the error reverses, the output leaves saturation at once.
    assert pid.step(-0.5, 0.0) < 0.5


def test_integral_removes_steady_error_and_is_bounded():
    pid = PID(kp=0.0, ki=1.0, kd=0.0, dt_s=0.01, output_limit=5.0, integral_limit=0.3)
    for _ in range(100):
        out = pid.step(1.0, 0.0)
    assert out == pytest.approx(0.3)


def test_bad_gains_raise():
    with pytest.raises(ValueError, match="kp"):
        PID(kp=-1.0, ki=0.0, kd=0.0, dt_s=0.01, output_limit=1.0, integral_limit=1.0)
    with pytest.raises(ValueError, match="dt_s"):
        PID(kp=1.0, ki=0.0, kd=0.0, dt_s=0.0, output_limit=1.0, integral_limit=1.0)
