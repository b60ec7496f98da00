"""Simulator-backed world models: noise statistics and latency of FastWorldModel; the camera
path on Division B; the simulated robot as the team AI is told about it."""

import math

import numpy as np
import pytest

from experiments.worlds import (
    FRAME_PERIOD_S,
    STRATEGY_PERIOD_S,
    CameraWorldModel,
    FastVisionConfig,
    FastWorldModel,
    division_b_camera,
    robot_shape,
    team_nav_config,
)
from robot_ctrl import MotionCommand
from sim2d import ChassisParams, Field, World
from sim2d.actuators import DRIBBLER_HALF_WIDTH_M, DRIBBLER_REACH_M
from strategy.navigation import FRAME_S, NavConfig
from strategy.types import RobotShape


def _still_world(seed: int = 1) -> World:
    w = World(Field.division_b(), seed=seed, log=False)
    w.add_robot("blue", 0, -1.0, 0.5, 0.3)
    w.add_robot("yellow", 2, 1.5, -0.7, -2.0)
    w.add_ball(0.2, 0.1)
    return w


def test_fast_model_noise_matches_the_configured_sigmas():
    w = _still_world()
    cfg = FastVisionConfig()
    wm = FastWorldModel(w.field, np.random.default_rng(7), cfg)
    ex, ey, eh, bx = [], [], [], []
    for _ in range(600):
        w.step(14)
        s = wm.observe(w)
        r = s.robot("blue", 0)
        truth = w.robot_truth("blue", 0)  # still robot: truth does not change with latency
        ex.append(r.x_m - truth.x_m)
        ey.append(r.y_m - truth.y_m)
        eh.append(math.remainder(r.theta_rad - truth.theta_rad, 2 * math.pi))
        bx.append(s.ball.x_m - w.ball_truth().x_m)
    # 600 samples: the sample σ is within ±10 % of the true one with > 99 % probability.
    assert np.std(ex) == pytest.approx(cfg.position_sigma_m, rel=0.1)
    assert np.std(ey) == pytest.approx(cfg.position_sigma_m, rel=0.1)
    assert np.std(eh) == pytest.approx(cfg.heading_sigma_rad, rel=0.1)
    assert np.std(bx) == pytest.approx(cfg.ball_sigma_m, rel=0.1)
    assert abs(np.mean(ex)) < 0.0004  # unbiased (4σ/√600 ≈ 0.33 mm)
    # Velocity of a still robot from the 5-frame line fit: σ_p/(T·√10) ≈ 0.038 m/s.
    vx = []
    for _ in range(300):
        w.step(14)
        vx.append(wm.observe(w).robot("blue", 0).vx_mps)
    assert np.std(vx) == pytest.approx(cfg.position_sigma_m / (FRAME_PERIOD_S * math.sqrt(10)),
                                       rel=0.2)


def test_fast_model_is_seeded():
    a = [FastWorldModel(Field.division_b(), np.random.default_rng(3)) for _ in range(2)]
    worlds = [_still_world(), _still_world()]
    for _ in range(5):
        states = []
        for w, wm in zip(worlds, a, strict=True):
            w.step(14)
            states.append(wm.observe(w))
        assert states[0] == states[1]


def test_fast_model_latency_is_whole_frames():
    field = Field.division_b()
    w = World(field, seed=2, log=False)
    w.add_robot("blue", 1, 0.0, 0.0, 0.0)
    w.command("blue", 1, MotionCommand(0.0, 1.0, 0.0))  # forward = +x
    cfg = FastVisionConfig(position_sigma_m=0.0, heading_sigma_rad=0.0, ball_sigma_m=0.0,
                           latency_frames=2)
    wm = FastWorldModel(field, np.random.default_rng(0), cfg)
    truth_x = []
    for _ in range(60):
        w.step(14)
        truth_x.append(w.robot_truth("blue", 1).x_m)
        s = wm.observe(w)
    # Delivered now = captured two frames (33 ms) ago, and stamped with that time.
    assert s.robot("blue", 1).x_m == pytest.approx(truth_x[-3], abs=1e-12)
    assert s.t_s == pytest.approx(w.time_s - 2 * FRAME_PERIOD_S, abs=1e-9)
    assert wm.latency_s == pytest.approx(2 / 60)
    # The moving robot's velocity is measured (1 m/s reached after the 3 m/s² ramp).
    assert s.robot("blue", 1).vx_mps == pytest.approx(1.0, abs=0.05)


def test_camera_model_covers_division_b():
    field = Field.division_b()
    cal = division_b_camera().calibration()
    corners = np.array([[sx * field.wall_half_length_m, sy * field.wall_half_width_m, 0.0]
                        for sx in (-1, 1) for sy in (-1, 1)])
    px = cal.project(corners)
    assert np.all(px[:, 0] > 20) and np.all(px[:, 0] < cal.image_width - 20)
    assert np.all(px[:, 1] > 20) and np.all(px[:, 1] < cal.image_height - 20)

    w = World(field, seed=3, log=False)
    poses = [("blue", 0, -4.3, 0.0, 0.2), ("blue", 3, -2.0, 2.9, 1.0),
             ("yellow", 1, 4.4, -3.0, -2.0), ("yellow", 5, 0.5, -0.3, 3.0),
             ("blue", 2, 3.5, 3.0, -0.5)]
    for team, rid, x, y, th in poses:
        w.add_robot(team, rid, x, y, th)
    w.add_ball(-4.0, -3.1)
    wm = CameraWorldModel.for_field(field, np.random.default_rng(1), renderer_seed=4)
    for _ in range(3):
        w.step(14)
        s = wm.observe(w)
    assert len(s.robots) == len(poses)
    for r in s.robots:
        truth = w.robot_truth(r.team, r.robot_id)
        assert math.hypot(r.x_m - truth.x_m, r.y_m - truth.y_m) < 0.003
        assert abs(math.remainder(r.theta_rad - truth.theta_rad, 2 * math.pi)) < math.radians(1)
    b = w.ball_truth()
    assert s.ball is not None
    assert math.hypot(s.ball.x_m - b.x_m, s.ball.y_m - b.y_m) < 0.005


@pytest.mark.claims  # builds a second Division B renderer (≈ 5 s)
def test_camera_model_draws_and_sees_the_given_chassis():
    # A taller, wider robot (a match's simulator configuration): drawn with its shape,
    # markers at its height, and vision back-projects at that height, so poses stay exact.
    field = Field.division_b()
    tall = ChassisParams(radius_m=0.085, height_m=0.15)
    wm = CameraWorldModel.for_field(field, np.random.default_rng(1), renderer_seed=4,
                                    chassis=tall)
    assert wm.renderer.chassis == tall and wm.renderer.robot_height_m == 0.15
    w = World(field, seed=3, log=False)
    w.add_robot("blue", 0, -2.0, 1.5, 0.7)
    for _ in range(2):
        w.step(14)
        s = wm.observe(w)
    (seen,) = s.robots
    truth = w.robot_truth("blue", 0)
    assert math.hypot(seen.x_m - truth.x_m, seen.y_m - truth.y_m) < 0.003


def test_the_team_is_told_the_simulated_robot_and_clock():
    chassis = ChassisParams()
    shape = robot_shape()
    assert (shape.radius_m, shape.front_flat_m) == (chassis.radius_m, chassis.front_flat_m)
    assert (shape.dribbler_reach_m, shape.dribbler_half_width_m) == (DRIBBLER_REACH_M,
                                                                     DRIBBLER_HALF_WIDTH_M)
    # The team AI's defaults are this robot and this clock (so matches did not change).
    assert shape == RobotShape()
    nav = team_nav_config(0.05)
    assert nav.shape == shape and nav.latency_s == 0.05
    assert nav.frame_period_s == STRATEGY_PERIOD_S == FRAME_S == pytest.approx(1.0 / 60.0)
    assert team_nav_config(FastVisionConfig().latency_s) == NavConfig()
    # Another chassis reaches the team as another shape.
    wide = robot_shape(ChassisParams(radius_m=0.085, front_flat_m=0.06))
    assert (wide.radius_m, wide.hold_distance_m) == (0.085, pytest.approx(0.0815, abs=1e-12))
