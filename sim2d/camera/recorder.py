"""A camera hung over a :class:`~sim2d.world.World`: frames, truth, video files."""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from sim2d.camera.model import CameraParams
from sim2d.camera.render import BallView, FrameRenderer, RobotView
from sim2d.clock import BASE_RATE_HZ

TRUTH_HEADER: tuple[str, ...] = ("frame", "t_s", "team", "robot_id", "x_m", "y_m", "theta_rad")


@dataclass(frozen=True, slots=True)
class TruthRow:
    """The true pose of one robot at one frame (world frame, marker plane centre)."""

    frame: int
    t_s: float
    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float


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
            (building one takes ≈ 0.5 s); its per-frame noise is reseeded with
            ``seed``.

    ``enabled = False`` pauses the camera (no frames, no truth rows) while the
    world runs on, e.g. between the measurement windows of an experiment.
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
        else:
            renderer.reseed_frames(seed)
        self.renderer = renderer
        self.enabled = True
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
                    raise OSError(f"{self.out_dir / name}: cannot open a {fourcc} video writer")
                self._writers.append(writer)
        world.add_periodic(self.params.period_ticks, self.capture)  # type: ignore[attr-defined]

    def capture(self, world: object) -> None:
        """Render the world as it is now (called by the world's clock)."""
        if not self.enabled:
            return
        w = world
        t_s = w.tick / BASE_RATE_HZ  # type: ignore[attr-defined]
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
        frame = self.renderer.render(robots, balls)
        for writer in self._writers:
            writer.write(frame)
        if self.on_frame is not None:
            self.on_frame(self.frames, t_s, frame)
        self.frames += 1

    def close(self) -> None:
        """Finish the videos; write truth.csv and calibration.yaml (when writing files)."""
        for writer in self._writers:
            writer.release()
        self._writers = []
        if self.out_dir is not None:
            write_truth_csv(self.out_dir / "truth.csv", self.truth)
            self.calibration.save(self.out_dir / "calibration.yaml")


def write_truth_csv(path: str | Path, rows: list[TruthRow]) -> None:
    """``frame,t_s,team,robot_id,x_m,y_m,theta_rad``, one row per robot per frame."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(TRUTH_HEADER)
        for r in rows:
            out.writerow((r.frame, f"{r.t_s:.6f}", r.team, r.robot_id, f"{r.x_m:.6f}",
                          f"{r.y_m:.6f}", f"{math.remainder(r.theta_rad, 2 * math.pi):.6f}"))
