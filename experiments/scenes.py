"""Scripted scenes for `smallsize sim render`: a world, a camera, a script of commands."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from experiments.outputs import OutputSet
from experiments.scene_catalog import SCENE_CATALOG
from robot_ctrl import MotionCommand
from sim2d import Field, World
from sim2d.camera import CameraParams, CameraRecorder


@dataclass(frozen=True)
class Scene:
    """A named scripted scene.

    Attributes:
        name: what the CLI calls it.
        description: one line for ``--help``.
        seconds: default length, s.
        build: sets up a world (robots, ball, commands) for a seed; may
            register periodic scripts on it.
    """

    name: str
    description: str
    seconds: float
    build: Callable[[int], World]


def _demo(seed: int) -> World:
    w = World(Field.lab(), seed=seed)
    w.add_robot("blue", 0, -1.5, -0.6, 0.0)
    w.add_robot("blue", 3, -0.5, 0.8, math.pi / 2)
    w.add_robot("yellow", 1, 1.0, -0.5, math.pi)
    w.add_robot("yellow", 7, 1.6, 0.9, -math.pi / 2)
    w.add_ball(0.0, 0.0, 0.8, 0.4)
    w.command("blue", 0, MotionCommand(0.0, 0.4, 0.0))
    w.command("blue", 3, MotionCommand(0.3, 0.0, math.pi / 2 + 2 * math.pi))
    w.command("yellow", 1, MotionCommand(0.2, 0.3, -math.pi / 2))
    w.command("yellow", 7, MotionCommand(0.0, 0.0, math.pi / 2))
    return w


def _corners(seed: int) -> World:
    """Robots near every corner and edge of the lab floor, turning slowly."""
    w = World(Field.lab(), seed=seed)
    spots = [(-2.3, -1.3), (2.3, -1.3), (-2.3, 1.3), (2.3, 1.3), (0.0, 1.3), (0.0, -1.3),
             (-2.3, 0.0), (2.3, 0.0), (0.0, 0.0)]
    for k, (x, y) in enumerate(spots):
        team = "blue" if k % 2 == 0 else "yellow"
        w.add_robot(team, k, x, y, 0.7 * k)
        w.command(team, k, MotionCommand(0.0, 0.0, 0.7 * k + 2 * math.pi))
    return w


def _sixteen(seed: int) -> World:
    """All sixteen IDs of the blue team in a grid, each turning."""
    w = World(Field.lab(), seed=seed)
    for k in range(16):
        x, y = -1.95 + 1.3 * (k % 4), -1.05 + 0.7 * (k // 4)
        w.add_robot("blue", k, x, y, 0.4 * k)
        w.command("blue", k, MotionCommand(0.0, 0.0, 0.4 * k + 2 * math.pi))
    return w


def _rotation(seed: int) -> World:
    w = World(Field.lab(), seed=seed)
    w.add_robot("blue", 0, 0.0, 0.0, 0.0, mode="fusion")
    w.command("blue", 0, MotionCommand(0.0, 0.0, 2 * math.pi))
    return w


def _straight(seed: int) -> World:
    w = World(Field.lab(), seed=seed)
    w.add_robot("blue", 0, -2.0, 0.0, 0.0, mode="fusion")
    w.command("blue", 0, MotionCommand(0.0, 0.05, 0.0))
    return w


def _empty(seed: int) -> World:
    return World(Field.lab(), seed=seed)


TURNS_START_RAD = 2.5
"""Start heading of the ``turns`` scene's robot, rad (its first turn crosses ±180°)."""
TURNS_TIMES_S = (1.0, 3.3, 5.6, 7.9)
"""When the ``turns`` scene commands each further 90° counter-clockwise turn, s."""
TURNS_STEP_DEG = 90.0
"""Each turn of the ``turns`` scene, degrees (cumulative 90, 180, 270, 360 from the start)."""


def _turns(seed: int) -> World:
    """Blue 3 (encoder-only, so its turns come out a few percent short or long, as in
    Table 1) stands 1 s, then turns 90° counter-clockwise at each of ``TURNS_TIMES_S``
    (cumulative 90/180/270/360° from its start heading) and stands ≥ 1 s after each turn
    has settled. Distractors: yellow 3 (same ID, other team) spinning once, blue 5
    driving past slowly."""
    w = World(Field.lab(), seed=seed)
    w.add_robot("blue", 3, 0.4, 0.3, TURNS_START_RAD, mode="encoder")
    w.add_robot("yellow", 3, -1.2, -0.6, 0.0)
    w.add_robot("blue", 5, -1.8, 0.9, 0.0)
    w.command("yellow", 3, MotionCommand(0.0, 0.0, 2 * math.pi))
    w.command("blue", 5, MotionCommand(0.0, 0.15, 0.0))
    turn_ticks = [round(t * 840) for t in TURNS_TIMES_S]
    step = math.radians(TURNS_STEP_DEG)

    def script(world: World) -> None:
        turns = sum(1 for tick in turn_ticks if world.tick >= tick)
        # The controller's unwrapped heading starts at the start heading (rotation.py).
        world.command("blue", 3, MotionCommand(0.0, 0.0, TURNS_START_RAD + turns * step,
                                               heading_unwrapped=True))

    w.add_periodic(14, script)
    return w


def _drift(seed: int) -> World:
    """Blue 0, encoder-only, drives forward at 0.4 m/s holding heading 0 from (−2, −0.4):
    a short, fast Experiment 2 whose heading and path drift by degrees and millimetres."""
    w = World(Field.lab(), seed=seed)
    w.add_robot("blue", 0, -2.0, -0.4, 0.0, mode="encoder")
    w.command("blue", 0, MotionCommand(0.0, 0.4, 0.0))
    return w


_BUILDERS: dict[str, Callable[[int], World]] = {
    "demo": _demo, "corners": _corners, "sixteen": _sixteen, "rotation": _rotation,
    "straight": _straight, "empty": _empty, "turns": _turns, "drift": _drift,
}
if _BUILDERS.keys() != SCENE_CATALOG.keys():
    raise ImportError("experiments.scenes: the builders and experiments.scene_catalog "
                      f"disagree: {sorted(_BUILDERS.keys() ^ SCENE_CATALOG.keys())}")

SCENES: dict[str, Scene] = {
    name: Scene(name, description, seconds, _BUILDERS[name])
    for name, (description, seconds) in SCENE_CATALOG.items()
}


@dataclass(frozen=True)
class RenderResult:
    """What :func:`render_scene` wrote."""

    out_dir: Path
    frames: int
    seconds: float


RENDER_FILES: tuple[str, ...] = ("video.avi", "video.mp4", "calibration.yaml", "truth.csv")
"""What :func:`render_scene` writes into its folder."""


def render_scene(name: str, out_dir: str | Path, seed: int = 1, seconds: float | None = None,
                 camera: CameraParams | None = None, mp4: bool = True) -> RenderResult:
    """Run a scene with the camera recording: video.avi, video.mp4, calibration.yaml, truth.csv.

    The files are recorded into a staging folder inside ``out_dir`` and replace the old
    ones together only when all are complete (:class:`experiments.outputs.OutputSet`); on an
    error or an interrupt the old files stay as they were and the staging folder is removed.
    Raises :class:`experiments.outputs.OutputError` for an ``out_dir`` that cannot be used.
    """
    scene = SCENES.get(name)
    if scene is None:
        raise ValueError(f"scene: unknown {name!r}; choose from {', '.join(SCENES)}")
    length = scene.seconds if seconds is None else seconds
    if not (math.isfinite(length) and length > 0):
        raise ValueError(f"seconds: must be > 0, got {length!r}")
    world = scene.build(seed)
    with OutputSet() as outputs:
        stage = outputs.folder(out_dir, "--out", names=RENDER_FILES)
        recorder = CameraRecorder(world, camera, out_dir=stage, seed=seed, mp4=mp4)
        try:
            if not world.robots():
                # Nothing to simulate: the camera still looks at the floor.
                for _ in range(round(length * recorder.params.fps)):
                    recorder.capture(world)
            else:
                world.run_for(length)
        finally:
            recorder.close()
    return RenderResult(Path(out_dir), recorder.frames, length)
