"""`smallsize reproduce`: the paper's experiments with and without fusion, measured by the camera.

Experiment 1 (Table 1): rotate in place by 90/180/270/360°, ``trials`` trials
per angle, for each estimator; trial k of every angle and mode uses seed
``seed + k`` (the same as-built robot and sensors for every estimator, so the
modes are compared on equal robots). Experiment 2 (Fig. 4): the straight run,
seed ``seed``. Experiment 3 (slip): ``trials`` dash-and-push trials per mode,
seeds ``seed + k``; ``heading_error_after_deg`` in results.json is the mean
|error| over them (per-trial values in slip_trials.csv). Trials run in
parallel processes or on a Ray cluster (:mod:`experiments.execution`); results
are ordered by the trial list, so a seed gives the same results whatever the
backend and ``jobs``.

What every trial shares is made once per run, in this process, before any trial
(:func:`prepare_process`): the lab camera's renderer and colour thresholds
(:class:`experiments.rig.CameraAssets`) and the simulator's and camera's numba
kernels (compiled, or loaded from numba's cache). Local workers are forked from this
process and inherit them; Ray workers receive the camera assets through the object
store once per run (``run_tasks(shared=...)``) and load the kernels from the cache.

Beyond the paper, every trial seed's robot is first calibrated against the
camera: its compass swung (:mod:`experiments.compass_cal`; modes
``fusion_cc`` and ``kalman_cc``) and its wheel radius and contact distance
fitted from a short drive (:mod:`experiments.kinematics_cal`; mode
``encoder_kc``, Table 1 only). Beside them runs the complementary filter's K
sweep (:mod:`experiments.sweep`).

Outputs: results.json (the issue's schema), calibration.json, sweep_k.json,
CSVs, and figures table1.png, straight.png, slip.png, sweep_k.png.
"""

from __future__ import annotations

import csv
import json
import math
import os
import statistics
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from experiments.compass_cal import CompassCalibration, swing_compass
from experiments.execution import Backend, run_tasks
from experiments.kinematics_cal import KinematicCalibration, calibrate_kinematics
from experiments.lab import DEFAULT_LAB, Lab
from experiments.outputs import OutputSet
from experiments.paper import TABLE1_AFTER_DEG, TABLE1_BEFORE_DEG, TABLE1_TARGETS_DEG
from experiments.rig import CameraAssets, adopt_camera_assets, camera_assets
from experiments.rotation import RotationTrial, run_rotation_trial, summarise
from experiments.slip import SlipTrial, run_slip_trial
from experiments.straight import StraightTrial, run_straight_trial
from experiments.sweep import (
    SweepConfig,
    SweepResult,
    SweepWorld,
    format_sweep_table,
    run_sweep_world,
    sweep_result,
    sweep_worlds,
    write_sweep_outputs,
)
from robot_ctrl import ControllerConfig, MotionCommand
from robot_ctrl.estimators import MODES
from sim2d import Field, SimRobotSpec

CALIBRATED = {"encoder_kc": "encoder", "fusion_cc": "fusion", "kalman_cc": "kalman"}
"""Report modes with a calibration → the estimator they run: ``_kc`` with the
wheel radius and contact distance fitted (kinematics calibrated), ``_cc``
with the compass swung (compass calibrated)."""
REPORT_MODES: tuple[str, ...] = (*MODES, *CALIBRATED)
STRAIGHT_SLIP_MODES: tuple[str, ...] = (*MODES, "fusion_cc", "kalman_cc")
"""Kinematic calibration changes encoder-only turning; the straight run and
the slip event are reported for the compass calibration only."""


@dataclass(frozen=True)
class ReproduceConfig:
    """What to run.

    Attributes:
        quick: 3 rotation trials per cell and a 30 s straight run (else 10 and 80 s).
        seed: base seed.
        jobs: worker processes (≥ 1).
        out_dir: where results.json and the CSVs go.
        trials: rotation trials per angle and mode (None: 3 quick, else 10).
        straight_s: length of the straight run, s (None: 30 quick, else 80).
        sweep: the K sweep (None: the quick or full one, seeded like the run).
        lab: simulator and controller configuration (TOML files; default DESIGN.md §4).
        backend: where the tasks run (None: ``jobs`` local processes).
    """

    quick: bool = False
    seed: int = 1
    jobs: int = 1
    out_dir: Path = Path("out/reproduce")
    trials: int | None = None
    straight_s: float | None = None
    sweep: SweepConfig | None = None
    lab: Lab = DEFAULT_LAB
    backend: Backend | None = None

    @property
    def executor(self) -> Backend:
        """The backend the tasks run on."""
        return self.backend if self.backend is not None else Backend("local", self.jobs)

    @property
    def sweep_config(self) -> SweepConfig:
        """The K sweep to run."""
        if self.sweep is not None:
            return self.sweep
        return SweepConfig.quick(seed=self.seed) if self.quick else SweepConfig(seed=self.seed)

    @property
    def rotation_trials(self) -> int:
        """Rotation trials per angle and mode."""
        if self.trials is not None:
            return self.trials
        return 3 if self.quick else 10

    @property
    def straight_seconds(self) -> float:
        """Length of the straight run, s."""
        if self.straight_s is not None:
            return self.straight_s
        return 30.0 if self.quick else 80.0


@dataclass(frozen=True)
class RobotCalibrations:
    """What calibrating one trial seed's robot gave.

    Attributes:
        seed: the robot.
        compass: the compass swing.
        kinematics: the kinematic calibration drive.
    """

    seed: int
    compass: CompassCalibration
    kinematics: KinematicCalibration

    def config(self, report_mode: str, lab: Lab) -> tuple[ControllerConfig, SimRobotSpec]:
        """The controller configuration and simulated build for ``report_mode``."""
        base = lab.robot
        if report_mode.endswith("_cc"):
            return replace(base, estimator=self.compass.estimator_config(base.estimator)), \
                lab.sim.robot
        if report_mode.endswith("_kc"):
            # Same physical robot: the lab builds it to its drawing, not to the belief.
            return self.kinematics.config, lab.sim.robot
        return base, lab.sim.robot


PrepareItem = SweepWorld | tuple[int, Lab]
"""A task of phase one: a world of the K sweep, or (seed, lab) of a robot to calibrate."""


def _prepare(item: PrepareItem) -> RobotCalibrations | list:
    """Phase one: a world of the K sweep (its robots' windows), or a robot's calibrations."""
    if isinstance(item, SweepWorld):
        return run_sweep_world(item)
    seed, lab = item
    return RobotCalibrations(seed, swing_compass(seed, lab=lab),
                             calibrate_kinematics(seed, lab=lab))


@dataclass(frozen=True)
class TrialSpec:
    """One trial to run in a worker process.

    Attributes:
        kind: "rotation", "straight" or "slip".
        param: the turn (degrees) of a rotation, the length (s) of a straight run; 0 for slip.
        report_mode: the mode it is reported as (e.g. "fusion_cc").
        seed: the trial's robot and sensors.
        config: what the robot's controller runs (None when only counting).
        build: the simulated robot's chassis, drive and as-built errors.
        lab: simulator and controller configuration.
    """

    kind: str
    param: float
    report_mode: str
    seed: int
    config: ControllerConfig | None = None
    build: SimRobotSpec | None = None
    lab: Lab = DEFAULT_LAB


def _run(spec: TrialSpec) -> RotationTrial | StraightTrial | SlipTrial:
    mode = CALIBRATED.get(spec.report_mode, spec.report_mode)
    config, lab = spec.config, spec.lab
    if spec.kind == "rotation":
        trial = run_rotation_trial(spec.param, mode, spec.seed, vision=True, config=config,
                                   spec=spec.build, lab=lab)
    elif spec.kind == "slip":
        trial = run_slip_trial(mode, spec.seed, vision=True,
                               estimator=config.estimator if config is not None else None,
                               lab=lab)
    else:
        trial = run_straight_trial(mode, spec.seed, spec.param, vision=True, config=config,
                                   lab=lab)
    return replace(trial, mode=spec.report_mode)


def _prepare_with(assets: CameraAssets, item: PrepareItem) -> RobotCalibrations | list:
    """:func:`_prepare` with the run's camera assets (a Ray task)."""
    adopt_camera_assets(assets)
    return _prepare(item)


def _run_with(assets: CameraAssets, spec: TrialSpec) -> RotationTrial | StraightTrial | SlipTrial:
    """:func:`_run` with the run's camera assets (a Ray task)."""
    adopt_camera_assets(assets)
    return _run(spec)


def lab_camera_assets(lab: Lab) -> CameraAssets:
    """The renderer and colour thresholds of ``lab``'s camera over the lab floor (built
    once per process)."""
    return camera_assets(lab.sim.camera, Field.lab(), lab.sim.robot.chassis)


def prepare_process(lab: Lab, kernels: bool = True) -> CameraAssets:
    """Make in this process what every trial of ``lab`` shares: the camera assets and,
    with ``kernels``, the numba kernels a trial runs (a robot driving beside the ball,
    watched by the camera for six frames: compiled on the first run after an install,
    loaded from numba's cache afterwards). Nothing of it feeds a result."""
    assets = lab_camera_assets(lab)
    if not kernels:
        return assets
    world = lab.world(0)
    lab.add_robot(world, "blue", 0, 0.0, 0.0, 0.0, mode="fusion")
    world.add_ball(0.5, 0.0)
    world.command("blue", 0, MotionCommand(0.3, 0.0, 1.0))
    lab.rig(world, 0).measure("blue", 0, 0.1)
    return assets


def _seeds(cfg: ReproduceConfig) -> list[int]:
    return sorted({cfg.seed + k for k in range(cfg.rotation_trials)} | {cfg.seed})


def _specs(cfg: ReproduceConfig, cals: dict[int, RobotCalibrations] | None
           ) -> list[TrialSpec]:
    """Every trial in order; ``cals`` None lists them without configurations (to count)."""
    def spec(kind: str, param: float, mode: str, seed: int) -> TrialSpec:
        if cals is None:
            return TrialSpec(kind, param, mode, seed, lab=cfg.lab)
        config, build = cals[seed].config(mode, cfg.lab)
        return TrialSpec(kind, param, mode, seed, config, build, cfg.lab)

    n = cfg.rotation_trials
    specs = [spec("straight", cfg.straight_seconds, m, cfg.seed) for m in STRAIGHT_SLIP_MODES]
    specs += [spec("rotation", t, m, cfg.seed + k)
              for t in TABLE1_TARGETS_DEG for m in REPORT_MODES for k in range(n)]
    specs += [spec("slip", 0, m, cfg.seed + k) for m in STRAIGHT_SLIP_MODES for k in range(n)]
    return specs


def describe_task(item: object) -> str:
    """A reproduce task's spec and seed, for a failure report."""
    if isinstance(item, TrialSpec):
        return f"{item.kind} {item.param:g} {item.report_mode} seed {item.seed}"
    if isinstance(item, SweepWorld):
        return f"K sweep world seed {item.world_seed}"
    if isinstance(item, tuple):
        return f"calibrations seed {item[0]}"
    return repr(item)


def _map(cfg: ReproduceConfig, func, items: list, bar: tqdm, assets: CameraAssets) -> list:
    """``func`` over ``items`` on ``cfg.executor``, in item order (local workers ignore
    Ctrl-C; an interrupt stops them, :func:`experiments.execution.run_tasks`). Ray tasks
    get ``assets`` from the object store (put once); local workers are forked from this
    process, which holds them already."""
    if cfg.executor.kind == "ray":
        with_assets = _prepare_with if func is _prepare else _run_with
        return run_tasks(with_assets, items, cfg.executor, shared=assets, use_shared=True,
                         describe=describe_task, bar=bar)
    return run_tasks(func, items, cfg.executor, describe=describe_task, bar=bar)


def run_all(cfg: ReproduceConfig, progress: bool = True
            ) -> tuple[list, list[RobotCalibrations], SweepResult]:
    """Calibrate every trial seed's robot (compass swing, kinematic drive) and run the
    K sweep, then run every trial (in ``cfg.jobs`` processes), in trial-list order."""
    seeds = _seeds(cfg)
    n_trials = len(_specs(cfg, None))
    bar = tqdm(total=cfg.sweep_config.seeds + len(seeds) + n_trials, desc="trials",
               unit="trial", file=sys.stderr, disable=not progress)
    try:
        assets = prepare_process(cfg.lab, kernels=cfg.executor.kind == "local")
        # The sweep's worlds first (the longest tasks), then the robots' calibrations.
        worlds = sweep_worlds(cfg.sweep_config, cfg.lab)
        t0 = time.perf_counter()
        first = _map(cfg, _prepare, [*worlds, *((seed, cfg.lab) for seed in seeds)], bar,
                     assets)
        sweep = sweep_result(cfg.sweep_config, first[:len(worlds)], cfg.lab,
                             time.perf_counter() - t0)
        cals = first[len(worlds):]
        trials = _map(cfg, _run, _specs(cfg, {c.seed: c for c in cals}), bar, assets)
        return trials, cals, sweep
    finally:
        bar.close()


def _finite(values: list[float]) -> np.ndarray:
    a = np.array(values, dtype=np.float64)
    return a[np.isfinite(a)]


def build_results(cfg: ReproduceConfig, results: list, wall_time_s: float) -> dict:
    """The results.json document (schema of issue 5)."""
    rotation = [r for r in results if isinstance(r, RotationTrial)]
    straight = [r for r in results if isinstance(r, StraightTrial)]
    rot_rows = []
    for target in TABLE1_TARGETS_DEG:
        for mode in REPORT_MODES:
            cell = [r for r in rotation if r.target_deg == target and r.mode == mode]
            seen, truth = summarise(cell, vision=True), summarise(cell)
            rot_rows.append({"target_deg": target, "mode": mode, "trials": seen.trials,
                             "mean_error_deg": seen.mean_error_deg,
                             "mean_abs_error_deg": seen.mean_abs_error_deg,
                             "std_error_deg": seen.std_error_deg,
                             "truth_mean_error_deg": truth.mean_error_deg})
    slips = [r for r in results if isinstance(r, SlipTrial)]
    slip_rows = []
    for mode in STRAIGHT_SLIP_MODES:
        cell = [r for r in slips if r.mode == mode]
        if cell:
            slip_rows.append({
                "mode": mode,
                "heading_error_after_deg": statistics.fmean(
                    abs(r.heading_error_after_deg) for r in cell),
                "truth_heading_error_after_deg": statistics.fmean(
                    abs(r.truth_heading_error_after_deg) for r in cell)})
    st_rows = [{"mode": s.mode, "max_abs_heading_error_deg": s.max_abs_heading_error_deg,
                "max_lateral_m": s.max_lateral_m,
                "truth_max_abs_heading_error_deg": s.truth_max_abs_heading_error_deg,
                "truth_max_lateral_m": s.truth_max_lateral_m} for s in straight]
    # Vision against truth, per frame, over the straight runs.
    dpos, dhead = [], []
    for s in straight:
        dpos += list(s.vision_position_error_m)
        dhead += list(np.array(s.vision_heading_deg) - np.array(s.truth_heading_deg))
    dpos_a, dhead_a = _finite(dpos), _finite(dhead)
    return {
        "rotation": rot_rows,
        "straight": st_rows,
        "slip": slip_rows,
        "vision_vs_truth": {
            "position_rms_mm": float(1000.0 * math.sqrt(np.mean(dpos_a ** 2))) if len(dpos_a)
            else math.nan,
            "heading_rms_deg": float(math.sqrt(np.mean(dhead_a ** 2))) if len(dhead_a)
            else math.nan},
        "paper": {"rotation_before_deg": [TABLE1_BEFORE_DEG[t] for t in TABLE1_TARGETS_DEG],
                  "rotation_after_deg": [TABLE1_AFTER_DEG[t] for t in TABLE1_TARGETS_DEG]},
        "seed": cfg.seed, "quick": cfg.quick, "wall_time_s": wall_time_s,
    }


def calibration_document(cals: list[RobotCalibrations]) -> dict:
    """calibration.json: per robot, the compass swing and the kinematic fit."""
    robots = []
    for c in cals:
        k = c.kinematics
        robots.append({
            "seed": c.seed,
            "compass_deviation_rad": list(c.compass.coeffs),
            "compass_raw_rms_deg": c.compass.raw_rms_deg,
            "compass_residual_rms_deg": c.compass.residual_rms_deg,
            "wheel_radius_m": k.wheel_radius_m, "wheel_distance_m": k.wheel_distance_m,
            "wheel_radius_se_m": k.fit.wheel_radius_se_m,
            "wheel_distance_se_m": k.fit.wheel_distance_se_m,
            "kinematic_residual_rms_mm": k.fit.residual_rms_mm})
    nominal = cals[0].kinematics.nominal if cals else None
    return {"nominal_wheel_radius_m": nominal.wheel_radius_m if nominal else math.nan,
            "nominal_wheel_distance_m": (statistics.fmean(nominal.wheel_distances_m)
                                         if nominal else math.nan),
            "robots": robots}


def format_calibration(cal_doc: dict, doc: dict) -> str:
    """The calibrations and what they buy, as text."""
    rows = cal_doc["robots"]
    if not rows:
        return ""
    r_mm = [1000 * r["wheel_radius_m"] for r in rows]
    d_mm = [1000 * r["wheel_distance_m"] for r in rows]
    res = [r["compass_residual_rms_deg"] for r in rows]
    raw = [r["compass_raw_rms_deg"] for r in rows]
    by = {(r["target_deg"], r["mode"]): r for r in doc["rotation"]}
    lines = ["Calibrations (one per robot, measured by the camera):",
             f"  kinematics: wheel radius {min(r_mm):.2f}–{max(r_mm):.2f} mm "
             f"(nominal {1000 * cal_doc['nominal_wheel_radius_m']:.2f}), contact distance "
             f"{min(d_mm):.2f}–{max(d_mm):.2f} mm "
             f"(nominal {1000 * cal_doc['nominal_wheel_distance_m']:.2f})",
             f"  compass swing: deviation {statistics.fmean(raw):.2f}° RMS raw → "
             f"{statistics.fmean(res):.2f}° after the fit"]
    if (360, "encoder") in by and (360, "encoder_kc") in by:
        before = by[(360, "encoder")]["mean_abs_error_deg"]
        after = by[(360, "encoder_kc")]["mean_abs_error_deg"]
        gain = before / after if after > 0 else math.inf
        lines.append(f"  encoder-only at 360°: mean |error| {before:.2f}° nominal → "
                     f"{after:.2f}° with calibrated kinematics ({gain:.0f}× lower)")
    return "\n".join(lines)


def format_tables(doc: dict) -> str:
    """Table 1 beside the paper's, and Experiment 2's figures, as text."""
    lines = ["Experiment 1 (Table 1): mean heading error after turning in place, degrees "
             "(camera-measured; truth in brackets)",
             f"{'target':>7} {'paper before':>13} {'paper after':>12}"
             + "".join(f" {m:>17}" for m in REPORT_MODES)]
    by = {(r["target_deg"], r["mode"]): r for r in doc["rotation"]}
    for i, target in enumerate(TABLE1_TARGETS_DEG):
        cells = "".join(f" {by[(target, m)]['mean_error_deg']:8.2f} "
                        f"({by[(target, m)]['truth_mean_error_deg']:6.2f})" for m in REPORT_MODES)
        lines.append(f"{target:6d}° {doc['paper']['rotation_before_deg'][i]:13.2f} "
                     f"{doc['paper']['rotation_after_deg'][i]:12.2f}{cells}")
    means = {m: statistics.fmean(by[(t, m)]["mean_abs_error_deg"] for t in TABLE1_TARGETS_DEG)
             for m in REPORT_MODES}
    lines.append("mean |error| over the four angles:"
                 + "".join(f"  {m} {v:.2f}°" for m, v in means.items()))
    lines += ["", "Experiment 2 (Fig. 4): straight run, forward 0.05 m/s "
              "(paper, fused: heading < 2°, lateral < 5 cm)",
              f"{'mode':>10} {'max |heading|':>14} {'truth':>7} {'max lateral':>12} {'truth':>8}"]
    for s in doc["straight"]:
        lines.append(f"{s['mode']:>10} {s['max_abs_heading_error_deg']:13.2f}° "
                     f"{s['truth_max_abs_heading_error_deg']:6.2f}° "
                     f"{100 * s['max_lateral_m']:10.1f} cm "
                     f"{100 * s['truth_max_lateral_m']:5.1f} cm")
    lines += ["", "Experiment 3 (slip): dash with spinning wheels, pushed off-centre by "
              "another robot; mean |heading error| afterwards",
              f"{'mode':>10} {'camera':>8} {'truth':>8}"]
    for s in doc["slip"]:
        lines.append(f"{s['mode']:>10} {s['heading_error_after_deg']:7.2f}° "
                     f"{s['truth_heading_error_after_deg']:7.2f}°")
    v = doc["vision_vs_truth"]
    lines += ["", f"vision against truth (straight runs, per frame): "
              f"position {v['position_rms_mm']:.2f} mm RMS, "
              f"heading {v['heading_rms_deg']:.3f}° RMS"]
    return "\n".join(lines)


def json_safe(value: object) -> object:
    """``value`` with every NaN or infinite float replaced by None (JSON null): a
    cell whose camera measurement failed must not make results.json invalid."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def write_outputs(cfg: ReproduceConfig, results: list, doc: dict) -> None:
    """results.json, rotation_trials.csv, straight_<mode>.csv."""
    out = cfg.out_dir
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(json_safe(doc), indent=2, allow_nan=False),
                                      encoding="utf-8")
    with open(out / "rotation_trials.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["target_deg", "mode", "seed", "vision_error_deg", "truth_error_deg",
                    "estimate_error_deg", "settle_time_s", "vision_frames"])
        for r in results:
            if isinstance(r, RotationTrial):
                w.writerow([r.target_deg, r.mode, r.seed, f"{r.vision_error_deg:.4f}",
                            f"{r.truth_error_deg:.4f}", f"{r.estimate_error_deg:.4f}",
                            f"{r.settle_time_s:.3f}", r.vision_frames])
    with open(out / "slip_trials.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["mode", "seed", "vision_error_deg", "truth_error_deg", "estimate_error_deg",
                    "gated_encoder"])
        for r in results:
            if isinstance(r, SlipTrial):
                w.writerow([r.mode, r.seed, f"{r.heading_error_after_deg:.4f}",
                            f"{r.truth_heading_error_after_deg:.4f}",
                            f"{r.estimate_error_deg:.4f}", r.gated_encoder])
    for r in results:
        if isinstance(r, StraightTrial):
            with open(out / f"straight_{r.mode}.csv", "w", newline="", encoding="utf-8") as fh:
                w = csv.writer(fh, lineterminator="\n")
                w.writerow(["t_s", "vision_heading_deg", "vision_lateral_m", "truth_heading_deg",
                            "truth_lateral_m"])
                for row in zip(r.t_s, r.vision_heading_deg, r.vision_lateral_m,
                               r.truth_heading_deg, r.truth_lateral_m, strict=True):
                    w.writerow([f"{v:.6f}" for v in row])


@dataclass(frozen=True)
class ReproduceOutput:
    """What a run produced (also written to ``out_dir``).

    Attributes:
        results: the results.json document (schema of issue 5).
        calibration: the calibration.json document (per robot: compass swing, kinematic fit).
    """

    results: dict
    calibration: dict
    sweep: SweepResult

    def text(self) -> str:
        """The report for stdout: tables beside the paper's, the calibrations, the K sweep."""
        return "\n\n".join((format_tables(self.results),
                             format_calibration(self.calibration, self.results),
                             format_sweep_table(self.sweep)))


OUTPUT_NAMES: tuple[str, ...] = (
    "results.json", "calibration.json", "rotation_trials.csv", "slip_trials.csv",
    *(f"straight_{m}.csv" for m in STRAIGHT_SLIP_MODES), "table1.png", "straight.png",
    "slip.png", "sweep_k.json", "sweep_k.png")
"""The files of a reproduce run in ``out_dir``."""


def reproduce(cfg: ReproduceConfig, progress: bool = True) -> ReproduceOutput:
    """Run everything, write results.json, calibration.json, CSVs and PNG figures.

    The files are written into a staging folder inside ``cfg.out_dir`` and replace the old
    ones together once all are written (:class:`experiments.outputs.OutputSet`); an error or
    an interrupt leaves the old files as they were."""
    from experiments.figures import write_figures  # matplotlib: not in a Ray worker's import

    t0 = time.perf_counter()
    results, cals, sweep = run_all(cfg, progress)
    doc = build_results(cfg, results, time.perf_counter() - t0)
    cal_doc = calibration_document(cals)
    with OutputSet() as outputs:
        stage = outputs.folder(cfg.out_dir, "--out", names=OUTPUT_NAMES)
        write_outputs(replace(cfg, out_dir=stage), results, doc)
        (stage / "calibration.json").write_text(
            json.dumps(json_safe(cal_doc), indent=2, allow_nan=False), encoding="utf-8")
        write_figures(doc, results, stage)
        write_sweep_outputs(sweep, stage)
    return ReproduceOutput(doc, cal_doc, sweep)


def default_jobs() -> int:
    """All cores."""
    return max(1, os.cpu_count() or 1)
