"""The one error type of vision's loaders: outside data that cannot be used.

Every reader of outside data in :mod:`vision` — calibration YAML
(:class:`vision.calibration.CalibrationError`), colour-profile YAML
(:class:`vision.colors.ColorProfileError`), images and videos
(:class:`vision.io.MediaError`), pose and truth CSV
(:class:`vision.io.TableError`), frames handed to the pipeline
(:class:`FrameError`) — raises a subclass of :class:`InputError` for any
input it cannot use, whatever is wrong with it: a missing file
(:class:`MissingInputError`), bytes OpenCV cannot parse, a plain list where a
map belongs, wrong shapes, strings for numbers, NaN or infinite values, sizes
beyond the documented limits, missing keys. The message is one line that
names the file and, where there is one, the key, line or column.

``InputError`` is a ``ValueError`` (so existing ``except ValueError`` keeps
working); :class:`MissingInputError` is also a ``FileNotFoundError`` and
:class:`vision.io.MediaError` also an ``OSError``, as they were before. A
command line catches ``InputError``, prints ``str(exc)`` and exits 2.
"""

from __future__ import annotations

__all__ = ["FrameError", "InputError", "MissingInputError"]


class InputError(ValueError):
    """Outside data (a file, a frame, a value read from one) that cannot be used."""


class MissingInputError(InputError, FileNotFoundError):
    """An input file that does not exist ("PATH: no such file")."""


class FrameError(InputError):
    """An image handed to the pipeline that is not an H × W × 3 uint8 BGR frame of a
    usable size (or not the calibration's size)."""


def one_line(text: object, limit: int = 200) -> str:
    """``text`` on one line (whitespace runs become one space), at most ``limit`` characters:
    for quoting what OpenCV or a parser said inside an error message."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 1] + "…"
