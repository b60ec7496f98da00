"""Throughput of the detection pipeline on one core (behind ``smallsize bench vision``)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import cv2
import numpy as np

from vision.calibration import CameraCalibration
from vision.colors import ColorProfile
from vision.pipeline import VisionPipeline


def _seconds_per_frame(step: Callable[[np.ndarray], object], frames: list[np.ndarray],
                       repeats: int, min_seconds: float) -> float:
    """Median over ``repeats`` of the mean time per frame of passes over ``frames``."""
    for f in frames[:2]:  # warm up caches and lazy initialisation
        step(f)
    per_frame = []
    for _ in range(repeats):
        n, t0 = 0, time.perf_counter()
        while True:
            for f in frames:
                step(f)
            n += len(frames)
            elapsed = time.perf_counter() - t0
            if elapsed >= min_seconds:
                break
        per_frame.append(elapsed / n)
    return statistics.median(per_frame)


def bench_vision(frames: list[np.ndarray], calibration: CameraCalibration | None,
                 profile: ColorProfile, repeats: int = 7,
                 min_seconds: float = 0.2) -> dict[str, float]:
    """Frames per second of the full pipeline, one OpenCV thread.

    Returns ``fps_points`` (centroids undistorted), ``fps_frame`` (whole frame
    remapped first; NaN without a calibration) and ``ratio_to_cvtcolor``
    (pipeline time per frame in "points" mode / one BGR→HSV ``cvtColor`` of the
    same frame). Medians of ``repeats`` runs of at least ``min_seconds`` each.
    """
    if not frames:
        raise ValueError("bench_vision: need at least one frame")
    previous = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        points = VisionPipeline(calibration, profile, undistort="points")
        t_points = _seconds_per_frame(points.process, frames, repeats, min_seconds)
        t_frame = float("nan")
        if calibration is not None:
            remapped = VisionPipeline(calibration, profile, undistort="frame")
            t_frame = _seconds_per_frame(remapped.process, frames, repeats, min_seconds)
        t_hsv = _seconds_per_frame(lambda f: cv2.cvtColor(f, cv2.COLOR_BGR2HSV), frames,
                                   repeats, min_seconds)
    finally:
        cv2.setNumThreads(previous)
    return {"fps_points": 1.0 / t_points,
            "fps_frame": 1.0 / t_frame if t_frame == t_frame else float("nan"),
            "ratio_to_cvtcolor": t_points / t_hsv}
