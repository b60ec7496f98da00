"""The viewer put together: a server with a source behind it.

* :class:`LiveView` — the server fed by a :class:`viewer.sources.MulticastListener`
  (``smallsize view`` on the league's or our simulator's addresses);
* :class:`FeedView` — the server fed packet by packet by a program in this process
  (``smallsize match --view``): :meth:`FeedView.packet` takes the same bytes the wire
  would carry, so the page cannot tell a served match from an in-process one;
* :func:`recording_view` — the server holding one recording (``smallsize view --log``).
"""

from __future__ import annotations

import json
from pathlib import Path

from sslproto.udp import LOOPBACK_INTERFACE, Address
from viewer.server import ViewerServer
from viewer.sources import MulticastListener, read_recording
from viewer.state import LiveState


class LiveView:
    """A live viewer on UDP addresses (None leaves a stream out); :meth:`start` binds
    the port and joins the groups, :meth:`close` ends both."""

    def __init__(self, vision: Address | None, referee: Address | None,
                 estimates: Address | None, *, host: str = "127.0.0.1", port: int = 8082,
                 interface: str = LOOPBACK_INTERFACE) -> None:
        self.server = ViewerServer(host, port)
        self.listener = MulticastListener(vision, referee, estimates,
                                          on_frame=self.server.publish_frame,
                                          on_field=self.server.publish_field,
                                          interface=interface)

    def start(self) -> None:
        """Serve the page and start listening."""
        try:
            self.server.start()
        except BaseException:
            self.listener.close()
            raise
        self.listener.start()

    def close(self) -> None:
        """Stop listening and serving."""
        self.listener.close()
        self.server.stop()


class FeedView:
    """A live viewer fed by this process (:meth:`packet`, from one thread)."""

    def __init__(self, *, host: str = "127.0.0.1", port: int = 8082) -> None:
        self.server = ViewerServer(host, port)
        self.state = LiveState()

    def start(self) -> None:
        """Serve the page."""
        self.server.start()

    def packet(self, message_type: int, payload: bytes) -> None:
        """One packet (:mod:`viewer.state`'s types): folded, and published when it
        makes a frame or changes the field."""
        before = self.state.field
        frame = self.state.packet(message_type, payload)
        if self.state.field is not None and self.state.field != before:
            self.server.publish_field(self.state.field)
        if frame is not None:
            self.server.publish_frame(frame)

    def close(self) -> None:
        """Stop serving."""
        self.server.stop()


def recording_view(path: str | Path, *, host: str = "127.0.0.1",
                   port: int = 8082) -> tuple[ViewerServer, int]:
    """A (not yet started) server holding the recording at ``path``, and its frame
    count; raises OSError or :class:`viewer.sources.RecordingError` (one line)."""
    recording = read_recording(path)
    doc = json.dumps(recording.to_json(), separators=(",", ":")).encode("utf-8")
    return ViewerServer(host, port, recording_json=doc), len(recording.frames)


__all__ = ["FeedView", "LiveView", "recording_view"]
