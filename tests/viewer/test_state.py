"""The frame model: wire packets → drawn frames (mm → m, cameras merged, referee and
believed headings folded in, bad bytes counted)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sslproto.messages import GameEvent
from tests.viewer.helpers import detection_bytes, estimates_bytes, geometry_bytes, referee_bytes
from viewer.state import ESTIMATES_TYPE, REFEREE_TYPE, VISION_TYPE, LiveState


def test_geometry_becomes_the_field_in_metres():
    state = LiveState()
    assert state.packet(VISION_TYPE, geometry_bytes()) is None
    f = state.field
    assert (f.length_m, f.width_m, f.goal_width_m) == pytest.approx((9.0, 6.0, 1.0))
    assert (f.defense_depth_m, f.defense_width_m) == pytest.approx((1.0, 2.0))
    names = {ln.name for ln in f.lines}
    assert {"TopTouchLine", "LeftGoalLine", "HalfwayLine"} <= names
    assert [a.name for a in f.arcs] == ["CenterCircle"]
    assert f.arcs[0].radius_m == pytest.approx(0.5)
    doc = f.to_json()
    assert len(doc["lines"]) == len(f.lines) and doc["length_m"] == pytest.approx(9.0)


def test_a_detection_is_a_frame_with_the_referee_and_the_beliefs():
    state = LiveState()
    state.packet(REFEREE_TYPE, referee_bytes("NORMAL_START", counter=3, blue=1,
                                             next_command="STOP",
                                             events=[GameEvent.Type.Value("GOAL")]))
    state.packet(ESTIMATES_TYPE, estimates_bytes([("blue", 2, 0.5, 0.5 + math.radians(3)),
                                                  ("yellow", 0, 3.1, -3.1)], t_s=10.0))
    frame = state.packet(VISION_TYPE, detection_bytes(
        [("blue", 2, 1234.5, -500.0, 0.51, 0.9), ("yellow", 0, -3000.0, 10.0, 3.0, 0.8)],
        ball=(100.0, -200.0), frame=7, t_s=10.0))
    assert frame is not None and frame.frame_number == 7 and frame.t_s == 10.0
    blue, yellow = frame.robots
    assert (blue.team, blue.robot_id, blue.x_m, blue.y_m) == ("blue", 2, 1.2345, -0.5)
    assert blue.theta_rad == pytest.approx(0.51)
    assert blue.believed_rad == pytest.approx(0.5 + math.radians(3))
    assert blue.heading_error_rad == pytest.approx(math.radians(3))  # against the truth
    # across ±π the error wraps: 3.1 → −3.1 is +0.083 rad, not −6.2
    assert yellow.heading_error_rad == pytest.approx(2 * math.pi - 6.2, abs=1e-9)
    assert (frame.balls[0].x_m, frame.balls[0].y_m) == pytest.approx((0.1, -0.2))
    ref = frame.referee
    assert (ref.command, ref.stage, ref.next_command, ref.blue.score) == (
        "NORMAL_START", "NORMAL_FIRST_HALF", "STOP", 1)
    assert ref.stage_time_left_s == pytest.approx(300.0) and ref.events == ("GOAL",)
    doc = frame.to_json()
    assert doc["robots"][0]["est"] == pytest.approx(0.5524, abs=1e-4)
    assert doc["robots"][0]["err"] == pytest.approx(math.radians(3), abs=1e-5)


def test_two_cameras_merge_and_a_silent_camera_expires():
    state = LiveState(camera_timeout_s=0.5)
    state.packet(VISION_TYPE, detection_bytes([("blue", 0, 1000.0, 0.0, 0.0, 0.5)],
                                              t_s=1.0, camera=0))
    frame = state.packet(VISION_TYPE, detection_bytes(
        [("blue", 0, 1010.0, 0.0, 0.0, 0.9), ("blue", 1, -1000.0, 0.0, 0.0, 0.9)],
        t_s=1.01, camera=1))
    assert [(r.robot_id, r.x_m) for r in frame.robots] == [(0, 1.01), (1, -1.0)]
    # camera 1 falls silent; 0.6 s later only camera 0's robot remains
    frame = state.packet(VISION_TYPE, detection_bytes([("blue", 0, 1000.0, 0.0, 0.0, 0.5)],
                                                      t_s=1.61, camera=0))
    assert [(r.robot_id, r.x_m) for r in frame.robots] == [(0, 1.0)]


def test_old_beliefs_are_not_drawn():
    state = LiveState(camera_timeout_s=0.5)
    state.packet(ESTIMATES_TYPE, estimates_bytes([("blue", 0, 0.0, 0.1)], t_s=1.0))
    near = state.packet(VISION_TYPE, detection_bytes([("blue", 0, 0, 0, 0, 1)], t_s=1.2))
    far = state.packet(VISION_TYPE, detection_bytes([("blue", 0, 0, 0, 0, 1)], t_s=1.6))
    assert near.robots[0].believed_rad == pytest.approx(0.1)
    assert far.robots[0].believed_rad is None and far.robots[0].heading_error_rad is None


def test_bytes_that_do_not_parse_are_counted_not_raised():
    state = LiveState()
    for kind in (VISION_TYPE, REFEREE_TYPE, ESTIMATES_TYPE):
        assert state.packet(kind, b"\xff\xff\xff garbage") is None
    assert state.decode_errors == 3
    assert state.packet(99, b"anything") is None and state.decode_errors == 3


def test_random_bytes_never_raise():
    """Whatever arrives on the wire, the state stays usable (seeded garbage, and valid
    packets cut short at every length)."""
    rng = np.random.default_rng(15)
    state = LiveState()
    good = detection_bytes([("blue", 1, 10.0, 20.0, 0.5, 1.0)], frame=3, t_s=1.0)
    for _ in range(300):
        blob = rng.integers(0, 256, int(rng.integers(0, 80)), dtype=np.uint8).tobytes()
        state.packet(int(rng.choice([VISION_TYPE, REFEREE_TYPE, ESTIMATES_TYPE])), blob)
    for cut in range(len(good)):
        state.packet(VISION_TYPE, good[:cut])
    frame = state.packet(VISION_TYPE, good)
    assert frame is not None and frame.robots[-1].x_m == pytest.approx(0.01)
    assert state.decode_errors > 0
