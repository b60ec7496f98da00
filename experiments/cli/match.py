"""``smallsize match``, ``smallsize tournament`` and ``smallsize bench match``.

Registered into the ``smallsize`` parser by :func:`register` (called from
``experiments.cli.build_parser``, which hands it the ``bench`` group too)::

    smallsize match [--division B|A] [--duration S] [--blue MODE] [--yellow MODE]
                    [--seed N] [--vision fast|camera] [--video OUT.mp4]
                    [--log OUT.jsonl] [--ssl-log OUT.log] [--json OUT.json]
                    [--controller firmware|python] [--view [--view-port 8082] [--view-speed X]]
    smallsize tournament --matches N --blue MODE --yellow MODE [--jobs N]
                    [--duration S] [--seed N] [--json OUT]
                    [--backend local|ray] [--address HOST:PORT|auto]
    smallsize bench match [--json] [--profile] [--controller firmware|python] [--quick]

Bad values exit with code 2 and a message on stderr; so do output paths
(``--json``, ``--log``, ``--video``) that cannot be written or exist (without
``--force``), before anything runs. The outputs are written beside their targets and
replace them together after the match (:mod:`experiments.outputs`).
The handlers check the arguments and call :mod:`experiments.match`,
:mod:`experiments.tournament` and :mod:`experiments.match_bench`.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from experiments.cli.common import (
    MAX_JOBS,
    MAX_MATCHES,
    MAX_REPEATS,
    ONE_DAY_S,
    add_allow_long,
    add_backend,
    add_force,
    backend_from_args,
    bounded_int,
    check_count,
    check_duration,
    check_jobs,
    check_seed_span,
    finite_float,
    positive_float,
    report_task_errors,
    seed,
)
from robot_ctrl.estimators import MODES

if TYPE_CHECKING:
    from experiments.match import MatchResult
    from experiments.tournament import TournamentResult

_DIVISIONS = ("B", "A")
_VISIONS = ("fast", "camera")


def _fail(command: str, message: str) -> int:
    print(f"smallsize {command}: {message}", file=sys.stderr)
    return 2


def _check_common(args: argparse.Namespace) -> str | None:
    """A message for a bad duration or seed, else None."""
    message = check_duration(args.duration, "--duration", args.allow_long)
    if message:
        return message
    if args.seed < 0:
        return f"--seed: must be >= 0, got {args.seed}"
    return None


def _fmt_deg(value: float) -> str:
    return f"{value:.2f}°" if math.isfinite(value) else "–"


def format_match(result: MatchResult) -> str:
    """The score and the stats table of a :class:`experiments.match.MatchResult`."""
    cfg = result.config
    b, y = result.blue, result.yellow
    lines = [
        f"Division {cfg.division}, {cfg.duration_s:g} s (2 × {cfg.half_duration_s:g} s), "
        f"{cfg.team_size} v {cfg.team_size}, seed {cfg.seed}, {cfg.vision} vision",
        "",
        f"  blue ({b.mode}) {result.score[0]} : {result.score[1]} ({y.mode}) yellow",
        "",
        f"  {'':34s} {'blue':>10s} {'yellow':>10s}",
    ]
    rows = [
        ("goals", str(b.goals), str(y.goals)),
        ("shots", str(b.shots), str(y.shots)),
        ("shots on target", str(b.shots_on_target), str(y.shots_on_target)),
        ("possession", f"{100 * b.possession:.1f} %", f"{100 * y.possession:.1f} %"),
        ("fouls", str(b.fouls), str(y.fouls)),
        ("shot-direction error (mean |err|)", _fmt_deg(b.shot_direction_error_deg),
         _fmt_deg(y.shot_direction_error_deg)),
    ]
    lines += [f"  {name:34s} {bv:>10s} {yv:>10s}" for name, bv, yv in rows]
    lines += ["", f"{result.sim_time_s:.1f} s simulated in {result.wall_time_s:.1f} s "
              f"({result.real_time_factor:.1f}× real time), {len(result.events)} events"]
    return "\n".join(lines)


def _json_text(doc: dict) -> str:
    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def _cmd_match(args: argparse.Namespace) -> int:
    from experiments import match
    from experiments.outputs import OutputError, OutputSet

    message = _check_common(args)
    if message:
        return _fail("match", message)
    try:
        cfg = match.MatchConfig(division=args.division, duration_s=args.duration,
                                blue_mode=args.blue, yellow_mode=args.yellow, seed=args.seed,
                                vision=args.vision,
                                video=Path(args.video) if args.video else None,
                                log=Path(args.log) if args.log else None,
                                ssl_log=Path(args.ssl_log) if args.ssl_log else None,
                                view_port=args.view_port if args.view else None,
                                view_speed=args.view_speed,
                                controller_runs_on=args.controller)
    except ValueError as exc:
        return _fail("match", str(exc))
    if args.video and not args.video.lower().endswith(".mp4"):
        return _fail("match", f"--video: must be an .mp4 file, got {args.video!r}")
    outputs = OutputSet(force=args.force)
    try:
        # Checked (and their temporaries named) before the match runs; renamed after it.
        json_tmp = outputs.file(args.json, "--json") if args.json else None
        video_tmp = outputs.file(args.video, "--video") if args.video else None
        log_tmp = outputs.file(args.log, "--log") if args.log else None
        ssl_tmp = outputs.file(args.ssl_log, "--ssl-log") if args.ssl_log else None
    except OutputError as exc:
        outputs.discard()
        return _fail("match", str(exc))
    if args.view:
        print(f"viewer on http://127.0.0.1:{args.view_port}/ (the match plays at "
              f"{args.view_speed:g}× real time)", flush=True)
    with outputs:
        try:
            result = match.run_match(replace(cfg, video=video_tmp, log=log_tmp,
                                             ssl_log=ssl_tmp),
                                     progress=sys.stderr.isatty())
            if json_tmp is not None:
                json_tmp.write_text(_json_text(result.to_json()), encoding="utf-8")
        except (OSError, ValueError) as exc:
            outputs.discard()
            return _fail("match", str(exc))
        try:
            outputs.commit()
        except (OSError, OutputError) as exc:
            return _fail("match", str(exc))
    print(format_match(result))
    if result.rejected_actions:
        print(f"warning: the simulator refused {result.rejected_actions} robot action(s)",
              file=sys.stderr)
    if args.json:
        print(f"wrote {args.json}")
    for what, path in (("video", args.video), ("log", args.log), ("SSL log", args.ssl_log)):
        if path:
            print(f"wrote {what} {path}")
    return 0


def format_tournament(result: TournamentResult) -> str:
    """Per-side win/draw/loss, goals and shot accuracy of a tournament."""
    c = result.config
    lines = [f"{c.matches} match(es), Division {c.division}, {c.duration_s:g} s each, "
             f"seeds {c.seed}–{c.seed + c.matches - 1}, {c.vision} vision", ""]
    lines.append("  " + "  ".join(f"seed {r.config.seed}: {r.score[0]}:{r.score[1]}"
                                  for r in result.matches))
    lines.append("")
    lines.append(f"  {'side':7s} {'mode':8s} {'W':>3s} {'D':>3s} {'L':>3s} {'goals':>7s} "
                 f"{'shots':>6s} {'on tgt':>6s} {'accuracy':>9s} {'dir. error':>10s} "
                 f"{'possession':>10s}")
    for team in ("blue", "yellow"):
        s = result.side(team)
        acc = f"{100 * s.shot_accuracy:.1f} %" if math.isfinite(s.shot_accuracy) else "–"
        lines.append(f"  {team:7s} {s.mode:8s} {s.wins:3d} {s.draws:3d} {s.losses:3d} "
                     f"{s.goals_for:3d}:{s.goals_against:<3d} {s.shots:6d} "
                     f"{s.shots_on_target:6d} {acc:>9s} "
                     f"{_fmt_deg(s.shot_direction_error_deg):>10s} "
                     f"{100 * s.possession:8.1f} %")
    lines += ["", f"wall time {result.wall_time_s:.1f} s"]
    return "\n".join(lines)


def _cmd_tournament(args: argparse.Namespace) -> int:
    from experiments import tournament
    from experiments.execution import BackendError, TaskError
    from experiments.outputs import OutputError, OutputSet

    message = _check_common(args)
    if message:
        return _fail("tournament", message)
    message = (check_count(args.matches, "--matches", MAX_MATCHES)
               or check_seed_span(args.seed, args.matches, "--matches"))
    if message:
        return _fail("tournament", message)
    jobs = args.jobs if args.jobs is not None else max(1, min(args.matches,
                                                              os.cpu_count() or 1))
    message = check_jobs(jobs)
    if message:
        return _fail("tournament", message)
    try:
        cfg = tournament.TournamentConfig(matches=args.matches, blue_mode=args.blue,
                                          yellow_mode=args.yellow, duration_s=args.duration,
                                          seed=args.seed, jobs=jobs)
        backend = backend_from_args(args, jobs)
    except (ValueError, BackendError) as exc:
        return _fail("tournament", str(exc))
    outputs = OutputSet(force=args.force)
    try:
        json_tmp = outputs.file(args.json, "--json") if args.json else None
    except OutputError as exc:
        outputs.discard()
        return _fail("tournament", str(exc))
    with outputs:
        try:
            result = tournament.run_tournament(cfg, progress=sys.stderr.isatty(),
                                               backend=backend)
        except TaskError as exc:
            outputs.discard()
            return report_task_errors("tournament", exc)
        except BackendError as exc:
            outputs.discard()
            return _fail("tournament", str(exc))
        if json_tmp is not None:
            json_tmp.write_text(_json_text(result.to_json()), encoding="utf-8")
        try:
            outputs.commit()
        except (OSError, OutputError) as exc:
            return _fail("tournament", str(exc))
    print(format_tournament(result))
    if args.json:
        print(f"wrote {args.json}")
    return 0


def _cmd_bench_match(args: argparse.Namespace) -> int:
    from experiments.match_bench import bench_match_series, profile_match

    message = check_duration(args.duration, "--duration", args.allow_long)
    if message:
        return _fail("bench match", message)
    if args.profile:
        print(profile_match(args.duration, controller=args.controller))
        return 0
    points = bench_match_series(args.duration, args.repeats, controller=args.controller,
                                divisions=("B",) if args.quick else ("B", "A"))
    six = points[0]
    if args.json:
        print(json.dumps({
            "controller": args.controller,
            "rtf_match_wall": round(six.rtf_wall, 2), "rtf_match_cpu": round(six.rtf_cpu, 2),
            "series": [{"division": p.division, "robots_per_team": p.robots_per_team,
                        "rtf_match_wall": round(p.rtf_wall, 2),
                        "rtf_match_cpu": round(p.rtf_cpu, 2),
                        "simulator_alone_rtf": round(p.simulator_alone_rtf, 2),
                        "ratio": round(p.ratio, 3)} for p in points]}))
        return 0
    print(f"matches (physics, sensors, {args.controller} controllers, fast vision, referee, "
          f"team AIs), median of {args.repeats} matches of {args.duration:g} s, each beside "
          "its simulator alone (same world, no game)")
    for p in points:
        print(f"  {p.robots_per_team} v {p.robots_per_team} Division {p.division}: "
              f"{p.rtf_wall:6.1f}× real time (wall clock), {p.rtf_cpu:6.1f}× (CPU time); "
              f"simulator alone {p.simulator_alone_rtf:6.1f}× (ratio {p.ratio:.2f})")
    return 0


def _add_modes(p: argparse.ArgumentParser) -> None:
    p.add_argument("--blue", choices=MODES, default="fusion", metavar="MODE",
                   help=f"blue's heading estimator ({' | '.join(MODES)}; default fusion)")
    p.add_argument("--yellow", choices=MODES, default="fusion", metavar="MODE",
                   help=f"yellow's heading estimator ({' | '.join(MODES)}; default fusion)")


def register(sub: argparse._SubParsersAction, bench_sub: argparse._SubParsersAction) -> None:
    """Add ``match`` and ``tournament`` to the ``smallsize`` subcommands ``sub`` and
    ``match`` to the ``bench`` group ``bench_sub``."""
    match = sub.add_parser(
        "match", help="play a simulated match and report the score and statistics",
        description="Play one simulated SSL match: both teams' robots run the onboard "
                    "heading controller with the chosen estimator; prints the score and "
                    "goals, shots, shots on target, possession, fouls and the mean "
                    "shot-direction error per team.")
    match.add_argument("--division", choices=_DIVISIONS, default="B",
                       help="B: 9 × 6 m, 6 v 6 (default); A: 12 × 9 m, 11 v 11")
    match.add_argument("--duration", type=finite_float, default=600.0, metavar="S",
                       help="whole match in simulated seconds, two halves (> 0, at most "
                            f"{ONE_DAY_S:g} without --allow-long; default 600)")
    add_allow_long(match, "--duration")
    _add_modes(match)
    match.add_argument("--seed", type=seed, default=1, metavar="N",
                       help="seed, 0 <= N < 2**63 (default 1)")
    match.add_argument("--vision", choices=_VISIONS, default="fast",
                       help="fast: truth + noise + latency (default); camera: rendered "
                            "frames through the vision pipeline (Division B only, slow)")
    match.add_argument("--video", metavar="OUT.mp4", help="write a top-view video")
    match.add_argument("--log", metavar="OUT.jsonl", help="write one JSON line per frame")
    match.add_argument("--ssl-log", metavar="OUT.log",
                       help="write the match as an SSL log file (.log or .log.gz): the "
                            "detections the teams saw and the referee's messages")
    match.add_argument("--json", metavar="OUT.json", help="write the result as JSON")
    match.add_argument("--controller", choices=("firmware", "python"), default="firmware",
                       help="what runs each robot's controller: the C99 firmware (double "
                            "build, the default: the same match bit for bit, faster) or the "
                            "Python reference")
    match.add_argument("--view", action="store_true",
                       help="watch the match in the web viewer (smallsize view) while it "
                            "plays, paced to --view-speed × real time; results unchanged")
    match.add_argument("--view-port", type=bounded_int(0, 65535), default=8082,
                       metavar="PORT", help="the viewer's TCP port (default 8082)")
    match.add_argument("--view-speed", type=positive_float, default=1.0, metavar="X",
                       help="simulated seconds per wall second while viewed (default 1)")
    add_force(match)
    match.set_defaults(func=_cmd_match)

    tour = sub.add_parser(
        "tournament", help="play seeded matches in parallel and compare two estimator modes",
        description="Play N matches (seeds seed, seed+1, ...) in worker processes or on a "
                    "Ray cluster; the results depend on neither --jobs nor --backend.")
    tour.add_argument("--matches", type=int, required=True, metavar="N",
                      help=f"matches, 1-{MAX_MATCHES}")
    _add_modes(tour)
    tour.add_argument("--jobs", type=int, default=None, metavar="N",
                      help=f"worker processes, 1-{MAX_JOBS} (4 × cores; more is refused), at "
                           "most one per match (default: min(matches, cores))")
    tour.add_argument("--duration", type=finite_float, default=600.0, metavar="S",
                      help="length of each match, s (> 0, at most "
                           f"{ONE_DAY_S:g} without --allow-long; default 600)")
    add_allow_long(tour, "--duration")
    tour.add_argument("--seed", type=seed, default=1, metavar="N",
                      help="first seed (0 <= N, N + matches - 1 < 2**63; default 1)")
    tour.add_argument("--json", metavar="OUT", help="write the results as JSON")
    add_backend(tour)
    add_force(tour)
    tour.set_defaults(func=_cmd_tournament)

    bench = bench_sub.add_parser("match", help="real-time factor of simulated 6 v 6 and "
                                 "11 v 11 matches")
    bench.add_argument("--json", action="store_true", help="print JSON")
    bench.add_argument("--duration", type=finite_float, default=20.0, metavar="S",
                       help="length of each timed match, s (> 0, at most "
                            f"{ONE_DAY_S:g} without --allow-long; default 20)")
    add_allow_long(bench, "--duration")
    bench.add_argument("--repeats", type=bounded_int(1, MAX_REPEATS), default=3,
                       help=f"timed matches, 1-{MAX_REPEATS} (default 3)")
    bench.add_argument("--profile", action="store_true",
                       help="cProfile one match and print where the time goes")
    bench.add_argument("--controller", choices=("firmware", "python"), default="firmware",
                       help="what the robots' controllers run on (default firmware: the "
                            "C99 controller, the same match bit for bit)")
    bench.add_argument("--quick", action="store_true",
                       help="6 v 6 only (no 11 v 11 Division A match)")
    bench.set_defaults(func=_cmd_bench_match)


__all__ = ["format_match", "format_tournament", "register"]
