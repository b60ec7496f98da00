"""``smallsize log info|play``: SSL log files (the league's recording format).

* ``log info FILE [--json] [--gap-ms 80]`` — duration, messages by type, vision frames per
  camera, gaps between a camera's frames longer than the threshold, index and truncation.
* ``log play FILE [--speed X] [--max-seconds S] [--vision-address A] ...`` — publishes
  the recorded vision, referee and tracker packets on their addresses at the recorded
  pace. Multicast leaves through ``--multicast-interface`` (default 127.0.0.1) with
  ``--ttl`` (default 0), so by default nothing leaves this host: a team replaying onto its
  field network sets the interface to that network's address and ``--ttl 1``.

Both only read the log; neither writes a file. The work is in :mod:`sslproto.logstats`
and :mod:`sslproto.player`.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

from experiments.cli.common import (
    address_arg,
    fail,
    interface_arg,
    nonneg_float,
    positive_float,
    ttl_arg,
)

if TYPE_CHECKING:
    from sslproto.logstats import LogSummary


def _open_error(prog: str, path: str, exc: Exception) -> int:
    if isinstance(exc, OSError):
        return fail(prog, f"{path}: {exc.strerror or exc}")
    return fail(prog, exc)


def format_summary(s: LogSummary) -> str:
    """The text report of ``log info`` for a :class:`sslproto.logstats.LogSummary`."""
    lines = [f"{s.path}: {s.records} records over {s.duration_s:.3f} s"
             f"{' (gzip)' if s.compressed else ''}{', indexed' if s.indexed else ''}"]
    for name, count in s.counts_by_type.items():
        lines.append(f"  {name:<24} {count}")
    if s.frames_by_camera:
        cams = ", ".join(f"{cam}: {n}" for cam, n in s.frames_by_camera.items())
        lines.append(f"vision frames by camera: {cams}; geometry packets: {s.geometry_packets}")
    else:
        lines.append(f"vision frames: none; geometry packets: {s.geometry_packets}")
    ms = s.gap_threshold_s * 1e3
    if s.gap_count:
        lines.append(f"gaps > {ms:g} ms between a camera's frames: {s.gap_count}"
                     f"{f' (longest {len(s.gaps)})' if len(s.gaps) < s.gap_count else ''}")
        for g in s.gaps:
            lines.append(f"  camera {g.camera_id}: {g.length_s * 1e3:.1f} ms at "
                         f"{g.start_s:.3f} s")
    else:
        lines.append(f"gaps > {ms:g} ms between a camera's frames: none")
    if s.undecodable:
        lines.append(f"undecodable messages: {s.undecodable}")
    if s.truncated:
        lines.append(f"truncated: the last record (at byte {s.truncated_offset_bytes}, "
                     f"{s.truncated_bytes} bytes present) is incomplete and was skipped")
    return "\n".join(lines) + "\n"


def _cmd_log_info(args: argparse.Namespace) -> int:
    from sslproto.logfile import LogFormatError
    from sslproto.logstats import summarize

    try:
        summary = summarize(args.file, gap_threshold_s=args.gap_ms / 1e3)
    except (OSError, LogFormatError) as exc:
        return _open_error("log info", args.file, exc)
    if args.json:
        print(json.dumps(summary.to_json(), indent=2))
    else:
        sys.stdout.write(format_summary(summary))
    return 0


def _cmd_log_play(args: argparse.Namespace) -> int:
    from contextlib import ExitStack

    from sslproto.logfile import LogFormatError, LogReader, MessageType
    from sslproto.player import play
    from sslproto.udp import UdpSender

    try:
        reader = LogReader(args.file)
    except (OSError, LogFormatError) as exc:
        return _open_error("log play", args.file, exc)
    targets = {
        MessageType.SSL_VISION_2014: args.vision_address,
        MessageType.SSL_REFBOX_2013: args.referee_address,
        MessageType.SSL_VISION_TRACKER_2020: args.tracker_address,
        MessageType.SSL_VISION_2010: args.vision_legacy_address,
    }
    with ExitStack() as stack:
        stack.callback(reader.close)
        try:
            senders = {kind: stack.enter_context(
                UdpSender(address, interface=args.multicast_interface, ttl=args.ttl))
                for kind, address in targets.items()}
        except OSError as exc:
            return fail("log play", f"--multicast-interface {args.multicast_interface}: "
                        f"{exc.strerror or exc}")
        where = ", ".join(f"{kind.name} → {address}" for kind, address in targets.items())
        print(f"playing {args.file} at {args.speed:g}× ({where}; multicast via "
              f"{args.multicast_interface}, TTL {args.ttl})", flush=True)
        try:
            result = play(reader, senders, speed=args.speed, max_seconds=args.max_seconds)
        except LogFormatError as exc:
            return fail("log play", exc)
        except OSError as exc:
            return fail("log play", f"sending failed: {exc.strerror or exc}")
    counts = ", ".join(f"{name} {n}" for name, n in result.sent_by_type.items()) or "none"
    print(f"sent {result.sent} packets ({counts}) covering {result.log_span_s:.3f} s of the "
          f"log; {result.skipped} other records skipped"
          f"{'; stopped at --max-seconds' if result.reached_limit else ''}")
    if reader.truncated:
        print(f"truncated: the last record (at byte {reader.truncated_offset_bytes}) is "
              "incomplete and was skipped")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``log`` (``info``, ``play``) to the ``smallsize`` subcommands."""
    from sslproto import defaults

    log = sub.add_parser("log", help="SSL log files: summarize, play back",
                         description="SSL log files (.log, .log.gz) as the league's tools "
                                     "record them.")
    log_sub = log.add_subparsers(dest="log_command", metavar="ACTION")

    info = log_sub.add_parser("info", help="what a log file holds",
                              description="Duration, messages by type, vision frames per "
                                          "camera, frame gaps, truncation.")
    info.add_argument("file", metavar="FILE")
    info.add_argument("--gap-ms", type=positive_float, default=80.0, metavar="MS",
                      help="report a camera's frames more than this far apart (default 80)")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.set_defaults(func=_cmd_log_info)

    play_p = log_sub.add_parser(
        "play", help="publish a log's packets at the recorded pace",
        description="Send the recorded vision, referee and tracker packets to their "
                    "addresses at the recorded pace (times --speed). Multicast goes out "
                    "through --multicast-interface with --ttl: the defaults (127.0.0.1, "
                    "TTL 0) keep it on this host; to replay onto a field network, pass that "
                    "network's interface address and --ttl 1. Ctrl-C stops it.")
    play_p.add_argument("file", metavar="FILE")
    play_p.add_argument("--speed", type=positive_float, default=1.0, metavar="X",
                        help="playback speed, 1 = as recorded (default 1)")
    play_p.add_argument("--max-seconds", type=nonneg_float, default=None, metavar="S",
                        help="stop after S seconds of the recording (default: all of it)")
    play_p.add_argument("--vision-address", type=address_arg, default=defaults.VISION,
                        metavar="HOST:PORT", help=f"vision 2014 (default {defaults.VISION})")
    play_p.add_argument("--referee-address", type=address_arg, default=defaults.REFEREE,
                        metavar="HOST:PORT", help=f"referee (default {defaults.REFEREE})")
    play_p.add_argument("--tracker-address", type=address_arg, default=defaults.TRACKER,
                        metavar="HOST:PORT", help=f"tracker (default {defaults.TRACKER})")
    play_p.add_argument("--vision-legacy-address", type=address_arg,
                        default=defaults.VISION_LEGACY, metavar="HOST:PORT",
                        help=f"vision 2010, legacy logs (default {defaults.VISION_LEGACY})")
    play_p.add_argument("--multicast-interface", type=interface_arg, default="127.0.0.1",
                        metavar="IPV4",
                        help="address of the interface multicast leaves through (default "
                             "127.0.0.1: this host only; a team sets its field network's)")
    play_p.add_argument("--ttl", type=ttl_arg, default=0,
                        help="multicast time-to-live (default 0: never leaves this host; "
                             "1: the local network)")
    play_p.set_defaults(func=_cmd_log_play)
