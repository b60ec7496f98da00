"""Bounds on everything a user types, checked before any work starts.

Each bad value exits with status 2 and one line ``smallsize CMD: --flag: reason`` on
stderr; nothing runs (the heavy functions are replaced by ones that fail the test).
"""

from __future__ import annotations

import pytest

import experiments.outputs as outputs
from experiments.cli import build_parser, main
from experiments.cli.common import MAX_JOBS


def cli(capsys, argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def nothing_runs(monkeypatch):
    """Every long-running entry point (and the process pool) fails the test if called."""
    import experiments.kinematics_cal
    import experiments.match
    import experiments.match_bench
    import experiments.reproduce
    import experiments.rotation
    import experiments.scenes
    import experiments.sweep
    import experiments.tournament

    def must_not_run(*args, **kwargs):
        raise AssertionError("work started before the arguments were checked")

    for module, name in ((experiments.reproduce, "reproduce"),
                         (experiments.sweep, "run_k_sweep"),
                         (experiments.rotation, "run_rotation_trial"),
                         (experiments.scenes, "render_scene"),
                         (experiments.match, "run_match"),
                         (experiments.tournament, "run_tournament"),
                         (experiments.match_bench, "measure_match"),
                         (experiments.match_bench, "profile_match"),
                         (experiments.match_bench, "warm_up"),
                         (experiments.kinematics_cal, "calibrate_kinematics"),
                         (outputs, "ProcessPoolExecutor")):
        monkeypatch.setattr(module, name, must_not_run)


BAD = [
    # the probes
    (["reproduce", "--quick", "--jobs", "200"], "--jobs"),
    (["sim", "turn", "--angles", "1e9"], "--angles"),
    (["sim", "turn", "--angles", "nan"], "--angles"),
    (["sim", "turn", "--seed", "-1"], "--seed"),
    (["match", "--duration", "1e9"], "--duration"),
    # NaN and infinity everywhere
    (["sim", "turn", "--angles", "90", "inf"], "--angles"),
    (["sim", "turn", "--angles", "3601"], "--angles"),
    (["sim", "turn", "--angles", "-3601"], "--angles"),
    (["match", "--duration", "nan"], "--duration"),
    (["match", "--duration", "inf", "--allow-long"], "--duration"),
    (["match", "--duration", "0"], "--duration"),
    (["tournament", "--matches", "2", "--duration", "1e9"], "--duration"),
    (["tournament", "--matches", "2", "--duration", "-inf"], "--duration"),
    (["bench", "match", "--duration", "1e9"], "--duration"),
    (["bench", "match", "--duration", "nan"], "--duration"),
    (["bench", "match", "--profile", "--duration", "1e9"], "--duration"),
    (["sim", "render", "demo", "--seconds", "1e6"], "--seconds"),
    (["sim", "render", "demo", "--seconds", "nan"], "--seconds"),
    (["sim", "render", "demo", "--seconds", "0"], "--seconds"),
    (["sweep", "k", "--quick", "--k-values", "nan"], "--k-values"),
    (["vision", "calibrate", "a.png", "--board", "9x6", "--square-m", "nan", "--out", "c.yaml"],
     "--square-m"),
    (["vision", "calibrate", "a.png", "--board", "9x6", "--square-m", "0.03", "--board-yaw",
      "inf", "--out", "c.yaml"], "--board-yaw"),
    (["vision", "detect", "a.png", "--robot-height", "nan"], "--robot-height"),
    (["vision", "track", "v.avi", "--calib", "c.yaml", "--out", "p.csv", "--timeout", "inf"],
     "--timeout"),
    # seeds: 0 <= seed < 2**63 (and the last seed too)
    (["reproduce", "--seed", "-1"], "--seed"),
    (["sweep", "k", "--seed", "-1"], "--seed"),
    (["calibrate-kinematics", "--seed", "-1"], "--seed"),
    (["sim", "render", "demo", "--seed", "-1"], "--seed"),
    (["match", "--seed", "-1"], "--seed"),
    (["tournament", "--matches", "2", "--seed", "-1"], "--seed"),
    (["match", "--seed", str(2 ** 63)], "--seed"),
    (["sim", "turn", "--seed", "1.5"], "--seed"),
    (["sim", "turn", "--seed", str(2 ** 63 - 1), "--trials", "2"], "--seed"),
    (["tournament", "--matches", "3", "--seed", str(2 ** 63 - 2)], "--seed"),
    # counts
    (["sim", "turn", "--trials", "0"], "--trials"),
    (["sim", "turn", "--trials", "1000000"], "--trials"),
    (["tournament", "--matches", "0"], "--matches"),
    (["tournament", "--matches", "1000000"], "--matches"),
    (["bench", "match", "--repeats", "0"], "--repeats"),
    (["sweep", "k", "--seeds", "0"], "--seeds"),
    (["vision", "calibrate", "a.png", "--board", "1000x6", "--square-m", "0.03", "--out",
      "c.yaml"], "--board"),
    # jobs: 1 .. 4 × cores
    (["reproduce", "--jobs", "0"], "--jobs"),
    (["reproduce", "--jobs", str(MAX_JOBS + 1)], "--jobs"),
    (["tournament", "--matches", "2", "--jobs", "200"], "--jobs"),
    (["tournament", "--matches", "2", "--jobs", "-1"], "--jobs"),
]


@pytest.mark.parametrize("argv,flag", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_value_exits_2_naming_the_flag(argv, flag, capsys, nothing_runs, tmp_path,
                                           monkeypatch):
    monkeypatch.chdir(tmp_path)                  # nothing may be written here either
    code, _, err = cli(capsys, argv)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    command = " ".join(a for a in argv[:2] if not a.startswith("-") and a not in (
        "demo", "a.png", "v.avi"))
    assert lines[0].startswith(f"smallsize {command}: {flag}"), lines[0]
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_allow_long_lets_a_long_duration_through(capsys, monkeypatch):
    import experiments.match

    class ReachedError(Exception):
        pass

    def run_match(cfg, progress=False):
        assert cfg.duration_s == 1e6
        raise ReachedError

    monkeypatch.setattr(experiments.match, "run_match", run_match)
    with pytest.raises(ReachedError):
        main(["match", "--duration", "1e6", "--allow-long"])


def test_jobs_are_clamped_to_the_tasks(monkeypatch):
    """``--jobs 8`` for 2 tasks starts 2 workers; 1 task runs in this process."""
    sizes = []

    class FakePool:
        def __init__(self, max_workers, initializer=None):
            sizes.append(max_workers)
            assert initializer is outputs.ignore_sigint

        def submit(self, func, item):
            from concurrent.futures import Future

            f: Future = Future()
            f.set_result(func(item))
            return f

        def shutdown(self, wait=True, cancel_futures=False):
            pass

    monkeypatch.setattr(outputs, "ProcessPoolExecutor", FakePool)
    assert outputs.pool_map(abs, [-1, -2], jobs=8) == [1, 2]
    assert outputs.pool_map(abs, [-3], jobs=8) == [3]
    assert outputs.pool_map(abs, [-1, -2, -3], jobs=1) == [1, 2, 3]
    assert sizes == [2]


def test_the_limits_are_in_the_help():
    parser = build_parser()
    sub = parser._subparsers._group_actions[0].choices

    def leaf(*names):
        p = sub[names[0]]
        for name in names[1:]:
            p = p._subparsers._group_actions[0].choices[name]
        return p.format_help()

    assert "3600" in leaf("sim", "turn") and "2**63" in leaf("sim", "turn")
    assert "1-1000" in leaf("sim", "turn")
    for names in (("match",), ("tournament",), ("bench", "match")):
        assert "86400" in leaf(*names) and "--allow-long" in leaf(*names)
    assert "86400" in leaf("sim", "render")
    assert "4 × cores" in leaf("reproduce") and "4 × cores" in leaf("tournament")
    for names in (("vision", "track"), ("vision", "calibrate"), ("config", "dump"),
                  ("sim", "config", "dump"), ("calibrate-kinematics",), ("match",),
                  ("tournament",)):
        assert "--force" in leaf(*names), names
