"""Factories of small SSL log files for the tests (seeded, nothing random unseeded)."""

from __future__ import annotations

import random
from pathlib import Path

from sslproto.logfile import LogWriter
from sslproto.messages import Referee, SSL_WrapperPacket, TrackerWrapperPacket

T0_NS = 1_700_000_000_000_000_000
"""Receive time of the first record, ns since the unix epoch."""


def vision(frame: int, camera: int, t_s: float) -> SSL_WrapperPacket:
    p = SSL_WrapperPacket()
    d = p.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = frame, t_s, t_s + 0.001, camera
    d.balls.add(confidence=0.9, x=100.0 * camera, y=-50.0, pixel_x=1.0, pixel_y=2.0)
    return p


def referee(counter: int) -> Referee:
    r = Referee(packet_timestamp=counter, stage=1, command=counter % 3, command_counter=counter,
                command_timestamp=0)
    for team in (r.yellow, r.blue):
        team.name, team.score, team.red_cards, team.yellow_cards = "G", 0, 0, 0
        team.timeouts, team.timeout_time, team.goalkeeper = 4, 300, 0
    return r


def tracker(frame: int) -> TrackerWrapperPacket:
    p = TrackerWrapperPacket(uuid="G")
    p.tracked_frame.frame_number, p.tracked_frame.timestamp = frame, 1.0 * frame
    return p


def write_match_log(path: Path, *, seconds: float = 1.0, cameras: int = 2, seed: int = 3,
                    drop_camera_1: tuple[float, float] | None = None,
                    index: bool = False) -> dict[str, int]:
    """A log of ``seconds``: each camera at 60 Hz (with ±1 ms seeded jitter), a referee
    packet every 100 ms, a tracker frame every 10 ms, a geometry packet at the start.
    ``drop_camera_1`` = (from_s, to_s) leaves camera 1 out for that span. Returns the
    counts written by type name."""
    rng = random.Random(seed)
    events: list[tuple[int, object]] = []
    geometry = SSL_WrapperPacket()
    f = geometry.geometry.field
    f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width = (
        9000, 6000, 1000, 180, 300)
    events.append((T0_NS, geometry))
    frames = round(seconds * 60)
    for cam in range(cameras):
        for k in range(frames):
            t_s = k / 60 + rng.uniform(-0.001, 0.001) + 0.0005
            if cam == 1 and drop_camera_1 and drop_camera_1[0] <= t_s < drop_camera_1[1]:
                continue
            events.append((T0_NS + round(t_s * 1e9), vision(k, cam, t_s)))
    for k in range(round(seconds * 10)):
        events.append((T0_NS + round((k * 0.1 + 0.0002) * 1e9), referee(k)))
    for k in range(round(seconds * 100)):
        events.append((T0_NS + round((k * 0.01 + 0.0001) * 1e9), tracker(k)))
    events.sort(key=lambda e: e[0])
    counts: dict[str, int] = {}
    with LogWriter(path, index=index) as w:
        for t_ns, message in events:
            w.write_message(t_ns, message)
            name = type(message).__name__
            counts[name] = counts.get(name, 0) + 1
    return counts
