"""The Ray backend on a real Ray cluster on 127.0.0.1 (not a mock).

The module starts a head node (``ray start --head``, 1 CPU) and one extra worker node
(``ray start --address``, 1 CPU) on free ports of 127.0.0.1, and tears them down with
``ray stop --force`` (which stops every Ray process of this machine: do not run the
module beside a Ray cluster of your own). Against it:

* the same tournament (2 matches × 15 s) through ``--backend ray --address`` and through
  the local backend gives the identical JSON (wall times aside);
* a study (cells' labs through the object store) gives the same table as locally;
* a task that raises is reported with its spec (exit status 1, one line naming it) while
  the others finish;
* (slower tier) a worker process SIGKILLed mid-match is retried by Ray, and the JSON is
  still identical;
* reproduce's trials receive the lab camera's renderer and colour thresholds through the
  object store (no worker builds its own) and give the results of a local run;
* Ctrl-C (SIGINT) in the middle of a study on the cluster: exit 130, one line on stderr,
  the earlier outputs intact, and no task of it left running on the cluster.

In the slower tier (``pytest -m claims``). Skipped when Ray (the ``cluster`` extra,
``pip install '.[cluster]'``) is not installed.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("ray", reason="the cluster extra is not installed "
                                  "(pip install '.[cluster]'): no Ray to test against")

from experiments.cli.common import report_task_errors
from experiments.execution import (
    RAY_TASK_NAME,
    Backend,
    Probe,
    TaskError,
    probe,
    probe_with,
    run_tasks,
)
from experiments.match import without_wall_time
from experiments.tournament import TournamentConfig, run_tournament

# The slower tier (`pytest -m claims`, which CI runs): a two-node cluster takes ≈ 45 s.
pytestmark = pytest.mark.claims

HOST = "127.0.0.1"
MATCHES, DURATION_S, SEED = 2, 15.0, 11


def _free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


def _ray_cli() -> str:
    found = Path(sys.executable).with_name("ray")
    return str(found) if found.exists() else (shutil.which("ray") or "ray")


def _smallsize() -> str:
    found = Path(sys.executable).with_name("smallsize")
    return str(found) if found.exists() else (shutil.which("smallsize") or "smallsize")


def _env() -> dict[str, str]:
    return {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", "RAY_DEDUP_LOGS": "0"}


def _ray(*args: str) -> None:
    subprocess.run([_ray_cli(), *args], check=True, env=_env(), timeout=120,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def cluster() -> str:
    """The address of a two-node Ray cluster on 127.0.0.1 (1 CPU each)."""
    port = _free_port()
    address = f"{HOST}:{port}"
    try:
        _ray("start", "--head", "--node-ip-address", HOST, "--port", str(port),
             "--num-cpus", "1", "--include-dashboard", "false", "--disable-usage-stats")
        _ray("start", "--address", address, "--node-ip-address", HOST, "--num-cpus", "1",
             "--dashboard-agent-listen-port", str(_free_port()),
             "--metrics-export-port", str(_free_port()), "--disable-usage-stats")
        yield address
    finally:
        subprocess.run([_ray_cli(), "stop", "--force"], env=_env(), timeout=120,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def local_doc() -> dict:
    """The tournament on the local backend (2 processes)."""
    cfg = TournamentConfig(matches=MATCHES, duration_s=DURATION_S, seed=SEED, jobs=2)
    return without_wall_time(run_tournament(cfg).to_json())


def _tournament(address: str, out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [_smallsize(), "tournament", "--matches", str(MATCHES),
         "--duration", str(DURATION_S), "--seed", str(SEED), "--backend", "ray",
         "--address", address, "--json", str(out)],
        env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_tournament_on_the_cluster_equals_local(cluster, local_doc, tmp_path):
    out = tmp_path / "ray.json"
    proc = _tournament(cluster, out)
    _stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    doc = json.loads(out.read_text())
    assert without_wall_time(doc) == local_doc
    assert [m["seed"] for m in doc["matches"]] == [SEED, SEED + 1]


def test_failing_task_is_reported_with_its_spec_and_the_others_finish(cluster, capsys):
    items = [Probe(k, fail=(k == 3)) for k in range(6)]
    with pytest.raises(TaskError) as info:
        run_tasks(probe, items, Backend("ray", 1, cluster),
                  describe=lambda p: f"probe {p.value} seed {p.value}")
    assert [f.index for f in info.value.failures] == [3]
    assert report_task_errors("study", info.value) == 1
    err = capsys.readouterr().err
    assert err.splitlines() == [
        "smallsize study: task 3 (probe 3 seed 3) failed: ValueError: probe 3 was told to fail",
        "smallsize study: 1 of 6 task(s) failed"]
    # The shared object goes through the object store once; every task sees it.
    assert run_tasks(probe_with, [Probe(k) for k in range(5)], Backend("ray", 1, cluster),
                     shared=100, use_shared=True) == [100, 101, 104, 109, 116]


def _task_workers() -> list[int]:
    """PIDs of Ray workers running one of our tasks (titled ``ray::smallsize_task``)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            title = (entry / "cmdline").read_bytes().split(b"\0")[0].decode()
        except OSError:
            continue
        if title.startswith(f"ray::{RAY_TASK_NAME}"):
            pids.append(int(entry.name))
    return pids


@pytest.mark.claims
def test_worker_killed_mid_match_is_retried_and_the_result_is_identical(cluster, local_doc,
                                                                         tmp_path):
    out = tmp_path / "killed.json"
    proc = _tournament(cluster, out)
    killed = None
    try:
        deadline = time.monotonic() + 120
        while killed is None and time.monotonic() < deadline and proc.poll() is None:
            workers = _task_workers()
            if workers:
                time.sleep(2.0)  # mid-match
                workers = _task_workers()
                if workers:
                    killed = workers[0]
                    os.kill(killed, signal.SIGKILL)
            time.sleep(0.2)
        _stdout, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert killed is not None, "no Ray worker was seen running a match"
    assert proc.returncode == 0, stderr
    assert without_wall_time(json.loads(out.read_text())) == local_doc


def test_study_on_the_cluster_equals_local(cluster):
    from experiments import study

    spec = study.spec_from_toml('kind = "rotation"\nmodes = ["encoder", "fusion"]\n'
                                'seeds = 2\nseed = 4\ntarget_deg = 90\n[sim]\n'
                                'sensors.gyro.scale_factor_error_std = [0.0, 0.02]\n')
    local = study.table_csv(study.run_study(spec, Backend("local", 1)))
    on_ray = study.table_csv(study.run_study(spec, Backend("ray", 1, cluster)))
    assert on_ray == local
    assert len(local.splitlines()) == 1 + 8


def test_reproduce_trials_get_the_camera_assets_from_the_object_store(cluster):
    import dataclasses

    import ray

    from experiments import reproduce, rig
    from experiments.lab import DEFAULT_LAB

    assets = reproduce.lab_camera_assets(DEFAULT_LAB)
    spec = reproduce.TrialSpec("rotation", 90.0, "fusion", 3)
    local = reproduce._run(spec)
    backend = Backend("ray", 1, cluster)
    ray.init(address=cluster, include_dashboard=False, log_to_driver=False)
    try:  # one driver for both calls: the second reuses the first's workers
        # No worker builds the renderer or calibrates the colours: it uses what it got.
        assert run_tasks(rig.assets_probe, [3, 3], backend, shared=assets,
                         use_shared=True) == [0, 0]
        on_ray = run_tasks(reproduce._run_with, [spec], backend, shared=assets,
                           use_shared=True)
    finally:
        ray.shutdown()
    # The same trial as in this process, field by field (NaN-safe).
    assert json.dumps(dataclasses.asdict(on_ray[0])) == json.dumps(dataclasses.asdict(local))
    assert local.vision_frames > 0


INTERRUPTED_SPEC = ('kind = "rotation"\nmodes = ["encoder", "fusion"]\nseeds = 12\n'
                    'target_deg = 3600\n')


def test_ctrl_c_mid_study_exits_130_keeps_old_files_and_leaves_no_task(cluster, tmp_path):
    spec, out = tmp_path / "spec.toml", tmp_path / "out"
    spec.write_text(INTERRUPTED_SPEC)
    out.mkdir()
    old = {name: f"earlier {name}\n" for name in ("study.csv", "summary.json", "summary.md")}
    for name, text in old.items():
        (out / name).write_text(text)
    proc = subprocess.Popen(
        [_smallsize(), "study", str(spec), "--out", str(out), "--force", "--no-progress",
         "--backend", "ray", "--address", cluster],
        env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 90
        while not _task_workers() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.1)
        assert _task_workers(), "no Ray worker was seen running a task of the study"
        time.sleep(1.0)  # mid-task
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _stdout, stderr = proc.communicate(timeout=60)
        stopped_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert stopped_s < 30.0
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("smallsize study: interrupted"), stderr
    assert {p.name: p.read_text() for p in out.iterdir()} == old
    # The cancelled tasks' workers are gone (force-cancelled), none still runs a task.
    deadline = time.monotonic() + 20
    while _task_workers() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert _task_workers() == []
