"""``bench net``, the vision half: what ``vision serve`` adds to the pipeline's own time.

:func:`bench_vision_serve` renders a short scene with the simulator's overhead camera,
hands the frames from memory (no video decoding) to :class:`vision.serve.VisionServer`
as fast as possible (``t_capture`` = when a frame is handed over), sends to a receiver on
unicast 127.0.0.1 in a thread, and reports, in ms:

* ``latency_*`` — ``t_sent − t_capture`` of every detection packet (median, p99);
* ``pipeline_*`` — the time of ``VisionPipeline.process`` on the same frames;
* ``beyond_pipeline_*`` — the difference: handing the frame over, a geometry packet when
  due, the conversion to the league's messages (``t_sent`` is stamped right before
  serialising and sending; the tracker, ``tracked=True``, runs after the detection packet
  left); target ≤ 2 ms median;
* ``delivery_*`` — the receiver's arrival time − ``t_sent`` (loopback, this host's clock).

Wall-clock figures of this machine (shared cores): use them as a measurement, not a
guarantee. The first frame warms the pipeline up before the clock starts.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from collections.abc import Iterator

import numpy as np

from sim2d import Field
from sim2d.camera import BallView, CameraParams, FrameRenderer, RobotView
from sslproto.messages import SSL_WrapperPacket
from sslproto.udp import Address, UdpReceiver
from vision.serve import ServeConfig, SourceFrame, VisionServer, latency_summary

TARGET_BEYOND_PIPELINE_MS = 2.0
"""The issue's target: ≤ 2 ms median beyond the vision pipeline's own time."""


class _MemorySource:
    """Rendered frames handed over from memory (implements vision.serve.FrameSource)."""

    def __init__(self, frames: list[np.ndarray], fps: float) -> None:
        self._frames = frames
        self.name = "rendered frames"
        self.fps = fps
        self.size = (int(frames[0].shape[1]), int(frames[0].shape[0]))
        self.paced_by_wall_clock = False

    def frames(self) -> Iterator[SourceFrame]:
        for k, image in enumerate(self._frames):
            yield SourceFrame(k, k / self.fps, time.time(), image)

    def close(self) -> None:
        """Nothing to release."""


def _scene(frames: int, robots: int, seed: int) -> tuple[list[np.ndarray], CameraParams]:
    params = CameraParams()
    calib = params.calibration()
    renderer = FrameRenderer(calib, Field.lab(), imperfections=params.imperfections, seed=seed)
    rng = np.random.default_rng(seed)
    start = rng.uniform([-2.0, -1.1], [2.0, 1.1], size=(robots, 2))
    velocity = rng.uniform(-0.8, 0.8, size=(robots, 2))
    images = []
    for k in range(frames):
        t = k / 60.0
        views = [RobotView("blue" if i % 2 else "yellow", i // 2 % 16,
                           float(np.clip(start[i, 0] + velocity[i, 0] * t, -2.2, 2.2)),
                           float(np.clip(start[i, 1] + velocity[i, 1] * t, -1.3, 1.3)),
                           math.remainder(0.5 * i + 1.5 * t, 2 * math.pi))
                 for i in range(robots)]
        images.append(renderer.render(views, [BallView(0.2 + 0.5 * t, -0.1)], rng=rng))
    return images, params


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def bench_vision_serve(frames: int = 120, robots: int = 4, tracked: bool = True,
                       seed: int = 0) -> dict[str, object]:
    """Serve ``frames`` rendered frames with ``robots`` robots (lab camera, 780 × 580 px)
    and measure the latency (module docstring); returns a JSON-ready dict."""
    if frames < 2 or robots < 0:
        raise ValueError("frames must be >= 2 and robots >= 0")
    images, params = _scene(frames, robots, seed)
    calib = params.calibration()
    vport, tport = _free_port(), _free_port()
    arrivals: list[float] = []
    done = threading.Event()

    with UdpReceiver(Address("127.0.0.1", vport)) as rx:
        def receive() -> None:
            while True:
                d = rx.receive(0.5)
                if d is None:
                    if done.is_set():
                        return
                    continue
                packet = SSL_WrapperPacket.FromString(d.payload)
                if packet.HasField("detection"):
                    arrivals.append(d.receive_time_ns / 1e9 - packet.detection.t_sent)

        thread = threading.Thread(target=receive, name="bench-vision-receiver", daemon=True)
        thread.start()
        config = ServeConfig(vision_address=Address("127.0.0.1", vport), tracked=tracked,
                             tracker_address=Address("127.0.0.1", tport),
                             as_fast_as_possible=True)
        start = time.perf_counter()
        stats = VisionServer(_MemorySource(images, 60.0), calib, config,
                             field=Field.lab()).run()
        elapsed = time.perf_counter() - start
        done.set()
        thread.join(timeout=5.0)
    summary = latency_summary(stats.timings)
    out: dict[str, object] = {
        "what": "vision serve: t_sent - t_capture, lab camera 780x580, frames from memory, "
                "as fast as possible, unicast 127.0.0.1",
        "robots": robots, "tracked": tracked, **summary,
        "frames_per_s": round(stats.frames / elapsed, 1) if elapsed > 0 else None,
        "robots_per_frame": round(stats.robots_sent / max(1, stats.detection_packets), 2),
        "send_errors": stats.send_errors,
        "target_beyond_pipeline_median_ms": TARGET_BEYOND_PIPELINE_MS,
    }
    out["meets_target"] = bool(summary.get("beyond_pipeline_median_ms", math.inf)
                               <= TARGET_BEYOND_PIPELINE_MS)
    if arrivals:
        out["delivery_median_ms"] = round(1e3 * float(np.median(arrivals)), 3)
        out["delivery_p99_ms"] = round(1e3 * float(np.percentile(arrivals, 99)), 3)
        out["packets_received"] = len(arrivals)
    return out


__all__ = ["TARGET_BEYOND_PIPELINE_MS", "bench_vision_serve"]
