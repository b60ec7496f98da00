"""``smallsize config dump|check``: the robot controller's configuration as TOML."""

from __future__ import annotations

import argparse
import sys

from experiments.cli.common import add_force, write_text_output


def _cmd_config_dump(args: argparse.Namespace) -> int:
    from robot_ctrl import ControllerConfig, config_to_toml

    return write_text_output(config_to_toml(ControllerConfig()), args.out, "config dump",
                             force=args.force)


def _cmd_config_check(args: argparse.Namespace) -> int:
    from robot_ctrl import load_config

    try:
        cfg = load_config(args.file)
    except (OSError, ValueError) as exc:
        print(f"{args.file}: {exc}", file=sys.stderr)
        return 2
    print(f"{args.file}: ok ({cfg.robot.wheel_count} wheels, "
          f"K = {cfg.estimator.complementary_gain_per_s:g} /s, "
          f"fr = {cfg.estimator.cutoff_hz:.3f} Hz)")
    return 0



def register(sub: argparse._SubParsersAction) -> None:
    """Add ``config`` (``dump``, ``check``) to the ``smallsize`` subcommands."""
    config = sub.add_parser("config", help="robot controller configuration (TOML)")
    config_sub = config.add_subparsers(dest="config_command", metavar="ACTION")
    dump = config_sub.add_parser("dump", help="write the default configuration as TOML")
    dump.add_argument("--out", help="file to write (default: stdout; an existing file is "
                      "kept unless --force)")
    add_force(dump)
    dump.set_defaults(func=_cmd_config_dump)
    check = config_sub.add_parser("check", help="validate a configuration file")
    check.add_argument("file")
    check.set_defaults(func=_cmd_config_check)
