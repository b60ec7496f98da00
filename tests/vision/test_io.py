"""VideoReader on good, truncated and corrupted videos; pose and truth CSV files."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from vision import io as vio
from vision.io import (
    POSE_COLUMNS,
    TRUTH_COLUMNS,
    MediaError,
    PoseRow,
    TruthRow,
    VideoReader,
    read_image,
    read_poses_csv,
    read_truth_csv,
    write_poses_csv,
    write_truth_csv,
)

W, H, N = 64, 48, 20


def write_video(path, n=N, fps=60.0, seed=0):
    """A small lossless FFV1 video; frame k has a flat level 10·k plus a little seeded texture."""
    rng = np.random.default_rng(seed)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), fps, (W, H))
    assert writer.isOpened()
    for k in range(n):
        image = np.full((H, W, 3), 10 * k, np.uint8)
        image[:8, :8] = rng.integers(0, 255, (8, 8, 3), dtype=np.uint8)
        writer.write(image)
    writer.release()
    return path


def test_reads_every_frame_with_times_from_the_container_fps(tmp_path):
    path = write_video(tmp_path / "ok.avi", fps=30.0)
    reader = VideoReader(path)
    assert (reader.fps, reader.size, reader.frame_count) == (30.0, (W, H), N)
    frames = list(reader)
    assert [k for k, _, _ in frames] == list(range(N))
    assert [t for _, t, _ in frames] == pytest.approx([k / 30.0 for k in range(N)])
    assert all(f.shape == (H, W, 3) for _, _, f in frames)
    assert [int(f[20, 20, 0]) for _, _, f in frames] == [10 * k for k in range(N)]
    assert reader.skipped_frames == 0
    assert len(list(reader)) == N  # iterating again starts over


def test_truncated_video_skips_and_counts_the_lost_frames(tmp_path):
    data = write_video(tmp_path / "ok.avi").read_bytes()
    path = tmp_path / "truncated.avi"
    path.write_bytes(data[: len(data) * 6 // 10])
    reader = VideoReader(path)
    frames = list(reader)
    assert 0 < len(frames) < N
    assert reader.skipped_frames == N - len(frames)
    assert [k for k, _, _ in frames] == list(range(len(frames)))


def test_corrupted_frame_mid_video_is_skipped_without_crashing(tmp_path):
    data = bytearray(write_video(tmp_path / "ok.avi").read_bytes())
    # Overwrite frame 8's payload (AVI chunk "00dc <size>" in the "movi" list) with 0xFF.
    movi = data.index(b"movi")
    chunks = [i for i in range(movi, data.index(b"idx1")) if data[i:i + 4] == b"00dc"]
    assert len(chunks) == N
    size = int.from_bytes(data[chunks[8] + 4:chunks[8] + 8], "little")
    data[chunks[8] + 8:chunks[8] + 8 + size] = b"\xff" * size
    path = tmp_path / "corrupt.avi"
    path.write_bytes(bytes(data))
    reader = VideoReader(path)
    frames = list(reader)
    assert reader.skipped_frames >= 1
    assert len(frames) + reader.skipped_frames == N
    indices = [k for k, _, _ in frames]
    assert 8 not in indices and indices[-1] == N - 1
    # The index keeps counting through the lost frames: frame k still shows level 10·k.
    assert [int(f[20, 20, 0]) for _, _, f in frames] == [10 * k for k in indices]
    assert [t for _, t, _ in frames] == pytest.approx([k / 60.0 for k in indices])


class _FakeCapture:
    """A capture whose third read fails and fifth frame has the wrong size."""

    def __init__(self, path: str) -> None:
        self.reads = 0

    def isOpened(self) -> bool:  # noqa: N802 - OpenCV's name
        return True

    def get(self, prop: int) -> float:
        return {cv2.CAP_PROP_FPS: 0.0, cv2.CAP_PROP_FRAME_COUNT: 8.0,
                cv2.CAP_PROP_FRAME_WIDTH: W, cv2.CAP_PROP_FRAME_HEIGHT: H}.get(prop, 0.0)

    def read(self):
        self.reads += 1
        if self.reads == 3:
            return False, None
        if self.reads == 5:
            return True, np.zeros((H // 2, W, 3), np.uint8)
        if self.reads > 8:
            return False, None
        return True, np.zeros((H, W, 3), np.uint8)

    def release(self) -> None:
        pass


def test_failed_reads_and_wrong_shapes_are_skipped(tmp_path, monkeypatch):
    path = tmp_path / "fake.avi"
    path.write_bytes(b"x")
    monkeypatch.setattr(vio.cv2, "VideoCapture", _FakeCapture)
    reader = VideoReader(path)
    assert reader.fps == vio.DEFAULT_FPS  # the container gave none
    frames = list(reader)
    assert [k for k, _, _ in frames] == [0, 1, 3, 5, 6, 7]
    assert frames[2][1] == pytest.approx(3 / 60.0)
    assert reader.skipped_frames == 2


def test_missing_and_unreadable_files_name_the_file(tmp_path):
    with pytest.raises(MediaError, match=r"nothere\.avi"):
        VideoReader(tmp_path / "nothere.avi")
    junk = tmp_path / "junk.avi"
    junk.write_bytes(b"this is not a video" * 10)
    with pytest.raises(MediaError, match=r"junk\.avi"):
        VideoReader(junk)
    with pytest.raises(MediaError, match=r"nothere\.png"):
        read_image(tmp_path / "nothere.png")
    (tmp_path / "junk.png").write_bytes(b"nope")
    with pytest.raises(MediaError, match=r"junk\.png"):
        read_image(tmp_path / "junk.png")


# ----------------------------------------------------------------------- CSV


def _poses(rng):
    return [PoseRow(int(k), k / 60.0, team, int(rng.integers(16)), float(rng.uniform(-3, 3)),
                    float(rng.uniform(-2, 2)), float(rng.uniform(-math.pi, math.pi)),
                    float(rng.uniform(0, 1)))
            for k in range(20) for team in ("blue", "yellow")]


def test_pose_csv_round_trip_and_exact_header(tmp_path):
    rows = _poses(np.random.default_rng(5))
    path = tmp_path / "poses.csv"
    assert write_poses_csv(path, iter(rows)) == len(rows)
    header = path.read_text().splitlines()[0]
    assert header == "frame,t_s,team,robot_id,x_m,y_m,theta_rad,confidence"
    back = read_poses_csv(path)
    assert len(back) == len(rows)
    for a, b in zip(rows, back, strict=True):
        assert (a.frame, a.team, a.robot_id) == (b.frame, b.team, b.robot_id)
        for name in ("t_s", "x_m", "y_m", "theta_rad"):
            assert getattr(b, name) == pytest.approx(getattr(a, name), abs=1e-6)
        assert b.confidence == pytest.approx(a.confidence, abs=1e-4)


def test_truth_csv_round_trip_and_header(tmp_path):
    rows = [TruthRow(p.frame, p.t_s, p.team, p.robot_id, p.x_m, p.y_m, p.theta_rad)
            for p in _poses(np.random.default_rng(6))]
    path = tmp_path / "truth.csv"
    write_truth_csv(path, rows)
    assert path.read_text().splitlines()[0] == ",".join(TRUTH_COLUMNS)
    back = read_truth_csv(path)
    assert [(r.frame, r.team, r.robot_id) for r in back] == [
        (r.frame, r.team, r.robot_id) for r in rows]
    assert max(abs(a.x_m - b.x_m) for a, b in zip(rows, back, strict=True)) <= 1e-6


def test_empty_pose_file_is_just_the_header(tmp_path):
    path = tmp_path / "empty.csv"
    assert write_poses_csv(path, []) == 0
    assert path.read_text() == ",".join(POSE_COLUMNS) + "\n"
    assert read_poses_csv(path) == ()


def test_readers_accept_reordered_and_extra_columns(tmp_path):
    path = tmp_path / "truth.csv"
    path.write_text("team,robot_id,frame,t_s,theta_rad,y_m,x_m,note\n"
                    "blue,3,7,0.1,0.5,-0.25,1.5,hello\n\n")
    (row,) = read_truth_csv(path)
    assert row == TruthRow(7, 0.1, "blue", 3, 1.5, -0.25, 0.5)


@pytest.mark.parametrize("missing", ["frame", "x_m", "confidence"])
def test_bad_header_names_the_file_and_the_column(tmp_path, missing):
    path = tmp_path / "poses.csv"
    path.write_text(",".join(c for c in POSE_COLUMNS if c != missing) + "\n")
    with pytest.raises(ValueError, match=rf"poses\.csv.*'{missing}'"):
        read_poses_csv(path)


def test_truth_header_checked_and_bad_cells_named(tmp_path):
    path = tmp_path / "truth.csv"
    path.write_text("frame,t_s,team,robot_id,x_m,y_m\n")
    with pytest.raises(ValueError, match=r"truth\.csv.*'theta_rad'"):
        read_truth_csv(path)
    path.write_text("")
    with pytest.raises(ValueError, match=r"truth\.csv.*empty"):
        read_truth_csv(path)
    path.write_text(",".join(TRUTH_COLUMNS) + "\n1,0.0,blue,2,abc,0,0\n")
    with pytest.raises(ValueError, match=r"truth\.csv:2.*'x_m'"):
        read_truth_csv(path)
    path.write_text(",".join(TRUTH_COLUMNS) + "\n1,0.0,red,2,0,0,0\n")
    with pytest.raises(ValueError, match=r"truth\.csv:2.*'team'"):
        read_truth_csv(path)
