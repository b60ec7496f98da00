"""`smallsize sweep k`: the complementary filter's gain K against the heading error it leaves.

The paper fuses the gyro/encoder yaw rate (eq. 3) with the compass in a
first-order complementary filter of gain K (eq. 5, cut-off fr = K/2π). A low
K trusts the integrated rate (gyro noise and bias drift through); a high K
trusts the compass (its noise comes through). This experiment measures the
trade-off on simulated as-built robots and sets it beside the theory.

Run. For every seed one lab-floor :class:`~sim2d.World` holds
``robots_per_k`` robots per K value (up to 32 robots: blue and yellow 0–15)
on a grid, each running the ``fusion`` estimator with its own
``complementary_gain_per_s``. Every robot stands still holding heading 0
for ``hold_s``; the error is ``wrap(θ̂ − θ)``, the estimate minus the
simulator's true heading, at every control period (140 Hz) from
``discard_s`` on. The controller holds θ̂ at the target, so this is the
heading error the robot makes. The measured figure per K is the RMS over all
its robots and seeds; the spread is the standard deviation over seeds of
each seed's RMS.

Compass deviation. The compass's hard- and soft-iron deviation (±2°,
DESIGN.md §4) is **switched off** in the simulated sensor
(``deviation_amplitude_deg = 0``), as after a perfect swing
(:mod:`experiments.compass_cal`): deviation passes through the filter
unchanged and would hide the whole noise curve under a per-robot offset of
up to 2°. Everything else of the sensor models stays: gyro white noise,
turn-on bias and bias random walk, compass field noise, its 0.1° output
quantisation and the field of the robot's own motor currents.

The error model and its exact discrete-time recursion: :mod:`experiments.sweep_theory`.

What the comparison shows (full sweep, seed 1):

* The noise floor is ≈ 0.05° at K* ≈ 0.8 /s, but the turn-on bias offset
  w_g·b/K (0.18° RMS at K = 1 /s) dominates there: the total error is
  smallest near K ≈ 3–4 /s (≈ 0.1°), where bias, compass noise and the
  motor-current offset are of one size.
* Low K: each robot is one draw of the turn-on bias, so the measured RMS
  scatters by ±30–50 % (``standard_error_deg``, ``seed_std_deg``). The run
  is shorter than 1/K (33 s at K = 0.03 /s), so the offset has not built up:
  the steady-state formula lies above the run's theory (6.2° against 2.9°).
* High K: K/fc is no longer small and the continuous formula underestimates
  (0.22° against 0.31° at K = 30 /s); the exact recursion matches the
  estimator (an open-loop Monte Carlo of ``ComplementaryHeading`` agrees
  within its sampling error, 0.3 % at K = 30 /s). At K = 30 /s the
  measurement is still 3–8 % above it: with K·Tc = 1.5 the estimate jumps
  at every compass sample, the heading loop answers with current pulses,
  and their field reaches the next compass samples — a feedback the
  open-loop model leaves out. (On one world of 16 robots: +7 % from the
  current field where the constant-offset term predicts +2 %; with the
  field switched off 2.5 % remain, about what that seed's compass noise,
  1.2 % above σm, explains.)
* Quantisation: the simulated compass outputs 0.1° units (its q²/12 is in
  σm: 0.250° of which field noise 0.248°); the HMC6352's quoted 0.5°
  resolution is not modelled.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from experiments.execution import LOCAL, Backend, run_tasks
from experiments.lab import DEFAULT_LAB, Lab
from experiments.sweep_theory import (
    FusionErrorModel,
    noise_error_rad,
    noise_optimal_k_per_s,
    run_error_budget,
    steady_state_error_rad,
)
from robot_ctrl import EstimatorConfig, MotionCommand, wrap
from sim2d import Field, SensorSuite
from sim2d.clock import (
    BASE_RATE_HZ,
    COMPASS_PERIOD_TICKS,
    CONTROL_PERIOD_TICKS,
    ticks_for,
)

MAX_ROBOTS_PER_WORLD = 32
"""Blue and yellow robots 0–15."""
FULL_K_VALUES_PER_S: tuple[float, ...] = tuple(
    float(k) for k in np.logspace(math.log10(0.03), math.log10(30.0), 13))
"""Quarter decades from 0.03 to 30 /s."""
QUICK_K_VALUES_PER_S: tuple[float, ...] = tuple(
    float(k) for k in np.logspace(math.log10(0.03), math.log10(30.0), 7))
"""Half decades from 0.03 to 30 /s."""
_COMPASS_PERIOD_S = COMPASS_PERIOD_TICKS / BASE_RATE_HZ
_K_STABLE_LIMIT_PER_S = 2.0 / _COMPASS_PERIOD_S
"""The held-error update e⁺ = (1 − K·Tc)·e diverges for K·Tc ≥ 2."""


def _require(condition: bool, name: str, message: str) -> None:
    if not condition:
        raise ValueError(f"{name}: {message}")


# ---------------------------------------------------------------- configuration


@dataclass(frozen=True)
class SweepConfig:
    """What to run (defaults: the full sweep, ≈ 25 s of wall time on one core).

    Attributes:
        k_values_per_s: complementary gains K to compare, 1/s, each in
            (0, 2·fc) = (0, 40) (the 20 Hz held update diverges beyond);
            stored sorted, must be distinct.
        robots_per_k: robots per K in every seed's world (all K values share
            one world, at most 32 robots).
        seeds: worlds (as-built robots, sensor draws) ``seed … seed+seeds−1``.
        seed: first world's seed.
        hold_s: how long every robot stands holding heading 0, s.
        discard_s: start of the measured window, s (the loop settles; the
            theory covers the filter's own build-up from e = 0).
    """

    k_values_per_s: tuple[float, ...] = FULL_K_VALUES_PER_S
    robots_per_k: int = 2
    seeds: int = 6
    seed: int = 1
    hold_s: float = 40.0
    discard_s: float = 2.0

    def __post_init__(self) -> None:
        ks = tuple(self.k_values_per_s)
        _require(len(ks) >= 1, "k_values_per_s", "needs at least one K")
        for k in ks:
            _require(isinstance(k, (int, float)) and not isinstance(k, bool)
                     and math.isfinite(k) and k > 0.0, "k_values_per_s",
                     f"every K must be a finite number > 0 /s, got {k!r}")
            _require(k < _K_STABLE_LIMIT_PER_S, "k_values_per_s",
                     f"K = {k:g} /s is not below 2·fc = {_K_STABLE_LIMIT_PER_S:g} /s: the "
                     "filter's update at the 20 Hz compass rate diverges (K·Tc ≥ 2)")
        _require(len(set(ks)) == len(ks), "k_values_per_s", f"must be distinct, got {ks}")
        object.__setattr__(self, "k_values_per_s", tuple(sorted(float(k) for k in ks)))
        for name in ("robots_per_k", "seeds"):
            value = getattr(self, name)
            _require(isinstance(value, int) and not isinstance(value, bool) and value >= 1,
                     name, f"must be an integer >= 1, got {value!r}")
        _require(isinstance(self.seed, int) and not isinstance(self.seed, bool)
                 and self.seed >= 0, "seed", f"must be an integer >= 0, got {self.seed!r}")
        _require(self.robots_per_k * len(ks) <= MAX_ROBOTS_PER_WORLD, "robots_per_k",
                 f"{self.robots_per_k} robots × {len(ks)} K values exceed the "
                 f"{MAX_ROBOTS_PER_WORLD} robots of one world")
        for name in ("hold_s", "discard_s"):
            value = getattr(self, name)
            _require(isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0,
                     name, f"must be a finite number >= 0 s, got {value!r}")
        _require(self.hold_s >= self.discard_s + 1.0, "hold_s",
                 f"must exceed discard_s by at least 1 s, got {self.hold_s!r} "
                 f"(discard_s {self.discard_s!r})")

    @classmethod
    def quick(cls, seed: int = 1) -> SweepConfig:
        """7 K values, 3 worlds of 14 robots, 15 s each: ≈ 3 s of wall time."""
        return cls(k_values_per_s=QUICK_K_VALUES_PER_S, robots_per_k=2, seeds=3, seed=seed,
                   hold_s=15.0, discard_s=2.0)


def sweep_sensors(lab: Lab = DEFAULT_LAB) -> SensorSuite:
    """The simulated sensors of the sweep: the lab's, compass deviation switched off."""
    suite = lab.sim.sensors
    return replace(suite, compass=replace(suite.compass, deviation_amplitude_deg=0.0))


# ---------------------------------------------------------------- error model


@dataclass(frozen=True)
class KPoint:
    """One K of the sweep: measured and expected RMS heading error (degrees).

    Attributes:
        k_per_s: the gain K, 1/s.
        robots: robots measured (seeds × robots_per_k).
        measured_rms_deg: RMS of wrap(θ̂ − θ) over all its robots and the window.
        seed_rms_deg: the same per seed (one world each).
        seed_std_deg: standard deviation of ``seed_rms_deg`` (0 for one seed).
        standard_error_deg: standard error of ``measured_rms_deg`` from the
            spread of the robots' mean squares, ``s(MS_i)/(2·RMS·√n)`` (delta
            method; 0 for one robot). Each robot is one draw of the turn-on
            bias and of the current offset, so at low K this is large.
        theory_deg: expected RMS for this run (:func:`run_error_budget` total).
        noise_deg, drift_deg, current_deg: its parts (gyro + compass noise;
            gyro bias and bias walk; motor-current compass offset).
        steady_theory_deg: DESIGN.md §4's steady-state formula with the drift
            side (:func:`steady_state_error_rad`), sensor parameters only.
        standing_current_a: RMS over the robots of their mean total motor current, A.
    """

    k_per_s: float
    robots: int
    measured_rms_deg: float
    seed_rms_deg: tuple[float, ...]
    seed_std_deg: float
    standard_error_deg: float
    theory_deg: float
    noise_deg: float
    drift_deg: float
    current_deg: float
    steady_theory_deg: float
    standing_current_a: float


@dataclass(frozen=True)
class SweepResult:
    """The sweep, its model and its landmarks.

    Attributes:
        config: what was run.
        model: the sensor figures the theory used.
        points: one per K, in increasing K.
        default_k_per_s: ``EstimatorConfig().complementary_gain_per_s``.
        k_star_per_s: noise optimum K* = N_eff·√fc/σm (:func:`noise_optimal_k_per_s`).
        k_best_steady_per_s: minimum of the steady-state formula with the drift
            side (bias pushes the optimum above K*).
        curve_k_per_s, curve_theory_deg: the run's theory on a fine grid of K
            (standing current interpolated in log K between the measured ones),
            for plots.
        wall_time_s: wall time of the simulation, s.
    """

    config: SweepConfig
    model: FusionErrorModel
    points: tuple[KPoint, ...]
    default_k_per_s: float
    k_star_per_s: float
    k_best_steady_per_s: float
    curve_k_per_s: tuple[float, ...]
    curve_theory_deg: tuple[float, ...]
    wall_time_s: float

    @property
    def best_measured(self) -> KPoint:
        """The K with the smallest measured RMS error."""
        return min(self.points, key=lambda p: p.measured_rms_deg)


def _grid_xy(field: Field, n: int) -> list[tuple[float, float]]:
    """Centres of ``n`` cells of a grid over the field, row by row."""
    cols = math.ceil(math.sqrt(n * field.length_m / field.width_m))
    rows = math.ceil(n / cols)
    dx, dy = field.length_m / cols, field.width_m / rows
    return [(-0.5 * field.length_m + (i % cols + 0.5) * dx,
             -0.5 * field.width_m + (i // cols + 0.5) * dy) for i in range(n)]


@dataclass(frozen=True)
class _RobotRun:
    """One robot's window: mean square error (rad²) and mean total motor current (A)."""

    k_index: int
    mean_square_rad2: float
    current_a: float


def _run_world(cfg: SweepConfig, world_seed: int, sensors: SensorSuite,
               estimator: EstimatorConfig, lab: Lab) -> list[_RobotRun]:
    """One world: every K ``robots_per_k`` times, standing still for ``hold_s``."""
    world = lab.world(world_seed, sensors=sensors)
    field = world.field
    nk = len(cfg.k_values_per_s)
    slots = [(replica * nk + i, i) for replica in range(cfg.robots_per_k) for i in range(nk)]
    keys = []
    for (slot, k_index), (x, y) in zip(slots, _grid_xy(field, len(slots)), strict=True):
        team, rid = ("blue", slot) if slot < 16 else ("yellow", slot - 16)
        config = replace(lab.robot, estimator=replace(
            estimator, complementary_gain_per_s=cfg.k_values_per_s[k_index]))
        lab.add_robot(world, team, rid, x, y, 0.0, "fusion", config=config)
        world.command(team, rid, MotionCommand(0.0, 0.0, 0.0))
        keys.append((team, rid, k_index))
    world.run_for(cfg.hold_s)
    first_tick = ticks_for(cfg.discard_s)
    runs = []
    for team, rid, k_index in keys:
        log = world.robot_log(team, rid)
        window = log.tick >= first_tick
        diff = (log.estimate_rad[window] - log.theta_rad[window]).tolist()
        err = np.array([wrap(d) for d in diff])
        runs.append(_RobotRun(k_index, float(np.mean(err ** 2)),
                              float(np.mean(log.current_a[window]))))
    return runs


def _steps(cfg: SweepConfig) -> tuple[int, int]:
    """Control periods of the run and the first one in the window (as the log has them)."""
    steps = math.ceil(ticks_for(cfg.hold_s) / CONTROL_PERIOD_TICKS)
    first = math.ceil(ticks_for(cfg.discard_s) / CONTROL_PERIOD_TICKS)
    return steps, first


@dataclass(frozen=True)
class SweepWorld:
    """One world of a sweep, as a task (:mod:`experiments.execution`,
    :func:`run_sweep_world`)."""

    cfg: SweepConfig
    world_seed: int
    sensors: SensorSuite
    estimator: EstimatorConfig
    lab: Lab


def run_sweep_world(task: SweepWorld) -> list[_RobotRun]:
    """One world of a sweep: its robots' windows (a pure function of ``task``)."""
    return _run_world(task.cfg, task.world_seed, task.sensors, task.estimator, task.lab)


def sweep_worlds(cfg: SweepConfig, lab: Lab = DEFAULT_LAB) -> list[SweepWorld]:
    """The worlds of a sweep, in seed order: world s has seed ``cfg.seed + s``."""
    sensors = sweep_sensors(lab)
    return [SweepWorld(cfg, cfg.seed + s, sensors, lab.robot.estimator, lab)
            for s in range(cfg.seeds)]


def run_k_sweep(cfg: SweepConfig, lab: Lab = DEFAULT_LAB,
                backend: Backend | None = None) -> SweepResult:
    """Measure the heading error of the ``fusion`` estimator for every K; add the theory.

    Deterministic for ``cfg.seed``: world s uses seed ``cfg.seed + s``, whatever the
    ``backend`` the worlds run on (default: one after the other in this process). ``lab``:
    simulator and controller configuration (TOML files).
    """
    t0 = time.perf_counter()
    worlds = run_tasks(run_sweep_world, sweep_worlds(cfg, lab),
                       backend if backend is not None else LOCAL,
                       describe=lambda t: f"K sweep world seed {t.world_seed}")
    return sweep_result(cfg, worlds, lab, time.perf_counter() - t0)


def sweep_result(cfg: SweepConfig, worlds: Sequence[list[_RobotRun]], lab: Lab,
                 wall_time_s: float) -> SweepResult:
    """The sweep's result from its worlds' runs (:func:`run_sweep_world` of every
    :func:`sweep_worlds` task, in that order), with the theory beside it; ``wall_time_s``:
    what the worlds took, s (reported only)."""
    sensors = sweep_sensors(lab)
    estimator = lab.robot.estimator
    model = FusionErrorModel.from_sensors(sensors, estimator)
    nk = len(cfg.k_values_per_s)
    ms = np.zeros((cfg.seeds, nk, cfg.robots_per_k))
    current = np.zeros((cfg.seeds, nk, cfg.robots_per_k))
    for s, runs in enumerate(worlds):
        filled = [0] * nk
        for run in runs:
            ms[s, run.k_index, filled[run.k_index]] = run.mean_square_rad2
            current[s, run.k_index, filled[run.k_index]] = run.current_a
            filled[run.k_index] += 1
    standing = np.sqrt(np.mean(current ** 2, axis=(0, 2)))
    steps, first = _steps(cfg)
    budgets = run_error_budget(cfg.k_values_per_s, model, steps, first,
                               tuple(standing.tolist()))
    mean_time_s = 0.5 * (cfg.discard_s + cfg.hold_s)
    points = []
    for i, k in enumerate(cfg.k_values_per_s):
        seed_rms = np.degrees(np.sqrt(np.mean(ms[:, i, :], axis=1)))
        robot_ms = ms[:, i, :].ravel()
        rms = math.sqrt(float(np.mean(robot_ms)))
        # SE(RMS) = SE(MS) / (2·RMS),  SE(MS) = s(MS_i)/√n
        se_rad = (float(np.std(robot_ms, ddof=1)) / math.sqrt(robot_ms.size) / (2.0 * rms)
                  if robot_ms.size > 1 and rms > 0.0 else 0.0)
        b = budgets[i]
        points.append(KPoint(
            k_per_s=k, robots=cfg.seeds * cfg.robots_per_k,
            measured_rms_deg=math.degrees(rms),
            seed_rms_deg=tuple(float(v) for v in seed_rms),
            seed_std_deg=float(np.std(seed_rms, ddof=1)) if cfg.seeds > 1 else 0.0,
            standard_error_deg=math.degrees(se_rad),
            theory_deg=math.degrees(b.total_rad), noise_deg=math.degrees(b.noise_rad),
            drift_deg=math.degrees(b.drift_rad), current_deg=math.degrees(b.current_rad),
            steady_theory_deg=math.degrees(steady_state_error_rad(k, model, mean_time_s)),
            standing_current_a=float(standing[i])))
    grid = np.logspace(-2.0, math.log10(0.99 * _K_STABLE_LIMIT_PER_S), 2000)
    steady = [steady_state_error_rad(float(g), model, mean_time_s) for g in grid]
    log_k = np.log10(np.array(cfg.k_values_per_s))
    curve_k = np.logspace(log_k[0] - 0.15, min(log_k[-1] + 0.05,
                                               math.log10(0.99 * _K_STABLE_LIMIT_PER_S)), 60)
    curve_current = np.interp(np.log10(curve_k), log_k, standing)
    curve = run_error_budget(tuple(curve_k.tolist()), model, steps, first,
                             tuple(curve_current.tolist()))
    return SweepResult(cfg, model, tuple(points), estimator.complementary_gain_per_s,
                       noise_optimal_k_per_s(model), float(grid[int(np.argmin(steady))]),
                       tuple(curve_k.tolist()),
                       tuple(math.degrees(b.total_rad) for b in curve), wall_time_s)


# ---------------------------------------------------------------- report


def sweep_document(result: SweepResult) -> dict:
    """The sweep_k.json document (degrees for angles, 1/s for gains)."""
    cfg, model = result.config, result.model
    deg = math.degrees
    return {
        "experiment": "sweep_k",
        "scenario": "as-built robots standing still holding heading 0 on the lab floor; "
                    "compass deviation switched off (calibrated); error = estimate − truth",
        "config": {"k_values_per_s": list(cfg.k_values_per_s), "robots_per_k": cfg.robots_per_k,
                   "seeds": cfg.seeds, "seed": cfg.seed, "hold_s": cfg.hold_s,
                   "discard_s": cfg.discard_s},
        "model": {
            "gyro_noise_density_deg_s_rthz": deg(model.gyro_noise_density_rad_s_rthz),
            "effective_noise_density_deg_s_rthz": deg(model.effective_noise_density_rad_s_rthz),
            "gyro_bias_std_deg_s": deg(model.gyro_bias_std_rad_s),
            "gyro_bias_walk_deg_s_rts": deg(model.gyro_bias_walk_rad_s_rts),
            "weight_gyro": model.weight_gyro, "weight_encoder": model.weight_encoder,
            "compass_noise_deg": deg(model.compass_noise_rad),
            "compass_rate_hz": model.compass_rate_hz,
            "compass_current_deg_per_a": deg(model.compass_current_rad_per_a)},
        "default_k_per_s": result.default_k_per_s,
        "k_star_per_s": result.k_star_per_s,
        "k_best_steady_per_s": result.k_best_steady_per_s,
        "k_best_measured_per_s": result.best_measured.k_per_s,
        "theory_curve": {"k_per_s": list(result.curve_k_per_s),
                         "theory_deg": list(result.curve_theory_deg)},
        "points": [{"k_per_s": p.k_per_s, "robots": p.robots,
                    "measured_rms_deg": p.measured_rms_deg, "seed_rms_deg": list(p.seed_rms_deg),
                    "seed_std_deg": p.seed_std_deg, "standard_error_deg": p.standard_error_deg,
                    "theory_deg": p.theory_deg,
                    "noise_deg": p.noise_deg, "drift_deg": p.drift_deg,
                    "current_deg": p.current_deg, "steady_theory_deg": p.steady_theory_deg,
                    "standing_current_a": p.standing_current_a} for p in result.points],
        "wall_time_s": result.wall_time_s,
    }


def format_sweep_table(result: SweepResult) -> str:
    """The sweep as a text table (degrees)."""
    cfg = result.config
    lines = [f"Complementary gain K against RMS heading error (estimate − truth), fusion, "
             f"{cfg.seeds} seed(s) × {cfg.robots_per_k} robot(s) per K, standing "
             f"{cfg.hold_s:g} s (from {cfg.discard_s:g} s), compass deviation off",
             f"{'K /s':>8} {'measured':>9} {'s.e.':>7} {'± seeds':>8} {'theory':>7} "
             f"{'noise':>6} {'drift':>6} {'current':>7} {'DESIGN §4':>9}"]
    for p in result.points:
        lines.append(f"{p.k_per_s:8.3f} {p.measured_rms_deg:8.3f}° {p.standard_error_deg:6.3f}° "
                     f"{p.seed_std_deg:7.3f}° "
                     f"{p.theory_deg:6.3f}° {p.noise_deg:5.3f}° {p.drift_deg:5.3f}° "
                     f"{p.current_deg:6.3f}° {p.steady_theory_deg:8.3f}°")
    best = result.best_measured
    lines.append(f"default K = {result.default_k_per_s:g} /s; noise optimum K* = "
                 f"{result.k_star_per_s:.2f} /s; with gyro bias the steady optimum is "
                 f"{result.k_best_steady_per_s:.2f} /s; best measured K = {best.k_per_s:.3f} /s "
                 f"({best.measured_rms_deg:.3f}°)")
    return "\n".join(lines)


def write_sweep_figure(result: SweepResult, path: Path) -> None:
    """PNG: measured RMS error (± std over seeds) against K on log axes, theory over it,
    default K and K* marked."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    cfg, model = result.config, result.model
    fig = Figure(figsize=(7.5, 4.6))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ks = np.array([p.k_per_s for p in result.points])
    grid = np.array(result.curve_k_per_s)
    mean_time_s = 0.5 * (cfg.discard_s + cfg.hold_s)
    ax.plot(grid, [math.degrees(steady_state_error_rad(float(k), model, mean_time_s))
                   for k in grid], color="tab:gray", ls="--", lw=1.2,
            label="DESIGN §4, steady state: √(N_eff²/2K + Kσm²/2fc + (w_g·b/K)²)")
    ax.plot(grid, [math.degrees(noise_error_rad(float(k), model)) for k in grid],
            color="tab:green", ls=":", lw=1.2, label="noise terms alone")
    ax.plot(result.curve_k_per_s, result.curve_theory_deg, color="tab:blue", lw=1.5,
            label="theory for this run (exact discrete, + motor-current offset)")
    ax.errorbar(ks, [p.measured_rms_deg for p in result.points],
                yerr=[p.seed_std_deg for p in result.points], fmt="o", color="k", ms=5,
                capsize=3, label=f"measured, ± std over {cfg.seeds} seeds")
    ax.axvline(result.default_k_per_s, color="tab:red", lw=1.0,
               label=f"default K = {result.default_k_per_s:g} /s")
    ax.axvline(result.k_star_per_s, color="tab:green", lw=1.0, ls="-.",
               label=f"K* = N_eff√fc/σm = {result.k_star_per_s:.2f} /s")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("complementary filter gain K, 1/s (cut-off K/2π)")
    ax.set_ylabel("RMS heading error (estimate − truth), deg")
    ax.set_title(f"K sweep, fusion: standing {cfg.hold_s:g} s, "
                 f"{cfg.seeds}×{cfg.robots_per_k} robots per K; compass deviation off "
                 "(calibrated)", fontsize=10)
    ax.grid(True, which="both", color="0.9")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def write_sweep_outputs(result: SweepResult, out_dir: Path) -> tuple[Path, Path]:
    """Write ``out_dir``/sweep_k.json and sweep_k.png; returns their paths.

    Both are written beside their targets first and replace the old files together
    (:class:`experiments.outputs.OutputSet`); on an error or an interrupt neither is."""
    from experiments.outputs import OutputSet

    out_dir = Path(out_dir)
    with OutputSet() as outputs:
        stage = outputs.folder(out_dir, "--out", names=("sweep_k.json", "sweep_k.png"))
        (stage / "sweep_k.json").write_text(json.dumps(sweep_document(result), indent=2),
                                            encoding="utf-8")
        write_sweep_figure(result, stage / "sweep_k.png")
    return out_dir / "sweep_k.json", out_dir / "sweep_k.png"
