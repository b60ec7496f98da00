"""World: the scripting API, physics behaviour, determinism, bad input."""

import math

import numpy as np
import pytest

from robot_ctrl import ControllerConfig, MotionCommand, OmniKinematics, Pose2D, RobotParams
from sim2d import ChassisParams, Field, SensorSuite, SimRobotSpec, World
from sim2d.sensors import GyroParams

NOMINAL = OmniKinematics.from_params(RobotParams())


def _world(seed=1, **robot):
    w = World(Field.lab(), seed=seed)
    args = {"team": "blue", "robot_id": 0, "x_m": 0.0, "y_m": 0.0, "theta_rad": 0.0}
    args.update(robot)
    w.add_robot(**args)
    return w


def test_api_as_documented():
    world = World(field=Field.lab(), seed=1)
    world.add_robot(team="blue", robot_id=0, x_m=-2.0, y_m=0.0, theta_rad=0.0, mode="fusion",
                    perfect=False)
    world.command("blue", 0, MotionCommand(vx_mps=0.0, vy_mps=0.05, heading_rad=0.0))
    world.run_for(10.0)
    pose = world.robot_truth("blue", 0)
    est = world.robot_estimate("blue", 0)
    assert isinstance(pose, Pose2D) and isinstance(est, float)
    assert world.tick == 8400 and world.time_s == pytest.approx(10.0)
    # 10 s at 0.05 m/s forward (+x), minus the acceleration ramp.
    assert pose.x_m - (-2.0) == pytest.approx(0.5, abs=0.02)
    assert abs(pose.y_m) < 0.05


def test_gentle_motion_follows_eq2_of_the_true_geometry():
    w = _world(perfect=True)
    w.command("blue", 0, MotionCommand(0.2, 0.5, 0.0))
    w.run_for(3.0)
    log = w.robot_log("blue", 0)
    build = w.robot_build("blue", 0)
    kin = OmniKinematics(build.wheel_angles_deg, build.wheel_distances_m)
    synth = np.array([kin.body_velocity(m) for m in log.true_wheel_speeds_mps[-140:]])
    true = log.true_body_velocity[-140:]
    speed = np.hypot(true[:, 0], true[:, 1])
    err = np.hypot(synth[:, 0] - true[:, 0], synth[:, 1] - true[:, 1])
    assert speed.mean() == pytest.approx(math.hypot(0.2, 0.5), rel=0.02)
    assert np.max(err / speed) < 0.01
    assert max(abs(s) for s in w.wheel_slip_mps("blue", 0)) < 1e-3


def test_acceleration_beyond_traction_makes_the_wheels_slip():
    # The controller's own slew limit is raised far beyond μ·g ≈ 7.8 m/s².
    cfg = ControllerConfig(robot=RobotParams(max_accel_mps2=40.0))
    w = _world(x_m=-2.0, perfect=True, config=cfg)
    w.command("blue", 0, MotionCommand(0.0, 3.0, 0.0))
    w.run_for(0.3)
    log = w.robot_log("blue", 0)
    encoder_vy = np.array([NOMINAL.body_velocity(m)[1] for m in log.wheel_speeds_mps])
    true_vy = log.true_body_velocity[:, 1]
    # The chassis accelerates at the traction limit (≈ 6 m/s² for this wheel layout) ...
    accel = (true_vy[-1] - true_vy[10]) / (log.t_s[-1] - log.t_s[10])
    assert 4.0 < accel < 7.8
    # ... while the encoders report the spinning wheels, far faster than the body.
    assert np.max(encoder_vy - true_vy) > 1.0


def test_gentle_acceleration_does_not_slip():
    w = _world(x_m=-2.0, perfect=True)
    w.command("blue", 0, MotionCommand(0.0, 2.0, 0.0))
    w.run_for(1.0)
    log = w.robot_log("blue", 0)
    encoder_vy = np.array([NOMINAL.body_velocity(m)[1] for m in log.wheel_speeds_mps])
    assert np.max(np.abs(encoder_vy - log.true_body_velocity[:, 1])) < 0.05


def test_driven_into_a_wall_encoders_diverge_gyro_does_not():
    sensors = SensorSuite(gyro=GyroParams(turn_on_bias_std_rad_s=0.0))
    w = World(Field.lab(), seed=5, sensors=sensors)
    start = math.radians(20.0)
    w.add_robot("blue", 0, 2.2, 0.0, start, mode="encoder")
    # 0.5 m/s: at 1 m/s the impact spins the robot past the gyro's ±300 °/s range.
    w.command("blue", 0, MotionCommand(0.0, 0.5, start))
    w.run_for(4.0)
    pose = w.robot_truth("blue", 0)
    # Stopped at the wall (x = 2.5 m) with its flat front (0.055 m) against it.
    assert pose.x_m == pytest.approx(2.5 - 0.055, abs=0.01)
    assert abs(w.robot_velocity("blue", 0)[0]) < 0.02
    log = w.robot_log("blue", 0)
    dt = 1.0 / 140.0
    gyro_heading = start + np.cumsum(log.gyro_rad_s) * dt
    enc_heading = start + np.cumsum([NOMINAL.yaw_rate(m) for m in log.wheel_speeds_mps]) * dt
    true = log.theta_unwrapped_rad
    assert abs(math.degrees(true[-1] - enc_heading[-1])) > 10.0
    assert np.max(np.abs(log.gyro_rad_s)) < math.radians(299.0)
    assert abs(math.degrees(true[-1] - gyro_heading[-1])) < 1.0
    assert any(e.kind == "collision" and "wall" in (e.body_a, e.body_b) for e in w.events)


def test_momentum_roughly_conserved_in_a_robot_collision():
    w = World(Field.lab(), seed=2)
    w.add_robot("blue", 0, -1.0, 0.0, 0.0, perfect=True)
    w.add_robot("yellow", 0, 0.0, 0.0, math.pi, perfect=True)
    w.command("blue", 0, MotionCommand(0.0, 2.0, 0.0))
    w.command("yellow", 0, MotionCommand(0.0, 0.0, math.pi))

    def momentum():
        return sum(2.5 * w.robot_velocity(t, 0)[0] for t in ("blue", "yellow"))

    while not any(e.kind == "collision" for e in w.events):
        before = momentum()
        w.step(1)
    w.step(2)  # the contact resolves within a few ticks; traction acts only μN·dt per tick
    after = momentum()
    assert before > 3.0
    assert after == pytest.approx(before, rel=0.1)
    assert w.robot_velocity("yellow", 0)[0] > 0.5


def test_same_seed_same_run_different_seed_different():
    def run(seed):
        w = _world(seed=seed)
        w.command("blue", 0, MotionCommand(0.3, 0.4, 1.0))
        w.run_for(2.0)
        return w.robot_log("blue", 0)

    a, b, c = run(3), run(3), run(4)
    assert np.array_equal(a.x_m, b.x_m) and np.array_equal(a.gyro_rad_s, b.gyro_rad_s)
    assert np.array_equal(a.estimate_rad, b.estimate_rad)
    assert not np.array_equal(a.gyro_rad_s, c.gyro_rad_s)


def test_snapshot_restore_continues_identically():
    w = _world(seed=7)
    w.add_ball(0.5, 0.3, 1.0, 0.0)
    w.command("blue", 0, MotionCommand(0.0, 0.5, 0.5))
    w.run_for(1.0)
    snap = w.snapshot()
    w.run_for(1.0)
    copy = World.restore(snap)
    copy.run_for(1.0)
    assert copy.robot_truth("blue", 0) == w.robot_truth("blue", 0)
    assert copy.ball_truth() == w.ball_truth()
    assert copy.robot_estimate("blue", 0) == w.robot_estimate("blue", 0)


def test_each_rate_fires_the_right_number_of_times():
    w = _world()
    calls = []
    w.add_periodic(14, lambda world: calls.append(world.tick))
    w.run_for(10.0)
    log = w.robot_log("blue", 0)
    assert len(log.tick) == 1400                                   # controller 140 Hz
    assert np.count_nonzero(~np.isnan(log.compass_rad)) == 200     # compass 20 Hz
    assert len(calls) == 600 and calls[:3] == [0, 14, 28]          # camera / strategy 60 Hz
    assert np.all(np.diff(log.tick) == 6)


def test_every_periodic_part_is_declared_on_the_one_clock():
    w = _world()
    calls = []
    first = w.add_periodic(14, lambda world: calls.append(("first", world.tick)), name="strategy")
    second = w.add_periodic(7, lambda world: calls.append(("second", world.tick)), offset_ticks=3)
    parts = w.periodic_parts
    assert [p.name for p in parts][:2] == ["controller", "compass"]
    assert [(p.rate.period_ticks, p.rate.offset_ticks) for p in parts] == [
        (6, 0), (42, 0), (14, 0), (7, 3)]
    assert parts[2:] == (first, second) and first.name == "strategy"
    assert "lambda" in second.name                     # default name: the callback's
    w.step(18)
    assert calls == [("first", 0), ("second", 3), ("second", 10), ("first", 14),
                     ("second", 17)]                   # declaration order within a tick
    log = w.robot_log("blue", 0)
    assert log.tick.tolist() == [0, 6, 12]
    assert np.isnan(log.compass_rad).tolist() == [False, True, True]


def test_callbacks_run_after_the_controllers_of_the_same_tick():
    w = _world()
    seen = []
    w.add_periodic(6, lambda world: seen.append(len(world.robot_log("blue", 0).tick)))
    w.step(13)
    assert seen == [1, 2, 3]


def test_camera_declares_itself_as_a_part():
    from sim2d.camera import CameraParams, CameraRecorder

    w = _world()
    CameraRecorder(w, CameraParams())
    assert [p.name for p in w.periodic_parts] == ["controller", "compass", "camera"]
    assert w.periodic_parts[-1].rate.period_ticks == 14


@pytest.mark.parametrize(("mode", "lo", "hi"), [("encoder", 4.0, 20.0), ("fusion", -2.0, 2.0)])
def test_as_built_360_turn(mode, lo, hi):
    misses = []
    for seed in (1, 2, 3):
        w = _world(seed=seed, mode=mode)
        w.command("blue", 0, MotionCommand(0.0, 0.0, 2.0 * math.pi))
        w.run_for(4.0)
        misses.append(math.degrees(w.robot_heading_unwrapped("blue", 0)) - 360.0)
    assert all(lo < m < hi for m in misses), misses


def test_perfect_robot_encoder_turn_is_accurate():
    w = _world(mode="encoder", perfect=True)
    w.command("blue", 0, MotionCommand(0.0, 0.0, 2.0 * math.pi))
    w.run_for(4.0)
    assert math.degrees(w.robot_heading_unwrapped("blue", 0)) == pytest.approx(360.0, abs=0.5)


def test_radio_loss_stops_the_robot():
    w = _world(x_m=-1.0)
    w.command("blue", 0, MotionCommand(0.0, 1.0, 0.0))
    w.run_for(1.0)
    w.set_radio_lost("blue", 0, True)
    w.run_for(1.0)
    assert math.hypot(*w.robot_velocity("blue", 0)[:2]) < 0.01


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"team": "red"}, "team"),
    ({"robot_id": 16}, "robot_id"),
    ({"x_m": 2.45}, "x_m"),
    ({"x_m": float("nan")}, "x_m"),
    ({"mode": "magic"}, "mode"),
])
def test_bad_robot_parameters(kwargs, match):
    w = World(Field.lab(), seed=0)
    args = {"team": "blue", "robot_id": 0, "x_m": 0.0, "y_m": 0.0, "theta_rad": 0.0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        w.add_robot(**args)


def test_duplicates_overlaps_unknowns_and_bad_commands():
    w = _world()
    with pytest.raises(ValueError, match="robot_id"):
        w.add_robot("blue", 0, 1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="overlaps"):
        w.add_robot("yellow", 0, 0.1, 0.0, 0.0)
    with pytest.raises(ValueError, match="robot_id"):
        w.command("blue", 5, MotionCommand(0, 0, 0))
    with pytest.raises(ValueError, match="team"):
        w.robot_truth("green", 0)
    with pytest.raises(ValueError, match="mass_kg"):
        SimRobotSpec(chassis=ChassisParams(mass_kg=0.0))
    with pytest.raises(ValueError, match="radius_m"):
        ChassisParams(radius_m=-0.09)
    w.command("blue", 0, MotionCommand(0.0, 0.3, 0.0))
    w.run_for(0.1)
    before = w.robot_controller("blue", 0).command
    with pytest.raises(ValueError, match="command"):
        w.command("blue", 0, MotionCommand(float("nan"), 0.0, 0.0))
    w.run_for(0.1)
    assert w.robot_controller("blue", 0).command == before
    with pytest.raises(ValueError, match="seed"):
        World(Field.lab(), seed=-1)


def test_compass_offset_is_the_drivers_business_not_a_turn():
    # A configured compass offset must not make the robot turn: the simulated driver
    # hands the controller world-frame headings.
    cfg = ControllerConfig(robot=RobotParams(compass_offset_rad=0.3))
    w = World(Field.lab(), seed=1, sensors=SensorSuite.ideal())
    w.add_robot("blue", 0, 0.0, 0.0, 0.0, perfect=True, config=cfg)
    w.command("blue", 0, MotionCommand(0.0, 0.0, 0.0))
    w.run_for(10.0)
    assert abs(w.robot_truth("blue", 0).theta_rad) < math.radians(0.2)
    compass = w.robot_log("blue", 0).compass_rad
    assert abs(np.nanmean(compass)) < math.radians(0.2)


def test_restored_world_keeps_event_names_and_logs():
    w = _world(seed=8, x_m=-0.4)
    w.add_ball(0.2, 0.0)
    w.command("blue", 0, MotionCommand(0.0, 1.0, 0.0))
    w.run_for(0.2)
    copy = World.restore(w.snapshot())
    for world in (w, copy):
        world.run_for(0.8)
    assert copy.events == w.events
    assert any({"ball", "blue/0"} == {e.body_a, e.body_b} for e in copy.events)
    a, b = w.robot_log("blue", 0), copy.robot_log("blue", 0)
    assert np.array_equal(a.x_m, b.x_m) and np.array_equal(a.voltages_v, b.voltages_v)


def test_snapshot_refuses_a_lambda_callback_with_a_clear_error():
    w = _world()
    w.add_periodic(14, lambda world: None)
    with pytest.raises(ValueError, match="snapshot"):
        w.snapshot()


def test_unwrapped_start_heading_gives_consistent_origins():
    w = _world(theta_rad=2 * math.pi + 0.1)
    assert w.robot_heading_unwrapped("blue", 0) == pytest.approx(0.1)
    assert w.robot_controller("blue", 0).heading_unwrapped_rad == pytest.approx(0.1)


def test_place_ball_moves_the_ball_and_rejects_bad_spots():
    w = World(Field.division_b(), seed=3)
    w.add_robot("blue", 0, -1.0, 0.0, 0.0)
    w.add_ball(0.0, 0.0, 1.0, 0.0)
    w.run_for(0.5)
    assert w.ball_truth().x_m > 0.3
    w.place_ball(1.0, 1.0)
    w.run_for(0.2)
    b = w.ball_truth()
    assert (b.x_m, b.y_m) == pytest.approx((1.0, 1.0), abs=1e-9)
    assert math.hypot(b.vx_mps, b.vy_mps) == 0.0
    w.place_ball(2.0, -1.0, 0.0, 0.5)
    w.run_for(0.5)
    assert w.ball_truth().y_m == pytest.approx(-1.0 + 0.5 * 0.5 - 0.5 * 0.35 * 0.25, abs=0.01)
    with pytest.raises(ValueError, match="overlaps"):
        w.place_ball(-1.0, 0.0)
    with pytest.raises(ValueError, match="walls"):
        w.place_ball(9.0, 0.0)
    with pytest.raises(ValueError, match="no ball"):
        World(Field.lab(), seed=1).place_ball(0.0, 0.0)


def test_robot_poses_equal_robot_truth_in_order():
    w = World(Field.division_b(), seed=4)
    w.add_robot("blue", 2, -1.0, 0.5, 3.0)
    w.add_robot("yellow", 0, 1.0, -0.5, -1.0)
    w.command("blue", 2, MotionCommand(0.3, 0.2, 3.1))
    w.run_for(0.5)
    poses = w.robot_poses()
    assert [(p[0], p[1]) for p in poses] == list(w.robots())
    for team, rid, x, y, th in poses:
        truth = w.robot_truth(team, rid)
        assert (x, y, th) == (truth.x_m, truth.y_m, truth.theta_rad)
        assert -math.pi <= th < math.pi
