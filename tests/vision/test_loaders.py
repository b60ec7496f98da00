"""Every loader of outside data behind one error type (vision.errors.InputError), with a
one-line message naming the file and the key: the probes of the reliability issue."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision.calibration import (
    MAX_IMAGE_SIDE_PX,
    CalibrationError,
    CameraCalibration,
)
from vision.colors import DEFAULT_PROFILE, ColorProfile, ColorProfileError
from vision.errors import FrameError, InputError, MissingInputError
from vision.field import Field
from vision.io import (
    POSE_COLUMNS,
    TRUTH_COLUMNS,
    MediaError,
    TableError,
    VideoReader,
    read_image,
    read_poses_csv,
    read_truth_csv,
)
from vision.pipeline import VisionPipeline

CAMERA = CameraCalibration.looking_down(640, 480, 500.0, (0.0, 0.0, 4.0),
                                        dist_coeffs=(-0.2, 0.05, 0.0, 0.0, 0.0))


def _matrix(name: str, rows: int, cols: int, data: str) -> str:
    return (f"{name}: !!opencv-matrix\n   rows: {rows}\n   cols: {cols}\n   dt: d\n"
            f"   data: [ {data} ]\n")


GOOD = ("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
        + _matrix("camera_matrix", 3, 3, "500., 0., 320., 0., 500., 240., 0., 0., 1.")
        + _matrix("dist_coeffs", 1, 5, "0., 0., 0., 0., 0.")
        + _matrix("rvec", 3, 1, "3.14159, 0., 0.")
        + _matrix("tvec", 3, 1, "0., 0., 4."))


def _load(tmp_path, text: str | bytes) -> CameraCalibration:
    path = tmp_path / "calib.yaml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return CameraCalibration.load(path)


def _one_line_error(exc_info, *parts: str) -> str:
    message = str(exc_info.value)
    assert "\n" not in message, message
    for part in parts:
        assert part in message, message
    return message


def test_the_good_file_still_loads(tmp_path):
    calibration = _load(tmp_path, GOOD)
    assert calibration.size == (640, 480)
    assert calibration.field_name is None and calibration.field is None


def test_error_types_share_one_base():
    for error in (CalibrationError, ColorProfileError, MediaError, TableError, FrameError,
                  MissingInputError):
        assert issubclass(error, InputError) and issubclass(error, ValueError)
    assert issubclass(MediaError, OSError) and issubclass(MissingInputError, FileNotFoundError)


@pytest.mark.parametrize(("text", "expected"), [
    (b"", "the file is empty"),
    (bytes(range(256)) * 3, "OpenCV cannot parse it"),
    ("%YAML:1.0\n---\n- 1\n- 2\n", "top level must be a map"),
    ("%YAML:1.0\n---\n", "top level must be a map"),
    (GOOD.replace("500., 240., 0., 0., 1.", "500., 240."), "the header says 3×3 (9 values), "
                                                           "data has 6"),
    (GOOD.replace("image_width: 640", 'image_width: "abc"'), "'image_width': expected an "
                                                              "integer, got the string 'abc'"),
    (GOOD.replace("image_width: 640", "image_width: 640.5"), "'image_width': expected an "
                                                              "integer"),
    (GOOD.replace("image_width: 640", "image_width: 100000"), "'image_width': must be in "
                                                               f"1–{MAX_IMAGE_SIDE_PX}"),
    (GOOD.replace("image_height: 480\n", ""), "missing key 'image_height'"),
    (GOOD.replace("0., 0., 4. ]", ".nan, 0., 4. ]"), "'tvec': data[0]: must be finite"),
    (GOOD.replace("0., 0., 4. ]", "0., 0., .inf ]"), "'tvec': data[2]: must be finite"),
    (GOOD.replace("0., 0., 4. ]", "0., 0., abc ]"), "'tvec'"),
    (GOOD.replace("rvec: !!opencv-matrix\n   rows: 3", "rvec: !!opencv-matrix\n   rows: 1"),
     "'rvec': expected 3×1 or 1×3"),
    (GOOD.replace("   cols: 5\n   dt: d", '   cols: 5\n   dt: "3d"'),
     "one channel"),
    (GOOD.replace("rows: 3\n   cols: 3", "rows: 1000000000\n   cols: 3"), "'camera_matrix': "
                                                                        "rows: must be in"),
    (GOOD.replace(_matrix("tvec", 3, 1, "0., 0., 4."), "tvec: [ 0, 0, 4 ]\n"),
     "'tvec': expected an OpenCV matrix"),
    (GOOD.replace("500., 0., 320.", "5e7, 0., 320."), "camera_matrix: values must be at most"),
    (GOOD.replace("0., 0., 4. ]", "0., 0., 4000. ]"), "tvec: values must be at most"),
    (GOOD.replace("0., 0., 0., 0., 0.", "1e5, 0., 0., 0., 0."), "dist_coeffs: values must be"),
    (GOOD.replace("0., 500., 240.", "3., 500., 240."), "below the diagonal must be 0"),
    (GOOD + "field: hockey\n", "field: must be one of lab, division_a, division_b"),
    (GOOD + "field: 3\n", "'field': expected a string"),
])
def test_bad_calibration_files_raise_one_line_calibration_errors(tmp_path, text, expected):
    with pytest.raises(CalibrationError) as exc_info:
        _load(tmp_path, text)
    _one_line_error(exc_info, "calib.yaml", expected)


@pytest.mark.parametrize(("text", "expected"), [
    # Found by `smallsize fuzz calibration`: OpenCV 5.1's parser loops for ever on this.
    (b'a: [ !!binary AAAA, ".\xc3\xbc", -945299.9655364662 ]\n', "'!!binary', is not read"),
    (GOOD.encode() + b'field: "\xbb\xff"\n', "'field': not UTF-8 text"),
    (GOOD.replace("dt: d", 'dt: "\xb8"', 1).encode("latin-1"), "'camera_matrix': dt: not UTF-8"),
])
def test_fuzz_findings_are_calibration_errors(tmp_path, text, expected):
    with pytest.raises(CalibrationError) as exc_info:
        _load(tmp_path, text)
    _one_line_error(exc_info, "calib.yaml", expected)


def test_missing_files_are_input_errors_and_file_not_found(tmp_path):
    for load in (CameraCalibration.load, ColorProfile.load, read_poses_csv, read_truth_csv):
        with pytest.raises(MissingInputError, match=r"absent\.x: no such file"):
            load(tmp_path / "absent.x")
    with pytest.raises(MediaError, match="no such file"):
        VideoReader(tmp_path / "absent.avi")
    with pytest.raises(MediaError, match="no such file"):
        read_image(tmp_path / "absent.png")


def test_oversized_files_are_refused_before_parsing(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_bytes(b"#" * (2 << 20))
    with pytest.raises(CalibrationError, match="bytes; at most"):
        CameraCalibration.load(path)


def test_calibration_may_name_its_field(tmp_path):
    path = tmp_path / "named.yaml"
    named = CameraCalibration(*[getattr(CAMERA, f) for f in (
        "image_width", "image_height", "camera_matrix", "dist_coeffs", "rvec", "tvec")],
        field_name="division_b")
    named.save(path)
    again = CameraCalibration.load(path)
    assert again == named and again.field == Field.division_b()
    CAMERA.save(path)
    assert "field" not in path.read_text() and CameraCalibration.load(path) == CAMERA


def test_a_camera_below_the_marker_plane_is_a_calibration_error():
    low = CameraCalibration.looking_down(640, 480, 500.0, (0.0, 0.0, 0.1))
    with pytest.raises(CalibrationError, match="not below the camera"):
        VisionPipeline(low, robot_height_m=0.14)


# ------------------------------------------------------------- colour profiles


def _profile_text(tmp_path) -> str:
    path = tmp_path / "p.yaml"
    DEFAULT_PROFILE.save(path)
    return path.read_text()


@pytest.mark.parametrize(("edit", "expected"), [
    (lambda t: "", "the file is empty"),
    (lambda t: "\x00\x01\x02binary\xff", "OpenCV cannot parse it"),
    (lambda t: "%YAML:1.0\n---\n- 1\n", "top level must be a map"),
    (lambda t: t.replace("h_min: 90", 'h_min: "abc"'), "'blue.h_min': expected an integer, "
                                                       "got the string 'abc'"),
    (lambda t: t.replace("h_min: 90", "h_min: .inf"), "'blue.h_min': expected an integer"),
    (lambda t: t.replace("h_min: 90", "h_min: .nan"), "'blue.h_min': expected an integer"),
    (lambda t: t.replace("h_min: 90", "h_min: 1e300"), "'blue.h_min': must be in 0–179"),
    (lambda t: t.replace("h_min: 90", "h_min: 90.5"), "'blue.h_min': expected an integer"),
    (lambda t: t.replace("blue:", "blue: 3\nunused:"), "missing key 'blue'"),
    (lambda t: t.replace("s_min: 100", "s_min: 256"), "'blue.s_min': must be in 0–255"),
])
def test_bad_profiles_raise_one_line_profile_errors(tmp_path, edit, expected):
    path = tmp_path / "bad.yaml"
    path.write_text(edit(_profile_text(tmp_path)))
    with pytest.raises(ColorProfileError) as exc_info:
        ColorProfile.load(path)
    _one_line_error(exc_info, "bad.yaml", expected)


def test_good_profile_round_trips(tmp_path):
    path = tmp_path / "p.yaml"
    DEFAULT_PROFILE.save(path)
    assert ColorProfile.load(path) == DEFAULT_PROFILE


# ------------------------------------------------------------------------ CSV


def _csv(tmp_path, text: str, columns=POSE_COLUMNS) -> object:
    path = tmp_path / "rows.csv"
    path.write_bytes((",".join(columns) + "\n" + text).encode("utf-8", "surrogatepass"))
    return path


@pytest.mark.parametrize(("row", "expected"), [
    ("0,0.0,blue,3,0.5,0.5,0.0,nan\n", "'confidence': 'nan' is not finite"),
    ("0,0.0,blue,3,1e999,0.5,0.0,0.9\n", "'x_m': '1e999' is not finite"),
    ("0,0.0,blue,16,0.5,0.5,0.0,0.9\n", "'robot_id': must be in 0–15"),
    ("-1,0.0,blue,3,0.5,0.5,0.0,0.9\n", "'frame': must be in 0–"),
    ("+-3,0.0,blue,3,0.5,0.5,0.0,0.9\n", "'frame': cannot read '+-3' as an integer"),
    ("1_0,0.0,blue,3,0.5,0.5,0.0,0.9\n", "'frame': cannot read '1_0'"),
    ("9" * 30 + ",0.0,blue,3,0.5,0.5,0.0,0.9\n", "'frame': cannot read"),
    ("0,0.0,blue,3,0.5,0.5,0.0,1.5\n", "'confidence': must be in 0–1"),
    ("0,0.0,blue,3,0.5,0.5,0.0,0.9\x00\n", "'confidence': cannot read"),
    ("0,0.0,blue,3," + "x" * 200_000 + ",0.5,0.0,0.9\n", "not CSV"),
])
def test_bad_pose_cells_raise_table_errors_naming_line_and_column(tmp_path, row, expected):
    with pytest.raises(TableError) as exc_info:
        read_poses_csv(_csv(tmp_path, row))
    _one_line_error(exc_info, "rows.csv", expected)


def test_binary_csv_and_duplicate_truth_rows(tmp_path):
    path = tmp_path / "rows.csv"
    path.write_bytes(b"frame,t_s\n\xff\xfe\x00")
    with pytest.raises(TableError, match="not UTF-8"):
        read_truth_csv(path)
    dup = _csv(tmp_path, "1,0.0,blue,2,0,0,0\n1,0.0,blue,2,0,0,0\n", TRUTH_COLUMNS)
    with pytest.raises(TableError, match=r"rows\.csv:3: a second truth row for frame 1, blue "
                                         r"robot 2 \(the first is on line 2\)"):
        read_truth_csv(dup)


def test_good_rows_read_as_before(tmp_path):
    (row,) = read_poses_csv(_csv(tmp_path, "7,0.1,yellow,15,1.5,-0.25,0.5,1.0\n"))
    assert (row.frame, row.team, row.robot_id, row.confidence) == (7, "yellow", 15, 1.0)
    assert math.isclose(row.x_m, 1.5)


# --------------------------------------------------------------------- frames


@pytest.mark.parametrize("frame", [
    np.zeros((480, 640), np.uint8), np.zeros((480, 640, 3), np.float32),
    np.zeros((1, 1, 3), np.uint8), np.zeros((480, 640, 4), np.uint8), "not an array",
])
def test_bad_frames_are_frame_errors(frame):
    with pytest.raises(FrameError, match="frame"):
        VisionPipeline(None, DEFAULT_PROFILE).process(frame)


def test_a_frame_of_another_size_than_the_calibration_is_a_calibration_error():
    with pytest.raises(CalibrationError, match="640×480"):
        VisionPipeline(CAMERA, DEFAULT_PROFILE).process(np.zeros((48, 64, 3), np.uint8))
