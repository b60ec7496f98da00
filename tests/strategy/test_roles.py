"""Role assignment by the Hungarian method, with hysteresis; plays, their slots and the
slot → role mapping; the defender's spot (no simulator)."""

import dataclasses
import itertools

import numpy as np
import pytest

from strategy.navigation import Navigator
from strategy.plays import (
    FREE_KICK_KEEPOUT_M,
    NORMAL_LIMITS,
    STOP_KEEPOUT_M,
    STOP_LIMITS,
    PlaySpec,
    RoleKind,
    Slot,
    select_play,
)
from strategy.roles import (
    Attacker,
    Defender,
    Kicker,
    Supporter,
    TeamContext,
    assign_roles,
)
from strategy.team import MAX_FIELD_PLAYERS, Team, make_role
from strategy.types import (
    BallObservation,
    Command,
    RefereeState,
    RobotShape,
    Stage,
    WorldState,
)
from vision.field import Field

FIELD = Field.division_b()


def test_hungarian_assignment_is_the_cheapest():
    rng = np.random.default_rng(4)
    for _ in range(20):
        costs = rng.uniform(0.0, 5.0, size=(4, 5)).tolist()
        choice = assign_roles(costs, [None] * 4, 0.0)
        total = sum(costs[i][j] for i, j in enumerate(choice))
        brute = min(sum(costs[i][p[i]] for i in range(4))
                    for p in itertools.permutations(range(5), 4))
        assert total == pytest.approx(brute, abs=1e-12)
        assert len(set(choice)) == 4
    # a hand example: robot 0 near slot 1, robot 1 near slot 0
    assert assign_roles([[3.0, 0.5], [0.4, 2.0]], [None, None], 0.0) == [1, 0]


def test_assignment_hysteresis_keeps_roles_under_small_changes():
    current = [0, 1, 2]
    base = [[1.0, 1.2, 3.0], [1.1, 1.0, 2.5], [2.0, 2.2, 1.0]]
    rng = np.random.default_rng(5)
    flips_without = 0
    for _ in range(200):
        noisy = [[c + rng.normal(0.0, 0.15) for c in row] for row in base]
        assert assign_roles(noisy, current, 0.6) == current
        flips_without += assign_roles(noisy, current, 0.0) != current
    assert flips_without > 20  # without hysteresis the same noise does flip roles
    # a clear improvement still switches
    assert assign_roles([[3.0, 0.5, 3.0], [0.5, 3.0, 3.0], [3.0, 3.0, 1.0]], current,
                        0.6) == [1, 0, 2]


# ------------------------------------------------------------------ plays and slots

_RUNNING_KEYS = ("attacker", "defender0", "supporter0", "defender1", "supporter1", "supporter2",
                 "supporter3", "defender2", "supporter4", "supporter5", "supporter6")
_RESTART_KEYS = ("kicker", *_RUNNING_KEYS[1:])


@pytest.mark.parametrize(("command", "restart", "in_play", "expected"), [
    # (name, slot keys, limits, keepout_m, may_touch_ball, own_half_only, speed_capped)
    (Command.HALT, None, False, ("halt", (), NORMAL_LIMITS, 0.0, True, False, False)),
    (Command.STOP, None, False,
     ("stop", _RUNNING_KEYS, STOP_LIMITS, STOP_KEEPOUT_M, False, False, True)),
    (Command.PREPARE_KICKOFF_BLUE, None, False,
     ("kickoff_ours", _RESTART_KEYS, NORMAL_LIMITS, 0.0, False, True, False)),
    (Command.PREPARE_KICKOFF_YELLOW, None, False,
     ("kickoff_theirs", _RUNNING_KEYS, NORMAL_LIMITS, STOP_KEEPOUT_M, False, True, False)),
    (Command.DIRECT_FREE_BLUE, None, False,
     ("free_kick_ours", _RESTART_KEYS, NORMAL_LIMITS, 0.0, True, False, False)),
    (Command.DIRECT_FREE_YELLOW, None, False,
     ("free_kick_theirs", _RUNNING_KEYS, NORMAL_LIMITS, FREE_KICK_KEEPOUT_M, False, False,
      False)),
    (Command.DIRECT_FREE_YELLOW, None, True,
     ("running", _RUNNING_KEYS, NORMAL_LIMITS, 0.0, True, False, False)),
    (Command.NORMAL_START, Command.PREPARE_KICKOFF_BLUE, False,
     ("kickoff_ours", _RESTART_KEYS, NORMAL_LIMITS, 0.0, True, True, False)),
    (Command.NORMAL_START, Command.PREPARE_KICKOFF_YELLOW, False,
     ("kickoff_theirs", _RUNNING_KEYS, NORMAL_LIMITS, STOP_KEEPOUT_M, False, True, False)),
    (Command.NORMAL_START, Command.DIRECT_FREE_BLUE, False,
     ("free_kick_ours", _RESTART_KEYS, NORMAL_LIMITS, 0.0, True, False, False)),
    (Command.NORMAL_START, Command.DIRECT_FREE_YELLOW, False,
     ("free_kick_theirs", _RUNNING_KEYS, NORMAL_LIMITS, FREE_KICK_KEEPOUT_M, False, False,
      False)),
    (Command.NORMAL_START, Command.PREPARE_KICKOFF_BLUE, True,
     ("running", _RUNNING_KEYS, NORMAL_LIMITS, 0.0, True, False, False)),
    (Command.NORMAL_START, None, False,
     ("running", _RUNNING_KEYS, NORMAL_LIMITS, 0.0, True, False, False)),
    (Command.FORCE_START, None, False,
     ("running", _RUNNING_KEYS, NORMAL_LIMITS, 0.0, True, False, False)),
])
def test_each_referee_situation_selects_its_play(command, restart, in_play, expected):
    referee = RefereeState(0.0, Stage.NORMAL_FIRST_HALF, command, 1, ball_in_play=in_play)
    play = select_play("blue", referee, restart)
    assert (play.name, tuple(s.key for s in play.slots), play.limits, play.keepout_m,
            play.may_touch_ball, play.own_half_only, play.speed_capped) == expected


def test_play_specs_are_keyword_only():
    with pytest.raises(TypeError):
        PlaySpec("running", (Slot.ATTACKER,))  # type: ignore[misc]


def test_every_slot_maps_to_its_role_and_index():
    nav = Navigator(FIELD, "blue")
    expected = {RoleKind.ATTACKER: Attacker, RoleKind.KICKER: Kicker,
                RoleKind.DEFENDER: Defender, RoleKind.SUPPORTER: Supporter}
    assert len(Slot) == MAX_FIELD_PLAYERS + 1  # the kicker takes the attacker's place
    for slot in Slot:
        role = make_role(slot, nav, 3)
        assert type(role) is expected[slot.kind]
        assert role.index == slot.index
        assert role.nav is nav
        if isinstance(role, Defender):
            assert role.count == 3
    assert [s.key for s in Slot if s.kind is RoleKind.DEFENDER] == [
        "defender0", "defender1", "defender2"]


def test_a_team_has_at_most_one_keeper_and_a_play_of_field_players():
    Team("blue", FIELD, tuple(range(MAX_FIELD_PLAYERS + 1)))
    with pytest.raises(ValueError, match="robot_ids"):
        Team("blue", FIELD, tuple(range(MAX_FIELD_PLAYERS + 2)))


@pytest.mark.parametrize("team", ["blue", "yellow"])
def test_a_lone_defender_stands_on_the_grown_defense_area_in_the_lane(team):
    # Ball on the centre line: the lane g → b runs along x, so the defender stands on the
    # grown area's front, (L/2 − depth − radius − margin) from the centre, towards the ball.
    shape = RobotShape()
    ball = BallObservation(0.0, 0.0)
    ctx = TeamContext(team, FIELD, WorldState(0.0, (), ball), (), (), 0, NORMAL_LIMITS,
                      shape=shape)
    x, y = Defender(Navigator(FIELD, team), 0, count=1).spot(ctx)
    depth = FIELD.defense_area_depth_m + shape.radius_m + Defender.margin_m
    assert (x, y) == pytest.approx((ctx.sign * (depth - FIELD.half_length_m), 0.0), abs=1e-12)
    # A ball off to the side leaves the lane through the grown area's side line instead.
    ctx = dataclasses.replace(ctx, state=WorldState(0.0, (), BallObservation(
        -ctx.sign * 4.2, 2.5)))
    x, y = Defender(Navigator(FIELD, team), 0, count=1).spot(ctx)
    half = 0.5 * FIELD.defense_area_width_m + shape.radius_m + Defender.margin_m
    assert y == pytest.approx(half, abs=1e-12)
    area = FIELD.defense_area(team)
    assert area is not None
    assert area.distance(x, y) == pytest.approx(shape.radius_m + Defender.margin_m, abs=1e-12)
