"""A video tracked: every frame through the detection pipeline and the robot tracker.

    video ─ VideoReader ─→ VisionPipeline.process ─→ RobotTracker.update ─→ TrackedFrame

:func:`track_video` opens the video, checks it against its calibration and
returns a :class:`VideoTracking`. Iterating that yields one
:class:`TrackedFrame` per decoded frame, computed as it is asked for, so a long
video is never held in memory; afterwards :attr:`VideoTracking.frames`,
:attr:`VideoTracking.counts` (:class:`vision.io.MediaCounts`: frames skipped and
suspect, and why) and :attr:`VideoTracking.bad_share` tell how much of it was
used. Both ``smallsize vision track`` (every robot to a pose CSV) and
``smallsize measure`` (one robot's measured poses) are this loop.

A video with more than :data:`MAX_BAD_SHARE` of its frames skipped or suspect
is not to be trusted for measurement (:meth:`VideoTracking.check_media` raises
then): its poses are written, but the command exits non-zero.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vision.calibration import CalibrationError, CameraCalibration
from vision.colors import ColorProfile
from vision.errors import MissingInputError
from vision.field import Field
from vision.io import MediaCounts, MediaError, PoseRow, VideoReader
from vision.tracker import RobotTracker
from vision.types import FrameDetections, Rejection, TrackedRobot

if TYPE_CHECKING:
    from vision.pipeline import VisionPipeline

FrameHook = Callable[[np.ndarray, FrameDetections, tuple[Rejection, ...]], None]
"""What :func:`track_video` may call with each frame: the image (BGR), its detections and
the pipeline's rejections."""

MAX_BAD_SHARE = 0.01
"""Largest share of a video's frames that may be skipped or suspect (1 %) before the video
counts as corrupted (:meth:`VideoTracking.check_media`)."""


@dataclass(frozen=True, slots=True)
class TrackedFrame:
    """The tracker's robots after one frame.

    Attributes:
        frame_index: index of the frame in the video.
        t_s: its time, frame_index / fps, s.
        robots: every robot the tracker holds after the frame, coasting ones included
            (``frames_missed > 0``; world frame, m, rad).
    """

    frame_index: int
    t_s: float
    robots: tuple[TrackedRobot, ...]

    def pose_rows(self) -> tuple[PoseRow, ...]:
        """The pose CSV rows of this frame, one per robot."""
        return tuple(PoseRow.from_tracked(self.frame_index, self.t_s, r) for r in self.robots)


class VideoTracking:
    """The frames of one video through a pipeline and a tracker (made by :func:`track_video`).

    Iterate once: ``for frame in tracking: ...`` yields a :class:`TrackedFrame`
    per decoded frame, in order (the tracker's state runs on from frame to frame).

    Attributes:
        video: the video file.
        fps: its frame rate (the tracker's frame period is 1 / fps).
        frames: frames processed so far.
    """

    def __init__(self, reader: VideoReader, pipeline: VisionPipeline, tracker: RobotTracker,
                 prefetch: bool, on_frame: FrameHook | None = None) -> None:
        self._reader = reader
        self._pipeline = pipeline
        self._tracker = tracker
        self._prefetch = prefetch
        self._on_frame = on_frame
        self._started = False
        self.video = reader.path
        self.fps = reader.fps
        self.frames = 0

    @property
    def counts(self) -> MediaCounts:
        """Frames used, skipped and suspect, and why (:class:`vision.io.MediaCounts`); final
        once the iteration has ended."""
        return self._reader.counts

    @property
    def skipped_frames(self) -> int:
        """Frames that could not be used (see :class:`vision.io.VideoReader`); final once
        the iteration has ended."""
        return self._reader.counts.skipped

    @property
    def suspect_frames(self) -> int:
        """Frames used but doubted (timestamp jumps); final once the iteration has ended."""
        return self._reader.counts.suspect

    @property
    def bad_frames(self) -> int:
        """Skipped and suspect frames."""
        return self._reader.counts.bad

    @property
    def bad_share(self) -> float:
        """bad_frames / all frames of the video (0 before any)."""
        return self._reader.counts.bad_share

    def media_summary(self) -> str:
        """One line: ``"N frames tracked, S skipped (why)[, U suspect (why)], F fps"`` (the
        words ``vision track`` prints)."""
        return (f"{self.frames} frames tracked, {self.counts.summary()}, {self.fps:g} fps")

    def check_media(self, max_bad_share: float = MAX_BAD_SHARE) -> None:
        """MediaError naming the video and the counts when more than ``max_bad_share`` of
        its frames were skipped or suspect (call after the iteration)."""
        c = self.counts
        if c.bad_share > max_bad_share:
            raise MediaError(f"{self.video}: {c.bad} of {c.total} frames "
                             f"({100.0 * c.bad_share:.1f} %) skipped or suspect, more than "
                             f"{100.0 * max_bad_share:g} %: {c.summary()}")

    def __iter__(self) -> Iterator[TrackedFrame]:
        if self._started:
            raise RuntimeError(f"{self.video}: a VideoTracking is iterated once (the tracker "
                               "has moved on); call track_video again")
        self._started = True
        frames = _prefetched(self._reader) if self._prefetch else iter(self._reader)
        for frame_index, t_s, image in frames:
            self.frames += 1
            if self._on_frame is None:
                detections = self._pipeline.process(image, frame_index=frame_index, t_s=t_s)
            else:
                rejected: list[Rejection] = []
                detections = self._pipeline.process(image, frame_index=frame_index, t_s=t_s,
                                                    rejected=rejected)
                self._on_frame(image, detections, tuple(rejected))
            yield TrackedFrame(frame_index, t_s, tuple(self._tracker.update(detections)))


def track_video(video_path: str | Path, calibration_path: str | Path, *,
                colors: str | Path | None = None, robot_height_m: float = 0.14,
                undistort: str = "points", timeout_s: float = 0.5,
                prefetch: bool = False, field: Field | None = None,
                on_frame: FrameHook | None = None) -> VideoTracking:
    """Open a video for tracking with :class:`vision.pipeline.VisionPipeline` and
    :class:`vision.tracker.RobotTracker`; iterate the result for the tracked frames.

    Args:
        video_path: the video file (e.g. lossless FFV1 .avi).
        calibration_path: the calibration YAML of the camera that took it
            (:class:`vision.calibration.CameraCalibration`); its image size must be
            the video's.
        colors: colour profile YAML (:class:`vision.colors.ColorProfile`); None
            calibrates the colours automatically from the first frame.
        robot_height_m: height of the marker plane above the floor, m.
        undistort: "points" (undistort blob centres) or "frame" (whole frames).
        timeout_s: the tracker drops a robot after this long without a measurement, s.
        prefetch: decode frames in a background thread, a few ahead, so decoding
            (FFmpeg releases the GIL) overlaps detection; the frames are the same.
        field: the field whose walls bound the detections when the calibration names
            none (:class:`vision.pipeline.VisionPipeline`).
        on_frame: called with each frame, its detections and what the pipeline left
            out (:mod:`vision.rejects`), before the tracker sees it (e.g. to draw an
            overlay, :func:`vision.draw.draw_overlay`); the tracking is the same.

    The files are read in this order, and the first problem raises (its message
    names the file): calibration, video, their sizes, colour profile.

    Raises (all :class:`vision.errors.InputError`):
        vision.errors.MissingInputError: a missing calibration or colour profile file.
        vision.calibration.CalibrationError: an unusable calibration, or a video of
            another size than it.
        vision.io.MediaError: a missing or undecodable video.
        vision.colors.ColorProfileError: an unusable colour profile.
    """
    calibration = CameraCalibration.load(calibration_path)
    reader = VideoReader(video_path)
    if reader.size != calibration.size:
        raise CalibrationError(f"{video_path}: video size {reader.width}×{reader.height} "
                               f"differs from the calibration's {calibration.image_width}×"
                               f"{calibration.image_height} ({calibration_path})")
    profile = None
    if colors is not None:
        if not Path(colors).is_file():
            raise MissingInputError(f"{colors}: no such file")
        profile = ColorProfile.load(colors)
    from vision.pipeline import VisionPipeline  # after the input checks: the heavy part

    extra = {} if field is None else {"field": field}
    pipeline = VisionPipeline(calibration, profile=profile, robot_height_m=robot_height_m,
                              undistort=undistort, **extra)
    tracker = RobotTracker(frame_period_s=1.0 / reader.fps, timeout_s=timeout_s)
    return VideoTracking(reader, pipeline, tracker, prefetch, on_frame)


def _prefetched(frames: Iterable[tuple[int, float, np.ndarray]],
                depth: int = 4) -> Iterator[tuple[int, float, np.ndarray]]:
    """The items of ``frames``, decoded ``depth`` ahead in a background thread.

    Decoding (FFmpeg, which releases the GIL) then overlaps detection: ≈ 25 % less
    wall time on a lossless video. Order and values are unchanged; an exception in
    the reader is raised here; stopping early stops the reader.
    """
    items: queue.Queue = queue.Queue(maxsize=depth)
    stop = threading.Event()
    end = object()

    def put(item: object) -> bool:
        while not stop.is_set():
            try:
                items.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def read() -> None:
        try:
            for item in frames:
                if not put(item):
                    return
            put(end)
        except BaseException as exc:  # handed to the consumer
            put(exc)

    reader = threading.Thread(target=read, name="vision-video-reader", daemon=True)
    reader.start()
    try:
        while True:
            item = items.get()
            if item is end:
                break
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        reader.join()
