"""MEMS yaw-rate gyro (ADXRS610 class), vectorised over robots.

Measurement model for sample k of robot i (period T = ``sample_period_s``)::

    b_rw[k] = b_rw[k-1] + K·√T · w1[k]                  (bias random walk, b_rw[0] = 0)
    y[k]    = clip((1 + s_i)·ω[k] + b_i + b_rw[k] + (N/√T) · w2[k], −ω_sat, +ω_sat)

with ``ω[k]`` the true mean yaw rate over the sample period (rad/s),
``w1, w2 ~ N(0, 1)`` independent, ``s_i ~ N(0, σ_s²)`` the scale-factor
error and ``b_i ~ N(0, σ_b²)`` the turn-on bias, both drawn once per robot.
``N`` is the rate noise density (angle random walk, rad/s/√Hz) and ``K`` the
rate random walk (rad/s/√s). The overlapping Allan deviation of the output at
rest is then::

    σ_A(τ) = √(N²/τ + K²·τ/3)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sim2d.clock import BASE_RATE_HZ, CONTROL_PERIOD_TICKS

__all__ = ["GyroModel", "GyroParams"]


def _deg(value_deg: float) -> float:
    return math.radians(value_deg)


@dataclass(frozen=True, slots=True)
class GyroParams:
    """Parameters of the yaw gyro model (SI units; see the module docstring).

    Defaults describe an ADXRS610-class part (2011 era) on a robot whose
    firmware trims the sensitivity and null once; the bias and scale figures
    are the residuals left after that, chosen (not datasheet values):

    * ``noise_density_rad_s_rthz``: 0.05 °/s/√Hz (ADXRS610 datasheet rate
      noise density), i.e. 8.73e-4 rad/s/√Hz. At 140 Hz this is
      0.05·√140 ≈ 0.59 °/s rms per sample.
    * ``bias_random_walk_rad_s_rts``: 0.005 °/s/√s. The bias wanders by
      0.016 °/s rms in 10 s and 0.027 °/s in 30 s; the Allan deviation has its
      minimum √(2NK/√3) ≈ 0.017 °/s at τ = √3·N/K ≈ 17 s, so the bias
      instability is of order 0.01–0.05 °/s over tens of seconds.
    * ``turn_on_bias_std_rad_s``: 0.2 °/s, constant per robot and run
      (residual null error after trimming): 2° of heading drift in 10 s if
      uncorrected.
    * ``scale_factor_error_std``: 0.005 (0.5 %), dimensionless, per robot:
      1.8° on a 360° turn.
    * ``saturation_rad_s``: 300 °/s (ADXRS610 measurement range).
    * ``sample_period_s``: 1/140 s, one sample per control period.

    Attributes:
        noise_density_rad_s_rthz: white rate noise density N (rad/s/√Hz), >= 0.
        bias_random_walk_rad_s_rts: rate random walk K (rad/s/√s), >= 0.
        turn_on_bias_std_rad_s: std of the per-robot constant bias (rad/s), >= 0.
        scale_factor_error_std: std of the per-robot scale-factor error
            (dimensionless, 0.005 = 0.5 %), >= 0.
        saturation_rad_s: output limit ±ω_sat (rad/s), > 0 (may be ``inf``).
        sample_period_s: sample period T (s), > 0.
    """

    noise_density_rad_s_rthz: float = _deg(0.05)
    bias_random_walk_rad_s_rts: float = _deg(0.005)
    turn_on_bias_std_rad_s: float = _deg(0.2)
    scale_factor_error_std: float = 0.005
    saturation_rad_s: float = _deg(300.0)
    sample_period_s: float = CONTROL_PERIOD_TICKS / BASE_RATE_HZ

    def __post_init__(self) -> None:
        for attr in (
            "noise_density_rad_s_rthz",
            "bias_random_walk_rad_s_rts",
            "turn_on_bias_std_rad_s",
            "scale_factor_error_std",
        ):
            value = getattr(self, attr)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{attr} must be finite and >= 0, got {value!r}")
        if math.isnan(self.saturation_rad_s) or self.saturation_rad_s <= 0.0:
            raise ValueError(f"saturation_rad_s must be > 0, got {self.saturation_rad_s!r}")
        if not (math.isfinite(self.sample_period_s) and self.sample_period_s > 0.0):
            raise ValueError(
                f"sample_period_s must be finite and > 0, got {self.sample_period_s!r}"
            )

    @classmethod
    def ideal(cls, sample_period_s: float = CONTROL_PERIOD_TICKS / BASE_RATE_HZ) -> GyroParams:
        """A perfect gyro: no noise, no bias, no scale error, no saturation."""
        return cls(
            noise_density_rad_s_rthz=0.0,
            bias_random_walk_rad_s_rts=0.0,
            turn_on_bias_std_rad_s=0.0,
            scale_factor_error_std=0.0,
            saturation_rad_s=math.inf,
            sample_period_s=sample_period_s,
        )

    @property
    def white_noise_std_rad_s(self) -> float:
        """Std of the white noise on one sample (rad/s): ``N / √T``."""
        return self.noise_density_rad_s_rthz / math.sqrt(self.sample_period_s)

    @property
    def bias_step_std_rad_s(self) -> float:
        """Std of the bias random-walk increment per sample (rad/s): ``K · √T``."""
        return self.bias_random_walk_rad_s_rts * math.sqrt(self.sample_period_s)

    def allan_deviation_rad_s(self, tau_s: float) -> float:
        """Theoretical Allan deviation at averaging time ``tau_s`` (s) (rad/s).

        ``σ_A(τ) = √(N²/τ + K²·τ/3)``.
        """
        if not (math.isfinite(tau_s) and tau_s > 0.0):
            raise ValueError(f"tau_s must be finite and > 0, got {tau_s!r}")
        n2 = self.noise_density_rad_s_rthz**2
        k2 = self.bias_random_walk_rad_s_rts**2
        return math.sqrt(n2 / tau_s + k2 * tau_s / 3.0)


@njit(cache=True)
def _measure(rate: np.ndarray, scale_gain: np.ndarray, constant_bias: np.ndarray,
             bias_rw: np.ndarray, noise: np.ndarray, step_std: float, white_std: float,
             saturation: float) -> np.ndarray:  # pragma: no cover - compiled
    """One sample for every robot (the module docstring's equations); advances ``bias_rw``."""
    out = np.empty(rate.shape[0])
    for i in range(rate.shape[0]):
        bias_rw[i] += step_std * noise[0, i]
        y = scale_gain[i] * rate[i] + constant_bias[i] + bias_rw[i] + white_std * noise[1, i]
        if y > saturation:
            y = saturation
        elif y < -saturation:
            y = -saturation
        out[i] = y
    return out


class GyroModel:
    """A bank of yaw gyros, one per robot (see the module docstring for the model).

    Per-robot scale-factor errors and turn-on biases are drawn once from
    ``rng`` at construction; each :meth:`sample` call advances the bias random
    walk by one step and draws the white noise, so call it once per sample
    period. The same seed and inputs give bit-identical outputs.
    """

    __slots__ = ("_bias_rw", "_block", "_block_next", "_constant_bias", "_n", "_params", "_rng",
                 "_scale_error", "_scale_gain", "_step_std", "_white_std")

    _BLOCK_SAMPLES = 256
    """Noise is drawn this many samples at a time (one generator call, same statistics)."""

    def __init__(self, params: GyroParams, n_robots: int, rng: np.random.Generator) -> None:
        """Draw the per-robot constants.

        Args:
            params: sensor parameters.
            n_robots: number of robots (>= 1).
            rng: random generator owned by this model from now on.
        """
        if isinstance(n_robots, bool) or not isinstance(n_robots, int) or n_robots < 1:
            raise ValueError(f"n_robots must be an int >= 1, got {n_robots!r}")
        self._params = params
        self._n = n_robots
        self._rng = rng
        self._scale_error: NDArray[np.float64] = rng.normal(
            0.0, params.scale_factor_error_std, n_robots
        )
        self._constant_bias: NDArray[np.float64] = rng.normal(
            0.0, params.turn_on_bias_std_rad_s, n_robots
        )
        self._bias_rw: NDArray[np.float64] = np.zeros(n_robots)
        self._scale_gain = 1.0 + self._scale_error
        self._step_std = params.bias_step_std_rad_s
        self._white_std = params.white_noise_std_rad_s
        self._block: NDArray[np.float64] = np.zeros((0, 2, n_robots))
        self._block_next = 0

    @property
    def params(self) -> GyroParams:
        """The sensor parameters."""
        return self._params

    @property
    def n_robots(self) -> int:
        """Number of robots."""
        return self._n

    @property
    def scale_error(self) -> NDArray[np.float64]:
        """Per-robot scale-factor error s_i (dimensionless), shape (n,); a copy."""
        return self._scale_error.copy()

    @property
    def constant_bias_rad_s(self) -> NDArray[np.float64]:
        """Per-robot turn-on bias b_i (rad/s), shape (n,); a copy."""
        return self._constant_bias.copy()

    @property
    def random_walk_bias_rad_s(self) -> NDArray[np.float64]:
        """Current random-walk bias b_rw (rad/s), shape (n,); a copy."""
        return self._bias_rw.copy()

    @property
    def bias_rad_s(self) -> NDArray[np.float64]:
        """Current total bias b_i + b_rw (rad/s), shape (n,)."""
        return self._constant_bias + self._bias_rw

    def sample(self, true_rate_rad_s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Measure one sample per robot.

        Args:
            true_rate_rad_s: true mean yaw rate of each robot over the last sample
                period (rad/s, counter-clockwise positive), shape (n,).

        Returns:
            Measured yaw rates (rad/s), shape (n,), a new array:
            ``clip((1 + s)·ω + b + b_rw + (N/√T)·w, −ω_sat, ω_sat)``.
        """
        rate = np.asarray(true_rate_rad_s, dtype=np.float64)
        if rate.shape != (self._n,):
            raise ValueError(f"true_rate_rad_s must have shape ({self._n},), got {rate.shape}")
        p = self._params
        if self._block_next >= self._block.shape[0]:
            self._block = self._rng.standard_normal((self._BLOCK_SAMPLES, 2, self._n))
            self._block_next = 0
        w = self._block[self._block_next]
        self._block_next += 1
        # b_rw[k] = b_rw[k-1] + K·√T·w1;  y = clip((1 + s)·ω + b + b_rw + (N/√T)·w2)
        return _measure(rate, self._scale_gain, self._constant_bias, self._bias_rw, w,
                        self._step_std, self._white_std, float(p.saturation_rad_s))
