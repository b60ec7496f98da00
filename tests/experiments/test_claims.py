"""The `--quick` run end to end through the camera: what it measures agrees with truth.

The statistical claims (encoder drift ≈ 3.4 % of the turn, fusion within ±2°,
Kalman ahead of fusion in turns and after slip, the straight run's figures)
are statements about many robots: they are asserted over 20–40 seeds in
tests/integration/test_claims_seeds.py (``pytest -m claims``), never on the
three robots of one quick run. Here the quick run of seed 1 is checked for
what holds per run — the camera measures what truth says — and its figures
are pinned near what it measures (regression bounds; the exact numbers are
the cross-process golden of tests/integration/test_golden.py).
"""

import statistics
from pathlib import Path

import pytest

from experiments.reproduce import ReproduceConfig, reproduce

TARGETS = (90, 180, 270, 360)


def test_quick_run_through_the_camera(tmp_path: Path):
    """Seed 1's quick run: the camera agrees with truth (measured: every Table 1 cell
    within 0.14°, heading RMS 0.080°, position RMS 0.14 mm, slip within 0.06°,
    straight-run heading within 0.2° and drift within 0.3 mm), and its figures
    stay near what it measured (regression pins, not claims)."""
    out = reproduce(ReproduceConfig(quick=True, seed=1, jobs=2, out_dir=tmp_path), False)
    doc = out.results
    by = {(r["target_deg"], r["mode"]): r for r in doc["rotation"]}
    for r in doc["rotation"]:
        assert abs(r["mean_error_deg"] - r["truth_mean_error_deg"]) < 0.25   # camera ≈ truth
    vvt = doc["vision_vs_truth"]
    assert vvt["heading_rms_deg"] < 0.12 and vvt["position_rms_mm"] < 0.3
    for s in doc["slip"]:
        assert s["heading_error_after_deg"] == pytest.approx(
            s["truth_heading_error_after_deg"], abs=0.15)
    for s in doc["straight"]:
        assert s["max_abs_heading_error_deg"] == pytest.approx(
            s["truth_max_abs_heading_error_deg"], abs=0.35)
        assert s["max_lateral_m"] == pytest.approx(s["truth_max_lateral_m"], abs=0.001)

    # Regression pins near seed 1's measured figures (exact values: the golden).
    def mean_abs(mode: str) -> float:
        return statistics.fmean(by[(t, mode)]["mean_abs_error_deg"] for t in TARGETS)
    measured = {"encoder": 6.84, "fusion": 1.33, "kalman": 0.69, "encoder_kc": 0.18,
                "fusion_cc": 0.28, "kalman_cc": 0.24}
    for mode, value in measured.items():
        assert mean_abs(mode) == pytest.approx(value, abs=0.1 + 0.05 * value), mode
    enc = [by[(t, "encoder")]["mean_error_deg"] for t in TARGETS]
    assert enc == pytest.approx([3.05, 5.44, 8.10, 10.76], abs=0.3)
