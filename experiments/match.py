"""Simulated matches: two team AIs, an automatic referee and a world model on a sim2d field.

:func:`run_match` builds a :class:`sim2d.World` (Division B or A), puts each
team's robots at kickoff positions in their own half (blue defends −x) with
the estimator ``mode`` of that team — every robot runs ``robot_ctrl``'s
``HeadingController``, so its heading, and with it where its kicks go, is the
onboard estimator's — and the ball on the centre mark. One callback of the
world's clock drives the match; every camera frame (14 ticks, 60 Hz):

1. the world model observes the world (truth + noise + latency, or rendered
   frames through vision);
2. the referee updates on that observation;
3. new simulator events (kicks, ball contacts) and referee events feed the
   statistics (:mod:`experiments.match_stats`, measured on the simulator's truth);
4. the frame is logged / drawn (:mod:`experiments.replay`);
5. ball placement: while the referee says STOP with a ``ball_placement_xy``
   and the ball is not there, the runner puts it there
   (:class:`experiments.placement.BallPlacer`: at rest; if a robot stands on
   the spot it waits, then nudges the ball next to it — a documented
   deviation; the referee's placement tolerance decides whether that is
   accepted);
6. HALT: every robot is commanded to stand (zero velocity, holding the
   heading its own estimator believes), kickers and dribblers off; the team
   AIs are not asked. Otherwise each team's ``step`` answers and its actions
   go to the robots (``World.command`` / ``kick`` / ``dribble``); a robot left
   out keeps its last action.

The match ends at the referee's POST_GAME. Everything is seeded from
``MatchConfig.seed`` (the world with it directly; world model and teams from
their own ``SeedSequence`` children); the wall clock is read only to report
``wall_time_s``, so one config always gives the same match.

The team AIs are configured with the simulated robot and the simulator's
strategy period (:func:`experiments.worlds.team_nav_config`), as a team
configures its own robot. Start poses: :mod:`experiments.formation`; series of
matches: :mod:`experiments.tournament`.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from experiments.formation import kickoff_formation
from experiments.match_stats import REACH_M, MatchStats, TeamStats
from experiments.placement import BallPlacer
from experiments.replay import BallRecord, FrameLog, FrameRecord, MatchVideo, RobotRecord
from experiments.worlds import CameraWorldModel, FastWorldModel, WorldModel, team_nav_config
from robot_ctrl import ControllerConfig, MotionCommand
from robot_ctrl.estimators import MODES
from sim2d import World
from sim2d.clock import BASE_RATE_HZ, CAMERA_PERIOD_TICKS
from sim2d.config import SimConfig, world_from_config
from strategy.referee import Referee, RefereeConfig
from strategy.team import Team
from strategy.types import (
    Command,
    GameEvent,
    RefereeState,
    RobotAction,
    Stage,
    WorldState,
)
from vision.field import TEAMS, Field

DIVISIONS: dict[str, Callable[[], Field]] = {"B": Field.division_b, "A": Field.division_a}
"""Division letter → field preset."""
VISIONS = ("fast", "camera")
"""World models: "fast" (truth + noise + latency), "camera" (rendered frames + vision)."""
CAMERA_DIVISIONS = ("B",)
"""Divisions the simulated overhead camera covers (one camera, ``division_b_camera``)."""

RUNNING_COMMANDS = frozenset({Command.NORMAL_START, Command.FORCE_START,
                              Command.DIRECT_FREE_BLUE, Command.DIRECT_FREE_YELLOW})
"""Commands under which the ball can be played (touches count for possession)."""
HALVES = frozenset({Stage.NORMAL_FIRST_HALF, Stage.NORMAL_SECOND_HALF})
_CANDIDATE_MARGIN_M = 0.3
"""Observed robots farther than REACH_M + this from the observed ball cannot touch it."""
MAX_SIM_FACTOR = 4.0
"""A match is cut off after ``MAX_SIM_FACTOR × duration_s + 600`` simulated seconds."""
_SEED_TAG = 0x53534C  # "SSL": keeps the match's streams apart from the World's own


# ------------------------------------------------------------------ configuration


@dataclass(frozen=True)
class MatchConfig:
    """What match to play.

    Attributes:
        division: "B" (9 × 6 m, 6 robots a team) or "A" (12 × 9 m, 11 robots).
        duration_s: the whole match, two halves of ``duration_s / 2``, s (> 0).
        blue_mode, yellow_mode: each team's heading estimator,
            "encoder" | "fusion" | "kalman".
        seed: seeds everything (≥ 0).
        vision: "fast" or "camera" (the camera covers Division B only).
        video: write a top-view mp4 here, or None.
        log: write a JSON-lines frame log here, or None.
        ssl_log: write an SSL log file here (:mod:`experiments.match_ssl_log`), or None.
        view_port: show the match on the web viewer at this TCP port of 127.0.0.1
            (:class:`experiments.match_ssl_log.MatchViewFeed`; 0: any free port), or
            None; the match is then paced to ``view_speed`` × real time (results
            unchanged).
        view_speed: simulated seconds per wall second while viewed (> 0).
        robots_per_team: robots a team (1 … the field's maximum); None for the
            field's ``team_count_max``.
        video_every: encode one frame in this many (2 → 30 fps).
        sim: the simulated robots as built (chassis, drive, mechanical errors), their
            sensors and the ball (``smallsize sim config dump``; its ``camera`` is the
            lab's, not used: the camera world model watches the division's field).
        controller: what every robot's controller believes and runs
            (``smallsize config dump``); the estimator mode is each team's.
        controller_runs_on: "firmware" (the C99 controller, double build: the same
            match bit for bit as "python", and faster) or "python" (``robot_ctrl``).
    """

    division: str = "B"
    duration_s: float = 600.0
    blue_mode: str = "fusion"
    yellow_mode: str = "fusion"
    seed: int = 1
    vision: str = "fast"
    video: Path | None = None
    log: Path | None = None
    robots_per_team: int | None = None
    video_every: int = 2
    ssl_log: Path | None = None
    view_port: int | None = None
    view_speed: float = 1.0
    sim: SimConfig = field(default_factory=SimConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    controller_runs_on: str = "firmware"

    def __post_init__(self) -> None:
        if self.division not in DIVISIONS:
            raise ValueError(f"division: must be one of {', '.join(DIVISIONS)}, "
                             f"got {self.division!r}")
        if self.controller_runs_on not in ("firmware", "python"):
            raise ValueError("controller_runs_on: must be 'firmware' or 'python', "
                             f"got {self.controller_runs_on!r}")
        d = self.duration_s
        if isinstance(d, bool) or not isinstance(d, (int, float)) or not (math.isfinite(d)
                                                                          and d > 0):
            raise ValueError(f"duration: must be a finite number of seconds > 0, got {d!r}")
        if d < 2.0 * CAMERA_PERIOD_TICKS / BASE_RATE_HZ:
            raise ValueError(f"duration: must be at least two frames, got {d!r} s")
        for name in ("blue_mode", "yellow_mode"):
            mode = getattr(self, name)
            if mode not in MODES:
                raise ValueError(f"{name.replace('_mode', '')} mode: must be one of "
                                 f"{', '.join(MODES)}, got {mode!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed: must be an integer >= 0, got {self.seed!r}")
        if self.vision not in VISIONS:
            raise ValueError(f"vision: must be one of {', '.join(VISIONS)}, got {self.vision!r}")
        if self.vision == "camera" and self.division not in CAMERA_DIVISIONS:
            raise ValueError(f"vision camera: the simulated overhead camera covers only "
                             f"Division {', '.join(CAMERA_DIVISIONS)} "
                             f"(got division {self.division}); use --vision fast")
        n = self.robots_per_team
        if n is not None:
            limit = self.field().team_count_max
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= limit:
                raise ValueError(f"robots_per_team: must be an integer 1–{limit} for "
                                 f"division {self.division}, got {n!r}")
        if isinstance(self.video_every, bool) or not isinstance(self.video_every, int) \
                or self.video_every < 1:
            raise ValueError(f"video_every: must be an integer >= 1, got {self.video_every!r}")

    def field(self) -> Field:
        """The field of the division."""
        return DIVISIONS[self.division]()

    @property
    def team_size(self) -> int:
        """Robots a team."""
        return self.robots_per_team if self.robots_per_team is not None else \
            self.field().team_count_max

    @property
    def half_duration_s(self) -> float:
        """Length of one half, s."""
        return 0.5 * float(self.duration_s)

    def mode(self, team: str) -> str:
        """The estimator mode of ``team``."""
        return self.blue_mode if team == "blue" else self.yellow_mode


# ------------------------------------------------------------------------ result


def json_float(value: float, digits: int) -> float | None:
    """``value`` rounded to ``digits`` for a JSON document; None (null) when not finite."""
    return round(value, digits) if math.isfinite(value) else None


def event_to_json(event: GameEvent) -> dict[str, object]:
    """A :class:`GameEvent` as a JSON object (NaN positions → null)."""
    return {"t_s": round(event.t_s, 6), "kind": event.kind, "team": event.team,
            "robot_id": event.robot_id, "x_m": json_float(event.x_m, 4),
            "y_m": json_float(event.y_m, 4),
            "detail": event.detail}


@dataclass(frozen=True)
class MatchResult:
    """The outcome of one match.

    Attributes:
        config: what was played.
        score: (blue goals, yellow goals).
        blue, yellow: each team's statistics.
        events: referee events and the runner's "kick" / "shot" events, by time.
        sim_time_s: simulated time at POST_GAME, s.
        wall_time_s: wall-clock time the match took, s (reported only).
        frames: camera frames played.
        rejected_actions: robot actions the simulator refused (non-finite commands).
    """

    config: MatchConfig
    score: tuple[int, int]
    blue: TeamStats
    yellow: TeamStats
    events: tuple[GameEvent, ...]
    sim_time_s: float
    wall_time_s: float
    frames: int
    rejected_actions: int = 0

    def stats(self, team: str) -> TeamStats:
        """The statistics of ``team``."""
        if team == "blue":
            return self.blue
        if team == "yellow":
            return self.yellow
        raise ValueError(f"team: must be one of {TEAMS}, got {team!r}")

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def to_json(self) -> dict[str, object]:
        """The ``--json`` document: score, stats, events, sim_time_s, wall_time_s."""
        return {
            "score": {"blue": self.score[0], "yellow": self.score[1]},
            "stats": {t: self.stats(t).to_json() for t in TEAMS},
            "events": [event_to_json(e) for e in self.events],
            "sim_time_s": round(self.sim_time_s, 6),
            "wall_time_s": round(self.wall_time_s, 3),
        }


# ------------------------------------------------------------------------ set-up


def _parse_body(name: str) -> tuple[str, int] | None:
    """"blue/3" → ("blue", 3); anything else (ball, wall) → None."""
    team, sep, rid = name.partition("/")
    if not sep or team not in TEAMS:
        return None
    return team, int(rid)


def _make_parts(cfg: MatchConfig, field_: Field, ids: list[int]
                ) -> tuple[WorldModel, Referee, dict[str, Team]]:
    """World model, referee and the two team AIs, seeded from ``cfg.seed``."""
    ss = np.random.SeedSequence([cfg.seed, _SEED_TAG])
    ss_vision, ss_blue, ss_yellow, ss_render = ss.spawn(4)
    if cfg.vision == "fast":
        world_model: WorldModel = FastWorldModel(field_, np.random.default_rng(ss_vision))
    else:
        world_model = CameraWorldModel.for_field(
            field_, np.random.default_rng(ss_vision),
            renderer_seed=int(ss_render.generate_state(1)[0]), chassis=cfg.sim.robot.chassis)
    referee_config = RefereeConfig.division_a() if cfg.division == "A" else RefereeConfig()
    referee = Referee(field_, half_duration_s=cfg.half_duration_s, config=referee_config)
    # The navigators advance what they see by the world model's own delivery delay.
    nav = team_nav_config(world_model.latency_s, cfg.sim.robot.chassis)
    teams = {"blue": Team("blue", field_, ids, rng=np.random.default_rng(ss_blue),
                          nav_config=nav),
             "yellow": Team("yellow", field_, ids, rng=np.random.default_rng(ss_yellow),
                            nav_config=nav)}
    return world_model, referee, teams


# ------------------------------------------------------------------------ runner


@dataclass
class _Armed:
    """What the runner last told one robot's kicker."""

    speed_mps: float = 0.0
    target_xy: tuple[float, float] | None = None
    dribble: bool = False


@dataclass
class _PostKick:
    """Ball and armed robots' positions at the start of one tick (truth)."""

    ball: tuple[float, float, float, float]
    robots: dict[tuple[str, int], tuple[float, float]] = field(default_factory=dict)


class _Match:
    """One match in progress (internal; see :func:`run_match`)."""

    def __init__(self, cfg: MatchConfig) -> None:
        self.cfg = cfg
        self.field = field_ = cfg.field()
        self.world = world = world_from_config(field_, cfg.seed, cfg.sim, log=False)
        n = cfg.team_size
        self.ids = list(range(n))
        for team in TEAMS:
            for rid, (x, y, th) in enumerate(kickoff_formation(field_, team, n)):
                world.add_robot(team, rid, x, y, th, mode=cfg.mode(team),
                                config=cfg.controller, spec=cfg.sim.robot,
                                controller=cfg.controller_runs_on)
        world.add_ball(0.0, 0.0)
        self.keys = list(world.robots())
        self.world_model, self.referee, self.teams = _make_parts(cfg, field_, self.ids)
        self.stats = MatchStats(field_, {t: cfg.mode(t) for t in TEAMS})
        self.armed = {key: _Armed() for key in self.keys}
        self.watching: list[tuple[str, int]] = []  # robots with an armed kicker
        self.post: dict[int, _PostKick] = {}
        self.events_seen = 0
        self.frame_index = 0
        self.done = False
        self.end_tick = 0
        self.last_referee: RefereeState | None = None
        self.last_counter = -1
        self.placer = BallPlacer()
        self.rejected_actions = 0
        title = f"blue: {cfg.blue_mode}   yellow: {cfg.yellow_mode}   seed {cfg.seed}"
        self.log = FrameLog(cfg.log) if cfg.log is not None else None
        self.ssl_log = None
        if cfg.ssl_log is not None:
            from experiments.match_ssl_log import SslLogRecorder

            self.ssl_log = SslLogRecorder(cfg.ssl_log, field_)
        self.view = None
        if cfg.view_port is not None:
            from experiments.match_ssl_log import MatchViewFeed

            self.view = MatchViewFeed(field_, cfg.view_port, cfg.view_speed)
        self.video = (MatchVideo(cfg.video, field_, every=cfg.video_every, title=title)
                      if cfg.video is not None else None)
        # Two parts of the world's clock, in this order within a tick: the kick
        # watch (every tick) sees the ball before a frame (every camera period) uses it.
        world.add_periodic(1, self._watch_kicks, name="kick watch")
        world.add_periodic(CAMERA_PERIOD_TICKS, self._on_frame, name="camera frame")

    # ----------------------------------------------------------- clock parts

    def _watch_kicks(self, world: World) -> None:
        """Every tick: remember the ball (and the watched robots) right after a possible kick."""
        k = world.tick
        if self.watching:
            b = world.ball_truth()
            if b is not None:
                post = _PostKick((b.x_m, b.y_m, b.vx_mps, b.vy_mps))
                for key in self.watching:
                    pose = world.robot_truth(*key)
                    post.robots[key] = (pose.x_m, pose.y_m)
                self.post[k] = post

    def _on_frame(self, world: World) -> None:
        """Every camera period: one frame of the match (unless it is over)."""
        if not self.done:
            self._frame(world)

    # ----------------------------------------------------------------- a frame

    def _frame(self, world: World) -> None:
        state = self.world_model.observe(world)
        ref = self.referee.update(state)
        running = ref.command in RUNNING_COMMANDS and ref.stage in HALVES
        if ref.command_counter != self.last_counter:
            self.last_counter = ref.command_counter
            if not running:
                self.stats.reset_touch()
            if ref.command == Command.HALT:
                self._stand_all()
        self._scan_events(world, running)
        referee_events = self.referee.drain_events()
        for event in referee_events:
            self.stats.referee_event(event)
        if self.ssl_log is not None:
            self.ssl_log.frame(world.time_s, state, ref, referee_events)
        if self.view is not None:
            self.view.frame(world, state, ref, referee_events)
        if running:
            self._proximity_touch(world, state)
        self.stats.frame(running and ref.ball_in_play)
        if self.log is not None or self.video is not None:
            record = self._truth_record(world, ref)
            if self.log is not None:
                self.log.write(record)
            if self.video is not None:
                self.video.write(record)
        self.frame_index += 1
        self.last_referee = ref
        if ref.stage == Stage.POST_GAME:
            self.done = True
            self.end_tick = world.tick
            return
        if ref.command == Command.STOP and ref.ball_placement_xy is not None:
            self._place_ball(world, ref.ball_placement_xy)
        else:
            self.placer.reset()
        if ref.command != Command.HALT:
            for team in TEAMS:
                actions = self.teams[team].step(state, ref)
                self._apply(world, team, actions)
        self.watching = [key for key in self.keys if self.armed[key].speed_mps > 0.0]

    def _scan_events(self, world: World, running: bool) -> None:
        """Kicks and ball contacts the simulator reported since the last frame."""
        events = world.events
        new = events[self.events_seen:]
        self.events_seen = len(events)
        for e in new:
            if e.kind == "kick":
                key = _parse_body(e.body_a)
                if key is not None:
                    self._kick(world, e.tick, key)
            elif e.kind == "collision" and running:
                if e.body_a == "ball":
                    key = _parse_body(e.body_b)
                elif e.body_b == "ball":
                    key = _parse_body(e.body_a)
                else:
                    continue
                if key is not None:
                    self.stats.touch(key[0])
        self.post.clear()

    def _kick(self, world: World, tick: int, key: tuple[str, int]) -> None:
        """Statistics of a kick at ``tick`` from the state one tick later."""
        post = self.post.get(tick + 1)
        if post is not None:
            bx, by, bvx, bvy = post.ball
            robot_xy = post.robots.get(key)
        else:  # not watched (cannot happen while the runner arms kickers itself)
            b = world.ball_truth()
            assert b is not None
            bx, by, bvx, bvy = b.x_m, b.y_m, b.vx_mps, b.vy_mps
            robot_xy = None
        if robot_xy is None:
            pose = world.robot_truth(*key)
            robot_xy = (pose.x_m, pose.y_m)
        armed = self.armed[key]
        self.stats.kick(tick / BASE_RATE_HZ, key[0], key[1], robot_xy, (bx, by), (bvx, bvy),
                        armed.target_xy, armed.speed_mps)
        # The world disarms a kicker when it fires.
        armed.speed_mps = 0.0

    def _proximity_touch(self, world: World, state: WorldState) -> None:
        """Possession by reach: the closest robot whose centre is within ``REACH_M`` of
        the ball (truth). Candidates come from the observation first (latency and
        noise covered by ``_CANDIDATE_MARGIN_M``), so only they cost a truth query."""
        ball = world.ball_truth()
        seen = state.ball
        if ball is None:
            return
        bx, by = ball.x_m, ball.y_m
        sx, sy = (seen.x_m, seen.y_m) if seen is not None else (bx, by)
        near = REACH_M + _CANDIDATE_MARGIN_M
        best_d, best_team = REACH_M, None
        for r in state.robots:
            if abs(r.x_m - sx) > near or abs(r.y_m - sy) > near:
                continue
            pose = world.robot_truth(r.team, r.robot_id)
            d = math.hypot(pose.x_m - bx, pose.y_m - by)
            if d < best_d:
                best_d, best_team = d, r.team
        if best_team is not None:
            self.stats.touch(best_team)

    def _truth_record(self, world: World, ref: RefereeState) -> FrameRecord:
        """The frame's truth for the log and the video."""
        robots = []
        ball = world.ball_truth()
        want_estimate = self.log is not None
        for team, rid in self.keys:
            pose = world.robot_truth(team, rid)
            est = world.robot_estimate(team, rid) if want_estimate else pose.theta_rad
            robots.append(RobotRecord(team, rid, pose.x_m, pose.y_m, pose.theta_rad, est))
        return FrameRecord(
            frame=self.frame_index, t_s=world.time_s, robots=tuple(robots),
            ball=(None if ball is None else
                  BallRecord(ball.x_m, ball.y_m, ball.vx_mps, ball.vy_mps)),
            stage=ref.stage.value, command=ref.command.value, blue_goals=ref.blue_goals,
            yellow_goals=ref.yellow_goals, time_left_s=ref.stage_time_left_s)

    # ------------------------------------------------------------ ball placement

    def _place_ball(self, world: World, spot: tuple[float, float]) -> None:
        """Put the ball on the referee's spot (:class:`BallPlacer`); a placed ball is a
        restart: nobody possesses it until the next touch."""
        if self.placer.place(world, spot):
            self.stats.reset_touch()

    # ------------------------------------------------------------------ actions

    def _stand_all(self) -> None:
        """HALT: every robot stops where it is, holding its believed heading."""
        w = self.world
        for key in self.keys:
            w.command(*key, MotionCommand(0.0, 0.0, w.robot_estimate(*key)))
            w.kick(*key, 0.0)
            w.dribble(*key, False)
            self.armed[key] = _Armed()

    def _apply(self, world: World, team: str, actions: dict[int, RobotAction]) -> None:
        for rid, action in actions.items():
            key = (team, rid)
            armed = self.armed.get(key)
            if armed is None:
                self.rejected_actions += 1
                continue
            try:
                world.command(team, rid, action.command)
                speed = float(action.kick_speed_mps)
                if speed > 0.0 or armed.speed_mps > 0.0:
                    world.kick(team, rid, speed)
                if action.dribble != armed.dribble:
                    world.dribble(team, rid, action.dribble)
            except ValueError:
                self.rejected_actions += 1
                continue
            armed.speed_mps = speed
            armed.target_xy = action.kick_target_xy if speed > 0.0 else None
            armed.dribble = bool(action.dribble)

    # --------------------------------------------------------------------- run

    def run(self, progress: bool = False) -> MatchResult:
        cfg = self.cfg
        world = self.world
        # Safety net: the referee ends the match at POST_GAME (its clock stops in
        # stoppages, so that is later than ``duration_s``); a referee that never does
        # is cut off at MAX_SIM_FACTOR × the duration + 10 min ("match_timeout" event).
        max_ticks = round((MAX_SIM_FACTOR * cfg.duration_s + 600.0) * BASE_RATE_HZ)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=round(cfg.duration_s), desc="match", unit="sim s",
                       file=sys.stderr, leave=False)
        t0 = time.perf_counter()
        reported = 0
        try:
            while not self.done and world.tick < max_ticks:
                world.step(CAMERA_PERIOD_TICKS)
                if bar is not None and world.tick - reported >= BASE_RATE_HZ:
                    step = (world.tick - reported) // BASE_RATE_HZ
                    reported += step * BASE_RATE_HZ
                    bar.update(min(step, max(0, bar.total - bar.n)))
        finally:
            wall = time.perf_counter() - t0
            if bar is not None:
                bar.close()
            if self.log is not None:
                self.log.close()
            if self.video is not None:
                self.video.close()
            if self.view is not None:
                self.view.close()
            if self.ssl_log is not None:
                if sys.exc_info()[0] is None:
                    self.ssl_log.close()
                else:
                    self.ssl_log.abort()
        if not self.done:
            self.end_tick = world.tick
            self.stats.events.append(GameEvent(world.time_s, "match_timeout", detail=(
                "the referee did not reach POST_GAME; the match was cut off")))
        ref = self.last_referee
        goals = (ref.blue_goals, ref.yellow_goals) if ref is not None else (0, 0)
        return MatchResult(
            config=cfg,
            score=goals,
            blue=self.stats.team_stats("blue", goals[0]),
            yellow=self.stats.team_stats("yellow", goals[1]),
            events=self.stats.sorted_events(),
            sim_time_s=self.end_tick / BASE_RATE_HZ,
            wall_time_s=wall,
            frames=self.frame_index,
            rejected_actions=self.rejected_actions,
        )


def run_match(cfg: MatchConfig, progress: bool = False) -> MatchResult:
    """Play one match (see the module docstring); ``progress`` shows a bar on stderr."""
    return _Match(cfg).run(progress)


def without_wall_time(doc: dict) -> dict:
    """A match or tournament document without its wall-clock entries (for comparing runs)."""
    out = {k: v for k, v in doc.items() if k != "wall_time_s"}
    if "matches" in out:
        out["matches"] = [without_wall_time(m) for m in out["matches"]]
    return out


__all__ = [
    "CAMERA_DIVISIONS",
    "DIVISIONS",
    "VISIONS",
    "MatchConfig",
    "MatchResult",
    "event_to_json",
    "json_float",
    "run_match",
    "without_wall_time",
]
