"""Length-delimited framing: uvarints, any chunking of a stream, oversize lengths."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sslproto.framing import (
    DelimitedDecoder,
    FramingError,
    decode_uvarint,
    encode,
    encode_uvarint,
)

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True)


@pytest.mark.parametrize(("value", "encoded"), [
    (0, b"\x00"), (1, b"\x01"), (127, b"\x7f"), (128, b"\x80\x01"), (300, b"\xac\x02"),
    (16384, b"\x80\x80\x01"), (2**64 - 1, b"\xff" * 9 + b"\x01"),
])
def test_uvarint_known_encodings(value, encoded):
    assert encode_uvarint(value) == encoded
    assert decode_uvarint(encoded) == (value, len(encoded))


def test_uvarint_limits():
    with pytest.raises(ValueError, match="2\\*\\*64"):
        encode_uvarint(2**64)
    with pytest.raises(ValueError):
        encode_uvarint(-1)
    assert decode_uvarint(b"\x80\x80") is None                 # ends inside the varint
    with pytest.raises(FramingError, match="longer than 10 bytes"):
        decode_uvarint(b"\x80" * 11)
    with pytest.raises(FramingError, match="overflows"):
        decode_uvarint(b"\xff" * 9 + b"\x7f")


@SETTINGS
@given(payloads=st.lists(st.binary(max_size=300), max_size=20),
       cuts=st.lists(st.integers(min_value=0, max_value=10_000), max_size=30))
def test_any_chunking_gives_back_the_messages_in_order(payloads, cuts):
    stream = b"".join(encode(p) for p in payloads)
    bounds = sorted({0, len(stream), *(c % (len(stream) + 1) for c in cuts)})
    decoder = DelimitedDecoder()
    out: list[bytes] = []
    for a, b in itertools.pairwise(bounds):
        out += decoder.feed(stream[a:b])
    assert out == payloads
    assert decoder.buffered_bytes == 0


def test_byte_by_byte_and_partial_tail():
    decoder = DelimitedDecoder()
    stream = encode(b"abc") + encode(b"") + encode(b"x" * 200)
    got = [m for i in range(len(stream)) for m in decoder.feed(stream[i:i + 1])]
    assert got == [b"abc", b"", b"x" * 200]
    assert decoder.feed(encode(b"hello")[:3]) == []
    assert decoder.buffered_bytes == 3
    assert decoder.feed(b"llo") == [b"hello"]


def test_an_oversize_length_is_rejected_before_its_body_arrives():
    decoder = DelimitedDecoder(max_message_bytes=100)
    assert decoder.feed(encode(b"y" * 100)) == [b"y" * 100]
    with pytest.raises(FramingError, match="101 bytes exceeds the limit of 100"):
        decoder.feed(encode_uvarint(101))           # the length alone, no body yet
    with pytest.raises(FramingError):               # the stream stays failed
        decoder.feed(encode(b"ok"))
    with pytest.raises(FramingError, match="exceeds"):
        DelimitedDecoder(max_message_bytes=1 << 20).feed(encode_uvarint(2**40))


def test_framing_matches_protobufs_delimited_form():
    from google.protobuf.internal.encoder import _VarintBytes

    from sslproto.messages import Referee

    referee = Referee(packet_timestamp=1, stage=0, command=1, command_counter=2,
                      command_timestamp=3)
    referee.yellow.SetInParent()
    payload = referee.SerializePartialToString()
    assert encode(payload) == _VarintBytes(len(payload)) + payload
    for n in (0, 1, 127, 128, 300, 70_000):
        assert encode_uvarint(n) == _VarintBytes(n)
