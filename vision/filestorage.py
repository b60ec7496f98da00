"""Opening OpenCV ``FileStorage`` YAML files with errors that name the file."""

from __future__ import annotations

from pathlib import Path

import cv2


def open_for_reading(path: str | Path, what: str,
                     error: type[Exception] = ValueError) -> cv2.FileStorage:
    """An open FileStorage for reading; OSError when the file is missing, ``error``
    ("PATH: not a WHAT") when OpenCV cannot parse it."""
    p = Path(path)
    if not p.is_file():
        raise OSError(f"{path}: no such file")
    try:
        fs = cv2.FileStorage(str(p), cv2.FILE_STORAGE_READ)
    except cv2.error as exc:
        raise error(f"{path}: not a {what} ({exc.msg.strip()})") from None
    if not fs.isOpened():
        raise error(f"{path}: not a {what}")
    return fs


def open_for_writing(path: str | Path) -> cv2.FileStorage:
    """An open FileStorage for writing; OSError naming the file when it cannot be written."""
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    if not fs.isOpened():
        raise OSError(f"{path}: cannot write")
    return fs
