"""What every heading estimator shares: the protocol, input checks, counters."""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot_ctrl.compass import corrected_rad
from robot_ctrl.types import SensorSample


@dataclass(frozen=True, slots=True)
class EstimatorDiagnostics:
    """Counters of readings an estimator did not use, since construction.

    Attributes:
        rejected_gyro: gyro readings missing, non-finite or saturated.
        rejected_encoder: wheel-speed readings missing, non-finite, beyond
            the plausible wheel speed, or of the wrong length.
        rejected_compass: compass readings that arrived non-finite.
        gated_encoder: encoder rates dropped as slip (Kalman only).
        gated_compass: compass readings dropped by the innovation gate or
            because motor currents were too high (Kalman only).
    """

    rejected_gyro: int = 0
    rejected_encoder: int = 0
    rejected_compass: int = 0
    gated_encoder: int = 0
    gated_compass: int = 0


def usable_wheel_speeds(speeds_mps: tuple[float, ...] | None, wheel_count: int,
                        limit_mps: float) -> bool:
    """True when a wheel-speed reading has the right length and only finite,
    physically possible values (``|v| ≤ limit_mps``)."""
    if speeds_mps is None or len(speeds_mps) != wheel_count:
        return False
    for v in speeds_mps:
        if v is None or not (math.isfinite(v) and abs(v) <= limit_mps):
            return False
    return True


class HeadingEstimator:
    """Base of the estimators: ``reset(heading_rad)`` / ``update(sample) -> heading_rad``.

    Subclasses implement :meth:`reset` and :meth:`update`; this class owns
    the counters and the checks that keep bad readings out of the state.
    """

    def __init__(self, wheel_count: int, gyro_range_rad_s: float = math.inf,
                 wheel_speed_limit_mps: float = 10.0) -> None:
        self._wheel_count = wheel_count
        self._wheel_limit = wheel_speed_limit_mps
        self.compass_deviation: tuple[float, ...] = ()  # see robot_ctrl.compass
        self._gyro_limit = 0.99 * gyro_range_rad_s
        self._motor_current_a = 0.0
        self.rejected_gyro = 0
        self.rejected_encoder = 0
        self.rejected_compass = 0
        self.gated_encoder = 0
        self.gated_compass = 0
        self.heading_rad = 0.0
        self.rate_rad_s = 0.0

    @property
    def wheel_count(self) -> int:
        """Number of wheels the estimator expects readings from."""
        return self._wheel_count

    def reset(self, heading_rad: float) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def update(self, sample: SensorSample) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def observe_motor_current(self, total_current_a: float) -> None:
        """Tell the estimator the robot's present total motor current, A.

        Motor currents disturb the magnetic field at the compass; estimators
        that model this (Kalman) distrust the compass accordingly.
        """
        if math.isfinite(total_current_a):
            self._motor_current_a = abs(total_current_a)

    @property
    def diagnostics(self) -> EstimatorDiagnostics:
        """Snapshot of the rejection counters."""
        return EstimatorDiagnostics(self.rejected_gyro, self.rejected_encoder,
                                    self.rejected_compass, self.gated_encoder,
                                    self.gated_compass)

    def _check_reset(self, heading_rad: float) -> float:
        if not math.isfinite(heading_rad):
            raise ValueError(f"heading_rad: must be finite, got {heading_rad!r}")
        return heading_rad

    def _gyro(self, sample: SensorSample) -> float | None:
        """The gyro rate if usable, else None (and counted)."""
        g = sample.gyro_rad_s
        if g is None or not math.isfinite(g) or abs(g) >= self._gyro_limit:
            self.rejected_gyro += 1
            return None
        return g

    def _wheels(self, sample: SensorSample) -> tuple[float, ...] | None:
        """The wheel speeds if usable, else None (and counted)."""
        ws = sample.wheel_speeds_mps
        if not usable_wheel_speeds(ws, self._wheel_count, self._wheel_limit):
            self.rejected_encoder += 1
            return None
        return ws

    def _compass(self, sample: SensorSample) -> float | None:
        """The compass heading if a finite one arrived, else None.

        ``None`` is the normal state between compass samples and is not
        counted; a non-finite value, or one beyond ±2π (no heading), is.
        """
        c = sample.compass_rad
        if c is None:
            return None
        if not (math.isfinite(c) and abs(c) <= 2.0 * math.pi):
            self.rejected_compass += 1
            return None
        return corrected_rad(c, self.compass_deviation)
