"""The simulated lab every experiment runs in, from TOML files or defaults.

A :class:`Lab` holds what a team changes to model its own robot: the
simulator's configuration (:class:`sim2d.config.SimConfig` — the robot as
built, its sensors, the ball, the overhead camera; ``smallsize sim config
dump``), the configuration the robot's controller runs
(:class:`robot_ctrl.ControllerConfig` — nominal geometry, estimator figures,
gains; ``smallsize config dump``), and the drawing the robot was built to (a
controller configuration's geometry; default: the controller's own). The
simulated robot is the drawing with the as-built errors of
``sim.robot.errors``, whatever its controller believes: a controller running
calibrated wheel radii (``calibrate-kinematics``) drives the same physical
robot. Experiments build their worlds, robots and camera rigs through it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from experiments.rig import VisionRig
from robot_ctrl import ControllerConfig, RobotParams, load_config
from sim2d import AsBuiltErrors, Field, SensorSuite, SimRobotSpec, World
from sim2d.config import SimConfig, load_sim_config, world_from_config


@dataclass(frozen=True)
class Lab:
    """Simulator and controller configuration of the experiments.

    Attributes:
        sim: the simulated robot (as built), sensors, ball and camera.
        robot: what the robot's controller believes and runs.
        design: the geometry the robot was built to (wheel angles, radius,
            contact distances); None: ``robot.robot``'s.
        controller_runs_on: "firmware" (the C99 controller, double build: every trial
            bit for bit as "python", and faster) or "python" (``robot_ctrl``).
    """

    sim: SimConfig = field(default_factory=SimConfig)
    robot: ControllerConfig = field(default_factory=ControllerConfig)
    design: RobotParams | None = None
    controller_runs_on: str = "firmware"

    def __post_init__(self) -> None:
        if self.controller_runs_on not in ("firmware", "python"):
            raise ValueError("controller_runs_on: must be 'firmware' or 'python', "
                             f"got {self.controller_runs_on!r}")

    @property
    def drawing(self) -> RobotParams:
        """The geometry the simulated robots are built to."""
        return self.design if self.design is not None else self.robot.robot

    @classmethod
    def from_files(cls, sim_path: str | Path | None = None,
                   robot_path: str | Path | None = None,
                   design_path: str | Path | None = None) -> Lab:
        """A lab from a simulator TOML, a controller TOML and the controller TOML
        whose geometry the robot was built to (each optional: defaults; the
        design defaults to the controller's).

        Raises ValueError for a missing or invalid file (naming the file)."""
        sim = SimConfig()
        robot = ControllerConfig()
        design = None
        for path, kind in ((sim_path, "sim"), (robot_path, "robot"), (design_path, "design")):
            if path is None:
                continue
            p = Path(path)
            if not p.is_file():
                raise ValueError(f"{p}: no such file")
            try:
                if kind == "sim":
                    sim = load_sim_config(p)
                elif kind == "robot":
                    robot = load_config(p)
                else:
                    design = load_config(p).robot
            except ValueError as exc:
                raise ValueError(f"{p}: {exc}") from exc
        return cls(sim, robot, design)

    def world(self, seed: int, sensors: SensorSuite | None = None) -> World:
        """A lab floor (5 m × 3 m) with this lab's sensors and ball (or ``sensors``)."""
        cfg = self.sim if sensors is None else replace(self.sim, sensors=sensors)
        return world_from_config(Field.lab(), seed, cfg)

    def add_robot(self, world: World, team: str, robot_id: int, x_m: float, y_m: float,
                  theta_rad: float, mode: str, config: ControllerConfig | None = None,
                  spec: SimRobotSpec | None = None) -> None:
        """Add a robot built to this lab's drawing with the as-built errors of
        ``spec`` (default ``sim.robot``), running ``config`` (default: this lab's
        controller configuration), whatever geometry ``config`` believes."""
        cfg = config if config is not None else self.robot
        base = spec if spec is not None else self.sim.robot
        built = same_robot_spec(self.drawing, cfg.robot, base)
        world.add_robot(team, robot_id, x_m, y_m, theta_rad, mode=mode, config=cfg,
                        spec=built if built is not None else base,
                        controller=self.controller_runs_on)

    def rig(self, world: World, seed: int, vision: bool = True) -> VisionRig:
        """This lab's overhead camera and vision over ``world``; vision assumes the
        marker plane at the simulated chassis' height."""
        chassis = self.sim.robot.chassis
        return VisionRig(world, camera=self.sim.camera, seed=seed,
                         robot_height_m=chassis.height_m, vision=vision, chassis=chassis)


def same_robot_spec(drawing: RobotParams, believed: RobotParams,
                    spec: SimRobotSpec | None = None) -> SimRobotSpec | None:
    """A spec whose build, drawn from ``believed`` (as ``World.add_robot`` does), is the
    robot built from ``drawing``; None when the two geometries are the same.

    ``RobotBuild.draw`` makes ``r_i = r·(1 + m + s·z_i)``; with ``k = r_drawing /
    r_believed`` the errors ``m' = k·(1 + m) − 1``, ``s' = k·s`` give the same r_i
    (and likewise R). Needs the same wheel angles and a common ratio of R.
    """
    base = spec if spec is not None else SimRobotSpec()
    if drawing.wheel_angles_deg != believed.wheel_angles_deg:
        raise ValueError("believed: wheel angles differ from the drawing's")
    ratios = np.asarray(drawing.wheel_distances_m) / np.asarray(believed.wheel_distances_m)
    if np.ptp(ratios) > 1e-12 * ratios[0]:
        raise ValueError("believed: per-wheel contact distances not proportional to the drawing's")
    k_r = drawing.wheel_radius_m / believed.wheel_radius_m
    k_d = float(ratios[0])
    if k_r == 1.0 and k_d == 1.0:
        return spec
    e = base.errors
    errors = AsBuiltErrors(k_r * (1.0 + e.radius_mean) - 1.0, k_r * e.radius_std,
                           k_d * (1.0 + e.distance_mean) - 1.0, k_d * e.distance_std,
                           e.angle_std_deg)
    return replace(base, errors=errors)


DEFAULT_LAB = Lab()
"""Every default: the as-built robot of DESIGN.md §4 with nominal controller figures."""
