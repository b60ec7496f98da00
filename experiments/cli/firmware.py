"""``smallsize firmware config [ROBOT.toml] --out rc_config.h``: the C controller's constants;
``smallsize firmware build --target cortex-m4 --out DIR``: the controller for the robot.

Every derived constant (eq. 1's D and D⁺, the eq. 3 weights, the Kalman terms,
gains and limits) is computed once by the Python reference in double and
written as exact hex floats (:mod:`robot_ctrl.c.config`), so the firmware
needs no matrix solve or trigonometry at start-up and host and target start
from identical constants. The C sources are in ``robot_ctrl/c``.
"""

from __future__ import annotations

import argparse

from experiments.cli.common import add_force, fail, positive_float, write_text_output

TARGETS = ("cortex-m4",)
"""Targets of ``smallsize firmware build`` (experiments.firmware_target.TARGETS)."""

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


def _cmd_firmware_build(args: argparse.Namespace) -> int:
    import shutil
    import tempfile
    from pathlib import Path

    import robot_ctrl.c as rc_c
    from experiments.firmware_target import (
        MISSING_TOOLCHAIN,
        OUTPUT_NAMES,
        TARGET_DIR,
        ToolchainError,
        build_target,
        elf_sizes,
        find_toolchain,
        library_sizes,
    )
    from experiments.outputs import OutputError, OutputSet
    from robot_ctrl import load_config

    prog = "firmware build"
    tools = find_toolchain()
    if tools is None:
        return fail(prog, MISSING_TOOLCHAIN)
    try:
        config = load_config(args.config) if args.config else None
    except (OSError, ValueError) as exc:
        return fail(prog, f"--config: {exc}")
    source = Path(args.config).name if args.config else "the default configuration"
    inputs = (args.config, rc_c.SOURCE_DIR / rc_c.HEADER, *rc_c.source_paths(),
              *sorted(TARGET_DIR.iterdir()))
    try:
        with tempfile.TemporaryDirectory(prefix="smallsize-build-") as tmp, \
                OutputSet(inputs=inputs) as outputs:
            stage = outputs.folder(args.out, names=OUTPUT_NAMES)
            built = build_target(tmp, args.precision, config, source=source, toolchain=tools)
            lib, elf = library_sizes(built), elf_sizes(built)
            for name in OUTPUT_NAMES:
                shutil.copyfile(Path(tmp) / name, stage / name)
    except (OutputError, ToolchainError, ValueError, OSError) as exc:
        return fail(prog, exc)
    print(f"wrote {args.out}: {', '.join(OUTPUT_NAMES)} ({args.target}, {args.precision}); "
          f"librc.a text {lib.text_bytes} B, rc_bench.elf text {elf.text_bytes} B, "
          f"data {elf.data_bytes} B, bss {elf.bss_bytes} B")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``firmware`` (``config``, ``build``) to the ``smallsize`` subcommands."""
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
    target = firmware_sub.add_parser(
        "build", help="cross-compile the controller for the robot: librc.a, rc.h, rc_config.h "
        "and a bare-metal benchmark ELF (arm-none-eabi-gcc)")
    target.add_argument("--target", required=True, choices=TARGETS,
                        help="the microcontroller core (cortex-m4: -mcpu=cortex-m4 -mthumb "
                        "-mfloat-abi=hard -mfpu=fpv4-sp-d16, -O2)")
    target.add_argument("--precision", choices=("float32", "double"), default="float32",
                        help="the real type (default float32; double runs in software)")
    target.add_argument("--config", default=None, metavar="ROBOT.toml",
                        help="the robot's controller TOML for rc_config.h (defaults when omitted)")
    target.add_argument("--out", required=True, metavar="DIR",
                        help="the folder to write (its librc.a, rc.h, rc_config.h and "
                        "rc_bench.elf are replaced)")
    target.set_defaults(func=_cmd_firmware_build)
