"""Tests for strategy.referee: stages, kick-offs, goals, ball out, STOP, no progress, fouls.

Every scenario is a synthetic sequence of camera frames at 60 Hz (frame k at
t = k / 60 s) on the Division B field (9 × 6 m, goals 1 m wide, defense areas
2 × 1 m, lines 0.01 m). A ball is fully over a line when its centre lies
0.005 + 0.0215 m beyond the line's centre. Times are asserted within one
frame, positions within 1 mm.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np
import pytest

from strategy.referee import Referee, RefereeConfig, free_kick_position
from strategy.types import (
    BallObservation,
    Command,
    GameEvent,
    RefereeState,
    RobotObservation,
    Stage,
    WorldState,
)
from vision.field import Field

FPS = 60
FRAME_S = 1.0 / FPS
FIELD = Field.division_b()
FULLY_OVER_M = 0.5 * FIELD.line_width_m + 0.0215
"""How far past a line's centre the ball centre is when the ball has fully crossed it, m."""
MM = 1e-3


def bot(team: str, robot_id: int, x: float, y: float, vx: float = 0.0,
        vy: float = 0.0) -> RobotObservation:
    return RobotObservation(team, robot_id, x, y, 0.0, vx, vy)


def ball_at(x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> BallObservation:
    return BallObservation(x, y, vx, vy)


CENTRE = ball_at(0.0, 0.0)


class Match:
    """Feeds frames k = 0, 1, 2, … (t = k / 60 s) to one referee and keeps its answers."""

    def __init__(self, half_duration_s: float = 300.0,
                 config: RefereeConfig | None = None) -> None:
        self.ref = Referee(FIELD, half_duration_s, config or RefereeConfig())
        self.k = 0
        self.states: list[RefereeState] = []

    @property
    def t(self) -> float:
        """Time of the next frame, s."""
        return self.k / FPS

    @property
    def last(self) -> RefereeState:
        return self.states[-1]

    def step(self, ball: BallObservation | None,
             robots: Sequence[RobotObservation] = ()) -> RefereeState:
        state = self.ref.update(WorldState(self.k / FPS, tuple(robots), ball))
        self.k += 1
        self.states.append(state)
        return state

    def hold(self, seconds: float, ball: BallObservation | None,
             robots: Sequence[RobotObservation] = ()) -> RefereeState:
        """A still scene for ``seconds``."""
        for _ in range(round(seconds * FPS)):
            self.step(ball, robots)
        return self.last

    def run(self, seconds: float,
            scene: Callable[[float], tuple[BallObservation | None,
                                           Sequence[RobotObservation]]]) -> RefereeState:
        """``scene(τ)`` gives ball and robots at τ = time since the first frame of this run."""
        k0 = self.k
        for _ in range(round(seconds * FPS)):
            self.step(*scene((self.k - k0) / FPS))
        return self.last

    def roll(self, seconds: float, start: tuple[float, float], velocity: tuple[float, float],
             robots: Sequence[RobotObservation] = ()) -> RefereeState:
        """The ball rolls from ``start`` at constant ``velocity``; the robots stand still."""
        vx, vy = velocity
        return self.run(seconds, lambda tau: (
            ball_at(start[0] + vx * tau, start[1] + vy * tau, vx, vy), robots))

    def until(self, command: Command, seconds: float, ball: BallObservation | None,
              robots: Sequence[RobotObservation] = ()) -> RefereeState:
        """Hold a still scene until ``command`` is issued (at most ``seconds``)."""
        for _ in range(round(seconds * FPS)):
            if self.step(ball, robots).command is command:
                return self.last
        raise AssertionError(f"{command} not issued within {seconds} s; now {self.last}")

    def start_play(self) -> float:
        """Ball at the centre, no robots, through the kick-off; the NORMAL_START time."""
        state = self.until(Command.NORMAL_START, 10.0, CENTRE)
        return state.t_s

    def first(self, predicate: Callable[[RefereeState], bool], since_s: float = 0.0) -> float:
        """Time of the first answer at or after ``since_s`` satisfying ``predicate``."""
        for state in self.states:
            if state.t_s >= since_s - 1e-9 and predicate(state):
                return state.t_s
        raise AssertionError("no such frame")

    def events(self, kind: str | None = None) -> list[GameEvent]:
        return [e for e in self.ref.events if kind is None or e.kind == kind]


def frame_after(t0: float, seconds: float) -> float:
    """Time of the first frame at or after t0 + seconds."""
    return math.ceil(round((t0 + seconds) * FPS, 6)) / FPS


def first_frame_beyond(start: float, speed: float, limit: float) -> float:
    """Time (since the roll began) of the first frame with start + speed·τ beyond limit."""
    n = 0
    while abs(start + speed * n / FPS) <= limit:
        n += 1
    return n / FPS


# ------------------------------------------------------------------ kick-off and stages


def test_match_starts_with_stop_then_kickoff_for_blue() -> None:
    match = Match()
    first = match.step(CENTRE)
    assert (first.t_s, first.stage, first.command, first.command_counter) == (
        0.0, Stage.NORMAL_FIRST_HALF_PRE, Command.STOP, 0)
    assert first.ball_placement_xy == (0.0, 0.0)
    assert first.stage_time_left_s == pytest.approx(300.0)
    assert not first.ball_in_play
    match.until(Command.NORMAL_START, 10.0, CENTRE)
    # STOP lasts the 2 s minimum (ball placed, no robot near), then 3 s preparation
    assert match.first(lambda s: s.command is Command.PREPARE_KICKOFF_BLUE) == pytest.approx(
        2.0, abs=FRAME_S)
    assert match.last.t_s == pytest.approx(5.0, abs=FRAME_S)
    assert match.last.stage is Stage.NORMAL_FIRST_HALF
    assert match.last.command_counter == 2
    assert match.last.ball_placement_xy is None
    assert not match.last.ball_in_play
    # the kick-off is in play once the ball moved 0.05 m from where it lay
    kicker = bot("blue", 1, -0.11, 0.0)
    match.step(ball_at(0.04, 0.0), [kicker])
    assert not match.last.ball_in_play
    match.step(ball_at(0.06, 0.0), [kicker])
    assert match.last.ball_in_play
    assert match.last.command is Command.NORMAL_START
    assert match.ref.events == []


def test_two_halves_end_in_post_game_and_nothing_changes_after() -> None:
    match = Match(half_duration_s=8.0)
    match.hold(40.0, CENTRE)  # nobody ever kicks: the kick-off timeout (10 s) is never reached
    changes = [(s.t_s, s.stage, s.command, s.command_counter) for i, s in enumerate(match.states)
               if i == 0 or (s.stage, s.command) != (match.states[i - 1].stage,
                                                    match.states[i - 1].command)]
    expected = [
        (0.0, Stage.NORMAL_FIRST_HALF_PRE, Command.STOP, 0),
        (2.0, Stage.NORMAL_FIRST_HALF_PRE, Command.PREPARE_KICKOFF_BLUE, 1),
        (5.0, Stage.NORMAL_FIRST_HALF, Command.NORMAL_START, 2),
        (13.0, Stage.NORMAL_HALF_TIME, Command.HALT, 3),  # 8 s of play
        (18.0, Stage.NORMAL_SECOND_HALF_PRE, Command.STOP, 4),  # 5 s break
        (20.0, Stage.NORMAL_SECOND_HALF_PRE, Command.PREPARE_KICKOFF_YELLOW, 5),
        (23.0, Stage.NORMAL_SECOND_HALF, Command.NORMAL_START, 6),
        (31.0, Stage.POST_GAME, Command.HALT, 7),
    ]
    assert len(changes) == len(expected)
    for got, want in zip(changes, expected, strict=True):
        assert got[0] == pytest.approx(want[0], abs=FRAME_S)
        assert got[1:] == want[1:]
    by_time = {round(s.t_s * FPS): s for s in match.states}
    assert by_time[9 * FPS].stage_time_left_s == pytest.approx(4.0, abs=1e-9)
    assert by_time[15 * FPS].stage_time_left_s == pytest.approx(3.0, abs=1e-9)  # break left
    assert by_time[19 * FPS].stage_time_left_s == pytest.approx(8.0)
    assert by_time[19 * FPS].ball_placement_xy == (0.0, 0.0)
    assert by_time[35 * FPS].stage_time_left_s == 0.0
    # after POST_GAME: HALT for good, whatever happens on the field
    final = match.last
    match.roll(2.0, (4.4, 0.0), (3.0, 0.0), [bot("blue", 1, 4.29, 0.0)])
    for s in match.states[-120:]:
        assert dataclasses.replace(s, t_s=final.t_s) == final
    assert match.ref.events == []


def test_half_clock_stops_during_stoppages_unless_configured() -> None:
    for stops in (True, False):
        match = Match(config=RefereeConfig(clock_stops_in_stoppages=stops))
        match.start_play()
        match.roll(1.0, (3.3, 0.0), (3.0, 0.0), [bot("blue", 1, 3.19, 0.0)])  # a goal
        at_goal = next(s for s in match.states if s.command is Command.STOP and s.t_s > 5.5)
        match.hold(2.0, ball_at(4.6, 0.0))  # the ball lies in the net, nobody places it
        assert match.last.command is Command.STOP and match.last.blue_goals == 1
        drop = at_goal.stage_time_left_s - match.last.stage_time_left_s
        assert drop == pytest.approx(0.0 if stops else match.last.t_s - at_goal.t_s, abs=1e-9)


# ------------------------------------------------------------------------------ goals


BACK_WALL_M = FIELD.half_length_m + FIELD.goal_depth_m - 0.0215
"""|x| of the ball centre when it touches a goal's back wall, m."""


def _kick_into_goal(match: Match, scorer: str, sign: float) -> float:
    """Kick from the centre at (±4, 0.4) m/s into the goal ``scorer`` attacks; the ball
    rebounds from the back wall and rolls out into the field again. Returns the kick
    frame's time."""
    t_kick = match.t
    kicker = bot(scorer, 1, -sign * 0.11, 0.0)
    match.step(ball_at(0.0, 0.0), [kicker])

    def scene(tau: float) -> tuple[BallObservation, list[RobotObservation]]:
        x, y = 4.0 * (tau + FRAME_S), 0.4 * (tau + FRAME_S)
        vx = 4.0
        if x > BACK_WALL_M:  # mirrored at the back wall
            x, vx, y = 2.0 * BACK_WALL_M - x, -vx, min(y, 0.45)
        return ball_at(sign * x, y, sign * vx, 0.4), [kicker]

    match.run(1.5, scene)
    assert abs(scene(1.5 - FRAME_S)[0].x_m) < FIELD.half_length_m  # back in the field
    return t_kick


@pytest.mark.parametrize("scorer, sign", [("blue", 1.0), ("yellow", -1.0)])
def test_goal_in_each_goal_scores_stops_and_gives_the_kickoff_to_the_conceding_team(
        scorer: str, sign: float) -> None:
    conceding = "yellow" if scorer == "blue" else "blue"
    match = Match()
    match.start_play()
    t_kick = _kick_into_goal(match, scorer, sign)
    expected_t = t_kick + first_frame_beyond(0.0, 4.0, FIELD.half_length_m + FULLY_OVER_M)
    goals = match.events("goal")
    assert len(goals) == 1
    goal = goals[0]
    assert goal.t_s == pytest.approx(expected_t, abs=FRAME_S)
    assert (goal.team, goal.robot_id) == (scorer, 1)
    # where the ball centre crossed the goal line: y = 0.4 · 4.5 / 4
    assert goal.x_m == pytest.approx(sign * 4.5, abs=MM)
    assert goal.y_m == pytest.approx(0.45, abs=MM)
    at_goal = next(s for s in match.states if s.t_s == goal.t_s)
    assert at_goal.command is Command.STOP
    assert at_goal.ball_placement_xy == (0.0, 0.0)
    assert (at_goal.blue_goals, at_goal.yellow_goals) == ((1, 0) if scorer == "blue" else (0, 1))
    # the ball bounced around in the net (and out again) during the rest of the roll:
    # nothing else was recorded
    assert [e.kind for e in match.ref.events] == ["goal"]
    # the runner puts the ball back at the centre; robots keep clear
    robots = [bot("blue", 1, -1.0, 0.0), bot("yellow", 1, 1.0, 0.0)]
    prepare = Command.PREPARE_KICKOFF_YELLOW if conceding == "yellow" else (
        Command.PREPARE_KICKOFF_BLUE)
    match.until(Command.NORMAL_START, 10.0, CENTRE, robots)
    t_prepare = match.first(lambda s: s.command is prepare, since_s=goal.t_s)
    assert t_prepare == pytest.approx(goal.t_s + 2.0, abs=FRAME_S)
    assert match.last.t_s == pytest.approx(t_prepare + 3.0, abs=FRAME_S)
    # the half's clock ran on through the stoppage (it pauses only in HALT)
    left = [s.stage_time_left_s for s in match.states if goal.t_s <= s.t_s <= match.last.t_s]
    assert max(left) - min(left) == pytest.approx(match.last.t_s - goal.t_s, abs=1e-9)


def test_goal_is_seen_through_missing_frames_and_counted_once() -> None:
    match = Match()
    match.start_play()
    kicker = bot("blue", 2, 3.29, 0.1)  # outside yellow's defense area
    match.step(ball_at(3.40, 0.1, 0.0, 0.0), [kicker])
    for n in range(1, 12):  # 6 m/s up to x = 4.5: on the line, not over it
        match.step(ball_at(3.40 + 0.1 * n, 0.1, 6.0, 0.0), [kicker])
    t_gone = match.t
    match.step(None, [kicker])  # two frames without the ball
    match.step(None, [kicker])
    t_back = match.t
    match.step(ball_at(4.62, 0.1, -3.0, 0.0), [kicker])  # seen again, rebounding from the net
    for x in (4.57, 4.52, 4.47, 4.42):  # ... and back out into the field
        match.step(ball_at(x, 0.1, -3.0, 0.0), [kicker])
    assert t_gone < t_back
    goals = match.events("goal")
    assert len(goals) == 1 and match.ref.events == goals
    assert goals[0].t_s == pytest.approx(t_back, abs=1e-9)
    assert (goals[0].team, goals[0].robot_id) == ("blue", 2)
    assert match.last.blue_goals == 1


def test_ball_over_the_goal_line_just_outside_the_post_is_no_goal() -> None:
    match = Match()
    match.start_play()
    match.roll(1.0, (3.3, 0.55), (3.0, 0.0), [bot("blue", 1, 3.19, 0.55)])
    assert [e.kind for e in match.ref.events] == ["ball_out"]
    assert match.last.blue_goals == 0


# ----------------------------------------------------------------------- ball out


@pytest.mark.parametrize("x_start, sign_y, expected_x", [
    (1.0, 1.0, 1.0), (1.0, -1.0, 1.0), (-2.5, 1.0, -2.5),
    (4.45, 1.0, 4.3),  # close to the goal line: at least 0.2 m from it
    (-4.45, -1.0, -4.3),
])
def test_ball_over_a_touch_line_gives_a_throw_in_to_the_other_team(
        x_start: float, sign_y: float, expected_x: float) -> None:
    match = Match()
    match.start_play()
    toucher = bot("blue", 4, x_start, sign_y * 2.39)
    t_roll = match.t
    match.roll(0.6, (x_start, sign_y * 2.5), (0.0, sign_y * 2.0), [toucher])
    outs = match.events("ball_out")
    assert len(outs) == 1 and match.ref.events == outs
    out = outs[0]
    assert out.t_s == pytest.approx(
        t_roll + first_frame_beyond(2.5, 2.0, FIELD.half_width_m + FULLY_OVER_M), abs=FRAME_S)
    assert (out.team, out.robot_id) == ("blue", 4)
    assert (out.x_m, out.y_m) == (pytest.approx(x_start, abs=MM), pytest.approx(sign_y * 3.0))
    stop = next(s for s in match.states if s.t_s == out.t_s)
    assert stop.command is Command.STOP and not stop.ball_in_play
    assert stop.ball_placement_xy == (pytest.approx(expected_x, abs=MM),
                                      pytest.approx(sign_y * 2.8, abs=MM))
    # the ball is placed, the robots clear: a free kick for yellow 2 s after the STOP
    placed = ball_at(*stop.ball_placement_xy)
    match.until(Command.DIRECT_FREE_YELLOW, 5.0, placed, [bot("blue", 4, 0.0, 0.0)])
    assert match.last.t_s == pytest.approx(out.t_s + 2.0, abs=FRAME_S)
    assert match.last.ball_placement_xy is None
    assert not match.last.ball_in_play


def test_throw_in_point_is_where_a_diagonal_ball_crossed_the_touch_line() -> None:
    match = Match()
    match.start_play()
    # from (0, 2) at (1, 2) m/s: crosses y = 3 at x = 0.5
    match.roll(1.0, (0.0, 2.0), (1.0, 2.0), [bot("yellow", 5, 0.0, 1.89)])
    out = match.events("ball_out")[0]
    assert (out.team, out.robot_id) == ("yellow", 5)
    assert out.x_m == pytest.approx(0.5, abs=MM)
    assert match.last.ball_placement_xy == (pytest.approx(0.5, abs=MM),
                                            pytest.approx(2.8, abs=MM))
    match.until(Command.DIRECT_FREE_BLUE, 5.0, ball_at(0.5, 2.8))


@pytest.mark.parametrize("toucher, start, velocity, restart, placement", [
    # blue attacks +x: blue last → goal kick for yellow, 1 m from the goal line
    (bot("blue", 1, 3.39, 1.5), (3.5, 1.5), (3.0, 0.0), Command.DIRECT_FREE_YELLOW, (3.5, 2.8)),
    # yellow defends +x: yellow last → corner kick for blue, 0.2 m from both lines
    (bot("yellow", 4, 3.39, -1.5), (3.5, -1.5), (3.0, 0.0), Command.DIRECT_FREE_BLUE,
     (4.3, -2.8)),
    # yellow attacks −x: yellow last → goal kick for blue
    (bot("yellow", 2, -3.39, -2.0), (-3.5, -2.0), (-3.0, 0.0), Command.DIRECT_FREE_BLUE,
     (-3.5, -2.8)),
    # blue defends −x: blue last → corner kick for yellow
    (bot("blue", 3, -3.39, 2.2), (-3.5, 2.2), (-3.0, 0.0), Command.DIRECT_FREE_YELLOW,
     (-4.3, 2.8)),
])
def test_ball_over_a_goal_line_gives_a_goal_kick_or_a_corner_kick(
        toucher: RobotObservation, start: tuple[float, float], velocity: tuple[float, float],
        restart: Command, placement: tuple[float, float]) -> None:
    match = Match()
    match.start_play()
    t_roll = match.t
    match.roll(1.0, start, velocity, [toucher])
    outs = match.events("ball_out")
    assert len(outs) == 1 and match.ref.events == outs
    out = outs[0]
    assert out.t_s == pytest.approx(t_roll + first_frame_beyond(
        start[0], velocity[0], FIELD.half_length_m + FULLY_OVER_M), abs=FRAME_S)
    assert (out.team, out.robot_id) == (toucher.team, toucher.robot_id)
    assert (out.x_m, out.y_m) == (pytest.approx(math.copysign(4.5, start[0]), abs=MM),
                                  pytest.approx(start[1], abs=MM))
    assert match.last.command is Command.STOP
    assert match.last.ball_placement_xy == (pytest.approx(placement[0], abs=MM),
                                            pytest.approx(placement[1], abs=MM))
    match.until(restart, 5.0, ball_at(*placement))
    assert match.last.t_s == pytest.approx(out.t_s + 2.0, abs=FRAME_S)


# --------------------------------------------------------------------------- STOP


def test_robot_too_fast_in_stop_is_a_foul_after_the_grace_period() -> None:
    match = Match()
    # the ball is never placed at the centre, so the STOP lasts its maximum (10 s)
    off_centre = ball_at(1.0, 1.0)
    def scene(tau: float) -> tuple[BallObservation, list[RobotObservation]]:
        return off_centre, [
            # 0.8 m/s, then 2 m/s from 1 s on
            bot("blue", 3, -4.0 + 0.8 * min(tau, 1.0) + 2.0 * max(tau - 1.0, 0.0), -2.0,
                0.8 if tau < 1.0 else 2.0),
            bot("yellow", 1, -4.0 + 1.0 * tau, 2.0, 1.0),  # within the limit
            # 2.5 m/s only during the grace period, then 0.5 m/s (wide of blue's defense
            # area, which it would otherwise come too close to)
            bot("yellow", 2, 3.0 - 2.5 * min(tau, 1.5) - 0.5 * max(tau - 1.5, 0.0), -1.5,
                -2.5 if tau < 1.5 else -0.5),
        ]

    match.run(9.0, scene)
    fouls = match.ref.events
    assert [(e.kind, e.team, e.robot_id) for e in fouls] == [("foul_stop_speed", "blue", 3)]
    # grace 2 s + 0.1 s persistence, recorded once though it goes on
    assert fouls[0].t_s == pytest.approx(2.1, abs=FRAME_S)
    assert all(s.command is Command.STOP for s in match.states)
    match.until(Command.PREPARE_KICKOFF_BLUE, 2.0, off_centre)
    assert match.last.t_s == pytest.approx(10.0, abs=FRAME_S)


def test_robot_too_close_to_the_ball_in_stop_is_a_foul_and_holds_the_restart() -> None:
    match = Match()
    squatter = bot("yellow", 2, 0.3, 0.0)
    match.until(Command.PREPARE_KICKOFF_BLUE, 12.0, CENTRE, [squatter, bot("blue", 1, -1, 0)])
    assert match.last.t_s == pytest.approx(10.0, abs=FRAME_S)  # the maximum STOP time
    fouls = match.ref.events
    assert [(e.kind, e.team, e.robot_id) for e in fouls] == [("foul_stop_distance", "yellow", 2)]
    assert fouls[0].t_s == pytest.approx(2.1, abs=FRAME_S)
    assert (fouls[0].x_m, fouls[0].y_m) == (0.3, 0.0)


def test_stop_fouls_are_counted_again_in_the_next_stoppage() -> None:
    match = Match()
    match.start_play()
    match.roll(1.0, (3.3, 0.0), (3.0, 0.0), [bot("blue", 1, 3.19, 0.0)])  # goal
    close = [bot("yellow", 2, 0.3, 0.0)]
    match.until(Command.PREPARE_KICKOFF_YELLOW, 12.0, CENTRE, close)
    kinds = [(e.kind, e.team, e.robot_id) for e in match.ref.events]
    assert kinds == [("goal", "blue", 1), ("foul_stop_distance", "yellow", 2)]


# -------------------------------------------------------------------- no progress


@pytest.mark.parametrize("config, timeout_s", [
    (RefereeConfig(), 10.0), (RefereeConfig.division_a(), 5.0)])
def test_free_kick_never_taken_becomes_force_start(config: RefereeConfig,
                                                   timeout_s: float) -> None:
    match = Match(config=config)
    match.start_play()
    match.roll(0.6, (1.0, 2.5), (0.0, 2.0), [bot("blue", 4, 1.0, 2.39)])
    placed = ball_at(1.0, 2.8)
    t_free = match.until(Command.DIRECT_FREE_YELLOW, 5.0, placed).t_s
    robots = [bot("yellow", 1, 1.0, 2.0)]  # next to the ball, never kicks
    match.until(Command.FORCE_START, timeout_s + 1.0, placed, robots)
    assert match.last.t_s == pytest.approx(t_free + timeout_s, abs=FRAME_S)
    assert match.last.ball_in_play
    assert not any(s.ball_in_play for s in match.states if t_free <= s.t_s < match.last.t_s)
    event = match.ref.events[-1]
    assert (event.kind, event.team, event.t_s) == ("no_progress", "yellow", match.last.t_s)


def test_kickoff_never_taken_becomes_force_start_after_10_s() -> None:
    match = Match()
    t_start = match.start_play()
    match.until(Command.FORCE_START, 11.0, CENTRE)
    assert match.last.t_s == pytest.approx(t_start + 10.0, abs=FRAME_S)
    assert [(e.kind, e.team) for e in match.ref.events] == [("no_progress", "blue")]


def test_no_progress_in_running_play_stops_places_the_ball_and_force_starts() -> None:
    match = Match()
    match.start_play()
    # the ball rolls into blue's defense area and stays there; nobody plays it
    kicker = bot("yellow", 1, 0.11, 0.0)
    match.step(CENTRE, [kicker])
    match.roll(1.0, (0.0, 0.0), (-4.0, 0.0), [kicker])  # reaches x = -4.0 after 1 s
    resting = ball_at(-4.0, 0.2)
    t_rest = match.t
    match.until(Command.STOP, 11.0, resting)
    assert match.last.t_s == pytest.approx(t_rest + 10.0, abs=FRAME_S)
    event = match.ref.events[-1]
    assert (event.kind, event.team) == ("no_progress", None)
    # placed at the nearest valid free-kick position: 1 m in front of the defense area
    assert match.last.ball_placement_xy == (pytest.approx(-2.5, abs=MM),
                                            pytest.approx(0.2, abs=MM))
    t_stop = match.last.t_s
    match.until(Command.FORCE_START, 5.0, ball_at(-2.5, 0.2))
    assert match.last.t_s == pytest.approx(t_stop + 2.0, abs=FRAME_S)
    assert match.last.ball_in_play


# ---------------------------------------------------------------------------- fouls


def _approach(match: Match, v_blue: float, v_yellow: float, seconds: float = 1.0) -> float:
    """Blue 1 from (−1, 2) and yellow 1 from (0, 2) drive along x until they touch,
    then stand still; the ball lies at the centre. Returns the first contact frame's time."""
    contact = 2 * 0.09 + 0.02
    k0 = match.k
    n_contact = next(n for n in range(10_000)
                     if (v_yellow - v_blue) * n / FPS + 1.0 <= contact + 1e-12)

    def scene(tau: float) -> tuple[BallObservation, list[RobotObservation]]:
        n = min(round(tau * FPS), n_contact)
        moving = round(tau * FPS) < n_contact
        return CENTRE, [
            bot("blue", 1, -1.0 + v_blue * n / FPS, 2.0, v_blue if moving else 0.0),
            bot("yellow", 1, v_yellow * n / FPS, 2.0, v_yellow if moving else 0.0),
        ]

    match.run(seconds, scene)
    return (k0 + n_contact) / FPS


@pytest.mark.parametrize("v_blue, v_yellow, culprits", [
    (2.0, 0.0, ["blue"]),  # 2 m/s relative: the faster robot fouls
    (1.0, 0.0, []),  # 1 m/s relative: no crash
    (0.0, -2.0, ["yellow"]),
    (1.0, -1.0, ["blue", "yellow"]),  # 2 m/s relative, equal speeds: both foul
    (1.9, -1.7, ["blue", "yellow"]),  # speeds differ by 0.2 < 0.3 m/s: both foul
    (2.0, -1.6, ["blue"]),  # speeds differ by 0.4 m/s: the faster fouls
])
def test_crash_fouls_the_faster_robot_or_both(v_blue: float, v_yellow: float,
                                              culprits: list[str]) -> None:
    match = Match()
    match.start_play()
    t_contact = _approach(match, v_blue, v_yellow)
    crashes = match.events("foul_crash")
    assert [e.team for e in crashes] == culprits  # once, though they stay in contact
    for e in crashes:
        assert e.robot_id == 1
        assert e.t_s == pytest.approx(t_contact, abs=FRAME_S)
    assert all(s.command is Command.NORMAL_START for s in match.states[-60:])  # no stoppage


def test_grazing_contact_is_no_crash() -> None:
    # blue passes yellow at 2 m/s, 0.19 m to the side: along the centre line only ~0.6 m/s
    match = Match()
    match.start_play()
    match.run(1.0, lambda tau: (CENTRE, [bot("blue", 1, 0.0, 1.0 + 2.0 * tau, 0.0, 2.0),
                                         bot("yellow", 1, 0.19, 2.0)]))
    assert match.ref.events == []


def test_repeated_crash_is_recorded_again_only_after_the_cooldown() -> None:
    match = Match()
    match.start_play()
    t_first = _approach(match, 2.0, 0.0, seconds=0.5)
    _approach(match, 2.0, 0.0, seconds=0.5)  # apart, and into each other again 0.5 s later
    assert len(match.events("foul_crash")) == 1
    match.hold(1.5, CENTRE)
    t_third = _approach(match, 2.0, 0.0, seconds=0.5)
    crashes = match.events("foul_crash")
    assert [e.t_s for e in crashes] == [pytest.approx(t_first, abs=FRAME_S),
                                        pytest.approx(t_third, abs=FRAME_S)]


def test_defender_entirely_in_its_own_defense_area_touching_the_ball_stops_play() -> None:
    match = Match()
    match.start_play()
    defender = bot("blue", 2, -4.0, 0.3)
    t_roll = match.t
    match.roll(1.0, (-3.0, 0.3), (-2.0, 0.0), [defender])
    fouls = match.events("foul_defense_area")
    assert len(fouls) == 2 and match.ref.events == fouls
    # standing there while the ball is in play is recorded at once, without a stoppage
    presence, foul = fouls
    assert (presence.team, presence.robot_id) == ("blue", 2)
    assert presence.t_s == pytest.approx(t_roll, abs=FRAME_S)
    assert "multiple defenders" in presence.detail and "recorded only" in presence.detail
    assert (foul.team, foul.robot_id) == ("blue", 2)
    # the ball comes within 0.09 + 0.0215 + 0.02 m of the robot's centre
    assert foul.t_s == pytest.approx(t_roll + first_frame_beyond(-3.0, -2.0, 3.8685),
                                     abs=FRAME_S)
    stop = next(s for s in match.states if s.t_s == foul.t_s)
    assert stop.command is Command.STOP
    # the nearest valid free-kick position: 1 m in front of the defense area
    assert stop.ball_placement_xy == (pytest.approx(-2.5, abs=MM), pytest.approx(0.3, abs=MM))
    match.until(Command.DIRECT_FREE_YELLOW, 5.0, ball_at(-2.5, 0.3))


@pytest.mark.parametrize("robot", [
    bot("blue", 0, -4.0, 0.3),  # the keeper may
    bot("blue", 2, -3.45, 0.3),  # only partly inside: not a foul by the 2024 rules
])
def test_keeper_or_defender_partly_inside_may_touch_the_ball(robot: RobotObservation) -> None:
    match = Match()
    match.start_play()
    match.roll(0.4, (robot.x_m + 0.5, 0.3), (-1.0, 0.0), [robot])
    match.hold(0.5, ball_at(robot.x_m + 0.11, 0.3), [robot])  # the ball rests against it
    assert match.ref.events == []
    assert match.last.command is Command.NORMAL_START


def test_attacker_touching_the_ball_in_the_opponent_defense_area_is_a_non_stopping_foul(
) -> None:
    match = Match()
    match.start_play()
    attacker = bot("yellow", 3, -3.55, 0.0)  # partly inside blue's defense area
    match.hold(0.5, ball_at(-3.66, 0.0), [attacker])  # dribbling it there for 30 frames
    fouls = match.events("foul_defense_area")
    assert [(e.team, e.robot_id) for e in fouls] == [("yellow", 3)]
    assert match.last.command is Command.NORMAL_START and match.last.ball_in_play
    # its goal right after that foul is invalid: goal kick for blue instead
    match.roll(0.5, (-3.66, 0.0), (-3.0, 0.0), [attacker])
    invalid = match.events("invalid_goal")
    assert len(invalid) == 1 and match.events("goal") == []
    assert (invalid[0].team, invalid[0].robot_id) == ("yellow", 3)
    assert (match.last.blue_goals, match.last.yellow_goals) == (0, 0)
    assert match.last.ball_placement_xy == (pytest.approx(-3.5, abs=MM),
                                            pytest.approx(2.8, abs=MM))
    match.until(Command.DIRECT_FREE_BLUE, 5.0, ball_at(-3.5, 2.8))


# ------------------------------------------------- defense-area intrusions (no touch)
#
# Blue's defense area is x ∈ [−4.5, −3.5], |y| ≤ 1 (line centres), yellow's its mirror;
# its lines (0.01 m) belong to it. A robot (radius 0.09 m) is partly inside when its
# centre is within 0.095 m of that rectangle, entirely inside when its centre lies
# 0.085 m inside it, and too close when its centre is within 0.295 m.

AWAY = ball_at(0.5, 0.5)
"""A still ball far from everyone: in play once seen after a kick-off (moved ≥ 0.05 m)."""


def _hold_in_play(match: Match, seconds: float,
                  robots: Sequence[RobotObservation]) -> float:
    """Kick-off, then the ball lies at AWAY (in play from the first frame) for ``seconds``
    while ``robots`` stand still; returns the first in-play frame's time."""
    match.start_play()
    t_in_play = match.t
    match.hold(seconds, AWAY, robots)
    assert match.states[-round(seconds * FPS)].ball_in_play
    return t_in_play


@pytest.mark.parametrize("robot, rule", [
    (bot("yellow", 3, -3.41, 0.0), "attacker in defense area"),  # overlaps the line by 5 mm
    (bot("yellow", 0, -3.6, -0.5), "attacker in defense area"),  # a keeper in the other area
    (bot("blue", 2, -3.59, 0.5), "multiple defenders"),  # entirely inside, by 5 mm
    (bot("yellow", 4, 4.0, -0.91), "multiple defenders"),  # 5 mm inside the side line
])
def test_robot_inside_a_defense_area_in_play_is_one_recorded_foul_however_long(
        robot: RobotObservation, rule: str) -> None:
    match = Match()
    t_in_play = _hold_in_play(match, 5.0, [robot])
    fouls = match.events("foul_defense_area")
    assert len(fouls) == 1 and match.ref.events == fouls
    foul = fouls[0]
    assert (foul.team, foul.robot_id) == (robot.team, robot.robot_id)
    assert foul.t_s == pytest.approx(t_in_play, abs=FRAME_S)
    assert (foul.x_m, foul.y_m) == (robot.x_m, robot.y_m)
    assert rule in foul.detail and "recorded only" in foul.detail
    # no stoppage
    assert all(s.command is Command.NORMAL_START and s.ball_in_play
               for s in match.states if s.t_s >= t_in_play - 1e-9)


@pytest.mark.parametrize("robot", [
    bot("yellow", 3, -3.40, 0.0),  # 5 mm clear of blue's defense area
    bot("yellow", 3, -3.5 + 0.07, 1.0 + 0.07),  # 0.099 m off its corner: clear
    bot("blue", 2, -3.58, 0.5),  # not entirely inside its own (by 5 mm)
    bot("blue", 2, -3.45, 0.3),  # partly inside its own: no foul
    bot("blue", 0, -4.0, 0.0),  # the keeper, in its own
    bot("yellow", 0, 4.2, -0.3),
])
def test_robot_not_far_enough_inside_or_the_keeper_is_no_intrusion(
        robot: RobotObservation) -> None:
    match = Match()
    _hold_in_play(match, 2.0, [robot])
    assert match.ref.events == []


@pytest.mark.parametrize("inside, outside", [
    (bot("yellow", 3, -3.6, 0.0), bot("yellow", 3, -3.0, 0.0)),
    (bot("blue", 2, -4.0, 0.5), bot("blue", 2, -3.0, 0.5)),
])
def test_intrusion_again_counts_only_after_the_cooldown(
        inside: RobotObservation, outside: RobotObservation) -> None:
    match = Match()
    match.start_play()
    t0 = match.t

    def scene(tau: float) -> tuple[BallObservation, list[RobotObservation]]:
        # inside for 1 s, out 0.5 s, inside 1 s (1.5 s after the foul: within the
        # 2 s cooldown), out 0.5 s, inside again 3 s after the foul
        return AWAY, [inside if tau < 1.0 or 1.5 <= tau < 2.5 or tau >= 3.0 else outside]

    match.run(4.0, scene)
    fouls = match.events("foul_defense_area")
    assert match.ref.events == fouls
    assert [(e.team, e.robot_id) for e in fouls] == [(inside.team, inside.robot_id)] * 2
    assert [e.t_s for e in fouls] == [pytest.approx(t0, abs=FRAME_S),
                                      pytest.approx(t0 + 3.0, abs=FRAME_S)]


def test_no_intrusion_fouls_before_the_ball_is_in_play() -> None:
    match = Match()
    keepers = [bot("blue", 0, -4.3, 0.0), bot("yellow", 0, 4.3, 0.0)]
    defenders = [bot("blue", 2, -4.0, 0.5), bot("yellow", 2, 4.0, -0.5)]
    match.until(Command.PREPARE_KICKOFF_BLUE, 5.0, CENTRE, keepers + defenders)
    # a kick-off is no free kick: the distance to the defense area is free
    attacker = bot("yellow", 3, -3.6, 0.0)
    match.until(Command.NORMAL_START, 5.0, CENTRE, keepers + defenders + [attacker])
    match.hold(2.0, CENTRE, keepers + defenders + [attacker])  # kick-off not taken yet
    assert match.ref.events == []
    t_kick = match.t
    match.hold(1.0, ball_at(0.06, 0.0), keepers + defenders + [attacker])  # in play now
    fouls = match.ref.events
    assert [(e.kind, e.team, e.robot_id) for e in fouls] == [
        ("foul_defense_area", "blue", 2), ("foul_defense_area", "yellow", 2),
        ("foul_defense_area", "yellow", 3)]
    assert all(e.t_s == pytest.approx(t_kick, abs=FRAME_S) for e in fouls)


def test_intrusion_is_no_foul_that_invalidates_a_goal() -> None:
    match = Match()
    attacker = bot("yellow", 3, -3.6, 0.8)  # partly inside blue's area, away from the ball
    t_in_play = _hold_in_play(match, 0.5, [attacker])
    match.roll(0.7, (-3.0, 0.0), (-3.0, 0.0), [attacker])  # into blue's goal
    assert [e.kind for e in match.ref.events] == ["foul_defense_area", "goal"]
    assert match.ref.events[0].t_s == pytest.approx(t_in_play, abs=FRAME_S)
    assert match.events("goal")[0].team == "yellow"
    assert match.last.yellow_goals == 1


# --------------------------------------------- too close to the opponent defense area


THROW_IN_SPOT = (1.0, 2.8)


def _throw_in_for_yellow(match: Match) -> float:
    """Play on; blue 4 plays the ball over the touch line at x = 1: STOP with a
    throw-in for yellow at THROW_IN_SPOT. Returns the STOP's time."""
    match.start_play()
    match.roll(0.6, (1.0, 2.5), (0.0, 2.0), [bot("blue", 4, 1.0, 2.39)])
    out = match.events("ball_out")[-1]
    assert match.last.command is Command.STOP and match.last.ball_placement_xy == (
        pytest.approx(THROW_IN_SPOT[0], abs=MM), pytest.approx(THROW_IN_SPOT[1], abs=MM))
    return out.t_s


@pytest.mark.parametrize("robot, restart", [
    # the kicking team fouls: the throw-in goes to blue
    (bot("yellow", 3, -3.21, 0.0), Command.DIRECT_FREE_BLUE),
    (bot("yellow", 3, -3.5 + 0.2, -1.0 - 0.2), Command.DIRECT_FREE_BLUE),  # 0.283 m off a corner
    # the other team fouls: yellow keeps its throw-in
    (bot("blue", 3, 3.21, 0.5), Command.DIRECT_FREE_YELLOW),
    (bot("blue", 0, 4.0, 1.2), Command.DIRECT_FREE_YELLOW),  # keepers too
])
def test_robot_too_close_to_the_opponent_defense_area_in_stop_after_the_grace_period(
        robot: RobotObservation, restart: Command) -> None:
    match = Match()
    t_stop = _throw_in_for_yellow(match)
    match.hold(5.0, ball_at(0.0, 2.8), [robot])  # the ball is not placed yet
    fouls = match.events("foul_defense_area")
    assert match.events() == match.events("ball_out") + fouls
    assert len(fouls) == 1  # it stayed there for 5 s: one foul
    foul = fouls[0]
    assert (foul.team, foul.robot_id) == (robot.team, robot.robot_id)
    assert foul.t_s == pytest.approx(t_stop + 2.0 + 0.1, abs=FRAME_S)  # grace + persistence
    assert "too close to opponent defense area" in foul.detail
    assert all(s.command is Command.STOP for s in match.states if s.t_s >= t_stop - 1e-9)
    # placed: the pending restart (changed or not) follows, still without another foul
    match.until(restart, 5.0, ball_at(*THROW_IN_SPOT), [robot])
    match.hold(1.0, ball_at(*THROW_IN_SPOT), [robot])
    assert match.events("foul_defense_area") == fouls
    assert match.last.command is restart


@pytest.mark.parametrize("robot", [
    bot("yellow", 3, -3.20, 0.0),  # keeps 0.2 m (with 5 mm to spare)
    bot("yellow", 3, -3.5 + 0.21, -1.0 - 0.21),  # 0.297 m off the corner
    bot("blue", 2, -3.3, 0.0),  # in front of its own area: no matter
])
def test_robot_keeping_the_distance_in_stop_is_no_foul(robot: RobotObservation) -> None:
    match = Match()
    _throw_in_for_yellow(match)
    match.hold(3.0, ball_at(0.0, 2.8), [robot])
    assert match.events("foul_defense_area") == []


def test_robot_too_close_during_a_free_kick_stops_play_for_the_other_team() -> None:
    match = Match()
    _throw_in_for_yellow(match)
    match.until(Command.DIRECT_FREE_YELLOW, 5.0, ball_at(*THROW_IN_SPOT))
    t_free = match.last.t_s
    lurker = bot("yellow", 3, -3.25, 0.4)
    match.hold(1.0, ball_at(*THROW_IN_SPOT), [lurker])  # free kick not taken yet
    fouls = match.events("foul_defense_area")
    assert len(fouls) == 1
    foul = fouls[0]
    assert (foul.team, foul.robot_id) == ("yellow", 3)
    # the next frame after the free kick began, plus the 0.1 s persistence
    assert foul.t_s == pytest.approx(t_free + FRAME_S + 0.1, abs=FRAME_S)
    stop = next(s for s in match.states if s.t_s == foul.t_s)
    assert stop.command is Command.STOP and not stop.ball_in_play
    assert stop.ball_placement_xy == (pytest.approx(THROW_IN_SPOT[0], abs=MM),
                                      pytest.approx(THROW_IN_SPOT[1], abs=MM))
    assert "free kick for blue" in foul.detail
    # the lurker stays: still one foul, and blue's free kick follows the STOP
    match.until(Command.DIRECT_FREE_BLUE, 5.0, ball_at(*THROW_IN_SPOT), [lurker])
    assert match.last.t_s == pytest.approx(foul.t_s + 2.0, abs=FRAME_S)
    match.hold(1.0, ball_at(*THROW_IN_SPOT), [lurker])
    assert match.events("foul_defense_area") == fouls
    # once the ball is in play, the distance is free again
    match.hold(1.0, ball_at(THROW_IN_SPOT[0] + 0.1, THROW_IN_SPOT[1]), [lurker])
    assert match.last.ball_in_play and match.events("foul_defense_area") == fouls


def test_too_close_foul_can_be_recorded_only() -> None:
    match = Match(config=RefereeConfig(defense_distance_foul_stops_play=False))
    _throw_in_for_yellow(match)
    match.until(Command.DIRECT_FREE_YELLOW, 5.0, ball_at(*THROW_IN_SPOT))
    t_free = match.last.t_s
    match.hold(1.0, ball_at(*THROW_IN_SPOT), [bot("yellow", 3, -3.25, 0.4)])
    fouls = match.events("foul_defense_area")
    assert len(fouls) == 1 and "recorded only" in fouls[0].detail
    assert fouls[0].t_s == pytest.approx(t_free + FRAME_S + 0.1, abs=FRAME_S)
    assert all(s.command is Command.DIRECT_FREE_YELLOW for s in match.states
               if s.t_s >= t_free - 1e-9)


def test_too_close_in_the_stop_before_a_kickoff_keeps_the_kickoff() -> None:
    match = Match()
    robot = bot("yellow", 3, -3.21, 0.0)
    match.hold(3.0, ball_at(0.3, 0.0), [robot])  # the ball is not at the centre yet
    fouls = match.ref.events
    assert [(e.kind, e.team, e.robot_id) for e in fouls] == [("foul_defense_area", "yellow", 3)]
    assert fouls[0].t_s == pytest.approx(2.1, abs=FRAME_S)
    assert "kick-off stands" in fouls[0].detail
    match.until(Command.PREPARE_KICKOFF_BLUE, 5.0, CENTRE, [robot])
    assert match.ref.events == fouls


# -------------------------------------------------------------------- placement rules


@pytest.mark.parametrize("point, expected", [
    ((1.0, 1.0), (1.0, 1.0)),  # valid already
    ((5.0, 3.5), (4.3, 2.8)),  # outside the field: 0.2 m inside both lines
    ((-4.0, 0.3), (-2.5, 0.3)),  # inside blue's defense area, nearest the front edge
    ((4.2, 0.9), (4.2, 2.0)),  # inside yellow's, nearest the side edge
    ((-3.0, 0.0), (-2.5, 0.0)),  # in front of the area, closer than 1 m
    ((3.0, 1.5), (3.5 - math.sqrt(0.5), 1.0 + math.sqrt(0.5))),  # off the area's corner
])
def test_free_kick_position_keeps_clear_of_lines_and_defense_areas(
        point: tuple[float, float], expected: tuple[float, float]) -> None:
    got = free_kick_position(FIELD, *point)
    assert got == (pytest.approx(expected[0], abs=1e-9), pytest.approx(expected[1], abs=1e-9))


def test_free_kick_position_on_division_a_and_the_lab() -> None:
    div_a = Field.division_a()  # defense area 3.6 × 1.8 m, field 12 × 9 m
    assert free_kick_position(div_a, -5.5, -0.2) == (pytest.approx(-3.2), pytest.approx(-0.2))
    assert free_kick_position(div_a, -5.5, -1.0) == (pytest.approx(-5.5), pytest.approx(-2.8))
    assert free_kick_position(Field.lab(), 3.0, -2.0) == (pytest.approx(2.3), pytest.approx(-1.3))


# ---------------------------------------------------------------- API and determinism


def _scripted_match() -> tuple[list[RefereeState], list[GameEvent]]:
    match = Match()
    match.start_play()
    _kick_into_goal(match, "blue", 1.0)
    match.until(Command.NORMAL_START, 10.0, CENTRE)
    match.roll(0.6, (1.0, 2.5), (0.0, 2.0), [bot("yellow", 4, 1.0, 2.39)])
    match.until(Command.DIRECT_FREE_BLUE, 5.0, ball_at(1.0, 2.8))
    _approach(match, 2.0, -0.5)
    match.hold(12.0, ball_at(1.0, 2.8))
    return match.states, match.ref.events


def test_identical_inputs_give_identical_outputs() -> None:
    states_a, events_a = _scripted_match()
    states_b, events_b = _scripted_match()
    assert repr(states_a) == repr(states_b)
    assert repr(events_a) == repr(events_b)
    assert [e.kind for e in events_a] == ["goal", "ball_out", "foul_crash", "no_progress"]


def test_drain_events_returns_each_event_once() -> None:
    match = Match()
    match.start_play()
    assert match.ref.drain_events() == []
    _kick_into_goal(match, "yellow", -1.0)
    drained = match.ref.drain_events()
    assert [e.kind for e in drained] == ["goal"]
    assert match.ref.drain_events() == []
    assert match.ref.events == drained


def test_early_termination_after_the_goal_limit() -> None:
    match = Match(config=RefereeConfig(early_termination_goals=2))
    for _ in range(2):
        match.start_play()
        _kick_into_goal(match, "blue", 1.0)
        if match.last.stage is Stage.POST_GAME:
            break
    assert match.last.stage is Stage.POST_GAME and match.last.command is Command.HALT
    assert (match.last.blue_goals, match.last.yellow_goals) == (2, 0)


def test_time_must_not_go_back() -> None:
    ref = Referee(FIELD)
    ref.update(WorldState(1.0, (), CENTRE))
    ref.update(WorldState(1.0, (), CENTRE))  # a repeated frame is fine
    with pytest.raises(ValueError):
        ref.update(WorldState(0.5, (), CENTRE))
    with pytest.raises(ValueError):
        ref.update(WorldState(math.nan, (), CENTRE))


@pytest.mark.parametrize("kwargs", [
    {"half_duration_s": 0.0},
    {"half_duration_s": -1.0},
    {"half_duration_s": math.inf},
    {"half_duration_s": math.nan},
    {"field": "division_b"},
    {"config": {"keeper_id": 0}},
])
def test_invalid_constructor_arguments_raise(kwargs: dict[str, object]) -> None:
    args: dict[str, object] = {"field": FIELD, "half_duration_s": 300.0,
                               "config": RefereeConfig()}
    args.update(kwargs)
    with pytest.raises(ValueError):
        Referee(**args)  # type: ignore[arg-type]


@pytest.mark.parametrize("kwargs", [
    {"keeper_id": -1},
    {"keeper_id": 16},
    {"keeper_id": 1.0},
    {"first_kickoff_team": "red"},
    {"robot_radius_m": 0.0},
    {"stop_speed_limit_mps": -1.5},
    {"free_kick_timeout_s": math.nan},
    {"half_time_break_s": math.inf},
    {"stop_min_duration_s": 5.0, "stop_max_duration_s": 4.0},
    {"clock_stops_in_stoppages": 1},
    {"early_termination_goals": -1},
    {"touch_margin_m": "0.02"},
    {"defense_area_distance_m": -0.2},
    {"defense_distance_foul_stops_play": 1},
])
def test_invalid_config_raises(kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        RefereeConfig(**kwargs)  # type: ignore[arg-type]


def test_noisy_observations_of_a_still_scene_give_the_clean_commands() -> None:
    # vision-like noise (ball σ 3 mm, robots σ 2 mm, velocities σ 0.05 m/s, a lost
    # ball frame now and then) must not invent touches, kicks, crashes or fouls
    rng = np.random.default_rng(7)

    def noisy_scene() -> tuple[BallObservation | None, list[RobotObservation]]:
        ball = None if rng.random() < 0.05 else ball_at(
            *rng.normal(0.0, 0.003, 2), *rng.normal(0.0, 0.05, 2))
        robots = [bot(team, i, x + rng.normal(0, 0.002), y + rng.normal(0, 0.002),
                      *rng.normal(0.0, 0.05, 2))
                  for team, i, x, y in (("blue", 0, -4.3, 0.0), ("blue", 1, -0.7, 0.0),
                                        ("yellow", 0, 4.3, 0.0), ("yellow", 1, 0.7, 0.0),
                                        ("yellow", 2, 0.7, 0.19))]  # two in contact
        return ball, robots

    noisy, clean = Match(), Match()
    for _ in range(30 * FPS):
        noisy.step(*noisy_scene())
        clean.step(CENTRE)
    changes = [[(round(s.t_s * FPS), s.command) for i, s in enumerate(m.states)
                if i == 0 or s.command is not m.states[i - 1].command] for m in (noisy, clean)]
    # the same commands; a restart may wait a frame or two for the ball to be seen again
    assert [c for _, c in changes[0]] == [c for _, c in changes[1]]
    for (k_noisy, _), (k_clean, _) in zip(changes[0], changes[1], strict=True):
        assert 0 <= k_noisy - k_clean <= 3
    assert [(e.kind, e.team) for e in noisy.ref.events] == [
        (e.kind, e.team) for e in clean.ref.events]
