"""Tier B: the float32 build, one step at a time from the reference's state.

For every step of a long closed-loop stimulus (stimulus.py: turns, unwrapped
targets, translations, slip, collision spins that saturate the gyro, NaN and
missing readings, compass gaps and disturbances, non-finite commands, resets)
the Python reference's full state is copied into the float32 ``rc_state``
(state_copy.py, each value rounded once to float32), both get the same inputs
rounded to float32, both take one step, and the results are compared.

Tolerances: running error analysis (Wilkinson) of the float32 step
-------------------------------------------------------------------
A shadow of the reference step (:func:`shadow_step`, double, bit-identical to
the reference, which is asserted every step) carries with every value v a bound
b on ``|v_f32 − v|``, the float32 C value's distance from the reference's,
built from ``u = 2⁻²⁴`` (float32 unit roundoff) along the same operations:

* a state value or an ``rc_params`` constant, rounded once: ``b = u·|v|``;
  an input (rounded for both): ``b = 0``;
* ``x ± y``: ``b = bx + by + u·|x ± y|``;  ``x·y``: ``|x|·by + |y|·bx + u·|x·y|``;
  ``x/y``: ``(bx + |x/y|·by)/(|y| − by) + u·|x/y|``;  ``√x``: ``min(√bx, bx/(2√x)) + u·√x``;
  ``cosf``/``sinf``: 1 ulp, ``2u``;  ``hypotf`` = ``sqrtf(x² + y²)``;
  ``min``/``max``/clamps: the larger bound (Lipschitz 1);
* ``wrap`` = ``fmod(a + π, 2π) − π`` with float32 π and 2π: every add rounds,
  and fmod subtracts k·(2π's rounding) for k periods removed;
* whole turns: ``(θ* − 2π·n) − r`` (``minus_turns``: three rounded subtractions
  at the size of ``|θ* − 2π·n|``), ``θu = 2π·n + r`` with r the heading's bound.

Unrolled, the chain gives (first order, ``S`` the sum of the magnitudes of the
terms, all from the reference's values of the step):

* heading: ``b_θ ≈ u·(3·|θ0| + 8π + dt·(n + 5)·S_ω) + (correction)``, with
  ``S_ω = Σ|D⁺ωi·mi|`` (encoder), ``w_g|g| + w_e·S_ω`` (fusion), ``|g| + |b|`` (Kalman),
  the correction ``dt·K·|e|·(…)`` (fusion, e's bound from the compass and the
  prediction) or ``|k·ν|·(relative bound of k = P/S) + |k|·b_ν`` (Kalman);
* heading error: ``b_θ + u·(|θ*| + |θ| + 8π)`` wrapped, ``b_θ + 3u·|θ* − 2π·n|`` unwrapped;
* yaw-rate command: ``kp·b_e + b_I + kd·b_ḋ`` with ``b_ḋ ≈ α·(b_θ + u·|y − y⁻|)/dt``,
  plus ``u·(kp|e| + |I| + kd|ḋ|)`` per rounding; the slew step adds ``u·(|ω_ref| + |Δω|)``;
* wheel speed i: ``Σj |Dij|·b_xj + 4u·Σj |Dij·xj|`` (x = vx, vy, ω: the
  "eps32 × (|vx| + |vy| + R|ω|) × row sums × roundings" of eq. 1), scaled by
  ``k = v_max/peak`` with ``(3u + b_peak/peak)·|m*i|`` when it applies;
* voltage: ``(f·kv + kp)·b_m* + 3u·(f·kv·|m*| + kp·|e_m| + |I|)`` unclamped;
  ``u·(2·kv|m| + 2·I_max·R + V_s)`` at a current or supply clamp;
* integrals: ``b_I + ki·dt·b_e + u·(|I| + ki·dt·|e|)``.

The bound is applied as is (no safety factor); the measured ratio
difference/bound per quantity is reported (its worst case is below 1).

Decisions
---------
Every branch of the step records its decision variable minus its threshold
(the margin) and the margin's bound: gyro saturation, wheel-speed limit,
compass range, Kalman slip gate, compass current gate, compass innovation gate
and span limit, target wrapped or not, the wraps of the heading error and of
the compass error or innovation (a sign flip at ±π), PID output limit
(winding), integral band and limit, translation and yaw slew limits, wheel
scaling, supply and current clamps, wheel integral limit. A step whose C
result differs from the reference's by more than its bound, or whose counters
differ, must have a decision within its bound of the threshold (near): such
steps are counted per decision, and their runs (consecutive steps; one held
command decided differently is one run) must stay at most 5 per 10 000 steps;
any other difference fails. In practice the one such decision is "target
wrapped": a command of ±π rounded to float32 is −3.14159274, below −π in double
(the reference takes it as an unwrapped target) but equal to the firmware's
float32 −π (wrapped).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import pytest

from robot_ctrl import ControllerConfig, HeadingController, MotionCommand, SensorSample
from robot_ctrl.angles import unwrap_step
from robot_ctrl.c.config import MODES, firmware_constants
from robot_ctrl.estimators import ComplementaryHeading, KalmanHeading
from sim2d.firmware import FirmwareLibrary, fill_params, set_command, set_sample
from tests.integration.firmware.state_copy import (
    TWO_PI,
    copy_state,
    round_command,
    round_sample,
    turns_of,
)
from tests.integration.firmware.stimulus import CONFIGS, DT_S, Scenario

U = 2.0 ** -24
"""float32 unit roundoff: one rounding moves a value by at most u·|value|."""
TINY = 2.0 ** -149
"""float32's smallest subnormal: the absolute floor of one rounding."""
C3_TWO_PI = -2.5590313510230747e-06
"""2π − 201/32 − 127/65536, the third Cody-Waite part of 2π in rc_controller.c."""


# --- running error analysis ------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class Bounded:
    """The reference's value ``v`` and a bound ``b`` on the float32 C value's distance."""

    v: float
    b: float


def exact(x: float) -> Bounded:
    """An input both sides get bit-identical (rounded to float32 before the step)."""
    return Bounded(x, 0.0)


def stored(x: float) -> Bounded:
    """A state value or constant rounded once to float32: ``b = u·|x|``."""
    return Bounded(x, U * abs(x) + TINY)


def _rounded(v: float, b: float) -> Bounded:
    return Bounded(v, b + U * abs(v) + TINY)


def add(x: Bounded, y: Bounded) -> Bounded:
    """``x + y``, one rounding."""
    return _rounded(x.v + y.v, x.b + y.b)


def sub(x: Bounded, y: Bounded) -> Bounded:
    """``x − y``, one rounding."""
    return _rounded(x.v - y.v, x.b + y.b)


def mul(x: Bounded, y: Bounded) -> Bounded:
    """``x·y``, one rounding."""
    return _rounded(x.v * y.v, abs(x.v) * y.b + abs(y.v) * x.b + x.b * y.b)


def div(x: Bounded, y: Bounded) -> Bounded:
    """``x/y``, one rounding (y's bound below |y|)."""
    v = x.v / y.v
    return _rounded(v, (x.b + abs(v) * y.b) / max(abs(y.v) - y.b, 0.5 * abs(y.v)))


def sqrt(x: Bounded) -> Bounded:
    """``√x``, one rounding."""
    v = math.sqrt(x.v)
    low = math.sqrt(max(x.v - x.b, 0.0))
    # |√a − √c| = |a − c|/(√a + √c) ≤ √|a − c|
    return _rounded(v, min(math.sqrt(x.b), x.b / (v + low)) if v + low > 0.0
                    else math.sqrt(x.b))


def fabs(x: Bounded) -> Bounded:
    """``|x|``, exact."""
    return Bounded(abs(x.v), x.b)


def neg(x: Bounded) -> Bounded:
    """``−x``, exact."""
    return Bounded(-x.v, x.b)


def pick(value: float, *args: Bounded) -> Bounded:
    """A min/max/clamp result: Lipschitz 1 in every argument."""
    return Bounded(value, max(a.b for a in args))


@dataclass
class Shadow:
    """What one shadow step found: bounded results and every decision's margin."""

    consts: dict[str, Bounded]
    decisions: list[tuple[str, float, float]] = field(default_factory=list)
    counters: Counter[str] = field(default_factory=Counter)
    theta: Bounded = Bounded(0.0, 0.0)
    theta_u: Bounded = Bounded(0.0, 0.0)
    error: Bounded = Bounded(0.0, 0.0)
    pid_integral: Bounded = Bounded(0.0, 0.0)
    omega_ref: Bounded = Bounded(0.0, 0.0)
    speeds: list[Bounded] = field(default_factory=list)
    voltages: list[Bounded] = field(default_factory=list)
    wheel_integrals: list[Bounded] = field(default_factory=list)

    def decide(self, name: str, margin: float, bound: float) -> None:
        """Record a branch: the decision variable minus its threshold, and its bound."""
        self.decisions.append((name, margin, bound))

    def near(self) -> list[str]:
        """Decisions whose reference margin lies within its bound of the threshold."""
        return [name for name, margin, bound in self.decisions if abs(margin) <= bound]

    def c(self, name: str) -> Bounded:
        """An ``rc_params`` constant (rounded once to float32)."""
        return self.consts[name]


def constants(config: ControllerConfig) -> dict[str, Bounded]:
    """Every scalar of ``rc_params`` by field name, rounded once (``stored``)."""
    out: dict[str, Bounded] = {}
    for fields in firmware_constants(config, DT_S).values():
        for key, value in fields.items():
            if isinstance(value, (int, float)):
                out[key] = stored(float(value))
    return out


def wrap(sh: Shadow, a: Bounded) -> Bounded:
    """robot_ctrl.angles.wrap with float32 π and 2π: ``fmod(a + π, 2π) − π``."""
    if not math.isfinite(a.v):
        return a
    pi, two_pi = sh.c("pi"), sh.c("two_pi")
    t = add(a, pi)
    r_v = math.fmod(t.v, TWO_PI)
    r = Bounded(r_v, t.b + abs(round((t.v - r_v) / TWO_PI)) * two_pi.b)
    if r.v < 0.0:
        r = add(r, two_pi)
    w = sub(r, pi)
    if w.v >= math.pi:
        w = sub(w, two_pi)
    return w


def _decide_wrap(sh: Shadow, name: str, w: Bounded) -> None:
    sh.decide(name, math.pi - abs(w.v), w.b + 2.0 * sh.c("pi").b)


# --- the shadow of one reference step ---------------------------------------------------

def _gyro(sh: Shadow, ref: HeadingController, sample: SensorSample) -> Bounded | None:
    g = sample.gyro_rad_s
    if g is None or not math.isfinite(g):
        sh.counters["rejected_gyro"] += 1
        return None
    limit = sh.c("gyro_limit_rad_s")
    sh.decide("gyro saturation", abs(g) - limit.v, limit.b)
    if abs(g) >= limit.v:
        sh.counters["rejected_gyro"] += 1
        return None
    return exact(g)


def _wheels(sh: Shadow, ref: HeadingController, sample: SensorSample,
            count: bool = True) -> tuple[float, ...] | None:
    ws = sample.wheel_speeds_mps
    n = ref.params.wheel_count
    ok = ws is not None and len(ws) == n and all(v is not None and math.isfinite(v) for v in ws)
    if ok:
        limit = sh.c("wheel_speed_limit_mps")
        peak = max(abs(v) for v in ws)  # type: ignore[arg-type, union-attr]
        if count:
            sh.decide("wheel speed limit", peak - limit.v, limit.b)
        ok = peak <= limit.v
    if not ok:
        if count:
            sh.counters["rejected_encoder"] += 1
        return None
    return ws  # type: ignore[return-value]


def _compass(sh: Shadow, ref: HeadingController, sample: SensorSample) -> Bounded | None:
    c = sample.compass_rad
    if c is None:
        return None
    if not math.isfinite(c):
        sh.counters["rejected_compass"] += 1
        return None
    limit = sh.c("compass_max_abs_rad")
    sh.decide("compass range", abs(c) - limit.v, limit.b)
    if abs(c) > limit.v:
        sh.counters["rejected_compass"] += 1
        return None
    coeffs = ref.config.compass_deviation
    if not coeffs:
        return exact(c)
    a0, a1, b1, a2, b2 = (stored(k) for k in coeffs)
    trig = (Bounded(math.cos(c), 2.0 * U), Bounded(math.sin(c), 2.0 * U),
            Bounded(math.cos(2.0 * c), 2.0 * U), Bounded(math.sin(2.0 * c), 2.0 * U))
    dev = a0
    for k, t in zip((a1, b1, a2, b2), trig, strict=True):
        dev = add(dev, mul(k, t))
    return wrap(sh, sub(exact(c), dev))


def _yaw_rate(sh: Shadow, ref: HeadingController, ws: tuple[float, ...]) -> Bounded:
    w = exact(0.0)
    for p, m in zip(ref.kinematics.D_pinv[2], ws, strict=True):
        w = add(w, mul(stored(p), exact(m)))
    return w


def _shadow_encoder(sh: Shadow, ref: HeadingController, sample: SensorSample) -> Bounded:
    est = ref.estimator
    ws = _wheels(sh, ref, sample)
    rate = _yaw_rate(sh, ref, ws) if ws is not None else stored(est.rate_rad_s)
    return wrap(sh, add(stored(est.heading_rad), mul(sh.c("dt_s"), rate)))


def _shadow_fusion(sh: Shadow, ref: HeadingController, sample: SensorSample) -> Bounded:
    est = ref.estimator
    assert isinstance(est, ComplementaryHeading)
    src = est.rate_source
    gyro = _gyro(sh, ref, sample)
    ws = _wheels(sh, ref, sample)
    if gyro is not None and ws is not None:
        rate = add(mul(sh.c("weight_gyro"), gyro),
                   mul(sh.c("weight_encoder"), _yaw_rate(sh, ref, ws)))
    elif gyro is not None:
        rate = gyro
    elif ws is not None:
        rate = _yaw_rate(sh, ref, ws)
    else:
        rate = stored(src.rate_rad_s)
    predicted = add(stored(est.heading_rad), mul(sh.c("dt_s"), rate))
    compass = _compass(sh, ref, sample)
    error, age = stored(est._error_rad), est._error_age
    if compass is not None:
        error = wrap(sh, sub(compass, predicted))
        _decide_wrap(sh, "compass error wrap", error)
        age = 0
    elif age < est._hold_steps:
        age += 1
    if age >= est._hold_steps:
        error = exact(0.0)
    return wrap(sh, add(predicted, mul(sh.c("dt_gain"), error)))


@dataclass
class _Kalman:
    theta: Bounded
    bias: Bounded
    rate: Bounded
    p00: Bounded
    p01: Bounded
    p11: Bounded


def _kalman_update(sh: Shadow, k: _Kalman, index: int, innovation: Bounded, s: Bounded,
                   r: Bounded) -> None:
    if index == 0:
        k0, k1 = div(k.p00, s), div(k.p01, s)
        a00, a01, a10, a11 = sub(exact(1.0), k0), exact(0.0), neg(k1), exact(1.0)
    else:
        k0, k1 = div(k.p01, s), div(k.p11, s)
        a00, a01, a10, a11 = exact(1.0), neg(k0), exact(0.0), sub(exact(1.0), k1)
    k.theta = wrap(sh, add(k.theta, mul(k0, innovation)))
    k.bias = add(k.bias, mul(k1, innovation))
    p00, p01, p11 = k.p00, k.p01, k.p11
    b00 = add(mul(a00, p00), mul(a01, p01))
    b01 = add(mul(a00, p01), mul(a01, p11))
    b10 = add(mul(a10, p00), mul(a11, p01))
    b11 = add(mul(a10, p01), mul(a11, p11))
    k.p00 = add(add(mul(b00, a00), mul(b01, a01)), mul(mul(k0, r), k0))
    k.p01 = add(add(mul(b00, a10), mul(b01, a11)), mul(mul(k0, r), k1))
    k.p11 = add(add(mul(b10, a10), mul(b11, a11)), mul(mul(k1, r), k1))


def _kalman_predict(sh: Shadow, k: _Kalman, rate: Bounded, coupled: bool,
                    q: Bounded | None) -> None:
    dt = sh.c("dt_s")
    if coupled:
        k.rate = sub(rate, k.bias)
        p00 = add(add(add(sub(k.p00, mul(sh.c("two_dt"), k.p01)), mul(sh.c("dt_dt"), k.p11)),
                      sh.c("q_theta")), mul(mul(sh.c("q_scale"), k.rate), k.rate))
        k.p01 = sub(k.p01, mul(dt, k.p11))
        k.p00 = p00
    else:
        k.rate = rate
        assert q is not None
        k.p00 = add(k.p00, q)
    k.p11 = add(k.p11, sh.c("q_bias"))
    k.theta = wrap(sh, add(k.theta, mul(dt, k.rate)))


def _hypot(x: Bounded, y: Bounded) -> Bounded:
    """``sqrtf(x·x + y·y)`` in float32; the reference's ``math.hypot`` value."""
    h = sqrt(add(mul(x, x), mul(y, y)))
    v = math.hypot(x.v, y.v)
    return Bounded(v, h.b + abs(h.v - v))


def _shadow_kalman(sh: Shadow, ref: HeadingController, sample: SensorSample) -> Bounded:
    est = ref.estimator
    assert isinstance(est, KalmanHeading)
    cfg = ref.config
    k = _Kalman(stored(est.heading_rad), stored(est.bias_rad_s), stored(est.rate_rad_s),
                stored(est.p00), stored(est.p01), stored(est.p11))
    gyro = _gyro(sh, ref, sample)
    ws = _wheels(sh, ref, sample)
    enc = speed = None
    if ws is not None:
        px, py, pw = ref.kinematics.D_pinv
        vx = vy = enc = exact(0.0)
        for i, m in enumerate(ws):
            vx = add(vx, mul(stored(px[i]), exact(m)))
            vy = add(vy, mul(stored(py[i]), exact(m)))
            enc = add(enc, mul(stored(pw[i]), exact(m)))
        speed = _hypot(vx, vy)
    if gyro is not None:
        _kalman_predict(sh, k, gyro, True, None)
        if enc is not None and speed is not None:
            systematic = add(mul(sh.c("encoder_scale_uncertainty"), fabs(enc)),
                             mul(sh.c("encoder_translation_coupling_rad_per_m"), speed))
            r = add(sh.c("r_enc_base"),
                    mul(mul(systematic, systematic), sh.c("r_enc_systematic_scale")))
            innovation = sub(sub(gyro, enc), k.bias)
            gate = add(add(sh.c("slip_gate_rad_s"), systematic),
                       mul(exact(3.0), sqrt(add(k.p11, sh.c("r_enc_base")))))
            sh.decide("slip gate", abs(innovation.v) - gate.v, innovation.b + gate.b)
            if abs(innovation.v) > gate.v:
                sh.counters["gated_encoder"] += 1
            else:
                _kalman_update(sh, k, 1, innovation, add(k.p11, r), r)
    elif enc is not None:
        _kalman_predict(sh, k, enc, False, sh.c("q_encoder_input"))
    else:
        _kalman_predict(sh, k, k.rate, False, sh.c("q_hold_input"))
    since = add(stored(est._since_compass_s), sh.c("dt_s"))
    compass = _compass(sh, ref, sample)
    if compass is not None:
        current = stored(est._motor_current_a)
        limit = sh.c("compass_current_limit_a")
        sh.decide("compass current gate", current.v - limit.v, current.b + limit.b)
        if current.v > limit.v:
            sh.counters["gated_compass"] += 1
        else:
            span = sh.c("compass_deviation_correlation_s")
            corr = sh.c("compass_deviation_correlation_rad")
            turn = fabs(k.rate)
            turn_span = mul(turn, span)
            sh.decide("compass span", turn_span.v - corr.v, turn_span.b + corr.b)
            if turn_span.v > corr.v:
                span = div(corr, turn)
            ratio = div(span, since) if math.isfinite(since.v) else exact(0.0)
            shared = pick(max(1.0, ratio.v), ratio)
            disturbance = mul(sh.c("compass_current_sensitivity_rad_per_a"), current)
            square = mul(disturbance, disturbance)  # C: x·x; the reference: x ** 2
            r_one = add(sh.c("compass_white_deviation2"),
                        Bounded(disturbance.v ** 2, square.b + abs(square.v - disturbance.v ** 2)))
            r = add(r_one, mul(sh.c("compass_deviation2"), sub(shared, exact(1.0))))
            innovation = wrap(sh, sub(compass, k.theta))
            _decide_wrap(sh, "compass innovation wrap", innovation)
            gate = mul(sh.c("compass_gate_sigma"), sqrt(add(k.p00, r_one)))
            sh.decide("compass gate", abs(innovation.v) - gate.v, innovation.b + gate.b)
            if abs(innovation.v) <= gate.v:
                _kalman_update(sh, k, 0, innovation, add(k.p00, r), r)
            elif est._compass_rejections_in_row < cfg.compass_reacquire_count:
                sh.counters["gated_compass"] += 1
            else:
                k.theta = wrap(sh, compass)
                sh.counters["reacquisitions"] += 1
    return k.theta


def _minus_turns(x: float, n: int) -> Bounded:
    """rc_controller.c ``minus_turns``: ``((x − n·C1) − n·C2) − n·C3`` in float32."""
    t = sub(sub(exact(x), exact(n * 201.0 / 32.0)), exact(n * 127.0 / 65536.0))
    return sub(t, mul(exact(float(n)), stored(C3_TWO_PI)))


def _shadow_pid(sh: Shadow, ref: HeadingController, error: Bounded, y: Bounded,
                turns: int) -> Bounded:
    pid = ref.heading_pid
    derivative = stored(pid.derivative)
    if pid._previous is not None:
        # The C keeps y⁻ − 2π·n (moved again by ±2π when n changes): ~3 roundings of its size.
        prev = Bounded(pid._previous, 3.0 * U * (abs(pid._previous - TWO_PI * turns) + TWO_PI))
        raw = div(sub(y, prev), sh.c("dt_s"))
        derivative = add(derivative, mul(sh.c("alpha"), sub(raw, derivative)))
    kp, kd, lim = sh.c("kp"), sh.c("kd"), sh.c("output_limit")
    unclamped = sub(add(mul(kp, error), stored(pid.integral)), mul(kd, derivative))
    sh.decide("pid output limit", abs(unclamped.v) - lim.v, unclamped.b + lim.b)
    high, low = unclamped.v > lim.v, unclamped.v < -lim.v
    if high or low:
        sh.decide("pid error sign", error.v, error.b)
    winding = (high and error.v > 0.0) or (low and error.v < 0.0)
    band = sh.c("integral_band")
    sh.decide("pid integral band", abs(error.v) - band.v, error.b + band.b)
    integral = stored(pid.integral)
    if not winding and abs(error.v) < band.v:
        il = sh.c("integral_limit")
        acc = add(integral, mul(sh.c("ki_dt"), error))
        sh.decide("pid integral limit", abs(acc.v) - il.v, acc.b + il.b)
        integral = pick(min(il.v, max(-il.v, acc.v)), il, acc)
    sh.pid_integral = integral
    out = sub(add(mul(kp, error), integral), mul(kd, derivative))
    return pick(min(lim.v, max(-lim.v, out.v)), lim, out)


def _shadow_wheels(sh: Shadow, ref: HeadingController, sample: SensorSample,
                   setpoints: list[Bounded]) -> None:
    ws = _wheels(sh, ref, sample, count=False)
    kv, ff, kp = sh.c("kv"), sh.c("ff_v_per_mps"), sh.c("kp_v_per_mps")
    ki_dt, vmax, window = sh.c("ki_dt_v_per_m"), sh.c("vmax"), sh.c("current_window_v")
    for i, sp in enumerate(setpoints):
        if ws is not None:
            speed = exact(ws[i])
            err = sub(sp, speed)
        else:
            speed, err = sp, exact(0.0)
        integral = stored(ref._wheel_integral_v[i])
        unclamped = add(add(mul(ff, sp), mul(kp, err)), integral)
        emf = mul(kv, speed)
        lo, hi = sub(emf, window), add(emf, window)
        sh.decide("supply clamp", -vmax.v - lo.v, lo.b + vmax.b)
        sh.decide("supply clamp", hi.v - vmax.v, hi.b + vmax.b)
        if lo.v < -vmax.v:
            lo = neg(vmax)
        if hi.v > vmax.v:
            hi = vmax
        if lo.v > hi.v:
            lo = hi = vmax if emf.v > 0 else neg(vmax)
        sh.decide("current clamp", unclamped.v - hi.v, unclamped.b + hi.b)
        sh.decide("current clamp", lo.v - unclamped.v, unclamped.b + lo.b)
        if unclamped.v > hi.v:
            voltage, integrate = hi, err.v < 0.0
        elif unclamped.v < lo.v:
            voltage, integrate = lo, err.v > 0.0
        else:
            voltage, integrate = unclamped, True
        if voltage is not unclamped:
            sh.decide("wheel error sign", err.v, err.b)
        if integrate:
            acc = add(integral, mul(ki_dt, err))
            sh.decide("wheel integral limit", abs(acc.v) - vmax.v, acc.b + vmax.b)
            integral = pick(min(vmax.v, max(-vmax.v, acc.v)), vmax, acc)
        sh.voltages.append(voltage)
        sh.wheel_integrals.append(integral)


def shadow_step(ref: HeadingController, sample: SensorSample, command: MotionCommand | None,
                consts: dict[str, Bounded]) -> Shadow:
    """The reference's next step in double with the float32 bound of every value.

    Reads ``ref`` before its step and does not change it.
    """
    sh = Shadow(consts)
    cmd = ref.command
    if command is not None:
        if all(math.isfinite(v) for v in (command.vx_mps, command.vy_mps, command.heading_rad)):
            cmd = command
        else:
            sh.counters["rejected_commands"] += 1
    theta = {"encoder": _shadow_encoder, "fusion": _shadow_fusion,
             "kalman": _shadow_kalman}[ref.mode](sh, ref, sample)
    sh.theta = theta
    # θu = 2π·n + r, r = θ: the C's unwrapped heading is off by θ's bound only.
    theta_u_v = unwrap_step(ref.heading_unwrapped_rad, theta.v)
    turns = round((theta_u_v - theta.v) / TWO_PI)
    sh.theta_u = Bounded(theta_u_v, theta.b + abs(theta_u_v - (TWO_PI * turns + theta.v)))
    target = cmd.heading_rad
    pi = sh.c("pi")
    sh.decide("target wrapped", min(abs(target + math.pi), abs(target - math.pi)), pi.b)
    if cmd.heading_unwrapped or not -math.pi <= target < math.pi:
        x = _minus_turns(target, turns)
        e = sub(x, Bounded(theta.v, theta.b))
        error = Bounded(target - theta_u_v, e.b + abs(e.v - (target - theta_u_v)))
    else:
        error = wrap(sh, sub(exact(target), theta))
        _decide_wrap(sh, "heading error wrap", error)
    sh.error = error
    omega_cmd = _shadow_pid(sh, ref, error, Bounded(theta_u_v, theta.b), turns_of(ref))

    # Slew limits.
    vx_ref, vy_ref = stored(ref.vx_ref_mps), stored(ref.vy_ref_mps)
    dvx, dvy = sub(exact(cmd.vx_mps), vx_ref), sub(exact(cmd.vy_mps), vy_ref)
    dv, dv_max = _hypot(dvx, dvy), sh.c("dv_max")
    sh.decide("slew translation", dv.v - dv_max.v, dv.b + dv_max.b)
    if dv.v > dv_max.v:
        scale = div(dv_max, dv)
        dvx, dvy = mul(dvx, scale), mul(dvy, scale)
    vx_ref, vy_ref = add(vx_ref, dvx), add(vy_ref, dvy)
    omega_ref = stored(ref.omega_ref_rad_s)
    dw, dw_max = sub(omega_cmd, omega_ref), sh.c("dw_max")
    sh.decide("slew yaw", abs(dw.v) - dw_max.v, dw.b + dw_max.b)
    dw = pick(min(dw_max.v, max(-dw_max.v, dw.v)), dw, dw_max)
    omega_ref = add(omega_ref, dw)
    sh.omega_ref = omega_ref

    # Eq. 1 and wheel scaling.
    speeds = [add(add(mul(stored(a), vx_ref), mul(stored(b), vy_ref)), mul(stored(r), omega_ref))
              for a, b, r in ref.kinematics.D]
    peak = max(speeds, key=lambda s: abs(s.v))
    peak_abs = pick(abs(peak.v), *speeds)
    vmax = sh.c("max_wheel_speed_mps")
    sh.decide("wheel scaling", peak_abs.v - vmax.v, peak_abs.b + vmax.b)
    if peak_abs.v > vmax.v:
        k = div(vmax, peak_abs)
        speeds = [mul(s, k) for s in speeds]
    sh.speeds = speeds
    _shadow_wheels(sh, ref, sample, speeds)
    return sh


# --- the run ----------------------------------------------------------------------------

QUANTITIES = ("heading", "unwrapped", "error", "omega_ref", "pid_integral", "speed", "voltage",
              "wheel_integral")
COUNTERS = ("rejected_gyro", "rejected_encoder", "rejected_compass", "gated_encoder",
            "gated_compass", "reacquisitions", "rejected_commands")


def _angle_diff(a: float, b: float) -> float:
    return abs(math.remainder(a - b, TWO_PI))


@dataclass
class TierBResult:
    """Per quantity the worst |C − reference| and worst ratio to its bound (steps within
    their bounds), the steps explained by a decision near its threshold, the near counts."""

    steps: int
    worst_abs: dict[str, float]
    worst_ratio: dict[str, float]
    explained: Counter[str]
    explained_steps: list[str]
    episodes: int
    near: Counter[str]
    unexplained: list[str]
    events: Counter[str]


def _counters(s: Any) -> dict[str, int]:
    return {name: int(getattr(s.counters, name)) for name in COUNTERS}


def _ref_counters(ref: HeadingController) -> dict[str, int]:
    d = ref.estimator.diagnostics
    return {"rejected_gyro": d.rejected_gyro, "rejected_encoder": d.rejected_encoder,
            "rejected_compass": d.rejected_compass, "gated_encoder": d.gated_encoder,
            "gated_compass": d.gated_compass,
            "reacquisitions": getattr(ref.estimator, "reacquisitions", 0),
            "rejected_commands": ref.rejected_commands}


def _pairs(sh: Shadow, ref: HeadingController, s: Any, out: Any,
           n: int) -> list[tuple[str, float, float, Bounded]]:
    """(quantity, reference value, C value, shadow) for every compared value."""
    c_theta_u = TWO_PI * int(s.heading_turns) + float(s.heading_unwrapped_rad)
    rows = [("heading", ref.heading_rad, float(s.heading_rad), sh.theta),
            ("unwrapped", ref.heading_unwrapped_rad, c_theta_u, sh.theta_u),
            ("error", ref.heading_error_rad, float(s.heading_error_rad), sh.error),
            ("omega_ref", ref.omega_ref_rad_s, float(s.omega_ref_rad_s), sh.omega_ref),
            ("pid_integral", ref.heading_pid.integral, float(s.pid.integral), sh.pid_integral)]
    for i in range(n):
        rows.append(("speed", ref.last_output.speeds_mps[i], float(out.speeds_mps[i]),
                     sh.speeds[i]))
        rows.append(("voltage", ref.last_output.voltages_v[i], float(out.voltages_v[i]),
                     sh.voltages[i]))
        rows.append(("wheel_integral", ref._wheel_integral_v[i], float(s.wheel_integral_v[i]),
                     sh.wheel_integrals[i]))
    return rows


def run_tier_b(built: FirmwareLibrary, mode: str, config: ControllerConfig, seed: int,
               seconds: float) -> TierBResult:
    """One closed-loop stimulus; every step the float32 C starts from the reference's state."""
    ffi, lib = built.ffi, built.lib
    ref = HeadingController(mode, config.robot, config.estimator, DT_S, config.gains)
    n = ref.params.wheel_count
    params = fill_params(built, firmware_constants(config, DT_S))
    consts = constants(config)
    state, sample_c = ffi.new("rc_state *"), ffi.new("rc_sample *")
    command_c, out = ffi.new("rc_command *"), ffi.new("rc_output *")
    assert lib.rc_init(state, params, MODES[mode]) == lib.RC_OK
    scenario = Scenario(ref, seed, seconds)
    worst_abs = dict.fromkeys(QUANTITIES, 0.0)
    worst_ratio = dict.fromkeys(QUANTITIES, 0.0)
    explained: Counter[str] = Counter()
    near: Counter[str] = Counter()
    explained_steps: list[str] = []
    unexplained: list[str] = []
    episodes, last_explained = 0, -2
    steps = 0
    for k, step in enumerate(scenario.steps()):
        if step.reset_rad is not None and math.isfinite(step.reset_rad):
            ref.reset(step.reset_rad)
        sample, command = round_sample(step.sample), round_command(step.command)
        sh = shadow_step(ref, sample, command, consts)
        copy_state(ref, state, split_turns=True)
        before = _counters(state)
        set_sample(sample_c, sample, n)
        c_cmd = ffi.NULL
        if command is not None:
            set_command(command_c, command)
            c_cmd = command_c
        result = ref.step(sample, command)
        lib.rc_step(state, params, sample_c, c_cmd, out)
        scenario.advance(result.speeds_mps)
        steps += 1
        rows = _pairs(sh, ref, state, out, n)
        # The shadow is the reference: same values, bit for bit (or it would bound nothing).
        for name, py, _, b in rows:
            assert b.v == py, f"step {k}: shadow {name} {b.v!r} != reference {py!r}"
        c_delta = {key: v - before[key] for key, v in _counters(state).items()}
        py_delta = {key: sh.counters[key] for key in COUNTERS}
        assert py_delta == {key: v - before[key] for key, v in _ref_counters(ref).items()}
        beyond = [f"counters {c_delta} vs {py_delta}"] if c_delta != py_delta else []
        ratios: dict[str, float] = {}
        for name, py, cv, b in rows:
            diff = _angle_diff(cv, py) if name == "heading" else abs(cv - py)
            if diff > b.b:
                beyond.append(f"{name} python {py!r} C {cv!r} diff {diff:.3g} bound {b.b:.3g}")
            else:
                ratios[name] = max(ratios.get(name, 0.0), diff / b.b if b.b > 0 else 0.0)
                worst_abs[name] = max(worst_abs[name], diff)
        near_now = sh.near()
        near.update(set(near_now))
        if beyond:
            where = f"mode {mode}, seed {seed}, step {k}: " + "; ".join(beyond)
            if near_now:
                explained.update(set(near_now))
                episodes += 0 if last_explained == k - 1 else 1
                last_explained = k
                explained_steps.append(f"{where} (near: {', '.join(sorted(set(near_now)))})")
            else:
                unexplained.append(where)
            continue
        for name, r in ratios.items():
            worst_ratio[name] = max(worst_ratio[name], r)
    return TierBResult(steps, worst_abs, worst_ratio, explained, explained_steps, episodes,
                       near, unexplained, scenario.events)


MAX_EPISODES_PER_10K_STEPS = 5
"""Runs of consecutive steps beyond their bound because a decision was at its threshold
(one held command decided differently is one episode): at most 5 per 10 000 steps."""


def _check(built: FirmwareLibrary, mode: str, config_name: str, seed: int,
           seconds: float) -> TierBResult:
    result = run_tier_b(built, mode, CONFIGS[config_name], seed, seconds)
    assert result.steps == round(seconds / DT_S)
    assert not result.unexplained, "\n".join(result.unexplained[:10])
    assert result.episodes <= MAX_EPISODES_PER_10K_STEPS * result.steps / 10000, (
        "\n".join(result.explained_steps[:20]))
    for name in QUANTITIES:
        assert result.worst_ratio[name] <= 1.0, (name, result.worst_ratio)
    for event in ("gyro_saturated", "gyro_nan", "gyro_missing", "wheel_nan", "wheels_missing",
                  "wheel_over_limit", "compass_gap", "compass_nan", "slip", "spin",
                  "segment_unwrapped", "segment_pi"):
        assert result.events[event] > 0, f"the stimulus did not exercise {event}"
    return result


@pytest.mark.parametrize("mode", ["encoder", "fusion", "kalman"])
def test_float32_step_within_derived_bounds_default_robot(rc_float, mode):
    """60 s per mode (8 400 steps) on the default robot."""
    _check(rc_float, mode, "default", seed=3, seconds=60.0)


@pytest.mark.parametrize("mode", ["encoder", "fusion", "kalman"])
def test_float32_step_within_derived_bounds_three_wheels(rc_float, mode):
    """20 s per mode on the 3-wheel robot with compass deviation harmonics."""
    _check(rc_float, mode, "custom3", seed=8, seconds=20.0)


@pytest.mark.claims
@pytest.mark.parametrize("config_name", sorted(CONFIGS))
@pytest.mark.parametrize("mode", ["encoder", "fusion", "kalman"])
def test_float32_step_within_derived_bounds_three_minutes(rc_float, mode, config_name):
    """3 minutes per mode on both robots (25 200 steps; the worst ratios of
    docs/firmware.md were measured over 10 minutes with this seed)."""
    _check(rc_float, mode, config_name, seed=2024, seconds=180.0)


def test_state_copy_is_complete(rc_double):
    """With the double build the copied state is exact, so one step from it equals the
    reference bit for bit: nothing of the reference's state is left out (30 s per mode)."""
    import struct

    from tests.integration.firmware.equivalence import c_snapshot, python_snapshot
    cfg = CONFIGS["custom3"]
    ffi, lib = rc_double.ffi, rc_double.lib
    for mode in ("encoder", "fusion", "kalman"):
        ref = HeadingController(mode, cfg.robot, cfg.estimator, DT_S, cfg.gains)
        n = ref.params.wheel_count
        params = fill_params(rc_double, firmware_constants(cfg, DT_S))
        state, sample_c = ffi.new("rc_state *"), ffi.new("rc_sample *")
        command_c, out = ffi.new("rc_command *"), ffi.new("rc_output *")
        assert lib.rc_init(state, params, 0) == lib.RC_OK  # the wrong mode: copy_state sets it
        scenario = Scenario(ref, 11, 30.0)
        for k, step in enumerate(scenario.steps()):
            if step.reset_rad is not None and math.isfinite(step.reset_rad):
                ref.reset(step.reset_rad)
            copy_state(ref, state, split_turns=False)
            set_sample(sample_c, step.sample, n)
            c_cmd = ffi.NULL
            if step.command is not None:
                set_command(command_c, step.command)
                c_cmd = command_c
            scenario.advance(ref.step(step.sample, step.command).speeds_mps)
            lib.rc_step(state, params, sample_c, c_cmd, out)
            py, cv = python_snapshot(ref), c_snapshot(mode, state, out, n)
            packer = struct.Struct(f"<{len(py)}d")
            assert packer.pack(*py) == packer.pack(*cv), f"{mode} step {k}"
