"""``smallsize log info|play`` end to end: a log made with known contents is summarized
(text and JSON), and played onto loopback multicast (interface 127.0.0.1, TTL 0) and
unicast 127.0.0.1, where receivers count what arrives. Bounded: logs of at most 0.5 s
played at 10× speed, a few hundred datagrams."""

from __future__ import annotations

import json
import socket

import pytest

import sslproto.player
from experiments.cli import build_parser, main
from sslproto.logfile import LogReader, MessageType, decode
from sslproto.messages import Referee, SSL_WrapperPacket, TrackerWrapperPacket
from sslproto.udp import Address, UdpReceiver
from tests.sslproto.logs import write_match_log


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def drain(rx: UdpReceiver) -> list[bytes]:
    out = []
    while (d := rx.receive(0.2)) is not None:
        out.append(d.payload)
    return out


@pytest.mark.parametrize("argv", [["log", "info", "f.log"], ["log", "play", "f.log"]])
def test_leaf_command_has_a_handler(argv):
    args = build_parser().parse_args(argv)
    assert args.func.__name__.startswith("_cmd_log")


def test_log_info_text(tmp_path, capsys):
    path = tmp_path / "m.log.gz"
    write_match_log(path, seconds=1.0, drop_camera_1=(0.49, 0.79))
    assert main(["log", "info", str(path)]) == 0
    out = capsys.readouterr().out
    assert f"{path}: 213 records over 0.990" in out and "(gzip)" in out
    assert "SSL_VISION_2014          103" in out
    assert "SSL_REFBOX_2013          10" in out
    assert "SSL_VISION_TRACKER_2020  100" in out
    assert "vision frames by camera: 0: 60, 1: 42; geometry packets: 1" in out
    assert "gaps > 80 ms between a camera's frames: 1" in out
    assert "  camera 1: 31" in out                     # 19 frames of 16.7 ms: ≈ 316.7 ms
    assert "truncated" not in out


def test_log_info_json_and_truncation(tmp_path, capsys):
    path = tmp_path / "m.log"
    write_match_log(path, seconds=0.5)
    cut = tmp_path / "cut.log"
    cut.write_bytes(path.read_bytes()[:-3])
    assert main(["log", "info", str(cut), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["truncated"] is True and doc["truncated_bytes"] > 0
    assert doc["frames_by_camera"] == {"0": 30, "1": 30}
    assert doc["records"] == 1 + 60 + 5 + 50 - 1
    assert main(["log", "info", str(cut)]) == 0
    assert "truncated: the last record (at byte" in capsys.readouterr().out


def test_log_info_bad_input_is_one_line(tmp_path, capsys):
    (tmp_path / "x.log").write_text("not a log at all")
    assert main(["log", "info", str(tmp_path / "x.log")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("smallsize log info: ") and "not an SSL log file" in err
    assert err.count("\n") == 1
    assert main(["log", "info", str(tmp_path / "missing.log")]) == 2
    err = capsys.readouterr().err
    assert "No such file" in err and err.count("\n") == 1


def test_log_play_onto_loopback_multicast(tmp_path, capsys):
    path = tmp_path / "m.log"
    written = write_match_log(path, seconds=0.3, cameras=2)
    vision = Address("224.5.23.2", free_udp_port())
    referee = Address("224.5.23.1", free_udp_port())
    tracker = Address("224.5.23.2", free_udp_port())
    with UdpReceiver(vision, "127.0.0.1") as rv, UdpReceiver(referee, "127.0.0.1") as rr, \
            UdpReceiver(tracker, "127.0.0.1") as rt:
        status = main(["log", "play", str(path), "--speed", "10",
                       "--vision-address", str(vision), "--referee-address", str(referee),
                       "--tracker-address", str(tracker)])
        got_vision, got_referee, got_tracker = drain(rv), drain(rr), drain(rt)
    assert status == 0
    out = capsys.readouterr().out
    assert "multicast via 127.0.0.1, TTL 0" in out
    assert written == {"SSL_WrapperPacket": 37, "Referee": 3, "TrackerWrapperPacket": 30}
    assert "sent 70 packets (SSL_REFBOX_2013 3, SSL_VISION_2014 37, " \
           "SSL_VISION_TRACKER_2020 30)" in out
    recorded = list(LogReader(path))
    assert got_vision == [r.payload for r in recorded
                          if r.message_type == MessageType.SSL_VISION_2014]
    assert len(got_referee) == 3 and len(got_tracker) == 30
    assert [Referee.FromString(p).command_counter for p in got_referee] == [0, 1, 2]
    frames = [SSL_WrapperPacket.FromString(p) for p in got_vision]
    assert TrackerWrapperPacket.FromString(got_tracker[-1]).tracked_frame.frame_number == 29
    (geometry,) = [f for f in frames if f.HasField("geometry")]
    assert [geometry] == [m for m in map(decode, recorded)
                          if isinstance(m, SSL_WrapperPacket) and m.HasField("geometry")]
    assert geometry.geometry.field.field_length == 9000


def test_log_play_unicast_and_max_seconds(tmp_path, capsys):
    path = tmp_path / "m.log.gz"
    write_match_log(path, seconds=0.5, cameras=1)
    vision = Address("127.0.0.1", free_udp_port())
    with UdpReceiver(vision) as rv:
        status = main(["log", "play", str(path), "--speed", "10", "--max-seconds", "0.1",
                       "--vision-address", str(vision),
                       "--referee-address", f"127.0.0.1:{free_udp_port()}",
                       "--tracker-address", f"127.0.0.1:{free_udp_port()}"])
        got = drain(rv)
    assert status == 0
    out = capsys.readouterr().out
    assert "stopped at --max-seconds" in out
    frames = [SSL_WrapperPacket.FromString(p) for p in got]
    # the geometry at 0 s, camera frames 0 .. 5 (frame 0 may be received up to 0.5 ms
    # before the geometry), and frame 6 (at 100.5 ± 1 ms) only if it is within 0.1 s
    # of the first record
    geometry = [f for f in frames if f.HasField("geometry")]
    detections = [f.detection.frame_number for f in frames if f.HasField("detection")]
    assert len(geometry) == 1
    assert detections in ([0, 1, 2, 3, 4, 5], [0, 1, 2, 3, 4, 5, 6])


def test_log_play_refuses_bad_flags_in_one_line(tmp_path, capsys):
    path = tmp_path / "m.log"
    write_match_log(path, seconds=0.1)
    for flags, why in [(["--vision-address", "vision:10006"], "IPv4"),
                       (["--speed", "0"], "must be > 0"),
                       (["--ttl", "300"], "[0, 255]"),
                       (["--multicast-interface", "eth0"], "IPv4 address")]:
        with pytest.raises(SystemExit) as caught:
            main(["log", "play", str(path), *flags])
        assert caught.value.code == 2
        err = capsys.readouterr().err
        assert why in err and err.count("\n") == 1, err
    (tmp_path / "bad.log").write_bytes(b"SSL_LOG_FILE\x00\x00\x00\x09")
    assert main(["log", "play", str(tmp_path / "bad.log")]) == 2
    assert "unsupported SSL log file version 9" in capsys.readouterr().err


def test_log_play_interrupted_is_one_line(tmp_path, capsys, monkeypatch):
    path = tmp_path / "m.log"
    write_match_log(path, seconds=0.1)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sslproto.player, "play", interrupted)
    port = free_udp_port()
    assert main(["log", "play", str(path), "--vision-address", f"127.0.0.1:{port}",
                 "--referee-address", f"127.0.0.1:{port}",
                 "--tracker-address", f"127.0.0.1:{port}"]) == 130
    assert capsys.readouterr().err == "smallsize log play: interrupted; nothing written\n"
