"""Experiment 1 (the paper's Table 1): rotate in place, measure the heading error.

Each trial runs in the simulator; the turn is read from simulator truth and,
with ``vision=True``, measured as the paper did: through the overhead camera,
averaging ``MEASURE_S`` of frames before the turn and after the robot has
settled, the error being the measured turn minus the target.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

from experiments.lab import DEFAULT_LAB, Lab
from robot_ctrl import ControllerConfig, MotionCommand, wrap
from sim2d import SimRobotSpec, World

MEASURE_S = 0.5
MEASURE_STRIDE = 2
"""The robot stands still while measured: every 2nd frame (15 of 0.5 s) averages
the pose as well as all 30 (per-frame noise ≈ 0.07°)."""
REST_BEFORE_S = 2.0
SETTLE_RATE_RAD_S = 0.01
SETTLE_HOLD_S = 0.25
MAX_TURN_TIME_S = 10.0


@dataclass(frozen=True)
class RotationTrial:
    """One rotation trial.

    Attributes:
        target_deg: commanded counter-clockwise turn, degrees.
        mode: the robot's estimator.
        seed: the trial's seed (robot build and sensor noise).
        truth_error_deg: true turned angle minus target, degrees (like Table 1).
        estimate_error_deg: the robot's belief minus the truth, degrees.
        settle_time_s: when the robot had come to rest, s.
        vision_error_deg: measured (camera) turn minus target, degrees; NaN
            without vision.
        vision_frames: frames averaged (before + after the turn) with vision.
    """

    target_deg: float
    mode: str
    seed: int
    truth_error_deg: float
    estimate_error_deg: float
    settle_time_s: float
    vision_error_deg: float = math.nan
    vision_frames: int = 0


def turn_target_rad(start_rad: float, target_deg: float) -> float:
    """The unwrapped heading target of a counter-clockwise turn of ``target_deg`` from the
    controller's unwrapped heading ``start_rad`` (command it with ``heading_unwrapped``)."""
    return start_rad + math.radians(target_deg)


def settle(world: World, team: str, robot_id: int, max_s: float = MAX_TURN_TIME_S) -> float:
    """Run until the robot's true yaw rate has stayed below ``SETTLE_RATE_RAD_S`` for
    ``SETTLE_HOLD_S``; returns the time (s) at which that was reached."""
    hold_ticks = round(SETTLE_HOLD_S * 840)
    still = 0
    end = world.tick + round(max_s * 840)
    while world.tick < end:
        world.step(6)
        if abs(world.robot_velocity(team, robot_id)[2]) < SETTLE_RATE_RAD_S:
            still += 6
            if still >= hold_ticks:
                break
        else:
            still = 0
    return world.time_s


def run_rotation_trial(target_deg: float, mode: str, seed: int, vision: bool = False,
                       config: ControllerConfig | None = None,
                       spec: SimRobotSpec | None = None, lab: Lab = DEFAULT_LAB) -> RotationTrial:
    """Rotate an as-built robot in place on the lab floor by ``target_deg``.

    The robot's heading is averaged over ``MEASURE_S`` of camera frames before
    the turn and after it has settled, from truth and, with ``vision``,
    through the camera; the error is the heading change minus the target (on
    the branch nearest the target: a camera sees headings, not turns).
    The robot stands ``REST_BEFORE_S`` first (switched on, waiting for the
    command), so its estimator has settled on its sensors before the
    "before" heading is taken.

    ``config``: what the robot's controller believes (calibrated compass or
    kinematics; default ``lab.robot``). ``spec``: the simulated robot's
    chassis, drive and as-built errors (default ``lab.sim.robot``); the robot
    is built to ``lab.drawing`` whatever ``config`` believes.
    ``lab``: simulator and controller configuration (TOML files).
    """
    world = lab.world(seed)
    lab.add_robot(world, "blue", 0, 0.0, 0.0, 0.0, mode, config=config, spec=spec)
    rig = lab.rig(world, seed, vision=vision)
    rig.frame_stride = MEASURE_STRIDE
    world.run_for(REST_BEFORE_S)
    before = rig.measure("blue", 0, MEASURE_S)
    start = world.robot_controller("blue", 0).heading_unwrapped_rad
    world.command("blue", 0, MotionCommand(0.0, 0.0, turn_target_rad(start, target_deg),
                                           heading_unwrapped=True))
    world.run_for(0.5 + abs(math.radians(target_deg)) / world.robot_controller(
        "blue", 0).params.max_yaw_rate_rad_s)
    settle_time = settle(world, "blue", 0)
    after = rig.measure("blue", 0, MEASURE_S)
    target = math.radians(target_deg)
    truth_err = wrap(after.truth_theta_rad - before.truth_theta_rad - target)
    est_err = wrap(world.robot_estimate("blue", 0) - world.robot_truth("blue", 0).theta_rad)
    vision_err = math.nan
    if vision:
        vision_err = math.degrees(wrap(after.theta_rad - before.theta_rad - target))
    return RotationTrial(float(target_deg), mode, seed, math.degrees(truth_err),
                         math.degrees(est_err), settle_time, vision_err,
                         before.detected + after.detected)


@dataclass(frozen=True)
class RotationSummary:
    """Trials of one target and mode, summarised (degrees)."""

    target_deg: float
    mode: str
    trials: int
    mean_error_deg: float
    mean_abs_error_deg: float
    std_error_deg: float


def summarise(trials: list[RotationTrial], vision: bool = False) -> RotationSummary:
    """Mean signed error (Table 1's figure), mean |error| and sample std, of the truth
    errors or (``vision``) of the camera-measured ones."""
    if not trials:
        raise ValueError("trials: empty")
    errors = [t.vision_error_deg if vision else t.truth_error_deg for t in trials]
    return RotationSummary(trials[0].target_deg, trials[0].mode, len(errors),
                           statistics.fmean(errors), statistics.fmean(abs(e) for e in errors),
                           statistics.stdev(errors) if len(errors) > 1 else 0.0)
