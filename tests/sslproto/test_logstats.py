"""``summarize``: counts, duration, frames per camera and the gaps of a camera that
drops out, on logs made with known contents."""

from __future__ import annotations

import pytest

from sslproto.logfile import LogFormatError
from sslproto.logstats import MAX_GAPS_LISTED, summarize
from tests.sslproto.logs import write_match_log


def test_counts_duration_and_frames(tmp_path):
    path = tmp_path / "m.log.gz"
    written = write_match_log(path, seconds=2.0, cameras=2)
    s = summarize(path)
    assert written == {"SSL_WrapperPacket": 1 + 2 * 120, "Referee": 20,
                       "TrackerWrapperPacket": 200}
    assert s.counts_by_type == {"SSL_REFBOX_2013": 20, "SSL_VISION_2014": 241,
                                "SSL_VISION_TRACKER_2020": 200}
    assert s.records == 461 and s.compressed and not s.indexed and not s.truncated
    assert s.frames_by_camera == {0: 120, 1: 120}
    assert s.geometry_packets == 1 and s.undecodable == 0
    # from the first record (the geometry at 0, or a camera frame up to 0.5 ms before it)
    # to the last tracker frame at 1.9901 s
    assert s.duration_s == pytest.approx(1.9901, abs=0.0006)
    assert s.duration_s >= 1.9901
    assert s.gap_count == 0 and s.gaps == ()


def test_a_camera_drop_out_is_one_gap_of_its_length(tmp_path):
    path = tmp_path / "drop.log"
    write_match_log(path, seconds=2.0, drop_camera_1=(0.49, 0.79))
    s = summarize(path)
    assert s.frames_by_camera[0] == 120
    assert s.frames_by_camera[1] == 120 - 18          # frames 30 .. 47 left out
    assert s.gap_count == 1
    (gap,) = s.gaps
    assert gap.camera_id == 1
    assert gap.length_s == pytest.approx(19 / 60, abs=0.0021)   # frame 29 → frame 48
    assert gap.start_s == pytest.approx(29 / 60 + 0.0005, abs=0.0011)
    assert summarize(path, gap_threshold_s=0.5).gap_count == 0
    assert summarize(path, gap_threshold_s=0.010).gap_count == 2 * 119 - 18


def test_only_the_longest_gaps_are_listed_but_all_are_counted(tmp_path):
    path = tmp_path / "m.log"
    write_match_log(path, seconds=3.0, cameras=1)
    s = summarize(path, gap_threshold_s=0.001)
    assert s.gap_count == 179
    assert len(s.gaps) == MAX_GAPS_LISTED
    lengths = [g.length_s for g in s.gaps]
    assert lengths == sorted(lengths, reverse=True)


def test_index_and_truncation_are_reported(tmp_path):
    path = tmp_path / "i.log"
    write_match_log(path, seconds=0.5, index=True)
    s = summarize(path)
    assert s.indexed and s.counts_by_type["SSL_INDEX_2021"] == 1
    cut = tmp_path / "cut.log"
    cut.write_bytes(path.read_bytes()[:-5])
    t = summarize(cut)
    assert t.truncated and not t.indexed and "SSL_INDEX_2021" not in t.counts_by_type
    assert t.records == s.records - 1
    assert t.to_json()["truncated_offset_bytes"] == t.truncated_offset_bytes


def test_not_a_log_file(tmp_path):
    (tmp_path / "x.log").write_text("hello")
    with pytest.raises(LogFormatError):
        summarize(tmp_path / "x.log")
