"""World-model filters on observations: what the team AI computes from positions alone.

:class:`LineFitVelocity` turns a stream of noisy positions (a robot's x, y or
its heading; the ball) into a velocity, as a team does with the detections
SSL-Vision sends. It needs no simulator; the simulator-backed world models
that feed it (truth + noise + latency, rendered camera + vision) belong to the
harness that runs matches.

Velocities come from a least-squares line through the last N noisy
positions: for N equally spaced frames the slope's σ is
``σ_p / (T·√(N(N²−1)/12))``, 0.038 m/s for N = 5, σ_p = 2 mm, T = 1/60 s;
its lag is (N−1)/2 frames. A measurement that leaves the fitted line by more
than the gate (a kick, a collision) restarts the fit from the last two
points, so a kicked ball's speed is right after two frames instead of N.
"""

from __future__ import annotations

import math
from collections import deque

from robot_ctrl import wrap


class LineFitVelocity:
    """Velocity of a point from a least-squares line through its last N positions.

    With times ``t_i`` and positions ``p_i`` (i = 1..n ≤ N) the slope is

        v = Σ (t_i − t̄)(p_i − p̄) / Σ (t_i − t̄)²

    per coordinate. Before a new sample enters, it is compared with the
    line's prediction ``p̄ + v·(t − t̄)``; a miss by more than ``gate`` (m, or
    rad for an angle) keeps only the previous sample, so a kick or a bump
    restarts the fit. ``angle=True`` unwraps the coordinate (a heading).
    """

    __slots__ = ("_angle", "_fit_cache", "_gate", "_n", "_t", "_x", "_y")

    def __init__(self, window: int, gate: float, angle: bool = False) -> None:
        self._n = window
        self._gate = gate
        self._angle = angle
        self._t: deque[float] = deque(maxlen=window)
        self._x: deque[float] = deque(maxlen=window)
        self._y: deque[float] = deque(maxlen=window)
        self._fit_cache: tuple[float, float, float, float, float] | None = None

    def _fit(self) -> tuple[float, float, float, float, float]:
        """(t̄, x̄, ȳ, vx, vy) of the samples held."""
        ts, xs, ys = self._t, self._x, self._y
        n = len(ts)
        tm = sum(ts) / n
        xm = sum(xs) / n
        ym = sum(ys) / n
        stt = stx = sty = 0.0
        for t, x, y in zip(ts, xs, ys, strict=True):
            dt = t - tm
            stt += dt * dt
            stx += dt * (x - xm)
            sty += dt * (y - ym)
        if stt <= 0.0:
            return tm, xm, ym, 0.0, 0.0
        return tm, xm, ym, stx / stt, sty / stt

    def update(self, t_s: float, x: float, y: float = 0.0) -> tuple[float, float, float]:
        """Add a sample at ``t_s``; returns ``(x_stored, vx, vy)``: x as stored (unwrapped
        for an angle) and the fitted velocity (0, 0 with a single sample)."""
        ts = self._t
        if ts and self._angle:
            x = self._x[-1] + wrap(x - self._x[-1])
        if len(ts) >= 2 and self._fit_cache is not None:
            tm, xm, ym, vx, vy = self._fit_cache
            dt = t_s - tm
            if math.hypot(x - (xm + vx * dt), y - (ym + vy * dt)) > self._gate:
                lt, lx, ly = ts[-1], self._x[-1], self._y[-1]
                ts.clear()
                self._x.clear()
                self._y.clear()
                ts.append(lt)
                self._x.append(lx)
                self._y.append(ly)
        ts.append(t_s)
        self._x.append(x)
        self._y.append(y)
        if len(ts) < 2:
            self._fit_cache = None
            return x, 0.0, 0.0
        fit = self._fit_cache = self._fit()
        return x, fit[3], fit[4]

    def reset(self) -> None:
        """Forget every sample."""
        self._t.clear()
        self._x.clear()
        self._y.clear()
        self._fit_cache = None


__all__ = ["LineFitVelocity"]
