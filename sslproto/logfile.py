"""SSL log files: the league's recording format for vision, referee and tracker packets.

Layout (all integers big-endian, as the league's log tools write and read it)::

    header   "SSL_LOG_FILE" (12 bytes ASCII)  int32 version = 1
    record   int64 receive time (ns since the unix epoch)  int32 message type
             int32 payload size (bytes)  payload
    ...

A ``.gz`` file is the gzip of the whole file. Message types (:class:`MessageType`):
0 blank (ignore), 1 unknown, 2 SSL-Vision 2010 (legacy), 3 referee 2013
(``Referee``), 4 SSL-Vision 2014 (``SSL_WrapperPacket``), 5 tracker 2020
(``TrackerWrapperPacket``), 6 index 2021.

An *indexed* file ends with one index record (receive time 0, type 6) whose payload is
the int64 file offset of every record before it, then an int64 byte count from the start
of the index record to the end of the file, then the 7 ASCII bytes ``INDEXED``; a reader
finds the index from the file's last 15 bytes (:func:`read_index`).

:class:`LogWriter` writes to a temporary file beside its target and renames it onto the
target on close (nothing half-written under the target's name); :class:`LogReader`
streams the records (the file is never loaded whole); a truncated last record is skipped
and reported (:attr:`LogReader.truncated`); :func:`decode` turns a record's payload into
its message.
"""

from __future__ import annotations

import contextlib
import enum
import gzip
import io
import os
import struct
import tempfile
import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from google.protobuf.message import DecodeError, Message

from sslproto.ssl_gc_referee_message_pb2 import Referee
from sslproto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket
from sslproto.ssl_vision_wrapper_tracked_pb2 import TrackerWrapperPacket

MAGIC = b"SSL_LOG_FILE"
VERSION = 1
FILE_HEADER = struct.Struct(">12si")
"""The file header: magic and version (16 bytes)."""
RECORD_HEADER = struct.Struct(">qii")
"""A record header: receive time ns, message type, payload size (16 bytes)."""
INDEX_MARKER = b"INDEXED"
INDEX_TRAILER = struct.Struct(">q7s")
"""The last 15 bytes of an indexed file: the index record's length and the marker."""
GZIP_MAGIC = b"\x1f\x8b"
_CHUNK_BYTES = 1 << 20


class MessageType(enum.IntEnum):
    """What a record holds (the league's numbering)."""

    BLANK = 0
    UNKNOWN = 1
    SSL_VISION_2010 = 2
    SSL_REFBOX_2013 = 3
    SSL_VISION_2014 = 4
    SSL_VISION_TRACKER_2020 = 5
    SSL_INDEX_2021 = 6


MESSAGE_CLASSES: dict[MessageType, type[Message]] = {
    MessageType.SSL_REFBOX_2013: Referee,
    MessageType.SSL_VISION_2014: SSL_WrapperPacket,
    MessageType.SSL_VISION_TRACKER_2020: TrackerWrapperPacket,
}
"""The message class of each type :func:`decode` parses."""


class LogFormatError(ValueError):
    """Not an SSL log file, an unsupported version, or a corrupt record; one line."""


class LogDecodeError(ValueError):
    """A record whose payload cannot be turned into a message; one line."""


def type_name(message_type: int) -> str:
    """``"SSL_VISION_2014"`` for 4; ``"TYPE_42"`` for a number the league has not named."""
    try:
        return MessageType(message_type).name
    except ValueError:
        return f"TYPE_{message_type}"


@dataclass(frozen=True)
class LogRecord:
    """One record: when it was received (ns since the unix epoch), its message type
    (a :class:`MessageType` when the league names it, else the raw number), its payload,
    and the record's byte offset in the uncompressed file."""

    receive_time_ns: int
    message_type: int
    payload: bytes
    offset_bytes: int = 0


@dataclass(frozen=True)
class LogIndex:
    """The payload of an index record: the byte offset of every record before it."""

    offsets_bytes: tuple[int, ...]


# ------------------------------------------------------------------- writing


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def index_payload(offsets_bytes: list[int] | tuple[int, ...]) -> bytes:
    """The payload of the index record for records at ``offsets_bytes``: the offsets,
    the record's total length, and the marker."""
    record_bytes = RECORD_HEADER.size + 8 * len(offsets_bytes) + INDEX_TRAILER.size
    return (struct.pack(f">{len(offsets_bytes)}q", *offsets_bytes)
            + INDEX_TRAILER.pack(record_bytes, INDEX_MARKER))


class LogWriter:
    """Writes an SSL log file, atomically.

    Records go to a temporary file beside ``path`` (same folder, hidden name);
    :meth:`close` (or leaving the ``with`` block normally) flushes, fsyncs and renames it
    onto ``path``; :meth:`abort` (or an exception in the block) removes it and leaves
    ``path`` untouched. A name ending in ``.gz`` is written gzip-compressed (the whole
    file, as the league's tools expect). ``index=True`` appends the index record on close
    (uncompressed files only: the index serves seeking). An existing ``path`` is refused
    unless ``overwrite``.
    """

    def __init__(self, path: str | os.PathLike[str], *, index: bool = False,
                 overwrite: bool = False) -> None:
        self.path = Path(path)
        self.compressed = self.path.name.endswith(".gz")
        if index and self.compressed:
            raise ValueError(f"{self.path}: an index needs random access; a .gz file has none")
        if self.path.is_dir():
            raise IsADirectoryError(f"{self.path} is a folder")
        if self.path.exists() and not overwrite:
            raise FileExistsError(f"{self.path} exists (pass overwrite=True to replace it)")
        self.index = index
        folder = self.path.parent
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{self.path.name}.", suffix=".tmp")
        self._temporary = Path(tmp)
        self._raw: BinaryIO = os.fdopen(fd, "wb")
        # No file name and time 0 in the gzip header: the same records give the same bytes.
        self._out: BinaryIO = self._raw
        if self.compressed:
            self._out = gzip.GzipFile(filename="", fileobj=self._raw, mode="wb",  # type: ignore[assignment]
                                      mtime=0)
        self._offsets: list[int] = []
        self._position = 0
        self.closed = False
        self._put(FILE_HEADER.pack(MAGIC, VERSION))

    @property
    def records_written(self) -> int:
        """Records written so far (the index record aside)."""
        return len(self._offsets)

    def _put(self, data: bytes) -> None:
        self._out.write(data)
        self._position += len(data)

    def write(self, receive_time_ns: int, message_type: int, payload: bytes) -> None:
        """Append one record."""
        if self.closed:
            raise ValueError(f"{self.path}: the writer is closed")
        if int(message_type) == MessageType.SSL_INDEX_2021:
            raise ValueError("the index record is written by close(), with index=True")
        self._offsets.append(self._position)
        self._put(RECORD_HEADER.pack(int(receive_time_ns), int(message_type), len(payload)))
        self._put(bytes(payload))

    def write_message(self, receive_time_ns: int, message: Message) -> None:
        """Append ``message`` (a ``Referee``, ``SSL_WrapperPacket`` or
        ``TrackerWrapperPacket``) with its type."""
        for message_type, cls in MESSAGE_CLASSES.items():
            if isinstance(message, cls):
                self.write(receive_time_ns, message_type, message.SerializeToString())
                return
        raise TypeError(f"no log message type for {type(message).__name__}")

    def close(self) -> Path:
        """Finish the file (index if asked), fsync it and rename it onto the target;
        returns the target path."""
        if self.closed:
            return self.path
        try:
            if self.index:
                payload = index_payload(self._offsets)
                self._put(RECORD_HEADER.pack(0, MessageType.SSL_INDEX_2021, len(payload)))
                self._put(payload)
            if self._out is not self._raw:
                self._out.close()
            self._raw.flush()
            os.fsync(self._raw.fileno())
            self._raw.close()
            os.chmod(self._temporary, 0o666 & ~_umask())  # mkstemp made it 0600
            os.replace(self._temporary, self.path)
        except BaseException:
            self.abort()
            raise
        self.closed = True
        return self.path

    def abort(self) -> None:
        """Drop everything written; the target is not touched."""
        self.closed = True
        for stream in (self._out, self._raw):
            with contextlib.suppress(Exception):
                stream.close()
        with contextlib.suppress(OSError):
            self._temporary.unlink()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


# ------------------------------------------------------------------- reading


def _open_stream(path: Path) -> tuple[BinaryIO, bool]:
    """The file as a byte stream, gunzipped when it starts with the gzip magic."""
    raw = open(path, "rb")  # noqa: SIM115 - handed to the reader, closed by it
    head = raw.read(2)
    raw.seek(0)
    if head == GZIP_MAGIC:
        return gzip.GzipFile(fileobj=raw, mode="rb"), True  # type: ignore[return-value]
    return raw, False


class LogReader:
    """Streams the records of an SSL log file (plain or gzip, told by its first bytes).

    ``for record in LogReader(path)`` yields :class:`LogRecord` in file order, reading
    the file as it goes. A file that ends inside a record — a recorder that was killed,
    a copy cut short — ends the iteration there: the partial record is skipped and
    :attr:`truncated` is True, with :attr:`truncated_offset_bytes` and
    :attr:`truncated_bytes` saying where and how much. A file that does not start with
    the SSL log header, or a record with a negative size, raises LogFormatError.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.truncated = False
        self.truncated_offset_bytes: int | None = None
        self.truncated_bytes = 0
        self.records_read = 0
        self.compressed = False
        self._stream: BinaryIO | None = None
        self._position = 0
        self._open()

    def _open(self) -> None:
        stream, self.compressed = _open_stream(self.path)
        try:
            header = self._read_exactly(stream, FILE_HEADER.size)
        except BaseException:
            stream.close()
            raise
        if len(header) < FILE_HEADER.size or not header.startswith(MAGIC):
            stream.close()
            raise LogFormatError(f"{self.path}: not an SSL log file (it does not start "
                                 f"with {MAGIC.decode()} and a version)")
        _, version = FILE_HEADER.unpack(header)
        if version != VERSION:
            stream.close()
            raise LogFormatError(f"{self.path}: unsupported SSL log file version {version} "
                                 f"(this reader knows version {VERSION})")
        self._stream = stream
        self._position = FILE_HEADER.size

    def _read_exactly(self, stream: BinaryIO, size: int) -> bytes:
        """Up to ``size`` bytes (fewer only at the end of the data), read in chunks so a
        corrupt size cannot make it allocate more than the file holds. A gzip stream
        that ends early counts as the end of the data; a corrupt one raises."""
        parts: list[bytes] = []
        left = size
        while left > 0:
            try:
                part = stream.read(min(left, _CHUNK_BYTES))
            except EOFError:  # a gzip file cut short
                break
            except (gzip.BadGzipFile, zlib.error) as exc:
                raise LogFormatError(f"{self.path}: corrupt gzip data: {exc}") from None
            if not part:
                break
            parts.append(part)
            left -= len(part)
        return b"".join(parts)

    def _truncated_at(self, offset: int, got: int) -> None:
        self.truncated = True
        self.truncated_offset_bytes = offset
        self.truncated_bytes = got

    def __iter__(self) -> Iterator[LogRecord]:
        stream = self._stream
        if stream is None:
            return
        try:
            while True:
                offset = self._position
                head = self._read_exactly(stream, RECORD_HEADER.size)
                if not head:
                    return
                if len(head) < RECORD_HEADER.size:
                    self._truncated_at(offset, len(head))
                    return
                receive_time_ns, message_type, size = RECORD_HEADER.unpack(head)
                if size < 0:
                    raise LogFormatError(f"{self.path}: record at byte {offset} has a "
                                         f"negative size ({size}); the file is corrupt")
                payload = self._read_exactly(stream, size)
                if len(payload) < size:
                    self._truncated_at(offset, RECORD_HEADER.size + len(payload))
                    return
                self._position = offset + RECORD_HEADER.size + size
                self.records_read += 1
                known = message_type in MessageType._value2member_map_
                yield LogRecord(receive_time_ns,
                                MessageType(message_type) if known else message_type,
                                payload, offset)
        finally:
            self.close()

    def close(self) -> None:
        """Close the file (iteration closes it at its end)."""
        if self._stream is not None:
            self._stream.close()
            self._stream = None

    def __enter__(self) -> LogReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_index(path: str | os.PathLike[str]) -> LogIndex | None:
    """The index of an uncompressed indexed file, read from its end without reading the
    records; None when the file has none (or is gzip). Raises LogFormatError when the
    trailer points outside the file or not at an index record."""
    with open(path, "rb") as f:
        if f.read(2) == GZIP_MAGIC:
            return None
        size = f.seek(0, io.SEEK_END)
        if size < FILE_HEADER.size + RECORD_HEADER.size + INDEX_TRAILER.size:
            return None
        f.seek(size - INDEX_TRAILER.size)
        record_bytes, marker = INDEX_TRAILER.unpack(f.read(INDEX_TRAILER.size))
        if marker != INDEX_MARKER:
            return None
        start = size - record_bytes
        if not FILE_HEADER.size <= start <= size - RECORD_HEADER.size - INDEX_TRAILER.size:
            raise LogFormatError(f"{path}: the index trailer points outside the file")
        f.seek(start)
        _, message_type, payload_size = RECORD_HEADER.unpack(f.read(RECORD_HEADER.size))
        if (message_type != MessageType.SSL_INDEX_2021
                or start + RECORD_HEADER.size + payload_size != size):
            raise LogFormatError(f"{path}: the index trailer does not point at the index")
        return parse_index(f.read(payload_size))


def parse_index(payload: bytes) -> LogIndex:
    """The :class:`LogIndex` in an index record's payload; raises LogDecodeError."""
    count, rest = divmod(len(payload) - INDEX_TRAILER.size, 8)
    if count < 0 or rest or not payload.endswith(INDEX_MARKER):
        raise LogDecodeError(f"an index payload of {len(payload)} bytes is not offsets, a "
                             "length and the INDEXED marker")
    return LogIndex(struct.unpack(f">{count}q", payload[:8 * count]))


def decode(record: LogRecord) -> Message | LogIndex:
    """The message in ``record``: ``Referee``, ``SSL_WrapperPacket``,
    ``TrackerWrapperPacket`` or, for an index record, a :class:`LogIndex`.

    Raises LogDecodeError for bytes that do not parse as their type, and for types with
    no message here (blank, unknown, the 2010 legacy vision format). Required fields are
    not enforced (``message.IsInitialized()`` tells): a recording keeps what was sent.
    """
    if record.message_type == MessageType.SSL_INDEX_2021:
        return parse_index(record.payload)
    cls = MESSAGE_CLASSES.get(record.message_type)  # type: ignore[call-overload]
    if cls is None:
        raise LogDecodeError(f"no message is decoded for a {type_name(record.message_type)} "
                             "record")
    message = cls()
    try:
        message.ParseFromString(record.payload)
    except DecodeError as exc:
        raise LogDecodeError(f"{type_name(record.message_type)} record at byte "
                             f"{record.offset_bytes} does not parse as {cls.__name__}: "
                             f"{exc}") from None
    return message
