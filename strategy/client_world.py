"""The team client's world model: merged detections → :class:`~strategy.types.WorldState`.

The same filters as the in-process matches' world models (``experiments.worlds``), on
what arrives over the network: each robot's velocity and yaw rate from
:class:`strategy.worldmodel.LineFitVelocity` over its last 5 positions and headings (gate
0.03 m; heading gate 0.3 rad, as the fast world model's), the ball's from a 10-sample line
fit with a 0.05 m gate, the ball taken as the merged ball nearest the last one (the most
confident at first), as the camera world model does.

A robot not seen in a merged frame keeps its last observation for ``robot_timeout_s``
(0.5 s, the vision tracker's timeout) and is then dropped; the ball likewise for
``ball_timeout_s``. Times in the :class:`WorldState` are seconds since the first frame's
capture (the vision host's clock), so they stay small.

Sides: the team AI plays with blue defending −x (:mod:`strategy.types`). When the
referee says the blue team is on the positive half, the client hands the team AI the
field turned by 180° about its centre (:func:`turned_state`: x, y, vx, vy negated,
headings + π) and turns its answers back (:func:`turned_action`: the world heading
target + π, the kick target negated; robot-frame velocities are unchanged by the turn).
A half-turn keeps left and right, so nothing else changes.
"""

from __future__ import annotations

import math
from dataclasses import replace

from robot_ctrl import MotionCommand, wrap
from strategy.client_merge import MergedFrame
from strategy.types import BallObservation, RobotAction, RobotObservation, WorldState
from strategy.worldmodel import LineFitVelocity


class _RobotTrack:
    __slots__ = ("heading", "last", "position", "t_seen_s")

    def __init__(self, window: int, gate_m: float, heading_gate_rad: float) -> None:
        self.position = LineFitVelocity(window, gate_m)
        self.heading = LineFitVelocity(window, heading_gate_rad, angle=True)
        self.last: RobotObservation | None = None
        self.t_seen_s = -math.inf


class NetworkWorldModel:
    """Merged camera frames → :class:`WorldState` (module docstring).

    Args:
        velocity_window, reset_gate_m, heading_gate_rad: a robot's line fits.
        ball_window, ball_gate_m: the ball's line fit.
        robot_timeout_s, ball_timeout_s: how long an unseen robot or ball is kept, s.
    """

    def __init__(self, velocity_window: int = 5, reset_gate_m: float = 0.03,
                 heading_gate_rad: float = 0.3, ball_window: int = 10,
                 ball_gate_m: float = 0.05, robot_timeout_s: float = 0.5,
                 ball_timeout_s: float = 0.5) -> None:
        self.velocity_window = velocity_window
        self.reset_gate_m = reset_gate_m
        self.heading_gate_rad = heading_gate_rad
        self.robot_timeout_s = robot_timeout_s
        self.ball_timeout_s = ball_timeout_s
        self._ball_filter = LineFitVelocity(ball_window, ball_gate_m)
        self._ball: BallObservation | None = None
        self._ball_seen_s = -math.inf
        self._tracks: dict[tuple[str, int], _RobotTrack] = {}
        self.t0_s: float | None = None
        """Capture time (unix, s) of the first frame: WorldState times count from it."""

    def update(self, frame: MergedFrame) -> WorldState:
        """The world after one merged frame."""
        if self.t0_s is None:
            self.t0_s = frame.t_capture_s
        t_now = frame.t_capture_s - self.t0_s
        for merged in frame.robots:
            s = merged.sighting
            key = (s.team, s.robot_id)
            track = self._tracks.get(key)
            if track is None:
                track = self._tracks[key] = _RobotTrack(self.velocity_window,
                                                        self.reset_gate_m,
                                                        self.heading_gate_rad)
            t = merged.t_capture_s - self.t0_s
            if t <= track.t_seen_s:
                continue  # this sighting was used already (a camera's frame merged again)
            track.t_seen_s = t
            _, vx, vy = track.position.update(t, s.x_m, s.y_m)
            last = track.last
            if s.theta_rad is not None:
                _, omega, _ = track.heading.update(t, s.theta_rad)
                theta = s.theta_rad
            else:
                theta = last.theta_rad if last is not None else 0.0
                omega = last.omega_rad_s if last is not None else 0.0
            track.last = RobotObservation(s.team, s.robot_id, s.x_m, s.y_m, wrap(theta),
                                          vx, vy, omega)
        robots = []
        for key in sorted(self._tracks):
            track = self._tracks[key]
            if t_now - track.t_seen_s > self.robot_timeout_s:
                del self._tracks[key]
                continue
            if track.last is not None:
                robots.append(track.last)
        return WorldState(t_now, tuple(robots), self._update_ball(frame, t_now))

    def _update_ball(self, frame: MergedFrame, t_now: float) -> BallObservation | None:
        balls = frame.balls
        if balls:
            if self._ball is None:
                pick = balls[0]
            else:
                bx, by = self._ball.x_m, self._ball.y_m
                pick = min(balls, key=lambda b: math.hypot(b.x_m - bx, b.y_m - by))
            if t_now > self._ball_seen_s:
                _, vx, vy = self._ball_filter.update(t_now, pick.x_m, pick.y_m)
                self._ball = BallObservation(pick.x_m, pick.y_m, vx, vy)
                self._ball_seen_s = t_now
        elif self._ball is not None and t_now - self._ball_seen_s > self.ball_timeout_s:
            self._ball = None
            self._ball_filter.reset()
        return self._ball


# ---------------------------------------------------------------- the half-turn


def turned_state(state: WorldState) -> WorldState:
    """``state`` turned by 180° about the field centre (module docstring)."""
    robots = tuple(RobotObservation(r.team, r.robot_id, -r.x_m, -r.y_m,
                                    wrap(r.theta_rad + math.pi), -r.vx_mps, -r.vy_mps,
                                    r.omega_rad_s) for r in state.robots)
    b = state.ball
    ball = None if b is None else BallObservation(-b.x_m, -b.y_m, -b.vx_mps, -b.vy_mps)
    return WorldState(state.t_s, robots, ball)


def turned_action(action: RobotAction) -> RobotAction:
    """A team AI's action in the turned field, back in the real one (module docstring)."""
    c = action.command
    heading = c.heading_rad + math.pi
    command = MotionCommand(c.vx_mps, c.vy_mps,
                            heading if c.heading_unwrapped else wrap(heading),
                            c.heading_unwrapped)
    target = action.kick_target_xy
    return replace(action, command=command,
                   kick_target_xy=None if target is None else (-target[0], -target[1]))


__all__ = ["NetworkWorldModel", "turned_action", "turned_state"]
