"""Tournaments: seeded simulated matches between two estimator modes, and each side's record.

:func:`run_tournament` plays seeds ``seed, seed+1, ...`` (:func:`experiments.match.run_match`)
on an execution backend (:mod:`experiments.execution`: worker processes or a Ray
cluster) and reports in seed order, so the result depends on neither the backend nor
``jobs``.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from dataclasses import dataclass

from experiments.execution import Backend, run_tasks
from experiments.match import MatchConfig, MatchResult, json_float, run_match
from vision.field import TEAMS


@dataclass(frozen=True)
class TournamentConfig:
    """A series of matches between two estimator modes.

    Attributes:
        matches: number of matches (≥ 1); match k uses seed ``seed + k``.
        blue_mode, yellow_mode: estimator of each side (no change of sides).
        duration_s: length of each match, s.
        seed: seed of the first match.
        jobs: worker processes (≥ 1); results do not depend on it.
        division, vision: as in :class:`MatchConfig`.
    """

    matches: int = 4
    blue_mode: str = "fusion"
    yellow_mode: str = "fusion"
    duration_s: float = 600.0
    seed: int = 1
    jobs: int = 1
    division: str = "B"
    vision: str = "fast"

    def __post_init__(self) -> None:
        if isinstance(self.matches, bool) or not isinstance(self.matches, int) \
                or self.matches < 1:
            raise ValueError(f"matches: must be an integer >= 1, got {self.matches!r}")
        if isinstance(self.jobs, bool) or not isinstance(self.jobs, int) or self.jobs < 1:
            raise ValueError(f"jobs: must be an integer >= 1, got {self.jobs!r}")
        self.match_config(0)  # validates the rest

    def match_config(self, k: int) -> MatchConfig:
        """The configuration of match ``k`` (seed ``seed + k``)."""
        return MatchConfig(division=self.division, duration_s=self.duration_s,
                           blue_mode=self.blue_mode, yellow_mode=self.yellow_mode,
                           seed=self.seed + k, vision=self.vision)


@dataclass(frozen=True)
class SideSummary:
    """One side's record over a tournament.

    Attributes:
        team, mode: the side and its estimator.
        wins, draws, losses: match results.
        goals_for, goals_against: goals over all matches.
        shots, shots_on_target: over all matches.
        shot_direction_error_deg: mean |error| over every shot of every match, degrees.
        possession: mean possession over the matches.
        fouls: fouls over all matches.
    """

    team: str
    mode: str
    wins: int
    draws: int
    losses: int
    goals_for: int
    goals_against: int
    shots: int
    shots_on_target: int
    shot_direction_error_deg: float
    possession: float
    fouls: int

    @property
    def shot_accuracy(self) -> float:
        """Shots on target / shots (NaN without shots)."""
        return self.shots_on_target / self.shots if self.shots else math.nan

    def to_json(self) -> dict[str, object]:
        """JSON object of the summary."""
        return {"mode": self.mode, "wins": self.wins, "draws": self.draws,
                "losses": self.losses, "goals_for": self.goals_for,
                "goals_against": self.goals_against, "shots": self.shots,
                "shots_on_target": self.shots_on_target,
                "shot_accuracy": json_float(self.shot_accuracy, 6),
                "shot_direction_error_deg": json_float(self.shot_direction_error_deg, 6),
                "possession": round(self.possession, 6), "fouls": self.fouls}


def summarise_side(results: list[MatchResult] | tuple[MatchResult, ...],
                   team: str) -> SideSummary:
    """The record of ``team`` over ``results``."""
    me = 0 if team == "blue" else 1
    wins = sum(1 for r in results if r.score[me] > r.score[1 - me])
    draws = sum(1 for r in results if r.score[me] == r.score[1 - me])
    stats = [r.stats(team) for r in results]
    errors = [abs(e) for s in stats for e in s.shot_direction_errors_deg if math.isfinite(e)]
    return SideSummary(
        team=team,
        mode=results[0].config.mode(team) if results else "",
        wins=wins, draws=draws, losses=len(results) - wins - draws,
        goals_for=sum(r.score[me] for r in results),
        goals_against=sum(r.score[1 - me] for r in results),
        shots=sum(s.shots for s in stats),
        shots_on_target=sum(s.shots_on_target for s in stats),
        shot_direction_error_deg=statistics.fmean(errors) if errors else math.nan,
        possession=statistics.fmean(s.possession for s in stats) if stats else 0.0,
        fouls=sum(s.fouls for s in stats),
    )


@dataclass(frozen=True)
class TournamentResult:
    """Every match of a tournament, in seed order, and each side's record."""

    config: TournamentConfig
    matches: tuple[MatchResult, ...]
    wall_time_s: float

    def side(self, team: str) -> SideSummary:
        """The record of ``team`` ("blue" or "yellow")."""
        return summarise_side(self.matches, team)

    def to_json(self) -> dict[str, object]:
        """The tournament document: per-side summaries and each match's score and stats."""
        c = self.config
        return {
            "config": {"matches": c.matches, "blue_mode": c.blue_mode,
                       "yellow_mode": c.yellow_mode, "duration_s": c.duration_s,
                       "seed": c.seed, "division": c.division, "vision": c.vision},
            "summary": {t: self.side(t).to_json() for t in TEAMS},
            "matches": [{"seed": r.config.seed, **{k: v for k, v in r.to_json().items()
                                                    if k != "events"}}
                        for r in self.matches],
            "wall_time_s": round(self.wall_time_s, 3),
        }


def _play(cfg: MatchConfig) -> MatchResult:
    """Worker-process entry point."""
    return run_match(cfg)


def describe_match(cfg: MatchConfig) -> str:
    """A match task's spec and seed, for a failure report."""
    return (f"match seed {cfg.seed}: blue {cfg.blue_mode} v yellow {cfg.yellow_mode}, "
            f"division {cfg.division}, {cfg.duration_s:g} s")


def run_tournament(cfg: TournamentConfig, progress: bool = False,
                   backend: Backend | None = None) -> TournamentResult:
    """Play ``cfg.matches`` matches (seeds ``seed + k``) on ``backend`` (default: ``cfg.jobs``
    local processes). Raises :class:`experiments.execution.TaskError` naming the matches
    that raised, once the others have finished."""
    backend = backend if backend is not None else Backend("local", cfg.jobs)
    configs = [cfg.match_config(k) for k in range(cfg.matches)]
    t0 = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(configs), desc="matches", unit="match", file=sys.stderr)
    try:
        # Local: min(jobs, matches) workers that ignore Ctrl-C; an interrupt stops them.
        results = run_tasks(_play, configs, backend, describe=describe_match, bar=bar)
    finally:
        if bar is not None:
            bar.close()
    return TournamentResult(cfg, tuple(results), time.perf_counter() - t0)


__all__ = [
    "SideSummary",
    "TournamentConfig",
    "TournamentResult",
    "describe_match",
    "run_tournament",
    "summarise_side",
]
