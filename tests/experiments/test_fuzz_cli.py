"""`smallsize fuzz` (experiments/cli/fuzz.py): counts per target, crashes saved, exit codes."""

from __future__ import annotations

import argparse

import pytest
from hypothesis import strategies as st

from experiments import fuzz
from experiments.cli.fuzz import register
from experiments.fuzz import FuzzTarget, run_target


@pytest.fixture
def parser():
    top = argparse.ArgumentParser(prog="smallsize")
    register(top.add_subparsers(dest="command"))
    return top


def run(parser, capsys, *argv):
    args = parser.parse_args(["fuzz", *map(str, argv)])
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err


def _crashy(data: bytes, workdir) -> None:
    if len(data) >= 3 and data[0] == 7:
        raise KeyError("seven")  # a crash: not the allowed error type
    if data[:1] == b"\x01":
        raise ValueError("the allowed error")


CRASHY = FuzzTarget("crashy", "crashes on inputs starting with 7 that are 3 bytes or more",
                    lambda: st.binary(max_size=20), _crashy, (ValueError,), bytes, ".bin")


def test_a_clean_target_prints_its_count_and_exits_0(parser, capsys, tmp_path):
    out_dir = tmp_path / "crashes"
    code, out, err = run(parser, capsys, "csv", "calibration", "--max-inputs", "40",
                         "--out", out_dir)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("csv: 40 inputs in ") and lines[0].endswith(", 0 crashes")
    assert lines[1].startswith("calibration: 40 inputs in ")
    assert not out_dir.exists()  # created only for a crash


def test_a_crash_is_shrunk_saved_and_exits_1(parser, capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(fuzz.TARGETS, "crashy", CRASHY)
    out_dir = tmp_path / "crashes"
    code, out, err = run(parser, capsys, "crashy", "--seconds", "30", "--max-inputs", "3000",
                         "--out", out_dir)
    assert code == 1, (out, err)
    assert "crashy: CRASH KeyError: 'seven' at test_fuzz_cli.py:" in out
    assert "1 crash" in out.splitlines()[-1]
    (saved,) = out_dir.glob("crashy-crash-*.bin")
    assert saved.read_bytes() == b"\x07\x00\x00"  # the smallest failing input
    assert "KeyError: 'seven'" in saved.with_suffix(".txt").read_text()


def test_runs_are_repeatable_and_bounded():
    a = run_target(fuzz.TARGETS["colors"], max_inputs=30, seed=5)
    b = run_target(fuzz.TARGETS["colors"], max_inputs=30, seed=5)
    assert a.inputs == b.inputs == 30 and a.crashes == b.crashes == []
    with pytest.raises(ValueError, match="seconds or max_inputs"):
        run_target(fuzz.TARGETS["colors"])


def test_bad_arguments_exit_2(parser, capsys, tmp_path):
    code, _, err = run(parser, capsys, "nonsense", "--seconds", "1", "--out", tmp_path)
    assert code == 2 and "unknown target(s) nonsense" in err
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = run(parser, capsys, "csv", "--seconds", "1", "--out", blocker)
    assert code == 2 and "is a file, not a folder" in err
    with pytest.raises(SystemExit):
        parser.parse_args(["fuzz", "csv", "--seconds", "-1"])


def test_the_usage_names_the_built_in_targets_without_importing_hypothesis(parser):
    from experiments.cli.fuzz import BUILTIN_TARGETS

    assert set(BUILTIN_TARGETS) <= set(fuzz.TARGETS)
    fuzz_parser = parser._subparsers._group_actions[0].choices["fuzz"]
    assert all(name in fuzz_parser.description for name in BUILTIN_TARGETS)
    source = (fuzz.Path(__file__).parents[2] / "experiments" / "cli" / "fuzz.py").read_text()
    assert "import hypothesis" not in source and "from hypothesis" not in source


def test_a_hang_is_reported_by_the_watchdog():
    import time

    def slow(data: bytes, workdir) -> None:
        if data:
            time.sleep(1.5)

    target = FuzzTarget("slow", "sleeps on any non-empty input",
                        lambda: st.binary(min_size=1, max_size=4), slow, (ValueError,),
                        bytes, ".bin")
    hangs = []
    result = run_target(target, max_inputs=1, hang_seconds=0.5, on_hang=hangs.append)
    assert result.inputs == 1
    (hang,) = hangs
    assert hang.error == "Hang: no result after 0.5 s" and "in slow" in hang.where
    assert len(hang.data) >= 1
