"""``smallsize study SPEC.toml``: a grid of seeded trials or matches (:mod:`experiments.study`).

::

    smallsize study SPEC.toml [--out DIR] [--force] [--jobs N]
                    [--backend local|ray] [--address HOST:PORT|auto] [--no-progress]

Writes ``DIR/study.csv`` (one row per task), ``DIR/summary.json`` and ``DIR/summary.md``
(mean and 95 % CI per cell), replaced together once all are written; existing ones only
with ``--force``. A bad spec (unknown key, a value the TOML mappings refuse) exits 2 with
one line before anything runs; failed tasks exit 1 with one line each.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from experiments.cli.common import (
    CORES,
    MAX_JOBS,
    add_backend,
    add_force,
    backend_from_args,
    check_jobs,
    fail,
    report_task_errors,
)


def _cmd_study(args: argparse.Namespace) -> int:
    from experiments import study
    from experiments.execution import BackendError, TaskError
    from experiments.outputs import OutputError, OutputSet, check_folder

    try:
        spec = study.load_spec(args.spec)
    except study.StudyError as exc:
        return fail("study", exc)
    n_tasks = len(study.tasks(spec))
    jobs = args.jobs if args.jobs is not None else max(1, min(n_tasks, CORES))
    message = check_jobs(jobs)
    if message:
        return fail("study", message)
    out = Path(args.out)
    try:
        backend = backend_from_args(args, jobs)
        check_folder(out, option="--out", inputs=(args.spec,), names=study.OUTPUT_NAMES)
        if not args.force:
            for name in study.OUTPUT_NAMES:
                if (out / name).exists():
                    raise OutputError(f"--out: {out / name} exists; pass --force to replace it")
    except (BackendError, OutputError) as exc:
        return fail("study", exc)
    bar = None
    if not args.no_progress:
        from tqdm import tqdm

        bar = tqdm(total=n_tasks, desc="tasks", unit="task", file=sys.stderr)
    try:
        result = study.run_study(spec, backend, bar=bar)
    except TaskError as exc:
        return report_task_errors("study", exc)
    except BackendError as exc:
        return fail("study", exc)
    finally:
        if bar is not None:
            bar.close()
    try:
        with OutputSet(inputs=(args.spec,), force=True) as outputs:
            doc = study.write_outputs(result, outputs.folder(out, "--out",
                                                             names=study.OUTPUT_NAMES))
    except (OSError, OutputError) as exc:
        return fail("study", exc)
    print(study.summary_markdown(doc, spec.metrics), end="")
    print(f"\nwrote {out}/study.csv, summary.json, summary.md ({n_tasks} task(s), "
          f"{result.wall_time_s:.1f} s, {backend.describe()})")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``study`` to the ``smallsize`` subcommands."""
    p = sub.add_parser(
        "study", help="a grid of seeded trials or matches over modes and config keys, "
                      "one tidy table and a summary with 95 % confidence intervals",
        description="Run the grid of SPEC.toml (modes × seeds × any simulator or controller "
                    "TOML key; docs/study.md) on worker processes or a Ray cluster; the "
                    "table depends on neither --jobs nor --backend.")
    p.add_argument("spec", metavar="SPEC.toml", help="the study (docs/study.md)")
    p.add_argument("--out", default="out/study",
                   help="output folder (default out/study): study.csv, summary.json, "
                        "summary.md")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help=f"local worker processes, 1-{MAX_JOBS} (default: min(tasks, cores))")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_backend(p)
    add_force(p)
    p.set_defaults(func=_cmd_study)


__all__ = ["register"]
