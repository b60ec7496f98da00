"""Helpers shared by the command groups: the lab of ``--sim/--robot/--design``,
writing a text output (stdout or a file), the one-line-error parser, argument validators
(``type=`` of ``add_argument``) and the bounds of what a user types."""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, NoReturn

if TYPE_CHECKING:
    from experiments.execution import Backend, TaskError
    from experiments.lab import Lab
    from sslproto.udp import Address


def lab_from_args(args: argparse.Namespace, prog: str) -> Lab | None:
    """The lab of ``--sim``/``--robot``/``--design``, or None after printing the error."""
    from experiments.lab import Lab

    try:
        return Lab.from_files(args.sim, args.robot, getattr(args, "design", None))
    except ValueError as exc:
        print(f"smallsize {prog}: {exc}", file=sys.stderr)
        return None


def write_text_output(text: str, out: str | None, prog: str, *, force: bool = False,
                      inputs: Iterable[str | None] = ()) -> int:
    """Write ``text`` to the file ``out`` (parents created) or, without one, to stdout.

    The file is written atomically (:mod:`experiments.outputs`): an existing file is
    replaced only with ``force``, never when it is one of ``inputs``. Returns the exit
    status: 0, or 2 after one line on stderr when the file must not or cannot be written.
    """
    from experiments.outputs import OutputError, write_text

    if not out:
        sys.stdout.write(text)
        return 0
    try:
        write_text(out, text, option="--out", inputs=inputs, force=force)
    except OutputError as exc:
        print(f"smallsize {prog}: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"smallsize {prog}: --out: {out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


def fail(prog: str, message: object) -> int:
    """One line ``smallsize PROG: MESSAGE`` on stderr; returns the exit status 2."""
    print(f"smallsize {prog}: {' '.join(str(message).split())}", file=sys.stderr)
    return 2


# ------------------------------------------------------------------ the parser


class Parser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` whose usage errors are one line on stderr,
    ``smallsize CMD: --flag: reason`` (exit status 2), not the usage and a message."""

    def error(self, message: str) -> NoReturn:
        if message.startswith("argument "):
            message = message[len("argument "):]
        self.exit(2, f"{self.prog}: {' '.join(message.split())}\n")


# --------------------------------------------------------------------- bounds

SEED_LIMIT = 2 ** 63
"""Seeds are integers in [0, 2**63)."""
CORES = max(1, os.cpu_count() or 1)
JOBS_PER_CORE = 4
MAX_JOBS = JOBS_PER_CORE * CORES
"""``--jobs`` above this many worker processes is refused (they are clamped silently to
the number of tasks)."""
MAX_ANGLE_DEG = 3600.0
"""``sim turn --angles``: counter-clockwise turns of at most ten turns."""
MAX_TRIALS = 1000
MAX_MATCHES = 1000
MAX_REPEATS = 100
MAX_SEEDS = 100
ONE_DAY_S = 86400.0
"""A ``--duration``/``--seconds`` beyond one day needs ``--allow-long``."""
MAX_BOARD_CORNERS = 100


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def finite_float(text: str) -> float:
    """``type=`` of an argument that must be a finite number (no NaN, no infinity)."""
    return _number(text)


def angle_deg(text: str) -> float:
    """``type=`` of a turn in degrees (counter-clockwise positive): finite, with
    ``|value| <=`` :data:`MAX_ANGLE_DEG`."""
    value = _number(text)
    if not abs(value) <= MAX_ANGLE_DEG:
        raise argparse.ArgumentTypeError(
            f"must be a turn within ±{MAX_ANGLE_DEG:g} degrees (at most ten turns either way; "
            f"negative turns clockwise), got {text!r}")
    return value


def seed(text: str) -> int:
    """``type=`` of a seed: an integer in [0, 2**63)."""
    value = _integer(text)
    if not 0 <= value < SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 2**63), got {text!r}")
    return value


def address_arg(text: str) -> Address:
    """``type=`` of a ``HOST:PORT`` option (an IPv4 literal: a multicast group or a
    unicast address, and a port)."""
    from sslproto.udp import AddressError, parse_address

    try:
        return parse_address(text)
    except AddressError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def interface_arg(text: str) -> str:
    """``type=`` of ``--multicast-interface`` (the IPv4 address of a local interface)."""
    import ipaddress

    try:
        return str(ipaddress.IPv4Address(text))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be the IPv4 address of a local interface, got {text!r}") from None


def bounded_int(low: int, high: int) -> Callable[[str], int]:
    """``type=`` of an integer in [low, high]."""

    def parse(text: str) -> int:
        value = _integer(text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be an integer in [{low}, {high}], "
                                             f"got {text!r}")
        return value

    parse.__name__ = f"int_{low}_{high}"
    return parse


ttl_arg = bounded_int(0, 255)
"""``type=`` of ``--ttl``: multicast time-to-live, 0 (this host only) … 255."""


def check_jobs(value: int, flag: str = "--jobs") -> str | None:
    """Why a number of worker processes is refused (not in [1, 4 × cores]), or None.
    (Within it, the pools use at most one worker per task: clamped silently.)"""
    if value < 1:
        return f"{flag}: must be >= 1, got {value}"
    if value > MAX_JOBS:
        return f"{flag}: must be <= {MAX_JOBS} ({JOBS_PER_CORE} × {CORES} cores), got {value}"
    return None


def check_count(value: int, flag: str, high: int) -> str | None:
    """Why a count is refused (not in [1, high]), or None."""
    if not 1 <= value <= high:
        return f"{flag}: must be an integer in [1, {high}], got {value}"
    return None


def check_seed_span(seed_value: int, count: int, count_flag: str) -> str | None:
    """Why seeds ``seed … seed+count−1`` leave [0, 2**63), or None."""
    if seed_value + count - 1 >= SEED_LIMIT:
        return (f"--seed: the last seed (--seed + {count_flag} − 1 = {seed_value + count - 1}) "
                "must be < 2**63")
    return None


def check_duration(value: float, flag: str, allow_long: bool) -> str | None:
    """Why a duration in seconds is refused (> 0; at most a day without --allow-long),
    or None."""
    if not (math.isfinite(value) and value > 0):
        return f"{flag}: must be a finite number of seconds > 0, got {value:g}"
    if value > ONE_DAY_S and not allow_long:
        return (f"{flag}: {value:g} s is longer than one day ({ONE_DAY_S:g} s); pass "
                "--allow-long to run it")
    return None


def add_allow_long(parser: argparse.ArgumentParser, flag: str) -> None:
    """Add ``--allow-long`` (durations beyond one day) to ``parser``."""
    parser.add_argument("--allow-long", action="store_true",
                        help=f"accept {flag} beyond one day ({ONE_DAY_S:g} s)")


def add_force(parser: argparse.ArgumentParser) -> None:
    """Add ``--force`` (replace existing output files) to ``parser``."""
    parser.add_argument("--force", action="store_true",
                        help="replace output files that exist (never an input; without it an "
                             "existing file is kept and the command exits 2)")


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


# ------------------------------------------------------------------- backends


def add_backend(parser: argparse.ArgumentParser) -> None:
    """Add ``--backend local|ray`` and ``--address HOST:PORT|auto`` (where the tasks run,
    :mod:`experiments.execution`) to ``parser``."""
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help="local: worker processes on this machine (default); ray: Ray "
                             "tasks (pip install '.[cluster]'); results do not depend on it")
    parser.add_argument("--address", metavar="HOST:PORT|auto", default=None,
                        help="with --backend ray: the cluster's address (`ray start --head` "
                             "prints it; auto: the cluster running here); default: start a "
                             "local Ray instance of --jobs CPUs")


def backend_from_args(args: argparse.Namespace, jobs: int) -> Backend:
    """The :class:`experiments.execution.Backend` of ``--backend``/``--address``/``jobs``.

    Raises :class:`experiments.execution.BackendError` (one line, exit 2): ``--address``
    with the local backend, Ray not installed, an address where no cluster answers."""
    from experiments.execution import Backend, check_address, import_ray

    backend = Backend(args.backend, jobs, args.address)
    if backend.kind == "ray":
        import_ray()
        if backend.address is not None:
            check_address(backend.address)
    return backend


def report_task_errors(prog: str, error: TaskError) -> int:
    """One line per failed task of a :class:`experiments.execution.TaskError` on stderr
    (``smallsize PROG: task I (SPEC) failed: ...``) and a total; returns the exit status 1."""
    for failure in error.failures:
        print(f"smallsize {prog}: {failure.line()}", file=sys.stderr)
    print(f"smallsize {prog}: {len(error.failures)} of {error.total} task(s) failed",
          file=sys.stderr)
    return 1
