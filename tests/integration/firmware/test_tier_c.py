"""Tier C: the C controller closed-loop with the simulator, against the Python run.

One robot on the Division B field flies a seeded mission: every 2 s a new heading
target (steps of up to π, both ways, so it turns many whole turns) and a translation
towards a new waypoint within 2 m of the centre (re-steered at 10 Hz from the true
pose, as a team AI steers from the camera). Each run is the same world, seed and mission; only the
controller differs.

* The double build is the Python reference bit for bit, so its closed loop is too:
  every logged value equal (0 rad).
* The float32 build: its arithmetic differs from the reference in the last bit (≈ 1e-7
  relative), and the loop amplifies that where the plant is discontinuous — an encoder
  count (2.96e-5 m of wheel travel, ≈ 1e-4 rad of robot heading per count on one wheel)
  arrives one period earlier or later. So the true heading of the float32 run follows
  the Python run within a few 1e-4 rad, not within float32 rounding; for fusion and
  kalman, which the compass anchors, the difference does not grow with time. Measured
  at the end of each 2 s segment (seed 5): over 10 simulated minutes (5.9 turns of
  target span) median 6.3e-5 / 6.0e-5 rad, max 3.0e-4 / 3.7e-4 rad (fusion / kalman),
  first third 6.4e-5 / 5.9e-5, last third 6.5e-5 / 6.7e-5; over 60 s median
  5.9e-5 / 9.1e-5, max 2.5e-4 / 3.1e-4. So the issue's 1e-4 rad holds for the median,
  not for every instant. The encoder baseline drifts (the paper's point), so it is
  judged statistically: its RMS heading error against the target is the same size in
  both runs (10 min: 2.3786 and 2.3786 rad).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_ctrl import MotionCommand
from sim2d import Field, World
from sim2d.firmware import find_compiler

pytestmark = pytest.mark.skipif(find_compiler() is None,
                                reason="no C compiler: the firmware cannot be built")

SEGMENT_S = 2.0
STEERS_PER_SEGMENT = 20
PERIODS_PER_SEGMENT = 280  # 2 s at 140 Hz


def mission(controller: str, precision: str, mode: str, seconds: float, seed: int = 5):
    """Fly the mission; returns (log, targets per segment)."""
    world = World(Field.division_b(), seed=seed)
    world.add_robot("blue", 0, 0.0, 0.0, 0.3, mode=mode, controller=controller,
                    firmware_precision=precision)
    rng = np.random.default_rng(seed)
    target = 0.3
    targets = []
    for _ in range(int(seconds / SEGMENT_S)):
        target += rng.uniform(-math.pi, math.pi)
        wx, wy = rng.uniform(-2.0, 2.0, size=2)
        targets.append(target)
        for step in range(STEERS_PER_SEGMENT):  # re-steered at 10 Hz from the true pose
            _, _, x, y, theta = world.robot_poses()[0]
            dx, dy = wx - x, wy - y
            left_s = SEGMENT_S * (1.0 - step / STEERS_PER_SEGMENT)
            # World-frame velocity ≤ 0.8 m/s that reaches the waypoint by the segment's
            # end at most (no overshoot towards the walls), into the robot frame
            # (X right = (sin θ, −cos θ), Y forward = (cos θ, sin θ)).
            scale = min(1.0 / left_s, 0.8 / max(math.hypot(dx, dy), 1e-9))
            gx, gy = dx * scale, dy * scale
            c, s = math.cos(theta), math.sin(theta)
            vx, vy = gx * s - gy * c, gx * c + gy * s
            world.command("blue", 0, MotionCommand(vx, vy, target, heading_unwrapped=True))
            world.run_for(SEGMENT_S / STEERS_PER_SEGMENT)
    return world.robot_log("blue", 0), np.array(targets)


def settled(log, targets) -> tuple[np.ndarray, np.ndarray]:
    """True heading at the end of each segment and its error against the target."""
    ends = log.theta_unwrapped_rad[PERIODS_PER_SEGMENT - 1::PERIODS_PER_SEGMENT]
    ends = ends[:len(targets)]
    return ends, ends - targets[:len(ends)]


@pytest.mark.parametrize("mode", ["fusion", "kalman", "encoder"])
def test_the_double_build_flies_the_python_mission_bit_for_bit(mode):
    python, _ = mission("python", "double", mode, 20.0)
    firmware, _ = mission("firmware", "double", mode, 20.0)
    for name, value in vars(python).items():
        if isinstance(value, np.ndarray):
            assert np.array_equal(value, getattr(firmware, name), equal_nan=True), name


def check_float32(mode: str, seconds: float) -> None:
    python, targets = mission("python", "double", mode, seconds)
    firmware, _ = mission("firmware", "float32", mode, seconds)
    turns = abs(targets[-1] - targets[0]) / (2 * math.pi)
    assert np.ptp(targets) / (2 * math.pi) > 2.0 or turns > 2.0   # it turned whole turns
    ends_p, err_p = settled(python, targets)
    ends_f, err_f = settled(firmware, targets)
    if mode == "encoder":
        # Both drift alike: RMS error against the target within 30 % of each other.
        rms_p, rms_f = np.sqrt(np.mean(err_p**2)), np.sqrt(np.mean(err_f**2))
        assert abs(rms_f - rms_p) <= 0.3 * rms_p + 1e-3, (rms_p, rms_f)
        return
    diff = np.abs(ends_f - ends_p)
    assert np.median(diff) < 1.5e-4, np.median(diff)
    assert diff.max() < 1e-3, diff.max()
    # Not growing: the last third is no worse than twice the first third.
    third = len(diff) // 3
    assert np.median(diff[-third:]) < 2.0 * np.median(diff[:third]) + 1e-4


@pytest.mark.parametrize("mode", ["fusion", "kalman", "encoder"])
def test_the_float32_build_follows_the_python_mission_for_a_minute(mode):
    check_float32(mode, 60.0)


@pytest.mark.claims
@pytest.mark.parametrize("mode", ["fusion", "kalman", "encoder"])
def test_the_float32_build_follows_the_python_mission_for_ten_minutes(mode):
    check_float32(mode, 600.0)
