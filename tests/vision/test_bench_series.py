"""vision.bench.bench_series: one row per case, each with its own cvtColor reference."""

import cv2
import numpy as np

from tests.vision.synth import Scene, SynthRobot, render
from vision.bench import SeriesCase, bench_series
from vision.calibration import CameraCalibration
from vision.colors import DEFAULT_PROFILE

CAMERA = CameraCalibration.looking_down(390, 290, 280.0, (0.0, 0.0, 4.0))


def test_rows_carry_size_robots_rates_and_their_ratio():
    frame = render(CAMERA, Scene((SynthRobot("blue", 3, 0.2, 0.1, 0.4),)), seed=2)
    empty = render(CAMERA, Scene(()), seed=2)
    threads = cv2.getNumThreads()
    rows = bench_series([SeriesCase("one robot", (frame,), CAMERA, 1),
                         SeriesCase("none", (empty,), None, 0)], DEFAULT_PROFILE,
                        repeats=1, min_seconds=0.01)
    assert cv2.getNumThreads() == threads  # restored
    assert [r["label"] for r in rows] == ["one robot", "none"]
    assert [(r["width_px"], r["height_px"], r["robots"]) for r in rows] == [(390, 290, 1),
                                                                           (390, 290, 0)]
    for r in rows:
        assert r["fps"] > 0 and r["fps_cvtcolor"] > 0
        assert r["ratio_to_cvtcolor"] > 0  # a median of paired ratios (repeats=1: the pair's)
        assert np.isclose(r["ratio_to_cvtcolor"], r["fps_cvtcolor"] / r["fps"])
