"""``smallsize reproduce`` (the paper's experiments, calibrations and the K sweep) and
``smallsize sweep k`` (:mod:`experiments.sweep`).

``sweep k`` prints the table (K, measured RMS heading error, theory), writes
``DIR/sweep_k.json`` and ``DIR/sweep_k.png`` and exits 0; bad input (a K
that is not a positive number below 40 /s, too many robots for one world, a
non-positive count) ends with status 2 and one line on stderr.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

from experiments.cli.common import (
    MAX_JOBS,
    MAX_SEEDS,
    add_backend,
    backend_from_args,
    check_count,
    check_jobs,
    check_seed_span,
    fail,
    finite_float,
    lab_from_args,
    report_task_errors,
    seed,
)

EXIT_OK = 0
EXIT_BAD_INPUT = 2


def _cmd_sweep_k(args: argparse.Namespace) -> int:
    from experiments.execution import BackendError, TaskError
    from experiments.lab import Lab
    from experiments.outputs import OutputError, check_folder
    from experiments.sweep import (
        SweepConfig,
        format_sweep_table,
        run_k_sweep,
        sweep_document,
        write_sweep_outputs,
    )

    try:
        lab = Lab.from_files(args.sim, args.robot)
        cfg = SweepConfig.quick(seed=args.seed) if args.quick else SweepConfig(seed=args.seed)
        if args.k_values is not None:
            cfg = replace(cfg, k_values_per_s=tuple(args.k_values))
        if args.seeds is not None:
            message = check_count(args.seeds, "--seeds", MAX_SEEDS)
            if message:
                return fail("sweep k", message)
            cfg = replace(cfg, seeds=args.seeds)
        message = check_seed_span(cfg.seed, cfg.seeds, "--seeds")
        if message:
            return fail("sweep k", message)
        check_folder(args.out, option="--out", inputs=(args.sim, args.robot),
                     names=("sweep_k.json", "sweep_k.png"))
        jobs = args.jobs if args.jobs is not None else 1
        message = check_jobs(jobs)
        if message:
            return fail("sweep k", message)
        backend = backend_from_args(args, jobs)
    except (ValueError, OutputError, BackendError) as exc:
        return fail("sweep k", exc)
    try:
        result = run_k_sweep(cfg, lab=lab, backend=backend)
    except TaskError as exc:
        return report_task_errors("sweep k", exc)
    except BackendError as exc:
        return fail("sweep k", exc)
    try:
        json_path, png_path = write_sweep_outputs(result, Path(args.out))
    except (OSError, OutputError) as exc:
        return fail("sweep k", f"--out {args.out}: {exc}")
    if args.json:
        print(json.dumps(sweep_document(result), indent=2))
        return EXIT_OK
    print(format_sweep_table(result))
    print(f"\nwrote {json_path} and {png_path} ({result.wall_time_s:.1f} s)")
    return EXIT_OK


def register_sweep(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``sweep`` (``k``: complementary gain against heading error) to a parser."""
    sweep = subparsers.add_parser(
        "sweep", help="parameter sweeps against theory (k: complementary filter gain)")
    sweep_sub = sweep.add_subparsers(dest="sweep_command", metavar="PARAMETER")
    k = sweep_sub.add_parser(
        "k", help="the complementary filter's gain K against the RMS heading error",
        description="Robots standing still on the lab floor, each with its own gain K of the "
                    "fusion estimator's complementary filter (eq. 5), compass deviation "
                    "switched off; RMS of estimate − truth per K beside the theory "
                    "(DESIGN.md §4 and the exact discrete-time expectation of the run).")
    k.add_argument("--quick", action="store_true",
                   help="7 K values, 3 seeds, 15 s (≈ 3 s; default: 13 K values, 6 seeds, "
                        "40 s, ≈ 25 s)")
    k.add_argument("--out", default="out/sweep",
                   help="output folder (default out/sweep); sweep_k.json and sweep_k.png are "
                        "replaced together once both are written")
    k.add_argument("--seed", type=seed, default=1,
                   help="seed of the first world (0 <= N, N + seeds - 1 < 2**63; default 1)")
    k.add_argument("--json", action="store_true", help="print the JSON document, not the table")
    k.add_argument("--k-values", type=finite_float, nargs="+", metavar="K",
                   help="gains to sweep, 1/s, each in (0, 40)")
    k.add_argument("--seeds", type=int,
                   help=f"number of worlds (seeds), 1-{MAX_SEEDS}")
    k.add_argument("--sim", metavar="SIM.toml", help="simulator configuration (TOML)")
    k.add_argument("--robot", metavar="ROBOT.toml", help="controller configuration (TOML)")
    k.add_argument("--jobs", type=int, default=None,
                   help=f"worker processes, 1-{MAX_JOBS}, at most one per world (default 1)")
    add_backend(k)
    k.set_defaults(func=_cmd_sweep_k)
    return sweep


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from experiments.execution import BackendError, TaskError
    from experiments.outputs import OutputError, check_folder
    from experiments.reproduce import OUTPUT_NAMES, ReproduceConfig, default_jobs, reproduce

    jobs = args.jobs if args.jobs is not None else default_jobs()
    message = check_jobs(jobs)
    if message:
        return fail("reproduce", message)
    lab = lab_from_args(args, "reproduce")
    if lab is None:
        return 2
    out_dir = Path(args.out)
    try:
        backend = backend_from_args(args, jobs)
    except BackendError as exc:
        return fail("reproduce", exc)
    cfg = ReproduceConfig(quick=args.quick, seed=args.seed, jobs=jobs, out_dir=out_dir, lab=lab,
                          backend=backend)
    message = check_seed_span(args.seed, max(cfg.rotation_trials, cfg.sweep_config.seeds),
                              "trials")
    if message:
        return fail("reproduce", message)
    try:  # fail now, not after the run
        check_folder(out_dir, option="--out", inputs=(args.sim, args.robot, args.design),
                     names=OUTPUT_NAMES)
    except OutputError as exc:
        return fail("reproduce", exc)
    try:
        out = reproduce(cfg, progress=not args.no_progress)
    except TaskError as exc:
        return report_task_errors("reproduce", exc)
    except (OutputError, BackendError) as exc:
        return fail("reproduce", exc)
    print(out.text())
    print(f"\nwrote {cfg.out_dir}/results.json, calibration.json, CSVs and figures "
          f"({out.results['wall_time_s']:.0f} s, {backend.describe()})")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``reproduce`` to the ``smallsize`` subcommands."""
    rep = sub.add_parser("reproduce", help="the paper's experiments with and without fusion, "
                         "measured by the simulated camera, with calibrations and the K sweep")
    rep.add_argument("--quick", action="store_true",
                     help="3 trials per cell, 30 s straight run, a short K sweep")
    rep.add_argument("--out", default="out/reproduce",
                     help="output folder (default out/reproduce); its files are replaced "
                          "together once all are written")
    rep.add_argument("--seed", type=seed, default=1,
                     help="base seed (0 <= N, N + trials - 1 < 2**63; default 1)")
    rep.add_argument("--jobs", type=int, default=None,
                     help=f"worker processes, 1-{MAX_JOBS} (4 × cores; more is refused), "
                          "used at most one per task (default: all cores)")
    rep.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_backend(rep)
    rep.add_argument("--sim", metavar="SIM.toml",
                     help="simulator configuration: robot as built, sensors, ball, camera "
                     "(write the defaults with `smallsize sim config dump`)")
    rep.add_argument("--robot", metavar="ROBOT.toml",
                     help="the robot controller's configuration (`smallsize config dump`)")
    rep.add_argument("--design", metavar="ROBOT.toml",
                     help="the controller TOML whose geometry the robot was built to "
                     "(default: --robot's; give the nominal file when --robot is calibrated)")
    rep.set_defaults(func=_cmd_reproduce)
