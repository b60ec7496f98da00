"""The theory beside `smallsize sweep k`: the heading error a complementary filter of
gain K leaves on a robot at rest, from the sensor parameters alone.

Error model (derivation). Eq. 3 weights the rates with the estimator's
configured σ's (``EstimatorConfig.gyro_noise_rad_s`` σg,
``encoder_rate_noise_rad_s`` σe)::

    w_g = σe² / (σg² + σe²),   w_e = σg² / (σg² + σe²)          (≈ 0.92, 0.08)
    ω̂ − ω = w_g·(b + b_rw + n_g) + w_e·(ω_enc − ω)

For a robot at rest ``ω_enc − ω`` is count quantisation, whose integral is
bounded by a count per wheel (< 0.02° of heading), and the scale errors act on the
tiny true rotation only (``(w_g·s + w_e·ε)·Δθ``, < 1 % of the error), so
the filter sees an effective gyro with::

    N_eff = w_g·N      b_eff = w_g·b      (N: GyroParams.noise_density_rad_s_rthz)

With the compass reading ``θ + v + c`` (v: noise of σm per sample at
fc = 20 Hz, including the quantum q as q²/12; c: the offset of the motor
current field), eq. 5 gives for the error e = θ̂ − θ::

    de/dt = −K·e + K·(v + c) + w_g·(b + b_rw + n_g)

Steady state, continuous time (DESIGN.md §4, plus the drift side)::

    σ²(K) = N_eff²/(2K) + K·σm²/(2fc) + (w_g/K)²·(σb² + K_rw²·t̄) [+ σc²]
    K*    = N_eff·√fc / σm                   (minimum of the noise terms alone)

σb: turn-on bias std, K_rw: bias random walk, t̄: mean time of the window
(the random-walk bias has variance K_rw²·t).

Exact for this run: the robot starts with e = 0, and the compass error is
computed at 20 Hz and held for the 7 control periods in between, so at high
K the per-sample gain K/fc is no longer small (1.5 at K = 30 /s) and the
continuous formula underestimates the compass term. :func:`run_error_budget`
therefore propagates the covariance of x = (e, h, b, b_rw, c) through the
estimator's own difference equations at 140 Hz (T), ``h`` the held compass
error::

    b_rw⁺ = b_rw + K_rw·√T·w1,      g = b + b_rw⁺ + (N/√T)·w2
    e⁻    = e + T·w_g·g
    h⁺    = σm·v + c − e⁻   (compass period)   |   h⁺ = h   (otherwise)
    e⁺    = e⁻ + T·K·h⁺

from P0 = diag(0, 0, σb², 0, σc²) and averages E[e²] over the measured window.
The motor-current term is the one input that is not a sensor parameter: the
compass sees ``k·I·u`` (k = ``disturbance_ut_per_a``, u a random body-frame
direction), a heading offset ``c ≈ (k·I/B_h)·sin ψ`` with ψ uniform, so
``σc² = ½·(k/B_h)²·Ī²`` with Ī the robots' mean total motor current measured
over the window (≈ 0.15–0.25 A standing still: the wheel loops hold against
stiction). Like deviation it passes through unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_ctrl import EstimatorConfig
from robot_ctrl.estimators import inverse_variance_weights
from sim2d import SensorSuite
from sim2d.clock import Periodic


@dataclass(frozen=True)
class FusionErrorModel:
    """Sensor figures as the complementary filter sees them (module docstring, SI units).

    Attributes:
        gyro_noise_density_rad_s_rthz: the gyro's white rate noise N, rad/s/√Hz.
        gyro_bias_std_rad_s: turn-on bias std σb, rad/s.
        gyro_bias_walk_rad_s_rts: bias random walk K_rw, rad/s/√s.
        weight_gyro, weight_encoder: eq. 3 weights the estimator uses.
        compass_noise_rad: σm of one compass heading (field noise and q²/12), rad.
        compass_period_s: Tc = 1/fc, s.
        control_period_s: T, the estimator's (and gyro's) period, s.
        compass_current_rad_per_a: k/B_h, heading offset per ampere of total
            motor current when the field of the currents is perpendicular, rad/A.
    """

    gyro_noise_density_rad_s_rthz: float
    gyro_bias_std_rad_s: float
    gyro_bias_walk_rad_s_rts: float
    weight_gyro: float
    weight_encoder: float
    compass_noise_rad: float
    compass_period_s: float
    control_period_s: float
    compass_current_rad_per_a: float

    @classmethod
    def from_sensors(cls, sensors: SensorSuite, estimator: EstimatorConfig) -> FusionErrorModel:
        """Read the simulator's sensor parameters and the estimator's eq. 3 weights."""
        gyro, compass = sensors.gyro, sensors.compass
        w_g, w_e = inverse_variance_weights((estimator.gyro_noise_rad_s,
                                             estimator.encoder_rate_noise_rad_s))
        return cls(gyro.noise_density_rad_s_rthz, gyro.turn_on_bias_std_rad_s,
                   gyro.bias_random_walk_rad_s_rts, w_g, w_e, compass.heading_noise_std_rad,
                   compass.sample_period_s, gyro.sample_period_s,
                   compass.disturbance_ut_per_a / compass.horizontal_field_ut)

    @property
    def effective_noise_density_rad_s_rthz(self) -> float:
        """N_eff = w_g·N, rad/s/√Hz: the fused rate's random walk."""
        return self.weight_gyro * self.gyro_noise_density_rad_s_rthz

    @property
    def compass_rate_hz(self) -> float:
        """fc, Hz."""
        return 1.0 / self.compass_period_s

    @property
    def steps_per_compass(self) -> int:
        """Control periods per compass sample (7)."""
        return round(self.compass_period_s / self.control_period_s)


def noise_error_rad(k_per_s: float, model: FusionErrorModel) -> float:
    """Noise terms alone, steady state: ``√(N_eff²/(2K) + K·σm²/(2fc))``, rad."""
    n_eff = model.effective_noise_density_rad_s_rthz
    return math.sqrt(n_eff ** 2 / (2.0 * k_per_s)
                     + k_per_s * model.compass_noise_rad ** 2 * model.compass_period_s / 2.0)


def steady_state_error_rad(k_per_s: float, model: FusionErrorModel, mean_time_s: float) -> float:
    """DESIGN.md §4 with the drift side, continuous time, rad::

        σ = √(N_eff²/(2K) + K·σm²/(2fc) + (w_g/K)²·(σb² + K_rw²·t̄))
    """
    drift2 = (model.weight_gyro / k_per_s) ** 2 * (
        model.gyro_bias_std_rad_s ** 2 + model.gyro_bias_walk_rad_s_rts ** 2 * mean_time_s)
    return math.sqrt(noise_error_rad(k_per_s, model) ** 2 + drift2)


def noise_optimal_k_per_s(model: FusionErrorModel) -> float:
    """K* = N_eff·√fc / σm, 1/s: the minimum of :func:`noise_error_rad`."""
    return (model.effective_noise_density_rad_s_rthz * math.sqrt(model.compass_rate_hz)
            / model.compass_noise_rad)


@dataclass(frozen=True)
class ErrorBudget:
    """Expected RMS error over a run's window, by source (rad); they add in quadrature.

    Attributes:
        noise_rad: gyro white noise and compass noise.
        drift_rad: gyro turn-on bias and bias random walk.
        current_rad: compass offset of the motor-current field.
    """

    noise_rad: float
    drift_rad: float
    current_rad: float

    @property
    def total_rad(self) -> float:
        """√(noise² + drift² + current²), rad."""
        return math.sqrt(self.noise_rad ** 2 + self.drift_rad ** 2 + self.current_rad ** 2)


def _window_mean_square(k: np.ndarray, model: FusionErrorModel, steps: int, first_step: int,
                        p0_diag: np.ndarray, noise_std: tuple[float, float, float]) -> np.ndarray:
    """E[e²] averaged over steps first_step … steps−1 (module docstring's recursion).

    State x = (e, h, b, b_rw, c); inputs w = (w1, w2, v) with the given stds.
    ``k`` and ``p0_diag`` are per K, shapes (nk,) and (nk, 5).
    """
    nk = k.shape[0]
    t = model.control_period_s
    wg = model.weight_gyro
    s1, s2, sm = noise_std
    tk = t * k
    # e⁻ = e + T·w_g·(b + b_rw) + T·w_g·(s1·w1 + s2·w2)
    pred = np.array([1.0, 0.0, t * wg, t * wg, 0.0])
    pred_in = np.array([t * wg * s1, t * wg * s2, 0.0])
    a_c = np.zeros((nk, 5, 5))
    b_c = np.zeros((nk, 5, 3))
    a_n = np.zeros((nk, 5, 5))
    b_n = np.zeros((nk, 5, 3))
    for a in (a_c, a_n):
        a[:, 2, 2] = a[:, 3, 3] = a[:, 4, 4] = 1.0
    for b in (b_c, b_n):
        b[:, 3, 0] = s1                                   # b_rw⁺ = b_rw + s1·w1
    # Compass period: h⁺ = σm·v + c − e⁻,  e⁺ = (1 − TK)·e⁻ + TK·(σm·v + c)
    a_c[:, 0, :] = (1.0 - tk)[:, None] * pred
    a_c[:, 0, 4] += tk
    b_c[:, 0, :] = (1.0 - tk)[:, None] * pred_in
    b_c[:, 0, 2] += tk * sm
    a_c[:, 1, :] = -pred
    a_c[:, 1, 4] += 1.0
    b_c[:, 1, :] = -pred_in
    b_c[:, 1, 2] += sm
    # Otherwise: h⁺ = h,  e⁺ = e⁻ + TK·h
    a_n[:, 0, :] = pred
    a_n[:, 0, 1] += tk
    b_n[:, 0, :] = pred_in
    a_n[:, 1, 1] = 1.0
    q_c = b_c @ b_c.transpose(0, 2, 1)
    q_n = b_n @ b_n.transpose(0, 2, 1)
    a_ct, a_nt = a_c.transpose(0, 2, 1), a_n.transpose(0, 2, 1)
    p = np.zeros((nk, 5, 5))
    p[:, np.arange(5), np.arange(5)] = p0_diag
    compass = Periodic(model.steps_per_compass)  # in control steps, not ticks
    total = np.zeros(nk)
    for j in range(steps):
        if compass.fires(j):
            p = a_c @ p @ a_ct + q_c
        else:
            p = a_n @ p @ a_nt + q_n
        if j >= first_step:
            total += p[:, 0, 0]
    return total / max(1, steps - first_step)


def run_error_budget(k_values_per_s: tuple[float, ...], model: FusionErrorModel, steps: int,
                     first_step: int, current_a: tuple[float, ...]) -> tuple[ErrorBudget, ...]:
    """Expected RMS heading error of a run, exact for the estimator's difference equations.

    Args:
        k_values_per_s: gains K, 1/s.
        model: sensor figures.
        steps: control periods of the run (the first one takes a compass sample).
        first_step: first control period of the measured window.
        current_a: per K, the RMS over robots of their mean total motor current, A
            (σc = k·Ī/(B_h·√2)).

    Returns:
        One budget per K (module docstring's recursion from e = 0).
    """
    k = np.asarray(k_values_per_s, dtype=np.float64)
    nk = k.shape[0]
    t = model.control_period_s
    s1 = model.gyro_bias_walk_rad_s_rts * math.sqrt(t)
    s2 = model.gyro_noise_density_rad_s_rthz / math.sqrt(t)
    sm = model.compass_noise_rad
    # σc = (k/B_h)·Ī/√2  (offset k·Ī·sin ψ/B_h, ψ uniform)
    sigma_c = (model.compass_current_rad_per_a * np.asarray(current_a, dtype=np.float64)
               / math.sqrt(2.0))
    zero = np.zeros((nk, 5))
    drift_p0 = zero.copy()
    drift_p0[:, 2] = model.gyro_bias_std_rad_s ** 2
    current_p0 = zero.copy()
    current_p0[:, 4] = sigma_c ** 2
    noise = _window_mean_square(k, model, steps, first_step, zero, (0.0, s2, sm))
    drift = _window_mean_square(k, model, steps, first_step, drift_p0, (s1, 0.0, 0.0))
    current = _window_mean_square(k, model, steps, first_step, current_p0, (0.0, 0.0, 0.0))
    return tuple(ErrorBudget(math.sqrt(n), math.sqrt(d), math.sqrt(c))
                 for n, d, c in zip(noise.tolist(), drift.tolist(), current.tolist(),
                                    strict=True))


# ---------------------------------------------------------------- measurement
