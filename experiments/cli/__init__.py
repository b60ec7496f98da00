"""The ``smallsize`` command line: every argparse module of the project.

One module per command group, each with ``register(sub)``; the handlers are
thin and call library functions:

* :mod:`.bench` — ``bench control|sim|render|vision`` (``bench match`` from :mod:`.match`)
* :mod:`.reproduce` — ``reproduce``, ``sweep k``
* :mod:`.sim` — ``sim turn|render|config``
* :mod:`.calibrate` — ``calibrate-kinematics``
* :mod:`.measure` — ``measure``
* :mod:`.match` — ``match``, ``tournament``, ``bench match``
* :mod:`.vision` — ``vision calibrate|detect|track|evaluate``
* :mod:`.config` — ``config dump|check``

Exit codes: 0 success, 2 bad input or output (one line on stderr).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from experiments import __version__
from experiments.cli import bench, calibrate, config, match, measure, reproduce, sim, vision


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``smallsize`` (each group registers itself)."""
    parser = argparse.ArgumentParser(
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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``smallsize`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    func = getattr(args, "func", None)
    if func is None:
        # A group without its subcommand: show that group's help.
        parser.parse_args([*(argv if argv is not None else sys.argv[1:]), "--help"])
        return 2
    return int(func(args))


if __name__ == "__main__":
    raise SystemExit(main())
