"""World's numeric API against careless input: the probe's exact cases, then random numbers.

Every public World method that takes numbers either accepts them or raises
ValueError naming the argument; NaN or inf never reaches the state, and a
ball or kick faster than any SSL robot can produce is refused.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robot_ctrl import MotionCommand
from sim2d import Field, World
from sim2d.ball import MAX_BALL_SPEED_MPS, MAX_KICK_SPEED_MPS, MAX_PLACED_BALL_SPEED_MPS

MAX_RUN_S = 2**53 / 840


def _world(ball=False):
    w = World(Field.lab(), seed=1, log=False)
    w.add_robot("blue", 0, 0.0, 0.0, 0.0)
    if ball:
        w.add_ball(1.0, 0.5)
    return w


def _assert_finite_state(w: World) -> None:
    for team, rid in w.robots():
        pose = w.robot_truth(team, rid)
        assert all(math.isfinite(v) for v in (pose.x_m, pose.y_m, pose.theta_rad))
        assert all(math.isfinite(v) for v in w.robot_velocity(team, rid))
        assert math.isfinite(w.robot_estimate(team, rid))
        assert w.field.contains(pose.x_m, pose.y_m)
    b = w.ball_truth()
    if b is not None:
        assert all(math.isfinite(v) for v in (b.x_m, b.y_m, b.vx_mps, b.vy_mps))
        assert w.field.contains(b.x_m, b.y_m)


# ------------------------------------------------------------------ the probe's cases


@pytest.mark.parametrize("vx", [1e3, 1e308])
def test_add_ball_faster_than_any_kick_is_refused(vx):
    w = World(Field.lab(), seed=1)
    with pytest.raises(ValueError, match=r"^vx_mps, vy_mps: a ball at .* m/s is faster than any"):
        w.add_ball(vx_mps=vx)
    assert w.ball_truth() is None  # nothing was added
    w.add_ball(vx_mps=MAX_PLACED_BALL_SPEED_MPS)  # the documented limit itself is fine
    w.run_for(2.0)
    _assert_finite_state(w)  # and it stays inside the walls


def test_place_ball_faster_than_any_kick_is_refused_and_changes_nothing():
    w = World(Field.lab(), seed=1)
    w.add_ball(0.5, 0.5, 1.0, 0.0)
    before = w.ball_truth()
    with pytest.raises(ValueError, match="vx_mps"):
        w.place_ball(0.0, 0.0, 1e3, 0.0)
    with pytest.raises(ValueError, match="vx_mps"):
        w.place_ball(0.0, 0.0, 8.0, 8.0)  # 11.3 m/s
    assert w.ball_truth() == before
    w.place_ball(0.0, 0.0, 8.0, 0.0)  # an illegal shot (> 6.5 m/s) a script may stage


@pytest.mark.parametrize(("args", "name"), [
    ((math.nan, 0.0, 0.0, 0.0), "x_m"), ((0.0, math.inf, 0.0, 0.0), "y_m"),
    ((0.0, 0.0, -math.inf, 0.0), "vx_mps"), ((0.0, 0.0, 0.0, math.nan), "vy_mps"),
    ((0.0, 0.0, "1", 0.0), "vx_mps"), ((None, 0.0, 0.0, 0.0), "x_m"),
    ((9.0, 0.0, 0.0, 0.0), "x_m, y_m"),  # outside the lab's walls
])
def test_add_ball_names_the_bad_argument(args, name):
    with pytest.raises(ValueError, match=f"^{name}: "):
        World(Field.lab(), seed=1).add_ball(*args)


def test_kick_speed_beyond_any_kicker_is_refused_and_leaves_the_kicker_as_it_was():
    w = World(Field.lab(), seed=0)
    w.add_robot("blue", 0, -1.5, 0.0, 0.0, perfect=True)
    w.add_ball(-1.5 + 0.055 + 0.0215 + 0.002, 0.0)
    for bad in (1e3, 1e308, MAX_KICK_SPEED_MPS + 1e-9, -1.0, math.nan, math.inf, None, "5"):
        with pytest.raises(ValueError, match=r"^speed_mps: "):
            w.kick("blue", 0, bad)
    w.step(1)
    assert not [e for e in w.events if e.kind == "kick"]  # never armed
    w.kick("blue", 0, MAX_KICK_SPEED_MPS)  # full power: accepted, capped by the rules
    w.step(1)
    b = w.ball_truth()
    assert [e.kind for e in w.events].count("kick") == 1
    assert math.hypot(b.vx_mps, b.vy_mps) <= MAX_BALL_SPEED_MPS + 1e-9


@pytest.mark.parametrize(("call", "name"), [
    (lambda w: w.add_robot("blue", 1, math.nan, 0.0, 0.0), "x_m"),
    (lambda w: w.add_robot("blue", 1, 1.0, 1e308, 0.0), "x_m, y_m"),
    (lambda w: w.add_robot("blue", 1, 1.0, 0.0, math.inf), "theta_rad"),
    (lambda w: w.command("blue", 0, MotionCommand(math.nan, 0.0, 0.0)), "command"),
    (lambda w: w.command("blue", 0, MotionCommand(0.0, 0.0, "north")), "command"),
    (lambda w: w.run_for(math.inf), "seconds"),
    (lambda w: w.run_for(-1.0), "seconds"),
    (lambda w: w.run_for(1e308), "seconds"),
    (lambda w: w.run_for(MAX_RUN_S * 1.0001), "seconds"),
    (lambda w: w.run_until(math.nan), "tick"),
    (lambda w: w.run_until(math.inf), "tick"),
    (lambda w: w.run_until(1e308), "tick"),
    (lambda w: w.step(2**60), "ticks"),
    (lambda w: w.step(1.5), "ticks"),
    (lambda w: w.add_periodic(math.nan, print), "period_ticks"),
    (lambda w: w.add_periodic(math.inf, print), "period_ticks"),
    (lambda w: w.add_periodic(14.0, print), "period_ticks"),
    (lambda w: w.add_periodic(0, print), "period_ticks"),
    (lambda w: w.add_periodic(14, print, math.nan), "offset_ticks"),
    (lambda w: w.add_periodic(14, print, 14), "offset_ticks"),
    (lambda w: w.add_periodic(14, None), "callback"),
    (lambda w: w.add_periodic(14, print, 0, ""), "name"),
    (lambda w: w.robot_truth("blue", [0]), "robot_id"),
])
def test_non_finite_or_absurd_numbers_raise_value_error_naming_the_argument(call, name):
    w = _world()
    with pytest.raises(ValueError, match=f"^{name}: "):
        call(w)
    w.step(6)
    _assert_finite_state(w)


def test_valid_numbers_of_other_numeric_types_still_work():
    w = World(Field.lab(), seed=1)
    w.add_robot("blue", 0, np.float32(0.5), np.int64(0), 0)  # numpy scalars are numbers
    w.add_ball(np.float64(-1.0), 0, np.float32(1.0), 0)
    w.kick("blue", 0, np.float64(3.0))
    w.run_for(np.float64(0.05))
    w.run_until(np.int64(84))
    w.run_until(10)  # already past: nothing happens
    assert w.tick == 84
    _assert_finite_state(w)


# ------------------------------------------------------------------ random numbers

NUMBERS = st.one_of(
    st.floats(),  # every double, NaN and ±inf included
    st.floats(width=32),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 0.0, -0.0,
                     MAX_PLACED_BALL_SPEED_MPS, MAX_KICK_SPEED_MPS]),
    st.sampled_from([None, True, "1", [1.0]]),
)
SMALL = st.floats(min_value=-3.0, max_value=3.0)
FAST = settings(derandomize=True, max_examples=150, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _outcome(call):
    """Run ``call``: True if it succeeded, False if it raised ValueError (anything else fails)."""
    try:
        call()
    except ValueError:
        return False
    return True


@FAST
@given(which=st.integers(0, 2), value=NUMBERS, x=SMALL, y=SMALL)
def test_add_robot_accepts_or_refuses_never_corrupts(which, value, x, y):
    w = World(Field.lab(), seed=1, log=False)
    args = [x, y, 0.3]
    args[which] = value
    ok = _outcome(lambda: w.add_robot("blue", 0, *args))
    if ok:
        w.command("blue", 0, MotionCommand(0.2, 0.1, 1.0))
        w.step(12)
        _assert_finite_state(w)
    else:
        assert w.robots() == ()


@FAST
@given(which=st.integers(0, 3), value=NUMBERS, place=st.booleans())
def test_add_and_place_ball_accept_or_refuse_never_corrupt(which, value, place):
    w = _world()
    args = [1.0, -0.5, 0.5, 0.2]
    args[which] = value
    if place:
        w.add_ball(-1.0, 0.5)
        ok = _outcome(lambda: w.place_ball(*args))
    else:
        ok = _outcome(lambda: w.add_ball(*args))
    assert ok or place or w.ball_truth() is None
    if ok:
        b = w.ball_truth()
        assert math.hypot(b.vx_mps, b.vy_mps) <= MAX_PLACED_BALL_SPEED_MPS
    w.step(42)
    _assert_finite_state(w)


@FAST
@given(speed=NUMBERS)
def test_kick_accepts_or_refuses_never_corrupts(speed):
    w = World(Field.lab(), seed=0, log=False)
    w.add_robot("blue", 0, -1.5, 0.0, 0.0, perfect=True)
    w.add_ball(-1.5 + 0.055 + 0.0215 + 0.002, 0.0)
    if _outcome(lambda: w.kick("blue", 0, speed)):
        assert 0.0 <= speed <= MAX_KICK_SPEED_MPS
    w.step(12)
    b = w.ball_truth()
    assert math.hypot(b.vx_mps, b.vy_mps) <= MAX_BALL_SPEED_MPS + 1e-6
    _assert_finite_state(w)


@FAST
@given(vx=NUMBERS, vy=NUMBERS, heading=NUMBERS, unwrapped=st.booleans())
def test_command_accepts_or_refuses_never_corrupts(vx, vy, heading, unwrapped):
    w = _world(ball=True)
    _outcome(lambda: w.command("blue", 0, MotionCommand(vx, vy, heading, unwrapped)))
    w.step(60)
    _assert_finite_state(w)


# Durations: a valid duration longer than 0.05 s (or 42 ticks) is left out of the random
# draw only because running it would take long; the bound itself is tested above.
@FAST
@given(seconds=NUMBERS.filter(lambda v: not (isinstance(v, (int, float))
                                             and 0.05 < v <= MAX_RUN_S)))
def test_run_for_accepts_or_refuses_never_corrupts(seconds):
    w = _world()
    before = w.tick
    if not _outcome(lambda: w.run_for(seconds)):
        assert w.tick == before
    _assert_finite_state(w)


@FAST
@given(tick=NUMBERS.filter(lambda v: not (isinstance(v, (int, float)) and 42 < v <= 2**53)),
       ticks=NUMBERS.filter(lambda v: not (isinstance(v, int) and 42 < v <= 2**53)))
def test_run_until_and_step_accept_or_refuse_never_corrupt(tick, ticks):
    w = _world()
    _outcome(lambda: w.run_until(tick))
    _outcome(lambda: w.step(ticks))
    assert 0 <= w.tick <= 84
    _assert_finite_state(w)


@FAST
@given(period=NUMBERS | st.integers(1, 100), offset=NUMBERS | st.integers(0, 100))
def test_add_periodic_accepts_or_refuses_never_corrupts(period, offset):
    w = _world()
    calls = []
    ok = _outcome(lambda: w.add_periodic(period, calls.append, offset))
    assert len(w.periodic_parts) == 2 + ok
    w.step(42)
    if ok:
        assert len(calls) == len(range(offset, 42, period))
    _assert_finite_state(w)
