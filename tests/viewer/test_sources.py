"""Recordings: SSL log files and JSON-lines match logs become frames and a timeline."""

from __future__ import annotations

import json
import math

import pytest

from sslproto.logfile import LogWriter
from sslproto.messages import GameEvent
from tests.viewer.helpers import detection_bytes, geometry_bytes, referee_bytes
from viewer.sources import RecordingError, read_recording, timeline_events

FPS = 60.0


def _ssl_log(path, frames=120):
    """Robot blue 0 moving +x at 1 m/s; the ball kicked at frame 60 (0 → 4 m/s);
    a goal for blue at frame 90 and a free kick after a foul at frame 100."""
    with LogWriter(path) as w:
        w.write(0, 4, geometry_bytes())
        w.write(0, 5, b"tracker packets are skipped")  # another type: ignored
        w.write(0, 42, b"unknown types are skipped")
        counter, blue, command, events = 0, 0, "NORMAL_START", []
        for k in range(frames):
            t = k / FPS
            if k == 90:
                counter, blue, command = counter + 1, 1, "STOP"
                events = [GameEvent.Type.Value("GOAL")]
            if k == 100:
                counter, command = counter + 1, "DIRECT_FREE_YELLOW"
                events = [GameEvent.Type.Value("BOT_PUSHED_BOT")]
            ns = round(t * 1e9)
            w.write(ns, 3, referee_bytes(command, counter=counter, blue=blue, events=events))
            ball_x = 0.0 if k < 60 else (k - 60) / FPS * 4000.0
            w.write(ns, 4, detection_bytes([("blue", 0, 1000.0 * t, 0.0, 0.0, 1.0)],
                                           ball=(ball_x, 0.0), frame=k, t_s=t))


def test_an_ssl_log_is_frames_with_the_field_and_the_events(tmp_path):
    _ssl_log(tmp_path / "a.log")
    rec = read_recording(tmp_path / "a.log")
    assert len(rec.frames) == 120 and rec.field is not None
    assert rec.field.length_m == pytest.approx(9.0)
    assert [f.frame_number for f in rec.frames] == list(range(120))
    assert rec.frames[30].robots[0].x_m == pytest.approx(0.5)
    assert rec.frames[95].referee.blue.score == 1
    kinds = [(e.kind, e.index) for e in rec.events]
    assert ("kick", 61) in kinds          # the first frame the ball has moved
    assert ("goal", 90) in kinds
    foul = next(e for e in rec.events if e.kind == "foul")
    assert foul.index == 100 and foul.text == "BOT_PUSHED_BOT → DIRECT_FREE_YELLOW"
    doc = rec.to_json()
    assert len(doc["frames"]) == 120 and doc["field"]["width_m"] == pytest.approx(6.0)
    json.dumps(doc)  # serialisable as is


def test_a_jsonl_match_log_carries_the_believed_heading(tmp_path):
    path = tmp_path / "m.jsonl"
    lines = []
    for k in range(10):
        lines.append(json.dumps({
            "frame": k, "t_s": k / FPS,
            "robots": [{"team": "blue", "id": 0, "x_m": 0.1 * k, "y_m": 0.0,
                        "theta_rad": 3.1, "theta_est_rad": -3.1}],
            "ball": None if k < 5 else {"x_m": 0.0, "y_m": 0.0, "vx_mps": 0, "vy_mps": 0},
            "referee": {"stage": "NORMAL_FIRST_HALF", "command": "STOP" if k < 5 else
                        "NORMAL_START", "blue": 0, "yellow": 0, "time_left_s": 300.0}}))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    rec = read_recording(path)
    assert len(rec.frames) == 10 and rec.field.length_m == pytest.approx(9.0)  # Division B
    r = rec.frames[3].robots[0]
    assert r.x_m == pytest.approx(0.3) and r.believed_rad == pytest.approx(-3.1)
    assert r.heading_error_rad == pytest.approx(2 * math.pi - 6.2, abs=1e-9)
    assert rec.frames[4].balls == () and len(rec.frames[5].balls) == 1
    assert [(e.kind, e.index, e.text) for e in rec.events] == [
        ("command", 0, "STOP"), ("command", 5, "NORMAL_START")]


@pytest.mark.parametrize("content, message", [
    (b"not a log", "not an SSL log file"),
    (b"SSL_LOG_FILE\x00\x00\x00\x01", "no vision detection frame"),
])
def test_unreadable_ssl_logs_are_one_line_errors(tmp_path, content, message):
    path = tmp_path / "bad.log"
    path.write_bytes(content)
    with pytest.raises(RecordingError, match=message) as info:
        read_recording(path)
    assert "\n" not in str(info.value)


def test_bad_jsonl_names_the_line(tmp_path):
    path = tmp_path / "bad.jsonl"
    path.write_text('{"frame": 0}\n', encoding="utf-8")
    with pytest.raises(RecordingError, match=r"bad.jsonl:1: not a match log line"):
        read_recording(path)
    with pytest.raises(FileNotFoundError):
        read_recording(tmp_path / "missing.log")


def test_no_events_without_a_referee_or_a_moving_ball():
    assert timeline_events([]) == []


def test_four_cameras_at_60_hz_make_about_60_frames_a_second(tmp_path):
    path = tmp_path / "cams.log"
    with LogWriter(path) as w:
        for k in range(60):                       # 1 s of four cameras, 2 ms apart
            for cam in range(4):
                t = k / FPS + cam * 0.002
                w.write(round(t * 1e9), 4, detection_bytes(
                    [("blue", cam, 1000.0 * cam, 0.0, 0.0, 1.0)], frame=k, t_s=t, camera=cam))
    rec = read_recording(path)
    assert len(rec.frames) == 60
    assert all(len(f.robots) == 4 for f in rec.frames[1:])   # every camera merged in
