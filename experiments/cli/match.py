"""``smallsize match``, ``smallsize tournament`` and ``smallsize bench match``.

Registered into the ``smallsize`` parser by :func:`register` (called from
``experiments.cli.build_parser``, which hands it the ``bench`` group too)::

    smallsize match [--division B|A] [--duration S] [--blue MODE] [--yellow MODE]
                    [--seed N] [--vision fast|camera] [--video OUT.mp4]
                    [--log OUT.jsonl] [--json OUT.json]
    smallsize tournament --matches N --blue MODE --yellow MODE [--jobs N]
                    [--duration S] [--seed N] [--json OUT]
    smallsize bench match [--json] [--profile]

Bad values exit with code 2 and a message on stderr; so do output paths
(``--json``, ``--log``, ``--video``) that cannot be written, before anything runs.
The handlers check the arguments and call :mod:`experiments.match`,
:mod:`experiments.tournament` and :mod:`experiments.match_bench`.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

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
    if not (math.isfinite(args.duration) and args.duration > 0):
        return f"--duration: must be a number of seconds > 0, got {args.duration:g}"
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


def _unwritable(option: str, path: str) -> str | None:
    """Why ``path`` cannot be written (``option`` names it in the message), or None.

    Checked before a match runs, so that a bad path fails at once and not after
    the match: the path must not be a folder and, if it exists, be writable;
    otherwise its nearest existing ancestor must be a writable folder (the
    missing folders are created when the file is written)."""
    out = Path(path)
    if out.is_dir():
        return f"{option}: {path} is a folder, not a file"
    if out.exists():
        return None if os.access(out, os.W_OK) else f"{option}: cannot write {path}"
    parent = out.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        return f"{option}: cannot create {path}: {parent} is not a folder"
    if not os.access(parent, os.W_OK | os.X_OK):
        return f"{option}: cannot create {path}: {parent} is not writable"
    return None


def _check_outputs(*options: tuple[str, str | None]) -> str | None:
    """The first problem with the (option, path) outputs given, or None."""
    for option, path in options:
        if path:
            message = _unwritable(option, path)
            if message:
                return message
    return None


def _write_json(path: str, doc: dict) -> None:
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n", encoding="utf-8")


def _cmd_match(args: argparse.Namespace) -> int:
    from experiments import match

    message = _check_common(args)
    if message:
        return _fail("match", message)
    try:
        cfg = match.MatchConfig(division=args.division, duration_s=args.duration,
                                blue_mode=args.blue, yellow_mode=args.yellow, seed=args.seed,
                                vision=args.vision,
                                video=Path(args.video) if args.video else None,
                                log=Path(args.log) if args.log else None)
    except ValueError as exc:
        return _fail("match", str(exc))
    if args.video and not args.video.lower().endswith(".mp4"):
        return _fail("match", f"--video: must be an .mp4 file, got {args.video!r}")
    message = _check_outputs(("--json", args.json), ("--log", args.log),
                             ("--video", args.video))
    if message:
        return _fail("match", message)
    try:
        result = match.run_match(cfg, progress=sys.stderr.isatty())
    except (OSError, ValueError) as exc:
        return _fail("match", str(exc))
    print(format_match(result))
    if result.rejected_actions:
        print(f"warning: the simulator refused {result.rejected_actions} robot action(s)",
              file=sys.stderr)
    if args.json:
        try:
            _write_json(args.json, result.to_json())
        except OSError as exc:
            return _fail("match", f"--json: {exc}")
        print(f"wrote {args.json}")
    for what, path in (("video", args.video), ("log", args.log)):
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

    message = _check_common(args)
    if message:
        return _fail("tournament", message)
    if args.matches < 1:
        return _fail("tournament", f"--matches: must be >= 1, got {args.matches}")
    jobs = args.jobs if args.jobs is not None else max(1, min(args.matches,
                                                              os.cpu_count() or 1))
    if jobs < 1:
        return _fail("tournament", f"--jobs: must be >= 1, got {jobs}")
    try:
        cfg = tournament.TournamentConfig(matches=args.matches, blue_mode=args.blue,
                                          yellow_mode=args.yellow, duration_s=args.duration,
                                          seed=args.seed, jobs=jobs)
    except ValueError as exc:
        return _fail("tournament", str(exc))
    message = _check_outputs(("--json", args.json))
    if message:
        return _fail("tournament", message)
    result = tournament.run_tournament(cfg, progress=sys.stderr.isatty())
    print(format_tournament(result))
    if args.json:
        try:
            _write_json(args.json, result.to_json())
        except OSError as exc:
            return _fail("tournament", f"--json: {exc}")
        print(f"wrote {args.json}")
    return 0


def _cmd_bench_match(args: argparse.Namespace) -> int:
    from experiments.match_bench import measure_match, profile_match, warm_up

    if args.profile:
        print(profile_match(args.duration))
        return 0
    if not (math.isfinite(args.duration) and args.duration > 0) or args.repeats < 1:
        return _fail("bench match", "--duration must be > 0 and --repeats >= 1")
    warm_up()
    timings = [measure_match(args.duration, seed=1 + k) for k in range(args.repeats)]
    wall = sorted(t.rtf_wall for t in timings)[len(timings) // 2]
    cpu = sorted(t.rtf_cpu for t in timings)[len(timings) // 2]
    if args.json:
        print(json.dumps({"rtf_match_wall": round(wall, 2), "rtf_match_cpu": round(cpu, 2)}))
        return 0
    print(f"6 v 6 Division B match (physics, sensors, controllers, fast vision, referee, "
          f"team AIs), median of {args.repeats} matches of {args.duration:g} s")
    print(f"  {wall:6.1f}× real time (wall clock)")
    print(f"  {cpu:6.1f}× real time (CPU time of the process, one core)")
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
    match.add_argument("--duration", type=float, default=600.0, metavar="S",
                       help="whole match in simulated seconds, two halves (default 600)")
    _add_modes(match)
    match.add_argument("--seed", type=int, default=1, metavar="N", help="seed (default 1)")
    match.add_argument("--vision", choices=_VISIONS, default="fast",
                       help="fast: truth + noise + latency (default); camera: rendered "
                            "frames through the vision pipeline (Division B only, slow)")
    match.add_argument("--video", metavar="OUT.mp4", help="write a top-view video")
    match.add_argument("--log", metavar="OUT.jsonl", help="write one JSON line per frame")
    match.add_argument("--json", metavar="OUT.json", help="write the result as JSON")
    match.set_defaults(func=_cmd_match)

    tour = sub.add_parser(
        "tournament", help="play seeded matches in parallel and compare two estimator modes",
        description="Play N matches (seeds seed, seed+1, ...) in worker processes; the "
                    "results do not depend on --jobs.")
    tour.add_argument("--matches", type=int, required=True, metavar="N", help="matches")
    _add_modes(tour)
    tour.add_argument("--jobs", type=int, default=None, metavar="N",
                      help="worker processes (default: min(matches, cores))")
    tour.add_argument("--duration", type=float, default=600.0, metavar="S",
                      help="length of each match, s (default 600)")
    tour.add_argument("--seed", type=int, default=1, metavar="N", help="first seed (default 1)")
    tour.add_argument("--json", metavar="OUT", help="write the results as JSON")
    tour.set_defaults(func=_cmd_tournament)

    bench = bench_sub.add_parser("match", help="real-time factor of a simulated 6 v 6 match")
    bench.add_argument("--json", action="store_true", help="print JSON")
    bench.add_argument("--duration", type=float, default=20.0, metavar="S",
                       help="length of each timed match, s (default 20)")
    bench.add_argument("--repeats", type=int, default=3, help="timed matches (default 3)")
    bench.add_argument("--profile", action="store_true",
                       help="cProfile one match and print where the time goes")
    bench.set_defaults(func=_cmd_bench_match)


__all__ = ["format_match", "format_tournament", "register"]
