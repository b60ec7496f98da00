"""Our vision as an SSL-Vision replacement: frames in, the league's packets out over UDP.

    source ─ frames ─→ VisionPipeline.process ─→ SSL_WrapperPacket (detection) ─→ vision
                                   └─→ RobotTracker + BallTrack ─→ TrackerWrapperPacket ─→ tracker
    calibration + field ─→ SSL_WrapperPacket (geometry), at start and every 3 s ─→ vision

A source is a video file (:class:`VideoSource`: played at its frame rate, or as fast as
possible) or a camera (:class:`CameraSource`: an OpenCV capture index).

Timestamps (``SSL_DetectionFrame``, unix time in seconds, as SSL-Vision's):

* ``t_capture`` — when the frame was captured, on this host's wall clock:

  - a video played at its frame rate: the video's time line is laid onto the wall clock
    at the first frame, ``t_capture = t_wall(first frame read) + (t_video − t_video(first))``,
    and each frame is processed no earlier than that moment (the video stands in for a
    camera delivering it then). A frame that is decoded only after that moment (a
    decoder slower than the frame rate) is captured when it is decoded, and the time line
    moves on from there (:attr:`ServeStats.late_frames` counts them): playback slows
    down instead of building up lag;
  - a video played as fast as possible: the wall time right after the frame was decoded;
  - a camera: the wall time right after OpenCV's ``read`` returned it (exposure and
    transfer happened before and are not counted).

* ``t_capture_camera`` — the frame's time on its source's own clock (the video's
  timestamp ``frame_index / fps``; a camera's ``CAP_PROP_POS_MSEC`` when it reports one).
* ``t_sent`` — the wall time when the detection packet is built and sent, after the
  pipeline; ``t_sent − t_capture`` is the latency a receiver can see
  (:func:`bench_vision_serve` splits it into the pipeline's time and the rest).

Warm-up: the first frame goes through the pipeline once before it is stamped (without a
colour profile the pipeline calibrates its colours on it; first calls cost more): these
one-time hundreds of ms delay no served frame.

Geometry goes in its own wrapper packet (field from the calibration's ``field`` key or the
given field, and this camera's calibration, :mod:`vision.wire`) before the first frame and
every ``geometry_period_s`` (3 s) of wall time. With ``tracked``, every frame's tracker
output follows on the tracker address (``TrackedFrame.timestamp`` = ``t_capture``).

Multicast leaves through ``interface`` (default 127.0.0.1) with ``ttl`` (default 0): by
default nothing leaves this host. A send that fails (no route, buffer full) is counted in
:attr:`ServeStats.send_errors` and the frame is dropped, never fatal.
"""

from __future__ import annotations

import math
import time
import uuid as uuid_module
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Protocol

import cv2
import numpy as np

from sslproto.defaults import TRACKER, VISION
from sslproto.logfile import LogWriter
from sslproto.messages import Message
from sslproto.udp import LOOPBACK_INTERFACE, Address, UdpSender
from vision.calibration import CalibrationError, CameraCalibration
from vision.errors import one_line
from vision.field import Field
from vision.io import DEFAULT_FPS, MediaError, VideoReader
from vision.pipeline import VisionPipeline
from vision.tracker import RobotTracker
from vision.types import BallDetection, FrameDetections
from vision.wire import (
    TrackedBallState,
    detection_frame,
    detection_packet,
    geometry_packet,
    tracked_frame,
    tracker_packet,
)

GEOMETRY_PERIOD_S = 3.0
"""Wall time between geometry packets, s (what SSL-Vision teams expect: every few s)."""
SOURCE_NAME = "smallsize vision"
"""``TrackerWrapperPacket.source_name`` of our tracker."""


# ------------------------------------------------------------------ configuration


@dataclass(frozen=True, slots=True)
class ServeConfig:
    """How :class:`VisionServer` publishes.

    Attributes:
        camera_id: the id our packets carry (``SSL_DetectionFrame.camera_id``).
        vision_address: where detection and geometry packets go (multicast or unicast).
        tracked: also publish the tracker's ``TrackerWrapperPacket``\\ s.
        tracker_address: where those go.
        as_fast_as_possible: a video is processed as fast as it decodes instead of at
            its frame rate (a camera always runs at its own rate).
        max_frames: stop after this many frames (None: the whole source).
        interface: IPv4 address of the interface multicast leaves through.
        ttl: multicast time-to-live (0: this host only; 1: the local network).
        geometry_period_s: wall time between geometry packets, s.
        robot_height_m: height of the marker plane above the floor, m.
        source_name: the tracker's ``source_name``.
        warm_up: run the first frame through the pipeline once before the clock starts
            (its result is not sent; see the module docstring).
    """

    camera_id: int = 0
    vision_address: Address = VISION
    tracked: bool = False
    tracker_address: Address = TRACKER
    as_fast_as_possible: bool = False
    max_frames: int | None = None
    interface: str = LOOPBACK_INTERFACE
    ttl: int = 0
    geometry_period_s: float = GEOMETRY_PERIOD_S
    robot_height_m: float = 0.14
    source_name: str = SOURCE_NAME
    warm_up: bool = True

    def __post_init__(self) -> None:
        if not 0 <= self.camera_id <= 0xFFFFFFFF:
            raise ValueError(f"camera_id: must be a non-negative integer, got {self.camera_id}")
        if self.max_frames is not None and self.max_frames < 1:
            raise ValueError(f"max_frames: must be >= 1, got {self.max_frames}")
        if not 0 <= self.ttl <= 255:
            raise ValueError(f"ttl: must be in 0 .. 255, got {self.ttl}")
        if not (math.isfinite(self.geometry_period_s) and self.geometry_period_s > 0.0):
            raise ValueError(f"geometry_period_s: must be > 0, got {self.geometry_period_s}")


# ---------------------------------------------------------------------- sources


@dataclass(frozen=True, slots=True)
class SourceFrame:
    """One frame of a source.

    Attributes:
        index: the frame's index on its source (keeps counting through frames left out).
        t_source_s: its time on the source's own clock, s (None when the source has none).
        t_read_wall_s: wall time (unix) right after it was decoded or read, s.
        image: BGR uint8, H × W × 3.
    """

    index: int
    t_source_s: float | None
    t_read_wall_s: float
    image: np.ndarray


class FrameSource(Protocol):
    """Frames to serve: a video file or a camera."""

    name: str
    fps: float
    size: tuple[int, int]
    paced_by_wall_clock: bool
    """True when frames should be processed at ``t_source`` laid onto the wall clock
    (a video played at its rate); False when they come at their own pace (a camera)."""

    def frames(self) -> Iterator[SourceFrame]:
        """The frames, in order."""
        ...

    def close(self) -> None:
        """Release the source."""
        ...


class VideoSource:
    """A video file through :class:`vision.io.VideoReader` (its checks and counts).

    Args:
        path: the video.
        as_fast_as_possible: do not pace to the frame rate.
        clock: wall clock, s (unix time).
    """

    def __init__(self, path: str | Path, as_fast_as_possible: bool = False,
                 clock: Callable[[], float] = time.time) -> None:
        self.reader = VideoReader(path)
        self.name = str(path)
        self.fps = self.reader.fps
        self.size = self.reader.size
        self.paced_by_wall_clock = not as_fast_as_possible
        self._clock = clock

    def frames(self) -> Iterator[SourceFrame]:
        for index, t_s, image in self.reader:
            yield SourceFrame(index, float(t_s), self._clock(), image)

    def close(self) -> None:
        """Nothing held between iterations (the reader reopens the file)."""


class CameraSource:
    """An OpenCV capture device (``cv2.VideoCapture(index)``).

    Raises:
        vision.io.MediaError: the device cannot be opened or gives no frame.
    """

    def __init__(self, index: int, clock: Callable[[], float] = time.time,
                 max_consecutive_failures: int = 30) -> None:
        self.name = f"camera {index}"
        self._clock = clock
        self._failures = int(max_consecutive_failures)
        try:
            cap = cv2.VideoCapture(int(index))
        except cv2.error as exc:
            raise MediaError(f"camera {index}: cannot open ({one_line(exc.err)})") from None
        if not cap.isOpened():
            cap.release()
            raise MediaError(f"camera {index}: cannot open (no such device, or in use)")
        self._cap = cap
        ok, first = cap.read()
        if not ok or first is None or first.ndim != 3 or first.dtype != np.uint8:
            cap.release()
            raise MediaError(f"camera {index}: gives no 8-bit colour frame")
        self._first: np.ndarray | None = first
        fps = cap.get(cv2.CAP_PROP_FPS)
        self.fps = float(fps) if math.isfinite(fps) and 0.0 < fps <= 1e4 else DEFAULT_FPS
        self.size = (int(first.shape[1]), int(first.shape[0]))
        self.paced_by_wall_clock = False

    def _position_s(self) -> float | None:
        ms = self._cap.get(cv2.CAP_PROP_POS_MSEC)
        return float(ms) / 1000.0 if math.isfinite(ms) and ms > 0.0 else None

    def frames(self) -> Iterator[SourceFrame]:
        index = 0
        if self._first is not None:
            image, self._first = self._first, None
            yield SourceFrame(index, self._position_s(), self._clock(), image)
            index += 1
        failures = 0
        while failures <= self._failures:
            ok, image = self._cap.read()
            t_read = self._clock()
            if not ok or image is None:
                failures += 1
                continue
            failures = 0
            yield SourceFrame(index, self._position_s(), t_read, image)
            index += 1

    def close(self) -> None:
        """Release the device."""
        self._cap.release()


def open_source(text: str, as_fast_as_possible: bool = False,
                clock: Callable[[], float] = time.time) -> FrameSource:
    """A camera for an integer (``"0"``), else a video file.

    Raises:
        vision.io.MediaError: a missing or undecodable video, a camera that cannot open.
    """
    stripped = str(text).strip()
    if stripped.isdigit():
        return CameraSource(int(stripped), clock=clock)
    return VideoSource(stripped, as_fast_as_possible, clock=clock)


# ------------------------------------------------------------------- ball track


class BallTrack:
    """The ball for the tracked frames: one ball, velocity from a line fit.

    Each frame takes the located ball detection nearest the last ball (the most ball-like
    first, as the pipeline lists them), and fits ``p(t) = p̄ + v·(t − t̄)`` by least squares
    through the last ``window`` positions; a detection farther than ``gate_m`` from the
    fit's prediction restarts the fit. Unseen, the ball's ``visibility`` falls linearly to
    0 at ``timeout_s``, when it is dropped.
    """

    def __init__(self, window: int = 5, gate_m: float = 0.05, timeout_s: float = 0.5) -> None:
        self.window = int(window)
        self.gate_m = float(gate_m)
        self.timeout_s = float(timeout_s)
        self._samples: deque[tuple[float, float, float]] = deque(maxlen=self.window)

    def _fit(self) -> tuple[float, float, float, float, float]:
        t = np.array([s[0] for s in self._samples])
        xy = np.array([(s[1], s[2]) for s in self._samples])
        tm = float(t.mean())
        pm = xy.mean(axis=0)
        stt = float(((t - tm) ** 2).sum())
        if stt <= 0.0:
            return tm, float(pm[0]), float(pm[1]), 0.0, 0.0
        v = ((t - tm)[:, None] * (xy - pm)).sum(axis=0) / stt
        return tm, float(pm[0]), float(pm[1]), float(v[0]), float(v[1])

    def update(self, t_s: float, balls: Sequence[BallDetection]) -> TrackedBallState | None:
        """The ball after a frame at ``t_s`` with these detections (None: no ball)."""
        located = [(b.x_m, b.y_m) for b in balls if b.x_m is not None and b.y_m is not None]
        samples = self._samples
        if located:
            if samples:
                lx, ly = samples[-1][1], samples[-1][2]
                x, y = min(located, key=lambda p: math.hypot(p[0] - lx, p[1] - ly))
            else:
                x, y = located[0]
            if len(samples) >= 2:
                tm, xm, ym, vx, vy = self._fit()
                if math.hypot(x - (xm + vx * (t_s - tm)), y - (ym + vy * (t_s - tm))) \
                        > self.gate_m:
                    last = samples[-1]
                    samples.clear()
                    samples.append(last)
            samples.append((float(t_s), float(x), float(y)))
        if not samples:
            return None
        age_s = t_s - samples[-1][0]
        if age_s > self.timeout_s:
            samples.clear()
            return None
        tm, xm, ym, vx, vy = self._fit()
        if len(samples) < 2:
            vx = vy = 0.0
        t_last = samples[-1][0]
        x, y = xm + vx * (t_last - tm), ym + vy * (t_last - tm)
        return TrackedBallState(x + vx * age_s, y + vy * age_s, vx, vy,
                                max(0.0, 1.0 - age_s / self.timeout_s))


# ------------------------------------------------------------------------ serve


@dataclass(frozen=True, slots=True)
class FrameTiming:
    """Times of one served frame (unix time and durations, s).

    Attributes:
        frame_number: the frame's number in its packet.
        t_capture_s, t_sent_s: the packet's timestamps.
        pipeline_s: time spent in :meth:`vision.pipeline.VisionPipeline.process`.
    """

    frame_number: int
    t_capture_s: float
    t_sent_s: float
    pipeline_s: float

    @property
    def latency_s(self) -> float:
        """``t_sent − t_capture``, s."""
        return self.t_sent_s - self.t_capture_s

    @property
    def beyond_pipeline_s(self) -> float:
        """The latency the pipeline does not account for, s."""
        return self.latency_s - self.pipeline_s


@dataclass
class ServeStats:
    """What a run of :class:`VisionServer` did (filled as it runs)."""

    frames: int = 0
    late_frames: int = 0
    detection_packets: int = 0
    geometry_packets: int = 0
    tracker_packets: int = 0
    send_errors: int = 0
    robots_sent: int = 0
    balls_sent: int = 0
    timings: list[FrameTiming] = field(default_factory=list)


class _Outlet:
    """One destination: a sender, and the recorder every sent packet goes to."""

    def __init__(self, sender: UdpSender, recorder: LogWriter | None, stats: ServeStats,
                 clock_ns: Callable[[], int]) -> None:
        self.sender = sender
        self.recorder = recorder
        self.stats = stats
        self.clock_ns = clock_ns

    def send(self, message: Message) -> bool:
        payload = message.SerializeToString()
        try:
            self.sender.send(payload)
        except OSError:
            self.stats.send_errors += 1
            return False
        if self.recorder is not None:
            self.recorder.write_message(self.clock_ns(), message)
        return True


class VisionServer:
    """Serves one source's frames as the league's packets (module docstring).

    Args:
        source: the frames (:func:`open_source`).
        calibration: the camera's calibration (its image size must be the source's).
        config: addresses, pacing, limits.
        pipeline: the detection pipeline (default: one on ``calibration``).
        field: the field of the geometry packet when the calibration names none
            (default: :data:`vision.detect.DEFAULT_FIELD` through the pipeline).
        recorder: an SSL log file every sent packet is written to, or None.
        clock: wall clock, s (unix time); ``sleep`` waits, s.
        tracker_uuid: the tracker's ``uuid`` (default: a new random UUID per server).

    Raises:
        vision.calibration.CalibrationError: the source's frames are of another size.
    """

    def __init__(self, source: FrameSource, calibration: CameraCalibration,
                 config: ServeConfig | None = None, *, pipeline: VisionPipeline | None = None,
                 field: Field | None = None, recorder: LogWriter | None = None,
                 clock: Callable[[], float] = time.time,
                 sleep: Callable[[float], None] = time.sleep,
                 tracker_uuid: str | None = None) -> None:
        self.config = config = config if config is not None else ServeConfig()
        if tuple(source.size) != calibration.size:
            raise CalibrationError(f"{source.name}: frames of {source.size[0]}×{source.size[1]}"
                                   f" px differ from the calibration's "
                                   f"{calibration.image_width}×{calibration.image_height}")
        self.source = source
        self.calibration = calibration
        self.pipeline = pipeline if pipeline is not None else VisionPipeline(
            calibration, robot_height_m=config.robot_height_m,
            **({} if field is None else {"field": field}))
        self.field = calibration.field or field or self.pipeline.field
        assert self.field is not None
        self.recorder = recorder
        self.clock = clock
        self.sleep = sleep
        self.stats = ServeStats()
        self.tracker_uuid = tracker_uuid or str(uuid_module.uuid4())
        self.tracker = (RobotTracker(frame_period_s=1.0 / source.fps)
                        if config.tracked else None)
        self.ball_track = BallTrack() if config.tracked else None
        self._geometry = geometry_packet(self.field, [(config.camera_id, calibration)])
        self._next_geometry_s = -math.inf
        self._senders: list[UdpSender] = []

    def _outlet(self, address: Address) -> _Outlet:
        sender = UdpSender(address, interface=self.config.interface, ttl=self.config.ttl)
        self._senders.append(sender)
        return _Outlet(sender, self.recorder, self.stats,
                       lambda: round(self.clock() * 1e9))

    def run(self) -> ServeStats:
        """Serve until the source ends or ``max_frames``; returns the stats (also when
        interrupted: :attr:`stats` holds what was done). The sockets are closed at the end."""
        cfg = self.config
        try:
            vision = self._outlet(cfg.vision_address)
            tracker = self._outlet(cfg.tracker_address) if cfg.tracked else None
            self._send_geometry(vision, force=True)
            origin: tuple[float, float] | None = None  # (wall, source) of the first frame
            for frame in self.source.frames():
                if cfg.max_frames is not None and self.stats.frames >= cfg.max_frames:
                    break
                if origin is None and cfg.warm_up:
                    # One pass over the first frame before the clock starts: the colour
                    # calibration (without a profile) and first-call costs take far longer
                    # than a frame period and would otherwise delay the first frames.
                    self.pipeline.process(frame.image, frame_index=frame.index,
                                          t_s=frame.t_source_s or 0.0)
                    frame = replace(frame, t_read_wall_s=self.clock())
                if self.source.paced_by_wall_clock and frame.t_source_s is not None:
                    if origin is None:
                        origin = (frame.t_read_wall_s, frame.t_source_s)
                    t_capture = origin[0] + (frame.t_source_s - origin[1])
                    if frame.t_read_wall_s > t_capture:
                        # Decoded after its time: it is captured when it is there, and the
                        # time line moves on from here (playback slows, no lag builds up).
                        self.stats.late_frames += 1
                        origin = (origin[0] + frame.t_read_wall_s - t_capture, origin[1])
                        t_capture = frame.t_read_wall_s
                    wait_s = t_capture - self.clock()
                    if wait_s > 0.0:
                        self.sleep(wait_s)
                else:
                    origin = origin or (frame.t_read_wall_s, 0.0)
                    t_capture = frame.t_read_wall_s
                self._serve_frame(frame, t_capture, vision, tracker)
        finally:
            for sender in self._senders:
                sender.close()
            self._senders.clear()
            self.source.close()
        return self.stats

    def _send_geometry(self, vision: _Outlet, force: bool = False) -> None:
        now = self.clock()
        if force or now >= self._next_geometry_s:
            if vision.send(self._geometry):
                self.stats.geometry_packets += 1
            self._next_geometry_s = now + self.config.geometry_period_s

    def _serve_frame(self, frame: SourceFrame, t_capture_s: float, vision: _Outlet,
                     tracker: _Outlet | None) -> None:
        cfg = self.config
        t_source = frame.t_source_s if frame.t_source_s is not None else t_capture_s
        start = time.perf_counter()
        detections = self.pipeline.process(frame.image, frame_index=frame.index,
                                           t_s=t_source)
        pipeline_s = time.perf_counter() - start
        self.stats.frames += 1
        self._send_geometry(vision)
        packet = detection_packet(detection_frame(
            detections, camera_id=cfg.camera_id, frame_number=frame.index,
            t_capture_s=t_capture_s, t_sent_s=0.0, robot_height_m=cfg.robot_height_m,
            t_capture_camera_s=frame.t_source_s))
        message = packet.detection
        # Stamped last, right before serialising and sending: the conversion counts.
        t_sent = message.t_sent = self.clock()
        if vision.send(packet):
            self.stats.detection_packets += 1
            self.stats.robots_sent += len(message.robots_blue) + len(message.robots_yellow)
            self.stats.balls_sent += len(message.balls)
            self.stats.timings.append(FrameTiming(frame.index, t_capture_s, t_sent,
                                                  pipeline_s))
        if tracker is not None:
            self._send_tracked(detections, frame.index, t_capture_s, tracker)

    def _send_tracked(self, detections: FrameDetections, frame_number: int,
                      t_capture_s: float, tracker: _Outlet) -> None:
        assert self.tracker is not None and self.ball_track is not None
        robots = self.tracker.update(detections)
        ball = self.ball_track.update(detections.t_s, detections.balls)
        frame = tracked_frame(robots, ball, frame_number=frame_number, timestamp_s=t_capture_s)
        packet = tracker_packet(frame, uuid=self.tracker_uuid,
                                source_name=self.config.source_name)
        if tracker.send(packet):
            self.stats.tracker_packets += 1


# ------------------------------------------------------------------------ bench


def _percentile_ms(values_s: Sequence[float], q: float) -> float:
    return float(np.percentile(np.asarray(values_s, dtype=np.float64), q)) * 1000.0


def latency_summary(timings: Sequence[FrameTiming]) -> dict[str, float | int]:
    """Median and p99 of ``t_sent − t_capture``, of the pipeline's time and of the rest
    (``beyond_pipeline``), ms, over ``timings``."""
    if not timings:
        return {"frames": 0}
    latency = [t.latency_s for t in timings]
    pipeline = [t.pipeline_s for t in timings]
    beyond = [t.beyond_pipeline_s for t in timings]
    return {
        "frames": len(timings),
        "latency_median_ms": round(_percentile_ms(latency, 50), 3),
        "latency_p99_ms": round(_percentile_ms(latency, 99), 3),
        "pipeline_median_ms": round(_percentile_ms(pipeline, 50), 3),
        "pipeline_p99_ms": round(_percentile_ms(pipeline, 99), 3),
        "beyond_pipeline_median_ms": round(_percentile_ms(beyond, 50), 3),
        "beyond_pipeline_p99_ms": round(_percentile_ms(beyond, 99), 3),
    }


__all__ = [
    "GEOMETRY_PERIOD_S",
    "SOURCE_NAME",
    "BallTrack",
    "CameraSource",
    "FrameSource",
    "FrameTiming",
    "ServeConfig",
    "ServeStats",
    "SourceFrame",
    "VideoSource",
    "VisionServer",
    "latency_summary",
    "open_source",
]
