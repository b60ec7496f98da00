"""``smallsize bench study``: what the execution backends cost on this machine.

The same tournament (``matches`` seeded matches of ``duration_s``) runs with the local
backend on 1 and on 2 worker processes and on a local Ray instance of 2 CPUs; a match
alone is the same-run reference. Ray's own cost is measured apart: the time to start a
local instance, and the wall time per empty task (:func:`experiments.execution.probe`)
over a batch, which is also the rate at which the head dispatches tasks. Every run's
results are compared: they must be identical (wall times aside).
"""

from __future__ import annotations

import pickle
import time
from dataclasses import dataclass

from experiments.execution import Backend, Probe, connect_ray, probe, run_tasks
from experiments.match import without_wall_time
from experiments.tournament import TournamentConfig, run_tournament

PROBE_TASKS = 200
"""Empty tasks of the per-task overhead figure."""


@dataclass(frozen=True)
class StudyBench:
    """The figures of ``bench study``.

    Attributes:
        matches, duration_s: the timed tournament.
        one_match_s: wall time of one match alone (same run), s.
        local_1_s, local_2_s, ray_2_s: wall time of the tournament, s.
        ray_start_s: starting (and connecting to) a local Ray instance, s.
        ray_task_overhead_ms: wall time per empty Ray task over a batch, ms.
        ray_tasks_per_s: empty tasks the head dispatched and returned per second.
        task_bytes: pickled size of one match task (its configuration), bytes.
        result_bytes: pickled size of one match result, bytes.
        identical: every backend gave the same tournament document.
    """

    matches: int
    duration_s: float
    one_match_s: float
    local_1_s: float
    local_2_s: float
    ray_2_s: float
    ray_start_s: float
    ray_task_overhead_ms: float
    ray_tasks_per_s: float
    task_bytes: int
    result_bytes: int
    identical: bool

    @property
    def efficiency_local_2(self) -> float:
        """T(1 process) / (2 · T(2 processes))."""
        return self.local_1_s / (2.0 * self.local_2_s)

    @property
    def efficiency_ray_2(self) -> float:
        """T(1 process) / (2 · T(Ray, 2 CPUs))."""
        return self.local_1_s / (2.0 * self.ray_2_s)

    def to_json(self) -> dict[str, object]:
        """The ``--json`` document."""
        return {"matches": self.matches, "duration_s": self.duration_s,
                "one_match_s": round(self.one_match_s, 3),
                "local_jobs1_s": round(self.local_1_s, 3),
                "local_jobs2_s": round(self.local_2_s, 3),
                "ray_2cpu_s": round(self.ray_2_s, 3),
                "parallel_efficiency_local_2": round(self.efficiency_local_2, 3),
                "parallel_efficiency_ray_2": round(self.efficiency_ray_2, 3),
                "ray_start_s": round(self.ray_start_s, 3),
                "ray_task_overhead_ms": round(self.ray_task_overhead_ms, 3),
                "ray_tasks_per_s": round(self.ray_tasks_per_s, 1),
                "task_bytes": self.task_bytes, "result_bytes": self.result_bytes,
                "identical": self.identical}


def _timed(cfg: TournamentConfig, backend: Backend) -> tuple[float, dict]:
    t0 = time.perf_counter()
    result = run_tournament(cfg, backend=backend)
    return time.perf_counter() - t0, without_wall_time(result.to_json())


def _ray_overhead(cpus: int) -> tuple[float, float, float, float]:
    """(start s, tournament-free per-task ms, tasks/s, tournament s on Ray) — measured in
    one Ray instance started here (:func:`connect_ray`)."""
    t0 = time.perf_counter()
    ray, started = connect_ray(Backend("ray", cpus))
    start_s = time.perf_counter() - t0
    try:
        backend = Backend("ray", cpus)
        run_tasks(probe, [Probe(k) for k in range(2 * cpus)], backend)  # warm the workers
        t1 = time.perf_counter()
        run_tasks(probe, [Probe(k) for k in range(PROBE_TASKS)], backend)
        batch_s = time.perf_counter() - t1
    finally:
        if started:
            ray.shutdown()
    return start_s, 1000.0 * batch_s / PROBE_TASKS, PROBE_TASKS / batch_s, batch_s


def measure_study(matches: int = 8, duration_s: float = 60.0, seed: int = 1) -> StudyBench:
    """Run the tournament on every backend and measure Ray's overhead (see the module)."""
    cfg = TournamentConfig(matches=matches, duration_s=duration_s, seed=seed)
    one = TournamentConfig(matches=1, duration_s=duration_s, seed=seed)
    one_s, _ = _timed(one, Backend("local", 1))
    local_1_s, doc_1 = _timed(cfg, Backend("local", 1))
    local_2_s, doc_2 = _timed(cfg, Backend("local", 2))
    ray_2_s, doc_ray = _timed(cfg, Backend("ray", 2))  # starts and stops its own instance
    start_s, per_task_ms, rate, _ = _ray_overhead(2)
    result = run_tournament(one).matches[0]
    return StudyBench(matches=matches, duration_s=duration_s, one_match_s=one_s,
                      local_1_s=local_1_s, local_2_s=local_2_s, ray_2_s=ray_2_s,
                      ray_start_s=start_s, ray_task_overhead_ms=per_task_ms,
                      ray_tasks_per_s=rate,
                      task_bytes=len(pickle.dumps(cfg.match_config(0))),
                      result_bytes=len(pickle.dumps(result)),
                      identical=doc_1 == doc_2 == doc_ray)


def format_study_bench(b: StudyBench) -> str:
    """The figures as text."""
    return "\n".join([
        f"{b.matches} matches of {b.duration_s:g} s (one alone: {b.one_match_s:.1f} s)",
        f"  local --jobs 1      {b.local_1_s:7.1f} s",
        f"  local --jobs 2      {b.local_2_s:7.1f} s   parallel efficiency "
        f"{100 * b.efficiency_local_2:.0f} %",
        f"  ray, 2 CPUs         {b.ray_2_s:7.1f} s   parallel efficiency "
        f"{100 * b.efficiency_ray_2:.0f} % (instance start included)",
        f"  ray: start {b.ray_start_s:.1f} s, {b.ray_task_overhead_ms:.2f} ms per empty task "
        f"({b.ray_tasks_per_s:.0f} tasks/s), {b.task_bytes} B per task, "
        f"{b.result_bytes} B per result",
        f"  identical results on every backend: {'yes' if b.identical else 'NO'}"])


__all__ = ["PROBE_TASKS", "StudyBench", "format_study_bench", "measure_study"]
