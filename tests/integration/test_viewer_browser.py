"""The web viewer in a real browser (headless Chromium driven by Playwright).

* a short served simulation (``sim serve`` on loopback multicast, TTL 0, interface
  127.0.0.1, with its heading estimates): the robots are drawn where the detection
  packets say (the page's frame is looked up by its frame number among the packets this
  test received itself, and the drawn pixels are checked against the projection of the
  field into the canvas), the referee panel shows a command the referee sent, believed
  headings reach the plot, and the page survives the stream stopping (the simulation is
  paused) and resuming;
* a short SSL log: scrubbing the timeline moves the robots, frame steps, jumps to events,
  play, and the referee panel at known frames;
* ``match --view``: the in-process match on the page with believed headings, and the
  same match result with and without ``--view``.

A screenshot per scenario goes to pytest's tmp folder. Skipped, with the reason, when
Chromium or Playwright is missing (``.ci/run`` installs Debian's ``chromium``).
The browser scenarios are in the slower tier (``-m claims``); the result check is not.
"""

from __future__ import annotations

import math
import os
import shutil
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from sslproto.logfile import LogWriter
from sslproto.messages import GameEvent, Referee, SimulatorCommand, SSL_WrapperPacket
from sslproto.udp import Address, UdpReceiver
from tests.integration.ports import free_ports
from viewer.app import LiveView, recording_view
from vision.field import Field
from vision.wire import field_size

SMALLSIZE = [sys.executable, "-c", "import sys; from experiments.cli import main; sys.exit(main())"]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PIXEL_TOLERANCE = 2.0
"""Drawn robot centre against the expected projection, px."""
TEAM_RGB = {"blue": (0x2F, 0x7F, 0xE0), "yellow": (0xF0, 0xD0, 0x00)}


@pytest.fixture(scope="module")
def browser():
    if CHROMIUM is None:
        pytest.skip("no Chromium on this machine (apt-get install chromium; .ci/run does)")
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="playwright (the test extra) drives the browser")
    args = ["--no-sandbox"] if os.geteuid() == 0 else []
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=args)
        yield b
        b.close()


def _page(browser, url: str, width: int = 1280, height: int = 760):
    page = browser.new_page(viewport={"width": width, "height": height})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    page.wait_for_function("window.viewerDebug !== undefined")
    return page, errors


def _expected_pixel(page, field: Field, x_m: float, y_m: float) -> tuple[float, float]:
    """The canvas projection stated independently of the page's code: the field plus
    its run-off (or goal depth, if deeper) fits the canvas, centred, y up."""
    w, h = page.evaluate("[document.getElementById('field').clientWidth, "
                         "document.getElementById('field').clientHeight]")
    half_x = field.length_m / 2 + max(field.boundary_width_m, field.goal_depth_m)
    half_y = field.width_m / 2 + field.boundary_width_m
    scale = min(w / (2 * half_x), h / (2 * half_y))
    return w / 2 + x_m * scale, h / 2 - y_m * scale


def _screenshot_rgb(page, path) -> np.ndarray:
    import cv2

    png = page.screenshot(path=str(path))
    return cv2.cvtColor(cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR),
                        cv2.COLOR_BGR2RGB)


def _check_drawn_in_team_colour(image: np.ndarray, robots: list[dict]) -> None:
    """The disc of every robot is in its team's colour beside the centre (the id is
    written on the centre)."""
    for r in robots:
        x, y = round(r["pageX"] - 5), round(r["pageY"])
        got = image[y, x].astype(int)
        want = np.array(TEAM_RGB[r["team"]])
        assert np.abs(got - want).max() <= 40, (r, got.tolist())


# ------------------------------------------------------------------ live simulation


class _Packets:
    """What this test receives itself on the served groups: detections by frame number
    and the referee commands."""

    def __init__(self, vision: Address, referee: Address) -> None:
        self.vision = UdpReceiver(vision)
        self.referee = UdpReceiver(referee)
        self.frames: dict[int, dict[tuple[str, int], tuple[float, float]]] = {}
        self.commands: set[str] = set()

    def drain(self) -> None:
        while (d := self.vision.receive(0.0)) is not None:
            p = SSL_WrapperPacket.FromString(d.payload)
            if p.HasField("detection"):
                robots = {}
                for team, group in (("blue", p.detection.robots_blue),
                                    ("yellow", p.detection.robots_yellow)):
                    for r in group:
                        robots[(team, r.robot_id)] = (r.x / 1000.0, r.y / 1000.0)
                self.frames[p.detection.frame_number] = robots
        while (d := self.referee.receive(0.0)) is not None:
            self.commands.add(Referee.Command.Name(Referee.FromString(d.payload).command))

    def close(self) -> None:
        self.vision.close()
        self.referee.close()


def _wait(page, packets: _Packets, predicate: str, timeout_s: float = 20.0) -> dict:
    deadline = time.monotonic() + timeout_s
    while True:
        packets.drain()
        state = page.evaluate("window.viewerDebug.state()")
        if page.evaluate(predicate):
            return state
        assert time.monotonic() < deadline, (predicate, state)
        time.sleep(0.05)


@pytest.mark.claims
def test_a_served_simulation_live(browser, tmp_path):
    control, blue, yellow, vision_port, referee_port, estimate_port = free_ports(6)
    vision = Address("224.5.23.2", vision_port)
    referee = Address("224.5.23.1", referee_port)
    estimates = Address("224.5.23.2", estimate_port)
    live = LiveView(vision, referee, estimates, port=0)
    live.start()
    packets = _Packets(vision, referee)
    proc = subprocess.Popen(
        [*SMALLSIZE, "sim", "serve", "--duration", "60", "--seed", "3",
         "--control-port", str(control), "--blue-port", str(blue), "--yellow-port",
         str(yellow), "--vision-address", str(vision), "--referee-address", str(referee),
         "--estimate-address", str(estimates), "--multicast-interface", "127.0.0.1",
         "--ttl", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sim = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        assert proc.stdout.readline().startswith("serving")
        page, errors = _page(browser, live.server.url)
        _wait(page, packets, "window.viewerDebug.state().frames > 30 && "
                             "window.viewerDebug.state().hasField && "
                             "window.viewerDebug.state().plotted === 12")
        # pause the simulation: the stream stops, the last frame stays on the page
        pause = SimulatorCommand()
        pause.control.simulation_speed = 0.0
        sim.sendto(pause.SerializeToString(), ("127.0.0.1", control))
        stale = _wait(page, packets, "window.viewerDebug.state().ageS > 1.5")
        time.sleep(0.2)
        packets.drain()
        robots = page.evaluate("window.viewerDebug.robots()")
        seen = packets.frames[stale["frameNumber"]]        # the packet the page drew
        field = Field.division_b()
        assert len(robots) == 12
        for r in robots:
            x_m, y_m = seen[(r["team"], r["id"])]
            assert (r["x"], r["y"]) == pytest.approx((x_m, y_m), abs=1e-4)
            ex, ey = _expected_pixel(page, field, x_m, y_m)
            assert math.hypot(r["px"] - ex, r["py"] - ey) <= PIXEL_TOLERANCE, r
        image = _screenshot_rgb(page, tmp_path / "live_stopped.png")
        _check_drawn_in_team_colour(image, robots)
        assert "no data for" in page.inner_text("#status")
        panel = page.evaluate("window.viewerDebug.referee()")
        assert any(c in panel for c in packets.commands), (panel, packets.commands)
        assert "NORMAL_FIRST_HALF" in panel
        # resume: frames flow again and the page follows
        resume = SimulatorCommand()
        resume.control.simulation_speed = 1.0
        sim.sendto(resume.SerializeToString(), ("127.0.0.1", control))
        _wait(page, packets, f"window.viewerDebug.state().frames > {stale['frames'] + 30} && "
                             "window.viewerDebug.state().ageS < 0.5")
        assert page.inner_text("#status").startswith("live:")
        assert "no data" not in page.inner_text("#status")
        _screenshot_rgb(page, tmp_path / "live_resumed.png")
        # ten tabs at 60 Hz: every tab follows, the listener hands on every frame
        tabs = [page] + [_page(browser, live.server.url, 640, 400)[0] for _ in range(9)]
        marks = [t.evaluate("window.viewerDebug.state().frames") for t in tabs]
        for tab, mark in zip(tabs, marks, strict=True):
            _wait(tab, packets, f"window.viewerDebug.state().frames > {mark + 60}")
        assert live.server.counters().clients == 10
        sim.sendto(pause.SerializeToString(), ("127.0.0.1", control))
        time.sleep(0.5)
        assert live.server.counters().frames_published == live.listener.state.frames
        assert errors == []
        for tab in tabs:
            tab.close()
    finally:
        sim.close()
        proc.terminate()
        proc.communicate(timeout=30)
        packets.close()
        live.close()


def test_sim_serve_publishes_true_and_believed_headings():
    """The estimate side channel: every present robot's true heading and the one its
    estimator holds, one datagram a frame; the simulation is the same without it."""
    from sim2d.server import ServerConfig, SimServer
    from sslproto.messages import HeadingEstimates, RobotControl

    spin = RobotControl()
    wheels = spin.robot_commands.add(id=2).move_command.wheel_velocity
    wheels.front_right = wheels.back_right = wheels.back_left = wheels.front_left = 0.3

    class Collect:
        def __init__(self) -> None:
            self.payloads: list[bytes] = []

        def send(self, payload: bytes) -> int:
            self.payloads.append(payload)
            return len(payload)

    port = free_ports(1)[0]
    receiver = UdpReceiver(Address("127.0.0.1", port))
    runs = {}
    try:
        for name, estimates in (("with", Address("127.0.0.1", port)), ("without", None)):
            config = ServerConfig(seed=7, control_port=0, blue_port=0, yellow_port=0,
                                  mode="encoder", estimates=estimates)
            with SimServer(config, vision_sender=Collect()) as server:
                seen = []                           # truth and belief at each frame
                server.add_frame_hook(lambda s, seen=seen: seen.append(
                    (s.world.robot_poses(),
                     {key: s.world.robot_estimate(*key) for key in s.keys})))
                for _ in range(30):                 # 30 camera frames, blue 2 spinning
                    server.handle("blue", spin.SerializeToString())
                    server.world.step(14)
                runs[name] = (seen[-1][0], server.counters.estimate_packets, seen[-1][1])
        got = []
        while (d := receiver.receive(0.5 if not got else 0.1)) is not None:
            got.append(HeadingEstimates.FromString(d.payload))
    finally:
        receiver.close()
    poses, sent, believed = runs["with"]
    assert sent == 30 and len(got) == 30 and runs["without"][1] == 0
    assert poses == runs["without"][0]               # the same world, bit for bit
    last = got[-1]
    assert last.frame_number == 29 and len(last.robots) == 12
    truth = {(team, rid): th for team, rid, _, _, th in poses}
    for r in last.robots:
        key = ("blue" if r.robot_id.team == 2 else "yellow", r.robot_id.id)
        assert r.true_heading == truth[key] and r.believed_heading == believed[key]
        assert r.estimator == "encoder"
    spinning = next(r for r in last.robots if r.robot_id.id == 2 and r.robot_id.team == 2)
    assert abs(spinning.true_heading) > 0.2                          # it turned
    assert spinning.believed_heading != spinning.true_heading        # and drifted apart


def test_view_cli_errors_are_one_line(tmp_path, capsys):
    from experiments.cli import main

    (tmp_path / "bad.jsonl").write_text("{}\n", encoding="utf-8")
    (tmp_path / "bad.log").write_bytes(b"not a log")
    taken = socket.socket()
    taken.bind(("127.0.0.1", 0))
    taken.listen()
    try:
        cases = {
            "--log " + str(tmp_path / "missing.log"): "No such file or directory",
            "--log " + str(tmp_path / "bad.log"): "not an SSL log file",
            "--log " + str(tmp_path / "bad.jsonl"): "bad.jsonl:1: not a match log line",
            f"--port {taken.getsockname()[1]}": "is already in use by another program",
        }
        for args, message in cases.items():
            assert main(["view", *args.split()]) == 2, args
            err = capsys.readouterr().err
            assert err.startswith("smallsize view: ") and message in err, err
            assert err.count("\n") == 1, err
        with pytest.raises(SystemExit) as usage:          # argparse's own exit
            main(["view", "--vision-address", "224.5.23.2"])
        assert usage.value.code == 2
        assert "expected HOST:PORT" in capsys.readouterr().err
    finally:
        taken.close()


# ------------------------------------------------------------------ a log


def _log(path) -> None:
    """Blue 0 crosses the field at 1 m/s, yellow 3 stands; a goal at frame 90, a foul
    at frame 100 (60 Hz, 150 frames)."""
    geometry = SSL_WrapperPacket()
    geometry.geometry.field.CopyFrom(field_size(Field.division_b()))
    with LogWriter(path) as w:
        w.write(0, 4, geometry.SerializeToString())
        counter, score, command, events = 0, 0, "NORMAL_START", []
        for k in range(150):
            t = k / 60.0
            if k == 90:
                counter, score, command = 1, 1, "STOP"
                events = [GameEvent.Type.Value("GOAL")]
            if k == 100:
                counter, command = 2, "DIRECT_FREE_YELLOW"
                events = [*events, GameEvent.Type.Value("BOT_PUSHED_BOT")]
            ref = Referee(packet_timestamp=1, stage=Referee.Stage.Value("NORMAL_FIRST_HALF"),
                          stage_time_left=int((300 - t) * 1e6),
                          command=Referee.Command.Value(command), command_counter=counter,
                          command_timestamp=1)
            for info, name, s in ((ref.blue, "Blue", score), (ref.yellow, "Yellow", 0)):
                info.name, info.score = name, s
                info.red_cards = info.yellow_cards = info.timeouts = info.timeout_time = 0
                info.goalkeeper = 0
            for kind in events:
                ref.game_events.add(type=kind)
            ns = round(t * 1e9)
            w.write(ns, 3, ref.SerializeToString())
            p = SSL_WrapperPacket()
            d = p.detection
            d.frame_number, d.t_capture, d.t_sent, d.camera_id = k, t, t, 0
            d.robots_blue.add(confidence=1, robot_id=0, x=-4000 + 1000 * t, y=-1000,
                              orientation=0.3, pixel_x=0, pixel_y=0)
            d.robots_yellow.add(confidence=1, robot_id=3, x=2000, y=1500, orientation=3.0,
                                pixel_x=0, pixel_y=0)
            d.balls.add(confidence=1, x=0, y=0, pixel_x=0, pixel_y=0)
            w.write(ns, 4, p.SerializeToString())


def _robot(page, team: str, rid: int) -> dict:
    return next(r for r in page.evaluate("window.viewerDebug.robots()")
                if (r["team"], r["id"]) == (team, rid))


@pytest.mark.claims
def test_a_log_scrubbed_stepped_and_played(browser, tmp_path):
    _log(tmp_path / "short.log")
    server, frames = recording_view(tmp_path / "short.log", port=0)
    assert frames == 150
    server.start()
    try:
        page, errors = _page(browser, server.url)
        page.wait_for_function("window.viewerDebug.state().recordingFrames === 150")
        field = Field.division_b()
        start = _robot(page, "blue", 0)
        assert start["x"] == pytest.approx(-4.0)
        # scrub the timeline to frame 120: the robot has moved 2 m
        page.locator("#timeline").fill("120")
        assert page.evaluate("window.viewerDebug.state().index") == 120
        moved = _robot(page, "blue", 0)
        assert moved["x"] == pytest.approx(-2.0)
        ex, ey = _expected_pixel(page, field, -2.0, -1.0)
        assert math.hypot(moved["px"] - ex, moved["py"] - ey) <= PIXEL_TOLERANCE
        assert moved["px"] - start["px"] > 100            # it moved across the screen
        page.wait_for_timeout(100)
        image = _screenshot_rgb(page, tmp_path / "log_scrubbed.png")
        _check_drawn_in_team_colour(image, page.evaluate("window.viewerDebug.robots()"))
        panel = page.evaluate("window.viewerDebug.referee()")
        assert "DIRECT_FREE_YELLOW" in panel and "1 : 0" in panel and "BOT_PUSHED_BOT" in panel
        # step back one frame, then jump to the previous event (the goal's STOP)
        page.click("#step-back")
        assert page.evaluate("window.viewerDebug.state().index") == 119
        page.click("#prev-event")
        assert page.evaluate("window.viewerDebug.state().index") == 100  # the foul
        page.click("#prev-event")
        assert page.evaluate("window.viewerDebug.state().index") == 90   # the goal
        panel = page.evaluate("window.viewerDebug.referee()")
        assert "STOP" in panel and "1 : 0" in panel
        page.click("#step-forward")
        assert page.evaluate("window.viewerDebug.state().index") == 91
        # the event list names the goal and the foul
        options = page.locator("#events option").all_inner_texts()
        assert any("goal blue (1:0)" in o for o in options)
        assert any("BOT_PUSHED_BOT → DIRECT_FREE_YELLOW" in o for o in options)
        # play from the start at 4×: the page advances by itself
        page.locator("#timeline").fill("0")
        page.select_option("#speed", "4")
        page.click("#play")
        page.wait_for_function("window.viewerDebug.state().index > 60")
        page.click("#play")
        assert _robot(page, "blue", 0)["x"] > -3.0
        _screenshot_rgb(page, tmp_path / "log_played.png")
        assert errors == []
        page.close()
    finally:
        server.stop()


# ------------------------------------------------------------------ match --view


def test_match_view_leaves_the_result_unchanged():
    """Watching is reading: the same seed gives the same match with and without the
    viewer (here nobody watches; the feed still encodes and serves every frame)."""
    from experiments.match import MatchConfig, run_match

    def played(**view) -> dict:
        doc = run_match(MatchConfig(duration_s=0.5, seed=5, robots_per_team=2,
                                    **view)).to_json()
        doc.pop("wall_time_s")
        return doc

    viewed = played(view_port=0, view_speed=1000.0)
    assert viewed == played()
    assert viewed["sim_time_s"] > 10.0  # kick-off preparation and the two short halves


@pytest.mark.claims
def test_match_view_in_the_browser(browser, tmp_path):
    port = free_ports(1, socket.SOCK_STREAM)[0]
    proc = subprocess.Popen([*SMALLSIZE, "match", "--duration", "20", "--seed", "4",
                             "--view", "--view-port", str(port), "--view-speed", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().startswith(f"viewer on http://127.0.0.1:{port}/")
        deadline = time.monotonic() + 30
        while True:   # the server is up once the match has been set up
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert time.monotonic() < deadline
                time.sleep(0.1)
        page, errors = _page(browser, f"http://127.0.0.1:{port}/")
        page.wait_for_function("window.viewerDebug.state().frames > 60 && "
                               "window.viewerDebug.state().plotted === 12", timeout=30_000)
        robots = page.evaluate("window.viewerDebug.robots()")
        assert len(robots) == 12
        legend = page.inner_text("#plot-legend")
        assert "blue/0" in legend and "yellow/5" in legend
        assert page.evaluate("window.viewerDebug.referee()").count("NORMAL_FIRST_HALF") == 1
        _screenshot_rgb(page, tmp_path / "match_view.png")
        assert errors == []
        page.close()
    finally:
        proc.terminate()
        proc.communicate(timeout=30)
