"""The output discipline (experiments/outputs.py) and the issue's data-loss probes.

Each probe of the "Reliability" issue is a test here: a self-overwriting ``vision track``
keeps its input byte-identical; an existing output is kept without ``--force`` and
replaced with it; an interrupt (KeyboardInterrupt raised inside the work, SIGTERM, or a
real SIGINT to a running ``sim render``) leaves the earlier files intact, no temporaries,
one line on stderr and exit status 130.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from experiments.cli import main
from experiments.outputs import (
    TEMP_MARK,
    OutputError,
    OutputSet,
    check_file,
    check_folder,
    pool_map,
    write_text,
)
from vision.io import PoseRow


def cli(capsys, argv):
    """(exit status, stdout, stderr) of ``smallsize ARGV`` in this process."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if TEMP_MARK in p.name]


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# ------------------------------------------------------------------ the helper


def test_commit_replaces_and_leaves_no_temporaries(tmp_path):
    target = tmp_path / "sub" / "a.txt"
    with OutputSet() as out:
        tmp = out.file(target)
        assert tmp.parent == target.parent and tmp.suffix == ".txt" and TEMP_MARK in tmp.name
        tmp.write_text("new", encoding="utf-8")
        assert not target.exists()          # nothing replaced before the commit
    assert target.read_text(encoding="utf-8") == "new"
    assert temporaries(tmp_path) == []


def test_an_exception_discards_everything(tmp_path):
    old = tmp_path / "a.txt"
    old.write_text("old", encoding="utf-8")
    with pytest.raises(KeyboardInterrupt), OutputSet(force=True) as out:
        out.file(old).write_text("half", encoding="utf-8")
        out.file(tmp_path / "made" / "b.txt").write_text("b", encoding="utf-8")
        raise KeyboardInterrupt
    assert old.read_text(encoding="utf-8") == "old"
    assert not (tmp_path / "made").exists()   # a folder made for the set and left empty
    assert temporaries(tmp_path) == []


def test_a_multi_file_set_commits_all_or_nothing(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old a", encoding="utf-8")
    b.write_text("old b", encoding="utf-8")
    out = OutputSet(force=True)
    out.file(a).write_text("new a", encoding="utf-8")
    out.file(b)                                  # never written: the set must not commit
    with pytest.raises(OutputError, match="was not written"):
        out.commit()
    assert (a.read_text(encoding="utf-8"), b.read_text(encoding="utf-8")) == ("old a",
                                                                                "old b")
    assert temporaries(tmp_path) == []


def test_a_folder_is_staged_and_its_files_replaced_together(tmp_path):
    folder = tmp_path / "render"
    folder.mkdir()
    (folder / "keep.txt").write_text("not ours", encoding="utf-8")
    (folder / "video.avi").write_bytes(b"old")
    with OutputSet() as out:
        stage = out.folder(folder)
        assert stage.parent == folder and TEMP_MARK in stage.name
        (stage / "video.avi").write_bytes(b"new")
        (stage / "truth.csv").write_text("t", encoding="utf-8")
        assert (folder / "video.avi").read_bytes() == b"old"
    assert (folder / "video.avi").read_bytes() == b"new"
    assert (folder / "truth.csv").read_text(encoding="utf-8") == "t"
    assert (folder / "keep.txt").read_text(encoding="utf-8") == "not ours"
    assert temporaries(tmp_path) == []


def test_checks_refuse_inputs_existing_files_and_folders(tmp_path):
    src = tmp_path / "in.avi"
    src.write_bytes(b"video")
    link = tmp_path / "link.avi"
    link.symlink_to(src)
    hard = tmp_path / "hard.avi"
    os.link(src, hard)
    for same in (src, link, hard, tmp_path / "." / "in.avi"):
        with pytest.raises(OutputError, match="input"):
            check_file(same, inputs=[src], force=True)
    with pytest.raises(OutputError, match="exists; pass --force"):
        check_file(src, option="--json")
    assert check_file(src, force=True) == src
    with pytest.raises(OutputError, match="is a folder"):
        check_file(tmp_path)
    with pytest.raises(OutputError, match="not a folder"):
        check_file(src / "x.csv")
    with pytest.raises(OutputError, match="is a file"):
        check_folder(src)
    with pytest.raises(OutputError, match="would replace the input"):
        check_folder(tmp_path, inputs=[src], names=["in.avi"])
    out = OutputSet(force=True)
    out.file(tmp_path / "a.json", "--json")
    with pytest.raises(OutputError, match="also the output of --json"):
        out.file(tmp_path / "a.json", "--log")
    out.discard()
    assert src.read_bytes() == b"video"


def test_write_text_keeps_the_permissions_of_a_replaced_file(tmp_path):
    path = tmp_path / "robot.toml"
    path.write_text("old", encoding="utf-8")
    path.chmod(0o600)
    write_text(path, "new")
    assert path.read_text(encoding="utf-8") == "new"
    assert path.stat().st_mode & 0o777 == 0o600


def _sleep_and_return(x: int) -> int:
    time.sleep(30.0)
    return x


def _sigint_ignored(_: int) -> bool:
    return signal.getsignal(signal.SIGINT) is signal.SIG_IGN


def test_pool_workers_ignore_sigint():
    assert pool_map(_sigint_ignored, range(2), jobs=2) == [True, True]


def test_an_interrupt_stops_the_pool_workers():
    # Workers busy for 30 s; the parent gets Ctrl-C after 0.5 s: no waiting for them,
    # no worker left behind.
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    started = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            pool_map(_sleep_and_return, range(4), jobs=2)
    finally:
        timer.cancel()
    assert time.monotonic() - started < 10.0
    # Terminated workers are reaped by active_children(); give the OS a moment to
    # deliver their exit (they are gone long before their 30 s of work).
    deadline = time.monotonic() + 5.0
    while multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert multiprocessing.active_children() == []


# -------------------------------------------------------------- the probes


def test_config_dump_keeps_an_edited_file_without_force(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    path.write_text("# edited\n", encoding="utf-8")
    for group in (["config"], ["sim", "config"]):
        code, _, err = cli(capsys, [*group, "dump", "--out", path])
        assert code == 2
        assert "--out" in one_line(err) and "--force" in err
        assert path.read_text(encoding="utf-8") == "# edited\n"
    code, out, _ = cli(capsys, ["config", "dump", "--out", path, "--force"])
    assert code == 0 and "wrote" in out
    assert path.read_text(encoding="utf-8").startswith("[robot]")
    assert temporaries(tmp_path) == []


class _FakeFrame:
    def __init__(self, k: int) -> None:
        self.robots = (object(),)
        self.k = k

    def pose_rows(self):
        yield PoseRow(self.k, self.k / 60.0, "blue", 3, 0.1 * self.k, 0.2, 0.3, 0.9)


class _FakeTracking:
    """Stands in for vision.track.track_video: ``frames`` frames, then maybe a Ctrl-C."""

    skipped_frames = 0
    fps = 60.0

    def __init__(self, frames: int, interrupt: bool) -> None:
        self.frames, self.interrupt = frames, interrupt

    def __iter__(self):
        for k in range(self.frames):
            yield _FakeFrame(k)
        if self.interrupt:
            raise KeyboardInterrupt

    def media_summary(self) -> str:
        return f"{self.frames} frames tracked, 0 skipped, {self.fps:g} fps"

    def check_media(self) -> None:
        """A clean fake video: nothing to refuse."""


@pytest.fixture
def fake_track(monkeypatch):
    """Make ``vision track`` read nothing: ``calls`` records each run's (frames, interrupt)."""
    import vision.track

    plan = {"frames": 5, "interrupt": False, "calls": 0}

    def track_video(video, calib, **kwargs):
        plan["calls"] += 1
        return _FakeTracking(plan["frames"], plan["interrupt"])

    monkeypatch.setattr(vision.track, "track_video", track_video)
    return plan


def test_track_refuses_to_write_over_its_input_video(tmp_path, capsys, fake_track):
    video = tmp_path / "in" / "self.avi"
    video.parent.mkdir()
    video.write_bytes(os.urandom(4096))
    before = video.read_bytes()
    calib = tmp_path / "calib.yaml"
    calib.write_text("%YAML:1.0\n", encoding="utf-8")
    for out, extra in ((video, []), (video, ["--force"]), (calib, ["--force"])):
        code, _, err = cli(capsys, ["vision", "track", video, "--calib", calib,
                                    "--out", out, *extra])
        assert code == 2
        line = one_line(err)
        assert line.startswith("smallsize vision track: --out:") and "input" in line
    assert video.read_bytes() == before
    assert fake_track["calls"] == 0              # refused before anything was read
    assert temporaries(tmp_path) == []


def test_track_keeps_an_existing_csv_without_force_and_replaces_it_with(tmp_path, capsys,
                                                                      fake_track):
    video, calib, keep = tmp_path / "v.avi", tmp_path / "c.yaml", tmp_path / "keep.csv"
    video.write_bytes(b"v")
    calib.write_text("c", encoding="utf-8")
    keep.write_text("good\n" * 961, encoding="utf-8")
    before = keep.read_bytes()
    code, _, err = cli(capsys, ["vision", "track", video, "--calib", calib, "--out", keep])
    assert code == 2 and "--force" in one_line(err) and keep.read_bytes() == before
    code, out, err = cli(capsys, ["vision", "track", video, "--calib", calib, "--out", keep,
                                  "--force"])
    assert code == 0, err
    assert "5 rows" in out
    assert len(keep.read_text(encoding="utf-8").splitlines()) == 6
    assert temporaries(tmp_path) == []


def test_ctrl_c_during_track_keeps_the_old_csv(tmp_path, capsys, fake_track):
    video, calib, keep = tmp_path / "v.avi", tmp_path / "c.yaml", tmp_path / "keep.csv"
    video.write_bytes(b"v")
    calib.write_text("c", encoding="utf-8")
    keep.write_text("good\n" * 961, encoding="utf-8")
    before = keep.read_bytes()
    fake_track.update(frames=237, interrupt=True)
    code, _, err = cli(capsys, ["vision", "track", video, "--calib", calib, "--out", keep,
                                "--force"])
    assert code == 130
    assert one_line(err) == "smallsize vision track: interrupted; nothing written"
    assert keep.read_bytes() == before
    assert temporaries(tmp_path) == []


def _old_render(folder: Path) -> dict[str, bytes]:
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("video.avi", "video.mp4", "calibration.yaml", "truth.csv"):
        (folder / name).write_bytes(f"old {name}".encode())
    return snapshot(folder)


def test_interrupted_render_keeps_the_old_files(tmp_path, capsys, monkeypatch):
    from sim2d import World

    real_run_for = World.run_for

    def run_for(self, seconds):
        real_run_for(self, 0.1)       # some frames are recorded, then Ctrl-C
        raise KeyboardInterrupt

    monkeypatch.setattr(World, "run_for", run_for)
    folder = tmp_path / "render"
    before = _old_render(folder)
    code, _, err = cli(capsys, ["sim", "render", "demo", "--out", folder])
    assert code == 130
    assert one_line(err) == "smallsize sim render: interrupted; nothing written"
    assert snapshot(folder) == before
    assert temporaries(tmp_path) == []
    # A new folder is not left behind either.
    code, _, err = cli(capsys, ["sim", "render", "demo", "--out", tmp_path / "new" / "r"])
    assert code == 130 and not (tmp_path / "new").exists()


def test_sigterm_takes_the_path_of_ctrl_c(tmp_path, capsys, monkeypatch):
    from sim2d import World

    real_run_for = World.run_for

    def run_for(self, seconds):
        real_run_for(self, 0.05)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5.0)               # the handler interrupts this
        raise AssertionError("SIGTERM did not interrupt the command")

    monkeypatch.setattr(World, "run_for", run_for)
    previous = signal.getsignal(signal.SIGTERM)
    folder = tmp_path / "render"
    before = _old_render(folder)
    code, _, err = cli(capsys, ["sim", "render", "demo", "--out", folder])
    assert code == 130
    assert one_line(err) == "smallsize sim render: interrupted; nothing written"
    assert snapshot(folder) == before and temporaries(tmp_path) == []
    assert signal.getsignal(signal.SIGTERM) is previous   # main() restores the handler


def test_an_interrupt_swallowed_by_a_native_callback_still_stops_the_command(
        tmp_path, capsys, monkeypatch):
    """A SIGINT handled inside a ctypes callback (as during numba's compilation) is dropped
    by ctypes; the command must still stop with 130 and one line, the old files intact."""
    import ctypes

    from sim2d import World

    libc = ctypes.CDLL(None)
    compare = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)
    swallowed = []

    def in_native_code(a, b):
        os.kill(os.getpid(), signal.SIGINT)   # handled here, inside the callback
        swallowed.append(True)                # not reached: the handler raised
        return 0

    callback = compare(in_native_code)

    def run_for(self, seconds):
        values = (ctypes.c_int * 2)(2, 1)
        libc.qsort(values, 2, ctypes.sizeof(ctypes.c_int), callback)
        time.sleep(5.0)               # the redelivered interrupt ends this
        raise AssertionError("the swallowed SIGINT was not delivered again")

    monkeypatch.setattr(World, "run_for", run_for)
    folder = tmp_path / "render"
    before = _old_render(folder)
    code, _, err = cli(capsys, ["sim", "render", "demo", "--out", folder])
    assert code == 130 and swallowed == []
    assert one_line(err) == "smallsize sim render: interrupted; nothing written"
    assert snapshot(folder) == before and temporaries(tmp_path) == []


def test_a_swallowed_interrupt_blocks_the_commit(tmp_path):
    """A command that runs to its end after native code swallowed the interrupt writes
    nothing: the commit sees the pending interrupt."""
    from experiments import outputs

    undo = outputs.install_interrupts()
    try:
        outputs._PENDING.append(signal.SIGINT)
        target = tmp_path / "out.txt"
        target.write_text("old")
        with pytest.raises(KeyboardInterrupt), OutputSet(force=True) as out:
            out.file(target, "--out").write_text("new")
        assert target.read_text() == "old" and temporaries(tmp_path) == []
    finally:
        undo()
        outputs._PENDING.clear()


def test_interrupted_reproduce_keeps_the_old_folder(tmp_path, capsys, monkeypatch):
    import experiments.reproduce

    def run_all(cfg, progress=True):
        raise KeyboardInterrupt

    monkeypatch.setattr(experiments.reproduce, "run_all", run_all)
    folder = tmp_path / "repro"
    folder.mkdir()
    (folder / "results.json").write_text("{}", encoding="utf-8")
    before = snapshot(folder)
    code, _, err = cli(capsys, ["reproduce", "--quick", "--out", folder, "--jobs", "1"])
    assert code == 130
    assert one_line(err) == "smallsize reproduce: interrupted; nothing written"
    assert snapshot(folder) == before and temporaries(tmp_path) == []


def test_an_interrupt_after_the_commit_names_what_was_kept(tmp_path, capsys, monkeypatch):
    import experiments.cli.match as match_cli

    def format_match(result):
        raise KeyboardInterrupt       # after the files were renamed, before the table

    monkeypatch.setattr(match_cli, "format_match", format_match)
    out = tmp_path / "m.json"
    code, _, err = cli(capsys, ["match", "--duration", "0.5", "--json", out])
    assert code == 130
    assert one_line(err) == f"smallsize match: interrupted; kept {out}"
    assert out.is_file() and temporaries(tmp_path) == []


def test_match_and_tournament_refuse_existing_outputs_before_playing(tmp_path, capsys,
                                                                    monkeypatch):
    import experiments.match
    import experiments.tournament

    def must_not_run(*args, **kwargs):
        raise AssertionError("ran before the outputs were checked")

    monkeypatch.setattr(experiments.match, "run_match", must_not_run)
    monkeypatch.setattr(experiments.tournament, "run_tournament", must_not_run)
    for option, name in (("--json", "m.json"), ("--log", "m.jsonl"), ("--video", "m.mp4")):
        path = tmp_path / name
        path.write_bytes(b"mine")
        code, _, err = cli(capsys, ["match", option, path])
        assert code == 2 and option in one_line(err) and "--force" in err
        assert path.read_bytes() == b"mine"
    code, _, err = cli(capsys, ["match", "--json", tmp_path / "x.json", "--log",
                                tmp_path / "x.json"])
    assert code == 2 and "x.json" in one_line(err)
    code, _, err = cli(capsys, ["tournament", "--matches", "2", "--json", tmp_path / "m.json"])
    assert code == 2 and "--json" in one_line(err)
    assert (tmp_path / "m.json").read_bytes() == b"mine"


def test_calibrate_commands_refuse_existing_outputs_before_working(tmp_path, capsys):
    robot = tmp_path / "robot.toml"
    robot.write_text("# mine\n", encoding="utf-8")
    code, _, err = cli(capsys, ["calibrate-kinematics", "--out", robot])
    assert code == 2 and "--force" in one_line(err)
    code, _, err = cli(capsys, ["calibrate-kinematics", "--config", robot, "--out", robot,
                                "--force"])
    assert code == 2 and "input" in one_line(err)
    calib = tmp_path / "calib.yaml"
    calib.write_text("mine", encoding="utf-8")
    image = tmp_path / "board.png"
    image.write_bytes(b"png")
    code, _, err = cli(capsys, ["vision", "calibrate", image, "--board", "9x6", "--square-m",
                                "0.03", "--field-points", tmp_path / "f.csv", "--out", calib])
    assert code == 2 and "--force" in one_line(err)
    code, _, err = cli(capsys, ["vision", "calibrate", image, "--board", "9x6", "--square-m",
                                "0.03", "--field-points", tmp_path / "f.csv", "--out", image,
                                "--force"])
    assert code == 2 and "input" in one_line(err)
    assert robot.read_text(encoding="utf-8") == "# mine\n"
    assert calib.read_text(encoding="utf-8") == "mine" and image.read_bytes() == b"png"


def test_real_sigint_to_a_running_render(tmp_path):
    """``smallsize sim render demo --seconds 20``, SIGINT once it records: exit 130, one
    line, the old files as they were, no temporaries."""
    folder = tmp_path / "render"
    before = _old_render(folder)
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-c", "from experiments.cli import main; raise SystemExit(main())",
         "sim", "render", "demo", "--seconds", "20", "--no-mp4", "--out", str(folder)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        cwd=Path(__file__).resolve().parents[2])
    try:
        deadline = time.monotonic() + 60.0
        while not temporaries(folder):             # the staging folder: it has started
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the render did not start"
            time.sleep(0.05)
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    assert one_line(err) == "smallsize sim render: interrupted; nothing written"
    assert snapshot(folder) == before
    assert temporaries(tmp_path) == []
