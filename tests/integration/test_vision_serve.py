"""``smallsize vision serve`` on a short video rendered by the simulator's camera, decoded
by a plain sslproto receiver (unicast 127.0.0.1) and by the independent PyPI ``sslclient``
(multicast on the 127.0.0.1 interface, TTL 0, in a child process).

Bounded: one 24-frame video (0.4 s at 60 fps), receivers that wait at most 2 s per
datagram, one child with a 30 s limit. The latency ``t_sent − t_capture`` is measured and
printed (``-s``), checked only against a generous sanity bound; the bench measures it.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import socket
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from experiments.cli import main
from sim2d import Field
from sim2d.camera import BallView, CameraParams, FrameRenderer, RobotView
from sslproto.logfile import LogReader, MessageType
from sslproto.messages import SSL_WrapperPacket, TrackerWrapperPacket
from sslproto.udp import Address, UdpReceiver

FPS = 60.0
FRAMES = 24
WAIT_S = 2.0
GROUP = "224.5.23.2"
POSITION_TOLERANCE_M = 0.003
"""The pipeline's accuracy on this camera is ≈ 0.2–0.3 mm RMS (tests/integration/
test_vision_end_to_end.py asserts ≤ 2 mm); 3 mm leaves room for the float32 wire format
(0.1 mm at 5 m) and motion."""
HEADING_TOLERANCE_RAD = math.radians(1.0)


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def truth(k: int) -> list[RobotView]:
    t = k / FPS
    return [RobotView("blue", 3, -1.0 + 0.6 * t, 0.4, 0.3 + 2.0 * t),
            RobotView("yellow", 10, 1.2, -0.5 - 0.9 * t, math.remainder(-2.9 - 3.0 * t,
                                                                         2 * math.pi))]


BALL = (0.35, -0.2)


@pytest.fixture(scope="module")
def video(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("serve")
    calib = CameraParams().calibration()
    renderer = FrameRenderer(calib, Field.lab(), seed=3)
    path = folder / "run.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), FPS,
                             calib.size)
    for k in range(FRAMES):
        writer.write(renderer.render(truth(k), [BallView(*BALL)]))
    writer.release()
    calib_path = folder / "calib.yaml"
    calib.save(calib_path)
    return path, calib_path


def drain(rx: UdpReceiver, most: int) -> list[bytes]:
    out = []
    for _ in range(most):
        d = rx.receive(WAIT_S if not out else 0.5)
        if d is None:
            break
        out.append(d.payload)
    return out


def test_served_detections_match_the_truth_and_are_recorded(video, tmp_path, capsys):
    path, calib = video
    vport, tport = free_udp_port(), free_udp_port()
    log = tmp_path / "served.log"
    with UdpReceiver(Address("127.0.0.1", vport)) as vrx, \
            UdpReceiver(Address("127.0.0.1", tport)) as trx:
        code = main(["vision", "serve", str(path), "--calib", str(calib), "--camera-id", "2",
                     "--vision-address", f"127.0.0.1:{vport}", "--tracked",
                     "--tracker-address", f"127.0.0.1:{tport}", "--as-fast-as-possible",
                     "--record", str(log), "--field", "lab"])
        out = capsys.readouterr().out
        assert code == 0, out
        vision = [SSL_WrapperPacket.FromString(p) for p in drain(vrx, FRAMES + 5)]
        tracked = [TrackerWrapperPacket.FromString(p) for p in drain(trx, FRAMES + 5)]
    assert f"{FRAMES} frames: {FRAMES} detection, 1 geometry, {FRAMES} tracker packets" in out
    geometry = [p.geometry for p in vision if p.HasField("geometry")]
    assert len(geometry) == 1
    assert (geometry[0].field.field_length, geometry[0].field.field_width) == (5000, 3000)
    cam = geometry[0].calib[0]
    assert cam.camera_id == 2 and cam.focal_length == pytest.approx(560.0)
    assert cam.derived_camera_world_tz == pytest.approx(4000.0, abs=0.5)
    frames = [p.detection for p in vision if p.HasField("detection")]
    assert [f.frame_number for f in frames] == list(range(FRAMES))
    latencies = []
    for f in frames:
        assert f.camera_id == 2
        latencies.append(f.t_sent - f.t_capture)
        seen = {("blue", r.robot_id): r for r in f.robots_blue}
        seen.update({("yellow", r.robot_id): r for r in f.robots_yellow})
        for r in truth(f.frame_number):
            got = seen[(r.team, r.robot_id)]
            assert math.hypot(got.x / 1000 - r.x_m, got.y / 1000 - r.y_m) < POSITION_TOLERANCE_M
            assert abs(math.remainder(got.orientation - r.theta_rad, 2 * math.pi)) \
                < HEADING_TOLERANCE_RAD
        (ball,) = f.balls
        assert math.hypot(ball.x / 1000 - BALL[0], ball.y / 1000 - BALL[1]) < 0.005
    print(f"\nvision serve t_sent − t_capture (as fast as possible): median "
          f"{1e3 * float(np.median(latencies)):.2f} ms, max {1e3 * max(latencies):.2f} ms")
    assert all(0.0 < x < 1.0 for x in latencies)        # a sanity bound, not a target
    last = tracked[-1].tracked_frame
    blue = next(r for r in last.robots if r.robot_id.id == 3)
    t_last = (FRAMES - 1) / FPS
    assert (blue.pos.x, blue.pos.y) == (pytest.approx(-1.0 + 0.6 * t_last, abs=0.01),
                                        pytest.approx(0.4, abs=0.01))
    assert blue.vel.x == pytest.approx(0.6, abs=0.15)      # m/s
    with LogReader(log) as reader:
        types = [r.message_type for r in reader]
    assert types.count(MessageType.SSL_VISION_2014) == FRAMES + 1
    assert types.count(MessageType.SSL_VISION_TRACKER_2020) == FRAMES


def test_paced_serving_keeps_the_frame_rate(video, capsys):
    path, calib = video
    port = free_udp_port()
    with UdpReceiver(Address("127.0.0.1", port)) as rx:
        code = main(["vision", "serve", str(path), "--calib", str(calib), "--max-frames", "12",
                     "--vision-address", f"127.0.0.1:{port}"])
        assert code == 0, capsys.readouterr()
        frames = [SSL_WrapperPacket.FromString(p).detection for p in drain(rx, 20)]
    frames = [f for f in frames if f.frame_number or f.t_capture]
    captures = [f.t_capture for f in frames]
    assert len(captures) == 12
    # On the video's time line, or later when the decoder is slower than 60 fps.
    assert np.all(np.diff(captures) >= 1.0 / FPS - 1e-6)
    sent = [f.t_sent for f in frames]
    assert sent[-1] - sent[0] > 0.8 * 11 / FPS                       # not as fast as possible
    lat = [s - c for s, c in zip(sent, captures, strict=True)]
    print(f"\nvision serve t_sent − t_capture (paced): median "
          f"{1e3 * float(np.median(lat)):.2f} ms")


def test_bad_inputs_are_one_line_errors(video, tmp_path, capsys):
    path, calib = video
    bad = tmp_path / "bad.yaml"
    bad.write_text("%YAML:1.0\n---\nimage_width: 10\n")
    for argv, words in (
            ([str(tmp_path / "none.avi"), "--calib", str(calib)], "none.avi: no such file"),
            ([str(calib), "--calib", str(calib)], "cannot open as a video"),
            ([str(path), "--calib", str(bad)], "bad.yaml"),
            (["7", "--calib", str(calib)], "camera 7: cannot open")):
        code = main(["vision", "serve", *argv, "--vision-address", "127.0.0.1:9"])
        err = capsys.readouterr().err
        assert code == 2, err
        assert words in err and len(err.strip().splitlines()) == 1, err


CHILD = r"""
import json, socket, sys
socket.gethostbyname = lambda name: "127.0.0.1"   # sslclient joins on the host's address
import sslclient
client = sslclient.client(ip=sys.argv[1], port=int(sys.argv[2]))
client.connect()
client.sock.settimeout(10.0)
print("ready", flush=True)
for _ in range(40):
    packet = client.receive()
    if packet.HasField("detection"):
        break
d = packet.detection
print(json.dumps({
    "frame_number": d.frame_number, "camera_id": d.camera_id,
    "latency": d.t_sent - d.t_capture,
    "robots": [["blue", r.robot_id, r.x, r.y] for r in d.robots_blue]
              + [["yellow", r.robot_id, r.x, r.y] for r in d.robots_yellow],
}), flush=True)
"""


@pytest.mark.skipif(importlib.util.find_spec("sslclient") is None,
                    reason="sslclient (the test extra) is the independent decoder")
def test_sslclient_receives_the_served_multicast(video, capsys):
    path, calib = video
    port = free_udp_port()
    env = {**os.environ, "PROTOCOL_BUFFERS_PYTHON_IMPLEMENTATION": "python"}
    child = subprocess.Popen([sys.executable, "-c", CHILD, GROUP, str(port)], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready", child.stderr.read()
        code = main(["vision", "serve", str(path), "--calib", str(calib), "--camera-id", "1",
                     "--vision-address", f"{GROUP}:{port}", "--multicast-interface",
                     "127.0.0.1", "--ttl", "0"])
        assert code == 0, capsys.readouterr()
        out, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate()
    assert child.returncode == 0, err
    got = json.loads(out.strip().splitlines()[-1])
    assert got["camera_id"] == 1
    k = got["frame_number"]
    expected = {(r.team, r.robot_id): r for r in truth(k)}
    assert len(got["robots"]) == 2
    for team, rid, x, y in got["robots"]:
        r = expected[(team, rid)]
        assert math.hypot(x / 1000 - r.x_m, y / 1000 - r.y_m) < POSITION_TOLERANCE_M
    assert 0.0 < got["latency"] < 1.0
