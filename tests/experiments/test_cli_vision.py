"""`smallsize vision ...` (experiments/cli/vision.py): exit codes and messages, and small
end-to-end runs."""

from __future__ import annotations

import argparse
import json
import math
import sys
import types
from typing import ClassVar

import cv2
import numpy as np
import pytest

from experiments.cli.vision import add_detect_parser, register
from tests.vision.boards import board_to_camera_pose, camera_rays, render_board
from tests.vision.synth import Scene, SynthRobot, lab_camera, render
from tests.vision.test_real_photos import DATA as PHOTOS
from tests.vision.test_real_photos import LABELS_PX, _check
from vision.calibration import CameraCalibration
from vision.color_autocal import auto_calibrate
from vision.io import POSE_COLUMNS, TruthRow, read_poses_csv, write_truth_csv
from vision.pattern import ID_TABLE
from vision.types import FrameDetections, RobotDetection

CAMERA = CameraCalibration.looking_down(
    780, 580, 560.0, (0.0, 0.0, 4.0), dist_coeffs=(-0.22, 0.06, 0.0005, -0.0003, 0.0),
    principal_offset_px=(3.0, -2.0))
LAB_CAMERA = lab_camera()


@pytest.fixture
def parser():
    """A top-level parser with the vision group."""
    top = argparse.ArgumentParser(prog="smallsize")
    register(top.add_subparsers(dest="command"))
    return top


def run(parser, capsys, *argv):
    args = parser.parse_args(["vision", *map(str, argv)])
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err


def write_video(path, frames, fps=60.0):
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), fps, (w, h))
    assert writer.isOpened()
    for f in frames:
        writer.write(f)
    writer.release()
    return path


def test_group_has_its_subcommands(parser):
    vision = next(a for a in parser._subparsers._group_actions[0].choices.values()
                  if a.prog.endswith("vision"))
    sub = vision._subparsers._group_actions[0].choices
    assert {"calibrate", "detect", "track", "evaluate"} <= set(sub)
    help_text = sub["calibrate"].format_help()
    for flag in ("--board", "--square-m", "--field-points", "--image-for-extrinsics", "--out"):
        assert flag in help_text
    for flag in ("--calib", "--out", "--robot-height", "--colors", "--undistort"):
        assert flag in sub["track"].format_help()


# ---------------------------------------------------------------------- track


def test_track_missing_video_names_the_file(parser, capsys, tmp_path):
    calib = tmp_path / "calib.yaml"
    CAMERA.save(calib)
    code, _, err = run(parser, capsys, "track", tmp_path / "nope.avi", "--calib", calib,
                         "--out", tmp_path / "poses.csv")
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "nope.avi" in err


def test_track_unreadable_video_names_the_file(parser, capsys, tmp_path):
    calib = tmp_path / "calib.yaml"
    CAMERA.save(calib)
    junk = tmp_path / "junk.avi"
    junk.write_bytes(b"\x00garbage" * 100)
    code, _, err = run(parser, capsys, "track", junk, "--calib", calib, "--out",
                       tmp_path / "p.csv")
    assert code == 2 and "junk.avi" in err and len(err.strip().splitlines()) == 1


def test_track_calibration_missing_key_is_named(parser, capsys, tmp_path):
    video = write_video(tmp_path / "v.avi", [np.zeros((580, 780, 3), np.uint8)] * 2)
    calib = tmp_path / "calib.yaml"
    CAMERA.save(calib)
    text = calib.read_text()
    start = text.index("tvec:")
    calib.write_text(text[:start])  # tvec was written last
    code, _, err = run(parser, capsys, "track", video, "--calib", calib, "--out",
                       tmp_path / "p.csv")
    assert code == 2 and "'tvec'" in err and len(err.strip().splitlines()) == 1
    code, _, err = run(parser, capsys, "track", video, "--calib", tmp_path / "none.yaml",
                       "--out", tmp_path / "p.csv")
    assert code == 2 and "none.yaml" in err


def test_track_video_of_another_size_names_both_sizes(parser, capsys, tmp_path):
    video = write_video(tmp_path / "small.avi", [np.zeros((240, 320, 3), np.uint8)] * 2)
    calib = tmp_path / "calib.yaml"
    CAMERA.save(calib)
    code, _, err = run(parser, capsys, "track", video, "--calib", calib, "--out",
                       tmp_path / "p.csv")
    assert code == 2 and "320×240" in err and "780×580" in err
    assert len(err.strip().splitlines()) == 1


class _StubPipeline:
    """Stands in for VisionPipeline: one blue robot 3 whose x is the frame's mean level / 100."""

    instances: ClassVar[list[_StubPipeline]] = []

    def __init__(self, calibration, profile=None, robot_height_m=0.14, undistort="points"):
        self.args = (calibration, profile, robot_height_m, undistort)
        _StubPipeline.instances.append(self)

    def process(self, frame_bgr, frame_index=0, t_s=0.0):
        x = float(frame_bgr.mean()) / 100.0
        robot = RobotDetection("blue", 3, 10.0, 20.0, ID_TABLE[3], 0.9, x, -0.5, 0.25)
        return FrameDetections(frame_index, t_s, (robot,), (), ())


def test_track_plumbing_with_a_stub_pipeline(parser, capsys, tmp_path, monkeypatch):
    """Frames → pipeline → tracker → CSV and summary, whatever the detector does."""
    stub = types.ModuleType("vision.pipeline")
    stub.VisionPipeline = _StubPipeline  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "vision.pipeline", stub)
    frames = [np.full((580, 780, 3), 10 * k, np.uint8) for k in range(6)]
    video = write_video(tmp_path / "v.avi", frames, fps=30.0)
    calib = tmp_path / "calib.yaml"
    CAMERA.save(calib)
    poses_path = tmp_path / "poses.csv"
    code, out, err = run(parser, capsys, "track", video, "--calib", calib, "--out", poses_path,
                         "--robot-height", "0.1", "--undistort", "frame")
    assert code == 0, err
    _, profile, height, undistort = _StubPipeline.instances[-1].args
    assert (profile, height, undistort) == (None, 0.1, "frame")
    poses = read_poses_csv(poses_path)
    assert [p.frame for p in poses] == list(range(6))
    assert [p.t_s for p in poses] == pytest.approx([k / 30.0 for k in range(6)], abs=1e-6)
    assert poses[0].x_m == pytest.approx(0.0, abs=1e-6)
    assert poses[-1].x_m == pytest.approx(0.5, abs=0.01)   # the tracker follows 3 m/s
    assert all(p.confidence == pytest.approx(0.9) for p in poses)
    assert "6 frames tracked, 0 skipped, 30 fps" in out
    assert "robots per frame: 1.00 (min 1, max 1); 6 rows" in out


def _sim_camera():
    pytest.importorskip("vision.pipeline", reason="VisionPipeline not written yet")
    camera = pytest.importorskip("sim2d.camera", reason="the simulated camera is not there")
    from sim2d import Field

    return camera, Field


def test_track_and_evaluate_a_tiny_synthetic_video(parser, capsys, tmp_path):
    camera, field = _sim_camera()
    calib = CAMERA
    renderer = camera.FrameRenderer(calib, field.lab(), seed=3)
    frames, truth = [], []
    for k in range(12):
        t = k / 60.0
        robots = [camera.RobotView("blue", 3, -1.0 + 0.6 * t, 0.4, 0.3 + 2.0 * t),
                  camera.RobotView("yellow", 10, 1.2, -0.5 - 0.9 * t, -2.9 - 3.0 * t)]
        frames.append(renderer.render(robots))
        truth += [TruthRow(k, t, r.team, r.robot_id, r.x_m, r.y_m,
                           math.remainder(r.theta_rad, 2 * math.pi)) for r in robots]
    video = write_video(tmp_path / "run.avi", frames)
    calib_path = tmp_path / "calib.yaml"
    calib.save(calib_path)
    truth_path = tmp_path / "truth.csv"
    write_truth_csv(truth_path, truth)
    poses_path = tmp_path / "poses.csv"

    code, out, err = run(parser, capsys, "track", video, "--calib", calib_path, "--out",
                         poses_path)
    assert code == 0, err
    assert "12 frames" in out and "0 skipped" in out and "frames/s" in out
    poses = read_poses_csv(poses_path)
    assert len(poses) == 24
    assert {(p.team, p.robot_id) for p in poses} == {("blue", 3), ("yellow", 10)}

    code, out, err = run(parser, capsys, "evaluate", poses_path, "--truth", truth_path)
    assert code == 0, err
    overall = next(line for line in out.splitlines() if line.startswith("overall")).split()
    assert overall[1:4] == ["24", "24", "100.0"]
    assert float(overall[4]) < 5.0    # position RMS, mm
    assert float(overall[6]) < 2.0    # heading RMS, deg


def test_track_empty_field_writes_only_the_header(parser, capsys, tmp_path):
    camera, field = _sim_camera()
    renderer = camera.FrameRenderer(CAMERA, field.lab(), seed=5)
    video = write_video(tmp_path / "empty.avi", [renderer.render([]) for _ in range(3)])
    calib_path = tmp_path / "calib.yaml"
    CAMERA.save(calib_path)
    poses_path = tmp_path / "poses.csv"
    code, out, err = run(parser, capsys, "track", video, "--calib", calib_path, "--out",
                         poses_path, "--undistort", "frame")
    assert code == 0, err
    assert poses_path.read_text() == ",".join(POSE_COLUMNS) + "\n"
    assert "3 frames" in out


# ------------------------------------------------------------------- evaluate


def test_evaluate_missing_files_and_bad_header(parser, capsys, tmp_path):
    poses = tmp_path / "poses.csv"
    poses.write_text(",".join(POSE_COLUMNS) + "\n")
    code, _, err = run(parser, capsys, "evaluate", poses, "--truth", tmp_path / "t.csv")
    assert code == 2 and "t.csv" in err
    truth = tmp_path / "truth.csv"
    truth.write_text("frame,t_s,team,robot_id,x_m,y_m\n")
    code, _, err = run(parser, capsys, "evaluate", poses, "--truth", truth)
    assert code == 2 and "truth.csv" in err and "'theta_rad'" in err


# ------------------------------------------------------------------ calibrate


@pytest.fixture(scope="module")
def board_images(tmp_path_factory):
    """Six checkerboard views through CAMERA, and a field-points CSV."""
    out = tmp_path_factory.mktemp("boards")
    rays = camera_rays(CAMERA, 2)
    rng = np.random.default_rng(8)
    poses = [(0.55, 0.0, 0.0, 0.0, (0.0, 0.0)), (0.5, 0.2, -0.2, 1.57, (0.0, 0.0))]
    poses += [(0.6, 0.45 * sy, -0.45 * sx, 0.15 * sx * sy, (0.2 * sx, 0.14 * sy))
              for sx in (-1, 1) for sy in (-1, 1)]
    paths = []
    for i, (d, roll, pitch, yaw, offset) in enumerate(poses):
        rvec, tvec = board_to_camera_pose(d, roll, pitch, yaw, offset, (9, 6), 0.03)
        path = out / f"board{i}.png"
        cv2.imwrite(str(path), render_board(CAMERA, rays, 2, (9, 6), 0.03, rvec, tvec, rng))
        paths.append(path)
    world = np.array([[-2.0, -1.2, 0.0], [2.2, -1.3, 0.0], [2.1, 1.25, 0.0],
                      [-2.2, 1.3, 0.0], [0.0, 0.0, 0.0], [1.0, 0.5, 0.0]])
    pixels = CAMERA.project(world)
    points = out / "field.csv"
    points.write_text("x_m,y_m,z_m,pixel_x,pixel_y\n" + "".join(
        f"{x},{y},{z},{u:.4f},{v:.4f}\n" for (x, y, z), (u, v) in zip(world, pixels, strict=True)))
    # A 9×6 board of 12 cm squares lying on the floor, first inner corner at
    # (-0.5, -0.3), rows along 30°.
    yaw = math.radians(30.0)
    c, s = math.cos(yaw), math.sin(yaw)
    rotation = CAMERA.rotation @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    translation = CAMERA.rotation @ np.array([-0.5, -0.3, 0.0]) + CAMERA.translation
    on_field = out / "on_field.png"
    cv2.imwrite(str(on_field), render_board(CAMERA, rays, 2, (9, 6), 0.12,
                                            cv2.Rodrigues(rotation)[0], translation, rng))
    return paths, points, on_field


def test_calibrate_from_boards_and_field_points(parser, capsys, tmp_path, board_images):
    paths, points, _ = board_images
    out_path = tmp_path / "calib.yaml"
    code, out, err = run(parser, capsys, "calibrate", *paths, "--board", "9x6", "--square-m",
                         "0.03", "--field-points", points, "--out", out_path)
    assert code == 0, err
    assert "RMS reprojection" in out and "wrote" in out
    calib = CameraCalibration.load(out_path)
    assert calib.size == (780, 580)
    assert np.linalg.norm(calib.camera_center_m - CAMERA.camera_center_m) < 0.05
    field = np.array([[1.5, -0.8, 0.14], [-1.0, 0.9, 0.14]])
    assert np.abs(calib.project(field) - CAMERA.project(field)).max() < 1.0


def test_calibrate_bad_input(parser, capsys, tmp_path, board_images):
    paths, points, _ = board_images
    common = ["--board", "9x6", "--square-m", "0.03", "--out", tmp_path / "c.yaml"]
    code, _, err = run(parser, capsys, "calibrate", *paths[:3], tmp_path / "missing.png",
                       "--field-points", points, *common)
    assert code == 2 and "missing.png" in err and len(err.strip().splitlines()) == 1
    code, _, err = run(parser, capsys, "calibrate", *paths, *common)
    assert code == 2 and "--field-points" in err
    code, _, err = run(parser, capsys, "calibrate", *paths, "--field-points",
                       tmp_path / "nope.csv", *common)
    assert code == 2 and "nope.csv" in err
    bad = tmp_path / "bad.csv"
    bad.write_text("x_m,y_m,pixel_x,pixel_y\n1,2,3,4\n")
    code, _, err = run(parser, capsys, "calibrate", *paths, "--field-points", bad, *common)
    assert code == 2 and "'z_m'" in err
    with pytest.raises(SystemExit):
        parser.parse_args(["vision", "calibrate", str(paths[0]), "--board", "9by6",
                           "--square-m", "0.03", "--out", "x.yaml"])


def test_calibrate_with_a_board_lying_on_the_field(parser, capsys, tmp_path, board_images):
    paths, _, on_field = board_images
    out_path = tmp_path / "calib.yaml"
    code, out, err = run(parser, capsys, "calibrate", *paths, "--board", "9x6", "--square-m",
                         "0.03", "--image-for-extrinsics", on_field, "--field-square-m", "0.12",
                         "--board-origin=-0.5,-0.3", "--board-yaw", "30", "--out", out_path)
    assert code == 0, err
    assert "the board in" in out
    calib = CameraCalibration.load(out_path)
    assert np.linalg.norm(calib.camera_center_m - CAMERA.camera_center_m) < 0.05
    field = np.array([[1.5, -0.8, 0.14], [-1.0, 0.9, 0.14], [2.0, 1.2, 0.0]])
    assert np.abs(calib.project(field) - CAMERA.project(field)).max() < 1.5
    # The same image with the wrong board size: no board, exit 2 naming the image; the
    # calibration written before stays as it was.
    before = out_path.read_bytes()
    code, _, err = run(parser, capsys, "calibrate", *paths, "--board", "9x6", "--square-m",
                       "0.03", "--image-for-extrinsics", on_field, "--field-board", "7x5",
                       "--out", out_path, "--force")
    assert code == 2 and "on_field.png" in err
    assert out_path.read_bytes() == before


# ------------------------------------------------------------------ detect


def _cli(capsys, *argv):
    parser = argparse.ArgumentParser(prog="vision")
    add_detect_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["detect", *map(str, argv)])
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def scene_png(tmp_path_factory):
    robots = (SynthRobot("blue", 3, 0.3, 0.2, 1.0), SynthRobot("yellow", 14, -0.9, -0.5, -2.0))
    path = tmp_path_factory.mktemp("cli") / "scene.png"
    cv2.imwrite(str(path), render(LAB_CAMERA, Scene(robots, ((1.0, -1.0),)), seed=10))
    calib = path.with_name("calib.yaml")
    LAB_CAMERA.save(calib)
    return path, calib


def test_cli_json_without_and_with_calibration(capsys, scene_png):
    image, calib = scene_png
    code, out, err = _cli(capsys, image, "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert set(doc) == {"robots", "balls", "rejected_off_field"}
    assert sorted((r["team"], r["robot_id"]) for r in doc["robots"]) == [("blue", 3),
                                                                          ("yellow", 14)]
    assert all(set(r) == {"team", "robot_id", "pixel_x", "pixel_y", "confidence"}
               for r in doc["robots"])
    assert [set(b) for b in doc["balls"]] == [{"pixel_x", "pixel_y", "confidence"}]
    code, out, _ = _cli(capsys, image, "--json", "--calib", calib, "--robot-height", "0.14")
    doc = json.loads(out)
    assert all(set(r) == {"team", "robot_id", "pixel_x", "pixel_y", "confidence", "x_m", "y_m",
                          "theta_rad"} for r in doc["robots"])
    (ball,) = doc["balls"]
    assert set(ball) == {"pixel_x", "pixel_y", "confidence", "x_m", "y_m"}
    assert math.hypot(ball["x_m"] - 1.0, ball["y_m"] + 1.0) < 0.005
    blue = next(r for r in doc["robots"] if r["team"] == "blue")
    assert math.hypot(blue["x_m"] - 0.3, blue["y_m"] - 0.2) < 0.002


def test_cli_table_and_colour_profile(capsys, scene_png, tmp_path):
    image, calib = scene_png
    profile = tmp_path / "colors.yaml"
    auto_calibrate(cv2.imread(str(image))).save(profile)
    code, out, _ = _cli(capsys, image, "--calib", calib, "--colors", profile)
    assert code == 0
    assert "2 robot(s), 1 ball(s)" in out and "theta_deg" in out and "yellow  14" in out


def test_cli_errors_name_the_file_or_key(capsys, scene_png, tmp_path):
    image, calib = scene_png
    code, out, err = _cli(capsys, tmp_path / "nope.png")
    assert code == 2 and out == "" and "nope.png" in err and len(err.strip().splitlines()) == 1
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not an image")
    code, _, err = _cli(capsys, junk)
    assert code == 2 and "junk.png" in err
    broken = tmp_path / "broken.yaml"
    broken.write_text(calib.read_text().replace("rvec", "rotation"))
    code, _, err = _cli(capsys, image, "--calib", broken)
    assert code == 2 and "'rvec'" in err
    other = tmp_path / "other.yaml"
    CameraCalibration.looking_down(640, 480, 500.0, (0, 0, 4.0)).save(other)
    code, _, err = _cli(capsys, image, "--calib", other)
    assert code == 2 and "780×580" in err and "640×480" in err


@pytest.mark.skipif(not PHOTOS.is_dir(),
                    reason=f"real field photos not available ({PHOTOS} is absent)")
@pytest.mark.parametrize("name", sorted(LABELS_PX))
def test_cli_detect_json_on_the_photo(name, capsys):
    parser = argparse.ArgumentParser(prog="vision")
    add_detect_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["detect", str(PHOTOS / name), "--json"])
    assert args.func(args) == 0
    doc = json.loads(capsys.readouterr().out)
    _check([(r["team"], r["pixel_x"], r["pixel_y"]) for r in doc["robots"]], LABELS_PX[name])
    assert all("x_m" not in r for r in doc["robots"])


# ------------------------------------------------------------------ overlays


def _two_robot_video(tmp_path, frames=6):
    camera, field = _sim_camera()
    renderer = camera.FrameRenderer(CAMERA, field.lab(), seed=5)
    images = [renderer.render([camera.RobotView("blue", 3, -1.0 + 0.01 * k, 0.4, 0.3),
                               camera.RobotView("yellow", 10, 1.2, -0.5, -2.9)])
              for k in range(frames)]
    calib_path = tmp_path / "calib.yaml"
    CAMERA.save(calib_path)
    return write_video(tmp_path / "run.avi", images), calib_path, images


def test_detect_draw_writes_the_overlay_and_keeps_existing_files(parser, capsys, tmp_path):
    _, calib_path, images = _two_robot_video(tmp_path, frames=1)
    image = tmp_path / "frame.png"
    cv2.imwrite(str(image), images[0])
    out_png = tmp_path / "seen.png"
    code, out, err = run(parser, capsys, "detect", image, "--calib", calib_path,
                         "--draw", out_png)
    assert code == 0, err
    drawn = cv2.imread(str(out_png))
    assert drawn.shape == images[0].shape
    changed = np.any(drawn != images[0], axis=2)
    assert 500 < changed.sum() < 0.2 * changed.size  # rings and labels, not a new image
    assert f"wrote {out_png}" in out
    before = out_png.read_bytes()
    code, _, err = run(parser, capsys, "detect", image, "--draw", out_png)
    assert code == 2 and "--draw" in err and out_png.read_bytes() == before
    code, _, err = run(parser, capsys, "detect", image, "--draw", image, "--force")
    assert code == 2 and cv2.imread(str(image)).shape == images[0].shape


def test_track_overlay_has_every_frame_and_the_same_poses(parser, capsys, tmp_path):
    video, calib_path, images = _two_robot_video(tmp_path)
    plain, drawn = tmp_path / "plain.csv", tmp_path / "drawn.csv"
    overlay = tmp_path / "seen.mp4"
    code, _, err = run(parser, capsys, "track", video, "--calib", calib_path, "--out", plain)
    assert code == 0, err
    code, out, err = run(parser, capsys, "track", video, "--calib", calib_path, "--out", drawn,
                         "--overlay", overlay)
    assert code == 0, err
    assert plain.read_bytes() == drawn.read_bytes()
    assert f"wrote {overlay}" in out
    cap = cv2.VideoCapture(str(overlay))
    frames = []
    while True:
        ok, f = cap.read()
        if not ok:
            break
        frames.append(f)
    assert len(frames) == len(images) and frames[0].shape == images[0].shape
    # Each frame differs from its source where the overlay is drawn (mp4v is lossy).
    diff = np.abs(frames[0].astype(int) - images[0].astype(int)).max(axis=2) > 60
    assert diff.sum() > 300
