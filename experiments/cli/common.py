"""Helpers shared by the command groups: the lab of ``--sim/--robot/--design``,
writing a text output (stdout or a file), argument validators (``type=`` of
``add_argument``)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from experiments.lab import Lab


def lab_from_args(args: argparse.Namespace, prog: str) -> Lab | None:
    """The lab of ``--sim``/``--robot``/``--design``, or None after printing the error."""
    from experiments.lab import Lab

    try:
        return Lab.from_files(args.sim, args.robot, getattr(args, "design", None))
    except ValueError as exc:
        print(f"smallsize {prog}: {exc}", file=sys.stderr)
        return None


def write_text_output(text: str, out: str | None, prog: str) -> int:
    """Write ``text`` to the file ``out`` (parents created) or, without one, to stdout.

    Returns the exit status: 0, or 2 after one line on stderr when the file
    cannot be written.
    """
    if not out:
        sys.stdout.write(text)
        return 0
    try:
        path = Path(out)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        print(f"smallsize {prog}: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


def positive_float(text: str) -> float:
    """``type=`` of an argument that must be a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def nonneg_float(text: str) -> float:
    """``type=`` of an argument that must be a finite number >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value
