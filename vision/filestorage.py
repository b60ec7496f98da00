"""Reading and writing OpenCV ``FileStorage`` YAML with errors that name the file and key.

Reading goes through :class:`StorageReader`, which turns every way a file can be
unusable into the caller's error type (a subclass of
:class:`vision.errors.InputError`) with a one-line message naming the file and
the key: a missing file, a file larger than :data:`MAX_FILE_BYTES`, base64
data (``!!binary``, on which OpenCV's parser can hang), bytes OpenCV cannot
parse (``cv2.FileStorage`` then raises ``cv2.error`` or ``SystemError``), a top
level that is not a map, a missing key, a string where a number belongs, a
number that is not an integer, NaN or infinite values, a matrix whose header
and data disagree, a matrix of another shape than the key needs or larger than
:data:`MAX_MATRIX_ELEMENTS`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

from vision.errors import InputError, MissingInputError, one_line

MAX_FILE_BYTES = 1 << 20
"""Largest calibration or colour-profile file read, bytes (1 MiB; real ones are < 2 KB)."""

MAX_MATRIX_ELEMENTS = 64
"""Largest matrix read from such a file, elements (rows × cols × channels; 3×3 is 9)."""

_OPENCV_FAILURES = (cv2.error, SystemError, MemoryError, OverflowError, UnicodeError)
"""What OpenCV's FileStorage raises on bytes it cannot parse (SystemError wraps a
cv2.error raised while the constructor ran)."""

_BINARY_TAG = b"!!binary"
"""Base64 data: OpenCV 5.1's YAML parser loops for ever on some of it (a line of 30 or
more characters that is not what OpenCV wrote), so files holding it are refused."""

_Fail = Callable[[str], InputError]
"""Makes the error for one key from a reason."""


class StorageReader:
    """One FileStorage file open for reading; every failure raises ``error``.

    Use as a context manager (``with StorageReader(path, "calibration file", E) as r``),
    then :meth:`integer`, :meth:`matrix`, :meth:`string`, :meth:`has` and :meth:`node`.
    Keys may be dotted (``"blue.h_min"``) to reach into maps.

    Raises:
        vision.errors.MissingInputError: the file does not exist.
        error: the file is too large, not parseable, or its top level is not a map.
    """

    def __init__(self, path: str | Path, what: str,
                 error: type[InputError] = InputError) -> None:
        self.path = Path(path)
        self.what = what
        self.error = error
        p = self.path
        if not p.is_file():
            raise MissingInputError(f"{path}: no such file")
        size = p.stat().st_size
        if size == 0:
            raise error(f"{path}: not a {what} (the file is empty)")
        if size > MAX_FILE_BYTES:
            raise error(f"{path}: not a {what} ({size} bytes; at most {MAX_FILE_BYTES} are "
                        "read)")
        if _BINARY_TAG in p.read_bytes():
            raise error(f"{path}: not a {what} (base64 data, '!!binary', is not read: "
                        "OpenCV's parser can hang on it; write the file without "
                        "FILE_STORAGE_BASE64)")
        try:
            self._fs = cv2.FileStorage(str(p), cv2.FILE_STORAGE_READ)
        except _OPENCV_FAILURES as exc:
            raise error(f"{path}: not a {what} (OpenCV cannot parse it: "
                        f"{_opencv_reason(exc)})") from None
        if not self._fs.isOpened():
            raise error(f"{path}: not a {what} (OpenCV cannot open it as FileStorage)")
        try:
            root = self._fs.root()
            is_map = root.isMap()
        except _OPENCV_FAILURES:
            is_map = False
        if not is_map:
            self.close()
            raise error(f"{path}: not a {what} (the top level must be a map of keys)")

    # -------------------------------------------------------------- lifetime

    def close(self) -> None:
        """Release the FileStorage (idempotent)."""
        fs = getattr(self, "_fs", None)
        if fs is not None:
            fs.release()
            self._fs = None

    def __enter__(self) -> StorageReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ----------------------------------------------------------------- nodes

    def fail(self, key: str, reason: str) -> InputError:
        """The error to raise for ``key`` ("PATH: KEY: REASON")."""
        return self.error(f"{self.path}: '{key}': {reason}")

    def node(self, key: str) -> cv2.FileNode | None:
        """The node at a (dotted) key, None when absent; ``error`` when a parent is not a map."""
        node = None
        parts = key.split(".")
        try:
            node = self._fs.root()
            for i, part in enumerate(parts):
                if not node.isMap():
                    raise self.fail(".".join(parts[:i]), "must be a map")
                node = node.getNode(part)
                if node.empty() or node.isNone():
                    return None
        except _OPENCV_FAILURES as exc:
            raise self.fail(key, f"OpenCV cannot read it ({_opencv_reason(exc)})") from None
        return node

    def has(self, key: str) -> bool:
        """True if the (dotted) key is present."""
        return self.node(key) is not None

    def required(self, key: str) -> cv2.FileNode:
        """The node at ``key``; ``error`` ("missing key 'KEY'") when absent."""
        node = self.node(key)
        if node is None:
            raise self.error(f"{self.path}: missing key '{key}'")
        return node

    def integer(self, key: str, lo: int, hi: int) -> int:
        """An integer in ``lo..hi`` (an integral real such as ``640.`` counts)."""
        return _integer(self.required(key), lo, hi, lambda why: self.fail(key, why))

    def string(self, key: str) -> str:
        """A string value."""
        node = self.required(key)
        if not node.isString():
            raise self.fail(key, f"expected a string, got {_describe(node)}")
        return _text(node, lambda why: self.fail(key, why))

    def matrix(self, key: str, shapes: tuple[tuple[int, int], ...]) -> np.ndarray:
        """A finite float64 ``!!opencv-matrix`` of one of ``shapes`` (rows, cols)."""
        node = self.required(key)
        return _matrix(node, shapes, lambda why: self.fail(key, why))


def open_for_writing(path: str | Path) -> cv2.FileStorage:
    """An open FileStorage for writing; OSError naming the file when it cannot be written."""
    try:
        fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    except _OPENCV_FAILURES as exc:
        raise OSError(f"{path}: cannot write ({_opencv_reason(exc)})") from None
    if not fs.isOpened():
        raise OSError(f"{path}: cannot write")
    return fs


# ------------------------------------------------------------------ helpers


def _opencv_reason(exc: BaseException) -> str:
    """The useful part of what OpenCV said (SystemError hides the cv2.error in __cause__)."""
    inner = exc.__cause__ or exc.__context__
    if isinstance(exc, SystemError) and inner is not None:
        exc = inner
    if isinstance(exc, cv2.error):
        err, func = str(getattr(exc, "err", "") or ""), str(getattr(exc, "func", "") or "")
        # Parse errors put "FILE(LINE): what" where the function name usually goes.
        where = re.match(r"^.*\((\d+)\): (.*)$", func, re.DOTALL)
        if where:
            message = f"line {where[1]}: {where[2]}"
        elif getattr(exc, "code", None) == cv2.Error.StsAssert:  # an assertion, e.g. "buf"
            message = "not YAML, XML or JSON text that OpenCV reads"
        else:
            message = err or str(exc)
    else:
        message = str(exc)
    return one_line(message, 120) or type(exc).__name__


def _describe(node: cv2.FileNode) -> str:
    """What a node holds, for messages."""
    try:
        if node.isString():
            return f"the string {one_line(repr(node.string()), 60)}"
        if node.isInt() or node.isReal():
            return f"the number {node.real()!r}"
        if node.isSeq():
            return f"a list of {node.size()}"
        if node.isMap():
            return "a map"
    except _OPENCV_FAILURES:
        pass
    return "an unreadable value"


def _text(node: cv2.FileNode, fail: _Fail) -> str:
    """A string node's text; ``fail`` when it is not UTF-8."""
    try:
        return node.string()
    except UnicodeError:
        raise fail("not UTF-8 text") from None


def _number(node: cv2.FileNode, fail: _Fail) -> float:
    if not (node.isInt() or node.isReal()):
        raise fail(f"expected a number, got {_describe(node)}")
    value = float(node.real())
    if not math.isfinite(value):
        raise fail(f"must be finite, got {value!r}")
    return value


def _integer(node: cv2.FileNode, lo: int, hi: int, fail: _Fail) -> int:
    if not (node.isInt() or node.isReal()):
        raise fail(f"expected an integer, got {_describe(node)}")
    value = float(node.real())
    if not math.isfinite(value) or value != math.floor(value):
        raise fail(f"expected an integer, got {value!r}")
    if not lo <= value <= hi:
        raise fail(f"must be in {lo}–{hi}, got {value:g}")
    return int(value)


def _matrix(node: cv2.FileNode, shapes: tuple[tuple[int, int], ...],
            fail: _Fail) -> np.ndarray:
    wanted = " or ".join(f"{r}×{c}" for r, c in shapes)
    if not node.isMap() or not all(_has(node, k) for k in ("rows", "cols", "dt", "data")):
        raise fail(f"expected an OpenCV matrix ({wanted}: !!opencv-matrix with rows, cols, "
                   f"dt, data), got {_describe(node)}")
    rows = _integer(node.getNode("rows"), 0, MAX_MATRIX_ELEMENTS,
                    lambda why: fail(f"rows: {why}"))
    cols = _integer(node.getNode("cols"), 0, MAX_MATRIX_ELEMENTS,
                    lambda why: fail(f"cols: {why}"))
    dt = node.getNode("dt")
    if not dt.isString():
        raise fail(f"dt: expected a type string such as 'd', got {_describe(dt)}")
    code = _text(dt, lambda why: fail(f"dt: {why}")).strip()
    channels = int(code[0]) if len(code) == 2 and code[0] in "1234" else 1
    if code[-1:] not in tuple("ucwsifdh") or len(code) not in (1, 2):
        raise fail(f"dt: expected one of u c w s i f d h (optionally after a channel "
                   f"count), got {one_line(repr(code), 40)}")
    if channels != 1:
        raise fail(f"must have one channel, dt says {channels}")
    if (rows, cols) not in shapes:
        raise fail(f"expected {wanted}, the header says {rows}×{cols}")
    data = node.getNode("data")
    if data.isSeq():
        if data.size() != rows * cols:
            raise fail(f"the header says {rows}×{cols} ({rows * cols} values), data has "
                       f"{data.size()}")
        for i in range(data.size()):
            _number(data.at(i), lambda why, i=i: fail(f"data[{i}]: {why}"))
    try:
        mat = node.mat()
    except _OPENCV_FAILURES as exc:
        raise fail(f"OpenCV cannot read the matrix ({_opencv_reason(exc)})") from None
    if mat is None:
        raise fail("OpenCV cannot read the matrix")
    arr = np.asarray(mat, dtype=np.float64)
    if arr.ndim == 1:  # OpenCV hands a single column or row back as a vector
        arr = arr.reshape(rows, cols)
    if arr.shape != (rows, cols):
        raise fail(f"expected {wanted}, OpenCV read {'×'.join(map(str, arr.shape))}")
    if not np.all(np.isfinite(arr)):
        raise fail("values must be finite (no NaN or inf)")
    return arr


def _has(node: cv2.FileNode, key: str) -> bool:
    sub = node.getNode(key)
    return not (sub.empty() or sub.isNone())
