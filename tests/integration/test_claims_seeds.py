"""The statistical claims of the README and the paper, asserted over many seeds.

Every claim here is a statement about a population of as-built robots (each
seed builds another robot: wheel radii, contact distance, compass deviation,
sensor noise), so it is asserted on a mean or a quantile over enough seeds to
hold as a statement, with the confidence stated, and never on one chosen seed.
Each test also pins a regression bound near what we measure (the measured
values over these seeds are in the docstrings; measured on the reference
machine, identical on any machine since runs are deterministic).

Slower tier: ``python -m pytest -q -m claims`` (CI runs it after the suite).
All trials are measured from simulator truth (the camera agrees with truth
within 0.3° per cell: tests/experiments/test_reproduce.py).
"""

from __future__ import annotations

import math
import statistics
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import pytest

from experiments.compass_cal import swing_compass
from experiments.lab import DEFAULT_LAB
from experiments.rotation import run_rotation_trial
from experiments.slip import run_slip_trial
from experiments.straight import run_straight_trial

pytestmark = pytest.mark.claims

TARGETS = (90, 180, 270, 360)
ROTATION_SEEDS = range(1, 31)
SLIP_SEEDS = range(1, 41)
STRAIGHT_SEEDS = range(1, 21)
Z95 = 1.96
"""Two-sided 95 % normal quantile: a mean's confidence half-width is Z95·s/√n."""


def _ci95(values: list[float]) -> tuple[float, float]:
    """(mean, 95 % confidence half-width of the mean)."""
    return statistics.fmean(values), Z95 * statistics.stdev(values) / math.sqrt(len(values))


def _rotation(spec: tuple[int, str, int]) -> float:
    target, mode, seed = spec
    return run_rotation_trial(target, mode, seed).truth_error_deg


def _slip(spec: tuple[str, int]) -> float:
    mode, seed = spec
    return abs(run_slip_trial(mode, seed, vision=False).truth_heading_error_after_deg)


def _straight(spec: tuple[str, int]) -> tuple[float, float]:
    mode, seed = spec
    config = None
    if mode == "fusion_cc":
        swing = swing_compass(seed)
        base = DEFAULT_LAB.robot
        config = replace(base, estimator=swing.estimator_config(base.estimator))
        mode = "fusion"
    trial = run_straight_trial(mode, seed, 80.0, vision=False, config=config)
    return trial.truth_max_abs_heading_error_deg, trial.truth_max_lateral_m


@pytest.fixture(scope="module")
def table1() -> dict[tuple[int, str], list[float]]:
    specs = [(t, m, s) for t in TARGETS for m in ("encoder", "fusion", "kalman")
             for s in ROTATION_SEEDS]
    with ProcessPoolExecutor(2) as pool:
        errors = list(pool.map(_rotation, specs, chunksize=8))
    cells: dict[tuple[int, str], list[float]] = {}
    for (t, m, _), e in zip(specs, errors, strict=True):
        cells.setdefault((t, m), []).append(e)
    return cells


@pytest.fixture(scope="module")
def slip() -> dict[str, list[float]]:
    specs = [(m, s) for m in ("encoder", "fusion", "kalman") for s in SLIP_SEEDS]
    with ProcessPoolExecutor(2) as pool:
        errors = list(pool.map(_slip, specs, chunksize=8))
    out: dict[str, list[float]] = {}
    for (m, _), e in zip(specs, errors, strict=True):
        out.setdefault(m, []).append(e)
    return out


def test_encoder_drift_is_three_and_a_half_percent_of_the_turn(table1):
    """Encoder-only over-rotates by ≈ 3.4 % of the turn (the as-built robot: wheel
    radius +1.5 %, contact distance −1.8 %, DESIGN.md §4), like the paper.

    Measured over seeds 1–30: 3.57 / 3.41 / 3.36 / 3.33 % at 90 / 180 / 270 /
    360° (per-trial σ ≈ 0.42 % of the turn; 95 % CI of each mean ± 0.15 %).
    Halving the contact-distance error gives ≈ 2.4 %: fails here.
    """
    ratios = []
    for t in TARGETS:
        mean, half = _ci95(table1[(t, "encoder")])
        assert 0.0 < half < 0.003 * t                      # the statement is resolved
        ratios.append(mean / t)
        assert mean / t == pytest.approx(0.034, abs=0.003), (t, mean)
    assert statistics.fmean(ratios) == pytest.approx(0.034, abs=0.002)
    means = [statistics.fmean(table1[(t, "encoder")]) for t in TARGETS]
    assert means == sorted(means)                          # grows with the angle


def test_fusion_within_two_degrees_at_every_angle(table1):
    """The paper's claim for the fused robot: mean error within ±2° at every angle.

    Asserted on the 95 % confidence interval of each mean (30 robots): the
    whole interval lies inside ±2°. Measured: means 0.55 / 0.43 / 0.34 / 0.30°,
    half-widths 0.48 / 0.63 / 0.57 / 0.09°. Regression bound: |mean| < 1°.
    """
    for t in TARGETS:
        mean, half = _ci95(table1[(t, "fusion")])
        assert abs(mean) + half < 2.0, (t, mean, half)
        assert abs(mean) < 1.0, (t, mean)


def test_kalman_beats_fusion_in_mean_abs_error(table1):
    """Mean |error| over the four angles: kalman 0.58°, fusion 1.11° (seeds 1–30);
    the claim: kalman below 0.7 × fusion, and the paired per-seed difference
    (fusion − kalman, averaged over the angles) has a 95 % CI above zero."""
    def per_seed(mode: str) -> list[float]:
        n = len(ROTATION_SEEDS)
        return [statistics.fmean(abs(table1[(t, mode)][i]) for t in TARGETS) for i in range(n)]
    kal, fus = per_seed("kalman"), per_seed("fusion")
    assert statistics.fmean(kal) < 0.7 * statistics.fmean(fus)
    diff_mean, diff_half = _ci95([f - k for f, k in zip(fus, kal, strict=True)])
    assert diff_mean - diff_half > 0.0
    assert statistics.fmean(kal) < 0.7                     # regression: measured ≈ 0.45°


def test_kalman_beats_fusion_after_slip(slip):
    """After the slip event (dash with spinning wheels, then an off-centre push),
    mean |heading error|: kalman 0.52°, fusion 1.06°, ratio 0.49 over seeds 1–40
    (seeds 1–6 alone gave 0.27, 7–12 0.78: one seed group proves nothing).
    Claim: ratio of means < 0.7 and the paired difference's 95 % CI above zero."""
    kal, fus = slip["kalman"], slip["fusion"]
    assert statistics.fmean(kal) < 0.7 * statistics.fmean(fus)
    diff_mean, diff_half = _ci95([f - k for f, k in zip(fus, kal, strict=True)])
    assert diff_mean - diff_half > 0.0
    assert statistics.fmean(kal) < 0.8 and statistics.fmean(fus) < 1.5   # regression


def test_encoders_alone_lose_the_heading_in_a_slip(slip):
    """Encoder-only after the slip: mean 34°, median 27°, > 5° on 35 of 40 seeds
    (it fails on a few robots whose wheels happen to slip little).
    Claim: > 5° on at least 75 % of robots and a mean above 15°; fused and
    Kalman never above 3° (measured worst 2.5° and 1.6°)."""
    enc = slip["encoder"]
    assert sum(e > 5.0 for e in enc) >= 0.75 * len(enc)
    assert statistics.fmean(enc) > 15.0
    assert max(slip["fusion"]) < 3.0 and max(slip["kalman"]) < 3.0


def test_straight_run_with_the_compass_swung_meets_the_papers_figure_on_the_median_robot():
    """Fig. 4's figure (< 2° and < 5 cm over the run) for the fused robot with its
    compass swung, 80 s at 0.05 m/s, seeds 1–20, truth-measured.

    Measured (max |heading error| / max lateral drift per robot): fusion_cc median
    0.69° / 1.5 cm, 80th percentile 1.29° / 5.3 cm, worst 3.10° / 9.6 cm (seed 6);
    19 of 20 robots hold < 2°, 14 of 20 stay < 5 cm. Uncalibrated fusion: median
    1.48° / 7.7 cm (its compass deviation passes into the heading). So the paper's
    figure holds for the median robot with its compass swung, not for every robot.
    Claims: the median robot meets both figures; ≥ 90 % of robots hold < 2°;
    swinging the compass lowers the median heading error and drift.
    """
    specs = [(m, s) for m in ("fusion_cc", "fusion") for s in STRAIGHT_SEEDS]
    with ProcessPoolExecutor(2) as pool:
        results = list(pool.map(_straight, specs))
    n = len(STRAIGHT_SEEDS)
    cc_heading = [h for h, _ in results[:n]]
    cc_lateral = [lat for _, lat in results[:n]]
    raw_heading = [h for h, _ in results[n:]]
    raw_lateral = [lat for _, lat in results[n:]]
    assert statistics.median(cc_heading) < 1.0             # measured 0.69°
    assert statistics.median(cc_lateral) < 0.025           # measured 1.5 cm
    assert sum(h < 2.0 for h in cc_heading) >= 0.9 * n     # measured 19 of 20
    assert sum(lat < 0.05 for lat in cc_lateral) >= 0.6 * n  # measured 14 of 20
    assert statistics.median(raw_heading) > statistics.median(cc_heading)
    assert statistics.median(raw_lateral) > 2 * statistics.median(cc_lateral)
