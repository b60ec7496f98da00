"""A trial rig: a simulated world watched by the overhead camera, measured by vision.

The experiments measure the robots the way the paper did — through the
camera — and read simulator truth beside it. Vision sees only the rendered
frames and the camera's calibration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robot_ctrl import wrap
from sim2d import ChassisParams, Field, World
from sim2d.camera import CameraParams, CameraRecorder, FrameRenderer
from sim2d.camera.render import BallView, RobotView
from vision.color_autocal import auto_calibrate
from vision.colors import ColorProfile
from vision.pipeline import VisionPipeline


@dataclass(frozen=True)
class CameraAssets:
    """What every trial watched by one lab camera shares, built once per run: the
    renderer (per-pixel rays, the rendered background, the sensor-noise bank) and the
    colour thresholds calibrated on its frames.

    A worker that receives them (:func:`adopt_camera_assets`, e.g. from Ray's object
    store) uses them instead of building its own; they are the same objects a build in
    the worker would give, so the trials' results do not change.

    Attributes:
        camera: camera placement and lens.
        field: the floor it watches.
        chassis: the robots' chassis it draws (None: :class:`sim2d.ChassisParams`).
        renderer: the frame renderer (building one takes ≈ 0.5 s).
        profile: the colour thresholds (:func:`lab_color_profile`).
    """

    camera: CameraParams
    field: Field
    chassis: ChassisParams | None
    renderer: FrameRenderer
    profile: ColorProfile

    @property
    def key(self) -> tuple[CameraParams, Field, ChassisParams | None]:
        """What the assets were built for."""
        return self.camera, self.field, self.chassis


_ASSETS: dict[tuple[CameraParams, Field, ChassisParams | None], CameraAssets] = {}
_MAX_ASSETS = 4  # ≈ 60 MB each at 780 × 580 px
_builds = 0


def assets_built() -> int:
    """How many times this process has built camera assets (not received them)."""
    return _builds


def _keep(assets: CameraAssets) -> None:
    _ASSETS.pop(assets.key, None)
    while len(_ASSETS) >= _MAX_ASSETS:
        del _ASSETS[next(iter(_ASSETS))]  # the oldest
    _ASSETS[assets.key] = assets


def adopt_camera_assets(assets: CameraAssets) -> None:
    """Use ``assets`` in this process for their camera, field and chassis."""
    if _ASSETS.get(assets.key) is not assets:
        _keep(assets)


def camera_assets(params: CameraParams, field: Field,
                  chassis: ChassisParams | None = None) -> CameraAssets:
    """The renderer and colour thresholds of this camera, field and chassis: received or
    built earlier in this process, else built now (the last four are kept)."""
    global _builds
    found = _ASSETS.get((params, field, chassis))
    if found is None:
        renderer = _build_renderer(params, field, chassis)
        found = CameraAssets(params, field, chassis, renderer, _calibrate(renderer, field))
        _builds += 1
        _keep(found)
    return found


def assets_probe(assets: CameraAssets, lookups: int) -> int:
    """A task that checks the sharing of camera assets: receive ``assets``, look them up
    ``lookups`` times as trials do, and return :func:`assets_built` (0 in a worker that
    never built its own)."""
    adopt_camera_assets(assets)
    for _ in range(lookups):
        camera_assets(*assets.key)
    return assets_built()


def _build_renderer(params: CameraParams, field: Field,
                    chassis: ChassisParams | None) -> FrameRenderer:
    body = chassis if chassis is not None else ChassisParams()
    return FrameRenderer(params.calibration(), field, robot_height_m=body.height_m,
                         chassis=body, imperfections=params.imperfections, seed=12345)


def _calibrate(renderer: FrameRenderer, field: Field) -> ColorProfile:
    hx = 0.6 * field.half_length_m
    hy = 0.5 * field.half_width_m
    robots = [RobotView(team, rid, -hx + (2 * hx) * (rid + 4 * (team == "yellow")) / 7,
                        hy if team == "blue" else -hy, 0.4 * rid)
              for team in ("blue", "yellow") for rid in range(4)]
    frame = renderer.render(robots, [BallView(0.0, 0.0)], rng=np.random.default_rng(7))
    return auto_calibrate(frame)


def shared_renderer(params: CameraParams, field: Field,
                    chassis: ChassisParams | None = None) -> FrameRenderer:
    """One renderer per camera, field and chassis per process (building one takes
    ≈ 0.5 s); markers at the chassis' height (default chassis: 0.14 m)."""
    return camera_assets(params, field, chassis).renderer


def lab_color_profile(params: CameraParams, field: Field,
                      chassis: ChassisParams | None = None) -> ColorProfile:
    """The colour thresholds of this camera, calibrated once per lab session the way
    a team does at set-up: :func:`vision.color_autocal.auto_calibrate` on one frame with
    both teams' patterns (IDs 0–3 each) and a ball spread over the floor.

    Every trial then reuses them (building and calibrating per trial costs
    ≈ 0.25 s); the camera's imperfections are the same for all trials.
    """
    return camera_assets(params, field, chassis).profile


@dataclass(frozen=True)
class PoseMeasurement:
    """A robot's pose averaged over a window of frames, from vision and from truth.

    Without vision only the truth fields are set (the rest NaN, detected 0).

    Attributes:
        frames: frames in the window.
        detected: frames in which vision found the robot (decoded, with heading).
        x_m, y_m, theta_rad: vision's mean (circular mean for the heading);
            NaN when never detected.
        truth_x_m, truth_y_m, truth_theta_rad: truth's mean over the same frames.
        position_rms_m, heading_rms_rad: vision − truth per frame, RMS.
    """

    frames: int
    detected: int
    x_m: float
    y_m: float
    theta_rad: float
    truth_x_m: float
    truth_y_m: float
    truth_theta_rad: float
    position_rms_m: float
    heading_rms_rad: float


@dataclass(frozen=True)
class PoseSeries:
    """A robot's pose at every camera frame of a window.

    Attributes:
        t_s: frame times, s.
        truth: (x_m, y_m, theta_rad) per frame.
        vision: (x_m, y_m, theta_rad) per frame, NaN where vision did not find
            the robot (all NaN without vision).
    """

    t_s: tuple[float, ...]
    truth: tuple[tuple[float, float, float], ...]
    vision: tuple[tuple[float, float, float], ...]


def _circular_mean(angles: list[float]) -> float:
    return math.atan2(sum(math.sin(a) for a in angles), sum(math.cos(a) for a in angles))


class VisionRig:
    """Camera + vision over a world; measure a robot during chosen windows.

    Args:
        world: the world to watch (robots added, not yet stepped).
        camera: camera placement and lens (default: the lab camera).
        seed: per-trial camera noise.
        robot_height_m: the marker plane height vision assumes.
        vision: False samples only the truth at the camera's frame times (no
            rendering), so truth-only runs average the same windows.
        chassis: the robots' chassis the camera draws (default
            :class:`sim2d.ChassisParams`; its height is the marker plane's).

    ``frame_stride`` (default 1) processes only every n-th camera frame.
    """

    def __init__(self, world: World, camera: CameraParams | None = None, seed: int = 0,
                 robot_height_m: float = 0.14, vision: bool = True,
                 chassis: ChassisParams | None = None) -> None:
        self.world = world
        params = camera if camera is not None else CameraParams()
        self.vision = vision
        self._frame_stride = 1
        self._active = False
        if vision:
            self.recorder: CameraRecorder | None = CameraRecorder(
                world, params, on_frame=self._on_frame, seed=seed,
                renderer=shared_renderer(params, world.field, chassis))
            self.recorder.enabled = False
            self.pipeline: VisionPipeline | None = VisionPipeline(
                self.recorder.calibration,
                profile=lab_color_profile(params, world.field, chassis),
                robot_height_m=robot_height_m)
        else:
            self.recorder = None
            self.pipeline = None
            world.add_periodic(params.period_ticks, self._sample_truth)
        self._slot = 0
        self._target: tuple[str, int] | None = None
        self._seen: list[tuple[float, float, float]] = []
        self._truth: list[tuple[float, float, float]] = []
        self._pairs: list[tuple[float, float]] = []
        self._times: list[float] = []
        self._series: list[tuple[float, float, float]] = []

    @property
    def frame_stride(self) -> int:
        """Process (and render) only every n-th camera frame."""
        return self._frame_stride

    @frame_stride.setter
    def frame_stride(self, n: int) -> None:
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ValueError(f"frame_stride: must be an integer >= 1, got {n!r}")
        self._frame_stride = n
        if self.recorder is not None:
            self.recorder.frame_stride = n
            self.recorder.restart_slots()
        self._slot = 0

    def _sample_truth(self, world: World) -> None:
        if self._active and self._target is not None:
            slot = self._slot
            self._slot += 1
            if slot % self._frame_stride:
                return
            truth = world.robot_truth(*self._target)
            self._truth.append((truth.x_m, truth.y_m, truth.theta_rad))
            self._times.append(world.time_s)
            nan = float("nan")
            self._series.append((nan, nan, nan))

    def _on_frame(self, index: int, t_s: float, frame: np.ndarray) -> None:
        if self._target is None or self.pipeline is None:
            return
        team, rid = self._target
        truth = self.world.robot_truth(team, rid)
        self._truth.append((truth.x_m, truth.y_m, truth.theta_rad))
        self._times.append(t_s)
        found = [d for d in self.pipeline.process(frame, index, t_s).robots
                 if d.team == team and d.robot_id == rid and d.theta_rad is not None]
        nan = float("nan")
        self._series.append((found[0].x_m, found[0].y_m, found[0].theta_rad)
                            if len(found) == 1 else (nan, nan, nan))
        if len(found) == 1:
            d = found[0]
            self._seen.append((d.x_m, d.y_m, d.theta_rad))
            self._pairs.append((math.hypot(d.x_m - truth.x_m, d.y_m - truth.y_m),
                                wrap(d.theta_rad - truth.theta_rad)))

    def measure(self, team: str, robot_id: int, seconds: float) -> PoseMeasurement:
        """Run the world for ``seconds`` with the camera on and average the robot's pose."""
        self._run_window(team, robot_id, seconds)
        return self._summary()

    def track(self, team: str, robot_id: int, seconds: float) -> PoseSeries:
        """Run the world for ``seconds`` with the camera on; the pose at every frame."""
        self._run_window(team, robot_id, seconds)
        return PoseSeries(tuple(self._times), tuple(self._truth), tuple(self._series))

    def _run_window(self, team: str, robot_id: int, seconds: float) -> None:
        self._target = (team, robot_id)
        self._seen, self._truth, self._pairs = [], [], []
        self._times, self._series = [], []
        self._active = True
        if self.recorder is not None:
            self.recorder.enabled = True
        try:
            self.world.run_for(seconds)
        finally:
            if self.recorder is not None:
                self.recorder.enabled = False
            self._active = False
            self._target = None

    def _summary(self) -> PoseMeasurement:
        nan = float("nan")
        truth = np.array(self._truth) if self._truth else np.full((1, 3), nan)
        seen = self._seen
        pairs = np.array(self._pairs) if self._pairs else np.full((1, 2), nan)
        return PoseMeasurement(
            frames=len(self._truth), detected=len(seen),
            x_m=float(np.mean([s[0] for s in seen])) if seen else nan,
            y_m=float(np.mean([s[1] for s in seen])) if seen else nan,
            theta_rad=_circular_mean([s[2] for s in seen]) if seen else nan,
            truth_x_m=float(np.mean(truth[:, 0])), truth_y_m=float(np.mean(truth[:, 1])),
            truth_theta_rad=_circular_mean(list(truth[:, 2])),
            position_rms_m=float(np.sqrt(np.mean(pairs[:, 0] ** 2))),
            heading_rms_rad=float(np.sqrt(np.mean(pairs[:, 1] ** 2))))
