"""Navigation and skills in a real sim2d World (Division B, fusion robots,
FastWorldModel, 60 Hz strategy via world.add_periodic(14, ...)), the navigators
configured with the simulated robot (``experiments.worlds.team_nav_config``).
Numbers are simulator truth."""

import itertools
import math

import numpy as np
import pytest

from experiments.worlds import FastVisionConfig, FastWorldModel, robot_shape, team_nav_config
from sim2d import Field, World
from strategy.navigation import Navigator
from strategy.skills import GoTo, Intercept, KickTo, Pass, Receive, TurnTo
from strategy.trajectory import travel_time

FIELD = Field.division_b()
NAV = team_nav_config(FastVisionConfig().latency_s)
"""The simulated robot and clock, and the fast world model's latency."""


class Harness:
    """Runs skills at 60 Hz on a world through the FastWorldModel; logs truth per frame."""

    def __init__(self, world: World, seed: int = 0) -> None:
        self.world = world
        self.wm = FastWorldModel(world.field, np.random.default_rng(seed))
        self.skills: dict[tuple[str, int], object] = {}
        self.log: list[tuple[float, dict, object]] = []
        world.add_periodic(14, self._frame)

    def _frame(self, world: World) -> None:
        state = self.wm.observe(world)
        for (team, rid), skill in self.skills.items():
            action = skill.step(state, state.robot(team, rid))
            world.command(team, rid, action.command)
            world.kick(team, rid, action.kick_speed_mps)
            world.dribble(team, rid, action.dribble)
        self.log.append((world.time_s, {k: world.robot_truth(*k) for k in self.skills},
                         world.ball_truth()))

    def run_until(self, condition, seconds: float) -> float | None:
        """Run frame by frame until ``condition()``; the time it first held, or None."""
        for _ in range(round(seconds * 60)):
            self.world.step(14)
            if condition():
                return self.world.time_s
        return None


def _robot_collisions(world: World) -> list:
    return [e for e in world.events if e.kind == "collision"
            and "/" in e.body_a and "/" in e.body_b]


# ------------------------------------------------------------------ skills in the sim


def test_goto_reaches_the_pose_in_about_the_bang_bang_time():
    w = World(FIELD, seed=1, log=False)
    w.add_robot("blue", 1, -2.0, -1.0, 0.0)
    h = Harness(w)
    skill = GoTo(Navigator(FIELD, "blue", config=NAV), 1.0, 0.5, math.pi / 2)
    h.skills[("blue", 1)] = skill

    def arrived() -> bool:
        p = w.robot_truth("blue", 1)
        return (math.hypot(p.x_m - 1.0, p.y_m - 0.5) < 0.03
                and abs(math.remainder(p.theta_rad - math.pi / 2, 2 * math.pi))
                < math.radians(2))

    t = h.run_until(arrived, 5.0)
    predicted = travel_time(-2.0, -1.0, 0.0, 0.0, 1.0, 0.5, 2.5, 2.5)  # 2.34 s
    assert t is not None
    assert predicted - 0.3 < t < predicted + 0.4
    h.run_until(lambda: skill.done, 2.0)
    assert skill.done
    w.run_for(0.5)
    p = w.robot_truth("blue", 1)
    assert math.hypot(p.x_m - 1.0, p.y_m - 0.5) < 0.01
    assert abs(math.degrees(math.remainder(p.theta_rad - math.pi / 2, 2 * math.pi))) < 2.0


def test_goto_drives_around_robots_without_touching_them():
    w = World(FIELD, seed=2, log=False)
    w.add_robot("blue", 1, -2.0, 0.0, 0.0)
    w.add_robot("yellow", 2, -0.5, 0.02, 0.0)
    w.add_robot("yellow", 3, 0.6, -0.3, 0.0)
    h = Harness(w)
    h.skills[("blue", 1)] = GoTo(Navigator(FIELD, "blue", config=NAV), 1.5, 0.0, 0.0)
    t = h.run_until(lambda: math.hypot(w.robot_truth("blue", 1).x_m - 1.5,
                                       w.robot_truth("blue", 1).y_m) < 0.03, 6.0)
    assert t is not None and t < 4.5
    assert _robot_collisions(w) == []
    closest = min(math.hypot(d[("blue", 1)].x_m + 0.5, d[("blue", 1)].y_m - 0.02)
                  for _, d, _ in h.log)
    assert closest > 0.2  # > two radii (0.18 m): never touched


def test_goto_into_a_robot_on_the_target_meets_it_gently():
    # The target lies 0.2 m behind a standing robot (inside its obstacle disc, which the
    # plan therefore ignores): the approach is capped to meet it at ≈ 1 m/s instead of the
    # 1.44 m/s the plan alone gives (SSL crash rule: 1.5 m/s).
    w = World(FIELD, seed=9, log=False)
    w.add_robot("blue", 1, -2.0, 0.0, 0.0)
    w.add_robot("yellow", 2, 0.5, 0.0, math.pi)
    h = Harness(w, seed=9)
    h.skills[("blue", 1)] = GoTo(Navigator(FIELD, "blue", config=NAV), 0.7, 0.0, 0.0)
    w.run_for(2.5)
    contact = next(e.t_s for e in _robot_collisions(w))
    track = [(t, d[("blue", 1)].x_m) for t, d, _ in h.log]
    before = [(t, x) for t, x in track if t <= contact]
    (t0, x0), (t1, x1) = before[-3], before[-1]
    assert (x1 - x0) / (t1 - t0) < 1.15
    peak = max((b[1] - a[1]) / (b[0] - a[0]) for a, b in itertools.pairwise(track))
    assert peak > 2.0  # full speed on the way there


def test_goto_keeps_out_of_the_defense_area():
    w = World(FIELD, seed=4, log=False)
    w.add_robot("blue", 1, -3.0, -1.6, 0.0)
    h = Harness(w)
    nav = Navigator(FIELD, "blue", config=NAV)  # not the keeper
    h.skills[("blue", 1)] = GoTo(nav, -3.0, 1.6, 0.0)
    h.run_until(lambda: False, 4.0)
    inside = [d[("blue", 1)] for _, d, _ in h.log
              if d[("blue", 1)].x_m < -FIELD.half_length_m + FIELD.defense_area_depth_m + 0.09
              and abs(d[("blue", 1)].y_m) < 0.5 * FIELD.defense_area_width_m + 0.09]
    assert inside == []
    p = w.robot_truth("blue", 1)
    assert math.hypot(p.x_m + 3.0, p.y_m - 1.6) < 0.03


def test_turn_to_reaches_the_heading():
    w = World(FIELD, seed=3, log=False)
    w.add_robot("blue", 0, 0.0, 0.0, 0.0)
    h = Harness(w)
    skill = TurnTo(Navigator(FIELD, "blue", config=NAV), math.radians(170.0))
    h.skills[("blue", 0)] = skill
    t = h.run_until(lambda: skill.done, 3.0)
    assert t is not None and t < 2.0
    w.run_for(0.3)
    p = w.robot_truth("blue", 0)
    assert abs(math.degrees(math.remainder(p.theta_rad - math.radians(170), 2 * math.pi))) < 2.0
    assert math.hypot(p.x_m, p.y_m) < 0.02


def test_intercept_gets_a_rolling_ball():
    w = World(FIELD, seed=5, log=False)
    w.add_robot("blue", 1, 0.0, -1.0, 1.5)
    w.add_ball(-1.5, 0.6, 1.8, 0.0)
    h = Harness(w, seed=5)
    skill = Intercept(Navigator(FIELD, "blue", config=NAV))
    h.skills[("blue", 1)] = skill
    t = h.run_until(lambda: skill.done, 5.0)
    assert t is not None and t < 4.5
    w.run_for(0.3)
    p, b = w.robot_truth("blue", 1), w.ball_truth()
    ahead = (b.x_m - p.x_m) * math.cos(p.theta_rad) + (b.y_m - p.y_m) * math.sin(p.theta_rad)
    assert ahead == pytest.approx(robot_shape().hold_distance_m, abs=0.02)  # on the dribbler
    assert math.hypot(b.vx_mps - 0.0, b.vy_mps) < 0.3


@pytest.mark.parametrize("start", [(0.5, -0.8, 2.0), (2.0, 1.0, -1.0)])
def test_kick_to_scores_in_an_empty_goal_from_3_m(start):
    w = World(FIELD, seed=7, log=False)
    w.add_robot("blue", 1, *start)
    w.add_ball(1.5, 0.3)  # 3.0 m from the goal line
    h = Harness(w, seed=7)
    skill = KickTo(Navigator(FIELD, "blue", config=NAV), FIELD.half_length_m, 0.0, 5.0)
    h.skills[("blue", 1)] = skill
    t = h.run_until(lambda: FIELD.goal_containing(w.ball_truth().x_m,
                                               w.ball_truth().y_m) == "yellow", 6.0)
    assert t is not None
    assert skill.done
    kicks = [e for e in w.events if e.kind == "kick"]
    assert len(kicks) == 1


def test_pass_and_receive():
    w = World(FIELD, seed=0, log=False)
    w.add_robot("blue", 1, -1.0, -0.5, 0.3)
    w.add_robot("blue", 2, 1.5, 1.0, -2.5)
    w.add_ball(-0.7, -0.4)
    h = Harness(w)
    passer = Pass(Navigator(FIELD, "blue", config=NAV), 2, arrive_speed_mps=1.8)
    receiver = Receive(Navigator(FIELD, "blue", config=NAV))
    h.skills[("blue", 1)] = passer
    h.skills[("blue", 2)] = receiver
    t = h.run_until(lambda: receiver.done, 5.0)
    assert t is not None and t < 3.0
    assert passer.kicked
    # The ball arrived at ≈ 1.8 m/s (0.3 m before the receiver).
    kick_t = next(e.t_s for e in w.events if e.kind == "kick")
    arrival = next(math.hypot(b.vx_mps, b.vy_mps) for tt, d, b in h.log
                   if tt > kick_t and math.hypot(b.x_m - d[("blue", 2)].x_m,
                                                 b.y_m - d[("blue", 2)].y_m) < 0.3)
    assert arrival == pytest.approx(1.8, abs=0.4)
    r, b = w.robot_truth("blue", 2), w.ball_truth()
    assert math.hypot(r.x_m - b.x_m, r.y_m - b.y_m) < 0.1
    assert math.hypot(r.x_m - 1.5, r.y_m - 1.0) < 0.3  # received where it stood
