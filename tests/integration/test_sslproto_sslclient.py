"""An independent decoder receives our SSL-Vision multicast: the PyPI client ``sslclient``
(its own bundled protobuf definitions of the 2019 SSL-Vision protocol) joins the group on
loopback in a child process, and what it decodes from our packet is compared with what we
sent.

Two things make that client work here, neither touching its decoding: its generated code
predates protobuf 4, so the child runs protobuf's pure-Python implementation
(``PROTOCOL_BUFFERS_PYTHON_IMPLEMENTATION=python``; the upb backend refuses such code);
and it joins the group on the interface of ``gethostbyname(gethostname())``, which the
child pins to 127.0.0.1 so that nothing depends on this machine's host name. Our sender
uses the 127.0.0.1 interface and TTL 0: nothing leaves the host. Bounded: one child,
at most 20 sends 0.1 s apart, a 30 s limit on the child.
"""

from __future__ import annotations

import importlib.util
import json
import os
import socket
import subprocess
import sys
import time

import pytest

from sslproto.messages import SSL_WrapperPacket
from sslproto.udp import Address, UdpSender

# Found, not imported: its definitions would clash with ours in this process's descriptor
# pool (the league's messages have no protobuf package).
if importlib.util.find_spec("sslclient") is None:
    pytest.skip("sslclient (the test extra) is the independent decoder", allow_module_level=True)

GROUP = "224.5.23.2"

CHILD = r"""
import json, socket, sys
socket.gethostbyname = lambda name: "127.0.0.1"   # sslclient joins on the host's address
import sslclient
client = sslclient.client(ip=sys.argv[1], port=int(sys.argv[2]))
client.connect()
client.sock.settimeout(10.0)
print("ready", flush=True)
packet = client.receive()
d, f = packet.detection, packet.geometry.field
print(json.dumps({
    "frame_number": d.frame_number, "camera_id": d.camera_id, "t_capture": d.t_capture,
    "t_sent": d.t_sent,
    "balls": [[b.confidence, b.x, b.y, b.pixel_x, b.pixel_y] for b in d.balls],
    "blue": [[r.robot_id, r.x, r.y, r.orientation] for r in d.robots_blue],
    "yellow": [[r.robot_id, r.x, r.y, r.orientation] for r in d.robots_yellow],
    "field": [f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width],
    "lines": [[l.name, l.p1.x, l.p2.y, l.thickness] for l in f.field_lines],
    "proto_file": packet.DESCRIPTOR.file.name,
}), flush=True)
"""


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def our_packet() -> SSL_WrapperPacket:
    p = SSL_WrapperPacket()
    d = p.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = 4242, 1234.5, 1234.625, 3
    d.t_capture_camera = 1234.25               # newer than that client: an unknown field
    d.balls.add(confidence=0.75, x=1500.0, y=-250.0, pixel_x=320.5, pixel_y=240.25)
    d.robots_blue.add(confidence=1.0, robot_id=5, x=-1000.0, y=500.0, orientation=1.5,
                      pixel_x=10.0, pixel_y=20.0)
    d.robots_yellow.add(confidence=0.5, robot_id=11, x=2000.0, y=0.0, orientation=-3.0,
                        pixel_x=30.0, pixel_y=40.0)
    f = p.geometry.field
    f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width = (
        9000, 6000, 1000, 180, 300)
    line = f.field_lines.add(name="TopTouchLine", thickness=10.0)
    line.p1.x, line.p1.y, line.p2.x, line.p2.y = -4500.0, 3000.0, 4500.0, 3000.0
    return p


def test_sslclient_decodes_our_multicast_vision_packet():
    port = free_udp_port()
    env = {**os.environ, "PROTOCOL_BUFFERS_PYTHON_IMPLEMENTATION": "python"}
    child = subprocess.Popen([sys.executable, "-c", CHILD, GROUP, str(port)], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready", child.stderr.read()
        payload = our_packet().SerializeToString()
        assert len(payload) < 1024                 # that client reads 1024 bytes at most
        with UdpSender(Address(GROUP, port), interface="127.0.0.1", ttl=0) as tx:
            for _ in range(20):
                tx.send(payload)
                if child.poll() is not None:
                    break
                time.sleep(0.1)
        out, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate()
    assert child.returncode == 0, err
    got = json.loads(out.strip().splitlines()[-1])
    assert got["proto_file"] == "messages_robocup_ssl_wrapper.proto"  # theirs, not ours
    assert (got["frame_number"], got["camera_id"]) == (4242, 3)
    assert (got["t_capture"], got["t_sent"]) == (1234.5, 1234.625)
    assert got["balls"] == [[0.75, 1500.0, -250.0, 320.5, 240.25]]
    assert got["blue"] == [[5, -1000.0, 500.0, 1.5]]
    assert got["yellow"] == [[11, 2000.0, 0.0, -3.0]]
    assert got["field"] == [9000, 6000, 1000, 180, 300]
    assert got["lines"] == [["TopTouchLine", -4500.0, 3000.0, 10.0]]
