"""``smallsize firmware config [ROBOT.toml] --out rc_config.h``: the C controller's constants.

Every derived constant (eq. 1's D and D⁺, the eq. 3 weights, the Kalman terms,
gains and limits) is computed once by the Python reference in double and
written as exact hex floats (:mod:`robot_ctrl.c.config`), so the firmware
needs no matrix solve or trigonometry at start-up and host and target start
from identical constants. The C sources are in ``robot_ctrl/c``.
"""

from __future__ import annotations

import argparse

from experiments.cli.common import add_force, fail, positive_float, write_text_output

MAX_RATE_HZ = 20_000.0
"""Highest control-loop rate accepted, Hz (SSL firmware runs 1–10 kHz)."""


def _cmd_firmware_config(args: argparse.Namespace) -> int:
    from experiments.firmware import describe, firmware_header

    if not 1.0 < args.rate_hz <= MAX_RATE_HZ:
        return fail("firmware config", f"--rate-hz: must be in (1, {MAX_RATE_HZ:g}] Hz, "
                                       f"got {args.rate_hz:g}")
    dt_s = 1.0 / args.rate_hz
    try:
        text, config = firmware_header(args.toml, dt_s)
    except (OSError, ValueError) as exc:
        return fail("firmware config", exc)
    status = write_text_output(text, args.out, "firmware config", force=args.force,
                               inputs=(args.toml,))
    if status == 0:
        print(describe(config, dt_s))
    return status


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``firmware`` (``config``) to the ``smallsize`` subcommands."""
    firmware = sub.add_parser("firmware", help="the heading controller in C99 for robot "
                              "firmware (robot_ctrl/c)")
    firmware_sub = firmware.add_subparsers(dest="firmware_command", metavar="ACTION")
    config = firmware_sub.add_parser(
        "config", help="write rc_config.h: every derived constant as exact hex floats")
    config.add_argument("toml", nargs="?", default=None, metavar="ROBOT.toml",
                        help="the robot's controller TOML (defaults when omitted)")
    config.add_argument("--out", required=True, help="the rc_config.h to write (an existing "
                        "file is kept unless --force)")
    add_force(config)
    config.add_argument("--rate-hz", type=positive_float, default=140.0,
                        help=f"control loop rate, Hz, in (1, {MAX_RATE_HZ:g}] (default 140)")
    config.set_defaults(func=_cmd_firmware_config)
