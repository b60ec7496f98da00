"""The paper's method: rate fusion (eq. 3) and the complementary filter (eq. 5)."""

from __future__ import annotations

import math

from robot_ctrl.angles import wrap
from robot_ctrl.estimators.base import EstimatorDiagnostics, HeadingEstimator
from robot_ctrl.kinematics import OmniKinematics
from robot_ctrl.types import SensorSample


def inverse_variance_weights(sigmas: tuple[float, ...]) -> tuple[float, ...]:
    """Eq. 3: optimal weights of independent measurements of one quantity.

    ``wi = λ / (2σi²)``, ``λ = 2 / Σj(1/σj²)``, so ``Σ wi = 1`` and the fused
    variance is ``1 / Σ(1/σi²)``, below every input's.
    """
    if not sigmas or any(not (math.isfinite(s) and s > 0) for s in sigmas):
        raise ValueError(f"sigmas: must be finite and > 0, got {sigmas!r}")
    inv = tuple(1.0 / (s * s) for s in sigmas)
    lam = 2.0 / sum(inv)
    return tuple(lam * i / 2.0 for i in inv)


class GyroEncoderFusion(HeadingEstimator):
    """Yaw rate from gyro and encoders, weighted by inverse variance (eq. 3).

    ``ω = w_gyro·ω_gyro + w_enc·ω_enc`` with the weights of
    :func:`inverse_variance_weights`. When one sensor's reading is unusable
    the other is used alone; when both are, the last fused rate is held.
    :meth:`update` returns the rate in rad/s (this is a rate estimator: the
    heading it keeps is the plain integral, for diagnostics).

    Args:
        kinematics: nominal geometry for the encoder rate (eq. 2).
        gyro_sigma_rad_s: σ of one gyro rate sample.
        encoder_sigma_rad_s: σ of one encoder rate sample.
        dt_s: control period, s.
        gyro_range_rad_s: gyro full scale; saturated readings are not used.
    """

    def __init__(self, kinematics: OmniKinematics, gyro_sigma_rad_s: float,
                 encoder_sigma_rad_s: float, dt_s: float, gyro_range_rad_s: float,
                 wheel_speed_limit_mps: float = 10.0) -> None:
        super().__init__(kinematics.wheel_count, gyro_range_rad_s, wheel_speed_limit_mps)
        self._kin = kinematics
        self._dt = dt_s
        self.weight_gyro, self.weight_encoder = inverse_variance_weights(
            (gyro_sigma_rad_s, encoder_sigma_rad_s))

    def reset(self, heading_rad: float) -> None:
        self.heading_rad = wrap(self._check_reset(heading_rad))
        self.rate_rad_s = 0.0

    def update(self, sample: SensorSample) -> float:
        gyro = self._gyro(sample)
        ws = self._wheels(sample)
        if gyro is not None and ws is not None:
            # ω = w_g·ω_g + w_e·ω_e  (eq. 3)
            self.rate_rad_s = (self.weight_gyro * gyro
                               + self.weight_encoder * self._kin.yaw_rate(ws))
        elif gyro is not None:
            self.rate_rad_s = gyro
        elif ws is not None:
            self.rate_rad_s = self._kin.yaw_rate(ws)
        self.heading_rad = wrap(self.heading_rad + self._dt * self.rate_rad_s)
        return self.rate_rad_s


class ComplementaryHeading(HeadingEstimator):
    """Complementary filter of fused rate and compass heading (eq. 4, 5).

    ``θ̂(s) = K/(s+K)·θmag(s) + s/(s+K)·ω(s)/s``; in time
    ``dθ̂/dt = K·(θmag − θ̂) + ω``, solved by forward difference at the
    control rate::

        θ̂⁻[k] = θ̂[k-1] + dt·ω[k]                 ω[k]: rate over the period just ended
        e[k]  = wrap(θmag[k] − θ̂⁻[k])  when a compass sample arrives, else e[k-1]
        θ̂[k]  = θ̂⁻[k] + dt·K·e[k]

    The error compares the compass with the heading at the same instant
    (the rate of the period that just ended is integrated first); comparing
    with θ̂[k-1] instead would add a lag of ω·dt to the steady-state error.

    The compass runs slower than the loop (20 Hz vs 140 Hz), so its error is
    computed only when a sample arrives and held in between (zero-order
    hold), as the paper does. A held error expires after ``hold_max_s``
    (default three compass periods) so a compass that stops answering does
    not keep pulling the heading. Cut-off ``fr = K/2π``.

    Args:
        rate: the rate source (eq. 3).
        gain_per_s: K, 1/s.
        dt_s: control period, s.
        hold_max_s: longest time an error is held without a new sample, s.
    """

    def __init__(self, rate: GyroEncoderFusion, gain_per_s: float, dt_s: float,
                 hold_max_s: float = 0.15) -> None:
        # Gyro and encoder readings are checked (and counted) by the rate source;
        # this filter checks only the compass.
        super().__init__(rate.wheel_count)
        self._rate = rate
        self._k = gain_per_s
        self._dt = dt_s
        self._hold_steps = max(1, round(hold_max_s / dt_s))
        self._error_rad = 0.0
        self._error_age = self._hold_steps

    @property
    def gain_per_s(self) -> float:
        """K, 1/s."""
        return self._k

    @property
    def rate_source(self) -> GyroEncoderFusion:
        """The eq. 3 rate fusion feeding this filter."""
        return self._rate

    def reset(self, heading_rad: float) -> None:
        self.heading_rad = wrap(self._check_reset(heading_rad))
        self._rate.reset(heading_rad)
        self.rate_rad_s = 0.0
        self._error_rad = 0.0
        self._error_age = self._hold_steps

    def update(self, sample: SensorSample) -> float:
        omega = self._rate.update(sample)
        self.rate_rad_s = omega
        predicted = self.heading_rad + self._dt * omega
        compass = self._compass(sample)
        if compass is not None:
            self._error_rad = wrap(compass - predicted)
            self._error_age = 0
        elif self._error_age < self._hold_steps:
            self._error_age += 1
        if self._error_age >= self._hold_steps:
            self._error_rad = 0.0
        # θ̂[k] = θ̂⁻[k] + dt·K·e   (eq. 5, forward difference)
        self.heading_rad = wrap(predicted + self._dt * self._k * self._error_rad)
        return self.heading_rad

    @property
    def diagnostics(self) -> EstimatorDiagnostics:
        """Counters; gyro and encoder rejections are counted by the rate source."""
        inner = self._rate.diagnostics
        return EstimatorDiagnostics(inner.rejected_gyro, inner.rejected_encoder,
                                    self.rejected_compass)
