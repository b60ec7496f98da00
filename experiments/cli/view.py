"""``smallsize view``: the web viewer (:mod:`viewer`) on a live stream or a recording.

    smallsize view [--vision-address 224.5.23.2:10020] [--referee-address 224.5.23.1:10003]
                   [--estimate-address 224.5.23.2:10040 | --no-estimates]
                   [--multicast-interface 127.0.0.1] [--log FILE.log|FILE.jsonl]
                   [--host 127.0.0.1] [--port 8082] [--open]

Live (no ``--log``): joins the vision, referee and estimate groups on the interface and
serves the page until Ctrl-C. ``--log``: reads the whole file first (an SSL log file or
the project's JSON-lines match log) and serves it with a transport. Errors exit with 2
and one line (a missing or unreadable log, a port in use); Ctrl-C exits with 130.
Nothing is written.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import webbrowser

from experiments.cli.common import address_arg, bounded_int, fail, interface_arg

EXIT_INTERRUPTED = 130


def _wait_for_signal() -> None:
    """Block until SIGINT or SIGTERM."""
    done = threading.Event()

    def hold(signum: int, frame: object) -> None:
        done.set()

    previous = {sig: signal.signal(sig, hold) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        while not done.wait(0.5):
            pass
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _cmd_view(args: argparse.Namespace) -> int:
    from viewer.app import LiveView, recording_view
    from viewer.sources import RecordingError

    prog = "view"
    try:
        if args.log is not None:
            server, frames = recording_view(args.log, host=args.host, port=args.port)
            server.start()
            close = server.stop
            what = f"{args.log} ({frames} frames)"
        else:
            live = LiveView(args.vision_address, args.referee_address,
                            args.estimate_address if args.estimates else None,
                            host=args.host, port=args.port,
                            interface=args.multicast_interface)
            live.start()
            server, close = live.server, live.close
            streams = [f"vision {args.vision_address}", f"referee {args.referee_address}"]
            if args.estimates:
                streams.append(f"estimates {args.estimate_address}")
            what = ", ".join(streams) + f" via {args.multicast_interface}"
    except RecordingError as exc:
        return fail(prog, f"--log: {exc}")
    except OSError as exc:
        where = f"--log {args.log}: " if args.log is not None and exc.filename else ""
        return fail(prog, f"{where}{' '.join(str(exc.strerror or exc).split())}")
    try:
        print(f"viewer on {server.url} showing {what}; Ctrl-C stops it", flush=True)
        if args.open:
            webbrowser.open(server.url)
        _wait_for_signal()
    finally:
        close()
    print(f"smallsize view: interrupted; nothing written ({server.counters().clients_total} "
          "page clients served)", file=sys.stderr)
    return EXIT_INTERRUPTED


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``view`` to the ``smallsize`` subcommands."""
    from sslproto import defaults

    view = sub.add_parser(
        "view", help="web viewer: field, robots, ball, referee, heading errors; live or a log",
        description="Serve a local web page (no internet needed) that draws the field from "
                    "the geometry packet, the robots and the ball at the camera rate, the "
                    "referee state, and for our simulator each robot's believed heading with "
                    "a plot of |heading error|. With --log it plays a recording (SSL log "
                    "file or JSON-lines match log) with play, pause, speed, timeline, frame "
                    "steps and jumps to goals, fouls and kicks.")
    view.add_argument("--vision-address", type=address_arg, default=defaults.SIMULATOR_VISION,
                      metavar="HOST:PORT",
                      help=f"SSL-Vision detections and geometry (default "
                           f"{defaults.SIMULATOR_VISION}, our simulator's; a real SSL-Vision "
                           f"sends to {defaults.VISION})")
    view.add_argument("--referee-address", type=address_arg, default=defaults.REFEREE,
                      metavar="HOST:PORT", help=f"referee messages (default {defaults.REFEREE})")
    view.add_argument("--estimate-address", type=address_arg, default=defaults.ESTIMATES,
                      metavar="HOST:PORT",
                      help=f"our simulator's heading estimates (default {defaults.ESTIMATES})")
    view.add_argument("--estimates", action=argparse.BooleanOptionalAction, default=True,
                      help="listen for heading estimates (default: on)")
    view.add_argument("--multicast-interface", type=interface_arg, default="127.0.0.1",
                      metavar="IPV4", help="interface the groups are joined on (default "
                                           "127.0.0.1; a team sets its field network's)")
    view.add_argument("--log", metavar="FILE", default=None,
                      help="play this recording instead: FILE.log / FILE.log.gz (SSL log) or "
                           "FILE.jsonl (smallsize match --log)")
    view.add_argument("--host", default="127.0.0.1",
                      help="address the page is served on (default 127.0.0.1: this host)")
    view.add_argument("--port", type=bounded_int(0, 65535), default=8082,
                      help="TCP port of the page (default 8082; 0: any free port)")
    view.add_argument("--open", action="store_true", help="open the page in a browser")
    view.set_defaults(func=_cmd_view)


__all__ = ["register"]
