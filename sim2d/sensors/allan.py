"""The overlapping Allan deviation: the statistic that characterises a sensor's noise.

For rate samples ``y[0..N−1]`` at period τ₀, with the integrated angle
``x[j] = τ₀ · Σ_{i<j} y[i]`` (``x[0] = 0``) and ``τ = m·τ₀``::

    σ²(τ) = 1 / (2 τ² (N + 1 − 2m)) · Σ_{j=0}^{N−2m} (x[j+2m] − 2 x[j+m] + x[j])²

(IEEE Std 952 / 1554 overlapping estimator). White rate noise of density N
gives σ(τ) = N/√τ; rate random walk K gives σ(τ) = K·√(τ/3).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["allan_deviation"]


def allan_deviation(
    samples: ArrayLike, sample_period_s: float, taus_s: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Overlapping Allan deviation of rate samples.

    Args:
        samples: rate samples (any unit u, e.g. rad/s), shape (N,) or (N, k) for k
            independent series along axis 0.
        sample_period_s: sample period τ₀ (s), > 0.
        taus_s: averaging times (s), each rounded to the nearest multiple
            m·τ₀ with ``1 <= m <= N // 2``.

    Returns:
        ``(taus_used_s, adev)``: the averaging times actually used (s), shape
        (T,), and the Allan deviations (u), shape (T,) or (T, k).

    Raises:
        ValueError: for a bad period, too few samples or an averaging time out
            of range.
    """
    if not (math.isfinite(sample_period_s) and sample_period_s > 0.0):
        raise ValueError(f"sample_period_s must be finite and > 0, got {sample_period_s!r}")
    y = np.asarray(samples, dtype=np.float64)
    if y.ndim not in (1, 2):
        raise ValueError(f"samples must be 1-D or 2-D, got shape {y.shape}")
    n = y.shape[0]
    if n < 2:
        raise ValueError(f"samples must hold at least 2 samples along axis 0, got {n}")
    taus = np.atleast_1d(np.asarray(taus_s, dtype=np.float64))
    if taus.ndim != 1 or not np.all(np.isfinite(taus)):
        raise ValueError("taus_s must be a finite scalar or 1-D array")
    m_values = np.rint(taus / sample_period_s).astype(np.int64)
    if np.any(m_values < 1) or np.any(m_values > n // 2):
        raise ValueError(
            f"taus_s must lie in [{sample_period_s}, {(n // 2) * sample_period_s}] s "
            f"for {n} samples, got {taus.tolist()}"
        )
    # x[j] = τ₀·Σ_{i<j} y[i]; the mean is removed first for numerical accuracy
    # (a constant rate adds a linear term that the second difference cancels).
    x = np.zeros((n + 1, *y.shape[1:]))
    np.cumsum((y - y.mean(axis=0)) * sample_period_s, axis=0, out=x[1:])
    adev = np.empty((m_values.size, *y.shape[1:]))
    for row, m in enumerate(m_values.tolist()):
        tau = m * sample_period_s
        count = n + 1 - 2 * m
        # d[j] = x[j+2m] − 2 x[j+m] + x[j]
        d = x[2 * m :] - 2.0 * x[m : m + count] + x[:count]
        adev[row] = np.sqrt(np.sum(d * d, axis=0) / (2.0 * tau * tau * count))
    return m_values * sample_period_s, adev
