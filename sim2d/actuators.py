"""Kicker and dribbler: how a robot acts on the ball (velocity level, per tick)."""

from __future__ import annotations

import math

import numpy as np

from sim2d.ball import MAX_BALL_SPEED_MPS, BallParams
from sim2d.robot import ChassisParams

DRIBBLER_HALF_WIDTH_M = 0.035
"""Half the width of the zone in front of the flat where the ball is under control."""
DRIBBLER_REACH_M = 0.02
"""How far beyond touching the flat the kicker and dribbler still reach the ball."""
DRIBBLER_NATURAL_HZ = 20.0
DRIBBLER_MAX_FORCE_N = 2.0


def actuate_ball(chassis: ChassisParams, ball: BallParams, robot_xy: tuple[float, float],
                 heading_rad: float, robot_velocity: np.ndarray, ball_xy: tuple[float, float],
                 ball_velocity: np.ndarray, ball_spin: np.ndarray, kick_speed_mps: float,
                 dribbler_on: bool, dt_s: float) -> float | None:
    """Apply an armed kicker or a running dribbler to a ball in front of the robot.

    The ball is "at the front" when its centre lies within ``DRIBBLER_REACH_M``
    of touching the flat front and within ±``DRIBBLER_HALF_WIDTH_M`` sideways.

    * Kick (flat): the ball leaves at the robot's velocity plus
      ``kick_speed_mps`` along the heading, capped at the rules' 6.5 m/s,
      without spin (so it slides first); the robot recoils.
    * Dribbler: a critically damped spring (``DRIBBLER_NATURAL_HZ``) pulls
      the ball to the dribbler point, the force capped at
      ``DRIBBLER_MAX_FORCE_N``; the reaction acts on the robot (momentum kept);
      the held ball rolls with the bar.

    ``robot_velocity`` (vx, vy, ω), ``ball_velocity`` and ``ball_spin`` are
    updated in place.

    Returns:
        the ball's momentum change (N·s) if it was kicked, else None.
    """
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    fx, fy = ball_xy[0] - robot_xy[0], ball_xy[1] - robot_xy[1]
    forward = c * fx + s * fy
    left = -s * fx + c * fy
    front = chassis.front_flat_m
    if not (front <= forward <= front + ball.radius_m + DRIBBLER_REACH_M
            and abs(left) <= DRIBBLER_HALF_WIDTH_M):
        return None
    vrx, vry, wr = float(robot_velocity[0]), float(robot_velocity[1]), float(robot_velocity[2])
    if kick_speed_mps > 0.0:
        before = ball_velocity.copy()
        vx, vy = vrx + kick_speed_mps * c, vry + kick_speed_mps * s
        speed = math.hypot(vx, vy)
        if speed > MAX_BALL_SPEED_MPS:  # the rules cap the ball's speed, not the kick's
            vx, vy = vx * MAX_BALL_SPEED_MPS / speed, vy * MAX_BALL_SPEED_MPS / speed
        ball_velocity[0], ball_velocity[1] = vx, vy
        ball_spin[:] = 0.0
        dp = ball.mass_kg * (ball_velocity - before)
        robot_velocity[0] -= dp[0] / chassis.mass_kg  # recoil: momentum is kept
        robot_velocity[1] -= dp[1] / chassis.mass_kg
        return float(np.hypot(dp[0], dp[1]))
    if dribbler_on:
        hold = front + ball.radius_m
        px, py = robot_xy[0] + hold * c, robot_xy[1] + hold * s
        pvx, pvy = vrx - wr * hold * s, vry + wr * hold * c
        wn = 2.0 * math.pi * DRIBBLER_NATURAL_HZ
        ax = wn * wn * (px - ball_xy[0]) + 2.0 * wn * (pvx - ball_velocity[0])
        ay = wn * wn * (py - ball_xy[1]) + 2.0 * wn * (pvy - ball_velocity[1])
        amax = DRIBBLER_MAX_FORCE_N / ball.mass_kg
        a = math.hypot(ax, ay)
        if a > amax:
            ax, ay = ax * amax / a, ay * amax / a
        ball_velocity[0] += ax * dt_s
        ball_velocity[1] += ay * dt_s
        ball_spin[:] = ball_velocity
        robot_velocity[0] -= ball.mass_kg * ax * dt_s / chassis.mass_kg
        robot_velocity[1] -= ball.mass_kg * ay * dt_s / chassis.mass_kg
    return None
