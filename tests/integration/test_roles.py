"""Roles, plays and the Team AI in a real sim2d World (Division B, FastWorldModel), the
teams configured with the simulated robot (``experiments.worlds.team_nav_config``)."""

import math

import numpy as np
import pytest

from experiments.formation import kickoff_formation
from experiments.worlds import FastVisionConfig, FastWorldModel, team_nav_config
from sim2d import Field, World
from strategy.team import Team
from strategy.types import Command, RefereeState, Stage

FIELD = Field.division_b()
NAV = team_nav_config(FastVisionConfig().latency_s)
"""The simulated robot and clock, and the fast world model's latency."""


def _team(name: str, ids, **kw) -> Team:
    """A team AI on FIELD, configured as the match runner configures it."""
    return Team(name, FIELD, ids, nav_config=NAV, **kw)


class TeamHarness:
    """Runs Team AIs at 60 Hz under a fixed referee command; logs truth per frame."""

    def __init__(self, world: World, teams: dict[str, Team], command: Command,
                 seed: int = 0, ball_in_play: bool = True) -> None:
        self.world = world
        self.teams = teams
        self.command = command
        self.counter = 1
        self.ball_in_play = ball_in_play
        self.wm = FastWorldModel(world.field, np.random.default_rng(seed))
        self.log: list[tuple[float, dict, object]] = []
        world.add_periodic(14, self._frame)

    def set_command(self, command: Command, ball_in_play: bool = False) -> None:
        self.command = command
        self.counter += 1
        self.ball_in_play = ball_in_play

    def _frame(self, world: World) -> None:
        state = self.wm.observe(world)
        ref = RefereeState(world.time_s, Stage.NORMAL_FIRST_HALF, self.command, self.counter,
                           ball_in_play=self.ball_in_play)
        for name, team in self.teams.items():
            for rid, action in team.step(state, ref).items():
                world.command(name, rid, action.command)
                world.kick(name, rid, action.kick_speed_mps)
                world.dribble(name, rid, action.dribble)
        self.log.append((world.time_s,
                         {k: (world.robot_truth(*k), world.robot_velocity(*k))
                          for k in world.robots()}, world.ball_truth()))

    def run_until(self, condition, seconds: float) -> float | None:
        for _ in range(round(seconds * 60)):
            self.world.step(14)
            if condition():
                return self.world.time_s
        return None


def _goal_for(world: World) -> str | None:
    b = world.ball_truth()
    return FIELD.goal_containing(b.x_m, b.y_m)


# ------------------------------------------------------------------ keeper


@pytest.mark.parametrize(("aim_y", "speed"), [(-0.38, 4.5), (-0.2, 5.5), (0.0, 4.5),
                                             (0.2, 3.5), (0.38, 5.5)])
def test_keeper_blocks_a_straight_shot_from_3_m(aim_y, speed):
    w = World(FIELD, seed=11, log=False)
    w.add_robot("blue", 0, -4.3, 0.0, 0.0)
    bx, by = -FIELD.half_length_m + 3.0, 0.6
    w.add_ball(bx, by)
    h = TeamHarness(w, {"blue": _team("blue", (0,))}, Command.STOP, seed=11)
    w.run_for(1.5)  # the keeper settles on its arc
    gx = -FIELD.half_length_m
    d = math.hypot(gx - bx, aim_y - by)
    w.place_ball(bx, by, speed * (gx - bx) / d, speed * (aim_y - by) / d)
    h.set_command(Command.FORCE_START, ball_in_play=True)
    assert h.run_until(lambda: _goal_for(w) is not None, 2.5) is None
    touched = [e for e in w.events if e.kind == "collision" and "ball" in (e.body_a, e.body_b)
               and "blue/0" in (e.body_a, e.body_b)]
    assert touched  # blocked by the keeper, not by luck


@pytest.mark.parametrize(("start", "ball"), [
    ((-3.5, 0.95), (-1.5, -1.0, 0.0, 0.0)),    # displaced: back to the arc
    ((-3.5, 0.95), (0.0, 0.0, 0.0, 0.0)),
    ((-4.2, 0.9), (-2.0, -0.6, -2.5, 0.2)),    # a ball rolling at the goal: the block branch
])
def test_keeper_keeps_the_stop_speed_limit(start, ball):
    # STOP: every robot < 1.5 m/s (rule), the keeper too; it used to plan with 1.7 m/s
    # (3 m/s to block) and peaked at 1.86-1.94 m/s in these three cases.
    w = World(FIELD, seed=16, log=False)
    w.add_robot("blue", 0, *start, 0.0)
    w.add_ball(*ball)
    h = TeamHarness(w, {"blue": _team("blue", (0,))}, Command.STOP, seed=16,
                    ball_in_play=False)
    w.run_for(4.0)
    peak = max(math.hypot(v[0], v[1]) for _, robots, _ in h.log for (_, v) in robots.values())
    assert peak < 1.5
    p = w.robot_truth("blue", 0)
    if ball[2] == 0.0:  # ... and still gets to its place on the arc (0.35 m from the goal)
        assert math.hypot(p.x_m + FIELD.half_length_m, p.y_m) == pytest.approx(0.35, abs=0.03)
    else:  # ... or onto the ball's line 0.12 m in front of the goal line
        assert p.x_m + FIELD.half_length_m == pytest.approx(0.12, abs=0.05)


@pytest.mark.parametrize("ball", [(-3.30, -0.85), (-3.30, 0.0), (-4.0, -1.2), (-4.2, 1.2),
                                  (-3.30, 1.20)])
def test_a_ball_just_outside_the_own_defense_area_is_kicked_away(ball):
    # 0.2 m outside the area (front, side, corner): field players cannot get behind it
    # (they keep 0.14 m off the area and approach 0.22 m behind the ball), so it used to
    # lie there (or be pushed about) until the referee's no-progress restart.
    w = World(FIELD, seed=21, log=False)
    for rid, (x, y, th) in enumerate(kickoff_formation(FIELD, "blue", 6)):
        w.add_robot("blue", rid, x, y, th)
    w.add_ball(*ball)
    TeamHarness(w, {"blue": _team("blue", tuple(range(6)), rng=np.random.default_rng(21))},
                Command.FORCE_START, seed=21)
    w.run_for(4.0)
    kicks = [e for e in w.events if e.kind == "kick"]
    assert kicks and kicks[0].body_a == "blue/0"       # the keeper clears it ...
    assert kicks[0].t_s < 3.0                          # ... within 3 s
    b = w.ball_truth()
    assert math.hypot(b.x_m - ball[0], b.y_m - ball[1]) > 0.4
    assert not FIELD.in_defense_area("blue", b.x_m, b.y_m, 0.2)  # away, not into the area


# ------------------------------------------------------------------ plays


def test_stop_keeps_everyone_slow_and_away_from_the_ball():
    w = World(FIELD, seed=12, log=False)
    starts = [(-4.0, 0.0), (0.3, 0.2), (-0.2, -0.3), (0.1, 0.8), (1.5, -1.0), (-1.0, 1.5)]
    for rid, (x, y) in enumerate(starts):
        w.add_robot("blue", rid, x, y, 0.0)
    w.add_ball(0.0, 0.0)
    h = TeamHarness(w, {"blue": _team("blue", tuple(range(6)))}, Command.STOP,
                    seed=12, ball_in_play=False)
    w.run_for(4.0)
    b = w.ball_truth()
    for rid in range(6):
        p = w.robot_truth("blue", rid)
        assert math.hypot(p.x_m - b.x_m, p.y_m - b.y_m) - 0.09 >= 0.5
    peak = max(math.hypot(v[0], v[1]) for _, robots, _ in h.log for (_, v) in robots.values())
    assert peak < 1.5


def test_kickoff_positions_are_legal():
    w = World(FIELD, seed=13, log=False)
    for rid in range(6):
        w.add_robot("blue", rid, 1.0 + 0.5 * rid, -2.0 + 0.8 * rid, 0.0)  # wrong half
        w.add_robot("yellow", rid, 1.2 + 0.5 * rid, 2.5 - 0.8 * rid, math.pi)
    w.add_ball(0.0, 0.0)
    teams = {t: _team(t, tuple(range(6)), rng=np.random.default_rng(k))
             for k, t in enumerate(("blue", "yellow"))}
    TeamHarness(w, teams, Command.PREPARE_KICKOFF_YELLOW, seed=13, ball_in_play=False)
    w.run_for(6.0)
    kicker_found = False
    for team in ("blue", "yellow"):
        s = 1.0 if team == "blue" else -1.0
        for rid in range(6):
            p = w.robot_truth(team, rid)
            assert s * p.x_m < 0.0  # own half
            r = math.hypot(p.x_m, p.y_m)
            if team == "yellow" and r < 0.5:
                kicker_found = True  # the kicker may stand in the circle
            else:
                assert r > FIELD.center_circle_radius_m
            if rid != 0:
                assert not FIELD.in_defense_area(team, p.x_m, p.y_m)
    assert kicker_found
    assert w.ball_truth().x_m == pytest.approx(0.0, abs=1e-9)  # nobody touched it


def _kickoff_game(kicking: str, seed: int) -> tuple[World, TeamHarness, list]:
    """Both teams in their kickoff formation, PREPARE_KICKOFF for ``kicking`` for 3 s,
    then NORMAL_START until the first kick (≤ 4 s) and 1 s more; also returns every
    (time, robot id, kick target) the kicking team armed."""
    w = World(FIELD, seed=seed, log=False)
    teams = {}
    for k, team in enumerate(("blue", "yellow")):
        for rid, (x, y, th) in enumerate(kickoff_formation(FIELD, team, 6)):
            w.add_robot(team, rid, x, y, th)
        teams[team] = _team(team, tuple(range(6)), rng=np.random.default_rng(seed + k))
    w.add_ball(0.0, 0.0)
    armed: list = []
    step = teams[kicking].step

    def recording_step(state, ref):
        actions = step(state, ref)
        armed.extend((state.t_s, rid, a.kick_target_xy) for rid, a in actions.items()
                     if a.kick_speed_mps > 0.0)
        return actions

    teams[kicking].step = recording_step
    command = Command.PREPARE_KICKOFF_BLUE if kicking == "blue" else Command.PREPARE_KICKOFF_YELLOW
    h = TeamHarness(w, teams, command, seed=seed, ball_in_play=False)
    w.run_for(3.0)
    h.set_command(Command.NORMAL_START)
    h.run_until(lambda: any(e.kind == "kick" for e in w.events), 4.0)
    h.ball_in_play = True
    w.run_for(1.0)
    return w, h, armed


def test_kickoff_goes_sideways_to_a_teammate_not_back_to_the_defense():
    # The kicker used to pass back to a defender at x ≈ -3.2 m (the goal, 4.5 m away, is
    # over its 4 m shooting range, and every teammate stands in the own half).
    received = 0
    cases = [("blue", 1), ("yellow", 1), ("blue", 2), ("yellow", 2), ("blue", 3),
             ("yellow", 3)]
    for kicking, seed in cases:
        w, _, armed = _kickoff_game(kicking, seed)
        kicks = [e for e in w.events if e.kind == "kick"]
        assert kicks and kicks[0].body_a.startswith(kicking)
        s = 1.0 if kicking == "blue" else -1.0
        area_front_x = -s * (FIELD.half_length_m - FIELD.defense_area_depth_m)
        target = armed[0][2]
        assert s * (target[0] - area_front_x) >= 2.0    # ≥ 2 m in front of the own area
        assert s * target[0] > -1.0                     # sideways, at the halfway line
        # the first robot the ball touches after the kick
        touches = [e for e in w.events if e.kind == "collision" and e.t_s > kicks[0].t_s
                   and "ball" in (e.body_a, e.body_b) and "/" in e.body_a + e.body_b]
        if touches:
            first = touches[0].body_b if touches[0].body_a == "ball" else touches[0].body_a
            received += first.startswith(kicking) and first != kicks[0].body_a
    # a teammate receives it, unless an opponent steps in (one of the six here)
    assert received >= len(cases) - 1


def test_two_robots_score_on_an_empty_goal():
    w = World(FIELD, seed=14, log=False)
    w.add_robot("blue", 0, -4.2, 0.0, 0.0)
    w.add_robot("blue", 1, -1.5, -1.0, 0.0)
    w.add_ball(0.5, 0.3)
    TeamHarness(w, {"blue": _team("blue", (0, 1))}, Command.FORCE_START, seed=14)
    t = None
    for _ in range(8 * 60):
        w.step(14)
        if _goal_for(w) is not None:
            t = w.time_s
            break
    assert t is not None and t < 6.0
    assert _goal_for(w) == "yellow"


def test_team_is_deterministic():
    def run() -> list:
        w = World(FIELD, seed=15, log=False)
        for rid in range(6):
            w.add_robot("blue", rid, -0.6 - 0.6 * rid, -1.5 + 0.6 * rid, 0.0)
            w.add_robot("yellow", rid, 0.6 + 0.6 * rid, 1.5 - 0.6 * rid, math.pi)
        w.add_ball(0.1, 0.2)
        teams = {t: _team(t, tuple(range(6)), rng=np.random.default_rng(k))
                 for k, t in enumerate(("blue", "yellow"))}
        h = TeamHarness(w, teams, Command.FORCE_START, seed=15)
        w.run_for(3.0)
        return [(k, v[0]) for _, r, _ in h.log[-3:] for k, v in sorted(r.items())]

    assert run() == run()
