"""``smallsize match --ssl-log``: the in-process match as an SSL log file — readable
by the league's format reader, the same match with or without it, the same bytes for
the same seed."""

from __future__ import annotations

import json

from experiments.cli import main
from sslproto.logfile import LogReader, MessageType, decode
from sslproto.messages import Referee


def _match(tmp_path, name: str) -> tuple[bytes, dict]:
    log, out = tmp_path / f"{name}.log", tmp_path / f"{name}.json"
    assert main(["match", "--duration", "10", "--seed", "4", "--ssl-log", str(log),
                 "--json", str(out)]) == 0
    return log.read_bytes(), json.loads(out.read_text())


def test_the_match_as_an_ssl_log(tmp_path, capsys):
    raw, doc = _match(tmp_path, "a")
    frames, geometry, commands, score = [], 0, [], None
    with LogReader(tmp_path / "a.log") as reader:
        for record in reader:
            msg = decode(record)
            if record.message_type == MessageType.SSL_REFBOX_2013:
                name = Referee.Command.Name(msg.command)
                if not commands or commands[-1] != name:
                    commands.append(name)
                score = (msg.blue.score, msg.yellow.score)
            else:
                assert record.message_type == MessageType.SSL_VISION_2014
                if msg.HasField("geometry"):
                    geometry += 1
                    assert msg.geometry.field.field_length == 9000   # Division B, mm
                else:
                    d = msg.detection
                    frames.append(d.frame_number)
                    assert len(d.robots_blue) == 6 and len(d.robots_yellow) == 6
                    assert all(abs(r.x) <= 4800 and abs(r.y) <= 3300 for r in d.robots_blue)
        assert not reader.truncated
    assert frames == list(range(len(frames)))                 # every camera frame, in order
    assert len(frames) >= 10 * 60                             # ≥ 10 s at 60 Hz
    assert geometry >= len(frames) // 180                     # every 3 s
    assert commands[:3] == ["STOP", "PREPARE_KICKOFF_BLUE", "NORMAL_START"]
    assert score == (doc["score"]["blue"], doc["score"]["yellow"])
    # The same seed gives the same bytes; recording does not change the match.
    raw_again, _ = _match(tmp_path, "b")
    assert raw_again == raw
    plain = tmp_path / "plain.json"
    assert main(["match", "--duration", "10", "--seed", "4", "--json", str(plain)]) == 0
    without = json.loads(plain.read_text())
    for d in (doc, without):
        d.pop("wall_time_s")
    assert without == doc
    capsys.readouterr()
