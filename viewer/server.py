"""The viewer's web server: the page and its files, a websocket of frames, a recording.

:class:`ViewerServer` runs an aiohttp application in its own thread (its own asyncio
loop), so whatever produces frames — the multicast listener, the in-process match —
stays in its own thread and never waits for a browser:

* ``GET /`` the page; ``GET /static/NAME`` its script and style (served from this
  package: no CDN, works offline);
* ``GET /ws`` a websocket: ``{"type": "hello", "mode": "live" | "log"}``, then the
  field (``{"type": "field", ...}``) when known and whenever it changes, every frame
  (``{"type": "frame", ...}``, :meth:`viewer.frames.Frame.to_json`) and twice a second
  ``{"type": "status", "age_s": ...}`` (how long since the last frame: the page shows a
  stopped stream and picks it up again when frames resume);
* ``GET /recording.json`` in log mode, the whole recording
  (:meth:`viewer.sources.Recording.to_json`): the page plays, scrubs and steps it itself;
* ``GET /status.json`` the counters (clients, frames published, sent, dropped).

Back-pressure (:class:`ClientChannel`): :meth:`ViewerServer.publish_frame` serialises
the frame once and hands it to the loop with ``call_soon_threadsafe`` (it never blocks);
each client keeps the control messages in order and *one* pending frame, the newest: a
client that reads slower than frames come skips the stale ones (counted in
``dropped``), and its sending task alone waits for its socket. A client that vanishes,
also in the middle of a frame, ends its own task and nothing else.
"""

from __future__ import annotations

import asyncio
import contextlib
import errno
import json
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from aiohttp import WSMsgType, web

from viewer.frames import FieldView, Frame

STATIC_DIR = Path(__file__).resolve().parent / "static"
"""The page, its script and its style."""
STATUS_PERIOD_S = 0.5
"""How often every client is told the age of the last frame, s."""
CONTROL_BACKLOG = 16
"""Control messages (field, status) a client may have waiting; older ones are dropped."""
_STATIC_TYPES = {".html": "text/html", ".js": "text/javascript", ".css": "text/css",
                 ".png": "image/png", ".svg": "image/svg+xml"}
_SEND_ERRORS = (ConnectionError, RuntimeError)
"""What sending to a client that went away raises (a reset, a closing transport)."""


class ViewerPortInUseError(OSError):
    """The viewer's TCP port is taken; the message is one line."""

    def __str__(self) -> str:
        return str(self.strerror)


@dataclass(frozen=True)
class ViewerCounters:
    """What the server has done: clients now and ever, frames published, frames sent
    to clients and frames skipped for slow clients."""

    clients: int
    clients_total: int
    frames_published: int
    frames_sent: int
    frames_dropped: int

    def to_json(self) -> dict[str, int]:
        """The ``/status.json`` document."""
        return {"clients": self.clients, "clients_total": self.clients_total,
                "frames_published": self.frames_published, "frames_sent": self.frames_sent,
                "frames_dropped": self.frames_dropped}


class ClientChannel:
    """One websocket client's outbox (module docstring): control messages in order,
    one pending frame (the newest)."""

    def __init__(self, ws: web.WebSocketResponse) -> None:
        self.ws = ws
        self.control: deque[str] = deque(maxlen=CONTROL_BACKLOG)
        self.frame: str | None = None
        self.wake = asyncio.Event()
        self.sent = 0
        self.dropped = 0

    def offer_frame(self, text: str) -> None:
        """Make ``text`` the pending frame (a frame not yet sent is dropped)."""
        if self.frame is not None:
            self.dropped += 1
        self.frame = text
        self.wake.set()

    def offer_control(self, text: str) -> None:
        """Queue a control message."""
        self.control.append(text)
        self.wake.set()

    async def pump(self) -> None:
        """Send what is waiting until the client goes away."""
        while not self.ws.closed:
            await self.wake.wait()
            self.wake.clear()
            while self.control or self.frame is not None:
                if self.control:
                    text = self.control.popleft()
                    is_frame = False
                else:
                    text, self.frame = self.frame, None  # type: ignore[assignment]
                    is_frame = True
                try:
                    await self.ws.send_str(text)
                except _SEND_ERRORS:
                    return
                if is_frame:
                    self.sent += 1


class ViewerServer:
    """The web server of the viewer (module docstring), in its own thread.

    Args:
        host, port: where it listens (port 0: any free port; :attr:`port` tells).
        recording_json: the recording document in log mode (None: live mode).
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 8082,
                 recording_json: bytes | None = None) -> None:
        self.host = host
        self.requested_port = port
        self.port = port
        self.mode = "live" if recording_json is None else "log"
        self._recording = recording_json
        self._clients: set[ClientChannel] = set()
        self._clients_total = 0
        self._published = 0
        self._sent_closed = 0
        self._dropped_closed = 0
        self._field_text: str | None = None
        self._last_frame_text: str | None = None
        self._last_frame_wall = float("nan")
        self._loop: asyncio.AbstractEventLoop | None = None
        self._runner: web.AppRunner | None = None
        self._thread: threading.Thread | None = None
        self._stopped: asyncio.Event | None = None

    # ------------------------------------------------------------- lifecycle

    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://{self.host}:{self.port}/"

    def start(self) -> None:
        """Start serving in a daemon thread; returns once the port is bound. Raises
        :class:`ViewerPortInUseError` or OSError (one line) when it cannot listen."""
        ready: list[BaseException | None] = []
        bound = threading.Event()
        self._thread = threading.Thread(target=self._serve, args=(ready, bound),
                                        name="viewer-server", daemon=True)
        self._thread.start()
        bound.wait()
        if ready and ready[0] is not None:
            self._thread.join()
            raise ready[0]

    def _serve(self, ready: list[BaseException | None], bound: threading.Event) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            loop.run_until_complete(self._open())
        except BaseException as exc:  # reported to start()'s caller
            ready.append(exc)
            bound.set()
            loop.close()
            return
        ready.append(None)
        bound.set()
        try:
            loop.run_until_complete(self._until_stopped())
        finally:
            loop.run_until_complete(self._close())
            loop.close()

    async def _open(self) -> None:
        app = web.Application()
        app.router.add_get("/", self._index)
        app.router.add_get("/static/{name}", self._static)
        app.router.add_get("/ws", self._websocket)
        app.router.add_get("/recording.json", self._recording_doc)
        app.router.add_get("/status.json", self._status_doc)
        self._runner = web.AppRunner(app, handle_signals=False, access_log=None,
                                     shutdown_timeout=1.0)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.host, self.requested_port)
        try:
            await site.start()
        except OSError as exc:
            await self._runner.cleanup()
            if exc.errno == errno.EADDRINUSE:
                raise ViewerPortInUseError(errno.EADDRINUSE,
                                           f"TCP {self.host}:{self.requested_port} is already "
                                           "in use by another program") from None
            raise
        server = site._server  # the bound socket tells the port chosen for port 0
        sockets = getattr(server, "sockets", None) or []
        if sockets:
            self.port = int(sockets[0].getsockname()[1])
        self._stopped = asyncio.Event()

    async def _until_stopped(self) -> None:
        assert self._stopped is not None
        while not self._stopped.is_set():
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self._stopped.wait(), STATUS_PERIOD_S)
            self._broadcast_status()

    async def _close(self) -> None:
        for client in list(self._clients):
            with contextlib.suppress(Exception):
                await client.ws.close()
        if self._runner is not None:
            await self._runner.cleanup()

    def stop(self) -> None:
        """Close every client and the port; returns when the thread has ended."""
        loop, stopped = self._loop, self._stopped
        if loop is not None and stopped is not None and not loop.is_closed():
            with contextlib.suppress(RuntimeError):
                loop.call_soon_threadsafe(stopped.set)
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None

    # ------------------------------------------------------------- producers

    def publish_frame(self, frame: Frame) -> None:
        """Hand ``frame`` to every client (from any thread; never blocks)."""
        self._post_frame(json.dumps(frame.to_json(), separators=(",", ":")))

    def publish_field(self, field: FieldView) -> None:
        """Hand a new field to every client (from any thread; never blocks)."""
        text = json.dumps({"type": "field", "field": field.to_json()}, separators=(",", ":"))
        self._call(self._fan_field, text)

    def _post_frame(self, text: str) -> None:
        self._published += 1
        self._call(self._fan_frame, text)

    def _call(self, fn: Callable[[str], None], text: str) -> None:
        loop = self._loop
        if loop is None or loop.is_closed():
            return
        with contextlib.suppress(RuntimeError):  # the loop closed meanwhile
            loop.call_soon_threadsafe(fn, text)

    def _fan_frame(self, text: str) -> None:
        self._last_frame_text = text
        self._last_frame_wall = time.monotonic()
        for client in self._clients:
            client.offer_frame(text)

    def _fan_field(self, text: str) -> None:
        self._field_text = text
        for client in self._clients:
            client.offer_control(text)

    def _broadcast_status(self) -> None:
        age = time.monotonic() - self._last_frame_wall
        text = json.dumps({"type": "status", "age_s": None if age != age else round(age, 2),
                           "clients": len(self._clients)})
        for client in self._clients:
            client.offer_control(text)

    def counters(self) -> ViewerCounters:
        """The counters now (a snapshot; exact once the producers have stopped)."""
        clients = list(self._clients)
        return ViewerCounters(
            clients=len(clients), clients_total=self._clients_total,
            frames_published=self._published,
            frames_sent=self._sent_closed + sum(c.sent for c in clients),
            frames_dropped=self._dropped_closed + sum(c.dropped for c in clients))

    # ------------------------------------------------------------- handlers

    async def _index(self, request: web.Request) -> web.StreamResponse:
        return web.FileResponse(STATIC_DIR / "index.html",
                                headers={"Content-Type": "text/html",
                                         "Cache-Control": "no-cache"})

    async def _static(self, request: web.Request) -> web.StreamResponse:
        name = request.match_info["name"]
        path = STATIC_DIR / name
        if "/" in name or name.startswith(".") or not path.is_file():
            raise web.HTTPNotFound()
        kind = _STATIC_TYPES.get(path.suffix, "application/octet-stream")
        return web.FileResponse(path, headers={"Content-Type": kind,
                                               "Cache-Control": "no-cache"})

    async def _recording_doc(self, request: web.Request) -> web.StreamResponse:
        if self._recording is None:
            raise web.HTTPNotFound(text="live mode: no recording")
        return web.Response(body=self._recording, content_type="application/json")

    async def _status_doc(self, request: web.Request) -> web.StreamResponse:
        return web.json_response(self.counters().to_json())

    async def _websocket(self, request: web.Request) -> web.StreamResponse:
        ws = web.WebSocketResponse(heartbeat=None, max_msg_size=1 << 16)
        await ws.prepare(request)
        client = ClientChannel(ws)
        client.offer_control(json.dumps({"type": "hello", "mode": self.mode}))
        if self._field_text is not None:
            client.offer_control(self._field_text)
        if self._last_frame_text is not None:
            client.offer_frame(self._last_frame_text)
        self._clients.add(client)
        self._clients_total += 1
        pump = asyncio.ensure_future(client.pump())
        try:
            async for msg in ws:  # the page sends nothing we need; read until it closes
                if msg.type in (WSMsgType.ERROR, WSMsgType.CLOSE):
                    break
        finally:
            self._clients.discard(client)
            pump.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await pump
            self._sent_closed += client.sent
            self._dropped_closed += client.dropped
        return ws


__all__ = ["STATIC_DIR", "ClientChannel", "ViewerCounters", "ViewerPortInUseError",
           "ViewerServer"]
