"""What an SSL log file holds: duration, messages by type, vision frames per camera,
gaps in each camera's frames, and whether the file was cut short.

:func:`summarize` streams the file once (:class:`~sslproto.logfile.LogReader`) and
returns a :class:`LogSummary`; nothing is kept per record but the last receive time of
each camera.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from sslproto.logfile import LogDecodeError, LogReader, MessageType, decode, type_name
from sslproto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket

DEFAULT_GAP_S = 0.080
"""A camera whose consecutive frames are received more than this apart has a gap (s)."""
MAX_GAPS_LISTED = 20
"""The longest gaps kept in a summary (all are counted)."""


@dataclass(frozen=True)
class FrameGap:
    """Receive times of two consecutive detection frames of one camera that are more than
    the gap threshold apart: the gap starts ``start_s`` after the log's first record and
    lasts ``length_s``."""

    camera_id: int
    start_s: float
    length_s: float


@dataclass(frozen=True)
class LogSummary:
    """A log file's contents, counted. Times are receive times, seconds."""

    path: str
    compressed: bool
    records: int
    duration_s: float
    """From the first to the last record with a receive time (blank and index records
    carry none)."""
    counts_by_type: dict[str, int]
    frames_by_camera: dict[int, int]
    """Vision detection frames (SSL-Vision 2014 packets with a detection) per camera id."""
    geometry_packets: int
    undecodable: int
    """Vision, referee and tracker records whose bytes did not parse."""
    gap_threshold_s: float
    gap_count: int
    gaps: tuple[FrameGap, ...]
    """The longest gaps (at most :data:`MAX_GAPS_LISTED`), longest first."""
    indexed: bool
    truncated: bool
    truncated_offset_bytes: int | None
    truncated_bytes: int

    def to_json(self) -> dict[str, object]:
        """A JSON-ready dict (camera ids as strings, as JSON keys are)."""
        return {
            "path": self.path,
            "compressed": self.compressed,
            "records": self.records,
            "duration_s": self.duration_s,
            "counts_by_type": dict(self.counts_by_type),
            "frames_by_camera": {str(k): v for k, v in sorted(self.frames_by_camera.items())},
            "geometry_packets": self.geometry_packets,
            "undecodable": self.undecodable,
            "gap_threshold_s": self.gap_threshold_s,
            "gap_count": self.gap_count,
            "gaps": [{"camera_id": g.camera_id, "start_s": g.start_s, "length_s": g.length_s}
                     for g in self.gaps],
            "indexed": self.indexed,
            "truncated": self.truncated,
            "truncated_offset_bytes": self.truncated_offset_bytes,
            "truncated_bytes": self.truncated_bytes,
        }


@dataclass
class _Tally:
    first_ns: int | None = None
    last_ns: int | None = None
    counts: dict[str, int] = field(default_factory=dict)
    frames: dict[int, int] = field(default_factory=dict)
    last_frame_ns: dict[int, int] = field(default_factory=dict)
    gaps: list[tuple[int, int, int]] = field(default_factory=list)
    """(length ns, start ns, camera id) of the longest gaps so far."""
    gap_count: int = 0
    geometry: int = 0
    undecodable: int = 0
    indexed: bool = False


def _timed(message_type: int) -> bool:
    return message_type not in (MessageType.BLANK, MessageType.SSL_INDEX_2021)


def summarize(path: str | os.PathLike[str], gap_threshold_s: float = DEFAULT_GAP_S) -> LogSummary:
    """Count what ``path`` holds (one streaming pass). Raises LogFormatError for a file
    that is not an SSL log file; a truncated last record is reported, not raised."""
    if not gap_threshold_s > 0:
        raise ValueError(f"gap_threshold_s must be > 0, got {gap_threshold_s}")
    threshold_ns = round(gap_threshold_s * 1e9)
    reader = LogReader(path)
    tally = _Tally()
    for record in reader:
        name = type_name(record.message_type)
        tally.counts[name] = tally.counts.get(name, 0) + 1
        if record.message_type == MessageType.SSL_INDEX_2021:
            tally.indexed = True
        if _timed(record.message_type):
            t = record.receive_time_ns
            tally.first_ns = t if tally.first_ns is None else min(tally.first_ns, t)
            tally.last_ns = t if tally.last_ns is None else max(tally.last_ns, t)
        if record.message_type not in (MessageType.SSL_VISION_2014, MessageType.SSL_REFBOX_2013,
                                       MessageType.SSL_VISION_TRACKER_2020):
            continue
        try:
            message = decode(record)
        except LogDecodeError:
            tally.undecodable += 1
            continue
        if isinstance(message, SSL_WrapperPacket):
            _vision(tally, message, record.receive_time_ns, threshold_ns)
    tally.gaps.sort(key=lambda g: (-g[0], g[1]))
    first = tally.first_ns or 0
    gaps = tuple(FrameGap(camera, (start - first) / 1e9, length / 1e9)
                 for length, start, camera in tally.gaps[:MAX_GAPS_LISTED])
    duration_s = 0.0 if tally.first_ns is None else (tally.last_ns - tally.first_ns) / 1e9
    return LogSummary(
        path=str(path), compressed=reader.compressed, records=reader.records_read,
        duration_s=duration_s, counts_by_type=dict(sorted(tally.counts.items())),
        frames_by_camera=dict(sorted(tally.frames.items())), geometry_packets=tally.geometry,
        undecodable=tally.undecodable, gap_threshold_s=gap_threshold_s,
        gap_count=tally.gap_count, gaps=gaps, indexed=tally.indexed,
        truncated=reader.truncated, truncated_offset_bytes=reader.truncated_offset_bytes,
        truncated_bytes=reader.truncated_bytes)


def _vision(tally: _Tally, packet: SSL_WrapperPacket, t_ns: int, threshold_ns: int) -> None:
    if packet.HasField("geometry"):
        tally.geometry += 1
    if not packet.HasField("detection"):
        return
    camera = int(packet.detection.camera_id)
    tally.frames[camera] = tally.frames.get(camera, 0) + 1
    previous = tally.last_frame_ns.get(camera)
    tally.last_frame_ns[camera] = t_ns
    if previous is not None and t_ns - previous > threshold_ns:
        tally.gap_count += 1
        tally.gaps.append((t_ns - previous, previous, camera))
        if len(tally.gaps) > 4 * MAX_GAPS_LISTED:  # keep the longest only
            tally.gaps.sort(key=lambda g: (-g[0], g[1]))
            del tally.gaps[MAX_GAPS_LISTED:]
