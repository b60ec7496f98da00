"""``smallsize measure VIDEO``: the paper's measurements on a team's own robot.

``register(sub)`` adds the command to the top-level parser's subcommands. Bad
input — a missing or unreadable file, a bad ``--robot`` or ``--targets``, a
robot never seen, no still segment where turns are to be measured — ends
with exit status 2 and one line on stderr (argparse's own usage errors also
exit with 2).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from experiments.cli.common import nonneg_float, positive_float

EXIT_OK = 0
EXIT_BAD_INPUT = 2


def _robot(text: str) -> tuple[str, int]:
    from experiments.measure import parse_robot

    try:
        return parse_robot(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _targets(text: str) -> tuple[float, ...]:
    """``90,180,270,360`` → degrees."""
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated degrees such as 90,180,270,360, got {text!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite degrees, got {text!r}")
    return values


def _odd(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an odd integer, got {text!r}") from None
    if value < 1 or value % 2 == 0:
        raise argparse.ArgumentTypeError(f"must be an odd integer >= 1, got {text!r}")
    return value


def _cmd_measure(args: argparse.Namespace) -> int:
    """Track the robot, measure, write measure.json, track.csv and plots, print the table."""
    from experiments.measure import (
        MeasureConfig,
        MeasureError,
        format_report,
        measure_track,
        measurement_document,
        plot_heading,
        plot_straight,
        track_robot,
    )
    from experiments.outputs import OutputError, OutputSet, check_folder
    from vision.calibration import CalibrationError
    from vision.io import MediaError, write_poses_csv

    team, robot_id = args.robot
    out = Path(args.out) if args.out else Path("out") / f"measure-{Path(args.video).stem}"
    inputs = (args.video, args.calib, args.colors)
    names = ("measure.json", "track.csv", "heading.png", "straight.png")
    try:
        config = MeasureConfig(
            max_speed_mps=args.still_speed, max_yaw_rate_rad_s=math.radians(args.still_yaw_rate),
            min_duration_s=args.min_still, rate_window_s=args.rate_window,
            max_gap_s=args.max_gap, median_samples=args.median,
            initial_window_s=args.initial_window)
        for name, path in (("VIDEO", args.video), ("--calib", args.calib),
                           ("--colors", args.colors)):
            if path is not None and not Path(path).is_file():
                raise MeasureError(f"{name} {path}: no such file")
        check_folder(out, option="--out", inputs=inputs, names=names)
        vt = track_robot(args.video, args.calib, team, robot_id, colors=args.colors,
                         robot_height_m=args.robot_height, undistort=args.undistort)
        targets = [math.radians(v) for v in args.targets] if args.targets else None
        m = measure_track(vt.track, config, kind=args.kind, targets_rad=targets,
                          relative_to=args.relative_to)
        files = {"track_csv": "track.csv", "heading_png": "heading.png"}
        # All files into a staging folder inside --out, renamed together when complete.
        with OutputSet(inputs=inputs) as outputs:
            stage = outputs.folder(out, "--out", names=names)
            write_poses_csv(stage / "track.csv", vt.rows)
            plot_heading(vt.track, m, stage / "heading.png", targets)
            if m.straight is not None:
                plot_straight(vt.track, m.straight, stage / "straight.png")
                files["straight_png"] = "straight.png"
            doc = measurement_document(vt, m, config, str(args.video), str(args.calib), files)
            (stage / "measure.json").write_text(
                json.dumps(doc, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    except (MeasureError, MediaError, CalibrationError, OSError, ValueError,
            OutputError) as exc:
        print(f"smallsize measure: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT

    print(format_report(vt, m, config))
    for w in m.warnings:
        print(f"smallsize measure: warning: {w}", file=sys.stderr)
    print(f"\nwrote {out}/measure.json, " + ", ".join(f"{out}/{f}" for k, f in files.items()
                                                     if k != "track_csv")
          + f", {out}/track.csv ({vt.wall_time_s:.1f} s, "
          f"{vt.wall_time_s / vt.duration_s:.2f} s per video second)")
    return EXIT_OK


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``measure`` to a parser's subcommands."""
    from experiments.measure import MeasureConfig

    d = MeasureConfig()  # the defaults shown in --help
    p = sub.add_parser(
        "measure", help="measure a robot's turns (Table 1) or straight run (Fig. 4) in a video",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            "Track one robot through the vision pipeline in a video of a real or rendered "
            "robot, find where it stands still, and measure its turns against commanded "
            "angles (the paper's Table 1) or its straight run (Fig. 4).\n\n"
            "Still segments: speed <= --still-speed and |yaw rate| <= --still-yaw-rate (rates "
            "are least-squares slopes over --rate-window after a --median running median) for "
            "at least --min-still; still frames less than --max-gap apart are one segment. A "
            "segment's pose is its mean half a rate window inside both ends; headings are "
            "unwrapped through the motion, so a full turn reads 360, not 0.\n\n"
            "Targets (--targets 90,180,270,360): with --relative-to first (default) target k "
            "is the heading of still segment k minus that of still segment 0 (cumulative from "
            "the first segment: segment 1 vs 90, segment 2 vs 180, ...); with --relative-to "
            "previous it is segment k minus segment k-1 (each turn on its own). error = turn - "
            "target, counter-clockwise positive. Extra segments or targets are reported as "
            "unmatched (a warning, exit 0).\n\n"
            "Straight run: heading error from the initial heading (mean over --initial-window) "
            "and lateral deviation from the best-fit line through the track (and from the "
            "start line along the initial heading), max |.| and RMS. --kind auto takes a track "
            "that extends >= 0.1 m along a line with a heading span <= 45 deg as straight.\n\n"
            "Writes DIR/measure.json (schema smallsize.measure/1), DIR/track.csv (the robot's "
            "poses in the frames it was measured in), DIR/heading.png and, for a straight "
            "run, DIR/straight.png; prints the table. Bad input: exit 2, one line on stderr."))
    p.add_argument("video", metavar="VIDEO", help="video file (e.g. lossless FFV1 .avi)")
    p.add_argument("--calib", required=True, metavar="CALIB.yaml",
                   help="camera calibration of the video (OpenCV YAML)")
    p.add_argument("--robot", required=True, type=_robot, metavar="TEAM:ID",
                   help="the robot to measure, e.g. blue:3 (team blue or yellow, ID 0-15)")
    p.add_argument("--targets", type=_targets, default=None, metavar="DEG,...",
                   help="commanded turns, degrees counter-clockwise, e.g. 90,180,270,360 "
                        "(see --relative-to)")
    p.add_argument("--relative-to", choices=("first", "previous"), default="first",
                   help="a target is the turn from still segment 0 (first, cumulative; "
                        "default) or from the previous still segment (previous)")
    p.add_argument("--kind", choices=("auto", "turns", "straight"), default="auto",
                   help="what the video shows (default auto)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default out/measure-<video name>); its files are "
                        "replaced together once all are written")
    p.add_argument("--colors", default=None, metavar="FILE",
                   help="colour profile YAML (default: calibrated from the first frame)")
    p.add_argument("--robot-height", type=nonneg_float, default=0.14, metavar="M",
                   help="height of the marker plane above the floor, m (default 0.14)")
    p.add_argument("--undistort", choices=("points", "frame"), default="points",
                   help="undistort blob centres (points, default) or whole frames")
    p.add_argument("--still-speed", type=positive_float, default=d.max_speed_mps, metavar="M_S",
                   help=f"still: centre speed at most this, m/s (default {d.max_speed_mps:g})")
    p.add_argument("--still-yaw-rate", type=positive_float,
                   default=math.degrees(d.max_yaw_rate_rad_s), metavar="DEG_S",
                   help="still: |yaw rate| at most this, deg/s (default "
                        f"{math.degrees(d.max_yaw_rate_rad_s):g})")
    p.add_argument("--min-still", type=positive_float, default=d.min_duration_s, metavar="S",
                   help=f"shortest still segment, s (default {d.min_duration_s:g}; must exceed "
                        "--rate-window)")
    p.add_argument("--rate-window", type=positive_float, default=d.rate_window_s, metavar="S",
                   help=f"time window of the rate slopes, s (default {d.rate_window_s:g})")
    p.add_argument("--max-gap", type=positive_float, default=d.max_gap_s, metavar="S",
                   help="still frames closer than this are one segment (bridges missed or "
                        f"noisy frames), s (default {d.max_gap_s:g}; below --rate-window)")
    p.add_argument("--median", type=_odd, default=d.median_samples, metavar="N",
                   help=f"running median before the slopes, samples (odd; default "
                        f"{d.median_samples})")
    p.add_argument("--initial-window", type=positive_float, default=d.initial_window_s,
                   metavar="S", help="straight run: initial heading and position averaged "
                                     f"over this first part, s (default {d.initial_window_s:g})")
    p.set_defaults(func=_cmd_measure)
    return p
