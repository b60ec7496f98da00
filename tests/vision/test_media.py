"""Corrupted media are counted: decoder concealment (frozen regions), garbled frames,
timestamp jumps, frames of the wrong size or type; the tracking result's bad share."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from tests.vision.synth import Scene, SynthRobot, render
from vision import io as vio
from vision.calibration import CameraCalibration
from vision.io import MediaCounts, MediaError, VideoReader
from vision.track import MAX_BAD_SHARE, track_video

W, H, N = 320, 240, 60
CAMERA = CameraCalibration.looking_down(W, H, 230.0, (0.0, 0.0, 4.0),
                                        dist_coeffs=(-0.22, 0.06, 0.0005, -0.0003, 0.0))


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """A lossless video of a rendered lab (two robots, one moving; camera noise), its
    calibration, and a copy with six bytes flipped in the middle half of the file (seeded)."""
    folder = tmp_path_factory.mktemp("media")
    clean = folder / "clean.avi"
    writer = cv2.VideoWriter(str(clean), cv2.VideoWriter_fourcc(*"FFV1"), 60.0, (W, H))
    assert writer.isOpened()
    for k in range(N):
        robots = (SynthRobot("blue", 3, -1.0 + 0.01 * k, 0.4, 0.3 + 0.05 * k),
                  SynthRobot("yellow", 10, 1.2, -0.5, 1.0))
        writer.write(render(CAMERA, Scene(robots), supersample=2, noise_std=2.0, seed=k))
    writer.release()
    data = bytearray(clean.read_bytes())
    rng = np.random.default_rng(0)
    for pos in rng.integers(len(data) // 4, 3 * len(data) // 4, 6):
        data[pos] ^= int(rng.integers(1, 256))
    bad = folder / "corrupted.avi"
    bad.write_bytes(bytes(data))
    calib = folder / "calib.yaml"
    CAMERA.save(calib)
    return clean, bad, calib


def _decoded(path) -> list[np.ndarray]:
    cap = cv2.VideoCapture(str(path))
    frames = []
    while True:
        ok, frame = cap.read()
        if not ok:
            return frames
        frames.append(frame)


def test_clean_video_has_nothing_skipped_or_suspect(rendered):
    clean, _, _ = rendered
    reader = VideoReader(clean)
    assert reader.fourcc == "ffv1"
    assert len(list(reader)) == N
    assert reader.counts == MediaCounts(used=N)
    assert reader.counts.summary() == "0 skipped"


def test_flipped_bytes_are_counted_and_no_damaged_frame_is_handed_on(rendered):
    clean, bad, _ = rendered
    truth = _decoded(clean)
    raw = _decoded(bad)
    damaged = [k for k, f in enumerate(raw) if not np.array_equal(f, truth[k])]
    assert len(raw) == N and len(damaged) >= 10  # the decoder says nothing: it conceals
    reader = VideoReader(bad)
    used = {k: f for k, _, f in reader}
    counts = reader.counts
    assert counts.used == len(used) and counts.total == N
    assert counts.frozen >= len(damaged) // 2 and counts.skipped == counts.frozen
    assert counts.bad_share > MAX_BAD_SHARE
    assert f"{counts.skipped} skipped ({counts.frozen} frozen regions)" in counts.summary()
    # What is handed on is what was recorded (the stale copies are left out).
    worst = max(np.mean(np.any(f != truth[k], axis=2)) for k, f in used.items())
    assert worst < 0.01
    assert set(damaged) - set(used), "some damaged frames must have been left out"


def test_tracking_result_has_the_counts_and_the_bad_share_rule(rendered):
    clean, bad, calib = rendered
    tracking = track_video(clean, calib)
    frames = list(tracking)
    assert len(frames) == N and tracking.bad_share == 0.0
    tracking.check_media()  # nothing to say
    assert tracking.media_summary() == f"{N} frames tracked, 0 skipped, 60 fps"

    tracking = track_video(bad, calib)
    frames = list(tracking)
    c = tracking.counts
    assert len(frames) == c.used == tracking.frames < N
    assert tracking.skipped_frames == c.skipped and tracking.bad_frames == c.bad
    assert tracking.bad_share == pytest.approx(c.bad / N)
    assert "frozen regions" in tracking.media_summary()
    with pytest.raises(MediaError, match=r"corrupted\.avi: \d+ of 60 frames .* skipped or "
                                         r"suspect, more than 1 %"):
        tracking.check_media()
    tracking.check_media(max_bad_share=1.0)


class _Capture:
    """A capture of 10 noisy 128 × 96 frames: frame 4 is garbage, frame 6 has the wrong
    type, the container's timestamp of frame 8 jumps by three periods."""

    fourcc = "FFV1"

    def __init__(self, path: str) -> None:
        self.k = -1
        rng = np.random.default_rng(1)
        self.frames = [np.clip(100 + rng.integers(-5, 6, (96, 128, 3)), 0, 255).astype(np.uint8)
                       for _ in range(10)]
        self.frames[4] = rng.integers(0, 256, (96, 128, 3), dtype=np.uint8)

    def isOpened(self) -> bool:  # noqa: N802 - OpenCV's name
        return True

    def get(self, prop: int) -> float:
        if prop == cv2.CAP_PROP_POS_MSEC:
            return (self.k + (3 if self.k >= 8 else 0)) * 1000.0 / 30.0
        return {cv2.CAP_PROP_FPS: 30.0, cv2.CAP_PROP_FRAME_COUNT: 10.0,
                cv2.CAP_PROP_FRAME_WIDTH: 128.0, cv2.CAP_PROP_FRAME_HEIGHT: 96.0,
                cv2.CAP_PROP_FOURCC: float(cv2.VideoWriter_fourcc(*self.fourcc))}.get(prop, 0.0)

    def read(self):
        self.k += 1
        if self.k >= 10:
            return False, None
        if self.k == 6:
            return True, self.frames[6].astype(np.uint16)
        return True, self.frames[self.k]

    def release(self) -> None:
        pass


def test_garbled_frames_wrong_types_and_timestamp_jumps(tmp_path, monkeypatch):
    path = tmp_path / "fake.avi"
    path.write_bytes(b"x")
    monkeypatch.setattr(vio.cv2, "VideoCapture", _Capture)
    reader = VideoReader(path)
    used = [k for k, _, _ in reader]
    assert used == [0, 1, 2, 3, 5, 7, 8, 9]  # the frame after the garbage one is fine
    assert reader.counts == MediaCounts(used=8, garbled=1, wrong_size=1, timestamp_jumps=1)
    assert reader.counts.skipped == 2 and reader.counts.suspect == 1
    assert reader.counts.bad_share == pytest.approx(0.3)
    assert reader.counts.summary() == ("2 skipped (1 of the wrong size, 1 garbled), 1 suspect "
                                       "(1 timestamp jumps)")
    assert all(math.isclose(t, k / 30.0) for k, t, _ in reader)


def test_a_lasting_change_of_the_scene_costs_one_frame(tmp_path, monkeypatch):
    class Lights(_Capture):
        def __init__(self, path: str) -> None:
            super().__init__(path)
            rng = np.random.default_rng(2)
            for k in range(10):  # the lights go on at frame 5 and stay on
                level = 40 if k < 5 else 200
                self.frames[k] = np.clip(level + rng.integers(-5, 6, (96, 128, 3)), 0,
                                         255).astype(np.uint8)

        def get(self, prop: int) -> float:
            return -1.0 if prop == cv2.CAP_PROP_POS_MSEC else super().get(prop)

        def read(self):
            self.k += 1
            return (self.k < 10, self.frames[self.k] if self.k < 10 else None)

    path = tmp_path / "lights.avi"
    path.write_bytes(b"x")
    monkeypatch.setattr(vio.cv2, "VideoCapture", Lights)
    reader = VideoReader(path)
    assert [k for k, _, _ in reader] == [0, 1, 2, 3, 4, 6, 7, 8, 9]
    assert reader.counts == MediaCounts(used=9, garbled=1)


def test_lossy_codecs_are_not_checked_for_frozen_regions(tmp_path, monkeypatch):
    class Lossy(_Capture):
        fourcc = "mp4v"

        def __init__(self, path: str) -> None:
            super().__init__(path)
            self.frames[4] = self.frames[3] + 1
            for k in range(5, 10):  # from frame 5 on the top half stands still
                self.frames[k][:48] = self.frames[4][:48]

        def get(self, prop: int) -> float:
            return -1.0 if prop == cv2.CAP_PROP_POS_MSEC else super().get(prop)

        def read(self):
            self.k += 1
            return (self.k < 10, self.frames[self.k] if self.k < 10 else None)

    path = tmp_path / "lossy.mp4"
    path.write_bytes(b"x")
    monkeypatch.setattr(vio.cv2, "VideoCapture", Lossy)
    reader = VideoReader(path)
    assert reader.fourcc == "mp4v"
    assert len(list(reader)) == 10 and reader.counts == MediaCounts(used=10)
    Lossy.fourcc = "FFV1"  # a skip block of a lossy codec, but a frozen region of a lossless one
    reader = VideoReader(path)
    assert [k for k, _, _ in reader] == [0, 1, 2, 3, 4]
    assert reader.counts == MediaCounts(used=5, frozen=5)
