"""The execution layer (experiments/execution.py) on the local backend, and the CLI's
backend flags: item order, ``on_result``, a failing task reported with its spec while the
others finish, identical results on 1 and 2 workers, one-line errors for a backend that
cannot be used. (The Ray backend on a real cluster: tests/integration/test_ray_cluster.py.)
"""

from __future__ import annotations

import sys

import pytest

from experiments import execution
from experiments.cli import main
from experiments.execution import (
    Backend,
    BackendError,
    Probe,
    TaskError,
    probe,
    probe_with,
    run_tasks,
)


def cli(capsys, argv):
    """(exit status, stdout, stderr) of ``smallsize ARGV`` in this process."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


class Bar:
    """A progress bar that records what it was told."""

    def __init__(self) -> None:
        self.n = 0
        self.postfix: list[dict] = []

    def update(self, n: int = 1) -> None:
        self.n += n

    def set_postfix(self, ordered_dict=None, refresh=True, **kwargs) -> None:
        self.postfix.append(kwargs)


@pytest.mark.parametrize("jobs", [1, 2])
def test_results_come_back_in_item_order(jobs):
    # Task 0 sleeps longest: completion order is not item order on two workers.
    items = [Probe(k, sleep_s=0.3 if k == 0 else 0.0) for k in range(6)]
    seen = []
    bar = Bar()
    results = run_tasks(probe, items, Backend("local", jobs), on_result=seen.append, bar=bar)
    assert results == [0, 1, 4, 9, 16, 25]
    assert seen == results
    assert bar.n == 6
    assert bar.postfix[-1] == {"done": 6, "running": 0, "failed": 0}


def test_one_and_two_workers_agree_and_shared_object_reaches_every_task():
    items = [Probe(k) for k in range(7)]
    one = run_tasks(probe_with, items, Backend("local", 1), shared=1000, use_shared=True)
    two = run_tasks(probe_with, items, Backend("local", 2), shared=1000, use_shared=True)
    assert one == two == [1000 + k * k for k in range(7)]


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_failing_task_is_reported_with_its_spec_and_the_others_finish(jobs):
    items = [Probe(k, fail=k in (2, 4)) for k in range(6)]
    seen = []
    bar = Bar()
    with pytest.raises(TaskError) as info:
        run_tasks(probe, items, Backend("local", jobs), on_result=seen.append,
                  describe=lambda p: f"probe value {p.value}", bar=bar)
    failures = info.value.failures
    assert [f.index for f in failures] == [2, 4]
    assert failures[0].task == "probe value 2"
    assert failures[0].error == "ValueError: probe 2 was told to fail"
    assert failures[1].line() == ("task 4 (probe value 4) failed: "
                                  "ValueError: probe 4 was told to fail")
    assert info.value.total == 6
    assert seen == [0, 1, 9, 25]  # the four others finished, in order
    assert bar.n == 6
    assert bar.postfix[-1] == {"done": 4, "running": 0, "failed": 2}


def test_backend_rejects_what_cannot_run():
    with pytest.raises(BackendError, match="--address: only with --backend ray"):
        Backend("local", 2, "127.0.0.1:6379")
    with pytest.raises(BackendError, match="--backend: must be one of local, ray"):
        Backend("slurm")
    with pytest.raises(BackendError, match="--jobs: must be an integer >= 1"):
        Backend("local", 0)
    with pytest.raises(BackendError, match="expected HOST:PORT or auto"):
        execution.check_address("localhost")


def test_unreachable_address_is_one_line():
    with pytest.raises(BackendError, match=r"--address 127\.0\.0\.1:1: no Ray cluster "
                                           r"answers there"):
        execution.check_address("127.0.0.1:1")


def test_cli_address_with_local_backend_exits_2(capsys):
    code, _out, err = cli(capsys, ["tournament", "--matches", "2", "--duration", "5",
                                  "--address", "127.0.0.1:6379"])
    assert code == 2
    assert err == ("smallsize tournament: --address: only with --backend ray (the local "
                   "backend runs on this machine)\n")


def test_cli_ray_without_the_extra_exits_2(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray → ImportError
    for argv in (["tournament", "--matches", "2", "--duration", "5", "--backend", "ray"],
                 ["sweep", "k", "--quick", "--backend", "ray", "--out", "unused"],
                 ["reproduce", "--quick", "--backend", "ray", "--out", "unused"]):
        code, _out, err = cli(capsys, argv)
        assert code == 2, argv
        assert err.endswith("--backend ray: Ray is not installed; pip install "
                            "'.[cluster]'\n"), err
        assert err.count("\n") == 1


def test_cli_unreachable_address_exits_2(capsys):
    code, _out, err = cli(capsys, ["tournament", "--matches", "2", "--duration", "5",
                                  "--backend", "ray", "--address", "127.0.0.1:1"])
    assert code == 2
    assert err.startswith("smallsize tournament: --address 127.0.0.1:1: no Ray cluster "
                          "answers there")
    assert err.count("\n") == 1


def test_cli_failing_match_is_named_and_exit_is_nonzero(capsys, monkeypatch, tmp_path):
    from experiments import tournament

    real = tournament._play

    def play(cfg):
        if cfg.seed == 4:
            raise RuntimeError("the referee fell over")
        return real(cfg)

    monkeypatch.setattr(tournament, "_play", play)  # --jobs 1 runs in this process
    out_json = tmp_path / "t.json"
    code, _out, err = cli(capsys, ["tournament", "--matches", "3", "--duration", "2",
                                  "--seed", "3", "--jobs", "1", "--json", out_json])
    assert code == 1
    assert err.splitlines() == [
        "smallsize tournament: task 1 (match seed 4: blue fusion v yellow fusion, division B, "
        "2 s) failed: RuntimeError: the referee fell over",
        "smallsize tournament: 1 of 3 task(s) failed"]
    assert not out_json.exists()
    assert list(tmp_path.iterdir()) == []  # no temporaries left


def test_sweep_k_on_two_workers_equals_one(tmp_path):
    from experiments.sweep import SweepConfig, run_k_sweep, sweep_document

    cfg = SweepConfig(k_values_per_s=(0.5, 2.0), seeds=2, robots_per_k=1, hold_s=3.0,
                      discard_s=1.0)
    one = sweep_document(run_k_sweep(cfg))
    two = sweep_document(run_k_sweep(cfg, backend=Backend("local", 2)))
    one.pop("wall_time_s", None)
    two.pop("wall_time_s", None)
    assert one == two
