"""A networked match: ``sim serve --referee`` and two ``smallsize team`` processes,
talking only the league's protocols over multicast on the loopback interface (TTL 0).

It must play like the in-process ``smallsize match``: the referee's restarts are obeyed
(every stoppage is followed by a restart and play resumes), the ball is kicked hard
(shots), and robots of both teams play. Judged from the server's SSL log, as a league
tool would. The slower tier (three processes for ≈ 25 s of wall time).
"""

from __future__ import annotations

import itertools
import math
import random
import subprocess
import sys
from pathlib import Path

import pytest

from sslproto.logfile import LogReader, MessageType, decode
from sslproto.messages import Referee

pytestmark = pytest.mark.claims

SMALLSIZE = [sys.executable, "-c", "import sys; from experiments.cli import main; sys.exit(main())"]
SIM_S = 50.0
SPEED = 2.0
RESTARTS = {"PREPARE_KICKOFF_BLUE", "PREPARE_KICKOFF_YELLOW", "DIRECT_FREE_BLUE",
            "DIRECT_FREE_YELLOW", "FORCE_START"}


def _play(tmp_path: Path) -> Path:
    base = random.Random(7).randrange(20000, 40000) + (id(tmp_path) % 1000) * 5
    vision, referee = f"224.5.23.2:{base}", f"224.5.23.1:{base + 1}"
    control, blue, yellow = base + 2, base + 3, base + 4
    log = tmp_path / "match.log"
    server = subprocess.Popen(
        [*SMALLSIZE, "sim", "serve", "--seed", "4", "--speed", str(SPEED), "--duration",
         str(SIM_S), "--vision-address", vision, "--referee-address", referee,
         "--control-port", str(control), "--blue-port", str(blue), "--yellow-port",
         str(yellow), "--record", str(log)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = server.stdout.readline()
    assert line.startswith("serving"), line + server.stderr.read()
    wall_s = SIM_S / SPEED + 5.0
    teams = [subprocess.Popen(
        [*SMALLSIZE, "team", "--color", color, "--vision-address", vision,
         "--referee-address", referee, "--control", f"127.0.0.1:{port}",
         "--duration", str(wall_s)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for color, port in (("blue", blue), ("yellow", yellow))]
    try:
        _, err = server.communicate(timeout=wall_s + 60)
        assert server.returncode == 0, err
        for team in teams:
            _, team_err = team.communicate(timeout=60)
            assert team.returncode == 0, team_err
    finally:
        for proc in (server, *teams):
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
    return log


def test_a_networked_match_plays_like_the_in_process_one(tmp_path):
    log = _play(tmp_path)
    commands: list[tuple[float, str]] = []
    ball: list[tuple[float, float, float]] = []
    moved: dict[str, float] = {"blue": 0.0, "yellow": 0.0}
    last: dict[tuple[str, int], tuple[float, float]] = {}
    with LogReader(log) as reader:
        for record in reader:
            msg = decode(record)
            if record.message_type == MessageType.SSL_REFBOX_2013:
                name = Referee.Command.Name(msg.command)
                if not commands or commands[-1][1] != name:
                    commands.append((msg.packet_timestamp / 1e6, name))
            elif msg.HasField("detection"):
                d = msg.detection
                for b in d.balls[:1]:
                    ball.append((d.t_capture, b.x / 1000.0, b.y / 1000.0))
                for team, robots in (("blue", d.robots_blue), ("yellow", d.robots_yellow)):
                    for r in robots:
                        key = (team, r.robot_id)
                        p = (r.x / 1000.0, r.y / 1000.0)
                        if key in last:
                            moved[team] += math.dist(p, last[key])
                        last[key] = p
        assert not reader.truncated
    names = [n for _, n in commands]
    assert names[:3] == ["STOP", "PREPARE_KICKOFF_BLUE", "NORMAL_START"]
    # Restarts obeyed: every STOP after the kick-off is followed by a restart, and every
    # restart by play (NORMAL_START after a kick-off; a free kick is taken and play goes
    # on, which the referee shows by a later stoppage or the end of the log).
    stops = [i for i, n in enumerate(names) if n == "STOP" and i > 0]
    assert stops, names                                   # the game was stopped at least once
    for i in stops[:-1]:
        assert names[i + 1] in RESTARTS, names
    # Shots: the ball reached 2 m/s or more (a kick; dribbling tops out near 1 m/s).
    speeds = [math.dist(b[1:], a[1:]) / (b[0] - a[0])
              for a, b in itertools.pairwise(ball) if b[0] - a[0] > 1e-3]
    assert max(speeds) > 2.0
    # Both teams played: each team's robots travelled tens of metres in all.
    assert moved["blue"] > 20.0 and moved["yellow"] > 20.0, moved
