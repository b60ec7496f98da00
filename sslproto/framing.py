"""Length-delimited messages: a uvarint byte count, then the message bytes.

The game controller's TCP channels (team, auto referee and remote-control
connections) frame every protobuf message like this, as protobuf's
``writeDelimitedTo`` / Go's ``protodelim`` do: the length is an unsigned base-128
varint, least significant group first, high bit set on every byte but the last
(``300`` → ``ac 02``).

:func:`encode` frames one payload; :class:`DelimitedDecoder` takes bytes as they
arrive (any chunking) and returns the complete payloads; it rejects a length above
its limit as soon as the length is read, so a corrupt or hostile peer cannot make
it buffer without bound.
"""

from __future__ import annotations

MAX_VARINT_BYTES = 10
"""A 64-bit value needs at most ten 7-bit groups."""

DEFAULT_MAX_MESSAGE_BYTES = 1 << 20
"""Largest payload a decoder accepts unless told otherwise (1 MiB; referee messages are
a few hundred bytes)."""


class FramingError(ValueError):
    """A stream that is not a sequence of well-formed delimited messages within the
    limit; the message is one line."""


def encode_uvarint(value: int) -> bytes:
    """``value`` (0 <= value < 2**64) as an unsigned base-128 varint."""
    if not 0 <= value < 1 << 64:
        raise ValueError(f"a uvarint holds 0 .. 2**64 - 1, got {value}")
    out = bytearray()
    while True:
        group = value & 0x7F
        value >>= 7
        if value:
            out.append(group | 0x80)
        else:
            out.append(group)
            return bytes(out)


def decode_uvarint(data: bytes | bytearray | memoryview, start: int = 0) -> tuple[int, int] | None:
    """``(value, end)`` of the uvarint at ``data[start:]`` (``end`` is the index after it),
    or None when the bytes end inside it. Raises FramingError past ten bytes."""
    value = 0
    for i in range(MAX_VARINT_BYTES):
        pos = start + i
        if pos >= len(data):
            return None
        byte = data[pos]
        value |= (byte & 0x7F) << (7 * i)
        if not byte & 0x80:
            if value >= 1 << 64:
                raise FramingError("length prefix overflows 64 bits")
            return value, pos + 1
    raise FramingError(f"length prefix longer than {MAX_VARINT_BYTES} bytes")


def encode(payload: bytes) -> bytes:
    """One framed message: ``uvarint(len(payload)) + payload``."""
    return encode_uvarint(len(payload)) + bytes(payload)


class DelimitedDecoder:
    """Incremental decoder of a stream of length-delimited messages.

    ``feed(chunk)`` returns the payloads completed by ``chunk`` (possibly none), in
    order; partial input is kept for the next call. A length above
    ``max_message_bytes`` raises FramingError (and so does any later call: the stream
    is out of step and the connection should be closed).
    """

    def __init__(self, max_message_bytes: int = DEFAULT_MAX_MESSAGE_BYTES) -> None:
        if max_message_bytes < 0:
            raise ValueError(f"max_message_bytes must be >= 0, got {max_message_bytes}")
        self.max_message_bytes = max_message_bytes
        self._buffer = bytearray()
        self._failed: str | None = None

    @property
    def buffered_bytes(self) -> int:
        """Bytes received but not yet part of a returned message."""
        return len(self._buffer)

    def feed(self, chunk: bytes | bytearray | memoryview) -> list[bytes]:
        """Add ``chunk`` to the stream; return the messages it completed."""
        if self._failed is not None:
            raise FramingError(self._failed)
        self._buffer += chunk
        messages: list[bytes] = []
        pos = 0
        try:
            while True:
                head = decode_uvarint(self._buffer, pos)
                if head is None:
                    break
                size, body = head
                if size > self.max_message_bytes:
                    raise FramingError(f"message of {size} bytes exceeds the limit of "
                                       f"{self.max_message_bytes} bytes")
                if body + size > len(self._buffer):
                    break
                messages.append(bytes(self._buffer[body:body + size]))
                pos = body + size
        except FramingError as exc:
            self._failed = str(exc)
            raise
        finally:
            del self._buffer[:pos]
        return messages
