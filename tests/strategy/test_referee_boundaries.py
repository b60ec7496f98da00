"""Exact-boundary tests for every threshold of strategy.referee (SSL rules 2024).

Each rule figure of :class:`RefereeConfig` and of the field (:mod:`vision.field`) is
pinned once to the number the rules give (``test_*_figures``), so a changed default
is caught. Every other test derives its boundary from the config and the field, so
it follows a deliberate change of a figure, and plays the scene just inside and
just outside it: lines and goal posts ±2 mm, speeds ±0.05 m/s, distances ±1 cm,
times ±1 frame; line crossings are asserted to the exact frame.

Frames are 60 Hz (frame k at t = k / 60 s; every threshold time is a whole number
of frames) on the Division B field. The referee reads robot and ball velocities
as reported, so a scene may report a velocity without moving the object.

A ball is *wholly* over a field line (§6, §7; lines belong to the field, §2.1.3)
when its centre lies beyond the line's centre by half the line width plus the ball
radius (``MARGIN``); a goal also needs the ball centre between the posts' inner
faces (|y| <= goal_width / 2) when it is wholly over.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Sequence
from typing import NamedTuple

import pytest

from strategy.referee import Referee, RefereeConfig, free_kick_position
from strategy.referee.game_controller import GameConfig, GameController
from strategy.types import (
    BallObservation,
    Command,
    GameEvent,
    RefereeState,
    RobotObservation,
    Stage,
    WorldState,
)
from vision.field import BALL_RADIUS_M, MAX_ROBOT_RADIUS_M, Field

FPS = 60
FRAME_S = 1.0 / FPS
FIELD = Field.division_b()
CFG = RefereeConfig()
CFG_A = RefereeConfig.division_a()

HALF_LINE_M = 0.5 * FIELD.line_width_m
MARGIN_M = HALF_LINE_M + CFG.ball_radius_m
"""How far past a line's centre the ball centre lies when the ball is wholly over it, m."""
REACH_M = CFG.robot_radius_m + CFG.ball_radius_m + CFG.touch_margin_m
"""Largest robot-ball centre distance that is a touch, m."""
CONTACT_M = 2.0 * CFG.robot_radius_m + CFG.crash_contact_margin_m
"""Largest centre distance of two robots in contact, m."""

LINE_EPS_M = 0.002
SPEED_EPS_MPS = 0.05
DIST_EPS_M = 0.01

HL, HW = FIELD.half_length_m, FIELD.half_width_m
BLUE_AREA = FIELD.defense_area("blue")
assert BLUE_AREA is not None
AREA_FRONT_X = -HL + BLUE_AREA.u_max_m
"""x of the centre of the front line of blue's defense area (−3.5 m)."""
AREA_SIDE_Y = BLUE_AREA.half_width_m
"""|y| of the centre of its side lines (1 m)."""
CENTRE = BallObservation(0.0, 0.0)
OFF_CENTRE = BallObservation(1.0, 1.0)
"""A ball never placed for the first kick-off: the first STOP lasts its maximum."""
BALL_OUT = "ball_out"


def frames(seconds: float) -> int:
    """Frames from a moment to the first frame at least ``seconds`` later."""
    return math.ceil(round(seconds * FPS, 6))


def bot(team: str, robot_id: int, x: float, y: float, vx: float = 0.0,
        vy: float = 0.0) -> RobotObservation:
    return RobotObservation(team, robot_id, x, y, 0.0, vx, vy)


def ball_at(x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> BallObservation:
    return BallObservation(x, y, vx, vy)


class Match:
    """Feeds frames k = 0, 1, 2, … (t = k / 60 s) to one referee; ``states[k]`` is frame k."""

    def __init__(self, config: RefereeConfig = CFG, half_duration_s: float = 300.0) -> None:
        self.ref = Referee(FIELD, half_duration_s, config)
        self.states: list[RefereeState] = []

    @property
    def k(self) -> int:
        """Index of the next frame."""
        return len(self.states)

    def step(self, ball: BallObservation | None,
             robots: Sequence[RobotObservation] = ()) -> RefereeState:
        state = self.ref.update(WorldState(self.k / FPS, tuple(robots), ball))
        self.states.append(state)
        return state

    def hold(self, n: int, ball: BallObservation | None,
             robots: Sequence[RobotObservation] = ()) -> RefereeState:
        for _ in range(n):
            self.step(ball, robots)
        return self.states[-1]

    def until(self, command: Command, n_max: int, ball: BallObservation | None,
              robots: Sequence[RobotObservation] = ()) -> int:
        """Hold a scene until ``command`` is issued; the index of that frame."""
        for _ in range(n_max):
            if self.step(ball, robots).command is command:
                return self.k - 1
        raise AssertionError(f"{command} not issued within {n_max} frames")

    def start_play(self) -> int:
        """Ball at the centre, no robots, through the first kick-off; NORMAL_START's frame."""
        return self.until(Command.NORMAL_START, 20 * FPS, CENTRE)

    def first(self, command: Command, since: int = 0) -> int:
        """Index of the first frame at or after ``since`` whose command is ``command``."""
        return next(k for k in range(since, self.k) if self.states[k].command is command)

    def events(self, kind: str | None = None) -> list[GameEvent]:
        return [e for e in self.ref.events if kind is None or e.kind == kind]


def t_of(k: int) -> float:
    """Time of frame k, s (as the Match feeds it)."""
    return k / FPS


# ------------------------------------------------------------------- the rules' figures

CONFIG_FIGURES = [
    # (attribute, default, rule)
    ("robot_radius_m", 0.09, "§2.1.3 assumed robot radius; Ø 0.18 m, §3.2.2"),
    ("ball_radius_m", 0.0215, "§2.2 ball Ø 0.043 m"),
    ("touch_margin_m", 0.02, "our choice"),
    ("deflection_speed_change_mps", 0.5, "our choice"),
    ("deflection_reach_m", 0.1, "our choice"),
    ("ball_in_play_distance_m", 0.05, "§5.4, §8.2"),
    ("half_time_break_s", 5.0, "our choice (§4.4.1: 300 s)"),
    ("stop_min_duration_s", 2.0, "§5.2"),
    ("stop_max_duration_s", 10.0, "our choice"),
    ("kickoff_preparation_s", 3.0, "our choice"),
    ("placement_tolerance_m", 0.15, "§5.2"),
    ("ball_stationary_speed_mps", 0.1, "our choice (§5.2: stationary)"),
    ("restart_clearance_m", 0.45, "our choice"),
    ("stop_ball_distance_m", 0.5, "§5.1.1"),
    ("stop_speed_limit_mps", 1.5, "§5.1.1, §8.4.3"),
    ("stop_grace_s", 2.0, "§8.4.3, §8.4.1"),
    ("stop_violation_persist_s", 0.1, "our choice"),
    ("kickoff_timeout_s", 10.0, "§5.4, App. D"),
    ("free_kick_timeout_s", 10.0, "§5.4, App. D (Division B)"),
    ("no_progress_time_s", 10.0, "§8.1, App. D (Division B)"),
    ("no_progress_radius_m", 0.1, "our choice"),
    ("crash_speed_mps", 1.5, "§8.4.2"),
    ("crash_drawn_speed_difference_mps", 0.3, "§8.4.2"),
    ("crash_contact_margin_m", 0.02, "our choice"),
    ("foul_cooldown_s", 2.0, "§8.4.2"),
    ("defense_area_distance_m", 0.2, "§8.4.1"),
    ("foul_invalidates_goal_s", 2.0, "§7"),
    ("line_clearance_m", 0.2, "§5.3.3, §6.1.1, §6.2.2"),
    ("defense_area_clearance_m", 1.0, "§5.3.3"),
    ("goal_kick_distance_m", 1.0, "§6.2.1"),
    ("early_termination_goals", 10, "§4.4.3"),
]
NOT_FIGURES = {"keeper_id", "first_kickoff_team", "clock_stops_in_stoppages",
               "defender_foul_stops_play", "defense_distance_foul_stops_play"}


@pytest.mark.parametrize("name, default, rule", CONFIG_FIGURES,
                         ids=[f[0] for f in CONFIG_FIGURES])
def test_config_defaults_are_the_rule_figures(name: str, default: float, rule: str) -> None:
    """Every threshold's Division B default is the figure of its rule (see ``rule``)."""
    assert getattr(CFG, name) == default, rule


def test_every_config_threshold_is_pinned_and_division_a_changes_only_its_timings() -> None:
    """A new threshold must be pinned here too; Division A: free kick and no progress
    5 s (§5.4, §8.1, App. D), everything else as Division B."""
    names = {f.name for f in dataclasses.fields(RefereeConfig)}
    assert names - NOT_FIGURES == {name for name, _, _ in CONFIG_FIGURES}
    assert (CFG_A.free_kick_timeout_s, CFG_A.no_progress_time_s) == (5.0, 5.0)
    assert dataclasses.replace(CFG_A, free_kick_timeout_s=10.0, no_progress_time_s=10.0) == CFG


FIELD_FIGURES = [
    # (field, attribute, figure, rule)
    (Field.division_b(), "length_m", 9.0, "§2.1.1"),
    (Field.division_b(), "width_m", 6.0, "§2.1.1"),
    (Field.division_b(), "line_width_m", 0.01, "§2.1.3"),
    (Field.division_b(), "goal_width_m", 1.0, "§2.1.4"),
    (Field.division_b(), "goal_depth_m", 0.18, "§2.1.4"),
    (Field.division_b(), "defense_area_width_m", 2.0, "§2.1.3"),
    (Field.division_b(), "defense_area_depth_m", 1.0, "§2.1.3"),
    (Field.division_a(), "length_m", 12.0, "§2.1.1"),
    (Field.division_a(), "width_m", 9.0, "§2.1.1"),
    (Field.division_a(), "line_width_m", 0.01, "§2.1.3"),
    (Field.division_a(), "goal_width_m", 1.8, "§2.1.4"),
    (Field.division_a(), "goal_depth_m", 0.18, "§2.1.4"),
    (Field.division_a(), "defense_area_width_m", 3.6, "§2.1.3"),
    (Field.division_a(), "defense_area_depth_m", 1.8, "§2.1.3"),
]


@pytest.mark.parametrize("field, attr, figure, rule", FIELD_FIGURES,
                         ids=[f"{f[0].name}.{f[1]}" for f in FIELD_FIGURES])
def test_field_figures(field: Field, attr: str, figure: float, rule: str) -> None:
    """The league's field facts the referee plays by are the rules' figures."""
    assert getattr(field, attr) == figure, rule


def test_ball_robot_and_half_figures() -> None:
    """Ball Ø 0.043 m (§2.2), robot radius 0.09 m (§2.1.3, §3.2.2), a half 300 s (§4.4.1)."""
    assert BALL_RADIUS_M == 0.0215
    assert MAX_ROBOT_RADIUS_M == 0.09
    assert inspect.signature(Referee).parameters["half_duration_s"].default == 300.0


# ------------------------------------------------------------- field lines and goals


class Line(NamedTuple):
    """A field line and where along it the ball crosses: ``axis`` "x" (goal line at
    x = sign·L/2) or "y" (touch line at y = sign·W/2), ``along`` the other coordinate."""

    name: str
    axis: str
    sign: float
    along: float

    def point(self, beyond: float) -> tuple[float, float]:
        """The point ``beyond`` m past the line's centre (outwards), m."""
        if self.axis == "x":
            return self.sign * (HL + beyond), self.along
        return self.along, self.sign * (HW + beyond)

    def velocity(self, speed: float) -> tuple[float, float]:
        """Outwards, perpendicular to the line, m/s."""
        return (self.sign * speed, 0.0) if self.axis == "x" else (0.0, self.sign * speed)


MOUTH_Y = 0.5 * FIELD.goal_width_m
LINES = [
    Line("touch +y", "y", 1.0, 1.0),
    Line("touch -y", "y", -1.0, -2.0),
    Line("goal line +x", "x", 1.0, MOUTH_Y + 1.0),  # outside the mouth
    Line("goal line -x", "x", -1.0, -(MOUTH_Y + 1.0)),
    Line("goal +x", "x", 1.0, 0.2),  # inside the mouth: yellow's goal
    Line("goal -x", "x", -1.0, -0.2),  # blue's goal
]
LINE_IDS = [line.name for line in LINES]


def _kind(line: Line) -> str:
    return "goal" if line.name.startswith("goal ") and "line" not in line.name else BALL_OUT


@pytest.mark.parametrize("line", LINES, ids=LINE_IDS)
@pytest.mark.parametrize("beyond, over", [
    (0.0, False),  # resting on the line: in (lines belong to the field, §2.1.3)
    (MARGIN_M - LINE_EPS_M, False),  # 2 mm short of wholly over: in
    (MARGIN_M + LINE_EPS_M, True),  # wholly over by 2 mm: out / goal
], ids=["on the line", "wholly over - 2 mm", "wholly over + 2 mm"])
def test_ball_at_rest_is_out_only_once_wholly_over_the_line(line: Line, beyond: float,
                                                            over: bool) -> None:
    """§6, §7: out (or a goal) only when the ball wholly crossed the line, i.e. its
    centre lies more than line_width/2 + ball_radius (0.0265 m) past the line's centre."""
    match = Match()
    match.start_play()
    match.step(ball_at(*line.point(beyond - 0.3)))  # in play, 0.3 m inside
    k_there = match.k
    match.hold(3, ball_at(*line.point(beyond)))
    if not over:
        assert match.ref.events == []
        assert all(s.command is Command.NORMAL_START and s.ball_in_play
                   for s in match.states[k_there:])
        return
    assert [e.kind for e in match.ref.events] == [_kind(line)]
    assert match.ref.events[0].t_s == t_of(k_there)
    assert match.states[k_there].command is Command.STOP


def _roll_beyond(speed: float) -> tuple[int, list[float]]:
    """A roll out across a line at ``speed``, about 1.5 m long: how far past the line's
    centre the ball is at each frame j of it, and the frame N at which it is first
    wholly over. At frame N − 1 its centre is already past the line's centre by
    MARGIN / 2, so a referee judging by the centre would call it a frame early."""
    step_m = speed * FRAME_S
    n = math.ceil(1.5 / step_m)
    beyond = [0.5 * MARGIN_M - step_m * (n - 1 - j) for j in range(n + 3)]
    assert 0.0 < beyond[n - 1] < MARGIN_M < beyond[n]
    return n, beyond


def _roll_over(match: Match, line: Line, speed: float,
               robots: Sequence[RobotObservation] = ()) -> int:
    """Play :func:`_roll_beyond` across ``line``; the index of frame N (wholly over)."""
    n, beyond = _roll_beyond(speed)
    k0 = match.k
    for b in beyond:
        match.step(ball_at(*line.point(b), *line.velocity(speed)), robots)
    return k0 + n


@pytest.mark.parametrize("speed", [2.0, 3.0, 4.0])
@pytest.mark.parametrize("line", LINES, ids=LINE_IDS)
def test_crossing_is_called_at_the_exact_frame_the_ball_is_wholly_over(line: Line,
                                                                       speed: float) -> None:
    """§6, §7: the event's time is the first frame with the ball wholly over the line
    (centre > line_width/2 + ball_radius past the line's centre), not ±1 frame: a ball
    at 2–4 m/s takes only 13–7 ms from centre-on-the-line to wholly over. The event lies
    where the ball centre crossed the line; the restart spot (§6.1.1, §6.2.1, §6.2.2)
    and the toucher's team follow."""
    match = Match()
    match.start_play()
    # blue 1 touches the ball at the first frame of the roll, from behind
    _, beyond = _roll_beyond(speed)
    toucher = bot("blue", 1, *line.point(beyond[0] - (REACH_M - DIST_EPS_M)))
    k_over = _roll_over(match, line, speed, [toucher])
    events = match.ref.events
    assert [e.kind for e in events] == [_kind(line)]
    event = events[0]
    assert event.t_s == t_of(k_over)
    assert (event.x_m, event.y_m) == pytest.approx(line.point(0.0), abs=1e-9)
    stop = match.states[k_over]
    assert stop.command is Command.STOP
    assert match.states[k_over - 1].command is Command.NORMAL_START
    lc, gk = CFG.line_clearance_m, CFG.goal_kick_distance_m
    spots = {
        "touch +y": ((line.along, HW - lc), ("blue", 1)),  # throw-in for yellow
        "touch -y": ((line.along, -(HW - lc)), ("blue", 1)),
        "goal line +x": ((HL - gk, HW - lc), ("blue", 1)),  # goal kick for yellow
        "goal line -x": ((-(HL - lc), -(HW - lc)), ("blue", 1)),  # corner kick for yellow
        "goal +x": ((0.0, 0.0), ("blue", 1)),
        "goal -x": ((0.0, 0.0), ("yellow", None)),  # own goal
    }
    placement, (team, robot_id) = spots[line.name]
    assert stop.ball_placement_xy == pytest.approx(placement, abs=1e-9)
    assert (event.team, event.robot_id) == (team, robot_id)


@pytest.mark.parametrize("goal_sign", [1.0, -1.0], ids=["yellow's goal", "blue's goal"])
@pytest.mark.parametrize("post_sign", [1.0, -1.0], ids=["+y post", "-y post"])
@pytest.mark.parametrize("offset, kind", [(-LINE_EPS_M, "goal"), (LINE_EPS_M, BALL_OUT)],
                         ids=["2 mm inside the post", "2 mm outside the post"])
def test_ball_crossing_the_goal_line_just_inside_or_outside_a_post(
        goal_sign: float, post_sign: float, offset: float, kind: str) -> None:
    """§7: a goal needs the ball wholly over the goal line between the posts; the
    referee takes the ball centre against the inner faces of the side walls,
    |y| <= goal_width / 2 (0.5 m), when the ball is wholly over. ±2 mm of it."""
    line = Line("post", "x", goal_sign, post_sign * (MOUTH_Y + offset))
    match = Match()
    match.start_play()
    k_over = _roll_over(match, line, 3.0)
    assert [e.kind for e in match.ref.events] == [kind]
    assert match.ref.events[0].t_s == t_of(k_over)
    scorer = "blue" if goal_sign > 0 else "yellow"
    state = match.states[-1]
    goals = (int(kind == "goal" and scorer == "blue"), int(kind == "goal" and scorer == "yellow"))
    assert (state.blue_goals, state.yellow_goals) == goals


def test_diagonal_ball_out_lies_where_the_centre_crossed_the_touch_line() -> None:
    """§6.1.1: the throw-in is placed where the ball crossed the touch line. A shallow
    ball (3 m/s along, 0.3 m/s across) is wholly over 0.0265 / 0.3 = 88 ms = 5 frames
    after its centre crossed the line: the crossing point must still be found (it was
    put at the previous sighting, 0.25 m along, until the crossing was extrapolated
    back along the path)."""
    match = Match()
    match.start_play()
    vx, vy = 3.0, 0.3
    x0, y0 = -1.0, HW - 0.1  # the centre crosses y = W/2 at x = 0
    for j in range(2 * FPS):
        if match.step(ball_at(x0 + vx * j * FRAME_S, y0 + vy * j * FRAME_S, vx, vy)).command \
                is Command.STOP:
            break
    out = match.events(BALL_OUT)[0]
    assert out.x_m == pytest.approx(0.0, abs=1e-3)
    assert match.states[-1].ball_placement_xy == pytest.approx(
        (0.0, HW - CFG.line_clearance_m), abs=1e-3)


# ------------------------------------------------------------------- speed thresholds


@pytest.mark.parametrize("excess, fouls", [(SPEED_EPS_MPS, True), (-SPEED_EPS_MPS, False)],
                         ids=["limit + 0.05", "limit - 0.05"])
def test_stop_speed_limit(excess: float, fouls: bool) -> None:
    """§5.1.1, §8.4.3: during STOP a robot faster than 1.5 m/s fouls (after the 2 s
    grace and 0.1 s persistence); the speed is the norm of its velocity."""
    speed = CFG.stop_speed_limit_mps + excess
    robot = bot("blue", 3, -2.0, -2.0, 0.6 * speed, 0.8 * speed)
    match = Match()
    match.hold(3 * FPS, OFF_CENTRE, [robot])
    assert all(s.command is Command.STOP for s in match.states)
    expected = ([("foul_stop_speed", "blue", 3, t_of(frames(CFG.stop_grace_s
                                                            + CFG.stop_violation_persist_s)))]
                if fouls else [])
    assert [(e.kind, e.team, e.robot_id, e.t_s) for e in match.ref.events] == expected


def _collide(match: Match, v_blue: tuple[float, float], v_yellow: tuple[float, float],
             gap_m: float = -0.005, ball: BallObservation = CENTRE) -> int:
    """Blue 1 and yellow 1 (centres along x at height ``y``) close in: one frame apart
    (0.05 m beyond contact) at the given velocities, the next frame at ``gap_m`` from
    the contact distance, standing. Returns the second frame's index."""
    x, y = -0.5, 2.0
    match.step(ball, [bot("blue", 1, x, y, *v_blue),
                      bot("yellow", 1, x + CONTACT_M + 0.05, y, *v_yellow)])
    match.step(ball, [bot("blue", 1, x, y), bot("yellow", 1, x + CONTACT_M + gap_m, y)])
    return match.k - 1


def _crash_culprits(match: Match) -> list[str | None]:
    return [e.team for e in match.events("foul_crash")]


@pytest.mark.parametrize("sideways", [0.0, 1.0], ids=["head-on", "blue also 1 m/s sideways"])
@pytest.mark.parametrize("excess, culprits", [(SPEED_EPS_MPS, ["blue"]), (-SPEED_EPS_MPS, [])],
                         ids=["limit + 0.05", "limit - 0.05"])
def test_crash_relative_speed_threshold(sideways: float, excess: float,
                                        culprits: list[str]) -> None:
    """§8.4.2: a crash needs the velocity difference projected on the centre line to
    exceed 1.5 m/s (the velocities of the frame before contact); a sideways component
    of the difference does not count."""
    match = Match()
    match.start_play()
    k = _collide(match, (CFG.crash_speed_mps + excess, sideways), (0.0, 0.0))
    assert _crash_culprits(match) == culprits
    assert all(e.t_s == t_of(k) for e in match.events("foul_crash"))


@pytest.mark.parametrize("excess, culprits", [(-SPEED_EPS_MPS, ["blue", "yellow"]),
                                              (SPEED_EPS_MPS, ["blue"])],
                         ids=["difference - 0.05: both", "difference + 0.05: the faster"])
def test_crash_drawn_speed_difference(excess: float, culprits: list[str]) -> None:
    """§8.4.2: both robots of a crash foul if their speeds differ by less than 0.3 m/s,
    else only the faster one."""
    match = Match()
    match.start_play()
    v_blue = CFG.crash_speed_mps
    v_yellow = v_blue - (CFG.crash_drawn_speed_difference_mps + excess)
    _collide(match, (v_blue, 0.0), (-v_yellow, 0.0))
    assert _crash_culprits(match) == culprits


def _deflect_and_go_out(match: Match, speed_change: float, lateral_m: float) -> GameEvent:
    """In play: the ball rolls along +y at x = 1 at 2 m/s; between frames 19 and 20 of
    the roll its reported velocity grows by ``speed_change`` while blue 4 stands
    ``lateral_m`` beside that stretch of its path; the ball then goes over the touch
    line. Returns the ball-out event (its team: the last toucher's)."""
    match.start_play()
    v = 2.0
    match.hold(2, ball_at(1.0, 1.0))
    y = [1.0 + v * j * FRAME_S for j in range(2 * FPS)]
    robot = bot("blue", 4, 1.0 + lateral_m, 0.5 * (y[19] + y[20]))
    for j in range(1, 2 * FPS):
        vy = v if j < 20 else v + speed_change
        match.step(ball_at(1.0, y[j], 0.0, vy), [robot])
        if match.states[-1].command is Command.STOP:
            break
    outs = match.events(BALL_OUT)
    assert len(outs) == 1 and match.ref.events == outs
    return outs[0]


@pytest.mark.parametrize("excess, touched", [(SPEED_EPS_MPS, True), (-SPEED_EPS_MPS, False)],
                         ids=["change + 0.05", "change - 0.05"])
def test_deflection_speed_change_threshold(excess: float, touched: bool) -> None:
    """Touches (our choice, for §6 and §8.4): a change of the ball velocity of at least
    0.5 m/s between two sightings marks a touch by a robot near its path (beyond the
    contact distance, within deflection_reach_m more)."""
    match = Match()
    out = _deflect_and_go_out(match, CFG.deflection_speed_change_mps + excess,
                              REACH_M + 0.5 * CFG.deflection_reach_m)
    assert out.team == ("blue" if touched else None)


@pytest.mark.parametrize("excess, stationary", [(-SPEED_EPS_MPS, True), (SPEED_EPS_MPS, False)],
                         ids=["speed - 0.05", "speed + 0.05"])
def test_ball_stationary_speed_for_the_end_of_stop(excess: float, stationary: bool) -> None:
    """§5.2: the ball counts as placed only if stationary (slower than 0.1 m/s, our
    figure); else STOP lasts its maximum (10 s)."""
    match = Match()
    match.until(Command.PREPARE_KICKOFF_BLUE, 11 * FPS,
                ball_at(0.0, 0.0, CFG.ball_stationary_speed_mps + excess, 0.0))
    k = match.first(Command.PREPARE_KICKOFF_BLUE)
    assert k == frames(CFG.stop_min_duration_s if stationary else CFG.stop_max_duration_s)


# ---------------------------------------------------------------- distance thresholds


@pytest.mark.parametrize("excess, fouls", [(-DIST_EPS_M, True), (DIST_EPS_M, False)],
                         ids=["distance - 1 cm", "distance + 1 cm"])
def test_stop_ball_distance(excess: float, fouls: bool) -> None:
    """§5.1.1: during STOP every robot keeps 0.5 m (centre to ball centre) from the
    ball; closer is a recorded foul after the grace period (§8.4.3)."""
    d = CFG.stop_ball_distance_m + excess
    robot = bot("yellow", 2, OFF_CENTRE.x_m + 0.6 * d, OFF_CENTRE.y_m - 0.8 * d)
    match = Match()
    match.hold(3 * FPS, OFF_CENTRE, [robot])
    kinds = [(e.kind, e.t_s) for e in match.ref.events]
    t_foul = t_of(frames(CFG.stop_grace_s + CFG.stop_violation_persist_s))
    assert kinds == ([("foul_stop_distance", t_foul)] if fouls else [])


@pytest.mark.parametrize("ball, robots, ready", [
    pytest.param(ball_at(CFG.placement_tolerance_m - DIST_EPS_M, 0.0), [], True,
                 id="ball at tolerance - 1 cm"),
    pytest.param(ball_at(0.0, -(CFG.placement_tolerance_m + DIST_EPS_M)), [], False,
                 id="ball at tolerance + 1 cm"),
    pytest.param(CENTRE, [bot("blue", 1, -(CFG.restart_clearance_m + DIST_EPS_M), 0.0)], True,
                 id="robot at clearance + 1 cm"),
    pytest.param(CENTRE, [bot("blue", 1, 0.0, CFG.restart_clearance_m - DIST_EPS_M)], False,
                 id="robot at clearance - 1 cm"),
])
def test_placement_tolerance_and_restart_clearance(ball: BallObservation,
                                                   robots: list[RobotObservation],
                                                   ready: bool) -> None:
    """§5.2: STOP ends (not before 2 s) once the ball lies within 0.15 m of the
    placement position and every robot is at least restart_clearance_m (0.45 m, our
    figure) from it; otherwise after the maximum STOP (10 s)."""
    match = Match()
    match.until(Command.PREPARE_KICKOFF_BLUE, 11 * FPS, ball, robots)
    k = match.first(Command.PREPARE_KICKOFF_BLUE)
    assert k == frames(CFG.stop_min_duration_s if ready else CFG.stop_max_duration_s)


def _goal_kick_for_yellow(match: Match) -> tuple[int, tuple[float, float]]:
    """Play on; the ball (touched by nobody) goes over yellow's goal line beside the
    goal: goal kick for yellow. Returns the DIRECT_FREE_YELLOW frame and the spot."""
    match.start_play()
    match.step(ball_at(HL + MARGIN_M + 0.05, MOUTH_Y + 1.0))
    assert match.events(BALL_OUT)
    spot = match.states[-1].ball_placement_xy
    assert spot is not None
    k = match.until(Command.DIRECT_FREE_YELLOW, 3 * FPS, ball_at(*spot))
    return k, spot


@pytest.mark.parametrize("restart", ["kick-off", "free kick"])
@pytest.mark.parametrize("excess, in_play", [(-DIST_EPS_M, False), (DIST_EPS_M, True)],
                         ids=["moved 0.05 m - 1 cm", "moved 0.05 m + 1 cm"])
def test_ball_in_play_distance(restart: str, excess: float, in_play: bool) -> None:
    """§5.4, §8.2: after a kick-off or free kick the ball is in play once it moved
    0.05 m from where it lay at the restart."""
    match = Match()
    if restart == "kick-off":
        match.start_play()
        x, y = 0.0, 0.0
    else:
        _, (x, y) = _goal_kick_for_yellow(match)
    moved = CFG.ball_in_play_distance_m + excess
    match.hold(3, ball_at(x - 0.6 * moved, y - 0.8 * moved))
    assert [s.ball_in_play for s in match.states[-3:]] == [in_play] * 3


@pytest.mark.parametrize("excess, touched", [(-DIST_EPS_M, True), (DIST_EPS_M, False)],
                         ids=["reach - 1 cm", "reach + 1 cm"])
def test_touch_distance(excess: float, touched: bool) -> None:
    """Touches (for §6 and §8.4): a robot touches the ball at a centre distance of at most
    robot_radius + ball_radius + touch_margin (0.1315 m); the ball then out over the
    touch line is a throw-in for the other team, or FORCE_START if nobody touched it."""
    match = Match()
    match.start_play()
    ball = ball_at(1.0, 2.0)
    match.step(ball, [bot("blue", 4, ball.x_m + 0.8 * (REACH_M + excess),
                          ball.y_m - 0.6 * (REACH_M + excess))])
    match.step(ball_at(1.0, HW + MARGIN_M + 0.05))
    outs = match.events(BALL_OUT)
    assert len(outs) == 1
    assert outs[0].team == ("blue" if touched else None)


@pytest.mark.parametrize("excess, touched", [(-DIST_EPS_M, True), (DIST_EPS_M, False)],
                         ids=["reach - 1 cm", "reach + 1 cm"])
def test_deflection_reach(excess: float, touched: bool) -> None:
    """Touches (our choice): on a deflection (velocity change >= 0.5 m/s) a robot within
    the touch distance + deflection_reach_m (0.1 m) of the ball's path touched it."""
    match = Match()
    out = _deflect_and_go_out(match, 2.0 * CFG.deflection_speed_change_mps,
                              REACH_M + CFG.deflection_reach_m + excess)
    assert out.team == ("blue" if touched else None)


@pytest.mark.parametrize("gap, crash", [(-DIST_EPS_M, True), (DIST_EPS_M, False)],
                         ids=["contact - 1 cm", "contact + 1 cm"])
def test_crash_contact_distance(gap: float, crash: bool) -> None:
    """§8.4.2 crash: robots are in contact at a centre distance of at most
    2·robot_radius + crash_contact_margin_m (0.2 m, our figure)."""
    match = Match()
    match.start_play()
    _collide(match, (2.0 * CFG.crash_speed_mps, 0.0), (0.0, 0.0), gap_m=gap)
    assert _crash_culprits(match) == (["blue"] if crash else [])


# Blue's defense area, lines included (§2.1.3): a robot is partly inside when its centre
# is within line_width/2 + robot_radius of the rectangle of line centres, entirely
# inside when its centre lies robot_radius − line_width/2 inside it.
PARTLY_M = HALF_LINE_M + CFG.robot_radius_m
ENTIRELY_M = CFG.robot_radius_m - HALF_LINE_M


def _outside(side: str, distance: float) -> tuple[float, float]:
    """A point ``distance`` outside blue's area (line centres), off its front or side."""
    if side == "front":
        return AREA_FRONT_X + distance, 0.0
    return -HL + 0.5 * BLUE_AREA.u_max_m, AREA_SIDE_Y + distance


def _inside(side: str, depth: float) -> tuple[float, float]:
    """A point ``depth`` inside blue's area, from its front, side or goal line."""
    if side == "front":
        return AREA_FRONT_X - depth, 0.3
    if side == "side":
        return -HL + 0.5 * BLUE_AREA.u_max_m, -(AREA_SIDE_Y - depth)
    return -HL + depth, 0.3


AWAY = ball_at(0.5, 0.5)


@pytest.mark.parametrize("side", ["front", "side"])
@pytest.mark.parametrize("excess, recorded", [(-DIST_EPS_M, True), (DIST_EPS_M, False)],
                         ids=["1 cm in", "1 cm clear"])
def test_attacker_partly_inside_the_opponent_defense_area(side: str, excess: float,
                                                          recorded: bool) -> None:
    """§8.4.2 (extent: partially or fully inside, lines included, §2.1.3): a yellow
    robot whose disc overlaps blue's area while the ball is in play is recorded."""
    robot = bot("yellow", 3, *_outside(side, PARTLY_M + excess))
    match = Match()
    match.start_play()
    k_in = match.k
    match.hold(30, AWAY, [robot])
    fouls = [(e.kind, e.team, e.t_s) for e in match.ref.events]
    assert fouls == ([("foul_defense_area", "yellow", t_of(k_in))] if recorded else [])


@pytest.mark.parametrize("side", ["front", "side", "goal line"])
@pytest.mark.parametrize("excess, recorded", [(DIST_EPS_M, True), (-DIST_EPS_M, False)],
                         ids=["entirely + 1 cm", "entirely - 1 cm"])
def test_defender_entirely_inside_its_own_defense_area(side: str, excess: float,
                                                       recorded: bool) -> None:
    """§8.4.1 multiple defenders (extent: entirely inside, lines included, §2.1.3): a
    blue non-keeper whose whole disc lies in blue's area while the ball is in play is
    recorded."""
    robot = bot("blue", 2, *_inside(side, ENTIRELY_M + excess))
    match = Match()
    match.start_play()
    k_in = match.k
    match.hold(30, AWAY, [robot])
    fouls = [(e.kind, e.team, e.t_s) for e in match.ref.events]
    assert fouls == ([("foul_defense_area", "blue", t_of(k_in))] if recorded else [])


@pytest.mark.parametrize("excess, fouls", [(-DIST_EPS_M, True), (DIST_EPS_M, False)],
                         ids=["1 cm in", "1 cm clear"])
def test_attacker_touching_the_ball_partly_inside_the_defense_area(excess: float,
                                                                    fouls: bool) -> None:
    """§8.4.2: an attacker touching the ball while partly inside the opponent defense
    area (lines included) commits a non-stopping foul."""
    x, y = _outside("front", PARTLY_M + excess)
    match = Match()
    match.start_play()
    match.hold(10, ball_at(x + REACH_M - DIST_EPS_M, y), [bot("yellow", 3, x, y)])
    events = match.ref.events
    assert [(e.kind, e.team) for e in events] == ([("foul_defense_area", "yellow")]
                                                  if fouls else [])
    assert all("attacker touched" in e.detail for e in events)
    assert match.states[-1].command is Command.NORMAL_START


@pytest.mark.parametrize("excess, fouls", [(DIST_EPS_M, True), (-DIST_EPS_M, False)],
                         ids=["entirely + 1 cm", "entirely - 1 cm"])
def test_defender_touching_the_ball_entirely_inside_its_own_area(excess: float,
                                                                  fouls: bool) -> None:
    """§8.4.1: a non-keeper touching the ball while entirely inside its own defense
    area stops play (free kick for the attackers)."""
    x, y = _inside("front", ENTIRELY_M + excess)
    match = Match()
    match.start_play()
    k = match.k
    match.hold(10, ball_at(x - (REACH_M - DIST_EPS_M), y), [bot("blue", 2, x, y)])
    events = match.ref.events
    assert [(e.kind, e.team, e.t_s) for e in events] == (
        [("foul_defense_area", "blue", t_of(k))] if fouls else [])
    assert match.states[k].command is (Command.STOP if fouls else Command.NORMAL_START)


@pytest.mark.parametrize("side", ["front", "side"])
@pytest.mark.parametrize("excess, fouls", [(-DIST_EPS_M, True), (DIST_EPS_M, False)],
                         ids=["distance - 1 cm", "distance + 1 cm"])
def test_distance_to_the_opponent_defense_area_in_stop(side: str, excess: float,
                                                       fouls: bool) -> None:
    """§8.4.1: during STOP every robot keeps its nearest side 0.2 m from the opponent
    defense area (lines included); closer is a foul after the 2 s grace."""
    robot = bot("yellow", 3, *_outside(side, PARTLY_M + CFG.defense_area_distance_m + excess))
    match = Match()
    match.hold(3 * FPS, OFF_CENTRE, [robot])
    t_foul = t_of(frames(CFG.stop_grace_s + CFG.stop_violation_persist_s))
    assert [(e.kind, e.team, e.t_s) for e in match.ref.events] == (
        [("foul_defense_area", "yellow", t_foul)] if fouls else [])


@pytest.mark.parametrize("excess, stays", [(-DIST_EPS_M, True), (DIST_EPS_M, False)],
                         ids=["radius - 1 cm", "radius + 1 cm"])
def test_no_progress_radius(excess: float, stays: bool) -> None:
    """§8.1: the ball makes no progress while it stays within no_progress_radius_m
    (0.1 m, our figure) of one point; moving farther restarts the 10 s."""
    match = Match()
    match.start_play()
    k_in = match.k
    match.hold(2 * FPS, OFF_CENTRE)
    k_moved = match.k
    moved = ball_at(OFF_CENTRE.x_m + CFG.no_progress_radius_m + excess, OFF_CENTRE.y_m)
    match.until(Command.STOP, 13 * FPS, moved)
    k_stop = match.first(Command.STOP, since=k_in)
    assert k_stop == (k_in if stays else k_moved) + frames(CFG.no_progress_time_s)
    assert [(e.kind, e.team) for e in match.ref.events] == [("no_progress", None)]


@pytest.mark.parametrize("excess, moved", [(DIST_EPS_M, False), (-DIST_EPS_M, True)],
                         ids=["clearance + 1 cm", "clearance - 1 cm"])
def test_free_kick_position_line_clearance(excess: float, moved: bool) -> None:
    """§5.3.3: a valid free-kick position lies at least 0.2 m inside every field line."""
    lc = CFG.line_clearance_m
    for x, y in ((1.0, HW - lc - excess), (-(HL - lc - excess), -2.5)):
        got = free_kick_position(FIELD, x, y, lc, CFG.defense_area_clearance_m)
        if not moved:
            assert got == pytest.approx((x, y), abs=1e-12)
        else:
            clamped = (max(-(HL - lc), min(HL - lc, x)), max(-(HW - lc), min(HW - lc, y)))
            assert got == pytest.approx(clamped, abs=1e-12)


@pytest.mark.parametrize("excess, moved", [(DIST_EPS_M, False), (-DIST_EPS_M, True)],
                         ids=["clearance + 1 cm", "clearance - 1 cm"])
def test_free_kick_position_defense_area_clearance(excess: float, moved: bool) -> None:
    """§5.3.3: a valid free-kick position lies at least 1 m from either defense area."""
    dc = CFG.defense_area_clearance_m
    for x, y in ((AREA_FRONT_X + dc + excess, 0.4), (-AREA_FRONT_X - dc - excess, -0.4)):
        got = free_kick_position(FIELD, x, y, CFG.line_clearance_m, dc)
        expected = (math.copysign(abs(AREA_FRONT_X) - dc, x), y) if moved else (x, y)
        assert got == pytest.approx(expected, abs=1e-12)


# ------------------------------------------------------------------ timing thresholds


@pytest.mark.parametrize("placed", [True, False], ids=["ball placed", "ball never placed"])
def test_stop_min_and_max_duration_and_kickoff_preparation(placed: bool) -> None:
    """§5.2: the restart follows the placed ball not earlier than 2 s after STOP; our
    choices: at the latest after 10 s, and NORMAL_START 3 s after PREPARE_KICKOFF."""
    match = Match()
    match.until(Command.NORMAL_START, 20 * FPS, CENTRE if placed else OFF_CENTRE)
    k_prepare = match.first(Command.PREPARE_KICKOFF_BLUE)
    assert k_prepare == frames(CFG.stop_min_duration_s if placed else CFG.stop_max_duration_s)
    assert match.states[k_prepare - 1].command is Command.STOP
    k_start = match.first(Command.NORMAL_START)
    assert k_start == k_prepare + frames(CFG.kickoff_preparation_s)
    assert match.states[k_start - 1].command is Command.PREPARE_KICKOFF_BLUE


def test_kickoff_timeout() -> None:
    """§5.4, App. D: a kick-off not taken within 10 s → FORCE_START ("no_progress")."""
    match = Match()
    k_start = match.start_play()
    k = match.until(Command.FORCE_START, 11 * FPS, CENTRE)
    assert k == k_start + frames(CFG.kickoff_timeout_s)
    assert match.states[k - 1].command is Command.NORMAL_START
    assert not match.states[k - 1].ball_in_play and match.states[k].ball_in_play
    assert [(e.kind, e.team, e.t_s) for e in match.ref.events] == [
        ("no_progress", "blue", t_of(k))]


@pytest.mark.parametrize("config", [CFG, CFG_A], ids=["Division B", "Division A"])
def test_free_kick_timeout(config: RefereeConfig) -> None:
    """§5.4, App. D: a free kick not taken within 10 s (Div B) / 5 s (Div A) →
    FORCE_START ("no_progress" for the kicker)."""
    match = Match(config)
    k_free, spot = _goal_kick_for_yellow(match)
    k = match.until(Command.FORCE_START, 11 * FPS, ball_at(*spot))
    assert k == k_free + frames(config.free_kick_timeout_s)
    assert match.states[k - 1].command is Command.DIRECT_FREE_YELLOW
    event = match.ref.events[-1]
    assert (event.kind, event.team, event.t_s) == ("no_progress", "yellow", t_of(k))


@pytest.mark.parametrize("config", [CFG, CFG_A], ids=["Division B", "Division A"])
def test_no_progress_time(config: RefereeConfig) -> None:
    """§8.1, App. D: no progress for 10 s (Div B) / 5 s (Div A) in running play → STOP."""
    match = Match(config)
    match.start_play()
    k_in = match.k
    k = match.until(Command.STOP, 11 * FPS, OFF_CENTRE)
    assert k == k_in + frames(config.no_progress_time_s)
    assert match.states[k - 1].command is Command.NORMAL_START
    assert [(e.kind, e.t_s) for e in match.ref.events] == [("no_progress", t_of(k))]


STOP_VIOLATIONS = {
    # kind: (violating robot, complying robot); the ball lies at OFF_CENTRE
    "foul_stop_speed": (bot("blue", 3, -2.0, -2.0, CFG.stop_speed_limit_mps + 0.5),
                        bot("blue", 3, -2.0, -2.0)),
    "foul_stop_distance": (bot("blue", 3, OFF_CENTRE.x_m + CFG.stop_ball_distance_m - 0.1,
                               OFF_CENTRE.y_m),
                           bot("blue", 3, OFF_CENTRE.x_m + CFG.stop_ball_distance_m + 0.5,
                               OFF_CENTRE.y_m)),
    "foul_defense_area": (bot("yellow", 3, *_outside("front", PARTLY_M
                                                     + CFG.defense_area_distance_m - 0.1)),
                          bot("yellow", 3, *_outside("front", PARTLY_M + 0.5))),
}


@pytest.mark.parametrize("kind", list(STOP_VIOLATIONS))
@pytest.mark.parametrize("extra, fouls", [(0, True), (-1, False)],
                         ids=["until grace + persist", "one frame less"])
def test_stop_grace_period(kind: str, extra: int, fouls: bool) -> None:
    """§8.4.3, §8.4.1: STOP fouls and the defense-area distance count only from 2 s
    after STOP began, and must then last 0.1 s (our choice): a violation from the start
    of STOP is a foul if it lasts to frame (2 s + 0.1 s), not if it ends a frame before."""
    bad, good = STOP_VIOLATIONS[kind]
    k_due = frames(CFG.stop_grace_s + CFG.stop_violation_persist_s)
    match = Match()
    match.hold(k_due + extra + 1, OFF_CENTRE, [bad])
    match.hold(FPS, OFF_CENTRE, [good])
    assert [(e.kind, e.t_s) for e in match.ref.events] == ([(kind, t_of(k_due))]
                                                           if fouls else [])


@pytest.mark.parametrize("kind", list(STOP_VIOLATIONS))
@pytest.mark.parametrize("extra, fouls", [(0, True), (-1, False)],
                         ids=["lasting 0.1 s", "one frame less"])
def test_stop_violation_persistence(kind: str, extra: int, fouls: bool) -> None:
    """Our choice (so one noisy sample is no foul): after the grace period a STOP
    violation must last stop_violation_persist_s (0.1 s) to be a foul."""
    bad, good = STOP_VIOLATIONS[kind]
    match = Match()
    match.hold(frames(CFG.stop_grace_s) + FPS // 2, OFF_CENTRE, [good])
    k_start = match.k
    k_due = k_start + frames(CFG.stop_violation_persist_s)
    match.hold(k_due + extra + 1 - k_start, OFF_CENTRE, [bad])
    match.hold(FPS, OFF_CENTRE, [good])
    assert [(e.kind, e.t_s) for e in match.ref.events] == ([(kind, t_of(k_due))]
                                                           if fouls else [])


@pytest.mark.parametrize("extra, again", [(0, True), (-1, False)],
                         ids=["after the cooldown", "one frame early"])
def test_foul_cooldown(extra: int, again: bool) -> None:
    """§8.4.2: the same non-stopping foul of the same robots is not raised again
    within 2 s: a second crash exactly 2 s after the first counts, a frame earlier not."""
    match = Match()
    match.start_play()
    v = (2.0 * CFG.crash_speed_mps, 0.0)
    k_first = _collide(match, v, (0.0, 0.0))
    apart = [bot("blue", 1, -1.0, 2.0), bot("yellow", 1, 0.0, 2.0)]
    match.hold(k_first + frames(CFG.foul_cooldown_s) + extra - 1 - match.k, CENTRE, apart)
    k_second = _collide(match, v, (0.0, 0.0))
    assert k_second == k_first + frames(CFG.foul_cooldown_s) + extra
    expected = [t_of(k_first), t_of(k_second)] if again else [t_of(k_first)]
    assert [e.t_s for e in match.events("foul_crash")] == expected


@pytest.mark.parametrize("extra, kind", [(0, "invalid_goal"), (1, "goal")],
                         ids=["2 s after the foul", "2 s + 1 frame"])
def test_goal_invalid_within_the_window_after_a_non_stopping_foul(extra: int,
                                                                   kind: str) -> None:
    """§7: a team's goal is invalid if it committed a non-stopping foul (here a crash,
    §8.4.2) in the last 2 s."""
    match = Match()
    match.start_play()
    ball = ball_at(1.0, 0.0)
    match.step(ball)  # in play
    k_foul = _collide(match, (2.0 * CFG.crash_speed_mps, 0.0), (0.0, 0.0), ball=ball)
    assert _crash_culprits(match) == ["blue"]
    k_goal = k_foul + frames(CFG.foul_invalidates_goal_s) + extra
    match.hold(k_goal - match.k, ball)
    match.step(ball_at(HL + MARGIN_M + 0.01, 0.0))  # in yellow's goal
    assert [(e.kind, e.team, e.t_s) for e in match.events()[1:]] == [
        (kind, "blue", t_of(k_goal))]
    assert match.states[-1].blue_goals == int(kind == "goal")


def test_half_duration_and_half_time_break() -> None:
    """§4.4.1: each half lasts half_duration_s of play from its kick-off (the clock
    pauses only in HALT by default), then the half-time break (our choice: 5 s)."""
    half_s = 1.0
    match = Match(half_duration_s=half_s)
    k_start = match.start_play()
    k_halt = match.until(Command.HALT, 2 * FPS, CENTRE)
    assert k_halt == k_start + frames(half_s)
    assert match.states[k_halt - 1].stage is Stage.NORMAL_FIRST_HALF
    assert match.states[k_halt].stage is Stage.NORMAL_HALF_TIME
    k_stop = match.until(Command.STOP, 10 * FPS, CENTRE)
    assert k_stop == k_halt + frames(CFG.half_time_break_s)
    assert match.states[k_stop - 1].stage is Stage.NORMAL_HALF_TIME
    assert match.states[k_stop].stage is Stage.NORMAL_SECOND_HALF_PRE
    k_second = match.until(Command.NORMAL_START, 10 * FPS, CENTRE)
    k_end = match.until(Command.HALT, 2 * FPS, CENTRE)
    assert k_end == k_second + frames(half_s)
    assert match.states[k_end].stage is Stage.POST_GAME


class _Listener:
    def stopped(self) -> None: ...
    def halted(self) -> None: ...
    def restarted(self) -> None: ...
    def ball_in_play(self, t: float, anchor: tuple[float, float]) -> None: ...


T_GOALS = CFG.early_termination_goals


@pytest.mark.parametrize("yellow, blue, ends", [
    (0, T_GOALS - 1, False),  # one goal short, whatever the lead
    (0, T_GOALS, True),
    (T_GOALS - 2, T_GOALS, True),  # lead 2
    (T_GOALS - 1, T_GOALS, False),  # lead 1: play on
    (T_GOALS - 1, T_GOALS + 1, True),
])
def test_early_termination(yellow: int, blue: int, ends: bool) -> None:
    """§4.4.3: the match ends once a team has 10 goals and leads by more than one."""
    game = GameController(300.0, GameConfig.from_config(CFG), _Listener())
    for _ in range(yellow):
        assert not game.score(0.0, "yellow")
    for _ in range(blue - 1):
        assert not game.score(0.0, "blue")
    assert game.score(0.0, "blue") is ends
    assert (game.stage is Stage.POST_GAME) is ends
