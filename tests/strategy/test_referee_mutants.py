"""Tests that kill surviving mutants of the referee's decision code (docs/testing.md).

Each test drives one detector (or the game controller) directly with exact
positions and velocities on the Division B field (9 × 6 m, defense areas 2 × 1 m)
and pins a rule a mutant run (``mutmut run "strategy.referee*"``) showed no other
test pinned: a boundary, a tie-break, a default, who is named in an event, where
it lies. Event ``detail`` strings are text for people and are not asserted.
"""

from __future__ import annotations

import math

import pytest

from strategy.referee.ball_left import BallLeftConfig, BallLeftFieldDetector, crossing_fraction
from strategy.referee.config import RefereeConfig
from strategy.referee.crash import CrashConfig, CrashDetector
from strategy.referee.defense_area import (
    DefenseAreaConfig,
    DefenseAreaDistanceDetector,
    DefenseAreaPresenceDetector,
    DefenseAreaTouchDetector,
    RobotInAreas,
)
from strategy.referee.engine import Referee
from strategy.referee.game_controller import GameConfig, GameController
from strategy.referee.no_progress import NoProgressConfig, NoProgressDetector
from strategy.referee.placement import RestartSpots, free_kick_position
from strategy.referee.stop_fouls import StopFoulConfig, StopFoulDetector
from strategy.referee.touches import TouchConfig, TouchDetector, point_segment_distance
from strategy.referee.verdict import EPS_S, Cooldown
from strategy.types import BallObservation, Command, RobotObservation, WorldState
from vision.field import Field

FIELD = Field.division_b()
CFG = RefereeConfig()
SPOTS = RestartSpots(FIELD, CFG.line_clearance_m, CFG.defense_area_clearance_m)
MM = 1e-3


def bot(team: str, robot_id: int, x: float, y: float, vx: float = 0.0,
        vy: float = 0.0) -> RobotObservation:
    return RobotObservation(team, robot_id, x, y, 0.0, vx, vy)


# ------------------------------------------------------------------ verdict: cooldown


def test_cooldown_is_ready_again_after_exactly_cooldown_s() -> None:
    cd: Cooldown[str] = Cooldown(2.0)
    assert cd.ready("a", 0.0)
    cd.mark("a", 0.0)
    assert not cd.ready("a", 1.9)
    assert cd.ready("a", 2.0)
    assert cd.ready("a", 2.0 - EPS_S)  # the time tolerance, inclusive
    assert not cd.ready("a", 2.0 - 3 * EPS_S)
    assert cd.ready("b", 0.5)  # per key


# ------------------------------------------------------------------ placement


def test_free_kick_inside_a_defense_area_on_the_diagonal_leaves_through_the_front() -> None:
    """At (u, v) = (0.5, 0.5) in blue's area the front (1.5 m away) and the side (1.5 m)
    tie; the tie goes through the front: u = depth + clearance = 2 m."""
    assert free_kick_position(FIELD, -4.0, 0.5) == pytest.approx((-2.5, 0.5), abs=1e-12)
    assert free_kick_position(FIELD, -4.0, 0.6) == pytest.approx((-4.0, 2.0), abs=1e-12)


def test_restart_spots_use_their_own_defense_area_clearance() -> None:
    spots = RestartSpots(FIELD, 0.2, 0.5)
    # 0.7 m in front of blue's area (its front edge is at x = −3.5)
    assert spots.nearest(-2.8, 0.0) == pytest.approx((-2.8, 0.0), abs=1e-12)
    assert spots.nearest(-3.2, 0.0) == pytest.approx((-3.0, 0.0), abs=1e-12)


# ------------------------------------------------------------------ touches


@pytest.mark.parametrize(("p", "a", "b", "expected"), [
    ((1.0, 1.0), (0.0, 0.0), (2.0, 0.0), 1.0),                  # foot inside the segment
    ((3.0, 1.0), (0.0, 0.0), (2.0, 0.0), math.sqrt(2.0)),       # beyond B
    ((-1.0, 1.0), (0.0, 0.0), (2.0, 0.0), math.sqrt(2.0)),      # before A
    ((0.5, 1.0), (0.0, 0.0), (1.0, 0.0), 1.0),                  # unit length
    ((4.0, 6.0), (1.0, 2.0), (1.0, 2.0), 5.0),                  # zero length: distance to A
    ((5.0, 2.0), (1.0, 2.0), (4.0, 6.0), 3.2),                  # foot at s = 0.48
    ((-2.0, 6.0), (1.0, 2.0), (4.0, 6.0), 4.8),                 # foot at s = 0.28
    ((-2.0, -2.0), (1.0, 2.0), (4.0, 6.0), 5.0),                # before A, oblique
])
def test_point_segment_distance(p, a, b, expected) -> None:
    assert point_segment_distance(*p, *a, *b) == pytest.approx(expected, abs=1e-12)


# ------------------------------------------------------------------ crash

CRASH = CrashConfig.from_config(CFG)
CONTACT = 2 * CFG.robot_radius_m  # centres closer than 2·r + margin are in contact


def _crash(blue: RobotObservation, yellow: RobotObservation, config: CrashConfig = CRASH,
           prev: dict[tuple[str, int], RobotObservation] | None = None):
    return CrashDetector(config).check(1.0, [blue, yellow], prev or {})


def test_crash_uses_the_current_velocities_of_robots_not_seen_before() -> None:
    verdict = _crash(bot("blue", 1, 0.0, 0.0, vx=2.0), bot("yellow", 2, CONTACT, 0.0))
    assert [(e.kind, e.team, e.robot_id) for e in verdict.events] == [("foul_crash", "blue", 1)]
    assert verdict.fouled == ("blue",)


def test_crash_event_lies_at_the_midpoint() -> None:
    verdict = _crash(bot("blue", 1, 1.0, 2.0, vx=2.0), bot("yellow", 2, 1.0 + CONTACT, 2.0))
    (event,) = verdict.events
    assert (event.x_m, event.y_m) == pytest.approx((1.0 + 0.5 * CONTACT, 2.0), abs=1e-12)
    oblique = _crash(bot("blue", 1, -1.0, -2.0, vx=2.0, vy=2.0),
                     bot("yellow", 2, -1.0 + 0.1, -2.0 + 0.1))
    (event,) = oblique.events
    assert (event.x_m, event.y_m) == pytest.approx((-0.95, -1.95), abs=1e-12)


def test_crash_speed_is_the_relative_velocity_along_the_centre_line() -> None:
    """n = (0.6, 0.8), Δv = (2, −0.6): |Δv·n| = 1.2 − 0.48 = 0.72 m/s, no crash;
    swapping Δv's y component's sign gives 1.68 m/s, a crash."""
    d = 0.18
    nx, ny = 0.6 * d, 0.8 * d
    calm = _crash(bot("blue", 1, 0.0, 0.0, vx=2.0), bot("yellow", 2, nx, ny, vy=0.6))
    assert calm.events == ()
    hard = _crash(bot("blue", 1, 0.0, 0.0, vx=2.0), bot("yellow", 2, nx, ny, vy=-0.6))
    assert [e.team for e in hard.events] == ["blue"]


def test_crash_at_exactly_crash_speed_is_no_foul() -> None:
    at = _crash(bot("blue", 1, 0.0, 0.0, vx=1.5), bot("yellow", 2, CONTACT, 0.0))
    assert at.events == ()
    above = _crash(bot("blue", 1, 0.0, 0.0, vx=1.5 + 1e-9), bot("yellow", 2, CONTACT, 0.0))
    assert [e.team for e in above.events] == ["blue"]


def test_crash_culprit_compares_full_speeds() -> None:
    # blue |v| = 2.0 (1.6 along the line, 1.2 across), yellow |v| = 2.0 across: drawn
    drawn = _crash(bot("blue", 1, 0.0, 0.0, vx=1.6, vy=1.2),
                   bot("yellow", 2, CONTACT, 0.0, vy=2.0))
    assert sorted(e.team for e in drawn.events) == ["blue", "yellow"]
    # blue 1.6 along the line, yellow 1.5 across: speeds differ by 0.1 < 0.3: drawn
    drawn2 = _crash(bot("blue", 1, 0.0, 0.0, vx=1.6), bot("yellow", 2, CONTACT, 0.0, vy=1.5))
    assert sorted(e.team for e in drawn2.events) == ["blue", "yellow"]


def test_crash_drawn_speed_difference_is_exclusive_and_ties_foul_yellow() -> None:
    cfg = CrashConfig.from_config(RefereeConfig(crash_drawn_speed_difference_mps=0.25))
    # speeds 1.75 and 1.5 differ by exactly 0.25: not drawn, the faster (blue) fouls
    verdict = _crash(bot("blue", 1, 0.0, 0.0, vx=1.75), bot("yellow", 2, CONTACT, 0.0, vx=-1.5),
                     cfg)
    assert [e.team for e in verdict.events] == ["blue"]
    # no drawn band and equal speeds: the else branch names yellow
    cfg0 = CrashConfig.from_config(RefereeConfig(crash_drawn_speed_difference_mps=0.0))
    tie = _crash(bot("blue", 1, 0.0, 0.0, vx=1.0), bot("yellow", 2, CONTACT, 0.0, vx=-1.0), cfg0)
    assert [e.team for e in tie.events] == ["yellow"]


def test_crash_cooldown_is_per_pair() -> None:
    det = CrashDetector(CRASH)
    first = det.check(1.0, [bot("blue", 1, 0.0, 0.0, vx=2.0), bot("yellow", 2, CONTACT, 0.0)],
                      {})
    assert len(first.events) == 1
    other = det.check(1.5, [bot("blue", 3, 2.0, 0.0, vx=2.0),
                            bot("yellow", 4, 2.0 + CONTACT, 0.0)], {})
    assert [(e.team, e.robot_id) for e in other.events] == [("blue", 3)]


# ------------------------------------------------------------------ ball left the field

BALL_LEFT = BallLeftConfig.from_config(CFG)
FULL_X = FIELD.half_length_m + 0.5 * FIELD.line_width_m + CFG.ball_radius_m
FULL_Y = FIELD.half_width_m + 0.5 * FIELD.line_width_m + CFG.ball_radius_m


def _left(ball: BallObservation, prev: BallObservation | None, toucher, *, t: float = 10.0,
          fouled_at: dict[str, float] | None = None, config: BallLeftConfig = BALL_LEFT):
    det = BallLeftFieldDetector(FIELD, config, SPOTS)
    return det.check(t, ball, prev, toucher, (0, 0), fouled_at or {})


def test_crossing_fraction_is_within_0_1() -> None:
    assert crossing_fraction(0.0, 1.0, 0.25) == 0.25
    assert crossing_fraction(0.0, 1.0, 2.0) == 1.0
    assert crossing_fraction(0.0, 1.0, -1.0) == 0.0
    assert crossing_fraction(1.0, 1.0, 3.0) == 0.0


def test_ball_over_the_touch_line_nobody_touched_is_force_start() -> None:
    verdict = _left(BallObservation(1.0, FULL_Y + 0.01), BallObservation(1.0, 2.9), None)
    (event,) = verdict.events
    assert (event.kind, event.team, event.robot_id) == ("ball_out", None, None)
    assert verdict.stoppage is not None
    assert verdict.stoppage.restart is Command.FORCE_START
    assert verdict.stoppage.placement == pytest.approx((1.0, 2.8), abs=MM)


def test_ball_over_the_goal_line_nobody_touched_is_a_goal_kick() -> None:
    verdict = _left(BallObservation(FULL_X + 0.01, 2.0), BallObservation(4.4, 2.0), None)
    (event,) = verdict.events
    assert (event.kind, event.team, event.robot_id) == ("ball_out", None, None)
    assert verdict.stoppage.restart is Command.DIRECT_FREE_YELLOW  # yellow defends +x
    assert verdict.stoppage.placement == pytest.approx((3.5, 2.8), abs=MM)


def _goal_for_blue(t: float, foul_t: float | None, window: float, toucher=None):
    """Blue scores into yellow's goal (+x) at ``t``; blue fouled at ``foul_t``."""
    config = BallLeftConfig(CFG.ball_radius_m, CFG.line_clearance_m, CFG.goal_kick_distance_m,
                            window)
    fouled = {} if foul_t is None else {"blue": foul_t}
    return _left(BallObservation(FULL_X + 0.01, 0.0), BallObservation(4.4, 0.0), toucher, t=t,
                 fouled_at=fouled, config=config)


@pytest.mark.parametrize(("t", "foul_t", "window", "invalid"), [
    (5.0, 5.0, 0.0, False),            # no window: a foul at the same instant does not count
    (5.0, 4.7, 0.5, True),             # 0.3 s before, within a 0.5 s window
    (2.0, 0.0, 2.0, True),             # exactly the window before
    (2.0 + EPS_S, 0.0, 2.0, True),     # ... within the time tolerance
    (2.0 + 3 * EPS_S, 0.0, 2.0, False),
    (2.1, 0.0, 2.0, False),
])
def test_goal_invalid_within_the_foul_window(t: float, foul_t: float, window: float,
                                             invalid: bool) -> None:
    verdict = _goal_for_blue(t, foul_t, window)
    (event,) = verdict.events
    assert event.kind == ("invalid_goal" if invalid else "goal")
    assert event.t_s == t
    assert verdict.goal_for == (None if invalid else "blue")


def test_invalid_goal_names_the_would_be_scorer() -> None:
    """The event's team is the scorer's even when yellow touched last (then no robot),
    and its robot is the scorer's last toucher."""
    yellow_touch = bot("yellow", 4, 4.3, 0.0)
    verdict = _goal_for_blue(5.0, 4.0, 2.0, yellow_touch)
    (event,) = verdict.events
    assert (event.kind, event.team, event.robot_id) == ("invalid_goal", "blue", None)
    assert verdict.stoppage.restart is Command.DIRECT_FREE_BLUE  # yellow touched: corner kick
    blue_touch = bot("blue", 3, 4.3, 0.0)
    verdict = _goal_for_blue(5.0, 4.0, 2.0, blue_touch)
    (event,) = verdict.events
    assert (event.kind, event.team, event.robot_id) == ("invalid_goal", "blue", 3)
    assert verdict.stoppage.restart is Command.DIRECT_FREE_YELLOW  # goal kick
    nobody = _goal_for_blue(5.0, 4.0, 2.0, None)
    (event,) = nobody.events
    assert (event.kind, event.team, event.robot_id) == ("invalid_goal", "blue", None)


# ------------------------------------------------------------------ game controller


class _Listener:
    def stopped(self) -> None: ...

    def halted(self) -> None: ...

    def restarted(self) -> None: ...

    def ball_in_play(self, t: float, anchor) -> None: ...


def _game(goals_to_end: int) -> GameController:
    cfg = GameConfig.from_config(RefereeConfig(early_termination_goals=goals_to_end))
    return GameController(300.0, cfg, _Listener())


@pytest.mark.parametrize(("target", "scorers", "ends_at"), [
    (0, ["blue", "blue", "blue"], None),            # 0: never ends early
    (1, ["blue", "blue"], 2),                       # 2:0 reaches 1 with a lead of 2
    (2, ["blue", "yellow", "blue"], None),          # 2:1, a lead of one goes on
    (2, ["blue", "yellow", "blue", "blue"], 4),     # 3:1
])
def test_early_termination(target: int, scorers: list[str], ends_at: int | None) -> None:
    game = _game(target)
    ended = [game.score(float(k), s) for k, s in enumerate(scorers, start=1)]
    expected = [k == ends_at for k in range(1, len(scorers) + 1)]
    assert ended == expected


def test_halt_clears_placement_pending_and_in_play() -> None:
    game = _game(10)
    game.stop(1.0, (1.0, 2.0), Command.FORCE_START)
    game.check_stop_done(12.0, None, [])  # stop_max_duration_s passed: FORCE_START, in play
    assert game.command is Command.FORCE_START and game.in_play
    game.stop(13.0, (1.0, 2.0), Command.DIRECT_FREE_BLUE)
    game.halt(14.0)
    state = game.output(14.0)
    assert (state.command, state.ball_placement_xy) == (Command.HALT, None)
    assert game.pending is None
    assert game.in_play is False


def _play_game(clock_stops: bool) -> GameController:
    cfg = GameConfig.from_config(RefereeConfig(clock_stops_in_stoppages=clock_stops))
    game = GameController(300.0, cfg, _Listener())
    centre = BallObservation(0.0, 0.0)
    game.begin(0.0)
    game.check_stop_done(2.0, centre, [])      # placed: PREPARE_KICKOFF_BLUE
    game.check_kickoff_ready(5.0, centre)      # NORMAL_START: the first half begins
    game.set_clock(5.0)
    return game


def test_half_clock_adds_up_its_runs_when_it_stops_in_stoppages() -> None:
    game = _play_game(clock_stops=True)
    game.stop(15.0, (1.0, 1.0), Command.FORCE_START)
    game.set_clock(15.0)                       # 10 s used
    game.check_stop_done(25.0, None, [])       # stop_max_duration_s: FORCE_START
    game.set_clock(25.0)
    assert game.output(30.0).stage_time_left_s == pytest.approx(300.0 - 15.0, abs=1e-9)
    game.stop(35.0, (1.0, 1.0), Command.FORCE_START)
    assert game.in_play is False
    game.set_clock(35.0)                       # 10 + 10 s used
    assert game.output(40.0).stage_time_left_s == pytest.approx(300.0 - 20.0, abs=1e-9)


def test_a_restart_takes_the_ball_where_it_lies_as_its_reference() -> None:
    game = _play_game(clock_stops=False)
    game.stop(20.0, (1.0, 1.0), Command.DIRECT_FREE_BLUE)
    game.check_stop_done(30.0, BallObservation(2.0, -1.0), [])  # not placed, but time is up
    assert game.command is Command.DIRECT_FREE_BLUE
    assert game.in_play_ref == (2.0, -1.0)
    assert game.output(30.0).ball_in_play is False
    assert game.in_play is False
    game.stop(40.0, (1.0, 1.0), Command.DIRECT_FREE_YELLOW)
    game.check_stop_done(50.0, None, [])       # ball unseen: the placement is the reference
    assert game.in_play_ref == (1.0, 1.0)


class _Recorder(_Listener):
    def __init__(self) -> None:
        self.anchors: list[tuple[float, object]] = []

    def ball_in_play(self, t: float, anchor) -> None:
        self.anchors.append((t, anchor))


@pytest.mark.parametrize(("ball", "anchor"), [
    (BallObservation(0.03, 0.0), (0.03, 0.0)),  # seen: where it lies
    (None, (0.0, 0.0)),                          # unseen: the kick-off's reference
])
def test_ball_in_play_after_a_kickoff_timeout_is_anchored_at_the_ball(ball, anchor) -> None:
    listener = _Recorder()
    game = GameController(300.0, GameConfig.from_config(CFG), listener)
    centre = BallObservation(0.0, 0.0)
    game.begin(0.0)
    game.check_stop_done(2.0, centre, [])
    game.check_kickoff_ready(5.0, centre)
    event = game.check_ball_in_play(15.0, ball)  # kickoff_timeout_s: FORCE_START
    assert event is not None and event.kind == "no_progress"
    assert listener.anchors == [(15.0, anchor)]


# ------------------------------------------------------------------ no progress

NO_PROGRESS = NoProgressConfig.from_config(CFG)  # 10 s within 0.1 m


def _no_progress_times(balls: list[tuple[float, BallObservation | None]],
                       anchor=(0.0, 0.0)):
    det = NoProgressDetector(NO_PROGRESS, SPOTS)
    det.start(0.0, anchor)
    fired = []
    for t, ball in balls:
        verdict = det.check(t, ball)
        if verdict.events:
            fired.append((t, verdict))
    return fired


@pytest.mark.parametrize("moved", [(0.15, 0.0), (0.0, 0.15)])
def test_no_progress_restarts_its_clock_when_the_ball_moves_along_either_axis(moved) -> None:
    frames = [(5.0, BallObservation(*moved)), (10.0, BallObservation(*moved)),
              (15.0, BallObservation(*moved))]
    assert [t for t, _ in _no_progress_times(frames)] == [15.0]


def test_no_progress_radius_is_inclusive_and_the_deadline_has_the_time_tolerance() -> None:
    at_radius = BallObservation(0.1, 0.0)
    frames = [(5.0, at_radius), (10.0 - EPS_S, at_radius)]
    fired = _no_progress_times(frames)
    assert [t for t, _ in fired] == [10.0 - EPS_S]


def test_no_progress_event_is_at_the_ball_or_at_the_anchor_when_unseen() -> None:
    (_, seen), = _no_progress_times([(10.0, BallObservation(1.05, 1.0))], anchor=(1.0, 1.0))
    (event,) = seen.events
    assert (event.t_s, event.kind, event.team, event.robot_id) == (10.0, "no_progress", None,
                                                                   None)
    assert (event.x_m, event.y_m) == (1.05, 1.0)
    assert seen.stoppage.placement == pytest.approx((1.05, 1.0), abs=1e-12)
    assert seen.stoppage.restart is Command.FORCE_START
    (_, unseen), = _no_progress_times([(10.0, None)], anchor=(1.0, 1.0))
    (event,) = unseen.events
    assert (event.x_m, event.y_m) == (1.0, 1.0)


def test_referee_no_progress_with_the_ball_never_seen() -> None:
    """Ball unseen throughout: STOP ends after stop_max_duration_s, the kick-off is
    forced after kickoff_timeout_s (blue), and 10 s later running play has made no
    progress (team None) at the centre, the last reference."""
    ref = Referee(FIELD, 300.0, CFG)
    for k in range(60 * 40):
        seen = k == 60 * 30  # one sighting in running play, the first of the match
        ref.update(WorldState(k / 60.0, (), BallObservation(0.0, 0.0) if seen else None))
    kinds = [(e.kind, e.team, round(e.t_s, 3)) for e in ref.events]
    assert kinds[:2] == [("no_progress", "blue", 23.0), ("no_progress", None, 33.0)]
    assert (ref.events[1].x_m, ref.events[1].y_m) == (0.0, 0.0)


# ------------------------------------------------------------------ defense-area presence


def _presence(robots: list[RobotObservation], config: RefereeConfig = CFG):
    area_cfg = DefenseAreaConfig.from_config(config)
    det = DefenseAreaPresenceDetector(area_cfg, RobotInAreas(FIELD, config.robot_radius_m))
    return det.check(1.0, robots, ())


def test_defender_entirely_inside_its_own_area_is_recorded() -> None:
    verdict = _presence([bot("blue", 3, -4.2, 0.0), bot("blue", 0, -4.2, 0.5)])  # 0: keeper
    assert [(e.kind, e.team, e.robot_id) for e in verdict.events] == [
        ("foul_defense_area", "blue", 3)]


def test_attacker_with_its_edge_exactly_on_the_area_line_is_not_inside() -> None:
    """Robot radius chosen so that the gap is exactly 0: 0.25 m from the area's
    rectangle, less half a line width, is the radius."""
    radius = 0.25 - 0.5 * FIELD.line_width_m
    config = RefereeConfig(robot_radius_m=radius)
    assert RobotInAreas(FIELD, radius).gap("blue", -4.0, 1.25) == 0.0
    assert _presence([bot("yellow", 2, -4.0, 1.25)], config).events == ()
    inside = _presence([bot("yellow", 2, -4.0, 1.2499)], config)
    assert [(e.team, e.robot_id) for e in inside.events] == [("yellow", 2)]


# ------------------------------------------------------------------ ball left: geometry

MARGIN = 0.5 * FIELD.line_width_m + CFG.ball_radius_m  # as BallLeftFieldDetector forms it
EDGE_X = FIELD.half_length_m + MARGIN
EDGE_Y = FIELD.half_width_m + MARGIN
GOAL_BACK_X = FIELD.half_length_m + FIELD.goal_depth_m  # 4.68 m


def test_ball_exactly_fully_on_a_line_has_not_left() -> None:
    blue_touch = bot("blue", 3, 0.0, 0.0)
    assert _left(BallObservation(EDGE_X, 2.0), BallObservation(4.4, 2.0), blue_touch).events == ()
    assert _left(BallObservation(1.0, EDGE_Y), BallObservation(1.0, 2.9), blue_touch).events == ()
    assert _left(BallObservation(1.0, 3.0), BallObservation(1.0, 2.9), blue_touch).events == ()


def test_ball_out_without_a_previous_sighting() -> None:
    verdict = _left(BallObservation(1.0, 3.1), None, bot("blue", 3, 0.0, 0.0))
    (event,) = verdict.events
    assert (event.kind, event.team, event.robot_id) == ("ball_out", "blue", 3)
    assert (event.x_m, event.y_m) == pytest.approx((1.0, 3.0), abs=1e-12)


def test_touch_line_crossing_point_on_a_diagonal() -> None:
    verdict = _left(BallObservation(1.3, 3.2), BallObservation(1.0, 2.9), bot("blue", 3, 0, 0))
    (event,) = verdict.events
    assert (event.x_m, event.y_m) == pytest.approx((1.1, 3.0), abs=1e-9)


def test_corner_the_line_crossed_fully_first_decides() -> None:
    blue_touch = bot("blue", 3, 4.0, 2.5)
    # (4.4, 2.9) → (4.6, 3.2): fully over the touch line at s = 0.42, the goal line at 0.63
    touch = _left(BallObservation(4.6, 3.2), BallObservation(4.4, 2.9), blue_touch)
    (event,) = touch.events
    assert (event.x_m, event.y_m) == pytest.approx((4.4 + 0.2 / 3.0, 3.0), abs=1e-9)
    assert touch.stoppage.placement == pytest.approx((4.3, 2.8), abs=MM)  # throw-in
    # (4.45, 2.95) → (4.65, 3.05): the goal line at s = 0.38, the touch line at 0.77
    goal_line = _left(BallObservation(4.65, 3.05), BallObservation(4.45, 2.95), blue_touch)
    (event,) = goal_line.events
    assert event.x_m == pytest.approx(FIELD.half_length_m, abs=1e-12)
    assert goal_line.stoppage.placement == pytest.approx((3.5, 2.8), abs=MM)  # goal kick


@pytest.mark.parametrize(("prev", "now", "goal"), [
    ((4.4, 0.3), (4.7, 0.45), True),    # fully over the goal line at y = 0.36: goal
    ((4.4, 0.3), (4.7, 0.9), False),    # ... at y = 0.55, outside the post, and now behind
    ((4.4, 0.3), (4.6, 0.6), True),     # at y = 0.49 inside, though now seen beside the goal
    ((4.45, 1.0), (4.67, 0.45), True),  # path outside the post, but seen inside the goal
    ((4.45, 1.0), (GOAL_BACK_X, 0.45), True),  # ... at its back line
])
def test_goal_by_the_path_or_seen_in_the_goal(prev, now, goal: bool) -> None:
    verdict = _left(BallObservation(*now), BallObservation(*prev), bot("blue", 3, 4.0, 0.0))
    (event,) = verdict.events
    assert event.kind == ("goal" if goal else "ball_out")
    assert verdict.goal_for == ("blue" if goal else None)


# ------------------------------------------------------------------ game controller: restarts


def _kickoff_prepared(listener=None) -> GameController:
    game = GameController(300.0, GameConfig.from_config(CFG), listener or _Listener())
    game.begin(0.0)
    game.check_stop_done(2.0, BallObservation(0.0, 0.0), [])  # PREPARE_KICKOFF_BLUE at 2 s
    return game


def test_kickoff_starts_after_exactly_the_preparation_time_from_where_the_ball_lies() -> None:
    game = _kickoff_prepared()
    game.check_kickoff_ready(2.0 + 3.0 - 3 * EPS_S, BallObservation(0.02, 0.01))
    assert game.command is Command.PREPARE_KICKOFF_BLUE
    game.check_kickoff_ready(2.0 + 3.0 - EPS_S, BallObservation(0.02, 0.01))
    assert game.command is Command.NORMAL_START
    assert game.in_play_ref == (0.02, 0.01)
    unseen = _kickoff_prepared()
    unseen.check_kickoff_ready(5.0, None)
    assert unseen.in_play_ref == (0.0, 0.0)


@pytest.mark.parametrize(("ball", "in_play"), [
    (BallObservation(0.05, 0.0), True),     # exactly ball_in_play_distance_m
    (BallObservation(0.0, 0.06), True),     # along y
    (BallObservation(0.049, 0.0), False),
])
def test_ball_in_play_after_moving_the_in_play_distance(ball, in_play: bool) -> None:
    listener = _Recorder()
    game = _kickoff_prepared(listener)
    game.check_kickoff_ready(5.0, BallObservation(0.0, 0.0))
    assert game.check_ball_in_play(6.0, ball) is None
    assert game.in_play is in_play
    assert listener.anchors == ([(6.0, (ball.x_m, ball.y_m))] if in_play else [])


def test_kickoff_not_taken_is_forced_at_exactly_the_timeout_at_the_ball() -> None:
    game = _kickoff_prepared()
    game.check_kickoff_ready(5.0, BallObservation(0.0, 0.0))
    assert game.check_ball_in_play(5.0 + 10.0 - 3 * EPS_S, BallObservation(0.03, 0.0)) is None
    event = game.check_ball_in_play(5.0 + 10.0 - EPS_S, BallObservation(0.03, 0.0))
    assert event is not None
    assert (event.kind, event.team, event.robot_id, event.x_m, event.y_m) == (
        "no_progress", "blue", None, 0.03, 0.0)
    assert game.command is Command.FORCE_START
    unseen = _kickoff_prepared()
    unseen.check_kickoff_ready(5.0, BallObservation(0.01, 0.02))
    event = unseen.check_ball_in_play(15.0, None)
    assert (event.x_m, event.y_m) == (0.01, 0.02)


def test_fresh_game_controller_is_halted_with_nothing_pending() -> None:
    game = GameController(300.0, GameConfig.from_config(CFG), _Listener())
    assert (game.command, game.pending, game.in_play, game.in_play_ref, game.t_stop) == (
        Command.HALT, None, False, (0.0, 0.0), 0.0)
    state = game.output(0.0)
    assert (state.ball_placement_xy, state.ball_in_play) == (None, False)


def test_second_half_is_prepared_exactly_after_the_break_for_the_other_team() -> None:
    cfg = GameConfig.from_config(RefereeConfig(first_kickoff_team="yellow"))
    game = GameController(300.0, cfg, _Listener())
    centre = BallObservation(0.0, 0.0)
    game.begin(0.0)
    game.check_stop_done(2.0, centre, [])
    assert game.command is Command.PREPARE_KICKOFF_YELLOW
    game.check_kickoff_ready(5.0, centre)
    game.set_clock(5.0)
    assert game.advance_stage(305.0)           # 300 s played: half time
    assert game.command is Command.HALT
    assert not game.advance_stage(310.0 - 3 * EPS_S)
    assert game.advance_stage(305.0 + 5.0 - EPS_S)
    assert (game.command, game.pending) == (Command.STOP, Command.PREPARE_KICKOFF_BLUE)


def _stopped_game() -> GameController:
    game = _play_game(clock_stops=False)
    game.stop(20.0, (0.0, 0.0), Command.DIRECT_FREE_BLUE)
    return game


@pytest.mark.parametrize(("ball", "robots", "ready"), [
    (BallObservation(0.15, 0.0), [], True),               # exactly the placement tolerance
    (BallObservation(0.0, 0.2), [], False),               # 0.2 m off along y
    (BallObservation(0.0, 0.0, 0.1, 0.0), [], True),      # exactly the stationary speed
    (BallObservation(0.0, 0.0, 0.2, 0.0), [], False),     # rolling along x
    (BallObservation(0.0, 0.0, 0.0, 0.2), [], False),     # rolling along y
    (BallObservation(0.0, 0.0), [bot("blue", 1, 0.45, 0.0)], True),   # exactly clear
    (BallObservation(0.0, 0.0), [bot("blue", 1, 0.0, 0.5)], True),    # clear along y
    (BallObservation(0.0, 0.0), [bot("blue", 1, 0.3, 0.3)], False),   # 0.42 m: too close
])
def test_stop_ends_when_the_ball_is_placed_still_and_the_robots_are_clear(
        ball, robots, ready: bool) -> None:
    game = _stopped_game()
    game.check_stop_done(23.0, ball, robots)
    assert game.command is (Command.DIRECT_FREE_BLUE if ready else Command.STOP)


@pytest.mark.parametrize("where", [(0.3, 0.0), (0.0, 0.3)])
def test_stop_clearance_is_measured_from_the_ball(where) -> None:
    """Ball placed at ±0.3 m, the robot on the other side, 0.6 m away: clear."""
    game = _play_game(clock_stops=False)
    game.stop(20.0, where, Command.DIRECT_FREE_BLUE)
    robot = bot("blue", 1, -where[0], -where[1])
    game.check_stop_done(23.0, BallObservation(*where), [robot])
    assert game.command is Command.DIRECT_FREE_BLUE


# ------------------------------------------------------------------ config validation


def test_config_edges_that_are_valid() -> None:
    RefereeConfig(keeper_id=15, early_termination_goals=0, stop_min_duration_s=2.0,
                  stop_max_duration_s=2.0, crash_drawn_speed_difference_mps=0.0)
    with pytest.raises(ValueError, match="early_termination_goals"):
        RefereeConfig(early_termination_goals=2.5)
    with pytest.raises(ValueError, match="keeper_id"):
        RefereeConfig(keeper_id=16)


# ------------------------------------------------------------------ defense-area touch

AREA_CFG = DefenseAreaConfig.from_config(CFG)
AREAS = RobotInAreas(FIELD, CFG.robot_radius_m)


def _touch_detector(config: RefereeConfig = CFG) -> DefenseAreaTouchDetector:
    return DefenseAreaTouchDetector(DefenseAreaConfig.from_config(config),
                                    RobotInAreas(FIELD, config.robot_radius_m), SPOTS)


def test_defender_touch_stops_play_and_keeps_the_attackers_foul() -> None:
    defender = bot("yellow", 3, 4.2, 0.2)                 # entirely inside its own area (+x)
    attacker = bot("yellow", 5, -3.45, 0.0)               # partly inside blue's area
    verdict = _touch_detector().check(7.0, [attacker, defender], BallObservation(4.1, 0.3))
    assert [(e.t_s, e.team, e.robot_id, e.x_m, e.y_m) for e in verdict.events] == [
        (7.0, "yellow", 5, -3.45, 0.0), (7.0, "yellow", 3, 4.2, 0.2)]
    assert verdict.fouled == ("yellow",)
    assert verdict.stoppage.restart is Command.DIRECT_FREE_BLUE
    assert verdict.stoppage.placement == pytest.approx(SPOTS.nearest(4.1, 0.3), abs=1e-12)
    unseen = _touch_detector().check(7.0, [defender], None)
    assert unseen.stoppage.placement == pytest.approx(SPOTS.nearest(4.2, 0.2), abs=1e-12)


def test_two_defenders_touching_the_first_stops_play_the_second_is_recorded() -> None:
    first, second = bot("blue", 3, -4.2, 0.2), bot("blue", 4, -4.2, -0.2)
    verdict = _touch_detector().check(7.0, [first, second], BallObservation(-4.2, 0.0))
    assert sorted(e.robot_id for e in verdict.events) == [3, 4]
    assert verdict.stoppage.restart is Command.DIRECT_FREE_YELLOW


def test_defender_touch_is_recorded_only_when_configured() -> None:
    det = _touch_detector(RefereeConfig(defender_foul_stops_play=False))
    verdict = det.check(7.0, [bot("blue", 3, -4.2, 0.2)], BallObservation(-4.2, 0.0))
    assert [(e.team, e.robot_id) for e in verdict.events] == [("blue", 3)]
    assert verdict.stoppage is None


def test_attacker_touch_is_one_foul_per_episode_and_not_again_within_the_cooldown() -> None:
    det = _touch_detector()
    attacker = bot("yellow", 5, -3.45, 0.0)
    fouls = []
    for k in range(181):                         # 3 s of touching at 60 Hz
        fouls += det.check(k / 60.0, [attacker], None).events
    assert len(fouls) == 1
    det.check(3.05, [], None)                    # released
    assert len(det.check(3.1, [attacker], None).events) == 1  # a new episode, cooldown over
    det2 = _touch_detector()
    assert len(det2.check(0.0, [attacker], None).events) == 1
    det2.check(0.5, [], None)
    assert det2.check(1.0, [attacker], None).events == ()  # a new episode within the cooldown
    det2.check(1.5, [], None)
    assert len(det2.check(2.5, [attacker], None).events) == 1


def test_attacker_with_its_edge_exactly_on_the_line_touching_is_no_foul() -> None:
    radius = 0.25 - 0.5 * FIELD.line_width_m
    det = _touch_detector(RefereeConfig(robot_radius_m=radius))
    assert det.check(1.0, [bot("yellow", 2, -4.0, 1.25)], None).events == ()


def test_division_a_timings() -> None:
    a, b = RefereeConfig.division_a(), RefereeConfig.division_b()
    assert (a.free_kick_timeout_s, a.no_progress_time_s) == (5.0, 5.0)
    assert a == RefereeConfig(free_kick_timeout_s=5.0, no_progress_time_s=5.0)
    assert b == RefereeConfig()


# ------------------------------------------------------------------ crash: contacts


def test_crash_contact_distance_is_inclusive_and_coincident_robots_are_skipped() -> None:
    contact = 2.0 * CFG.robot_radius_m + CFG.crash_contact_margin_m
    at = _crash(bot("blue", 1, 0.0, 0.0, vx=2.0), bot("yellow", 2, contact, 0.0))
    assert [e.team for e in at.events] == ["blue"]
    beyond = _crash(bot("blue", 1, 0.0, 0.0, vx=2.0),
                    bot("yellow", 2, math.nextafter(contact, 1.0), 0.0))
    assert beyond.events == ()
    assert _crash(bot("blue", 1, 1.0, 1.0, vx=2.0), bot("yellow", 2, 1.0, 1.0)).events == ()


def test_every_new_contact_of_a_frame_is_judged() -> None:
    det = CrashDetector(CRASH)
    robots = [bot("blue", 1, 0.0, 0.0, vx=2.0), bot("blue", 3, 2.0, 0.0, vx=2.0),
              bot("yellow", 7, 1.0, 1.0), bot("yellow", 2, CONTACT, 0.0),
              bot("yellow", 4, 2.0 + CONTACT, 0.0)]
    verdict = det.check(1.0, robots, {})
    assert sorted(e.robot_id for e in verdict.events) == [1, 3]
    assert verdict.fouled == ("blue", "blue")
    # next frame: both contacts continue, and blue 1 newly hits yellow 9 from the side
    moved = [*robots, bot("yellow", 9, 0.0, CONTACT, vy=-2.0)]
    verdict = det.check(1.1, moved, {})
    assert sorted((e.team, e.robot_id) for e in verdict.events) == [("blue", 1), ("yellow", 9)]


def test_crash_projection_uses_the_unit_normal() -> None:
    d = 0.18
    hard = _crash(bot("blue", 1, 0.0, 0.0, vx=2.0), bot("yellow", 2, 0.6 * d, 0.8 * d, vy=-0.6))
    assert [e.team for e in hard.events] == ["blue"]


# ------------------------------------------------------------------ STOP fouls

STOP_CFG = StopFoulConfig.from_config(CFG)  # < 1.5 m/s, ≥ 0.5 m, 2 s grace, 0.1 s persist


BALL_AT_CENTRE = BallObservation(0.0, 0.0)


def _stop_fouls(frames, t_stop: float = 0.0, ball=BALL_AT_CENTRE):
    det = StopFoulDetector(STOP_CFG)
    out = []
    for t, robots in frames:
        verdict = det.check(t, t_stop, ball, robots)
        out += [(t, e.kind, e.team, e.robot_id) for e in verdict.events]
    return out


def test_stop_speed_and_distance_limits_are_exclusive() -> None:
    frames = [(3.0, [bot("blue", 1, 2.0, 0.0, vx=1.5), bot("blue", 2, 0.5, 0.0)]),
              (3.2, [bot("blue", 1, 2.0, 0.0, vx=1.5), bot("blue", 2, 0.5, 0.0)])]
    assert _stop_fouls(frames) == []
    moving_y = [(3.0, [bot("blue", 1, 2.0, 0.0, vy=1.6)]), (3.2, [bot("blue", 1, 2.0, 0.0,
                                                                      vy=1.6)])]
    assert _stop_fouls(moving_y) == [(3.2, "foul_stop_speed", "blue", 1)]


@pytest.mark.parametrize("ball", [BallObservation(0.3, 0.0), BallObservation(0.0, 0.3)])
def test_stop_distance_is_measured_from_the_ball(ball) -> None:
    robot = bot("yellow", 4, -ball.x_m, -ball.y_m)  # 0.6 m away, on the other side
    frames = [(3.0, [robot]), (3.5, [robot])]
    assert _stop_fouls(frames, ball=ball) == []


def test_stop_foul_counts_from_the_grace_end_and_must_persist() -> None:
    fast = [bot("blue", 1, 2.0, 0.0, vx=2.0)]
    at_edge = _stop_fouls([(1.0, fast), (2.0 + 0.1 - 3 * EPS_S, fast), (2.0 + 0.1 - EPS_S, fast)])
    assert at_edge == [(2.0 + 0.1 - EPS_S, "foul_stop_speed", "blue", 1)]
    # one fast frame, then slow, then fast again: the persistence starts anew
    slow = [bot("blue", 1, 2.0, 0.0)]
    again = _stop_fouls([(2.5, fast), (2.52, slow), (3.0, fast), (3.05, fast), (3.1, fast)])
    assert again == [(3.1, "foul_stop_speed", "blue", 1)]


def test_stop_fouls_persist_per_robot_and_each_kind_is_checked_after_the_other() -> None:
    a_fast = bot("blue", 1, 2.0, 0.0, vx=2.0)
    b_fast = bot("blue", 2, -2.0, 0.0, vx=2.0)
    out = _stop_fouls([(2.0, [a_fast]), (3.0, [a_fast, b_fast]), (3.05, [a_fast, b_fast]),
                       (3.1, [a_fast, b_fast])])
    assert out == [(3.0, "foul_stop_speed", "blue", 1), (3.1, "foul_stop_speed", "blue", 2)]
    # blue 1's speed foul is recorded first; later it also comes too close to the ball
    close = bot("blue", 1, 0.3, 0.0, vx=2.0)
    out = _stop_fouls([(2.5, [a_fast]), (2.6, [a_fast]), (3.0, [close]), (3.2, [close])])
    assert out == [(2.6, "foul_stop_speed", "blue", 1), (3.2, "foul_stop_distance", "blue", 1)]


# ------------------------------------------------------------------ too close to the area


def _distance_detector() -> DefenseAreaDistanceDetector:
    return DefenseAreaDistanceDetector(AREA_CFG, AREAS, SPOTS)


def _too_close(frames, command=Command.STOP, pending=Command.DIRECT_FREE_BLUE, ball=None,
               fallback=(0.0, 0.0)):
    det = _distance_detector()
    out = []
    for t, robots in frames:
        verdict = det.check(t, command, pending, 0.0, ball, fallback, robots)
        out += [(t, e.team, e.robot_id, e.x_m, e.y_m) for e in verdict.events]
    return out


CLOSE = bot("yellow", 2, -3.3, 0.0)      # 0.105 m from blue's area: too close (0.2 m)
CLOSE_B = bot("yellow", 5, -3.3, 0.5)
FAR = bot("yellow", 3, 0.0, 0.0)


def test_too_close_counts_every_robot_from_its_own_start() -> None:
    out = _too_close([(2.0, [FAR, CLOSE]), (2.1 - EPS_S, [FAR, CLOSE]),
                      (2.5, [FAR, CLOSE, CLOSE_B]), (2.55, [CLOSE, CLOSE_B]),
                      (2.6, [CLOSE, CLOSE_B])])
    assert out == [(2.1 - EPS_S, "yellow", 2, -3.3, 0.0), (2.6, "yellow", 5, -3.3, 0.5)]


def test_too_close_again_after_leaving_is_a_new_stay_but_not_within_the_cooldown() -> None:
    away = bot("yellow", 2, 0.0, 0.0)  # CLOSE's robot, keeping the distance
    out = _too_close([(2.0, [CLOSE]), (2.1, [CLOSE]), (2.2, [away]), (2.3, [CLOSE]),
                      (2.5, [CLOSE]), (4.0, [away]), (4.2, [CLOSE]), (4.25, [CLOSE]),
                      (4.3, [CLOSE])])
    assert [t for t, *_ in out] == [2.1, 4.3]


@pytest.mark.parametrize(("ball", "spot"), [
    (BallObservation(1.0, 1.0), (1.0, 1.0)),
    (None, (-1.0, 2.0)),
])
def test_too_close_in_a_free_kick_restarts_where_the_ball_is(ball, spot) -> None:
    det = _distance_detector()
    det.check(2.0, Command.DIRECT_FREE_YELLOW, None, 0.0, ball, (-1.0, 2.0), [CLOSE])
    verdict = det.check(2.1, Command.DIRECT_FREE_YELLOW, None, 0.0, ball, (-1.0, 2.0), [CLOSE])
    assert verdict.stoppage.placement == pytest.approx(SPOTS.nearest(*spot), abs=1e-12)
    assert verdict.stoppage.restart is Command.DIRECT_FREE_BLUE
    (event,) = verdict.events
    assert (event.x_m, event.y_m) == (-3.3, 0.0)


# ------------------------------------------------------------------ the referee's inputs


def test_robot_in_areas_on_a_field_without_defense_areas() -> None:
    areas = RobotInAreas(Field.lab(), 0.09)
    assert areas.gap("blue", 0.0, 0.0) == math.inf
    assert not areas.entirely_inside("yellow", 0.0, 0.0)


def test_referee_constructor_edges() -> None:
    ref = Referee(FIELD)
    assert ref.config == RefereeConfig()
    assert ref.update(WorldState(0.0, (), None)).stage_time_left_s == 300.0
    assert Referee(FIELD, 0.5, CFG).config is CFG
    for bad in (True, "300", 0.0, math.inf):
        with pytest.raises(ValueError, match="half_duration_s"):
            Referee(FIELD, bad)


def test_referee_sanitises_its_inputs_and_drains_from_the_first_event() -> None:
    ref = Referee(FIELD, 300.0, CFG)
    contact = [bot("blue", 1, 1.0, 1.0, vx=2.0), bot("yellow", 2, 1.0 + CONTACT, 1.0)]
    ref.update(WorldState(0.0, tuple(contact), None))  # a crash in the very first frame
    assert [e.kind for e in ref.drain_events()] == ["foul_crash"]
    odd = (bot("red", 1, 2.0, 0.0, vx=3.0), bot("blue", 2, math.nan, 0.0, vx=3.0))
    for k in range(1, 60 * 12):  # STOP: a non-finite ball, a robot of no team, a NaN robot
        ref.update(WorldState(k / 60.0, odd, BallObservation(math.nan, 0.0)))
    assert ref.drain_events() == []


def test_referee_kickoff_reference_is_where_the_ball_lies() -> None:
    ref = Referee(FIELD, 300.0, CFG)
    ball = BallObservation(0.03, 0.0)
    k = 0
    while ref.update(WorldState(k / 60.0, (), ball)).command is not Command.NORMAL_START:
        k += 1
    k += 1
    state = ref.update(WorldState(k / 60.0, (), BallObservation(0.06, 0.0)))
    assert state.ball_in_play is False        # 0.03 m from where it lay
    k += 1
    state = ref.update(WorldState(k / 60.0, (), BallObservation(0.081, 0.0)))
    assert state.ball_in_play is True


def test_referee_time_check_holds_after_the_match() -> None:
    ref = Referee(FIELD, 1.0, CFG)
    k = 0
    while ref.update(WorldState(k / 60.0, (), None)).stage.name != "POST_GAME":
        k += 1
    ref.update(WorldState(100.0, (), None))
    with pytest.raises(ValueError, match="back in time"):
        ref.update(WorldState(99.0, (), None))


def test_stop_minimum_and_maximum_durations_are_inclusive() -> None:
    game = GameController(300.0, GameConfig.from_config(CFG), _Listener())
    game.begin(0.0)
    game.check_stop_done(2.0 - 3 * EPS_S, BallObservation(0.0, 0.0), [])
    assert game.command is Command.STOP
    game.check_stop_done(2.0 - EPS_S, BallObservation(0.0, 0.0), [])
    assert (game.command, game.pending, game.in_play) == (Command.PREPARE_KICKOFF_BLUE, None,
                                                          False)
    unplaced = GameController(300.0, GameConfig.from_config(CFG), _Listener())
    unplaced.begin(0.0)
    unplaced.check_stop_done(10.0 - 3 * EPS_S, None, [])
    assert unplaced.command is Command.STOP
    unplaced.check_stop_done(10.0 - EPS_S, None, [])
    assert unplaced.command is Command.PREPARE_KICKOFF_BLUE


def test_a_pending_yellow_kickoff_is_yellows() -> None:
    game = _play_game(clock_stops=False)
    game.stop(20.0, (0.0, 0.0), Command.PREPARE_KICKOFF_YELLOW)
    game.check_stop_done(22.0, BallObservation(0.0, 0.0), [])
    assert (game.command, game.in_play) == (Command.PREPARE_KICKOFF_YELLOW, False)
    game.check_kickoff_ready(25.0, BallObservation(0.0, 0.0))
    event = game.check_ball_in_play(35.0, BallObservation(0.0, 0.0))
    assert (event.kind, event.team) == ("no_progress", "yellow")


def test_time_left_below_one_second_is_reported_as_it_is() -> None:
    game = _play_game(clock_stops=False)       # the half began at 5 s
    assert game.output(304.5).stage_time_left_s == pytest.approx(0.5, abs=1e-9)
    game.advance_stage(305.0)                  # half time: a 5 s break
    assert game.output(309.5).stage_time_left_s == pytest.approx(0.5, abs=1e-9)


def test_no_progress_checked_before_any_start_begins_at_the_first_sighting() -> None:
    det = NoProgressDetector(NO_PROGRESS, SPOTS)
    ball = BallObservation(1.0, 1.0)
    assert det.check(0.0, ball).events == ()
    assert len(det.check(10.0, ball).events) == 1
    det.reset()
    assert det.check(11.0, ball).events == ()
    assert len(det.check(21.0, ball).events) == 1


# ------------------------------------------------------------------ touches: who touched

TOUCH = TouchConfig.from_config(CFG)
REACH = CFG.robot_radius_m + CFG.ball_radius_m + CFG.touch_margin_m  # 0.1315 m


def test_touch_reach_is_inclusive_and_the_closest_first_robot_is_the_last_toucher() -> None:
    det = TouchDetector(TOUCH)
    assert det.last_toucher is None
    ball = BallObservation(0.0, 0.0)
    at_reach, near = bot("blue", 1, REACH, 0.0), bot("yellow", 2, 0.0, -0.12)
    beyond = bot("blue", 3, math.nextafter(REACH, 1.0), 0.0)
    assert det.update(ball, ball, [beyond, at_reach, near]) == [at_reach, near]
    assert det.last_toucher == near
    left, right = bot("blue", 4, -0.1, 0.0), bot("yellow", 5, 0.1, 0.0)  # a tie: the first
    det.update(ball, ball, [left, right])
    assert det.last_toucher == left
    assert det.update(None, ball, [left]) == []
    assert det.last_toucher == left


@pytest.mark.parametrize(("v_prev", "v_now", "deflected"), [
    ((2.0, 0.0), (0.5, 0.0), True),     # slowed along x by 1.5 m/s
    ((0.0, 0.0), (0.0, 1.0), True),     # kicked along y
    ((0.0, 0.0), (0.5, 0.0), True),     # exactly the deflection threshold
    ((0.0, 1.0), (0.0, 1.0), False),    # unchanged
])
def test_a_fast_deflection_is_a_touch_by_the_robot_beside_the_path(v_prev, v_now,
                                                                   deflected: bool) -> None:
    """The ball moved (0, 0) → (0.2, 0) between sightings; the robot at (0.1, 0.2) is
    0.224 m from the ball but 0.2 m from its path: within reach + deflection_reach_m."""
    robot = bot("blue", 1, 0.1, 0.2)
    det = TouchDetector(TOUCH)
    touching = det.update(BallObservation(0.2, 0.0, *v_now), BallObservation(0.0, 0.0, *v_prev),
                          [robot])
    assert touching == ([robot] if deflected else [])
    assert det.last_toucher == (robot if deflected else None)
    # without a previous sighting there is no path
    assert TouchDetector(TOUCH).update(BallObservation(0.2, 0.0, *v_now), None, [robot]) == []


def test_deflection_reach_is_inclusive() -> None:
    edge = REACH + CFG.deflection_reach_m
    det = TouchDetector(TOUCH)
    path = (BallObservation(0.2, 0.0, 0.0, 1.0), BallObservation(0.0, 0.0, 2.0, 0.0))
    assert det.update(*path, [bot("blue", 1, 0.1, edge)]) != []
    assert det.update(*path, [bot("blue", 1, 0.1, edge + 1e-9)]) == []


def test_a_robot_waiting_out_its_cooldown_does_not_hide_the_next_one() -> None:
    away = bot("yellow", 2, 0.0, 0.0)
    out = _too_close([(2.0, [CLOSE]), (2.1, [CLOSE]), (2.2, [away]), (2.3, [CLOSE, CLOSE_B]),
                      (2.4, [CLOSE, CLOSE_B]), (2.5, [CLOSE, CLOSE_B])])
    assert [(t, rid) for t, _, rid, _, _ in out] == [(2.1, 2), (2.4, 5)]


def test_presence_of_a_robot_touching_the_ball_there_is_left_to_the_touch_foul() -> None:
    area_cfg = DefenseAreaConfig.from_config(CFG)
    det = DefenseAreaPresenceDetector(area_cfg, AREAS)
    defender, attacker = bot("blue", 3, -4.2, 0.0), bot("yellow", 5, -3.45, 0.0)
    touching = {("defender", "blue", 3), ("attacker", "yellow", 5)}
    assert det.check(1.0, [defender, attacker], touching).events == ()
