"""The viewer's server with real clients: the page and its files, frames to many
clients at 60 Hz with a producer that never waits, clients that vanish mid-frame.
Counts are asserted, never timings."""

from __future__ import annotations

import asyncio
import base64
import json
import os
import socket
import struct
import threading
import time

import aiohttp
import pytest

from viewer.frames import BallView, Frame, RobotView
from viewer.server import ViewerPortInUseError, ViewerServer


def _frame(k: int, robots: int = 12) -> Frame:
    return Frame(t_s=k / 60.0, frame_number=k,
                 robots=tuple(RobotView("blue" if i % 2 else "yellow", i // 2, 0.01 * k, 0.1 * i,
                                        0.0, 0.01, 0.01) for i in range(robots)),
                 balls=(BallView(0.0, 0.0),), referee=None)


@pytest.fixture
def server():
    s = ViewerServer("127.0.0.1", 0)
    s.start()
    yield s
    s.stop()


def _wait_for(predicate, timeout_s=5.0):
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


def test_the_page_and_its_files_are_served(server):
    async def fetch():
        async with aiohttp.ClientSession() as session:
            out = {}
            for path in ("/", "/static/viewer.js", "/static/viewer.css", "/static/nope.js",
                         "/recording.json", "/status.json"):
                async with session.get(server.url.rstrip("/") + path) as r:
                    out[path] = (r.status, await r.text())
            return out
    out = asyncio.run(fetch())
    assert out["/"][0] == 200 and "<canvas id=\"field\"" in out["/"][1]
    assert "http" not in out["/"][1].replace("http-equiv", "")   # nothing from the internet
    assert out["/static/viewer.js"][0] == 200 and "viewerDebug" in out["/static/viewer.js"][1]
    assert out["/static/viewer.css"][0] == 200
    assert out["/static/nope.js"][0] == 404
    assert out["/recording.json"][0] == 404                      # live mode
    assert json.loads(out["/status.json"][1])["clients"] == 0


def test_ten_clients_at_60_hz_and_the_producer_never_waits(server):
    clients, frames = 10, 120
    received: list[list[int]] = [[] for _ in range(clients)]
    done = threading.Event()

    async def client(i: int) -> None:
        async with aiohttp.ClientSession() as session, \
                session.ws_connect(server.url + "ws") as ws:
            hello = json.loads((await ws.receive()).data)
            assert hello == {"type": "hello", "mode": "live"}
            while True:
                msg = await ws.receive(timeout=10)
                doc = json.loads(msg.data)
                if doc["type"] == "frame":
                    received[i].append(doc["frame"])
                    if doc["frame"] == frames - 1:
                        return

    async def all_clients() -> None:
        await asyncio.gather(*(client(i) for i in range(clients)))
        done.set()

    runner = threading.Thread(target=lambda: asyncio.run(all_clients()))
    runner.start()
    assert _wait_for(lambda: server.counters().clients == clients, 10.0)
    published = 0
    for k in range(frames):               # the simulation's camera: 60 Hz
        server.publish_frame(_frame(k))
        published += 1
        time.sleep(1 / 60)
    runner.join(timeout=20)
    assert done.is_set() and published == frames
    for got in received:
        assert got[-1] == frames - 1                 # the newest frame always arrives
        assert got == sorted(set(got))               # in order, never twice
        assert len(got) >= frames // 2               # a local client keeps up (mostly)
    assert _wait_for(lambda: server.counters().clients == 0)
    c = server.counters()
    assert c.frames_published == frames and c.clients_total == clients
    assert c.frames_sent + c.frames_dropped == clients * frames   # every frame accounted for
    assert c.frames_sent == sum(len(got) for got in received)


def _raw_websocket(port: int) -> socket.socket:
    """A websocket opened by hand (so that it can vanish in the middle of a frame)."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=5)
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall((f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                  f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                  "Sec-WebSocket-Version: 13\r\n\r\n").encode())
    head = b""
    while b"\r\n\r\n" not in head:
        head += sock.recv(1)
    assert head.startswith(b"HTTP/1.1 101")
    return sock


def test_a_client_vanishing_mid_frame_and_one_that_never_reads(server):
    big = 22  # Division A: large frames fill a socket that is not read
    silent = _raw_websocket(server.port)   # connects, never reads a byte
    vanishing = _raw_websocket(server.port)
    assert _wait_for(lambda: server.counters().clients == 2)
    for k in range(50):
        server.publish_frame(_frame(k, big))
    assert vanishing.recv(7)               # the start of a frame ...
    vanishing.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    vanishing.close()                      # ... and gone, with a reset
    for k in range(50, 1500):              # the producer goes on at full speed
        server.publish_frame(_frame(k, big))
    assert _wait_for(lambda: server.counters().clients == 1)   # the vanished one is gone

    async def late_client() -> int:
        async with aiohttp.ClientSession() as session, \
                session.ws_connect(server.url + "ws") as ws:
            while True:
                doc = json.loads((await ws.receive(timeout=10)).data)
                if doc["type"] == "frame":
                    return doc["frame"]

    assert asyncio.run(late_client()) == 1499          # the server still serves: the newest
    c = server.counters()
    assert c.frames_published == 1500
    assert c.frames_dropped > 0                        # the silent client skipped frames
    silent.close()
    assert _wait_for(lambda: server.counters().clients == 0)


def test_a_taken_port_is_a_one_line_error(server):
    other = ViewerServer("127.0.0.1", server.port)
    with pytest.raises(ViewerPortInUseError) as info:
        other.start()
    assert str(info.value) == f"TCP 127.0.0.1:{server.port} is already in use by another program"
