"""Software in the loop: ``World.add_robot(..., controller="firmware")``.

The double build of the C controller is bit-identical to the Python reference, so a
world whose robots run the firmware (all of them stepped in one ``rc_loop_step_batch``
call per control period) is the same run as the world with Python controllers: every
logged array and every event equal, faults, watchdog stops and collisions included.
A snapshot of a firmware world continues bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot_ctrl import MotionCommand
from sim2d import Field, World
from sim2d.firmware import FirmwareController, find_compiler
from sim2d.sensors import Fault
from sim2d.snapshot import dump_world, load_world

pytestmark = pytest.mark.skipif(find_compiler() is None,
                                reason="no C compiler: the firmware cannot be built")

MODES = ("fusion", "kalman", "encoder")


def twelve_robots(controller: str, precision: str = "double", seed: int = 2) -> World:
    """Division B, 12 robots of all three modes driving into each other, a rolling ball,
    and faults on three robots (radio loss → watchdog, gyro clipping, encoder glitches,
    a dead compass)."""
    world = World(Field.division_b(), seed=seed)
    for team, side in (("blue", -1.0), ("yellow", 1.0)):
        for i in range(6):
            world.add_robot(team, i, side * (0.6 + 0.6 * i), 0.9 * ((i % 3) - 1), 0.2 * i,
                            mode=MODES[i % 3], controller=controller,
                            firmware_precision=precision)
            world.command(team, i, MotionCommand(0.3 * math.sin(i), 0.6 * side,
                                                 0.5 * i - 1.0))
    world.add_ball(0.0, 0.0, 1.5, 0.7)
    world.inject_fault("blue", 0, Fault.radio_loss(start_s=0.5, duration_s=1.0))
    world.inject_fault("blue", 1, Fault.gyro_saturation(start_s=0.3, duration_s=1.0,
                                                        full_scale_rad_s=0.5))
    world.inject_fault("yellow", 2, Fault.encoder_glitch(start_s=0.2, duration_s=2.0,
                                                         wheel=1, spike_mps=0.8,
                                                         probability=0.2))
    world.inject_fault("yellow", 4, Fault.compass_dead(start_s=0.0, duration_s=2.0))
    return world


def logs(world: World) -> dict[tuple[str, int], dict[str, np.ndarray]]:
    out = {}
    for team in ("blue", "yellow"):
        for i in range(6):
            log = world.robot_log(team, i)
            out[(team, i)] = {k: v for k, v in vars(log).items() if isinstance(v, np.ndarray)}
    return out


def assert_same_logs(a: World, b: World) -> None:
    la, lb = logs(a), logs(b)
    for key, arrays in la.items():
        for name, value in arrays.items():
            assert np.array_equal(value, lb[key][name], equal_nan=True), (key, name)


def test_a_double_firmware_world_is_the_python_world_bit_for_bit():
    python, firmware = twelve_robots("python"), twelve_robots("firmware")
    python.run_for(3.0)
    firmware.run_for(3.0)
    assert_same_logs(python, firmware)
    assert python.events == firmware.events
    assert len(python.events) > 0                        # collisions happened
    # The radio loss made the watchdog act on both alike.
    assert (python.robot_faults("blue", 0).commands_lost
            == firmware.robot_faults("blue", 0).commands_lost > 0)
    for team, i in (("blue", 1), ("yellow", 2), ("yellow", 4)):
        assert (python.robot_controller(team, i).estimator.diagnostics
                == firmware.robot_controller(team, i).estimator.diagnostics)
    assert isinstance(firmware.robot_controller("blue", 3), FirmwareController)


def radio_cut(controller: str) -> World:
    world = World(Field.division_b(), seed=4)
    world.add_robot("blue", 0, 0.0, 0.0, 0.0, controller=controller)
    world.command("blue", 0, MotionCommand(0.8, 0.0, 0.7))
    world.run_for(2.0)
    world.set_radio_lost("blue", 0, True)
    world.run_for(2.0)
    return world


def test_the_watchdog_stops_a_firmware_robot_whose_radio_is_lost():
    """Radio lost at 2 s while driving at 0.8 m/s: from 0.25 s later (36 periods) the
    command in force is (0, 0, held heading), as with the Python loop, period for
    period; the robot is still (< 1 cm/s) 1.5 s after the cut."""
    world = radio_cut("firmware")
    log = world.robot_log("blue", 0)
    cut = 2 * 140
    assert np.all(log.command[cut:cut + 35, :2] == (0.8, 0.0))
    assert np.all(log.command[cut + 36:, :2] == 0.0)
    speed = np.hypot(np.diff(log.x_m), np.diff(log.y_m)) * 140.0
    assert speed[cut + int(1.5 * 140):].max() < 0.01
    reference = radio_cut("python").robot_log("blue", 0)
    assert np.array_equal(reference.command, log.command)
    assert np.array_equal(reference.theta_unwrapped_rad, log.theta_unwrapped_rad)


def test_a_snapshot_of_a_firmware_world_continues_bit_for_bit():
    straight = twelve_robots("firmware")
    straight.run_for(2.0)
    resumed = twelve_robots("firmware")
    resumed.run_for(1.0)
    copy = load_world(dump_world(resumed), World)
    copy.run_for(1.0)
    assert_same_logs(straight, copy)


def test_a_float32_firmware_world_stays_near_the_python_world():
    """The float32 build in the loop: the robots drive into each other, so contacts and
    encoder counts amplify the last-bit differences; still every true heading stays
    within 0.05 rad of the Python run over 3 s (measured ≤ 0.005 rad)."""
    python, firmware = twelve_robots("python"), twelve_robots("firmware", "float32")
    python.run_for(3.0)
    firmware.run_for(3.0)
    for key, arrays in logs(python).items():
        other = logs(firmware)[key]
        diff = np.abs(arrays["theta_unwrapped_rad"] - other["theta_unwrapped_rad"])
        assert diff.max() < 0.05, key


def test_bad_controller_arguments_are_refused():
    world = World(Field.division_b(), seed=0)
    with pytest.raises(ValueError, match="controller"):
        world.add_robot("blue", 0, 0.0, 0.0, 0.0, controller="rust")
    with pytest.raises(ValueError, match="firmware_precision"):
        world.add_robot("blue", 0, 0.0, 0.0, 0.0, controller="firmware",
                        firmware_precision="half")
    world.add_robot("blue", 0, 0.0, 0.0, 0.0, controller="firmware")
    world.add_robot("blue", 1, 1.0, 0.0, 0.0, controller="python")   # mixed is fine
    world.run_for(0.1)


def rate_world(controller: str, precision: str = "double") -> World:
    """One robot per mode under rate commands (a simulator's angular velocity): ±2 rad/s,
    back to a heading, a new rate while translating."""
    world = World(Field.division_b(), seed=6)
    for i, mode in enumerate(MODES):
        world.add_robot("blue", i, -2.0 + 2.0 * i, 0.0, 0.3 * i, mode=mode,
                        controller=controller, firmware_precision=precision)
    for command, seconds in ((MotionCommand(0.0, 0.0, 0.0, yaw_rate_rad_s=2.0), 2.0),
                             (MotionCommand(0.0, 0.0, 1.0), 1.5),
                             (MotionCommand(0.2, 0.3, 0.0, yaw_rate_rad_s=-1.5), 2.0),
                             (MotionCommand(0.0, 0.0, 0.0, yaw_rate_rad_s=0.0), 1.0),
                             (MotionCommand(0.0, 0.0, -2.0, heading_unwrapped=True), 3.0)):
        for i in range(len(MODES)):
            world.command("blue", i, command)
        world.run_for(seconds)
    return world


def test_rate_commands_run_on_the_firmware_as_on_the_python_controller():
    python, firmware = rate_world("python"), rate_world("firmware")
    for i in range(len(MODES)):
        a, b = python.robot_log("blue", i), firmware.robot_log("blue", i)
        for name, value in vars(a).items():
            if isinstance(value, np.ndarray):
                assert np.array_equal(value, getattr(b, name), equal_nan=True), (i, name)
        assert firmware.robot_controller("blue", i).command.yaw_rate_rad_s is None
    # ... and it turned: 2 rad/s for 2 s (slewed in), about 3.5 rad
    log = firmware.robot_log("blue", 1)
    assert log.theta_unwrapped_rad[279] - log.theta_unwrapped_rad[0] == pytest.approx(3.7, abs=0.4)


def test_rate_commands_on_the_float32_firmware_follow_the_python_run():
    """Float32 in the loop under rate commands: at the end of each segment the true
    heading is within 3 mrad of the Python run (measured ≤ 0.1 mrad for fusion and
    encoder, ≤ 1.7 mrad for kalman, whose bias estimate drifts apart while rate mode has
    no heading to return to); mid-turn, at up to 4 rad/s, a period's timing difference
    shows as more (measured ≤ 7.3 mrad)."""
    python, firmware = rate_world("python"), rate_world("firmware", "float32")
    ends = np.cumsum([280, 210, 280, 140, 420]) - 1   # control periods per segment
    for i in range(len(MODES)):
        a, b = python.robot_log("blue", i), firmware.robot_log("blue", i)
        diff = np.abs(a.theta_unwrapped_rad - b.theta_unwrapped_rad)
        assert diff[ends].max() < 3e-3, (i, diff[ends])
        assert diff.max() < 0.03, i


def test_a_match_on_the_firmware_is_the_match_on_the_python_controllers():
    """The match runner's default (firmware, double build) plays the Python match bit
    for bit: score, statistics, every referee and kick event."""
    from experiments.match import MatchConfig, run_match

    assert MatchConfig().controller_runs_on == "firmware"
    docs = []
    for runs_on in ("firmware", "python"):
        result = run_match(MatchConfig(duration_s=4.0, seed=4, blue_mode="fusion",
                                       yellow_mode="kalman", controller_runs_on=runs_on))
        doc = result.to_json()
        doc.pop("wall_time_s")
        docs.append(doc)
    assert docs[0]["events"] and docs[0]["sim_time_s"] >= 4.0
    assert docs[0] == docs[1]
