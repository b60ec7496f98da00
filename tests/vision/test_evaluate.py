"""Evaluation of poses against truth: rates, errors, false positives, the table."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision.evaluate import evaluate, format_report
from vision.io import PoseRow, TruthRow


def truth_row(frame, team, rid, x, y, theta):
    return TruthRow(frame, frame / 60.0, team, rid, x, y, theta)


def pose_row(frame, team, rid, x, y, theta, confidence=1.0):
    return PoseRow(frame, frame / 60.0, team, rid, x, y, theta, confidence)


def test_rates_errors_and_false_positives():
    truth = [truth_row(k, "blue", 1, 0.0, 0.0, 3.1) for k in range(10)]
    truth += [truth_row(k, "yellow", 2, 1.0, 1.0, 0.0) for k in range(4)]
    poses = []
    for k in range(8):  # blue 1 found in 8 of 10 frames, 3 mm off along x or 4 mm along y
        dx, dy = (0.003, 0.0) if k % 2 else (0.0, 0.004)
        # Heading −3.1 + ... : across ±π the error is 2π − 6.2 − small, not 6.2.
        poses.append(pose_row(k, "blue", 1, dx, dy, -3.1 if k < 4 else 3.12))
    poses += [pose_row(k, "yellow", 2, 1.0, 1.0, 0.0) for k in range(4)]
    poses.append(pose_row(0, "yellow", 9, 0.0, 0.0, 0.0))      # nothing there
    poses.append(pose_row(20, "blue", 1, 0.0, 0.0, 3.1))       # frame without truth

    report = evaluate(poses, truth)
    by_robot = {(r.team, r.robot_id): r.stats for r in report.robots}
    blue = by_robot[("blue", 1)]
    assert (blue.truth_rows, blue.matched, blue.false_positives) == (10, 8, 1)
    assert blue.detection_rate == pytest.approx(0.8)
    assert blue.position_rms_mm == pytest.approx(math.sqrt((9 + 16) / 2), abs=1e-6)
    assert blue.position_max_mm == pytest.approx(4.0, abs=1e-6)
    wrap_err = math.degrees(2 * math.pi - 6.2)
    assert blue.heading_max_deg == pytest.approx(wrap_err, abs=1e-9)
    assert blue.heading_rms_deg == pytest.approx(
        math.sqrt((4 * wrap_err ** 2 + 4 * math.degrees(0.02) ** 2) / 8), abs=1e-9)
    yellow = by_robot[("yellow", 2)]
    assert yellow.detection_rate == 1.0 and yellow.position_max_mm == 0.0
    ghost = by_robot[("yellow", 9)]
    assert ghost.truth_rows == 0 and ghost.false_positives == 1
    assert math.isnan(ghost.detection_rate) and math.isnan(ghost.position_rms_mm)

    overall = report.overall
    assert (overall.truth_rows, overall.matched, overall.false_positives) == (14, 12, 2)
    assert overall.detection_rate == pytest.approx(12 / 14)
    assert overall.heading_max_deg == pytest.approx(wrap_err, abs=1e-9)


def test_duplicate_poses_match_the_most_confident_and_count_the_rest():
    truth = [truth_row(0, "blue", 1, 0.0, 0.0, 0.0)]
    poses = [pose_row(0, "blue", 1, 0.1, 0.0, 0.0, 0.3),
             pose_row(0, "blue", 1, 0.001, 0.0, 0.0, 0.9)]
    s = evaluate(poses, truth).overall
    assert s.matched == 1 and s.false_positives == 1
    assert s.position_max_mm == pytest.approx(1.0)


def test_duplicate_truth_rows_are_an_error():
    row = truth_row(0, "blue", 1, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="two rows"):
        evaluate([], [row, row])


def test_random_errors_have_the_expected_rms():
    rng = np.random.default_rng(11)
    n = 2000
    truth = [truth_row(k, "blue", 0, 0.0, 0.0, 0.0) for k in range(n)]
    ex, ey = rng.normal(0, 0.002, n), rng.normal(0, 0.002, n)
    eth = rng.normal(0, math.radians(0.5), n)
    poses = [pose_row(k, "blue", 0, ex[k], ey[k], eth[k]) for k in range(n)]
    s = evaluate(poses, truth).overall
    assert s.position_rms_mm == pytest.approx(2.0 * math.sqrt(2), rel=0.05)
    assert s.heading_rms_deg == pytest.approx(0.5, rel=0.05)


def test_empty_inputs_and_table():
    empty = evaluate([], [])
    assert empty.robots == () and empty.overall.truth_rows == 0
    text = format_report(empty)
    assert "overall" in text and "—" in text
    report = evaluate([pose_row(0, "blue", 3, 0.001, 0.0, 0.0)],
                      [truth_row(0, "blue", 3, 0.0, 0.0, 0.0),
                       truth_row(1, "blue", 3, 0.0, 0.0, 0.0)])
    lines = format_report(report).splitlines()
    assert lines[0].split()[:4] == ["robot", "truth", "found", "rate"]
    blue = next(line for line in lines if line.startswith("blue 3"))
    assert blue.split()[2:6] == ["2", "1", "50.0", "1.00"]
    assert lines[-1].startswith("overall")
