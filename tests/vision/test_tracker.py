"""RobotTracker: gaps, timeouts, recovery of incomplete patterns, heading wrap, identity."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from filterpy.common import Q_discrete_white_noise

from robot_ctrl.angles import wrap
from tests.vision.accuracy import Accuracy
from vision.pattern import ID_TABLE
from vision.tracker import (
    RobotTracker,
    TrackerConfig,
    constant_velocity_model,
    corners_consistent,
    nearest_branch,
)
from vision.types import FrameDetections, RobotDetection

PERIOD_S = 1.0 / 60.0
HEAD_SIGMA_RAD = math.radians(0.5)


def detection(team: str, robot_id: int | None, x: float, y: float, theta: float,
              corners: tuple[str | None, ...] | None = None,
              confidence: float = 1.0) -> RobotDetection:
    """A calibrated detection; corners default to the ID's colours."""
    if corners is None:
        corners = ID_TABLE[robot_id] if robot_id is not None else (None,) * 4
    return RobotDetection(team=team, robot_id=robot_id, pixel_x=0.0, pixel_y=0.0,
                          corner_colors=tuple(corners), confidence=confidence,  # type: ignore[arg-type]
                          x_m=x, y_m=y, theta_rad=wrap(theta))


def frame(index: int, robots: list[RobotDetection], t_s: float | None = None) -> FrameDetections:
    return FrameDetections(frame_index=index, t_s=index * PERIOD_S if t_s is None else t_s,
                           robots=tuple(robots), balls=(), blobs=())


def hidden(robot_id: int, slot: int) -> tuple[str | None, ...]:
    """The ID's corner colours with one dot hidden."""
    colors: list[str | None] = list(ID_TABLE[robot_id])
    colors[slot] = None
    return tuple(colors)


class Mover:
    """A robot at constant velocity and yaw rate with seeded measurement noise."""

    def __init__(self, rng: np.random.Generator, x0=0.0, y0=0.0, vx=1.0, vy=0.5, th0=0.2,
                 omega=1.0, pos_sigma=0.001, head_sigma=HEAD_SIGMA_RAD) -> None:
        self.rng, self.x0, self.y0, self.vx, self.vy = rng, x0, y0, vx, vy
        self.th0, self.omega, self.pos_sigma, self.head_sigma = th0, omega, pos_sigma, head_sigma

    def truth(self, t: float) -> tuple[float, float, float]:
        return self.x0 + self.vx * t, self.y0 + self.vy * t, self.th0 + self.omega * t

    def measure(self, t: float) -> tuple[float, float, float]:
        x, y, th = self.truth(t)
        return (x + self.rng.normal(0, self.pos_sigma), y + self.rng.normal(0, self.pos_sigma),
                th + self.rng.normal(0, self.head_sigma))


def only(tracked, team="blue", robot_id=3):
    match = [r for r in tracked if r.team == team and r.robot_id == robot_id]
    assert len(match) == 1, tracked
    return match[0]


# ----------------------------------------------------------------- pure math


def test_model_matches_filterpy_blocks_and_integrates_velocity():
    transition, noise = constant_velocity_model(0.05, 4.0, 20.0)
    state = np.array([1.0, 2.0, 0.5, -1.0, 3.0, 2.0])
    np.testing.assert_allclose(transition @ state, [1.025, 1.95, 0.5, -1.0, 3.1, 2.0], atol=1e-15)
    lin = Q_discrete_white_noise(dim=2, dt=0.05, var=16.0)
    yaw = Q_discrete_white_noise(dim=2, dt=0.05, var=400.0)
    np.testing.assert_allclose(noise[np.ix_([0, 2], [0, 2])], lin, atol=1e-15)
    np.testing.assert_allclose(noise[np.ix_([1, 3], [1, 3])], lin, atol=1e-15)
    np.testing.assert_allclose(noise[np.ix_([4, 5], [4, 5])], yaw, atol=1e-15)
    assert noise[0, 1] == noise[0, 4] == noise[2, 5] == 0.0
    assert np.all(np.linalg.eigvalsh(noise) >= -1e-12)  # singular by construction


def test_nearest_branch_and_corner_consistency():
    assert nearest_branch(-3.1, 3.1) == pytest.approx(2 * math.pi - 3.1)
    assert nearest_branch(0.1, 4 * math.pi) == pytest.approx(4 * math.pi + 0.1)
    assert corners_consistent(ID_TABLE[5], 5)
    assert corners_consistent(hidden(5, 0), 5)
    assert not corners_consistent(ID_TABLE[9], 5)
    # ID 0 and 1 differ only in the front-left dot: hiding it leaves both consistent.
    assert corners_consistent(hidden(0, 0), 1) and corners_consistent(hidden(1, 0), 0)


# ------------------------------------------------------------------ behaviour


def test_bridges_a_gap_of_several_frames_with_small_error_growth():
    rng = np.random.default_rng(1)
    robot = Mover(rng)
    tracker = RobotTracker()
    steady_errors, gap_errors, steady = [], [], ([], [], [])
    for k in range(100):
        t = k * PERIOD_S
        seen = not 60 <= k < 70
        dets = [detection("blue", 3, *robot.measure(t))] if seen else []
        r = only(tracker.update(frame(k, dets)))
        x, y, th = robot.truth(t)
        err = math.hypot(r.x_m - x, r.y_m - y)
        if 40 <= k < 60:
            steady_errors.append(err)
            for errors, e in zip(steady, (r.x_m - x, r.y_m - y, wrap(r.theta_rad - th)),
                                 strict=True):
                errors.append(e)
            assert r.frames_missed == 0 and r.confidence == pytest.approx(1.0)
        elif 60 <= k < 70:
            gap_errors.append(err)
            assert r.frames_missed == k - 59
            assert abs(math.degrees(wrap(r.theta_rad - th))) < 3.0
        elif k >= 70:
            assert r.frames_missed == 0
    assert max(steady_errors) < 0.002
    # Steady state (20 frames of 1 mm / 0.5° noise), regression and bias: measured 1.03 mm,
    # 0.33° (rng seeds 1–10: 0.77–1.25 mm, 0.23–0.49°); |mean| ≤ 0.51 mm in x, 0.59 mm in
    # y, 0.31° in heading (20 correlated frames average little).
    Accuracy(*steady).check(rms_mm=1.5, rms_deg=0.6, bias_mm=1.0, bias_deg=0.45)
    # Ten frames (167 ms, 186 mm of travel at 1.1 m/s): the coasted position drifts
    # by about a centimetre, growing with the gap.
    assert max(gap_errors) < 0.015
    assert gap_errors[0] < 0.004
    confidences = []
    tracker2 = RobotTracker()
    for k in range(30):
        dets = [detection("blue", 3, *robot.measure(k * PERIOD_S))] if k < 20 else []
        confidences.append(only(tracker2.update(frame(k, dets))).confidence)
    assert all(a > b for a, b in itertools.pairwise(confidences[19:]))


def test_time_from_timestamps_not_frame_counts():
    """Frames dropped upstream (no update at all) and irregular intervals still track."""
    rng = np.random.default_rng(2)
    robot = Mover(rng, vx=-1.5, vy=0.8, omega=-2.0)
    tracker = RobotTracker()
    times = np.cumsum(np.concatenate([[0.0], rng.uniform(0.01, 0.03, 40)]))
    for k, t in enumerate(times):
        tracker.update(frame(k, [detection("blue", 3, *robot.measure(float(t)))],
                             t_s=float(t)))
    # Six camera periods later with no frames between, and the robot not seen now:
    t = float(times[-1]) + 6 * PERIOD_S
    r = only(tracker.update(frame(len(times), [], t_s=t)))
    x, y, th = robot.truth(t)
    assert r.frames_missed == 6
    assert math.hypot(r.x_m - x, r.y_m - y) < 0.006
    assert abs(math.degrees(wrap(r.theta_rad - th))) < 1.0
    assert r.vx_mps == pytest.approx(-1.5, abs=0.05) and r.vy_mps == pytest.approx(0.8, abs=0.05)
    assert r.omega_rad_s == pytest.approx(-2.0, abs=0.1)


def test_drops_a_track_after_the_timeout():
    tracker = RobotTracker(timeout_s=0.5)
    for k in range(10):
        tracker.update(frame(k, [detection("yellow", 7, 0.1, 0.2, 0.0)]))
    last_seen = 9 * PERIOD_S
    alive = tracker.update(frame(100, [], t_s=last_seen + 0.49))
    assert len(alive) == 1 and alive[0].frames_missed == round(0.49 / PERIOD_S)
    assert 0.0 < alive[0].confidence < 0.05
    assert tracker.update(frame(101, [], t_s=last_seen + 0.51)) == ()
    # Seen again: a fresh track.
    again = tracker.update(frame(102, [detection("yellow", 7, 1.0, 1.0, 1.0)],
                                 t_s=last_seen + 0.52))
    assert len(again) == 1 and again[0].x_m == pytest.approx(1.0)


def test_recovers_a_robot_with_one_hidden_dot_by_consistency_with_its_track():
    rng = np.random.default_rng(3)
    robot = Mover(rng, vx=0.8, vy=-0.3, omega=0.5)
    other = Mover(rng, x0=0.3, y0=0.0, vx=0.8, vy=-0.3, omega=0.5)   # team mate 30 cm away
    tracker = RobotTracker()
    errors = ([], [], [])
    for k in range(120):
        t = k * PERIOD_S
        if k < 30:
            dets = [detection("blue", 3, *robot.measure(t)),
                    detection("blue", 9, *other.measure(t))]
        else:
            # Both robots lose a dot (a different one each, cycling); only the
            # visible colours and the predicted poses tell them apart.
            slot = k % 4
            dets = [detection("blue", None, *other.measure(t), corners=hidden(9, (slot + 1) % 4)),
                    detection("blue", None, *robot.measure(t), corners=hidden(3, slot))]
        tracked = tracker.update(frame(k, dets))
        r3, r9 = only(tracked, "blue", 3), only(tracked, "blue", 9)
        if k >= 30:
            assert r3.frames_missed == 0 and r9.frames_missed == 0
            assert r3.confidence == pytest.approx(TrackerConfig().recovered_confidence_scale)
            for r, mover in ((r3, robot), (r9, other)):
                x, y, th = mover.truth(t)
                assert math.hypot(r.x_m - x, r.y_m - y) < 0.003
                for e, v in zip(errors, (r.x_m - x, r.y_m - y, wrap(r.theta_rad - th)),
                                strict=True):
                    e.append(v)
    # Regression and bias (90 frames × 2 robots): measured 1.02 mm, 0.34° (rng seeds 3–12:
    # 0.97–1.15 mm, 0.29–0.37°); |mean| ≤ 0.16 mm in x, 0.15 mm in y, 0.05° in heading.
    Accuracy(*errors).check(rms_mm=1.4, rms_deg=0.5, bias_mm=0.4, bias_deg=0.15)


def test_undecoded_detection_inconsistent_or_of_another_team_is_not_used():
    tracker = RobotTracker()
    for k in range(10):
        tracker.update(frame(k, [detection("blue", 5, 0.0, 0.0, 0.0)]))
    wrong_colors = detection("blue", None, 0.0, 0.0, 0.0, corners=hidden(9, 0))
    other_team = detection("yellow", None, 0.0, 0.0, 0.0, corners=hidden(5, 0))
    far = detection("blue", None, 1.0, 0.0, 0.0, corners=hidden(5, 0))
    turned = detection("blue", None, 0.0, 0.0, math.pi / 2, corners=hidden(5, 0))
    for k, det in enumerate((wrong_colors, other_team, far, turned), start=10):
        assert ID_TABLE[5] != ID_TABLE[9]
        r = only(tracker.update(frame(k, [det])), "blue", 5)
        assert r.frames_missed == k - 9


def test_heading_wraps_across_pi_without_jumps():
    rng = np.random.default_rng(4)
    robot = Mover(rng, vx=0.0, vy=0.0, th0=2.5, omega=3.0)   # crosses ±π several times
    tracker = RobotTracker()
    previous = None
    rates, head = [], []
    for k in range(150):
        t = k * PERIOD_S
        r = only(tracker.update(frame(k, [detection("blue", 3, *robot.measure(t))])))
        assert -math.pi <= r.theta_rad < math.pi
        if k >= 20:
            head.append(wrap(r.theta_rad - robot.truth(t)[2]))
            assert abs(math.degrees(head[-1])) < 1.0
            assert abs(wrap(r.theta_rad - previous) - 3.0 * PERIOD_S) < math.radians(1.0)
            rates.append(r.omega_rad_s)
        previous = r.theta_rad
    assert np.mean(rates) == pytest.approx(3.0, abs=0.05)
    assert max(abs(w - 3.0) for w in rates) < 0.5
    # Regression and bias of the heading (130 frames of 0.5° noise): measured 0.35°, mean
    # +0.024° (rng seeds 4–13: 0.28–0.38°, |mean| ≤ 0.075°).
    assert math.degrees(math.sqrt(np.mean(np.square(head)))) < 0.5
    assert abs(math.degrees(np.mean(head))) < 0.2


def test_association_by_identity():
    tracker = RobotTracker()
    robots = {("blue", 1): (0.0, 0.0), ("blue", 2): (0.05, 0.0), ("yellow", 1): (1.0, 1.0)}
    for k in range(20):
        dets = [detection(team, rid, x + 0.01 * k, y, 0.0)
                for (team, rid), (x, y) in robots.items()]
        if k % 2:
            dets.reverse()
        tracked = tracker.update(frame(k, dets))
        assert [(r.team, r.robot_id) for r in tracked] == sorted(robots)
        for r in tracked:
            x, y = robots[(r.team, r.robot_id)]
            assert math.hypot(r.x_m - x - 0.01 * k, r.y_m - y) < 0.002


def test_duplicate_identity_keeps_the_detection_nearest_the_prediction():
    tracker = RobotTracker()
    for k in range(20):
        tracker.update(frame(k, [detection("blue", 4, 0.5, 0.5, 0.0)]))
    # A misread far away, listed first and more confident: ignored.
    r = only(tracker.update(frame(20, [detection("blue", 4, -1.5, 0.8, 2.0, confidence=1.0),
                                       detection("blue", 4, 0.501, 0.5, 0.0, confidence=0.6)])),
             "blue", 4)
    assert r.x_m == pytest.approx(0.501, abs=0.002) and r.frames_missed == 0
    # Only the far one, once: coast.
    r = only(tracker.update(frame(21, [detection("blue", 4, -1.5, 0.8, 2.0)])), "blue", 4)
    assert r.frames_missed == 1 and r.x_m == pytest.approx(0.5, abs=0.005)


def test_robot_moved_by_hand_is_reacquired_after_a_few_frames():
    tracker = RobotTracker(config=TrackerConfig(reacquire_frames=3))
    for k in range(20):
        tracker.update(frame(k, [detection("blue", 4, 0.5, 0.5, 0.0)]))
    for k in range(20, 23):
        r = only(tracker.update(frame(k, [detection("blue", 4, -1.5, 0.8, 2.0)])), "blue", 4)
    assert r.x_m == pytest.approx(-1.5) and r.theta_rad == pytest.approx(2.0)
    assert r.frames_missed == 0


def test_uncalibrated_detections_raise():
    tracker = RobotTracker()
    raw = RobotDetection("blue", 1, 100.0, 200.0, ID_TABLE[1], 1.0)
    with pytest.raises(ValueError, match="calibrat"):
        tracker.update(frame(0, [raw]))


def test_time_going_backwards_raises_and_bad_arguments():
    tracker = RobotTracker()
    tracker.update(frame(5, []))
    with pytest.raises(ValueError, match="earlier"):
        tracker.update(frame(4, []))
    with pytest.raises(ValueError, match="timeout_s"):
        RobotTracker(timeout_s=0.0)
    with pytest.raises(ValueError, match="gate_m"):
        TrackerConfig(gate_m=-1.0)


def test_reset_and_empty_frames():
    tracker = RobotTracker()
    assert tracker.update(frame(0, [])) == ()
    tracker.update(frame(1, [detection("blue", 0, 0.0, 0.0, 0.0)]))
    tracker.reset()
    assert tracker.update(frame(0, [])) == ()
