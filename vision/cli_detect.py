"""``smallsize vision detect IMAGE``: robots and balls in one still image.

Registered by :func:`add_detect_parser` on the ``vision`` sub-command group.
Without ``--colors`` the colour thresholds are calibrated automatically from
the image; without ``--calib`` detection is in pixels only.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import cv2
import numpy as np

from vision.calibration import CalibrationError, CameraCalibration
from vision.colors import ColorProfile, ColorProfileError
from vision.pipeline import VisionPipeline
from vision.types import FrameDetections


def add_detect_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``detect`` on the ``vision`` subparsers; its ``func`` returns an exit code."""
    p = subparsers.add_parser(
        "detect", help="detect robots (SSL standard pattern) and balls in one image",
        description="Detect robots and balls in one overhead image. Colours are calibrated "
                    "automatically from the image unless --colors is given; positions are "
                    "metric only with --calib.")
    p.add_argument("image", metavar="IMAGE", help="image file (any format OpenCV reads)")
    p.add_argument("--calib", metavar="CALIB.yaml",
                   help="camera calibration (OpenCV FileStorage YAML)")
    p.add_argument("--colors", metavar="PROFILE.yaml",
                   help="colour profile (default: automatic calibration from the image)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--robot-height", type=float, default=0.14, metavar="M",
                   help="height of the robot tops (marker plane), m (default 0.14)")
    p.set_defaults(func=run_detect)
    return p


def _error(message: str) -> int:
    print(message, file=sys.stderr)
    return 2


def _read_image(path: str) -> np.ndarray | None:
    p = Path(path)
    if not p.is_file():
        return None
    data = np.fromfile(p, dtype=np.uint8)
    if data.size == 0:
        return None
    return cv2.imdecode(data, cv2.IMREAD_COLOR)


def detections_to_json(det: FrameDetections, calibrated: bool) -> dict[str, list[dict]]:
    """The JSON document of ``vision detect --json`` (metric keys only when calibrated)."""
    robots = []
    for r in det.robots:
        item: dict[str, object] = {"team": r.team, "robot_id": r.robot_id,
                                   "pixel_x": round(r.pixel_x, 3),
                                   "pixel_y": round(r.pixel_y, 3),
                                   "confidence": round(r.confidence, 4)}
        if calibrated:
            item["x_m"] = None if r.x_m is None else round(r.x_m, 5)
            item["y_m"] = None if r.y_m is None else round(r.y_m, 5)
            item["theta_rad"] = None if r.theta_rad is None else round(r.theta_rad, 5)
        robots.append(item)
    balls = []
    for b in det.balls:
        ball: dict[str, object] = {"pixel_x": round(b.pixel_x, 3),
                                   "pixel_y": round(b.pixel_y, 3),
                                   "confidence": round(b.confidence, 4)}
        if calibrated:
            ball["x_m"] = None if b.x_m is None else round(b.x_m, 5)
            ball["y_m"] = None if b.y_m is None else round(b.y_m, 5)
        balls.append(ball)
    return {"robots": robots, "balls": balls}


def _table(image: str, det: FrameDetections, calibrated: bool, auto: bool) -> str:
    lines = [f"{image}: {len(det.robots)} robot(s), {len(det.balls)} ball(s)"
             f"{' (automatic colour calibration)' if auto else ''}"]
    head = f"  {'team':6s} {'id':>3s} {'pixel_x':>8s} {'pixel_y':>8s} {'conf':>5s}"
    if calibrated:
        head += f" {'x_m':>8s} {'y_m':>8s} {'theta_deg':>9s}"
    if det.robots:
        lines.append(head)
    for r in det.robots:
        rid = "?" if r.robot_id is None else str(r.robot_id)
        row = f"  {r.team:6s} {rid:>3s} {r.pixel_x:8.1f} {r.pixel_y:8.1f} {r.confidence:5.2f}"
        if calibrated and r.x_m is not None and r.y_m is not None:
            theta = "" if r.theta_rad is None else f"{math.degrees(r.theta_rad):9.1f}"
            row += f" {r.x_m:8.3f} {r.y_m:8.3f} {theta:>9s}"
        lines.append(row)
    for b in det.balls:
        row = f"  ball       {b.pixel_x:8.1f} {b.pixel_y:8.1f} {b.confidence:5.2f}"
        if calibrated and b.x_m is not None and b.y_m is not None:
            row += f" {b.x_m:8.3f} {b.y_m:8.3f}"
        lines.append(row)
    return "\n".join(lines)


def run_detect(args: argparse.Namespace) -> int:
    """Run ``vision detect``; 0 on success, 2 on unusable input (one line on stderr)."""
    calibration = None
    if args.calib:
        try:
            calibration = CameraCalibration.load(args.calib)
        except (OSError, CalibrationError) as exc:
            return _error(f"{args.calib}: {exc}" if str(args.calib) not in str(exc) else str(exc))
    profile = None
    if args.colors:
        try:
            profile = ColorProfile.load(args.colors)
        except (OSError, ColorProfileError) as exc:
            return _error(f"{args.colors}: {exc}" if str(args.colors) not in str(exc)
                          else str(exc))
    image = _read_image(args.image)
    if image is None:
        return _error(f"{args.image}: cannot read image (missing or not an image file)")
    try:
        pipeline = VisionPipeline(calibration, profile, robot_height_m=args.robot_height)
        det = pipeline.process(image)
    except CalibrationError as exc:
        return _error(f"{args.image}: {exc}")
    except ValueError as exc:
        return _error(f"{args.image}: {exc}")
    calibrated = calibration is not None
    if args.json:
        print(json.dumps(detections_to_json(det, calibrated)))
    else:
        print(_table(args.image, det, calibrated, profile is None))
    return 0
