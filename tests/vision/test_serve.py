"""vision.serve: the server's packets, timestamps and pacing over unicast 127.0.0.1, with a
stub pipeline (the real one runs in tests/integration/test_vision_serve.py). Bounded: a
few frames, 2 s waits."""

from __future__ import annotations

import math
import socket

import numpy as np
import pytest

from sslproto.messages import SSL_WrapperPacket, TrackerWrapperPacket
from sslproto.udp import Address, UdpReceiver
from vision.calibration import CalibrationError, CameraCalibration
from vision.field import Field
from vision.io import MediaError
from vision.pattern import ID_TABLE
from vision.serve import (
    BallTrack,
    FrameTiming,
    ServeConfig,
    SourceFrame,
    VisionServer,
    latency_summary,
    open_source,
)
from vision.types import BallDetection, FrameDetections, RobotDetection

WAIT_S = 2.0
CAMERA = CameraCalibration.looking_down(64, 48, 50.0, (0.0, 0.0, 4.0))


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class ListSource:
    """Frames from a list at 50 fps, read at the times of a fake clock."""

    def __init__(self, n, clock, paced=True):
        self.name, self.fps, self.size = "list", 50.0, (64, 48)
        self.paced_by_wall_clock = paced
        self.n, self.clock, self.closed = n, clock, False

    def frames(self):
        for k in range(self.n):
            yield SourceFrame(k, k / self.fps, self.clock(), np.zeros((48, 64, 3), np.uint8))

    def close(self):
        self.closed = True


class StubPipeline:
    """Robot blue 7 moving at 1 m/s along x, a ball at rest; the frame index sets x."""

    field = Field.lab()
    profile = "given"          # no colour calibration to run

    def process(self, frame_bgr, frame_index=0, t_s=0.0):
        x = 0.02 * frame_index
        robot = RobotDetection("blue", 7, 10.0 + frame_index, 20.0, ID_TABLE[7], 0.95, x, 0.5,
                               0.25)
        ball = BallDetection(30.0, 31.0, 12.0, 0.9, -1.0, 0.75)
        return FrameDetections(frame_index, t_s, (robot,), (ball,), ())


class FakeClock:
    def __init__(self, t=1700000000.0):
        self.t = t
        self.sleeps = []

    def __call__(self):
        self.t += 0.001          # every reading advances 1 ms (work takes time)
        return self.t

    def sleep(self, s):
        self.sleeps.append(s)
        self.t += s


def _receive_all(rx, n):
    got = []
    for _ in range(n):
        d = rx.receive(WAIT_S)
        if d is None:
            break
        got.append(d.payload)
    return got


def test_server_sends_geometry_then_detections_with_timestamps_and_tracks():
    vport, tport = free_udp_port(), free_udp_port()
    clock = FakeClock()
    source = ListSource(5, clock)
    cfg = ServeConfig(camera_id=3, vision_address=Address("127.0.0.1", vport), tracked=True,
                      tracker_address=Address("127.0.0.1", tport))
    with UdpReceiver(Address("127.0.0.1", vport)) as vrx, \
            UdpReceiver(Address("127.0.0.1", tport)) as trx:
        server = VisionServer(source, CAMERA, cfg, pipeline=StubPipeline(), field=Field.lab(),
                              clock=clock, sleep=clock.sleep, tracker_uuid="test-uuid")
        stats = server.run()
        vision = [SSL_WrapperPacket.FromString(p) for p in _receive_all(vrx, 6)]
        tracked = [TrackerWrapperPacket.FromString(p) for p in _receive_all(trx, 5)]
    assert source.closed
    assert (stats.frames, stats.detection_packets, stats.geometry_packets,
            stats.tracker_packets, stats.send_errors) == (5, 5, 1, 5, 0)
    assert vision[0].HasField("geometry") and not vision[0].HasField("detection")
    assert vision[0].geometry.field.field_length == 5000
    assert vision[0].geometry.calib[0].camera_id == 3
    dets = [p.detection for p in vision[1:]]
    assert [d.frame_number for d in dets] == [0, 1, 2, 3, 4]
    assert all(d.camera_id == 3 for d in dets)
    # Paced: t_capture = the first frame's read time + the frame's time on the source clock.
    t0 = dets[0].t_capture
    for k, d in enumerate(dets):
        assert d.t_capture == pytest.approx(t0 + k / 50.0, abs=1e-6)
        assert d.t_capture_camera == pytest.approx(k / 50.0)
        assert d.t_sent > d.t_capture
        assert d.robots_blue[0].x == pytest.approx(20.0 * k)        # 0.02 m per frame, mm
        assert d.balls[0].x == pytest.approx(-1000.0)
    assert len(clock.sleeps) == 4 and all(0.0 < s < 0.02 for s in clock.sleeps)
    assert [t.tracked_frame.frame_number for t in tracked] == [0, 1, 2, 3, 4]
    last = tracked[-1].tracked_frame
    assert tracked[-1].uuid == "test-uuid"
    assert last.timestamp == pytest.approx(dets[-1].t_capture)
    assert last.robots[0].pos.x == pytest.approx(0.08, abs=0.005)      # m
    assert last.robots[0].vel.x == pytest.approx(1.0, abs=0.2)         # m/s
    assert last.balls[0].pos.x == pytest.approx(-1.0)


def test_as_fast_as_possible_stamps_the_read_time_and_never_sleeps():
    port = free_udp_port()
    clock = FakeClock()
    source = ListSource(4, clock, paced=False)
    cfg = ServeConfig(vision_address=Address("127.0.0.1", port), max_frames=3)
    with UdpReceiver(Address("127.0.0.1", port)) as rx:
        stats = VisionServer(source, CAMERA, cfg, pipeline=StubPipeline(), clock=clock,
                             sleep=clock.sleep).run()
        packets = [SSL_WrapperPacket.FromString(p) for p in _receive_all(rx, 4)]
    assert stats.frames == 3 and clock.sleeps == []
    times = [p.detection.t_capture for p in packets if p.HasField("detection")]
    assert len(times) == 3 and bool(np.all(np.diff(times) > 0.0))
    assert [t.frame_number for t in stats.timings] == [0, 1, 2]
    assert all(t.latency_s > 0.0 and t.beyond_pipeline_s < t.latency_s for t in stats.timings)


def test_frames_of_another_size_than_the_calibration_are_refused():
    other = CameraCalibration.looking_down(80, 60, 50.0, (0.0, 0.0, 4.0))
    with pytest.raises(CalibrationError, match="64×48 px differ from the calibration's 80×60"):
        VisionServer(ListSource(1, FakeClock()), other, pipeline=StubPipeline())


def test_open_source_names_a_missing_video(tmp_path):
    with pytest.raises(MediaError, match="no such file"):
        open_source(str(tmp_path / "missing.avi"))


def test_ball_track_fits_the_velocity_and_fades_when_unseen():
    track = BallTrack(window=5, gate_m=0.05, timeout_s=0.5)
    state = None
    for k in range(8):
        t = k / 60.0
        state = track.update(t, [BallDetection(0, 0, 10, 0.9, 0.5 + 2.0 * t, -0.1)])
    assert state is not None
    assert (state.vx_mps, state.vy_mps) == (pytest.approx(2.0, abs=1e-9),
                                            pytest.approx(0.0, abs=1e-9))
    assert state.visibility == 1.0
    unseen = track.update(7 / 60.0 + 0.25, [])
    assert unseen.visibility == pytest.approx(0.5)
    assert unseen.x_m == pytest.approx(0.5 + 2.0 * (7 / 60.0 + 0.25))   # coasts on
    assert track.update(7 / 60.0 + 0.6, []) is None


def test_latency_summary_in_ms():
    timings = [FrameTiming(k, 10.0, 10.0 + 0.004 + 0.001 * (k % 2), 0.003) for k in range(10)]
    s = latency_summary(timings)
    assert s["frames"] == 10
    assert s["latency_median_ms"] == pytest.approx(4.5)
    assert s["pipeline_median_ms"] == pytest.approx(3.0)
    assert s["beyond_pipeline_median_ms"] == pytest.approx(1.5)
    assert math.isclose(s["beyond_pipeline_p99_ms"], 2.0, abs_tol=1e-6)
