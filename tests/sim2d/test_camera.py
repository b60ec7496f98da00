"""The simulated camera: geometry, files, checkerboards."""

import csv
import math

import cv2
import numpy as np
import pytest

from robot_ctrl import MotionCommand
from sim2d import Field, World
from sim2d.camera import (
    CameraImperfections,
    CameraParams,
    CameraRecorder,
    FrameRenderer,
    RobotView,
)
from vision.calibration import CameraCalibration


def test_default_camera_sees_the_whole_lab_floor():
    calib = CameraParams().calibration()
    assert calib.size == (780, 580)
    corners = np.array([[sx * 2.5, sy * 1.5, z] for sx in (-1, 1) for sy in (-1, 1)
                        for z in (0.0, 0.14)])
    px = calib.project(corners)
    assert np.all((px[:, 0] > 5) & (px[:, 0] < 775) & (px[:, 1] > 5) & (px[:, 1] < 575))


def test_parallax_moves_a_corner_robot_top_by_pixels():
    calib = CameraParams().calibration()
    floor, top = calib.project(np.array([[2.3, 1.3, 0.0], [2.3, 1.3, 0.14]]))
    assert np.hypot(*(top - floor)) > 9.0  # ≈ 10 px, ≈ 10 cm on the floor


def test_one_frame_every_14_ticks_and_truth_rows(tmp_path):
    world = World(Field.lab(), seed=3)
    world.add_robot("blue", 2, 0.5, 0.2, 0.3)
    world.command("blue", 2, MotionCommand(0.0, 0.2, 0.3))
    frames = []
    rec = CameraRecorder(world, out_dir=tmp_path, mp4=False,
                         on_frame=lambda i, t, f: frames.append((i, t, f.copy())))
    world.run_for(0.5)
    rec.close()
    assert rec.frames == 30 and [f[0] for f in frames] == list(range(30))
    assert frames[1][1] == pytest.approx(14 / 840)
    with open(tmp_path / "truth.csv", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["frame", "t_s", "team", "robot_id", "x_m", "y_m", "theta_rad"]
    assert len(rows) == 31 and rows[1][2:4] == ["blue", "2"]
    # FFV1 is lossless: the file holds exactly the rendered frames.
    cap = cv2.VideoCapture(str(tmp_path / "video.avi"))
    for _, _, expected in frames[:5]:
        ok, got = cap.read()
        assert ok and np.array_equal(got, expected)
    assert CameraCalibration.load(tmp_path / "calibration.yaml") == rec.calibration


def test_robot_pixels_are_dark_with_coloured_dots_and_noise_is_seeded():
    calib = CameraParams().calibration()
    a = FrameRenderer(calib, Field.lab(), seed=5)
    b = FrameRenderer(calib, Field.lab(), seed=5)
    robot = RobotView("yellow", 9, 0.0, 0.0, 0.0)
    fa, fb = a.render([robot]), b.render([robot])
    assert np.array_equal(fa, fb)
    u, v = calib.project(np.array([[0.0, 0.0, 0.14]]))[0]
    centre = fa[round(v), round(u)].astype(int)       # yellow: high G and R, low B
    assert centre[1] > 150 and centre[2] > 150 and centre[0] < 100
    u, v = calib.project(np.array([[-0.075, 0.0, 0.14]]))[0]  # dark top behind the dots
    assert fa[round(v), round(u)].max() < 80
    empty = a.render([])
    noise = empty.astype(int) - a.background.astype(int)
    assert noise.std() == pytest.approx(2.5, rel=0.15)


def test_checkerboard_is_found_by_opencv():
    calib = CameraParams(imperfections=CameraImperfections.none()).calibration()
    r = FrameRenderer(calib, Field.lab(), imperfections=CameraImperfections.none())
    img = r.render_checkerboard((9, 6), 0.2, (-0.8, -0.5), angle_rad=0.1)
    found, corners = cv2.findChessboardCorners(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY), (9, 6))
    assert found
    # The first detected corner lies on a projected inner corner of the board.
    truth = calib.project(np.array([[-0.8 + 0.2 * i * math.cos(0.1) - 0.2 * j * math.sin(0.1),
                                     -0.5 + 0.2 * i * math.sin(0.1) + 0.2 * j * math.cos(0.1),
                                     0.0] for j in range(6) for i in range(9)]))
    d = np.min(np.linalg.norm(truth - corners.reshape(-1, 2)[0], axis=1))
    assert d < 1.0


def test_bad_camera_parameters():
    with pytest.raises(ValueError, match="camera_xyz_m"):
        CameraParams(camera_xyz_m=(0.0, 0.0, 0.1))
    with pytest.raises(ValueError, match="robot_height_m"):
        FrameRenderer(CameraParams().calibration(), Field.lab(), robot_height_m=0.0)
    with pytest.raises(ValueError, match="vignetting"):
        CameraImperfections(vignetting=1.5)
