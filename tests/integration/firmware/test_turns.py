"""Whole turns in float32: the unwrapped heading keeps its resolution after thousands of turns.

A float32 θu loses resolution as it grows: its spacing is 2^(e−23) for
2^e ≤ |θu| < 2^(e+1), 6.1e-5 rad at 100 turns, 9.8e-4 rad at 2 000 and 3.9e-3
rad at 10 000. The float32 build therefore keeps ``θu = 2π·n + r`` (``heading_turns``
n, remainder r = θ in [-π, π)) and forms the unwrapped error as
``(θ* − 2π·n) − r`` with 2π·n subtracted exactly (rc_controller.c, ``minus_turns``).

The plant (:class:`TurningPlant`) is a kinematic robot in double: wheels follow their
setpoints with a first-order lag, the body turns at eq. 2's ω of the wheels, the gyro
reads ω with white noise and a bias, the compass (20 Hz) the wrapped heading with
white noise. All noise is seeded.
"""

from __future__ import annotations

import math
import random
import statistics

import numpy as np
import pytest

from robot_ctrl import MotionCommand, SensorSample, wrap
from sim2d.firmware import FirmwareController
from tests.integration.firmware.stimulus import CONFIGS, DT_S

TWO_PI = 2.0 * math.pi
GYRO_NOISE_RAD_S = 0.012
GYRO_BIAS_RAD_S = 0.003
COMPASS_NOISE_RAD = 0.004


class TurningPlant:
    """A robot turning on the spot, in double; ``theta_rad`` is its true unwrapped heading."""

    def __init__(self, fw: FirmwareController, theta_rad: float, seed: int) -> None:
        self.fw = fw
        self.theta_rad = theta_rad
        self.rng = random.Random(seed)
        row = fw.c_params.kin.d_pinv[2]
        self.pinv_omega = [float(row[i]) for i in range(fw.params.wheel_count)]
        self.wheels_mps = [0.0] * fw.params.wheel_count

    def step(self, k: int, command: MotionCommand | None) -> None:
        """One period: move, read the sensors, run the firmware step."""
        omega = sum(p * w for p, w in zip(self.pinv_omega, self.wheels_mps, strict=True))
        self.theta_rad += omega * DT_S
        gyro = omega + GYRO_BIAS_RAD_S + self.rng.gauss(0.0, GYRO_NOISE_RAD_S)
        compass_noise = self.rng.gauss(0.0, COMPASS_NOISE_RAD)
        compass = wrap(self.theta_rad + compass_noise) if k % 7 == 0 else None
        out = self.fw.step(SensorSample(tuple(self.wheels_mps), gyro, compass), command)
        for i, sp in enumerate(out.speeds_mps):
            self.wheels_mps[i] += 0.35 * (sp - self.wheels_mps[i])


def _f32(x: float) -> float:
    return float(np.float32(x))


def _hold(rc_float, mode: str, turns: int, remainder_rad: float, seconds: float = 12.0,
          seed: int = 5) -> tuple[list[float], list[float], FirmwareController]:
    """Start 0.5 rad short of ``2π·turns + remainder_rad`` (state set directly), command
    that unwrapped target, and return (true heading error, C heading error minus the
    exact double error) after 4 s of settling."""
    cfg = CONFIGS["default"]
    fw = FirmwareController(mode, cfg.robot, cfg.estimator, DT_S, cfg.gains,
                            precision="float32", library=rc_float)
    start = remainder_rad - 0.5
    fw.reset(start)
    fw.state.heading_turns = turns
    target = _f32(TWO_PI * turns + remainder_rad)  # what a float32 command can say
    exact_target = target  # as a double it is exact; its remainder is target - 2π·turns
    plant = TurningPlant(fw, TWO_PI * turns + start, seed)
    errors: list[float] = []
    c_minus_exact: list[float] = []
    steps = round(seconds / DT_S)
    for k in range(steps):
        plant.step(k, MotionCommand(0.0, 0.0, target, True) if k == 0 else None)
        if k * DT_S >= 4.0:
            errors.append((plant.theta_rad - TWO_PI * turns)
                          - (exact_target - TWO_PI * turns))
            exact_error = (exact_target - TWO_PI * turns) - float(fw.state.heading_unwrapped_rad)
            c_minus_exact.append(fw.heading_error_rad - exact_error)
    return errors, c_minus_exact, fw


def test_float32_spacing_of_a_single_float_heading():
    """The old single-float θu: its spacing at 100, 2 000 and 10 000 turns."""
    spacing = {n: float(np.spacing(np.float32(TWO_PI * n))) for n in (100, 2000, 10000)}
    assert spacing[100] == pytest.approx(6.10e-5, rel=0.01)
    assert spacing[2000] == pytest.approx(9.77e-4, rel=0.01)
    assert spacing[10000] == pytest.approx(3.91e-3, rel=0.01)


def test_turns_are_counted_through_unwrapped_targets(rc_float):
    """Ten whole turns commanded at once (an unwrapped target): n = 10 and r = θ."""
    cfg = CONFIGS["default"]
    fw = FirmwareController("fusion", cfg.robot, cfg.estimator, DT_S, cfg.gains,
                            precision="float32", library=rc_float)
    fw.reset(0.0)
    plant = TurningPlant(fw, 0.0, seed=2)
    target = 10 * TWO_PI + 0.3
    for k in range(round(24.0 / DT_S)):  # 10 turns at 4 rad/s take 16 s
        plant.step(k, MotionCommand(0.0, 0.0, target, True) if k == 0 else None)
    assert fw.state.heading_turns == 10
    assert float(fw.state.heading_unwrapped_rad) == fw.heading_rad
    assert fw.heading_unwrapped_rad == pytest.approx(target, abs=0.01)
    assert plant.theta_rad == pytest.approx(target, abs=0.01)
    # Back down through zero to -3 turns: the count follows both ways.
    for k in range(round(40.0 / DT_S)):
        plant.step(k, MotionCommand(0.0, 0.0, -3 * TWO_PI - 1.0, True) if k == 0 else None)
    assert fw.state.heading_turns == -3
    assert fw.heading_unwrapped_rad == pytest.approx(-3 * TWO_PI - 1.0, abs=0.01)


@pytest.mark.parametrize("mode", ["fusion", "kalman"])
def test_holds_a_heading_at_2000_turns_as_well_as_at_turn_0(rc_float, mode):
    """At n = 2 000 the held heading error (true heading − target, last 8 s of 12 s) has
    the same mean and standard deviation as at n = 0 within 1e-6 rad and 1 % (measured:
    2e-7 rad and 0.02 %), and the C heading error is the exact double error within
    1e-7 rad (measured 9e-9 rad), while a single float32 θu there would be on a
    9.8e-4 rad grid."""
    # The remainder the float32 command f32(2π·2000 + 0.3) really asks for, as a double.
    remainder = _f32(TWO_PI * 2000 + 0.3) - TWO_PI * 2000
    at_0, exact_0, _ = _hold(rc_float, mode, 0, _f32(remainder))
    at_2000, exact_2000, fw = _hold(rc_float, mode, 2000, remainder)
    assert fw.state.heading_turns == 2000
    std_0, std_2000 = statistics.pstdev(at_0), statistics.pstdev(at_2000)
    mean_0, mean_2000 = statistics.fmean(at_0), statistics.fmean(at_2000)
    assert 1e-4 < std_0 < 5e-3  # a real, noise-driven hold
    assert abs(std_2000 - std_0) <= 0.01 * std_0
    assert abs(mean_2000 - mean_0) <= 1e-6
    assert max(abs(d) for d in exact_0) <= 1e-7
    assert max(abs(d) for d in exact_2000) <= 1e-7
    # The old single-float θu = f32(2π·n + r): its error (θ* − θu in float32) is off the
    # exact one by up to half its 9.8e-4 rad spacing, far more than the hold's noise.
    old = [float(np.float32(_f32(TWO_PI * 2000 + remainder))
                 - np.float32(TWO_PI * 2000 + r)) - (remainder - r)
           for r in (remainder + e for e in at_2000)]
    spacing = float(np.spacing(np.float32(TWO_PI * 2000)))
    assert max(abs(d) for d in old) >= 0.4 * spacing
    assert 0.4 * spacing > 100 * max(abs(d) for d in exact_2000)
