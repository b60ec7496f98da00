"""A camera hung over a :class:`~sim2d.world.World`: frames, truth, video files."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

from sim2d.camera.model import CameraParams
from sim2d.camera.render import BallView, FrameRenderer, RobotView
from sim2d.clock import Periodic, tick_time_s
from vision.io import TruthRow, write_truth_csv


class CameraRecorder:
    """Renders a frame every ``params.period_ticks`` ticks and hands it on.

    Attach it to a world before running; each frame goes to ``on_frame``
    (frame index, time, image) and, when ``out_dir`` is given, into
    ``video.avi`` (lossless FFV1, for measuring) and ``video.mp4`` (mp4v, for
    viewing). :meth:`close` finishes the files and writes ``truth.csv`` and
    ``calibration.yaml``.

    Args:
        world: the world to watch (a ``sim2d.World``).
        params: camera placement, lens and imperfections.
        out_dir: where to write files (None: nothing is written).
        on_frame: optional callback for every frame.
        seed: seeds the camera's imperfections.
        mp4: also write the viewing copy.
        renderer: reuse a renderer built for ``params`` and the world's field
            (building one takes ≈ 0.5 s); this recorder draws its own per-frame
            noise from ``seed``, so sharing a renderer keeps runs reproducible.

    ``enabled = False`` pauses the camera (no frames, no truth rows) while the
    world runs on, e.g. between the measurement windows of an experiment.
    ``frame_stride = n`` renders only every n-th frame slot while enabled (the
    others cost nothing); ``on_frame`` then receives the slot index (slots
    count only while enabled) and the frame's time. Videos want stride 1.
    """

    def __init__(self, world: object, params: CameraParams | None = None,
                 out_dir: str | Path | None = None,
                 on_frame: Callable[[int, float, np.ndarray], None] | None = None,
                 seed: int = 0, mp4: bool = True,
                 renderer: FrameRenderer | None = None) -> None:
        self.params = params if params is not None else CameraParams()
        self.calibration = self.params.calibration()
        self.world = world
        if renderer is None:
            renderer = FrameRenderer(self.calibration, world.field,  # type: ignore[attr-defined]
                                     imperfections=self.params.imperfections, seed=seed)
        elif renderer.calibration != self.calibration:
            raise ValueError("renderer: built for another camera than params")
        self.renderer = renderer
        self._frame_rng = np.random.default_rng([seed, 1])
        self.enabled = True
        self.frame_stride = 1
        self._slot = 0
        self._checked_geometry = False
        self.on_frame = on_frame
        self.truth: list[TruthRow] = []
        self.frames = 0
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self._writers: list[cv2.VideoWriter] = []
        if self.out_dir is not None:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            size = self.calibration.size
            specs = [("video.avi", "FFV1")] + ([("video.mp4", "mp4v")] if mp4 else [])
            for name, fourcc in specs:
                writer = cv2.VideoWriter(str(self.out_dir / name), cv2.VideoWriter_fourcc(*fourcc),
                                         self.params.fps, size)
                if not writer.isOpened():
                    for opened in self._writers:
                        opened.release()
                    raise OSError(f"{self.out_dir / name}: cannot open a {fourcc} video writer")
                self._writers.append(writer)
        # The camera declares its own rate on the world's clock.
        world.add_periodic(self.params.period_ticks, self.capture,  # type: ignore[attr-defined]
                           name="camera")

    def restart_slots(self) -> None:
        """Count frame slots from 0 again (the next enabled slot is rendered)."""
        self._slot = 0

    def capture(self, world: object) -> None:
        """Render the world as it is now (called by the world's clock)."""
        if not self.enabled:
            return
        stride = self.frame_stride
        if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
            raise ValueError(f"frame_stride: must be an integer >= 1, got {stride!r}")
        slot = self._slot
        self._slot += 1
        if not Periodic(stride).fires(slot):  # every stride-th slot, from slot 0
            return
        w = world
        t_s = tick_time_s(w.tick)  # type: ignore[attr-defined]
        robots = []
        for team, rid in w.robots():  # type: ignore[attr-defined]
            pose = w.robot_truth(team, rid)  # type: ignore[attr-defined]
            robots.append(RobotView(team, rid, pose.x_m, pose.y_m, pose.theta_rad))
            self.truth.append(TruthRow(self.frames, t_s, team, rid, pose.x_m, pose.y_m,
                                       pose.theta_rad))
        balls = []
        ball = w.ball_truth()  # type: ignore[attr-defined]
        if ball is not None:
            balls.append(BallView(ball.x_m, ball.y_m))
        if not self._checked_geometry:
            self._check_geometry(w)
        frame = self.renderer.render(robots, balls, rng=self._frame_rng)
        for writer in self._writers:
            writer.write(frame)
        if self.on_frame is not None:
            self.on_frame(slot, t_s, frame)
        self.frames += 1

    def _check_geometry(self, world: object) -> None:
        """The renderer draws one chassis shape at one marker height: every robot must
        match it, or the frames would silently show the wrong markers."""
        r = self.renderer
        for team, rid in world.robots():  # type: ignore[attr-defined]
            chassis = world.robot_spec(team, rid).chassis  # type: ignore[attr-defined]
            if (chassis.radius_m, chassis.front_flat_m) != (r.chassis.radius_m,
                                                              r.chassis.front_flat_m) or (
                    abs(chassis.height_m - r.robot_height_m) > 1e-9):
                raise ValueError(f"robot {team}/{rid}: its chassis (radius, flat front, height) "
                                 "differs from the camera renderer's; build a FrameRenderer "
                                 "with that chassis and height")
        self._checked_geometry = True

    def close(self) -> None:
        """Finish the videos; write truth.csv and calibration.yaml (when writing files)."""
        for writer in self._writers:
            writer.release()
        self._writers = []
        if self.out_dir is not None:
            write_truth_csv(self.out_dir / "truth.csv", self.truth)  # vision.io owns the format
            self.calibration.save(self.out_dir / "calibration.yaml")
