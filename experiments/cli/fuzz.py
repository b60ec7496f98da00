"""The ``smallsize fuzz`` command: run fuzz targets (:mod:`experiments.fuzz`) for a while.

``smallsize fuzz TARGET [TARGET ...] --seconds N`` runs each target for N seconds
(``all`` runs every registered one), printing per target the inputs tried and the
crashes found; each crash's (shrunk) input is saved to ``--out`` (default
``out/fuzz``) as ``TARGET-crash-DIGEST.EXT`` with its traceback beside it in
``TARGET-crash-DIGEST.txt``. An input still running after ``--hang-seconds`` is
a hang: it is saved the same way and the command exits 1 at once. Exit status:
0 no crash, 1 a crash or hang was found, 2 bad arguments; Ctrl-C prints which
target was interrupted and leaves the rest to ``smallsize``'s main (130, the saved
inputs kept).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Iterator

from experiments.cli.common import SEED_LIMIT

EXIT_OK = 0
EXIT_CRASH = 1
EXIT_BAD_INPUT = 2


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not 0.0 < value <= 7 * 24 * 3600.0:
        raise argparse.ArgumentTypeError(f"must be > 0 and at most a week, got {text!r}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 1 <= value <= 10 ** 12:
        raise argparse.ArgumentTypeError(f"must be in 1–10^12, got {text!r}")
    return value


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 0 <= value < SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"must be in [0, 2**63), got {text!r}")
    return value


BUILTIN_TARGETS = ("calibration", "colors", "video", "frames", "csv", "controller-toml",
                   "sim-toml", "sim-packets", "ssl-log", "referee-message")
"""The targets :mod:`experiments.fuzz` defines (named here so that building the parser
does not import Hypothesis, a test dependency)."""


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``fuzz`` to a parser's subcommands; its ``func`` returns the exit status."""
    p = subparsers.add_parser(
        "fuzz", help="feed the readers of outside data generated inputs, report crashes",
        description="Run fuzz targets (experiments/fuzz.py; needs Hypothesis, "
                    "pip install 'smallsize[test]'): every reader of outside data gets "
                    "generated inputs and may only succeed or raise its documented error. "
                    f"Targets: {', '.join(BUILTIN_TARGETS)} and any added with "
                    "experiments.fuzz.register; 'all' runs every one.")
    p.add_argument("targets", nargs="+", metavar="TARGET", help="target names, or 'all'")
    p.add_argument("--seconds", type=_seconds, default=None, metavar="N",
                   help="time per target, s (default 60 unless --max-inputs is given)")
    p.add_argument("--max-inputs", type=_count, default=None, metavar="N",
                   help="stop a target after this many inputs")
    p.add_argument("--seed", type=_seed, default=0, help="seed of the inputs (default 0)")
    p.add_argument("--hang-seconds", type=_seconds, default=30.0, metavar="S",
                   help="an input still running after this long is a hang: it is saved and "
                        "the command exits 1 at once (default 30)")
    p.add_argument("--out", default="out/fuzz", metavar="DIR",
                   help="folder for the inputs of crashes (default out/fuzz; created only "
                        "when a crash is found)")
    p.set_defaults(func=_cmd_fuzz)
    return p


def _save(out: str, crash: object) -> str:
    """Write a crash's input and traceback into ``out``; returns the input's path."""
    from experiments.fuzz import Crash
    from experiments.outputs import OutputSet

    assert isinstance(crash, Crash)
    stem = f"{crash.target}-crash-{crash.digest}"
    with OutputSet(force=True) as outputs:
        stage = outputs.folder(out, "--out")
        (stage / f"{stem}{crash.suffix}").write_bytes(crash.data)
        (stage / f"{stem}.txt").write_text(
            f"target {crash.target}\nerror {crash.error}\nwhere {crash.where}\n\n"
            f"{crash.traceback}", encoding="utf-8")
    return os.path.join(out, f"{stem}{crash.suffix}")


@contextlib.contextmanager
def _quiet_native_stderr() -> Iterator[None]:
    """Send what native code (FFmpeg, OpenCV's AVI parser) writes to file descriptor 2 to
    /dev/null while the block runs: corrupted inputs make them complain on every one.
    Python's ``sys.stderr`` is kept (it is duplicated first)."""
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    python_stderr = sys.stderr
    try:
        sys.stderr = os.fdopen(os.dup(saved), "w", buffering=1, encoding="utf-8",
                               errors="replace", closefd=True)
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        replacement, sys.stderr = sys.stderr, python_stderr
        with contextlib.suppress(OSError, ValueError):
            replacement.close()
        os.dup2(saved, 2)
        os.close(saved)


def _cmd_fuzz(args: argparse.Namespace) -> int:
    """Run the targets; 0 without crashes, 1 with, 2 on bad arguments, 130 interrupted."""
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # corrupted videos are the point
    import cv2

    from experiments.outputs import OutputError, check_folder

    try:
        from experiments.fuzz import TARGETS, run_target
    except ImportError as exc:
        print(f"smallsize fuzz: needs {exc.name or 'Hypothesis'} (pip install "
              "'smallsize[test]')", file=sys.stderr)
        return EXIT_BAD_INPUT

    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)
    names = list(TARGETS) if "all" in args.targets else list(dict.fromkeys(args.targets))
    unknown = [n for n in names if n not in TARGETS]
    if unknown:
        print(f"smallsize fuzz: unknown target(s) {', '.join(unknown)} (known: "
              f"{', '.join(TARGETS)}, all)", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        check_folder(args.out, option="--out")
    except OutputError as exc:
        print(f"smallsize fuzz: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    seconds = args.seconds if args.seconds is not None or args.max_inputs else 60.0
    crashed = False
    for name in names:
        def report(crash: object, name: str = name) -> None:
            path = _save(args.out, crash)
            print(f"{name}: CRASH {crash.error} at {crash.where}; input saved to {path}",
                  flush=True)

        def hang(crash: object, name: str = name) -> None:
            path = _save(args.out, crash)
            print(f"{name}: HANG {crash.error} at {crash.where}; input saved to {path}",
                  flush=True)
            os._exit(EXIT_CRASH)  # the hung native call cannot be stopped otherwise

        try:
            with _quiet_native_stderr():
                result = run_target(TARGETS[name], seconds=seconds,
                                    max_inputs=args.max_inputs, seed=args.seed, on_crash=report,
                                    hang_seconds=args.hang_seconds, on_hang=hang)
        except KeyboardInterrupt:
            print(f"{name}: interrupted", flush=True)
            raise  # main() prints the one line (with the crash files kept) and exits 130
        crashed |= bool(result.crashes)
        rate = result.inputs / result.seconds if result.seconds > 0 else 0.0
        print(f"{name}: {result.inputs} inputs in {result.seconds:.1f} s ({rate:.0f}/s), "
              f"{len(result.crashes)} crash{'es' if len(result.crashes) != 1 else ''}",
              flush=True)
    return EXIT_CRASH if crashed else EXIT_OK
