"""The ``smallsize vision`` command group: calibrate, detect, track, serve, evaluate.

``register(subparsers)`` adds the group to the top-level parser; every
subcommand sets ``func(args) -> exit status``. Bad input (a missing or
unreadable file, a calibration without a key, a video of another size than
its calibration) ends with status 2 and one line on stderr that names the
file, the key or the sizes.

``detect`` calibrates the colour thresholds automatically from the image unless
``--colors`` is given; without ``--calib`` its detection is in pixels only. Its
error lines carry no ``smallsize vision detect:`` prefix.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import cv2
import numpy as np

from experiments.cli.common import (
    MAX_BOARD_CORNERS,
    add_force,
    bounded_int,
    finite_float,
    nonneg_float,
    positive_float,
)
from experiments.outputs import OutputError, OutputSet
from vision.calibration import CalibrationError, CameraCalibration
from vision.colors import ColorProfile, ColorProfileError
from vision.io import MediaError, PoseRow, read_table
from vision.types import FrameDetections, Rejection

EXIT_OK = 0
EXIT_BAD_INPUT = 2


class _InputError(Exception):
    """Bad command-line input; the message is the one line printed on stderr."""


def _one_line(message: object) -> str:
    return " ".join(str(message).split())


def _guarded(command: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """Run a command; bad input becomes one line on stderr and exit status 2."""

    def run(args: argparse.Namespace) -> int:
        try:
            return command(args)
        except (_InputError, MediaError, CalibrationError, OSError, ValueError,
                OutputError) as exc:
            print(f"smallsize vision {args.vision_command}: {_one_line(exc)}", file=sys.stderr)
            return EXIT_BAD_INPUT

    run.__name__ = command.__name__
    run.__doc__ = command.__doc__
    return run


def _existing_file(path: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise _InputError(f"{path}: no such file")
    return p


def _board_size(text: str) -> tuple[int, int]:
    """``COLSxROWS`` inner corners → (cols, rows)."""
    parts = text.lower().replace("×", "x").split("x")
    try:
        cols, rows = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected COLSxROWS inner corners such as 9x6, got {text!r}") from None
    if cols < 2 or rows < 2:
        raise argparse.ArgumentTypeError(f"needs at least 2x2 inner corners, got {text!r}")
    if cols > MAX_BOARD_CORNERS or rows > MAX_BOARD_CORNERS:
        raise argparse.ArgumentTypeError(
            f"at most {MAX_BOARD_CORNERS} inner corners a side, got {text!r}")
    return cols, rows


def _point(text: str) -> tuple[float, float, float]:
    """``X,Y`` or ``X,Y,Z`` metres."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) not in (2, 3) or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected X,Y or X,Y,Z in metres, got {text!r}")
    return (values[0], values[1], values[2] if len(values) == 3 else 0.0)


# ------------------------------------------------------------------ calibrate

FIELD_POINT_COLUMNS: tuple[str, ...] = ("x_m", "y_m", "z_m", "pixel_x", "pixel_y")


def read_field_points(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """World points (N, 3), m, and their pixels (N, 2) from a CSV with columns
    ``x_m,y_m,z_m,pixel_x,pixel_y``; ValueError naming the file and the column or line."""
    world, pixels = [], []
    for line, row in read_table(path, FIELD_POINT_COLUMNS):
        try:
            values = [float(row[name]) for name in FIELD_POINT_COLUMNS]
        except ValueError:
            raise ValueError(f"{path}:{line}: expected numbers in "
                             f"{','.join(FIELD_POINT_COLUMNS)}") from None
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{path}:{line}: values must be finite")
        world.append(values[:3])
        pixels.append(values[3:])
    return np.array(world, dtype=np.float64).reshape(-1, 3), np.array(
        pixels, dtype=np.float64).reshape(-1, 2)


def _cmd_calibrate(args: argparse.Namespace) -> int:
    """Intrinsics from checkerboard images, pose from field points or a board on the field."""
    if (args.field_points is None) == (args.image_for_extrinsics is None):
        raise _InputError("give exactly one of --field-points and --image-for-extrinsics "
                          "(the camera's pose on the field)")
    inputs = (*args.images, args.field_points, args.image_for_extrinsics)
    outputs = OutputSet(inputs=inputs, force=args.force)
    tmp = outputs.file(args.out, "--out")  # checked before the work, renamed after it
    with outputs:
        _calibrate(args, tmp)
    print(f"wrote {args.out}")
    return EXIT_OK


def _calibrate(args: argparse.Namespace, tmp: Path) -> None:
    from vision.camera_fit import (
        MIN_BOARD_VIEWS,
        board_on_field_points_m,
        build_calibration,
        calibrate_from_corners,
        detect_board,
        reprojection_errors_px,
        solve_extrinsics,
        solve_extrinsics_from_board,
    )
    from vision.io import read_image

    images = [(path, read_image(path)) for path in args.images]
    if args.field_points is not None:
        field_world, field_pixels = read_field_points(_existing_file(args.field_points))
        if len(field_world) < 4:
            raise _InputError(f"{args.field_points}: needs at least 4 field points, got "
                              f"{len(field_world)}")
        extrinsics_image = None
    else:
        extrinsics_image = read_image(args.image_for_extrinsics)

    size = (images[0][1].shape[1], images[0][1].shape[0])
    for path, image in images[1:]:
        if (image.shape[1], image.shape[0]) != size:
            raise _InputError(f"{path}: image size {image.shape[1]}×{image.shape[0]} differs "
                              f"from {images[0][0]}'s {size[0]}×{size[1]}")
    if extrinsics_image is not None and (extrinsics_image.shape[1],
                                         extrinsics_image.shape[0]) != size:
        raise _InputError(f"{args.image_for_extrinsics}: image size {extrinsics_image.shape[1]}"
                          f"×{extrinsics_image.shape[0]} differs from the checkerboard "
                          f"images' {size[0]}×{size[1]}")

    corners = []
    for path, image in images:
        found = detect_board(image, args.board)
        if found is None:
            print(f"{path}: no {args.board[0]}x{args.board[1]} checkerboard found, left out")
        else:
            corners.append(found)
    if len(corners) < MIN_BOARD_VIEWS:
        raise _InputError(f"checkerboard found in {len(corners)} of {len(images)} images; "
                          f"need at least {MIN_BOARD_VIEWS}")
    camera_matrix, dist, rms = calibrate_from_corners(corners, size, args.board, args.square_m)

    if extrinsics_image is None:
        rvec, tvec = solve_extrinsics(camera_matrix, dist, field_world, field_pixels)
        residual = reprojection_errors_px(camera_matrix, dist, rvec, tvec, field_world,
                                          field_pixels)
        source = f"{len(field_world)} field points"
    else:
        field_board = args.field_board or args.board
        field_square = args.field_square_m or args.square_m
        board_corners = detect_board(extrinsics_image, field_board)
        if board_corners is None:
            raise _InputError(f"{args.image_for_extrinsics}: no {field_board[0]}x"
                              f"{field_board[1]} checkerboard found")
        yaw = math.radians(args.board_yaw)
        rvec, tvec = solve_extrinsics_from_board(camera_matrix, dist, extrinsics_image,
                                                 board_corners, field_board, field_square,
                                                 args.board_origin, yaw)
        residual = reprojection_errors_px(
            camera_matrix, dist, rvec, tvec,
            board_on_field_points_m(field_board, field_square, args.board_origin, yaw),
            board_corners)
        source = f"the board in {args.image_for_extrinsics}"

    calibration = build_calibration(camera_matrix, dist, rvec, tvec, size)
    calibration.save(tmp)
    k = calibration.K
    centre = calibration.camera_center_m
    print(f"intrinsics from {len(corners)} of {len(images)} images: RMS reprojection "
          f"{rms:.3f} px")
    print(f"  fx {k[0, 0]:.2f}  fy {k[1, 1]:.2f}  cx {k[0, 2]:.2f}  cy {k[1, 2]:.2f} px")
    print("  k1 k2 p1 p2 k3 = " + " ".join(f"{v:.5f}" for v in calibration.dist_coeffs))
    print(f"pose from {source}: RMS reprojection {math.sqrt(float(np.mean(residual ** 2))):.3f} "
          f"px; camera at ({centre[0]:.3f}, {centre[1]:.3f}, {centre[2]:.3f}) m")


# --------------------------------------------------------------------- detect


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
    p.add_argument("--robot-height", type=nonneg_float, default=0.14, metavar="M",
                   help="height of the robot tops (marker plane), m (default 0.14)")
    p.add_argument("--draw", metavar="OUT.png", default=None,
                   help="write the image with what vision saw drawn on it: blobs, robots "
                        "(ID, heading, confidence), balls, and what was rejected and why "
                        "(an existing file is kept unless --force; never the image)")
    add_force(p)
    p.set_defaults(func=_cmd_detect)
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


def detections_to_json(det: FrameDetections, calibrated: bool) -> dict[str, object]:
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
    return {"robots": robots, "balls": balls, "rejected_off_field": det.rejected_off_field}


def _table(image: str, det: FrameDetections, calibrated: bool, auto: bool) -> str:
    off = (f", {det.rejected_off_field} off the field left out" if det.rejected_off_field
           else "")
    lines = [f"{image}: {len(det.robots)} robot(s), {len(det.balls)} ball(s){off}"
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


def _cmd_detect(args: argparse.Namespace) -> int:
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
    outputs = OutputSet(inputs=(args.image, args.calib, args.colors), force=args.force)
    try:
        draw_tmp = None if args.draw is None else outputs.file(args.draw, "--draw")
    except OutputError as exc:
        return _error(f"smallsize vision detect: {exc}")
    image = _read_image(args.image)
    if image is None:
        return _error(f"{args.image}: cannot read image (missing or not an image file)")
    from vision.pipeline import VisionPipeline  # after the input checks: the heavy part

    rejected: list[Rejection] = []
    try:
        pipeline = VisionPipeline(calibration, profile, robot_height_m=args.robot_height)
        det = pipeline.process(image, rejected=rejected if draw_tmp is not None else None)
    except CalibrationError as exc:
        return _error(f"{args.image}: {exc}")
    except ValueError as exc:
        return _error(f"{args.image}: {exc}")
    if draw_tmp is not None:
        from vision.draw import draw_overlay

        try:
            with outputs:
                overlay = draw_overlay(image, det, rejected, calibration, args.robot_height)
                if not cv2.imwrite(str(draw_tmp), overlay):
                    raise OutputError(f"--draw: {args.draw}: OpenCV cannot write this "
                                      "image format")
        except OutputError as exc:
            return _error(f"smallsize vision detect: {exc}")
    calibrated = calibration is not None
    if args.json:
        print(json.dumps(detections_to_json(det, calibrated)))
    else:
        print(_table(args.image, det, calibrated, profile is None))
        if args.draw is not None:
            print(f"wrote {args.draw} ({len(rejected)} rejected candidates drawn)")
    return 0


# ---------------------------------------------------------------------- track


class _OverlayVideo:
    """``vision track --overlay``: every frame with what vision saw drawn on it (mp4v)."""

    def __init__(self, path: Path, name: str, calibration: CameraCalibration,
                 robot_height_m: float) -> None:
        self._path = path
        self._name = name
        self._writer: cv2.VideoWriter | None = None
        self._fps = 0.0
        self._calibration = calibration
        self._height_m = robot_height_m

    def open(self, fps: float) -> None:
        """Take the video's frame rate (before the first frame)."""
        self._fps = fps

    def frame(self, image: np.ndarray, det: FrameDetections,
              rejected: tuple[Rejection, ...]) -> None:
        from vision.draw import draw_overlay

        if self._writer is None:
            height, width = image.shape[:2]
            writer = cv2.VideoWriter(str(self._path), cv2.VideoWriter_fourcc(*"mp4v"),
                                     self._fps, (width, height))
            if not writer.isOpened():
                raise OutputError(f"--overlay: {self._name}: cannot open an mp4v video writer")
            self._writer = writer
        self._writer.write(draw_overlay(image, det, rejected, self._calibration,
                                        self._height_m))

    def close(self) -> None:
        if self._writer is not None:
            self._writer.release()
            self._writer = None


def _cmd_track(args: argparse.Namespace) -> int:
    """Detect and track robots over a video; one CSV row per tracked robot per frame."""
    from vision.io import write_poses_csv
    from vision.track import track_video

    _existing_file(args.calib)
    outputs = OutputSet(inputs=(args.video, args.calib, args.colors), force=args.force)
    tmp = outputs.file(args.out, "--out")  # refused before anything is read or written
    overlay_tmp = None if args.overlay is None else outputs.file(args.overlay, "--overlay")
    with outputs:
        overlay = None if overlay_tmp is None else _OverlayVideo(
            overlay_tmp, args.overlay, CameraCalibration.load(args.calib), args.robot_height)
        tracking = track_video(args.video, args.calib, colors=args.colors,
                               robot_height_m=args.robot_height, undistort=args.undistort,
                               timeout_s=args.timeout, prefetch=True,
                               on_frame=None if overlay is None else overlay.frame)
        if overlay is not None:
            overlay.open(tracking.fps)
        counts: list[int] = []

        def rows() -> Iterator[PoseRow]:
            for frame in tracking:
                counts.append(len(frame.robots))
                yield from frame.pose_rows()

        start = time.perf_counter()  # wall clock for the report only
        try:
            n_rows = write_poses_csv(tmp, rows())
        finally:
            if overlay is not None:
                overlay.close()
        elapsed = time.perf_counter() - start
    out = args.out
    frames = len(counts)
    rate = frames / elapsed if elapsed > 0 else math.inf
    per_frame = (f"{np.mean(counts):.2f} (min {min(counts)}, max {max(counts)})" if counts
                 else "0")
    print(f"{args.video}: {tracking.media_summary()}")
    print(f"robots per frame: {per_frame}; {n_rows} rows")
    print(f"{rate:.1f} frames/s")
    print(f"wrote {out}")
    if args.overlay is not None:
        print(f"wrote {args.overlay}")
    tracking.check_media()  # more than vision.track.MAX_BAD_SHARE bad frames: exit 2
    return EXIT_OK


# ---------------------------------------------------------------------- serve


def _cmd_serve(args: argparse.Namespace) -> int:
    """Publish the pipeline's detections (and geometry, tracked frames) as the league's
    packets; exit 0 at the end of the source, 130 on Ctrl-C (the recording kept)."""
    from experiments.outputs import check_file
    from sslproto.logfile import LogWriter
    from vision.serve import ServeConfig, VisionServer, latency_summary, open_source

    calibration = CameraCalibration.load(_existing_file(args.calib))
    profile = ColorProfile.load(_existing_file(args.colors)) if args.colors else None
    if args.record:
        check_file(args.record, option="--record", inputs=(args.source, args.calib,
                                                           args.colors), force=args.force)
    source = open_source(args.source, args.as_fast_as_possible)
    config = ServeConfig(camera_id=args.camera_id, vision_address=args.vision_address,
                         tracked=args.tracked, tracker_address=args.tracker_address,
                         as_fast_as_possible=args.as_fast_as_possible,
                         max_frames=args.max_frames, interface=args.multicast_interface,
                         ttl=args.ttl, robot_height_m=args.robot_height)
    from vision.calibration import FIELD_NAMES
    from vision.pipeline import VisionPipeline  # after the input checks: the heavy part

    field = FIELD_NAMES[args.field]() if args.field else None
    pipeline = VisionPipeline(calibration, profile, robot_height_m=args.robot_height,
                              **({} if field is None else {"field": field}))
    server = VisionServer(source, calibration, config, pipeline=pipeline, field=field)
    recorder = LogWriter(args.record, overwrite=True) if args.record else None
    server.recorder = recorder
    where = f"{args.vision_address}" + (f", tracker {args.tracker_address}" if args.tracked
                                        else "")
    print(f"serving {source.name} ({source.size[0]}×{source.size[1]}, {source.fps:g} fps"
          f"{', as fast as possible' if args.as_fast_as_possible else ''}) as camera "
          f"{args.camera_id} on {where}", flush=True)
    try:
        stats = server.run()
    except KeyboardInterrupt:
        kept = recorder.close() if recorder is not None else None
        print(f"smallsize vision serve: interrupted after {server.stats.frames} frames; "
              f"{f'kept {kept}' if kept is not None else 'nothing written'}",
              file=sys.stderr)
        return 130
    except BaseException:
        if recorder is not None:
            recorder.abort()
        raise
    summary = latency_summary(stats.timings)
    latency = (f"; t_sent − t_capture median {summary['latency_median_ms']:.2f} ms, "
               f"p99 {summary['latency_p99_ms']:.2f} ms (pipeline median "
               f"{summary['pipeline_median_ms']:.2f} ms)" if stats.timings else "")
    print(f"{stats.frames} frames: {stats.detection_packets} detection, "
          f"{stats.geometry_packets} geometry, {stats.tracker_packets} tracker packets; "
          f"{stats.send_errors} send errors{latency}")
    if recorder is not None:
        print(f"wrote {recorder.close()}")
    return EXIT_OK


def add_serve_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``serve`` on the ``vision`` subparsers."""
    from experiments.cli.common import address_arg, interface_arg, ttl_arg
    from sslproto.defaults import TRACKER, VISION

    serve = subparsers.add_parser(
        "serve", help="publish detections as SSL-Vision packets (UDP multicast or unicast)",
        description="Run the vision pipeline over a video file or a camera and publish "
                    "SSL_WrapperPacket detection frames (mm, rad; t_capture from the "
                    "frame, t_sent at send), a geometry packet from the calibration and "
                    "the field at start and every 3 s, and with --tracked the tracker's "
                    "TrackerWrapperPackets (m, m/s). Multicast stays on this host unless "
                    "--multicast-interface and --ttl say otherwise.")
    serve.add_argument("source", metavar="SOURCE",
                       help="video file (played at its frame rate) or camera index (0, 1, "
                            "...: an OpenCV capture device)")
    serve.add_argument("--calib", required=True, metavar="CALIB.yaml",
                       help="camera calibration (OpenCV YAML; its image size is the source's)")
    serve.add_argument("--camera-id", type=bounded_int(0, 255), default=0, metavar="N",
                       help="camera id in the packets (default 0)")
    serve.add_argument("--vision-address", type=address_arg, default=VISION,
                       metavar="HOST:PORT",
                       help=f"where detection and geometry packets go (default {VISION}; "
                            "a unicast 127.0.0.1:PORT works too)")
    serve.add_argument("--tracked", action="store_true",
                       help="also publish the tracker's TrackerWrapperPackets")
    serve.add_argument("--tracker-address", type=address_arg, default=TRACKER,
                       metavar="HOST:PORT", help=f"where tracked frames go (default {TRACKER})")
    serve.add_argument("--as-fast-as-possible", action="store_true",
                       help="process a video as fast as it decodes, not at its frame rate")
    serve.add_argument("--max-frames", type=bounded_int(1, 10**9), default=None, metavar="N",
                       help="stop after N frames")
    serve.add_argument("--multicast-interface", type=interface_arg, default="127.0.0.1",
                       metavar="IPV4",
                       help="interface multicast leaves through (default 127.0.0.1: this "
                            "host only)")
    serve.add_argument("--ttl", type=ttl_arg, default=0,
                       help="multicast time-to-live (default 0: this host; 1: the field "
                            "network)")
    serve.add_argument("--record", metavar="FILE.log",
                       help="also write every sent packet to an SSL log file (.log or "
                            ".log.gz; an existing file is kept unless --force)")
    add_force(serve)
    serve.add_argument("--colors", default=None, metavar="PROFILE.yaml",
                       help="colour profile YAML (default: calibrated automatically from "
                            "the first frame)")
    serve.add_argument("--robot-height", type=nonneg_float, default=0.14, metavar="M",
                       help="height of the marker plane above the floor, m (default 0.14)")
    serve.add_argument("--field", choices=("lab", "division_a", "division_b"), default=None,
                       help="the field of the geometry packet (and of the off-field check) "
                            "when the calibration's 'field' key names none (default: the "
                            "pipeline's, Division A)")
    serve.set_defaults(func=_guarded(_cmd_serve))
    return serve


# ------------------------------------------------------------------- evaluate


def _cmd_evaluate(args: argparse.Namespace) -> int:
    """Compare a pose CSV with a truth CSV; print the per-robot and overall table."""
    from vision.evaluate import evaluate, format_report
    from vision.io import read_poses_csv, read_truth_csv

    poses = read_poses_csv(_existing_file(args.poses))
    truth = read_truth_csv(_existing_file(args.truth))
    print(format_report(evaluate(poses, truth)))
    return EXIT_OK


# ------------------------------------------------------------------- register


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``vision`` (calibrate, detect, track, serve, evaluate) to a parser's subcommands."""
    vision = subparsers.add_parser(
        "vision", help="overhead-camera vision: calibrate, detect, track, serve, evaluate",
        description="Overhead-camera vision: camera calibration, SSL pattern detection, "
                    "robot tracking and evaluation against ground truth.")
    vision_subparsers = vision.add_subparsers(dest="vision_command", metavar="COMMAND")

    cal = vision_subparsers.add_parser(
        "calibrate", help="camera calibration from checkerboard images (OpenCV YAML)",
        description="Fit the camera matrix and distortion (k1 k2 p1 p2 k3) to views of a "
                    "checkerboard, then the camera's pose on the field from known field "
                    "points (--field-points) or from a checkerboard lying on the field "
                    "(--image-for-extrinsics), and write the OpenCV FileStorage YAML of "
                    "DESIGN.md §6.")
    cal.add_argument("images", nargs="+", metavar="IMAGES",
                     help="checkerboard images (one camera, one size; 10-20 views at varied "
                          "tilts covering the image corners)")
    cal.add_argument("--board", type=_board_size, required=True, metavar="COLSxROWS",
                     help="inner corners of the checkerboard, e.g. 9x6")
    cal.add_argument("--square-m", type=positive_float, required=True, metavar="S",
                     help="side of one checkerboard square, m")
    cal.add_argument("--field-points", metavar="FILE.csv",
                     help="known field points and where they are in the camera's (distorted) "
                          "image: CSV with columns x_m,y_m,z_m,pixel_x,pixel_y (world frame "
                          "of DESIGN.md §3, at least 4 points)")
    cal.add_argument("--image-for-extrinsics", metavar="IMAGE",
                     help="camera image of a checkerboard lying face up on the field: its "
                          "first inner corner at --board-origin, its rows along --board-yaw, "
                          "the next row 90° to the left, the square outside the first corner "
                          "black")
    cal.add_argument("--board-origin", type=_point, default=(0.0, 0.0, 0.0),
                     metavar="X,Y[,Z]",
                     help="world position of the field board's first inner corner, m "
                          "(default 0,0,0; write negative values as --board-origin=-1,0.5)")
    cal.add_argument("--board-yaw", type=finite_float, default=0.0, metavar="DEG",
                     help="direction of the field board's rows, counter-clockwise from world "
                          "+x, degrees (default 0)")
    cal.add_argument("--field-board", type=_board_size, default=None, metavar="COLSxROWS",
                     help="inner corners of the field board (default: --board)")
    cal.add_argument("--field-square-m", type=positive_float, default=None, metavar="S",
                     help="square side of the field board, m (default: --square-m)")
    cal.add_argument("--out", required=True, metavar="CALIB.yaml",
                     help="calibration file to write (an existing file is kept unless --force; "
                          "never one of the images)")
    add_force(cal)
    cal.set_defaults(func=_guarded(_cmd_calibrate))

    add_detect_parser(vision_subparsers)

    track = vision_subparsers.add_parser(
        "track", help="detect and track robots over a video, write poses CSV",
        description="Run the vision pipeline and the robot tracker over every frame of a "
                    "video and write one row per tracked robot per frame: "
                    "frame,t_s,team,robot_id,x_m,y_m,theta_rad,confidence.")
    track.add_argument("video", metavar="VIDEO", help="video file (e.g. lossless FFV1 .avi)")
    track.add_argument("--calib", required=True, metavar="CALIB.yaml",
                       help="camera calibration of the video (OpenCV YAML)")
    track.add_argument("--out", required=True, metavar="POSES.csv",
                       help="pose CSV to write (an existing file is kept unless --force; never "
                            "the video or an input)")
    add_force(track)
    track.add_argument("--robot-height", type=nonneg_float, default=0.14, metavar="M",
                       help="height of the marker plane above the floor, m (default 0.14)")
    track.add_argument("--colors", default=None, metavar="PROFILE.yaml",
                       help="colour profile YAML (default: calibrated automatically from "
                            "the first frame; pass one saved from a frame with robots when "
                            "the video starts empty)")
    track.add_argument("--undistort", choices=("points", "frame"), default="points",
                       help="undistort blob centres (points, the default) or whole frames "
                            "(frame)")
    track.add_argument("--timeout", type=positive_float, default=0.5, metavar="S",
                       help="drop a robot after this long without a measurement, s "
                            "(default 0.5)")
    track.add_argument("--overlay", default=None, metavar="OUT.mp4",
                       help="also write the video with what vision saw drawn on every frame "
                            "(blobs, robots, balls, rejections and why; mp4v)")
    track.set_defaults(func=_guarded(_cmd_track))

    add_serve_parser(vision_subparsers)

    ev = vision_subparsers.add_parser(
        "evaluate", help="compare a poses CSV with ground truth",
        description="Match poses to truth by (frame, team, robot_id); print per robot and "
                    "overall: detection rate, position RMS/max (mm), heading RMS/max (deg), "
                    "false positives.")
    ev.add_argument("poses", metavar="POSES.csv", help="poses from 'vision track'")
    ev.add_argument("--truth", required=True, metavar="TRUTH.csv",
                    help="truth CSV: frame,t_s,team,robot_id,x_m,y_m,theta_rad")
    ev.set_defaults(func=_guarded(_cmd_evaluate))
    return vision
