"""SSL log files: the byte layout, round trips (plain and gzip), truncation, bad headers,
the index, decode, and the writer's atomic rename."""

from __future__ import annotations

import gzip
import struct

import pytest

from sslproto.logfile import (
    LogDecodeError,
    LogFormatError,
    LogIndex,
    LogReader,
    LogRecord,
    LogWriter,
    MessageType,
    decode,
    read_index,
    type_name,
)
from sslproto.messages import Referee, SSL_WrapperPacket, TrackerWrapperPacket
from tests.sslproto.logs import T0_NS, referee, tracker, vision, write_match_log


def test_the_message_type_numbers_are_the_leagues():
    assert {t.name: t.value for t in MessageType} == {
        "BLANK": 0, "UNKNOWN": 1, "SSL_VISION_2010": 2, "SSL_REFBOX_2013": 3,
        "SSL_VISION_2014": 4, "SSL_VISION_TRACKER_2020": 5, "SSL_INDEX_2021": 6}
    assert type_name(4) == "SSL_VISION_2014" and type_name(42) == "TYPE_42"


def test_byte_layout_of_header_and_record(tmp_path):
    path = tmp_path / "one.log"
    with LogWriter(path) as w:
        w.write(T0_NS, MessageType.SSL_REFBOX_2013, b"\x01\x02\x03")
    data = path.read_bytes()
    assert data[:16] == b"SSL_LOG_FILE\x00\x00\x00\x01"
    assert data[16:32] == struct.pack(">q", T0_NS) + b"\x00\x00\x00\x03" + b"\x00\x00\x00\x03"
    assert data[32:] == b"\x01\x02\x03"
    assert len(data) == 35


@pytest.mark.parametrize("name", ["match.log", "match.log.gz"])
def test_round_trip(tmp_path, name):
    path = tmp_path / name
    sent = [(T0_NS + 1000 * i, m) for i, m in
            enumerate([vision(1, 0, 0.0), referee(1), tracker(1), vision(2, 1, 0.01)])]
    with LogWriter(path) as w:
        for t, m in sent:
            w.write_message(t, m)
        w.write(T0_NS + 9000, 77, b"opaque")           # a type the league has not named
        w.write(T0_NS + 9001, MessageType.BLANK, b"")
    assert (path.read_bytes()[:2] == b"\x1f\x8b") == name.endswith(".gz")
    reader = LogReader(path)
    records = list(reader)
    assert reader.compressed == name.endswith(".gz")
    assert not reader.truncated and reader.records_read == 6
    assert [r.message_type for r in records] == [4, 3, 5, 4, 77, 0]
    assert records[0].message_type is MessageType.SSL_VISION_2014
    assert [r.receive_time_ns - T0_NS for r in records] == [0, 1000, 2000, 3000, 9000, 9001]
    assert records[0].offset_bytes == 16
    for (_, message), record in zip(sent, records, strict=False):
        assert decode(record) == message
    assert records[4].payload == b"opaque"
    assert [type(decode(r)) for r in records[:4]] == [SSL_WrapperPacket, Referee,
                                                      TrackerWrapperPacket, SSL_WrapperPacket]


def test_gzip_is_the_gzip_of_the_whole_plain_file(tmp_path):
    write_match_log(tmp_path / "a.log", seconds=0.2)
    write_match_log(tmp_path / "a.log.gz", seconds=0.2)
    assert gzip.decompress((tmp_path / "a.log.gz").read_bytes()) == \
        (tmp_path / "a.log").read_bytes()


@pytest.mark.parametrize("name", ["cut.log", "cut.log.gz"])
@pytest.mark.parametrize("cut_bytes", [1, 10, 16, 17, 30])
def test_a_truncated_last_record_is_reported_and_skipped(tmp_path, name, cut_bytes):
    whole = tmp_path / "whole.log"
    with LogWriter(whole) as w:
        for i in range(3):
            w.write(T0_NS + i, MessageType.SSL_VISION_2014, vision(i, 0, 0.0).SerializeToString())
    data = whole.read_bytes()
    last_size = 16 + len(vision(2, 0, 0.0).SerializeToString())
    assert cut_bytes < last_size
    cut = data[:-cut_bytes]
    path = tmp_path / name
    path.write_bytes(gzip.compress(cut) if name.endswith(".gz") else cut)
    reader = LogReader(path)
    records = list(reader)
    assert [decode(r).detection.frame_number for r in records] == [0, 1]
    assert reader.truncated
    assert reader.truncated_offset_bytes == len(data) - last_size
    assert reader.truncated_bytes == last_size - cut_bytes


def test_a_gzip_stream_cut_short_is_a_truncation(tmp_path):
    write_match_log(tmp_path / "m.log.gz", seconds=0.5)
    data = (tmp_path / "m.log.gz").read_bytes()
    (tmp_path / "cut.log.gz").write_bytes(data[: len(data) * 2 // 3])
    reader = LogReader(tmp_path / "cut.log.gz")
    records = list(reader)
    assert reader.truncated and 0 < len(records) < 100


@pytest.mark.parametrize(("data", "why"), [
    (b"", "not an SSL log file"),
    (b"SSL_LOG_FIL", "not an SSL log file"),
    (b"NOT_A_LOG_FILE\x00\x00", "not an SSL log file"),
    (b"SSL_LOG_FILE\x00\x00\x00\x02", "unsupported SSL log file version 2"),
    (gzip.compress(b"hello, world, hello"), "not an SSL log file"),
])
def test_a_bad_header_is_a_clear_error(tmp_path, data, why):
    path = tmp_path / "bad.log"
    path.write_bytes(data)
    with pytest.raises(LogFormatError, match=why) as caught:
        LogReader(path)
    assert "\n" not in str(caught.value)


def test_a_negative_size_is_corruption(tmp_path):
    path = tmp_path / "neg.log"
    path.write_bytes(b"SSL_LOG_FILE\x00\x00\x00\x01" + struct.pack(">qii", 0, 4, -5))
    with pytest.raises(LogFormatError, match="negative size"):
        list(LogReader(path))


def test_a_huge_claimed_size_reads_only_what_is_there(tmp_path):
    path = tmp_path / "huge.log"
    path.write_bytes(b"SSL_LOG_FILE\x00\x00\x00\x01" + struct.pack(">qii", 0, 4, 2**31 - 1)
                     + b"abc")
    reader = LogReader(path)
    assert list(reader) == [] and reader.truncated and reader.truncated_bytes == 19


def test_index_layout_and_reading_it_back(tmp_path):
    path = tmp_path / "indexed.log"
    write_match_log(path, seconds=0.3, index=True)
    records = list(LogReader(path))
    data_records, index_record = records[:-1], records[-1]
    assert index_record.message_type is MessageType.SSL_INDEX_2021
    assert index_record.receive_time_ns == 0
    index = decode(index_record)
    assert isinstance(index, LogIndex)
    assert index.offsets_bytes == tuple(r.offset_bytes for r in data_records)
    assert read_index(path) == index
    data = path.read_bytes()
    assert data.endswith(b"INDEXED")
    back = struct.unpack(">q", data[-15:-7])[0]
    assert back == 16 + 8 * len(data_records) + 15 == len(data) - index_record.offset_bytes
    for offset, record in zip(index.offsets_bytes, data_records, strict=True):
        assert struct.unpack(">q", data[offset:offset + 8])[0] == record.receive_time_ns
    assert read_index(_plain(tmp_path)) is None


def _plain(tmp_path):
    path = tmp_path / "plain.log"
    write_match_log(path, seconds=0.1)
    return path


def test_decode_errors():
    with pytest.raises(LogDecodeError, match="SSL_VISION_2010"):
        decode(LogRecord(0, MessageType.SSL_VISION_2010, b""))
    with pytest.raises(LogDecodeError, match="BLANK"):
        decode(LogRecord(0, MessageType.BLANK, b""))
    with pytest.raises(LogDecodeError, match="does not parse as Referee"):
        decode(LogRecord(0, MessageType.SSL_REFBOX_2013, b"\xff\xff\xff", 16))
    with pytest.raises(LogDecodeError, match="index payload"):
        decode(LogRecord(0, MessageType.SSL_INDEX_2021, b"INDEXED"))


def test_the_writer_renames_on_close_and_leaves_nothing_on_abort(tmp_path):
    target = tmp_path / "out.log"
    w = LogWriter(target)
    w.write(1, MessageType.SSL_VISION_2014, b"")
    assert not target.exists()
    assert len(list(tmp_path.iterdir())) == 1           # the temporary beside it
    w.close()
    assert target.is_file() and [p.name for p in tmp_path.iterdir()] == ["out.log"]
    before = target.read_bytes()
    with pytest.raises(RuntimeError), LogWriter(target, overwrite=True) as w2:
        w2.write(2, MessageType.SSL_VISION_2014, b"new")
        raise RuntimeError("interrupted")
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["out.log"]


def test_the_writer_refuses_what_it_must_not_do(tmp_path):
    (tmp_path / "exists.log").write_bytes(b"keep")
    with pytest.raises(FileExistsError):
        LogWriter(tmp_path / "exists.log")
    assert (tmp_path / "exists.log").read_bytes() == b"keep"
    with pytest.raises(ValueError, match="random access"):
        LogWriter(tmp_path / "x.log.gz", index=True)
    with pytest.raises(IsADirectoryError):
        LogWriter(tmp_path)
    with LogWriter(tmp_path / "y.log") as w:
        with pytest.raises(ValueError, match="index record"):
            w.write(0, MessageType.SSL_INDEX_2021, b"")
        with pytest.raises(TypeError, match="no log message type"):
            w.write_message(0, vision(0, 0, 0.0).detection)
    assert [p.name for p in sorted(tmp_path.iterdir())] == ["exists.log", "y.log"]
