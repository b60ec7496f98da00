"""Vision accuracy against ground truth: detection rate, position and heading errors.

Poses and truth rows are matched by (frame, team, robot_id). For each robot
and over all robots:

* detection rate = truth rows with a matching pose / truth rows;
* position error ``‖(x, y)_pose − (x, y)_truth‖``: RMS and maximum, mm;
* heading error ``wrap(θ_pose − θ_truth)``: RMS and maximum of its magnitude, deg;
* false positives = poses whose (frame, team, robot_id) has no truth row
  (a second pose of one key counts as a false positive too; the first of
  the highest confidence is the one matched).

Errors over no matched rows are NaN (shown as "—" by :func:`format_report`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from robot_ctrl.angles import wrap
from vision.io import PoseRow, TruthRow


@dataclass(frozen=True, slots=True)
class ErrorStats:
    """Accuracy of one robot, or of all robots together.

    Attributes:
        truth_rows: truth rows (frames in which the robot really was there).
        matched: truth rows with a pose of the same (frame, team, robot_id).
        false_positives: poses without a truth row.
        detection_rate: matched / truth_rows (NaN without truth rows).
        position_rms_mm, position_max_mm: position error over matched rows, mm.
        heading_rms_deg, heading_max_deg: wrapped heading error magnitude, deg.
    """

    truth_rows: int
    matched: int
    false_positives: int
    detection_rate: float
    position_rms_mm: float
    position_max_mm: float
    heading_rms_deg: float
    heading_max_deg: float


@dataclass(frozen=True, slots=True)
class RobotStats:
    """:class:`ErrorStats` of one robot identity."""

    team: str
    robot_id: int
    stats: ErrorStats


@dataclass(frozen=True, slots=True)
class EvaluationReport:
    """Per robot (sorted by team, ID) and overall accuracy."""

    robots: tuple[RobotStats, ...]
    overall: ErrorStats


class _Accumulator:
    __slots__ = ("false_positives", "heading_deg", "matched", "position_mm", "truth_rows")

    def __init__(self) -> None:
        self.truth_rows = 0
        self.matched = 0
        self.false_positives = 0
        self.position_mm: list[float] = []
        self.heading_deg: list[float] = []

    def stats(self) -> ErrorStats:
        def rms(values: list[float]) -> float:
            return math.sqrt(sum(v * v for v in values) / len(values)) if values else math.nan

        return ErrorStats(
            truth_rows=self.truth_rows, matched=self.matched,
            false_positives=self.false_positives,
            detection_rate=self.matched / self.truth_rows if self.truth_rows else math.nan,
            position_rms_mm=rms(self.position_mm),
            position_max_mm=max(self.position_mm, default=math.nan),
            heading_rms_deg=rms(self.heading_deg),
            heading_max_deg=max(self.heading_deg, default=math.nan))


def evaluate(poses: Iterable[PoseRow], truth: Iterable[TruthRow]) -> EvaluationReport:
    """Compare poses with truth by (frame, team, robot_id) (see the module docstring)."""
    by_key: dict[tuple[int, str, int], PoseRow] = {}
    per_robot: dict[tuple[str, int], _Accumulator] = {}
    overall = _Accumulator()

    def acc(team: str, robot_id: int) -> _Accumulator:
        return per_robot.setdefault((team, robot_id), _Accumulator())

    for pose in poses:
        key = (pose.frame, pose.team, pose.robot_id)
        kept = by_key.get(key)
        if kept is None or pose.confidence > kept.confidence:
            by_key[key] = pose
        if kept is not None:  # one of the two is a duplicate
            acc(pose.team, pose.robot_id).false_positives += 1
            overall.false_positives += 1

    seen: set[tuple[int, str, int]] = set()
    for row in truth:
        key = (row.frame, row.team, row.robot_id)
        if key in seen:
            raise ValueError(f"truth has two rows for frame {row.frame}, {row.team} "
                             f"robot {row.robot_id}")
        seen.add(key)
        a = acc(row.team, row.robot_id)
        a.truth_rows += 1
        overall.truth_rows += 1
        pose = by_key.get(key)
        if pose is None:
            continue
        position_mm = 1000.0 * math.hypot(pose.x_m - row.x_m, pose.y_m - row.y_m)
        heading_deg = abs(math.degrees(wrap(pose.theta_rad - row.theta_rad)))
        for target in (a, overall):
            target.matched += 1
            target.position_mm.append(position_mm)
            target.heading_deg.append(heading_deg)

    for key, pose in by_key.items():
        if key not in seen:
            acc(pose.team, pose.robot_id).false_positives += 1
            overall.false_positives += 1

    robots = tuple(RobotStats(team, robot_id, a.stats())
                   for (team, robot_id), a in sorted(per_robot.items()))
    return EvaluationReport(robots=robots, overall=overall.stats())


def _cell(value: float, fmt: str) -> str:
    return "—" if math.isnan(value) else format(value, fmt)


def format_report(report: EvaluationReport) -> str:
    """A fixed-width table: one line per robot, then the overall line."""
    header = (f"{'robot':<10} {'truth':>6} {'found':>6} {'rate':>7} {'pos rms':>8} "
              f"{'pos max':>8} {'hdg rms':>8} {'hdg max':>8} {'false+':>6}")
    units = f"{'':<10} {'rows':>6} {'rows':>6} {'%':>7} {'mm':>8} {'mm':>8} {'deg':>8} {'deg':>8}"

    def line(name: str, s: ErrorStats) -> str:
        rate = _cell(100.0 * s.detection_rate, ".1f")
        return (f"{name:<10} {s.truth_rows:>6d} {s.matched:>6d} {rate:>7} "
                f"{_cell(s.position_rms_mm, '.2f'):>8} {_cell(s.position_max_mm, '.2f'):>8} "
                f"{_cell(s.heading_rms_deg, '.2f'):>8} {_cell(s.heading_max_deg, '.2f'):>8} "
                f"{s.false_positives:>6d}")

    lines = [header, units.rstrip()]
    lines += [line(f"{r.team} {r.robot_id}", r.stats) for r in report.robots]
    lines.append("-" * len(header))
    lines.append(line("overall", report.overall))
    return "\n".join(lines)
