"""Throughput of the detection pipeline on one core (behind ``smallsize bench vision``).

:func:`bench_vision` measures the benchmark scene; :func:`bench_series` measures frames
of several sizes and contents, each with its own same-run reference: one BGR→HSV
``cv2.cvtColor`` pass over the same frames, so that a figure can be compared across
machines as ``ratio_to_cvtcolor`` (pipeline time / one conversion).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from vision.calibration import CameraCalibration
from vision.colors import ColorProfile, use_full_table
from vision.pipeline import VisionPipeline


def _steady(pipe: VisionPipeline, frame: np.ndarray) -> VisionPipeline:
    """``pipe`` after its first frame (its colour profile fitted if it had none), in the
    state of a long run: classifying through the full colour table
    (:func:`vision.colors.use_full_table`; the first ≈ 110 frames of a run classify
    through the per-channel tables, ≈ 1.5 ``cvtColor`` passes dearer)."""
    pipe.process(frame)
    use_full_table(pipe.profile)
    return pipe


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
        points = _steady(VisionPipeline(calibration, profile, undistort="points"), frames[0])
        t_points = _seconds_per_frame(points.process, frames, repeats, min_seconds)
        t_frame = float("nan")
        if calibration is not None:
            remapped = _steady(VisionPipeline(calibration, profile, undistort="frame"),
                               frames[0])
            t_frame = _seconds_per_frame(remapped.process, frames, repeats, min_seconds)
        t_hsv = _seconds_per_frame(lambda f: cv2.cvtColor(f, cv2.COLOR_BGR2HSV), frames,
                                   repeats, min_seconds)
    finally:
        cv2.setNumThreads(previous)
    return {"fps_points": 1.0 / t_points,
            "fps_frame": 1.0 / t_frame if t_frame == t_frame else float("nan"),
            "ratio_to_cvtcolor": t_points / t_hsv}


def _to_hsv(frame_bgr: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(frame_bgr, cv2.COLOR_BGR2HSV)


@dataclass(frozen=True, slots=True)
class SeriesCase:
    """One point of a scaling series: a label and the frames (BGR, one size) to time.

    Attributes:
        label: what varies ("1024x768", "22 robots", ...).
        frames: the frames, all the calibration's size.
        calibration: the camera that saw them (None: pixels only).
        robots: robots in view (for the report).
    """

    label: str
    frames: tuple[np.ndarray, ...]
    calibration: CameraCalibration | None
    robots: int


def bench_series(cases: list[SeriesCase], profile: ColorProfile | None = None,
                 repeats: int = 7, min_seconds: float = 0.2) -> list[dict[str, object]]:
    """Per case: ``fps`` of the pipeline ("points" mode, one OpenCV thread),
    ``fps_cvtcolor`` of one BGR→HSV conversion of the same frames and
    ``ratio_to_cvtcolor``, the median over ``repeats`` of pipeline time / conversion
    time, each pair measured back to back (runs of at least ``min_seconds``; the rates
    are medians too). ``profile`` None: calibrated from each case's
    first frame, outside the timing."""
    from vision.color_autocal import auto_calibrate

    previous = cv2.getNumThreads()
    cv2.setNumThreads(1)
    out: list[dict[str, object]] = []
    try:
        for case in cases:
            frames = list(case.frames)
            colors = profile if profile is not None else auto_calibrate(frames[0])
            pipe = _steady(VisionPipeline(case.calibration, colors, undistort="points"),
                           frames[0])
            t_pipe, t_hsv, ratios = [], [], []
            for _ in range(repeats):  # interleaved: a busy machine slows both alike
                t_pipe.append(_seconds_per_frame(pipe.process, frames, 1, min_seconds))
                t_hsv.append(_seconds_per_frame(_to_hsv, frames, 1, min_seconds))
                ratios.append(t_pipe[-1] / t_hsv[-1])
            h, w = frames[0].shape[:2]
            out.append({"label": case.label, "width_px": w, "height_px": h,
                        "robots": case.robots, "fps": 1.0 / statistics.median(t_pipe),
                        "fps_cvtcolor": 1.0 / statistics.median(t_hsv),
                        "ratio_to_cvtcolor": statistics.median(ratios)})
    finally:
        cv2.setNumThreads(previous)
    return out
