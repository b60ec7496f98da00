"""PID with output limits, anti-windup and derivative on measurement."""

from __future__ import annotations

import math


class PID:
    """Discrete PID for a loop at a fixed period.

    ``u[k] = kp·e[k] + I[k] − kd·ḋ[k]``, clamped to ``[-output_limit, output_limit]``,
    where

    * ``I[k] = I[k-1] + ki·dt·e[k]``, bounded by ``integral_limit``, and only
      advanced when the output is not saturated or the error drives it back
      out of saturation (conditional integration: no wind-up), and only while
      ``|e| < integral_band`` (integral separation: a large step is handled
      by P and D alone, so the integral does not charge during the approach
      and bleed off slowly afterwards);
    * ``ḋ[k]`` is the rate of change of the *measurement*, not the error, so
      a step of the target gives no derivative kick; low-passed as
      ``ḋ[k] = ḋ[k-1] + α·((y[k] − y[k-1])/dt − ḋ[k-1])``, ``α = dt/(τ + dt)``.

    The caller forms the error (for headings: through the one wrap function,
    or on the unwrapped reference for targets beyond ±π).
    """

    def __init__(self, kp: float, ki: float, kd: float, dt_s: float, output_limit: float,
                 integral_limit: float, derivative_tau_s: float = 0.0,
                 integral_band: float = math.inf) -> None:
        for name, value in (("kp", kp), ("ki", ki), ("kd", kd), ("integral_limit", integral_limit),
                            ("derivative_tau_s", derivative_tau_s)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name}: must be finite and >= 0, got {value!r}")
        if not integral_band > 0.0:
            raise ValueError(f"integral_band: must be > 0, got {integral_band!r}")
        for name, value in (("dt_s", dt_s), ("output_limit", output_limit)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name}: must be finite and > 0, got {value!r}")
        self.kp, self.ki, self.kd = kp, ki, kd
        self.dt_s = dt_s
        self.output_limit = output_limit
        self.integral_limit = integral_limit
        self.integral_band = integral_band
        self._alpha = dt_s / (derivative_tau_s + dt_s)
        self.integral = 0.0
        self.derivative = 0.0
        self._previous: float | None = None

    def reset(self, measurement: float | None = None) -> None:
        """Clear the integral and derivative; optionally seed the last measurement."""
        self.integral = 0.0
        self.derivative = 0.0
        self._previous = measurement

    def step(self, error: float, measurement: float) -> float:
        """One period: error and measurement in, bounded output out."""
        if self._previous is not None:
            raw = (measurement - self._previous) / self.dt_s
            self.derivative += self._alpha * (raw - self.derivative)
        self._previous = measurement
        unclamped = self.kp * error + self.integral - self.kd * self.derivative
        lim = self.output_limit
        saturated_high = unclamped > lim
        saturated_low = unclamped < -lim
        winding = (saturated_high and error > 0.0) or (saturated_low and error < 0.0)
        if not winding and abs(error) < self.integral_band:
            il = self.integral_limit
            self.integral = min(il, max(-il, self.integral + self.ki * self.dt_s * error))
        out = self.kp * error + self.integral - self.kd * self.derivative
        return min(lim, max(-lim, out))
