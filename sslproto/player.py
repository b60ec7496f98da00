"""Publishing a recording at its recorded pace.

:func:`play` sends each record's payload through the sender of its message type when
``(t - t0) / speed`` seconds have passed since the start, ``t`` being the record's
receive time and ``t0`` the first record's: due times come from the recording, not
from a running sum of sleeps, so a slow send never accumulates into drift. Records
recorded out of order, or late because a send was slow, go out at once.

The clock and the sleep are parameters, so a test can play an hour of log in no time
and check the schedule exactly.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Protocol

from sslproto.logfile import LogRecord, type_name


class Sender(Protocol):
    """Something that sends one datagram (:class:`sslproto.udp.UdpSender`)."""

    def send(self, payload: bytes) -> int: ...


@dataclass(frozen=True)
class PlayResult:
    """What :func:`play` did: packets sent per message type name, records skipped (no
    sender for their type: blank, index, unknown, or a type left out), the recording
    time covered (s, first to last sent record) and whether ``max_seconds`` ended it."""

    sent_by_type: dict[str, int]
    skipped: int
    log_span_s: float
    reached_limit: bool

    @property
    def sent(self) -> int:
        """Packets sent in all."""
        return sum(self.sent_by_type.values())


def play(records: Iterable[LogRecord], senders: Mapping[int, Sender], *, speed: float = 1.0,
         max_seconds: float | None = None,
         clock: Callable[[], float] = time.monotonic,
         sleep: Callable[[float], None] = time.sleep) -> PlayResult:
    """Send ``records`` through ``senders`` (by message type) at ``speed`` times the
    recorded pace; stop before the first record more than ``max_seconds`` of recording
    time after the first one sent. ``clock`` is in seconds, ``sleep`` takes seconds."""
    if not speed > 0:
        raise ValueError(f"speed must be > 0, got {speed}")
    if max_seconds is not None and not max_seconds >= 0:
        raise ValueError(f"max_seconds must be >= 0, got {max_seconds}")
    limit_ns = None if max_seconds is None else round(max_seconds * 1e9)
    sent: dict[str, int] = {}
    skipped = 0
    first_ns: int | None = None
    last_ns = 0
    start_s = 0.0
    reached_limit = False
    for record in records:
        sender = senders.get(record.message_type)
        if sender is None:
            skipped += 1
            continue
        t_ns = record.receive_time_ns
        if first_ns is None:
            first_ns, start_s = t_ns, clock()
        elapsed_ns = t_ns - first_ns
        if limit_ns is not None and elapsed_ns > limit_ns:
            reached_limit = True
            break
        wait_s = start_s + elapsed_ns / 1e9 / speed - clock()
        if wait_s > 0:
            sleep(wait_s)
        sender.send(record.payload)
        name = type_name(record.message_type)
        sent[name] = sent.get(name, 0) + 1
        last_ns = max(last_ns, t_ns)
    span_s = 0.0 if first_ns is None else (last_ns - first_ns) / 1e9
    return PlayResult(dict(sorted(sent.items())), skipped, span_s, reached_limit)
