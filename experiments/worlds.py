"""Simulator-backed world models, and the simulated robot as the team AI is told about it.

A world model is what the team AI sees of a ``sim2d.World`` (the
:class:`WorldModel` protocol). Two ways in, one output, the
:class:`strategy.types.WorldState` the team AI and the referee get:

* :class:`FastWorldModel` — simulator truth plus SSL-Vision-like noise and
  latency, no images. Cheap enough for 6 v 6 matches at ≥ 10× real time.
* :class:`CameraWorldModel` — the full path a real team has: the rendered
  overhead camera (``sim2d.camera.FrameRenderer``), the detection pipeline
  (``vision.pipeline.VisionPipeline``) and the robot tracker
  (``vision.tracker.RobotTracker``).

Both are called once per camera frame (every 14 ticks, 60 Hz) with the world.

Noise and latency of the fast model (:class:`FastVisionConfig`), and where the
defaults come from:

* position σ per axis 2 mm, heading σ 0.8°: SSL-Vision finds dot centroids to
  a fraction of a pixel (≈ 5–8 mm per pixel on a field), so single-frame jitter
  is about 1 mm; calibration residue and field-edge parallax add a few mm of
  slowly varying error on real fields. grSim's optional Gaussian vision noise
  (``noise_deviation_x/y`` = 3 mm, ``noise_deviation_angle`` = 2°) is a
  deliberately pessimistic setting; this project's own rendered-camera path
  measured 0.26 mm and 0.13° RMS (``tests/vision/test_end_to_end.py`` asserts
  ≤ 2 mm, ≤ 0.5°), an idealised lower bound. 2 mm / 0.8° sit between them.
* ball σ 3 mm: the ball is small, orange-on-green with less contrast than the
  markers, and blurred when it moves fast.
* latency 2 frames (33 ms at 60 fps): exposure and read-out of one frame
  (≈ 17 ms), SSL-Vision's processing (a few ms), network and the team's
  tracker — SSL teams report end-to-end vision delays of 30–50 ms. The
  :class:`WorldState` delivered now is the one captured ``latency_frames``
  frames ago and carries that capture time in ``t_s``.

Velocities come from the team AI's own filter on observations, a
least-squares line through the last ``velocity_window`` noisy positions
(:class:`strategy.worldmodel.LineFitVelocity`): for N equally spaced frames
the slope's σ is ``σ_p / (T·√(N(N²−1)/12))``, 0.038 m/s for N = 5,
σ_p = 2 mm, T = 1/60 s; its lag is (N−1)/2 frames. A measurement that leaves
the fitted line by more than ``reset_gate_m`` (a kick, a collision) restarts
the fit from the last two points, so a kicked ball's speed is right after two
frames instead of N.

The team AI is configured with the simulated robot as a team configures its
own (:func:`robot_shape`: ``sim2d.ChassisParams`` and the dribbler of
``sim2d.actuators``) and the strategy period of the simulator's clock
(:func:`team_nav_config`).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from robot_ctrl import wrap
from sim2d import ChassisParams, World
from sim2d.actuators import DRIBBLER_HALF_WIDTH_M, DRIBBLER_REACH_M
from sim2d.camera import (
    BallView,
    CameraImperfections,
    CameraParams,
    FrameRenderer,
    RobotView,
)
from sim2d.clock import BASE_RATE_HZ, CAMERA_PERIOD_TICKS, STRATEGY_PERIOD_TICKS
from strategy.navigation import NavConfig
from strategy.types import BallObservation, RobotObservation, RobotShape, WorldState
from strategy.worldmodel import LineFitVelocity
from vision.field import Field
from vision.pipeline import VisionPipeline
from vision.tracker import RobotTracker
from vision.types import BallDetection, FrameDetections

FRAME_PERIOD_S = CAMERA_PERIOD_TICKS / BASE_RATE_HZ
"""Camera frame period, s (60 fps, 14 ticks of the 840 Hz clock)."""
STRATEGY_PERIOD_S = STRATEGY_PERIOD_TICKS / BASE_RATE_HZ
"""Strategy period, s (the team AI is asked every 14 ticks of the 840 Hz clock)."""


# ------------------------------------------------------------------ the team's robot


def robot_shape(chassis: ChassisParams | None = None) -> RobotShape:
    """The simulated robot's body for the team AI: radius and flat front of ``chassis``
    (default: the simulator's), dribbler reach and half width of ``sim2d.actuators``."""
    c = chassis if chassis is not None else ChassisParams()
    return RobotShape(radius_m=c.radius_m, front_flat_m=c.front_flat_m,
                      dribbler_reach_m=DRIBBLER_REACH_M,
                      dribbler_half_width_m=DRIBBLER_HALF_WIDTH_M)


def team_nav_config(latency_s: float, chassis: ChassisParams | None = None) -> NavConfig:
    """Motion-planner settings of a team playing in the simulator: the simulated robot
    (:func:`robot_shape`), the simulator's strategy period, and the world model's
    delivery delay ``latency_s`` (s) to advance what the robots see by."""
    return NavConfig(shape=robot_shape(chassis), frame_period_s=STRATEGY_PERIOD_S,
                     latency_s=latency_s)


# ------------------------------------------------------------------ world models


class WorldModel(Protocol):
    """Turns the simulated world (truth, or rendered frames through vision) into observations."""

    @property
    def latency_s(self) -> float:
        """Delay between capture and delivery, s."""
        ...

    def observe(self, world: World) -> WorldState:
        """The observation for the current frame of ``world``."""
        ...


@dataclass(frozen=True, slots=True)
class FastVisionConfig:
    """Noise and latency of :class:`FastWorldModel` (SI units; sources in the module docstring).

    Attributes:
        position_sigma_m: σ of each robot coordinate (x and y independently), m.
        heading_sigma_rad: σ of a robot heading, rad.
        ball_sigma_m: σ of each ball coordinate, m.
        latency_frames: whole camera frames between capture and delivery (≥ 0).
        velocity_window: frames in a robot's velocity line fit (≥ 2).
        ball_velocity_window: frames in the ball's velocity line fit (≥ 2);
            longer than the robots' since a rolling ball's velocity changes
            slowly (0.35 m/s²) and its direction decides interceptions: σ_v
            falls from 0.057 to 0.020 m/s going from 5 to 10 frames at 3 mm.
        reset_gate_m: a position further than this from the fitted line's
            prediction restarts the velocity fit, m.
    """

    position_sigma_m: float = 0.002
    heading_sigma_rad: float = math.radians(0.8)
    ball_sigma_m: float = 0.003
    latency_frames: int = 2
    velocity_window: int = 5
    ball_velocity_window: int = 10
    reset_gate_m: float = 0.03

    def __post_init__(self) -> None:
        for name in ("position_sigma_m", "heading_sigma_rad", "ball_sigma_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name}: must be finite and >= 0, got {value!r}")
        if isinstance(self.latency_frames, bool) or not isinstance(self.latency_frames, int) \
                or self.latency_frames < 0:
            raise ValueError(f"latency_frames: must be an integer >= 0, got "
                             f"{self.latency_frames!r}")
        for name in ("velocity_window", "ball_velocity_window"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 2:
                raise ValueError(f"{name}: must be an integer >= 2, got {value!r}")
        if not (math.isfinite(self.reset_gate_m) and self.reset_gate_m > 0.0):
            raise ValueError(f"reset_gate_m: must be > 0, got {self.reset_gate_m!r}")

    @property
    def latency_s(self) -> float:
        """Delivery delay, s (``latency_frames`` camera frames)."""
        return self.latency_frames * FRAME_PERIOD_S


class _DelayLine:
    """Hands out each finished observation ``latency`` calls after it was made."""

    __slots__ = ("_latency", "_queue")

    def __init__(self, latency_frames: int) -> None:
        self._latency = latency_frames
        self._queue: deque[WorldState] = deque()

    def push(self, state: WorldState) -> WorldState:
        """Store ``state``; return the one captured ``latency`` frames ago (the oldest
        one held while fewer have been captured)."""
        q = self._queue
        q.append(state)
        while len(q) > self._latency + 1:
            q.popleft()
        return q[0]


class FastWorldModel:
    """Simulator truth with vision-like noise, latency and fitted velocities.

    Args:
        field: the field (kept for users of the model; not needed to observe).
        rng: draws every noise sample (seed it: same seed, same observations).
        config: noise, latency and filter settings.

    :meth:`observe` must be called once per camera frame. Every robot and the
    ball are always seen (no occlusion model).
    """

    def __init__(self, field: Field, rng: np.random.Generator,
                 config: FastVisionConfig | None = None) -> None:
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng: must be a numpy.random.Generator, got {type(rng).__name__}")
        self.field = field
        self.rng = rng
        self.config = config if config is not None else FastVisionConfig()
        c = self.config
        self._delay = _DelayLine(c.latency_frames)
        self._robot_filters: dict[tuple[str, int], tuple[LineFitVelocity, LineFitVelocity]] = {}
        self._ball_filter = LineFitVelocity(c.ball_velocity_window, c.reset_gate_m)
        self._heading_gate = max(0.3, 8.0 * c.heading_sigma_rad)

    @property
    def latency_s(self) -> float:
        """Delay between capture and delivery, s."""
        return self.config.latency_s

    def _filters(self, key: tuple[str, int]) -> tuple[LineFitVelocity, LineFitVelocity]:
        f = self._robot_filters.get(key)
        if f is None:
            c = self.config
            f = (LineFitVelocity(c.velocity_window, c.reset_gate_m),
                 LineFitVelocity(c.velocity_window, self._heading_gate, angle=True))
            self._robot_filters[key] = f
        return f

    def capture(self, world: World) -> WorldState:
        """The noisy observation of the world as it is now (no delay); updates the filters."""
        c = self.config
        w = world
        t_s = w.time_s
        poses = w.robot_poses()
        n = len(poses)
        noise = self.rng.standard_normal(3 * n + 2).tolist()
        sp, sh, sb = c.position_sigma_m, c.heading_sigma_rad, c.ball_sigma_m
        robots = []
        for i, (team, rid, tx, ty, tth) in enumerate(poses):
            x = tx + sp * noise[3 * i]
            y = ty + sp * noise[3 * i + 1]
            th = wrap(tth + sh * noise[3 * i + 2])
            fp, fh = self._filters((team, rid))
            _, vx, vy = fp.update(t_s, x, y)
            _, om, _ = fh.update(t_s, th)
            robots.append(RobotObservation(team, rid, x, y, th, vx, vy, om))
        ball_truth = w.ball_truth()
        ball = None
        if ball_truth is not None:
            bx = ball_truth.x_m + sb * noise[3 * n]
            by = ball_truth.y_m + sb * noise[3 * n + 1]
            _, bvx, bvy = self._ball_filter.update(t_s, bx, by)
            ball = BallObservation(bx, by, bvx, bvy)
        return WorldState(t_s, tuple(robots), ball)

    def observe(self, world: World) -> WorldState:
        """The observation delivered now: captured ``latency_frames`` frames ago."""
        return self._delay.push(self.capture(world))


# ------------------------------------------------------------------ camera path


def division_b_camera(imperfect: bool = True) -> CameraParams:
    """``sim2d.camera.CameraParams`` of one overhead camera that sees a whole
    Division B field, walls included.

    1600 × 1200 pixels (a 2-megapixel machine-vision sensor, as used on SSL
    fields since 2014), 6.0 m above the centre, focal length 960 px: at the
    floor 6.25 mm per pixel (a 40 mm corner dot is ≈ 6.5 px across, as on
    the lab camera), and with mild barrel distortion (k1 = −0.08) the walls at
    x = ±4.8 m and y = ±3.3 m project inside the image with a margin of
    ≥ 30 px. Real Division B fields use four cameras at ≈ 4–5 m; one camera
    keeps the simulation cheap.
    """
    return CameraParams(width_px=1600, height_px=1200, focal_px=960.0,
                        camera_xyz_m=(0.0, 0.0, 6.0),
                        dist_coeffs=(-0.08, 0.01, 0.0002, -0.0001, 0.0),
                        principal_offset_px=(2.0, -1.5),
                        imperfections=(CameraImperfections() if imperfect
                                       else CameraImperfections.none()))


class CameraWorldModel:
    """Rendered camera frames → vision pipeline → tracker → :class:`WorldState`.

    Args:
        renderer: a ``sim2d.camera.FrameRenderer`` for the world's field.
        pipeline: a ``vision.pipeline.VisionPipeline`` on the renderer's calibration.
        tracker: a ``vision.tracker.RobotTracker`` (robot poses and velocities).
        rng: draws each frame's sensor noise (seed it).
        latency_frames: frames between capture and delivery (0: none).
        ball_gate_m: a ball detection further than this from the last ball is
            taken only when no detection is nearer, m.

    Robots come from the tracker's live tracks, the ball is the detection
    nearest the previous ball (the most confident one at first); its velocity
    comes from a line fit (:class:`LineFitVelocity`).
    """

    def __init__(self, renderer: FrameRenderer, pipeline: VisionPipeline, tracker: RobotTracker,
                 rng: np.random.Generator, latency_frames: int = 0,
                 ball_gate_m: float = 0.5) -> None:
        if latency_frames < 0:
            raise ValueError(f"latency_frames: must be >= 0, got {latency_frames!r}")
        self.renderer = renderer
        self.pipeline = pipeline
        self.tracker = tracker
        self.rng = rng
        self.latency_frames = int(latency_frames)
        self.ball_gate_m = float(ball_gate_m)
        self.frames = 0
        self.last_detections: FrameDetections | None = None
        self._delay = _DelayLine(self.latency_frames)
        self._ball_filter = LineFitVelocity(10, 0.05)
        self._ball_xy: tuple[float, float] | None = None

    @classmethod
    def for_field(cls, field: Field, rng: np.random.Generator,
                  camera: CameraParams | None = None, latency_frames: int = 0,
                  renderer_seed: int = 0, chassis: ChassisParams | None = None
                  ) -> CameraWorldModel:
        """Build renderer, pipeline and tracker for one camera over ``field``
        (default camera: :func:`division_b_camera`); the robots drawn with ``chassis``
        (default :class:`sim2d.ChassisParams`), their markers at its height."""
        params = camera if camera is not None else division_b_camera()
        body = chassis if chassis is not None else ChassisParams()
        calib = params.calibration()
        renderer = FrameRenderer(calib, field, robot_height_m=body.height_m, chassis=body,
                                 imperfections=params.imperfections, seed=renderer_seed)
        pipeline = VisionPipeline(calib, robot_height_m=body.height_m)
        tracker = RobotTracker(frame_period_s=FRAME_PERIOD_S)
        return cls(renderer, pipeline, tracker, rng, latency_frames)

    @property
    def latency_s(self) -> float:
        """Delay between capture and delivery, s (``latency_frames`` camera frames)."""
        return self.latency_frames * FRAME_PERIOD_S

    def _pick_ball(self, balls: Sequence[BallDetection]) -> tuple[float, float] | None:
        located = [(b.x_m, b.y_m) for b in balls if b.x_m is not None and b.y_m is not None]
        if not located:
            return None
        if self._ball_xy is None:
            return located[0]  # the pipeline lists the largest (most ball-like) first
        px, py = self._ball_xy
        return min(located, key=lambda p: math.hypot(p[0] - px, p[1] - py))

    def capture(self, world: World) -> WorldState:
        """Render the world now, detect, track; the undelayed observation."""
        w = world
        t_s = w.time_s
        views = []
        for team, rid in w.robots():
            pose = w.robot_truth(team, rid)
            views.append(RobotView(team, rid, pose.x_m, pose.y_m, pose.theta_rad))
        bt = w.ball_truth()
        balls = [BallView(bt.x_m, bt.y_m)] if bt is not None else []
        frame = self.renderer.render(views, balls, rng=self.rng)
        det = self.pipeline.process(frame, self.frames, t_s)
        self.last_detections = det
        self.frames += 1
        tracks = self.tracker.update(det)
        robots = tuple(RobotObservation(r.team, r.robot_id, r.x_m, r.y_m, r.theta_rad,
                                        r.vx_mps, r.vy_mps, r.omega_rad_s) for r in tracks)
        ball = None
        xy = self._pick_ball(det.balls)
        if xy is not None:
            self._ball_xy = xy
            _, vx, vy = self._ball_filter.update(t_s, xy[0], xy[1])
            ball = BallObservation(xy[0], xy[1], vx, vy)
        return WorldState(t_s, robots, ball)

    def observe(self, world: World) -> WorldState:
        """The observation delivered now (captured ``latency_frames`` frames ago)."""
        return self._delay.push(self.capture(world))


__all__ = [
    "FRAME_PERIOD_S",
    "STRATEGY_PERIOD_S",
    "CameraWorldModel",
    "FastVisionConfig",
    "FastWorldModel",
    "WorldModel",
    "division_b_camera",
    "robot_shape",
    "team_nav_config",
]
