"""What every role shares: the team's view of one frame (:class:`TeamContext`), the
:class:`Role` interface, and the small position rules all roles keep.

* **Kickoff restriction** (:func:`kickoff_restricted`): at a kickoff a target is
  kept in the own half (``s·x ≤ −0.12`` m) and outside the centre circle of
  radius ``center_keepout_m``, pushed radially onto it.
* **Facing** (:func:`face_ball`): a robot that is not playing the ball looks
  at it.
* **Slow ball** (:func:`slow_ball_clearance`): robots that are not to play a
  slow ball (< 1 m/s) go around it, 0.15 m off its centre.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from strategy.navigation import MotionLimits, Navigator
from strategy.types import (
    BallObservation,
    RobotAction,
    RobotObservation,
    RobotShape,
    WorldState,
)
from vision.field import Field


@dataclass(frozen=True, slots=True)
class TeamContext:
    """Everything a role needs to decide, for one team at one frame.

    Attributes:
        team: "blue" or "yellow".
        field: the field.
        state: the observation.
        friends: own robots seen; opponents: the other team's.
        keeper_id: the goalkeeper's robot id.
        limits: motion limits in force (STOP: 1.2 m/s).
        keepout: (cx, cy, r) circle around the ball own robots stay out of, or None.
        may_touch_ball: False while the opponents restart or the game is stopped.
        own_half_only: keep to the own half (kickoffs), with ``center_keepout_m``.
        center_keepout_m: radius around the centre spot to stay out of, m (0: none).
        speed_capped: ``limits`` are a speed rule (STOP) that binds the keeper too.
        shape: the team's robot (radius, dribbler zone).
    """

    team: str
    field: Field
    state: WorldState
    friends: tuple[RobotObservation, ...]
    opponents: tuple[RobotObservation, ...]
    keeper_id: int
    limits: MotionLimits
    keepout: tuple[float, float, float] | None = None
    may_touch_ball: bool = True
    own_half_only: bool = False
    center_keepout_m: float = 0.0
    speed_capped: bool = False
    shape: RobotShape = dataclasses.field(default_factory=RobotShape)

    @property
    def ball(self) -> BallObservation | None:
        """The ball, or None."""
        return self.state.ball

    @property
    def sign(self) -> float:
        """+1 when attacking +x (blue), −1 otherwise."""
        return 1.0 if self.team == "blue" else -1.0


class Role:
    """A robot's job. ``spot(ctx)`` is where it wants to be (for assignment);
    ``step(ctx, me)`` is the action."""

    name = "role"

    def __init__(self, nav: Navigator, index: int = 0) -> None:
        self.nav = nav
        self.index = index

    def spot(self, ctx: TeamContext) -> tuple[float, float]:
        """Where the role wants its robot (m)."""
        raise NotImplementedError

    def step(self, ctx: TeamContext, me: RobotObservation) -> RobotAction:
        """This frame's action."""
        raise NotImplementedError

    def _goto(self, ctx: TeamContext, me: RobotObservation, x: float, y: float,
              heading: float, limits: MotionLimits | None = None,
              avoid_ball_m: float = 0.0) -> RobotAction:
        x, y = kickoff_restricted(ctx, x, y)
        cmd = self.nav.drive(ctx.state, me, x, y, heading, limits or ctx.limits,
                             avoid_ball_m=avoid_ball_m, keepout=ctx.keepout)
        return RobotAction(cmd)


def kickoff_restricted(ctx: TeamContext, x: float, y: float) -> tuple[float, float]:
    """(x, y) under the kickoff restrictions when ``ctx.own_half_only``: own half and
    outside the centre circle (module docstring), m."""
    if ctx.own_half_only:
        s = ctx.sign
        if s * x > -0.12:
            x = -s * 0.12
        r = ctx.center_keepout_m
        d = math.hypot(x, y)
        if r > 0.0 and d < r:
            if d < 1e-6:
                x, y, d = -s, 0.0, 1.0
            x, y = x * r / d, y * r / d
    return x, y


def slow_ball_clearance(ctx: TeamContext) -> float:
    """Ball obstacle radius, m, for robots that are not to play the ball: 0.15 m around
    a slow ball (< 1 m/s: one a teammate is about to play, or the keeper's), so they
    go around it, not through it; 0 for a rolling ball (they block it)."""
    b = ctx.ball
    if b is None or math.hypot(b.vx_mps, b.vy_mps) >= 1.0:
        return 0.0
    return 0.15


def face_ball(ctx: TeamContext, x: float, y: float) -> float:
    """Heading, rad, from (x, y) to the ball (towards the opponent goal without one)."""
    b = ctx.ball
    if b is None:
        return 0.0 if ctx.sign > 0 else math.pi
    return math.atan2(b.y_m - y, b.x_m - x)


__all__ = ["Role", "TeamContext", "face_ball", "kickoff_restricted", "slow_ball_clearance"]
