"""The ``smallsize`` command line: every argparse module of the project.

One module per command group, each with ``register(sub)``; the handlers are
thin and call library functions:

* :mod:`.bench` — ``bench control|sim|render|vision`` (``bench match`` from :mod:`.match`)
* :mod:`.reproduce` — ``reproduce``, ``sweep k``
* :mod:`.sim` — ``sim turn|render|config``
* :mod:`.calibrate` — ``calibrate-kinematics``
* :mod:`.measure` — ``measure``
* :mod:`.match` — ``match``, ``tournament``, ``bench match``
* :mod:`.study` — ``study SPEC.toml`` (a grid of runs on processes or a Ray cluster)
* :mod:`.vision` — ``vision calibrate|detect|track|serve|evaluate``
* :mod:`.config` — ``config dump|check``
* :mod:`.firmware` — ``firmware config`` (the C controller's constants)
* :mod:`.fuzz` — ``fuzz TARGET --seconds N`` (fuzzing every reader of outside data)
* :mod:`.log` — ``log info|play`` (SSL log files: summarize, publish at the recorded pace)
* :mod:`.view` — ``view`` (the web viewer: a live stream or a recording)
* :mod:`.team` — ``team`` (our team AI as a network client: SSL vision + referee in,
  RobotControl out)

Exit codes: 0 success, 2 bad input or output (one line on stderr,
``smallsize CMD: --flag: reason``; usage errors too), 130 interrupted (Ctrl-C or
SIGTERM: workers stopped, temporaries removed, earlier files intact, one line
``smallsize CMD: interrupted; nothing written`` or ``...; kept A, B``).

Every file is written through :mod:`experiments.outputs` (temporary beside the
target, renamed on success; inputs never overwritten; existing user-named files
only with ``--force``).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from experiments import __version__, outputs
from experiments.cli import (
    bench,
    calibrate,
    config,
    firmware,
    fuzz,
    log,
    match,
    measure,
    reproduce,
    sim,
    study,
    team,
    view,
    vision,
)
from experiments.cli.common import Parser

EXIT_INTERRUPTED = 130


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``smallsize`` (each group registers itself)."""
    parser = Parser(
        prog="smallsize",
        description="RoboCup SSL heading control, simulation and vision toolkit.")
    parser.add_argument("--version", action="version", version=f"smallsize {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    bench_sub = bench.register(sub)
    reproduce.register(sub)
    sim.register(sub)
    calibrate.register(sub)
    measure.register(sub)
    reproduce.register_sweep(sub)
    match.register(sub, bench_sub)
    vision.register(sub)
    config.register(sub)
    firmware.register(sub)
    fuzz.register(sub)
    log.register(sub)
    team.register(sub)
    view.register(sub)
    study.register(sub)
    return parser


def _command_name(parser: argparse.ArgumentParser, func: object) -> str:
    """``"sim render"`` for the handler ``func`` (found in the parser tree)."""
    stack = [parser]
    while stack:
        p = stack.pop()
        if p._defaults.get("func") is func:
            return p.prog.removeprefix("smallsize").strip()
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                stack.extend(action.choices.values())
    return ""


def _interrupted(name: str | None) -> int:
    kept = outputs.committed()
    what = "nothing written" if not kept else "kept " + ", ".join(str(p) for p in kept)
    print(f"smallsize{f' {name}' if name else ''}: interrupted; {what}", file=sys.stderr)
    return EXIT_INTERRUPTED


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``smallsize`` console script.

    SIGTERM takes the path of Ctrl-C: the command's outputs are discarded (files it had
    already committed are kept), one line goes to stderr, and the status is 130 — also
    when native code swallowed the interrupt (see
    :func:`experiments.outputs.install_interrupts`).
    """
    undo = outputs.install_interrupts()
    name: str | None = None
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        func = getattr(args, "func", None)
        if func is None:
            # A group without its subcommand: show that group's help.
            parser.parse_args([*(argv if argv is not None else sys.argv[1:]), "--help"])
            return 2
        name = _command_name(parser, func)
        outputs.reset_committed()
        status = int(func(args))
        if outputs.interrupt_pending():  # swallowed by native code, then finished anyway
            return _interrupted(name)
        return status
    except KeyboardInterrupt:
        return _interrupted(name)
    finally:
        undo()


if __name__ == "__main__":
    raise SystemExit(main())
