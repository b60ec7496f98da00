"""``smallsize team``: our team AI as a network client (:mod:`strategy.client`).

    smallsize team --color blue|yellow [--mode fusion] [--vision-address 224.5.23.2:10020]
                   [--referee-address 224.5.23.1:10003] [--control HOST:PORT]
                   [--duration S] [--multicast-interface 127.0.0.1] [--seed N]

Listens to detection and geometry packets and Referee messages (multicast groups or
unicast ``127.0.0.1:PORT``), sends ``RobotControl`` to the simulator's team port (default
127.0.0.1:10301 for blue, 10302 for yellow). Without Referee messages for 1 s the robots
are stopped (HALT). Exit 0 after ``--duration``; 2 with one line for bad arguments or a
port in use; 130 on Ctrl-C (the robots are sent stop commands first).

The network option types are :mod:`experiments.cli.common`'s (shared with ``sim
serve``, ``vision serve`` and ``log play``).
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from experiments.cli.common import (
    address_arg,
    fail,
    interface_arg,
    positive_float,
    seed,
)

if TYPE_CHECKING:
    pass


def _cmd_team(args: argparse.Namespace) -> int:
    from sslproto.udp import PortInUseError
    from strategy.client import ClientConfig, run_team_client

    config = ClientConfig(team=args.color, vision_address=args.vision_address,
                          referee_address=args.referee_address, control_address=args.control,
                          interface=args.multicast_interface, mode=args.mode, seed=args.seed)
    print(f"team {args.color} ({args.mode}): vision {config.vision_address}, referee "
          f"{config.referee_address}, commands to {config.control_target}", flush=True)
    try:
        stats = run_team_client(config, duration_s=args.duration)
    except (PortInUseError, OSError) as exc:
        return fail("team", exc.strerror or exc)
    except KeyboardInterrupt:
        print("smallsize team: interrupted; robots told to stop", file=sys.stderr)
        return 130
    print(f"{stats.ticks} ticks: {stats.vision_packets} vision ({stats.geometry_packets} "
          f"geometry), {stats.referee_packets} referee, {stats.feedback_packets} feedback "
          f"packets ({stats.bad_packets} undecodable); {stats.controls_sent} RobotControl "
          f"sent, {stats.simulator_errors} simulator errors")
    return 0


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``team`` to a parser's subcommands."""
    from robot_ctrl.estimators import MODES
    from sslproto.defaults import REFEREE, SIMULATOR_VISION

    p = subparsers.add_parser(
        "team", help="our team AI as a network client (SSL vision + referee in, "
                     "RobotControl out)",
        description="Run our team AI against any SSL source: detection and geometry "
                    "packets and the game controller's Referee messages in, the simulation "
                    "protocol's RobotControl out (MoveLocalVelocity forward/left/angular, "
                    "kick, dribbler). Without Referee messages for 1 s the robots stop "
                    "(HALT).")
    p.add_argument("--color", required=True, choices=("blue", "yellow"),
                   help="our team's colour")
    p.add_argument("--mode", choices=MODES, default="fusion",
                   help="heading estimator our robots run onboard (a simulator's robots are "
                        "set up on the simulator's side; default fusion)")
    p.add_argument("--vision-address", type=address_arg, default=SIMULATOR_VISION,
                   metavar="HOST:PORT",
                   help=f"detection and geometry packets (default {SIMULATOR_VISION}, a "
                        "simulator's; SSL-Vision: 224.5.23.2:10006; unicast 127.0.0.1:PORT "
                        "works too)")
    p.add_argument("--referee-address", type=address_arg, default=REFEREE,
                   metavar="HOST:PORT", help=f"Referee messages (default {REFEREE})")
    p.add_argument("--control", type=address_arg, default=None, metavar="HOST:PORT",
                   help="the simulator's team port (default 127.0.0.1:10301 blue, "
                        "127.0.0.1:10302 yellow)")
    p.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="stop after S seconds (default: run until Ctrl-C)")
    p.add_argument("--multicast-interface", type=interface_arg, default="127.0.0.1",
                   metavar="IPV4",
                   help="interface the multicast groups are joined on (default 127.0.0.1)")
    p.add_argument("--seed", type=seed, default=0, help="seeds the team AI (default 0)")
    p.set_defaults(func=_cmd_team)
    return p
