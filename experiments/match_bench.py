"""``smallsize bench match``: how fast a simulated 6 v 6 match runs, and where the time goes;
and the cost of one team AI step inside such a game.

The match includes everything a real one has: 12 robots' physics, sensors and
onboard controllers at 840/140 Hz, the fast world model, the referee and both
team AIs at 60 Hz (no video, no log). The real-time factor is simulated
seconds per second; :func:`bench_match` uses the wall clock (what a user
waits), :func:`measure_match` also reports process CPU time, which other
load on a shared machine does not inflate.

Team AI budget (:func:`bench_team_step`): the simulator alone runs a 6 v 6
match's world at several times a match's real-time factor
(:func:`measure_simulator_alone`, the same-run reference of :func:`bench_match_series`),
and a match should run at ≥ 20×, so both teams' AI plus the world model have well
under 1 ms per 60 Hz frame. The game is real (Division B, fusion robots,
:class:`~experiments.worlds.FastWorldModel`, FORCE_START, both teams
playing), so the states the AI sees are the ones of a match; only the
``Team.step`` calls are timed.
"""

from __future__ import annotations

import cProfile
import io
import pstats
import statistics
import time
from dataclasses import dataclass

import numpy as np

from experiments.formation import kickoff_formation
from experiments.match import MatchConfig, run_match
from experiments.worlds import FastWorldModel, team_nav_config
from sim2d import World
from sim2d.clock import CAMERA_PERIOD_TICKS
from strategy.team import Team
from strategy.types import Command, RefereeState, Stage
from vision.field import TEAMS, Field


@dataclass(frozen=True)
class MatchTiming:
    """One timed match: simulated, wall-clock and CPU seconds."""

    sim_s: float
    wall_s: float
    cpu_s: float

    @property
    def rtf_wall(self) -> float:
        """Simulated seconds per wall second."""
        return self.sim_s / self.wall_s

    @property
    def rtf_cpu(self) -> float:
        """Simulated seconds per CPU second of this process."""
        return self.sim_s / self.cpu_s


def measure_match(duration_s: float = 20.0, seed: int = 1, division: str = "B",
                  blue_mode: str = "fusion", yellow_mode: str = "fusion",
                  controller: str = "firmware") -> MatchTiming:
    """Play one short match (two halves of ``duration_s / 2``) and time it;
    ``controller`` is what the robots' controllers run on ("firmware" or "python")."""
    cfg = MatchConfig(division=division, duration_s=duration_s, blue_mode=blue_mode,
                      yellow_mode=yellow_mode, seed=seed, controller_runs_on=controller)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    result = run_match(cfg)
    return MatchTiming(result.sim_time_s, time.perf_counter() - wall0,
                       time.process_time() - cpu0)


def measure_simulator_alone(duration_s: float = 20.0, seed: int = 1, division: str = "B",
                            controller: str = "firmware") -> MatchTiming:
    """The match's simulator without the game (the same-run reference of a match): the
    division's field, both full teams in kick-off formation running their controllers
    (fusion, holding their start poses), the ball, no logging, for ``duration_s``."""
    field_ = MatchConfig(division=division).field()
    world = World(field_, seed=seed, log=False)
    for team in TEAMS:
        for rid, (x, y, th) in enumerate(kickoff_formation(field_, team,
                                                           field_.team_count_max)):
            world.add_robot(team, rid, x, y, th, controller=controller)
    world.add_ball(0.0, 0.0)
    world.run_for(0.2)  # warm up
    cpu0, wall0 = time.process_time(), time.perf_counter()
    world.run_for(duration_s)
    return MatchTiming(duration_s, time.perf_counter() - wall0, time.process_time() - cpu0)


@dataclass(frozen=True)
class MatchPoint:
    """One match size: medians of the match's and of its simulator alone's real-time
    factors (wall clock), interleaved in the same run."""

    division: str
    robots_per_team: int
    rtf_wall: float
    rtf_cpu: float
    simulator_alone_rtf: float

    @property
    def ratio(self) -> float:
        """The match's real-time factor over its simulator's alone."""
        return self.rtf_wall / self.simulator_alone_rtf


def bench_match_series(duration_s: float = 20.0, repeats: int = 3, seed: int = 1,
                       controller: str = "firmware",
                       divisions: tuple[str, ...] = ("B", "A")) -> tuple[MatchPoint, ...]:
    """6 v 6 (Division B) and 11 v 11 (Division A) matches of ``duration_s``, each
    beside its simulator alone (:func:`measure_simulator_alone`), ``repeats`` times
    interleaved (seeds ``seed, seed+1, ...``); medians."""
    if repeats < 1:
        raise ValueError(f"repeats: must be >= 1, got {repeats!r}")
    warm_up()
    points = []
    for division in divisions:
        matches, alone = [], []
        for k in range(repeats):
            matches.append(measure_match(duration_s, seed + k, division,
                                         controller=controller))
            alone.append(measure_simulator_alone(duration_s, seed + k, division,
                                                 controller).rtf_wall)
        points.append(MatchPoint(division, MatchConfig(division=division).team_size,
                                 statistics.median(t.rtf_wall for t in matches),
                                 statistics.median(t.rtf_cpu for t in matches),
                                 statistics.median(alone)))
    return tuple(points)


def warm_up() -> None:
    """Play a 1 s match so imports and compiled kernels are loaded before timing."""
    run_match(MatchConfig(duration_s=1.0, seed=0))


def bench_match(duration_s: float = 20.0, repeats: int = 3, seed: int = 1) -> float:
    """Real-time factor of a 6 v 6 Division B match: the median over ``repeats``
    short matches (seeds ``seed, seed+1, ...``) of simulated s per wall s."""
    if repeats < 1:
        raise ValueError(f"repeats: must be >= 1, got {repeats!r}")
    warm_up()
    return statistics.median(measure_match(duration_s, seed + k).rtf_wall
                             for k in range(repeats))


_GROUPS = (("robot_ctrl", "/robot_ctrl/"), ("sim2d", "/sim2d/"),
           ("experiments.worlds", "/experiments/worlds.py"),
           ("strategy.referee", "/strategy/referee"),
           ("experiments (match, stats, replay)", "/experiments/"),
           ("strategy (team, skills, roles, plays)", "/strategy/"),
           ("pymunk (Python side)", "/pymunk/"), ("numpy", "/numpy/"),
           ("vision", "/vision/"))


def profile_match(duration_s: float = 20.0, seed: int = 1, top: int = 25,
                  controller: str = "firmware") -> str:
    """cProfile a short match: self time grouped by package, then the top functions."""
    cfg = MatchConfig(duration_s=duration_s, seed=seed, controller_runs_on=controller)
    warm_up()
    profiler = cProfile.Profile()
    profiler.enable()
    result = run_match(cfg)
    profiler.disable()
    stats = pstats.Stats(profiler)
    groups: dict[str, float] = {}
    total = 0.0
    for (filename, _, name), (_, _, tottime, _, _) in stats.stats.items():  # type: ignore[attr-defined]
        total += tottime
        label = "other (builtins, C calls)"
        for group, needle in _GROUPS:
            if needle in filename:
                label = group
                break
        if filename == "~" and "pymunk" in name:
            label = "pymunk (C)"
        groups[label] = groups.get(label, 0.0) + tottime
    out = io.StringIO()
    out.write(f"profile of a {result.sim_time_s:.1f} s match (6 v 6, fast vision): "
              f"{total:.2f} s of self time under cProfile\n")
    for label, t in sorted(groups.items(), key=lambda kv: -kv[1]):
        out.write(f"  {label:40s} {t:7.2f} s  {100.0 * t / total:5.1f} %\n")
    out.write("\n")
    stats.stream = out  # type: ignore[attr-defined]
    stats.sort_stats("tottime").print_stats(top)
    return out.getvalue()


# ------------------------------------------------------------ team AI step


def bench_team_step(seconds: float = 10.0, seed: int = 0) -> float:
    """Mean µs per ``Team.step`` (one team of 6) over ``seconds`` of a 6 v 6 game.

    Also measures :class:`FastWorldModel.observe` (12 robots + ball): see
    :func:`bench_all`.
    """
    return bench_all(seconds, seed)["team_step_us"]


def bench_all(seconds: float = 10.0, seed: int = 0) -> dict[str, float]:
    """µs per ``Team.step`` (mean, median, 95th percentile), per world-model frame, and
    the game's real-time factor (simulated s per CPU s) with everything running — all
    in CPU time of the calling thread, so a busy machine does not inflate them."""
    field = Field.division_b()
    world = World(field, seed=seed, log=False)
    for team in TEAMS:
        for rid, (x, y, th) in enumerate(kickoff_formation(field, team, 6)):
            world.add_robot(team, rid, x, y, th)
    world.add_ball(0.0, 0.0)
    ss = np.random.SeedSequence(seed)
    s_wm, s_blue, s_yellow = ss.spawn(3)
    wm = FastWorldModel(field, np.random.default_rng(s_wm))
    nav = team_nav_config(wm.latency_s)
    teams = {"blue": Team("blue", field, tuple(range(6)), rng=np.random.default_rng(s_blue),
                          nav_config=nav),
             "yellow": Team("yellow", field, tuple(range(6)),
                            rng=np.random.default_rng(s_yellow), nav_config=nav)}
    team_us: list[float] = []
    wm_us: list[float] = []

    def frame(w: World) -> None:
        t0 = time.thread_time()
        state = wm.observe(w)
        wm_us.append(1e6 * (time.thread_time() - t0))
        ref = RefereeState(w.time_s, Stage.NORMAL_FIRST_HALF, Command.FORCE_START, 1,
                           ball_in_play=True)
        for name, team in teams.items():
            t0 = time.thread_time()
            actions = team.step(state, ref)
            team_us.append(1e6 * (time.thread_time() - t0))
            for rid, a in actions.items():
                w.command(name, rid, a.command)
                w.kick(name, rid, a.kick_speed_mps)
                w.dribble(name, rid, a.dribble)

    world.add_periodic(CAMERA_PERIOD_TICKS, frame)
    world.run_for(0.5)  # warm up (compiled kernels, first plans)
    team_us.clear()
    wm_us.clear()
    t0 = time.thread_time()
    world.run_for(seconds)
    wall = time.thread_time() - t0
    return {"team_step_us": statistics.fmean(team_us),
            "team_step_median_us": statistics.median(team_us),
            "team_step_p95_us": sorted(team_us)[int(0.95 * len(team_us))],
            "world_model_us": statistics.fmean(wm_us),
            "real_time_factor": seconds / wall}


__all__ = [
    "MatchPoint",
    "MatchTiming",
    "bench_all",
    "bench_match",
    "bench_match_series",
    "bench_team_step",
    "measure_match",
    "measure_simulator_alone",
    "profile_match",
    "warm_up",
]
