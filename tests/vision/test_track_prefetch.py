"""Decoding ahead in a reader thread (vision.track._prefetched): same items, same order,
errors raised in the consumer, the thread gone when the consumer stops."""

from __future__ import annotations

import itertools
import threading

import numpy as np
import pytest

from vision.track import _prefetched


def _items(n):
    rng = np.random.default_rng(5)
    return [(k, k / 60.0, rng.integers(0, 256, (4, 6, 3), dtype=np.uint8)) for k in range(n)]


def _readers():
    return [t for t in threading.enumerate() if t.name == "vision-video-reader"]


def test_items_come_in_order_and_unchanged():
    items = _items(57)
    got = list(_prefetched(iter(items), depth=3))
    assert [g[0] for g in got] == list(range(57))
    assert all(g[2] is i[2] for g, i in zip(got, items, strict=True))
    assert not _readers()


def test_a_reader_error_reaches_the_consumer_after_the_frames_before_it():
    def broken():
        yield from _items(3)
        raise OSError("frame 3: cannot decode")

    got = []
    with pytest.raises(OSError, match="frame 3"):
        for item in _prefetched(broken(), depth=2):
            got.append(item[0])
    assert got == [0, 1, 2]
    assert not _readers()


def test_stopping_early_stops_the_reader():
    endless = ((k, 0.0, np.zeros((2, 2, 3), np.uint8)) for k in itertools.count())
    frames = _prefetched(endless, depth=2)
    assert [next(frames)[0] for _ in range(5)] == [0, 1, 2, 3, 4]
    frames.close()
    assert not _readers()
