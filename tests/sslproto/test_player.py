"""``play``: the schedule of sends under a fake clock (no real time passes), speed,
the max-seconds limit, and which records are skipped."""

from __future__ import annotations

import pytest

from sslproto.logfile import LogRecord, MessageType
from sslproto.player import play


class FakeTime:
    """A clock that only moves when slept on (plus ``send_cost_s`` per send)."""

    def __init__(self, send_cost_s: float = 0.0) -> None:
        self.now_s = 100.0
        self.sleeps: list[float] = []
        self.send_cost_s = send_cost_s

    def clock(self) -> float:
        return self.now_s

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.now_s += seconds


class Recorder:
    def __init__(self, time: FakeTime) -> None:
        self.time = time
        self.sent: list[tuple[float, bytes]] = []

    def send(self, payload: bytes) -> int:
        self.sent.append((self.time.now_s, payload))
        self.time.now_s += self.time.send_cost_s
        return len(payload)


def records(times_ms, kind=MessageType.SSL_VISION_2014):
    return [LogRecord(1_000_000_000 + round(t * 1e6), kind, b"%d" % i)
            for i, t in enumerate(times_ms)]


@pytest.mark.parametrize("speed", [1.0, 2.0, 0.5])
def test_sends_at_the_recorded_pace(speed):
    time = FakeTime()
    out = Recorder(time)
    result = play(records([0, 16, 33, 50, 1000]), {MessageType.SSL_VISION_2014: out},
                  speed=speed, clock=time.clock, sleep=time.sleep)
    offsets = [t - 100.0 for t, _ in out.sent]
    assert offsets == pytest.approx([x / 1000 / speed for x in (0, 16, 33, 50, 1000)],
                                    abs=1e-9)
    assert [p for _, p in out.sent] == [b"0", b"1", b"2", b"3", b"4"]
    assert result.sent_by_type == {"SSL_VISION_2014": 5}
    assert result.log_span_s == pytest.approx(1.0)
    assert not result.reached_limit and result.skipped == 0


def test_slow_sends_do_not_accumulate_drift():
    time = FakeTime(send_cost_s=0.004)        # every send takes 4 ms of a 10 ms period
    out = Recorder(time)
    play(records([10 * k for k in range(100)]), {MessageType.SSL_VISION_2014: out},
         clock=time.clock, sleep=time.sleep)
    assert out.sent[-1][0] - 100.0 == pytest.approx(0.990, abs=1e-9)


def test_late_or_out_of_order_records_go_at_once():
    time = FakeTime()
    out = Recorder(time)
    play(records([0, 50, 20, 60]), {MessageType.SSL_VISION_2014: out},
         clock=time.clock, sleep=time.sleep)
    assert [round((t - 100.0) * 1000, 6) for t, _ in out.sent] == [0, 50, 50, 60]


def test_max_seconds_and_skipped_types():
    time = FakeTime()
    vision, referee = Recorder(time), Recorder(time)
    mixed = sorted(records([0, 100, 200, 300, 400])
                   + records([50, 250], MessageType.SSL_REFBOX_2013)
                   + records([10], MessageType.BLANK) + records([20], 99),
                   key=lambda r: r.receive_time_ns)
    result = play(mixed, {MessageType.SSL_VISION_2014: vision,
                          MessageType.SSL_REFBOX_2013: referee},
                  max_seconds=0.25, clock=time.clock, sleep=time.sleep)
    assert len(vision.sent) == 3 and len(referee.sent) == 2
    assert result.sent == 5 and result.skipped == 2 and result.reached_limit
    assert result.log_span_s == pytest.approx(0.25)
    assert sum(time.sleeps) == pytest.approx(0.25)


def test_bad_arguments():
    with pytest.raises(ValueError, match="speed"):
        play([], {}, speed=0.0)
    with pytest.raises(ValueError, match="max_seconds"):
        play([], {}, max_seconds=-1.0)
    assert play([], {}).sent == 0
