"""Fuzz targets of vision's readers of outside data: Hypothesis strategies and checks.

Needs Hypothesis (the ``test`` extra); nothing else in :mod:`vision` imports this
module. A :class:`FuzzTarget` pairs a strategy of inputs with a check that feeds
one input to a reader and what comes after it; the contract is that the check
succeeds or raises one of ``allowed`` (here always :class:`vision.errors.InputError`);
any other exception is a crash, and so is an ``AssertionError`` of a check that
sees a wrong result (frames of a video neither handed on nor counted).

Targets (:data:`VISION_TARGETS`):

* ``calibration`` — calibration YAML (:meth:`vision.calibration.CameraCalibration.load`,
  then a pipeline built on it and points projected): valid files with keys dropped
  or replaced by other values, matrices with other headers, shapes and values,
  plain lists, raw bytes, byte-level mutations.
* ``colors`` — colour-profile YAML (:meth:`vision.colors.ColorProfile.load`), the same way.
* ``video`` — video files (:class:`vision.io.VideoReader`, every frame read): small
  FFV1 and MJPG videos truncated, with bytes flipped, overwritten, inserted or
  deleted, and random bytes; the counts must add up.
* ``frames`` — arrays handed to :class:`vision.pipeline.VisionPipeline` (random shapes
  and types, noise, scenes of marker-coloured dots), calibrated and not.
* ``csv`` — pose and truth CSV (:func:`vision.io.read_poses_csv`,
  :func:`vision.io.read_truth_csv`, then :func:`vision.evaluate.evaluate`): headers
  reordered or missing columns, cells of every kind, quotes, NUL bytes, long cells,
  raw bytes.

``smallsize fuzz`` (:mod:`experiments.fuzz`, :mod:`experiments.cli.fuzz`) runs them
for a time; ``tests/vision/test_fuzz_inputs.py`` runs a bounded number of each.
"""

from __future__ import annotations

import contextlib
import math
import random
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from hypothesis import strategies as st

from vision.errors import InputError

__all__ = ["KIND", "SEED", "VISION_TARGETS", "FuzzTarget", "Gen"]


@dataclass(frozen=True)
class FuzzTarget:
    """One reader of outside data under fuzzing.

    Attributes:
        name: the command-line name.
        help: one line for ``smallsize fuzz --help``.
        inputs: builds the Hypothesis strategy of inputs (called once, lazily).
        check: runs one input; ``workdir`` is a scratch folder for files.
        allowed: the error types the contract allows.
        to_bytes: an input as the bytes of a file (what a crash saves).
        suffix: the extension of that file (".yaml", ".avi", ...).
    """

    name: str
    help: str
    inputs: Callable[[], st.SearchStrategy[Any]]
    check: Callable[[Any, Path], None]
    allowed: tuple[type[BaseException], ...]
    to_bytes: Callable[[Any], bytes]
    suffix: str


# ------------------------------------------------------------------ generation
#
# Hypothesis draws a few choices per input (what kind of input, which parts to break,
# a seed); the details come from a random.Random seeded by the draw. Every Hypothesis
# draw costs ~0.1 ms, so a byte-by-byte strategy would try ~50 inputs a second; this
# way thousands a second are possible, and every input is still a pure function of
# the drawn choices (repeatable, and shrinking moves towards simpler choices).

SEED = st.integers(0, 2 ** 32 - 1)
"""The seed of an input's details."""
KIND = st.integers(0, 19)
"""What kind of input (one in twenty: raw bytes, ...)."""
_MASK = st.integers(0, 2 ** 16 - 1)


class Gen(random.Random):
    """The details of one input, from its seed."""

    def chance(self, p: float) -> bool:
        return self.random() < p

    def mutate(self, base: bytes, max_ops: int = 4) -> bytes:
        """``base`` after 1..``max_ops`` byte edits: flips, truncation, deleted, inserted
        or overwritten runs (positions anywhere, half of them in the middle half)."""
        data = bytearray(base)
        for _ in range(self.randint(1, max_ops)):
            n = len(data)
            op = self.choice(("flip", "flip", "flip", "truncate", "delete", "insert",
                              "overwrite")) if n else "insert"
            pos = self.randrange(max(1, n)) if self.chance(0.5) else (
                n // 4 + self.randrange(max(1, n // 2)))
            if op == "flip":
                data[min(pos, n - 1)] ^= self.randint(1, 255)
            elif op == "truncate":
                del data[pos:]
            elif op == "delete":
                del data[pos:pos + self.randint(1, 64)]
            elif op == "insert":
                data[pos:pos] = self.randbytes(self.randint(1, 32))
            else:
                chunk = self.randbytes(self.randint(1, 64))
                data[pos:pos + len(chunk)] = chunk
        return bytes(data)

    def text(self, max_size: int) -> str:
        pool = "abcxyz019 ,.:;-+_[]{}()\"'\\\t\n#%&*!|>?/@éü€\u0000\u2028\ufeff"
        return "".join(self.choice(pool) for _ in range(self.randint(0, max_size)))

    def float_text(self) -> str:
        return repr(self.choice((self.uniform(-1e6, 1e6), self.uniform(-2, 2),
                                 float(f"1e{self.randint(-330, 330)}"),
                                 -float(f"1e{self.randint(-5, 310)}"),
                                 math.nan, math.inf, -math.inf, 0.0, -0.0, 5e-324)))

    # -- YAML (OpenCV FileStorage)

    YAML_WORDS = ("0", "-1", "1e400", "-1e400", ".nan", ".inf", "-.inf", "nan", "inf",
                  "1e308", "1e-320", "179769313486231570814527423731704356798070567525844",
                  '"abc"', "abc", '""', "''", "~", "null", "true", "0x10", "1.5", "640.",
                  "[]", "{}", "[ 1, 2 ]", "{ a: 1 }", "!!opencv-matrix", "-", ":", "&a", "*a",
                  '"\\x00"', "[ [ 1 ], [ 2 ] ]", "!!binary AAAA", "|\n  text", "%YAML:1.0")

    def yaml_scalar(self) -> str:
        kind = self.randrange(5)
        if kind == 0:
            return str(self.randint(-10, 10_000))
        if kind == 1:
            return self.float_text()
        if kind == 2:
            return '"' + self.text(12).replace('"', "") + '"'
        return self.choice(self.YAML_WORDS)

    def yaml_number(self, good: float) -> str:
        kind = self.randrange(10)
        if kind < 6:
            return repr(float(good))
        if kind < 8:
            return repr(self.uniform(-1e6, 1e6))
        return self.yaml_scalar()

    def yaml_matrix(self, values: tuple[float, ...], rows: int, cols: int) -> str:
        """An ``!!opencv-matrix`` block, mostly right, sometimes another header or data."""
        if self.chance(0.2):
            rows = self.choice((0, 1, 2, 3, 4, 5, 10 ** 9, -3, 65536))
            cols = self.choice((0, 1, 2, 3, 4, 5, 10 ** 9, -3))
        dt = "d" if self.chance(0.8) else self.choice(
            ("f", "i", "u", "3d", "2f", "x", "", "dd", "9d", '"d"', "1d"))
        cells = [self.yaml_number(v) for v in values]
        if self.chance(0.15):
            cells = [self.yaml_number(1.0) for _ in range(self.randint(0, 12))]
        header_rows = str(rows) if self.chance(0.9) else self.yaml_scalar()
        lines = [" !!opencv-matrix", f"   rows: {header_rows}", f"   cols: {cols}",
                 f"   dt: {dt}", f"   data: [ {', '.join(cells)} ]"]
        if self.chance(0.08):  # a key of the header left out
            del lines[self.randint(1, 4)]
        return "\n".join(lines)

    # -- CSV

    CSV_WORDS = ("", "0", "1", "-1", "15", "16", "3.5", "nan", "inf", "-inf", "1e999", "1e308",
                 "99999999999999999999999", "1_0", "+-3", "0x10", " 7 ", "blue", "yellow", "red",
                 "Blue", '"1,2"', '"a\nb"', '"', "\x00", "١", "0.5", "1.0000001", "-0", "1e-400",
                 "٣", '""', "\ufeff1")

    def csv_cell(self) -> str:
        kind = self.randrange(4)
        if kind == 0:
            return self.text(8)
        if kind == 1:
            return self.float_text()
        if kind == 2:
            return str(self.randint(-(10 ** 25), 10 ** 25))
        return self.choice(self.CSV_WORDS)

    # -- TOML

    TOML_WORDS = ("0", "-1", "1e400", "nan", "inf", "-inf", "1e308", "true", '"abc"', "[]",
                  "[1, 2]", "{}", "{ a = 1 }", "0x10", "99999999999999999999", "1979-05-27",
                  "[[1], [2]]", '"\\u0000"', "-0.0", "5e-324", "+inf", "0o17", "1_000")

    def toml_value(self) -> str:
        kind = self.randrange(3)
        if kind == 0:
            return repr(self.uniform(-1e6, 1e6))
        if kind == 1:
            return str(self.randint(-(10 ** 6), 10 ** 6))
        return self.choice(self.TOML_WORDS)


def _files_in(workdir: Path, name: str, data: bytes) -> Path:
    path = workdir / name
    path.write_bytes(data)
    return path


# ------------------------------------------------------------- calibration YAML

_GOOD_CALIBRATION = {
    "image_width": 160, "image_height": 120,
    "camera_matrix": ((500.0, 0.0, 80.0, 0.0, 500.0, 60.0, 0.0, 0.0, 1.0), 3, 3),
    "dist_coeffs": ((-0.2, 0.05, 0.0005, -0.0003, 0.0), 1, 5),
    "rvec": ((math.pi, 0.0, 0.0), 3, 1),
    "tvec": ((0.1, -0.05, 4.0), 3, 1),
}


@st.composite
def calibration_yaml(draw: st.DrawFn) -> bytes:
    """Calibration files: right, or with keys missing, replaced, misshapen or out of range
    (a bit of the drawn mask per key breaks it); plain lists and scalars; raw bytes; all
    of these with byte edits."""
    kind, broken, g = draw(KIND), draw(_MASK), Gen(draw(SEED))
    if kind == 0:
        return g.randbytes(g.randint(0, 600))
    if kind == 1:
        items = [g.yaml_scalar() for _ in range(g.randint(0, 6))]
        return ("%YAML:1.0\n---\n" + "".join(f"- {v}\n" for v in items)).encode()
    lines = [g.choice(("%YAML:1.0\n---", "%YAML 1.2\n---", "---", ""))]
    for i, (key, value) in enumerate(_GOOD_CALIBRATION.items()):
        if not (broken >> i) & 1:
            lines.append(f"{key}: {value}" if isinstance(value, int) else
                         f"{key}:{_good_matrix(*value)}")
            continue
        choice = g.randrange(4)
        if choice == 0:
            continue  # missing
        if choice == 1:
            lines.append(f"{key}: {g.yaml_scalar()}")
        elif isinstance(value, int):
            lines.append(f"{key}: {g.choice((-5, 0, 1, 2, 40000, 32768, 32769, 10 ** 12))}")
        else:
            lines.append(f"{key}:{g.yaml_matrix(*value)}")
    if (broken >> 6) & 1:
        lines.append(f"field: {g.choice(('lab', 'division_b', 'division_a'))}"
                     if g.chance(0.5) else f"field: {g.yaml_scalar()}")
    if (broken >> 7) & 1:  # a key twice, or an unknown one
        lines.append(g.choice(lines[1:] or ["x: 1"]) if g.chance(0.5) else
                     f"{g.text(6).strip() or 'k'}: {g.yaml_scalar()}")
    data = ("\n".join(lines) + "\n").encode("utf-8", "surrogatepass")
    if kind >= 15:
        data = g.mutate(data)
    return data


def _good_matrix(values: tuple[float, ...], rows: int, cols: int) -> str:
    return (f" !!opencv-matrix\n   rows: {rows}\n   cols: {cols}\n   dt: d\n"
            f"   data: [ {', '.join(repr(v) for v in values)} ]")


def _check_calibration(data: bytes, workdir: Path) -> None:
    from vision.calibration import CameraCalibration
    from vision.pipeline import VisionPipeline

    calibration = CameraCalibration.load(_files_in(workdir, "calibration.yaml", data))
    VisionPipeline(calibration)
    w, h = calibration.size
    grid = np.array([[0.0, 0.0], [w - 1.0, h - 1.0], [w / 2.0, h / 2.0]])
    calibration.pixels_to_plane(grid, 0.14)
    calibration.project(np.array([[0.0, 0.0, 0.0], [1.0, -1.0, 0.14]]))


# --------------------------------------------------------------- colour profiles

_HSV_GOOD = {"blue": (90, 130, 100, 255, 70, 255), "yellow": (21, 38, 110, 255, 110, 255),
             "pink": (140, 178, 80, 255, 110, 255), "green": (40, 88, 90, 255, 170, 255),
             "orange": (3, 20, 130, 255, 120, 255)}
_HSV_KEYS = ("h_min", "h_max", "s_min", "s_max", "v_min", "v_max")


@st.composite
def profile_yaml(draw: st.DrawFn) -> bytes:
    """Colour-profile files: right, or with colours or keys missing, values replaced, out
    of range or not integers, colours that are not maps (a bit of the drawn mask per
    colour breaks it); raw bytes; byte edits."""
    kind, broken, g = draw(KIND), draw(_MASK), Gen(draw(SEED))
    if kind == 0:
        return g.randbytes(g.randint(0, 600))
    if kind == 1:
        items = [g.yaml_scalar() for _ in range(g.randint(0, 6))]
        return ("%YAML:1.0\n---\n" + "".join(f"- {v}\n" for v in items)).encode()
    lines = ["%YAML:1.0", "---", 'color_space: "OpenCV HSV 8-bit"']
    for i, (color, values) in enumerate(_HSV_GOOD.items()):
        bad = (broken >> i) & 1
        if bad and g.chance(0.15):
            continue  # missing
        if bad and g.chance(0.15):
            lines.append(f"{color}: {g.yaml_scalar()}")
            continue
        lines.append(f"{color}:")
        for key, value in zip(_HSV_KEYS, values, strict=True):
            if bad and g.chance(0.1):
                continue
            text = str(value)
            if bad and g.chance(0.3):
                text = str(g.randint(-300, 300)) if g.chance(0.5) else g.yaml_scalar()
            lines.append(f"   {key}: {text}")
    data = ("\n".join(lines) + "\n").encode("utf-8", "surrogatepass")
    if kind >= 15:
        data = g.mutate(data)
    return data


def _check_profile(data: bytes, workdir: Path) -> None:
    from vision.colors import COLOR_NAMES, ColorProfile

    profile = ColorProfile.load(_files_in(workdir, "profile.yaml", data))
    hsv = np.array([[0, 0, 0], [90, 128, 200], [179, 255, 255]], np.uint8)
    for color in COLOR_NAMES:
        profile.range_of(color).contains(hsv)


# ------------------------------------------------------------------------ video

VIDEO_SIZE = (64, 48)
"""Frame size of the base videos, px (width, height)."""


@cache
def base_videos() -> dict[str, bytes]:
    """Small videos to mutate: lossless FFV1 and MJPG, 12 frames of a noisy moving square
    (made once per process)."""
    w, h = VIDEO_SIZE
    rng = np.random.default_rng(7)
    frames = []
    for k in range(12):
        img = np.full((h, w, 3), (40, 110, 35), np.uint8)
        cv2.rectangle(img, (4 + 3 * k, 10), (14 + 3 * k, 20), (0, 128, 255), -1)
        noise = rng.integers(-6, 7, img.shape)
        frames.append(np.clip(img.astype(np.int16) + noise, 0, 255).astype(np.uint8))
    out = {}
    with tempfile.TemporaryDirectory(prefix="smallsize-fuzz-video-") as tmp:
        for fourcc in ("FFV1", "MJPG"):
            path = Path(tmp) / f"base-{fourcc}.avi"
            writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), 30.0, (w, h))
            if not writer.isOpened():
                continue
            for f in frames:
                writer.write(f)
            writer.release()
            out[fourcc] = path.read_bytes()
    if not out:
        raise RuntimeError("cannot write an FFV1 or MJPG video with this OpenCV")
    return out


@st.composite
def video_file(draw: st.DrawFn) -> bytes:
    """Video files: a base video with 1–6 byte edits (most), truncated, a RIFF header
    with random bytes, or random bytes."""
    kind, which, g = draw(KIND), draw(st.booleans()), Gen(draw(SEED))
    videos = base_videos()
    base = videos[sorted(videos)[int(which) % len(videos)]]
    if kind == 0:
        return g.randbytes(g.randint(0, 2000))
    if kind == 1:
        return base[: g.randint(0, len(base))]
    if kind == 2:
        return b"RIFF" + g.randbytes(g.randint(0, 400))
    return g.mutate(base, max_ops=6)


def _check_video(data: bytes, workdir: Path) -> None:
    from vision.io import VideoReader

    reader = VideoReader(_files_in(workdir, "video.avi", data))
    indices = []
    for index, t_s, frame in reader:
        assert frame.shape == (reader.height, reader.width, 3) and frame.dtype == np.uint8
        assert math.isclose(t_s, index / reader.fps)
        indices.append(index)
    counts = reader.counts
    assert indices == sorted(set(indices)), "frame indices must increase"
    assert counts.used == len(indices), (counts, len(indices))
    if reader.frame_count:
        assert counts.total == reader.frame_count, (counts, reader.frame_count)
    assert 0.0 <= counts.bad_share <= 1.0


# ----------------------------------------------------------------------- frames

_FRAME_W, _FRAME_H = 160, 120


@cache
def _frame_calibration() -> Any:
    from vision.calibration import CameraCalibration

    return CameraCalibration.looking_down(_FRAME_W, _FRAME_H, 500.0, (0.1, -0.05, 4.0),
                                          dist_coeffs=(-0.2, 0.05, 0.0005, -0.0003, 0.0))


@cache
def _pipeline(mode: str) -> Any:
    """One pipeline per mode with fixed colours (built once: its size filter and maps)."""
    from vision.colors import DEFAULT_PROFILE
    from vision.pipeline import VisionPipeline

    calibration = None if mode == "none" else _frame_calibration()
    return VisionPipeline(calibration, DEFAULT_PROFILE,
                          undistort="points" if mode == "none" else mode)


_MARKER_BGR = ((220, 120, 20), (20, 220, 240), (180, 60, 255), (70, 230, 80), (0, 128, 255),
               (255, 255, 255), (0, 0, 0))
_MODES = st.sampled_from(("points", "points", "frame", "none"))
_AUTO = st.integers(0, 15)


@st.composite
def frame_case(draw: st.DrawFn) -> tuple[np.ndarray, str, bool]:
    """(array, mode, automatic colours): frames of the calibration's size (most) with
    noise, or dots of marker colours on a carpet; other shapes, dtypes and NaNs; mode
    "points", "frame" or "none" (no calibration); automatic colours 1 in 16."""
    kind, mode, auto = draw(st.integers(0, 9)), draw(_MODES), draw(_AUTO) == 0
    rng = np.random.default_rng(draw(SEED))
    if kind == 0:
        shape = tuple(int(v) for v in rng.integers(0, 70, int(rng.integers(0, 5))))
        dtype = rng.choice(["uint8", "uint16", "int8", "float32", "float64", "bool"])
        arr = (rng.random(shape) * 300).astype(dtype)
        if arr.dtype.kind == "f" and arr.size:
            arr.flat[0] = np.nan
    elif kind == 1:
        h, w = (int(v) for v in rng.integers(1, 200, 2))
        arr = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    else:
        arr = np.empty((_FRAME_H, _FRAME_W, 3), np.uint8)
        arr[:] = (40, 110, 35) if kind > 4 else rng.integers(0, 256, 3)
        for _ in range(int(rng.integers(0, 40))):
            c = _MARKER_BGR[int(rng.integers(0, len(_MARKER_BGR)))]
            centre = (int(rng.integers(-5, _FRAME_W + 5)), int(rng.integers(-5, _FRAME_H + 5)))
            cv2.circle(arr, centre, int(rng.integers(1, 9)), c, -1)
        if kind == 2:
            arr = rng.integers(0, 256, arr.shape, dtype=np.uint8)
        elif kind == 3:
            arr = np.clip(arr.astype(np.int16) + rng.integers(-40, 41, arr.shape), 0,
                          255).astype(np.uint8)
    return arr, mode, auto


def _check_frame(case: tuple[np.ndarray, str, bool], workdir: Path) -> None:
    from vision.pipeline import VisionPipeline

    arr, mode, auto = case
    if auto:  # automatic colours: a pipeline of its own (it keeps the first frame's profile)
        calibration = None if mode == "none" else _frame_calibration()
        pipe = VisionPipeline(calibration, None, undistort="points" if mode == "none" else mode)
    else:
        pipe = _pipeline(mode)
    det = pipe.process(arr)
    assert det.rejected_robots >= 0 and det.rejected_balls >= 0


def _frame_bytes(case: tuple[np.ndarray, str, bool]) -> bytes:
    import io

    arr, mode, auto = case
    buf = io.BytesIO()
    np.savez(buf, frame=arr, mode=np.array(mode), auto=np.array(auto))
    return buf.getvalue()


# -------------------------------------------------------------------------- CSV


def _good_cell(column: str, row: int, key: int) -> str:
    return {"frame": str(row), "t_s": f"{row / 60.0:.6f}", "team": ("blue", "yellow")[key % 2],
            "robot_id": str(key % 16), "x_m": "0.5", "y_m": "-0.25", "theta_rad": "1.0",
            "confidence": "0.9"}.get(column, "x")


@st.composite
def csv_file(draw: st.DrawFn) -> bytes:
    """Pose/truth CSV files: headers right, reordered, short of a column or with extras;
    rows of good cells with some replaced by anything, short or long rows, repeated keys,
    very long cells, CR/LF variations; raw bytes; byte edits."""
    from vision.io import POSE_COLUMNS

    kind, broken, g = draw(KIND), draw(_MASK), Gen(draw(SEED))
    if kind == 0:
        return g.randbytes(g.randint(0, 600))
    columns = list(POSE_COLUMNS)
    if broken & 1:
        g.shuffle(columns)
    if broken & 2 and g.chance(0.5):
        del columns[g.randrange(len(columns))]
    if broken & 4 and g.chance(0.5):
        columns.insert(g.randint(0, len(columns)),
                       g.choice(("note", "", " frame ", "x_m", "\ufeffframe", g.text(5))))
    lines = [",".join(columns)]
    bad_cells = 0.0 if broken & 8 else 0.15
    for row in range(g.randint(0, 6)):
        key = g.randint(0, 40)
        cells = [g.csv_cell() if g.chance(bad_cells) else
                 _good_cell(c, row if key else 0, key) for c in columns]
        if g.chance(0.1):
            cells = cells[: g.randint(0, len(cells))]
        if g.chance(0.1):
            cells.append(g.csv_cell())
        lines.append(",".join(cells))
    if broken & 16 and g.chance(0.2):
        lines.append("x" * 140_000)  # beyond the csv module's field limit
    text = g.choice(("\n", "\r\n", "\r")).join(lines) + "\n"
    data = text.encode("utf-8", "surrogatepass")
    if kind >= 16:
        data = g.mutate(data)
    return data


def _check_csv(data: bytes, workdir: Path) -> None:
    from vision.evaluate import evaluate, format_report
    from vision.io import read_poses_csv, read_truth_csv

    path = _files_in(workdir, "table.csv", data)
    poses = truth = None
    with contextlib.suppress(InputError):
        poses = read_poses_csv(path)
    with contextlib.suppress(InputError):
        truth = read_truth_csv(path)
    if poses is not None and truth is not None:
        format_report(evaluate(poses, truth))
    if poses is None or truth is None:
        raise InputError("not both readable")  # the allowed outcome, counted as such


# ------------------------------------------------------------------- the targets


def _identity(data: bytes) -> bytes:
    return data


VISION_TARGETS: dict[str, FuzzTarget] = {t.name: t for t in (
    FuzzTarget("calibration", "calibration YAML (CameraCalibration.load, then a pipeline)",
               calibration_yaml, _check_calibration, (InputError,), _identity, ".yaml"),
    FuzzTarget("colors", "colour-profile YAML (ColorProfile.load)", profile_yaml,
               _check_profile, (InputError,), _identity, ".yaml"),
    FuzzTarget("video", "video files, truncated and corrupted (VideoReader)", video_file,
               _check_video, (InputError,), _identity, ".avi"),
    FuzzTarget("frames", "arrays handed to VisionPipeline.process", frame_case,
               _check_frame, (InputError,), _frame_bytes, ".npz"),
    FuzzTarget("csv", "pose and truth CSV (read_poses_csv, read_truth_csv, evaluate)",
               csv_file, _check_csv, (InputError,), _identity, ".csv"),
)}
"""The vision targets by name."""
