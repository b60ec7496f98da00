"""Studies: a grid of seeded trials or matches, one tidy table and a summary with 95 % CIs.

A study spec (TOML, ``docs/study.md``) names what runs — ``kind = "rotation"`` (turn in
place, :func:`experiments.rotation.run_rotation_trial`, truth-measured) or ``kind =
"match"`` (:func:`experiments.match.run_match`) — the estimator ``modes``, the number of
``seeds``, and any key of the simulator TOML (``[sim]``, ``smallsize sim config dump``)
or of the controller TOML (``[robot]``, ``smallsize config dump``) with a list of values::

    kind = "rotation"
    modes = ["encoder", "fusion"]
    seeds = 5
    [sim]
    sensors.gyro.scale_factor_error_std = [0.0, 0.005, 0.01]

The grid is the product modes × every key's values × seeds (× ``target_deg`` values of a
rotation study). Every cell's configuration is built and checked through the existing TOML
mappings (:func:`sim2d.toml_mapping.dataclass_from_table` and
:func:`sim2d.config.check_sim_config`; :func:`robot_ctrl.config_file.config_from_toml`)
before anything runs, so a bad key or value is one line naming it. A match plays with
the cell's simulator configuration (robots as built, sensors, ball) and controller
configuration (``MatchConfig.sim`` and ``MatchConfig.controller``); the lab camera's keys
do not change a match (its camera world model watches the division's field).

Task k of a study is a pure function of its cell and seed; the tasks run on any
:class:`experiments.execution.Backend` and come back in grid order, so the table is the
same whatever the backend and the number of workers. The cells' labs go to Ray's object
store once; a task carries its cell index, mode, seed and target.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import statistics
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from experiments.execution import LOCAL, Backend, ProgressBar, run_tasks
from experiments.lab import DEFAULT_LAB, Lab
from robot_ctrl.config_file import config_from_toml, config_to_toml
from robot_ctrl.estimators import MODES
from sim2d.config import SimConfig, check_sim_config
from sim2d.toml_mapping import dataclass_from_table

KINDS: tuple[str, ...] = ("rotation", "match")
MAX_TASKS = 10_000
"""A study of more tasks is refused (split it)."""
MAX_STUDY_SEEDS = 1000
_TOP_KEYS = ("kind", "modes", "seeds", "seed", "target_deg", "duration_s", "division",
             "opponent", "sim", "robot", "title")
ROTATION_METRICS: tuple[str, ...] = ("truth_error_deg", "abs_truth_error_deg",
                                     "estimate_error_deg", "abs_estimate_error_deg",
                                     "settle_time_s")
"""Results of a rotation task (heading errors, degrees; settling time, s)."""
MATCH_METRICS: tuple[str, ...] = tuple(
    f"{team}_{m}" for team in ("blue", "yellow")
    for m in ("goals", "shots", "shots_on_target", "shot_accuracy", "shot_direction_error_deg"))
"""Results of a match task, per side (the studied mode plays blue)."""
OUTPUT_NAMES: tuple[str, ...] = ("study.csv", "summary.json", "summary.md")


class StudyError(ValueError):
    """A spec that cannot run; the message is one line naming the key."""


@dataclass(frozen=True)
class GridKey:
    """One varied configuration key.

    Attributes:
        file: "sim" (simulator TOML) or "robot" (controller TOML).
        key: the dotted key path in that file (``sensors.gyro.scale_factor_error_std``).
        values: the values it takes, in the spec's order.
    """

    file: str
    key: str
    values: tuple[Any, ...]

    @property
    def column(self) -> str:
        """Its column in the table: ``sim.sensors.gyro.scale_factor_error_std``."""
        return f"{self.file}.{self.key}"


@dataclass(frozen=True)
class StudySpec:
    """A study, read from TOML (:func:`load_spec`).

    Attributes:
        kind: "rotation" or "match".
        modes: estimator modes (a match: blue's; yellow plays ``opponent``).
        seeds: seeds per cell: ``seed … seed + seeds − 1``.
        seed: the first seed (≥ 0).
        target_deg: turns of a rotation study, degrees counter-clockwise.
        duration_s: length of a match, s.
        division: "B" or "A" (a match).
        opponent: yellow's mode (a match).
        keys: the varied configuration keys.
        title: a name for the report.
    """

    kind: str
    modes: tuple[str, ...]
    seeds: int
    seed: int = 1
    target_deg: tuple[float, ...] = (360.0,)
    duration_s: float = 60.0
    division: str = "B"
    opponent: str = "fusion"
    keys: tuple[GridKey, ...] = ()
    title: str = "study"

    @property
    def cells(self) -> list[tuple[Any, ...]]:
        """Every combination of the keys' values, in grid order."""
        return list(itertools.product(*(k.values for k in self.keys)))

    @property
    def metrics(self) -> tuple[str, ...]:
        """The result columns."""
        return ROTATION_METRICS if self.kind == "rotation" else MATCH_METRICS


@dataclass(frozen=True)
class StudyTask:
    """One task: a cell (index into the labs), a mode, a seed, a target.

    Attributes:
        cell: index of the cell's configuration values (and lab).
        mode: the estimator mode.
        seed: the trial's or match's seed.
        target_deg: the turn of a rotation task, degrees (0 for a match).
    """

    cell: int
    mode: str
    seed: int
    target_deg: float = 0.0


@dataclass(frozen=True)
class StudyRun:
    """Everything a study needs in a task: its kind and every cell's lab (shared)."""

    spec: StudySpec
    labs: tuple[Lab, ...]


@dataclass(frozen=True)
class StudyResult:
    """A finished study: the tasks in grid order and each one's results."""

    spec: StudySpec
    tasks: tuple[StudyTask, ...]
    rows: tuple[dict[str, float], ...]
    wall_time_s: float


# ------------------------------------------------------------------ reading


def _flatten(table: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for key, value in table.items():
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            out.extend(_flatten(value, path))
        else:
            out.append((path, value))
    return out


def _nest(path: str, value: Any) -> dict[str, Any]:
    table: dict[str, Any] = {}
    node = table
    parts = path.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value
    return table


def _merge(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    out = dict(a)
    for key, value in b.items():
        out[key] = _merge(out[key], value) if isinstance(value, dict) and \
            isinstance(out.get(key), dict) else value
    return out


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    return json.dumps(value)


def apply_sim(base: SimConfig, values: Sequence[tuple[str, Any]]) -> SimConfig:
    """``base`` with the simulator keys set (through the simulator's TOML mapping and its
    limits); ValueError names the key."""
    table: dict[str, Any] = {}
    for key, value in values:
        table = _merge(table, _nest(key, value))
    cfg = dataclass_from_table(SimConfig, table, base=base)
    check_sim_config(cfg)
    return cfg


def apply_robot(base_toml: str, values: Sequence[tuple[str, Any]]):  # -> ControllerConfig
    """The controller configuration of ``base_toml`` with the keys set (``section.key``,
    through :func:`robot_ctrl.config_file.config_from_toml`); ValueError names the key."""
    data = tomllib.loads(base_toml)
    for key, value in values:
        section, sep, name = key.partition(".")
        if not sep or "." in name:
            raise ValueError(f"{key}: expected SECTION.KEY (robot, estimator or gains)")
        data.setdefault(section, {})[name] = value
    text = "\n".join(f"[{section}]\n" + "".join(f"{k} = {_toml_value(v)}\n"
                                                  for k, v in table.items())
                     for section, table in data.items())
    return config_from_toml(text)


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise StudyError(message)


def _int(data: dict[str, Any], key: str, default: int, low: int, high: int) -> int:
    value = data.get(key, default)
    _require(isinstance(value, int) and not isinstance(value, bool) and low <= value <= high,
             f"{key}: must be an integer in [{low}, {high}], got {value!r}")
    return value


def _grid(data: dict[str, Any], file: str) -> list[GridKey]:
    table = data.get(file, {})
    _require(isinstance(table, dict), f"[{file}]: must be a table of KEY = [values]")
    keys = []
    for path, values in _flatten(table):
        _require(isinstance(values, list) and len(values) >= 1,
                 f"{file}.{path}: must be a list of values, got {values!r}")
        keys.append(GridKey(file, path, tuple(values)))
    return keys


def spec_from_toml(text: str) -> StudySpec:
    """A study spec from TOML text; StudyError (one line, naming the key) if it is bad.
    Every cell's configuration is checked here (:func:`build_labs`)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"not valid TOML: {exc}") from None
    unknown = sorted(set(data) - set(_TOP_KEYS))
    _require(not unknown, f"{', '.join(unknown)}: unknown key(s) (known: "
                          f"{', '.join(_TOP_KEYS)})")
    kind = data.get("kind", "rotation")
    _require(kind in KINDS, f"kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    modes = data.get("modes", ["fusion"])
    _require(isinstance(modes, list) and modes and all(m in MODES for m in modes),
             f"modes: must be a list of {', '.join(MODES)}, got {modes!r}")
    targets = data.get("target_deg", [360.0])
    targets = targets if isinstance(targets, list) else [targets]
    _require(all(isinstance(t, (int, float)) and not isinstance(t, bool)
                 and math.isfinite(t) and 0 < abs(t) <= 3600 for t in targets) and targets,
             f"target_deg: must be turns within ±3600 degrees, not 0, got {targets!r}")
    duration = data.get("duration_s", 60.0)
    _require(isinstance(duration, (int, float)) and not isinstance(duration, bool)
             and 1.0 <= duration <= 86400.0,
             f"duration_s: must be a number of seconds in [1, 86400], got {duration!r}")
    keys = _grid(data, "sim") + _grid(data, "robot")
    camera = [k.column for k in keys if k.file == "sim" and k.key.startswith("camera.")]
    _require(kind == "rotation" or not camera,
             f"{camera[0] if camera else ''}: a match does not use the lab camera (its "
             "camera world model watches the division's field); use kind = \"rotation\"")
    spec = StudySpec(
        kind=kind, modes=tuple(modes), seeds=_int(data, "seeds", 3, 1, MAX_STUDY_SEEDS),
        seed=_int(data, "seed", 1, 0, 2 ** 62), target_deg=tuple(float(t) for t in targets),
        duration_s=float(duration), division=str(data.get("division", "B")),
        opponent=str(data.get("opponent", "fusion")), keys=tuple(keys),
        title=str(data.get("title", "study")))
    _require(spec.division in ("A", "B"), f"division: must be A or B, got {spec.division!r}")
    _require(spec.opponent in MODES, f"opponent: must be one of {', '.join(MODES)}, "
                                     f"got {spec.opponent!r}")
    n = len(tasks(spec))
    _require(n <= MAX_TASKS, f"the grid has {n} tasks; at most {MAX_TASKS} (split it)")
    build_labs(spec)
    return spec


def load_spec(path: str | Path) -> StudySpec:
    """Read a study spec file (:func:`spec_from_toml`); StudyError names the file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise StudyError(f"{p}: {exc.strerror or exc}") from None
    try:
        return spec_from_toml(text)
    except StudyError as exc:
        raise StudyError(f"{p}: {exc}") from None


def build_labs(spec: StudySpec, base: Lab = DEFAULT_LAB) -> tuple[Lab, ...]:
    """The lab of every cell (grid order), each checked by the TOML mappings; StudyError
    names the key and value that fail."""
    robot_toml = config_to_toml(base.robot)
    labs = []
    for cell in spec.cells:
        sim_values = [(k.key, v) for k, v in zip(spec.keys, cell, strict=True)
                      if k.file == "sim"]
        robot_values = [(k.key, v) for k, v in zip(spec.keys, cell, strict=True)
                        if k.file == "robot"]
        try:
            sim = apply_sim(base.sim, sim_values) if sim_values else base.sim
        except ValueError as exc:
            raise StudyError(f"[sim] {' '.join(str(exc).split())}") from None
        try:
            robot = apply_robot(robot_toml, robot_values) if robot_values else base.robot
        except (ValueError, tomllib.TOMLDecodeError) as exc:
            raise StudyError(f"[robot] {' '.join(str(exc).split())}") from None
        labs.append(replace(base, sim=sim, robot=robot))
    return tuple(labs)


def tasks(spec: StudySpec) -> list[StudyTask]:
    """Every task in grid order: cell, then mode, then target, then seed."""
    targets = spec.target_deg if spec.kind == "rotation" else (0.0,)
    return [StudyTask(c, m, spec.seed + s, t) for c in range(len(spec.cells))
            for m in spec.modes for t in targets for s in range(spec.seeds)]


# ------------------------------------------------------------------ running


def run_task(run: StudyRun, task: StudyTask) -> dict[str, float]:
    """One task's results (a pure function of the cell's lab, the mode and the seed)."""
    if run.spec.kind == "rotation":
        from experiments.rotation import run_rotation_trial

        trial = run_rotation_trial(task.target_deg, task.mode, task.seed, lab=run.labs[task.cell])
        return {"truth_error_deg": trial.truth_error_deg,
                "abs_truth_error_deg": abs(trial.truth_error_deg),
                "estimate_error_deg": trial.estimate_error_deg,
                "abs_estimate_error_deg": abs(trial.estimate_error_deg),
                "settle_time_s": trial.settle_time_s}
    from experiments.match import MatchConfig, run_match

    spec = run.spec
    lab = run.labs[task.cell]
    result = run_match(MatchConfig(division=spec.division, duration_s=spec.duration_s,
                                   blue_mode=task.mode, yellow_mode=spec.opponent,
                                   seed=task.seed, sim=lab.sim, controller=lab.robot))
    row: dict[str, float] = {}
    for team in ("blue", "yellow"):
        s = result.stats(team)
        row[f"{team}_goals"] = float(s.goals)
        row[f"{team}_shots"] = float(s.shots)
        row[f"{team}_shots_on_target"] = float(s.shots_on_target)
        row[f"{team}_shot_accuracy"] = s.shots_on_target / s.shots if s.shots else math.nan
        row[f"{team}_shot_direction_error_deg"] = float(s.shot_direction_error_deg)
    return row


def describe(spec: StudySpec) -> Callable[[StudyTask], str]:
    """A task's spec and seed, for a failure report."""
    cells = spec.cells

    def text(task: StudyTask) -> str:
        values = ", ".join(f"{k.column}={v!r}" for k, v in zip(spec.keys, cells[task.cell],
                                                               strict=True))
        what = f"{spec.kind} {task.mode}" + (f" {task.target_deg:g}°"
                                             if spec.kind == "rotation" else "")
        return f"{what} seed {task.seed}" + (f", {values}" if values else "")

    return text


def run_study(spec: StudySpec, backend: Backend = LOCAL, base: Lab = DEFAULT_LAB,
              bar: ProgressBar | None = None) -> StudyResult:
    """Run every task of ``spec`` on ``backend``, in grid order (the labs shared once).
    Raises :class:`experiments.execution.TaskError` naming the tasks that raised."""
    import time

    t0 = time.perf_counter()
    todo = tasks(spec)
    run = StudyRun(spec, build_labs(spec, base))
    rows = run_tasks(run_task, todo, backend, shared=run, use_shared=True,
                     describe=describe(spec), bar=bar)
    return StudyResult(spec, tuple(todo), tuple(rows), time.perf_counter() - t0)


# ------------------------------------------------------------------ reports


def _cell_columns(spec: StudySpec) -> list[str]:
    targets = ["target_deg"] if spec.kind == "rotation" else []
    return ["mode", *targets, *(k.column for k in spec.keys)]


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return "" if not math.isfinite(value) else repr(round(value, 9))
    return str(value)


def table_csv(result: StudyResult) -> str:
    """The tidy table: one row per task, the grid values, the seed and the results."""
    spec = result.spec
    cells = spec.cells
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow([*_cell_columns(spec), "seed", *spec.metrics])
    for task, row in zip(result.tasks, result.rows, strict=True):
        targets = [task.target_deg] if spec.kind == "rotation" else []
        w.writerow([task.mode, *(_fmt(t) for t in targets),
                    *(_fmt(v) for v in cells[task.cell]), task.seed,
                    *(_fmt(row[m]) for m in spec.metrics)])
    return out.getvalue()


@dataclass(frozen=True)
class Estimate:
    """Mean and 95 % confidence interval of one metric in one cell.

    Attributes:
        n: finite values.
        mean: their mean (NaN without values).
        ci95_low, ci95_high: mean ∓ t(0.975, n−1) · s / √n (NaN when n < 2).
    """

    n: int
    mean: float
    ci95_low: float
    ci95_high: float


def estimate(values: Sequence[float]) -> Estimate:
    """Student-t 95 % confidence interval of the mean of the finite ``values``."""
    from scipy.stats import t as student_t

    finite = [v for v in values if math.isfinite(v)]
    n = len(finite)
    if n == 0:
        return Estimate(0, math.nan, math.nan, math.nan)
    mean = statistics.fmean(finite)
    if n < 2:
        return Estimate(1, mean, math.nan, math.nan)
    half = float(student_t.ppf(0.975, n - 1)) * statistics.stdev(finite) / math.sqrt(n)
    return Estimate(n, mean, mean - half, mean + half)


def _num(value: float) -> float | None:
    return round(value, 9) if math.isfinite(value) else None


def summary_document(result: StudyResult) -> dict[str, Any]:
    """summary.json: per cell (mode, target, config values) every metric's n, mean and
    95 % CI over the seeds."""
    spec = result.spec
    cells = spec.cells
    groups: dict[tuple[Any, ...], list[dict[str, float]]] = {}
    for task, row in zip(result.tasks, result.rows, strict=True):
        targets = (task.target_deg,) if spec.kind == "rotation" else ()
        groups.setdefault((task.mode, *targets, *cells[task.cell]), []).append(row)
    columns = _cell_columns(spec)
    out_cells = []
    for key, rows in groups.items():
        metrics = {}
        for m in spec.metrics:
            e = estimate([r[m] for r in rows])
            metrics[m] = {"n": e.n, "mean": _num(e.mean), "ci95_low": _num(e.ci95_low),
                          "ci95_high": _num(e.ci95_high)}
        out_cells.append({"cell": dict(zip(columns, key, strict=True)), "seeds": len(rows),
                          "metrics": metrics})
    return {"title": spec.title, "kind": spec.kind, "tasks": len(result.tasks),
            "seeds": spec.seeds, "first_seed": spec.seed,
            "grid": {k.column: list(k.values) for k in spec.keys},
            "cells": out_cells, "wall_time_s": round(result.wall_time_s, 3)}


def summary_markdown(doc: dict[str, Any], metrics: Sequence[str]) -> str:
    """summary.md: one table row per cell, ``mean [low, high]`` per metric."""
    def cell(m: dict[str, Any]) -> str:
        if m["mean"] is None:
            return "–"
        if m["ci95_low"] is None:
            return f"{m['mean']:.3g}"
        return f"{m['mean']:.3g} [{m['ci95_low']:.3g}, {m['ci95_high']:.3g}]"

    columns = list(doc["cells"][0]["cell"]) if doc["cells"] else []
    lines = [f"# {doc['title']}", "",
             f"{doc['kind']} study, {doc['tasks']} task(s), {doc['seeds']} seed(s) per cell "
             f"from seed {doc['first_seed']}; mean [95 % CI] over the seeds.", "",
             "| " + " | ".join([*columns, *metrics]) + " |",
             "|" + "---|" * (len(columns) + len(metrics))]
    for c in doc["cells"]:
        lines.append("| " + " | ".join([*(str(v) for v in c["cell"].values()),
                                        *(cell(c["metrics"][m]) for m in metrics)]) + " |")
    return "\n".join(lines) + "\n"


def write_outputs(result: StudyResult, folder: Path) -> dict[str, Any]:
    """study.csv, summary.json and summary.md in ``folder`` (a staging folder of an
    :class:`experiments.outputs.OutputSet`); returns the summary document."""
    doc = summary_document(result)
    (folder / "study.csv").write_text(table_csv(result), encoding="utf-8")
    (folder / "summary.json").write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n",
                                         encoding="utf-8")
    (folder / "summary.md").write_text(summary_markdown(doc, result.spec.metrics),
                                       encoding="utf-8")
    return doc


__all__ = [
    "KINDS",
    "MATCH_METRICS",
    "MAX_TASKS",
    "OUTPUT_NAMES",
    "ROTATION_METRICS",
    "Estimate",
    "GridKey",
    "StudyError",
    "StudyResult",
    "StudyRun",
    "StudySpec",
    "StudyTask",
    "apply_robot",
    "apply_sim",
    "build_labs",
    "describe",
    "estimate",
    "load_spec",
    "run_study",
    "run_task",
    "spec_from_toml",
    "summary_document",
    "summary_markdown",
    "table_csv",
    "tasks",
    "write_outputs",
]
