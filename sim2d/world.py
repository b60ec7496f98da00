"""The simulated world: field, robots running ``robot_ctrl`` in the loop, a ball, one clock.

Scripting API (experiments, matches, users' own scenarios and tests)::

    from robot_ctrl import MotionCommand
    from sim2d import Field, World
    world = World(field=Field.lab(), seed=1)
    world.add_robot(team="blue", robot_id=0, x_m=-2.0, y_m=0.0, theta_rad=0.0,
                    mode="fusion", perfect=False)
    world.command("blue", 0, MotionCommand(vx_mps=0.0, vy_mps=0.05, heading_rad=0.0))
    world.run_for(10.0)
    pose = world.robot_truth("blue", 0)      # Pose2D, the physical truth
    est = world.robot_estimate("blue", 0)    # heading the robot believes, rad

One tick is 1/840 s. The world owns the one :class:`~sim2d.clock.Clock` and
a :class:`~sim2d.clock.Scheduler` on which every periodic part is declared
once: the robots' controller (every 6 ticks), the compass (every 42, sampled
within the controller's period), then each callback attached with
:meth:`World.add_periodic` (the camera every 14, strategy, scripts), in the
order attached. Every tick: the parts that are due run (the controllers
first, after their sensors are sampled; then the callbacks), then motors and wheel
traction act on the chassis (:func:`sim2d.kernels.wheel_traction_step`),
the ball feels the carpet, and pymunk integrates the bodies and resolves
contacts. Every first contact of two bodies becomes an :class:`Event` (only first
contacts reach Python, through pymunk's begin callback; their impulses are read after
the step). Body state crosses between pymunk and the kernels in one batched C call
each way (:class:`sim2d.space_io.SpaceIO`).
Event times are ``tick / 840``; nothing reads the wall clock, and the same
seed gives the same run bit for bit.

Why one file of ≈ 900 lines: :class:`World` is the one scripting API, and its
public methods (setup, commands, queries, snapshots) and its tick engine
(start-up layout, one tick, controllers, ball actuators, contact events) read
and write the same private state; cutting them into mixins would scatter that
state and widen the set of classes a snapshot must name
(:mod:`sim2d.snapshot`). What stands on its own lives elsewhere: sensor
models, fault injection, physics kernels, snapshots, the clock.
"""

from __future__ import annotations

import math
import numbers
import pickle
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pymunk
import pymunk.batch as pmb

from robot_ctrl import (
    ControllerConfig,
    HeadingController,
    MotionCommand,
    Pose2D,
    SensorSample,
    wrap,
)
from robot_ctrl.estimators import MODES
from robot_ctrl.runtime import CommandLink, ControlLoop
from sim2d import kernels
from sim2d.actuators import actuate_ball
from sim2d.ball import (
    MAX_BALL_SPEED_MPS,
    MAX_KICK_SPEED_MPS,
    MAX_PLACED_BALL_SPEED_MPS,
    BallParams,
    BallState,
)
from sim2d.clock import (
    COMPASS_PERIOD_TICKS,
    CONTROL_PERIOD_TICKS,
    DT_S,
    Clock,
    Part,
    Scheduler,
    tick_time_s,
    ticks_for,
)
from sim2d.events import Event
from sim2d.hardware import SimHardware, SimRadio
from sim2d.log import RobotLog, log_width
from sim2d.robot import (
    AsBuiltErrors,
    RobotBuild,
    SimRobotSpec,
    chassis_outline,
    drive_row,
    wheel_geometry_rows,
)
from sim2d.sensors import (
    CompassModel,
    CompassParams,
    EncoderBank,
    EncoderParams,
    Fault,
    FaultInjector,
    FaultyLink,
    GyroModel,
    GyroParams,
    counts_to_speed_mps,
)
from sim2d.space_io import SpaceIO
from vision.field import TEAMS, Field

if TYPE_CHECKING:
    from sim2d.firmware import FirmwareBatch, FirmwareController

CONTROLLERS = ("python", "firmware")
"""What a robot's controller runs on: robot_ctrl's Python, or its C99 firmware."""

_WALL_RADIUS_M = 0.005
_COLLISION_EVENT_MIN_IMPULSE_NS = 1e-4
_MAX_TICKS = 2**53
_DUE_TABLE_MAX_TICKS = 5040
"""Longest cycle of periodic parts tabulated tick by tick (lcm of their periods, ticks)."""
"""Longest run: beyond 2⁵³ ticks (3.4e5 years) ``tick / 840`` is no longer exact."""


def _finite_number(name: str, value: object) -> float:
    """``value`` as a float; ValueError naming ``name`` unless it is a finite real number."""
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not math.isfinite(value)):
        raise ValueError(f"{name}: must be a finite number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class SensorSuite:
    """Sensor models fitted to every robot of a world (parameters per kind).

    Attributes:
        gyro: MEMS yaw gyro.
        compass: digital compass.
        encoders: wheel encoders.
    """

    gyro: GyroParams = field(default_factory=GyroParams)
    compass: CompassParams = field(default_factory=CompassParams)
    encoders: EncoderParams = field(default_factory=EncoderParams)

    @classmethod
    def ideal(cls) -> SensorSuite:
        """Noiseless, unbiased, undistorted sensors (encoders still quantise)."""
        return cls(GyroParams.ideal(), CompassParams.ideal(), EncoderParams())


class _Robot:
    """One simulated robot's parts (internal)."""

    present = True
    """False while taken off the field (:meth:`World.set_robot_present`); a class
    default so that snapshots from before the attribute existed load unchanged."""

    def __init__(self, team: str, robot_id: int, index: int, body: pymunk.Body,
                 shape: pymunk.Shape, spec: SimRobotSpec, build: RobotBuild,
                 config: ControllerConfig, mode: str, control_period_s: float,
                 firmware: FirmwareBatch | None = None) -> None:
        self.team = team
        self.robot_id = robot_id
        self.index = index
        self.name = f"{team}/{robot_id}"
        self.body = body
        self.shape = shape
        self.spec = spec
        self.build = build
        self.config = config
        self.mode = mode
        n = config.robot.wheel_count
        self.radio = SimRadio()
        self.link: CommandLink = self.radio
        self.hardware = SimHardware(n)
        self.controller: HeadingController | FirmwareController
        self.loop: ControlLoop | None = None
        self.firmware_slot = -1  # index in the world's firmware batch (firmware robots)
        self.firmware_precision = firmware.precision if firmware is not None else ""
        if firmware is None:
            self.controller = HeadingController(mode, config.robot, config.estimator,
                                                dt_s=control_period_s, gains=config.gains)
            self.controller.reset(wrap(body.angle))
            self.loop = ControlLoop(self.controller, self.hardware, self.radio,
                                    period_s=control_period_s)
        else:  # the C99 firmware, stepped with every firmware robot in one call
            self.firmware_slot = len(firmware)
            self.controller = firmware.add(mode, config.robot, config.estimator,
                                           dt_s=control_period_s, gains=config.gains,
                                           heading_rad=wrap(body.angle))
        self.kick_speed_mps = 0.0
        self.dribbler_on = False
        self.faults: FaultInjector | None = None  # World.inject_fault


class World:
    """A field with robots, an optional ball, sensors, and one 840 Hz clock.

    Args:
        field: the geometry (``Field.lab()``, ``Field.division_b()``, ...).
        seed: seeds every random part (builds, sensor noise); same seed, same run.
        sensors: sensor models for all robots.
        ball: ball parameters.
        log: keep per-robot logs at the control rate (memory grows with time).
    """

    def __init__(self, field: Field, seed: int = 0, *, sensors: SensorSuite | None = None,
                 ball: BallParams | None = None, log: bool = True) -> None:
        if not isinstance(field, Field):
            raise ValueError(f"field: must be a sim2d.Field, got {type(field).__name__}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed: must be an integer >= 0, got {seed!r}")
        self.field = field
        self.seed = int(seed)
        self.sensor_suite = sensors if sensors is not None else SensorSuite()
        self.ball_params = ball if ball is not None else BallParams()
        self.log_enabled = log
        ss = np.random.SeedSequence(self.seed)
        self._ss_builds, self._ss_gyro, self._ss_compass = ss.spawn(3)
        self.clock = Clock()
        # Every periodic part declares its rate once, on the one scheduler.
        self._scheduler = Scheduler()
        self._control = self._scheduler.declare("controller", CONTROL_PERIOD_TICKS)
        self._compass_part = self._scheduler.declare("compass", COMPASS_PERIOD_TICKS)
        if not self._compass_part.rate.within(self._control.rate):
            raise ValueError("compass: its samples must fall on controller ticks")
        # Control period (s) as ticks·DT_S, the value the controllers always ran with
        # (6·(1/840) differs from 6/840 = rate.period_s in the last bit).
        self._control_period_s = self._control.rate.period_ticks * DT_S
        self._callbacks: dict[Part, Callable[[World], None]] = {}
        self._events: list[Event] = []
        self._robots: list[_Robot] = []
        self._by_key: dict[tuple[str, int], _Robot] = {}
        self._firmware: dict[str, FirmwareBatch] = {}  # precision → its robots' batch
        self._started = False
        self._names: dict[int, str] = {}
        self._actuators_armed = False  # True once a kicker is armed or a dribbler on
        self._firmware_special = False  # True once a robot has faults or lost its radio
        self._tabulate_due()

        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.collision_slop = 0.0005     # m; pymunk's default 0.1 is for pixels
        space.iterations = 20
        self.space = space
        # First contacts only reach Python (begin); their impulses are read after the step.
        space.on_collision(begin=self._on_contact_begin)
        self._contacts: list[pymunk.Arbiter] = []
        static = space.static_body
        for k, ((x0, y0), (x1, y1)) in enumerate(field.wall_segments()):
            mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
            if k < 4:
                ref = (0.0, 0.0)
            else:
                ref = (math.copysign(field.half_length_m + 0.5 * field.goal_depth_m, mx), 0.0)
            nx, ny = y1 - y0, -(x1 - x0)
            norm = math.hypot(nx, ny)
            nx, ny = nx / norm, ny / norm
            if nx * (mx - ref[0]) + ny * (my - ref[1]) < 0:
                nx, ny = -nx, -ny
            off = (_WALL_RADIUS_M * nx, _WALL_RADIUS_M * ny)
            seg = pymunk.Segment(static, (x0 + off[0], y0 + off[1]), (x1 + off[0], y1 + off[1]),
                                 _WALL_RADIUS_M)
            seg.elasticity = 1.0  # the other body's restitution decides (pymunk multiplies)
            seg.friction = 0.3
            space.add(seg)
        self._names[static.id] = "wall"  # rebuilt in __setstate__ (ids are addresses)

        self._ball_body: pymunk.Body | None = None
        self._ball_spin = np.zeros((1, 2))
        self._ball_vel = np.zeros((1, 2))

    # ------------------------------------------------------------------ setup

    def add_robot(self, team: str, robot_id: int, x_m: float, y_m: float, theta_rad: float,
                  mode: str = "fusion", perfect: bool = False,
                  config: ControllerConfig | None = None,
                  spec: SimRobotSpec | None = None, controller: str = "python",
                  firmware_precision: str = "double") -> None:
        """Place a robot at rest; it runs ``robot_ctrl`` with estimator ``mode``.

        Args:
            team: "blue" or "yellow".
            robot_id: 0–15 (the SSL pattern IDs), unique within the team.
            x_m, y_m: position of the centre, world frame, m.
            theta_rad: heading, rad.
            mode: "encoder" | "fusion" | "kalman".
            perfect: build exactly to the nominal geometry (no mechanical error).
            config: the controller's configuration (nominal values it believes).
            spec: the simulated robot's true chassis, drive and build errors.
            controller: "python" (``robot_ctrl``, the reference) or "firmware" (the C99
                controller of ``robot_ctrl/c`` through :mod:`sim2d.firmware`; all firmware
                robots of a world run in one call per control period; needs a C compiler).
            firmware_precision: the firmware's real type, "double" (bit-identical to
                the Python reference, so the same run) or "float32" (the robot's).
        """
        if self._started:
            raise ValueError("add_robot: robots must be added before the first step")
        if team not in TEAMS:
            raise ValueError(f"team: must be one of {TEAMS}, got {team!r}")
        if isinstance(robot_id, bool) or not isinstance(robot_id, int) or not 0 <= robot_id <= 15:
            raise ValueError(f"robot_id: must be an integer 0–15, got {robot_id!r}")
        if (team, robot_id) in self._by_key:
            raise ValueError(f"robot_id: {team} {robot_id} already exists")
        if mode not in MODES:
            raise ValueError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
        if controller not in CONTROLLERS:
            raise ValueError(f"controller: must be one of {', '.join(CONTROLLERS)}, "
                             f"got {controller!r}")
        if firmware_precision not in ("double", "float32"):
            raise ValueError("firmware_precision: must be 'double' or 'float32', "
                             f"got {firmware_precision!r}")
        for name, value in (("x_m", x_m), ("y_m", y_m), ("theta_rad", theta_rad)):
            _finite_number(name, value)
        config = config if config is not None else ControllerConfig()
        spec = spec if spec is not None else SimRobotSpec()
        if perfect:
            spec = SimRobotSpec(spec.chassis, spec.drive, AsBuiltErrors.none())
        radius = spec.chassis.radius_m
        if not self.field.contains(x_m, y_m, margin_m=radius):
            raise ValueError(f"x_m, y_m: robot at ({x_m}, {y_m}) is not inside the walls")
        for other in self._robots:
            ox, oy = other.body.position
            if math.hypot(ox - x_m, oy - y_m) < radius + other.spec.chassis.radius_m:
                raise ValueError(f"x_m, y_m: robot overlaps {other.name}")
        ball_xy = self._ball_body.position if self._ball_body is not None else None

        build = RobotBuild.draw(config.robot, spec.errors,
                                np.random.default_rng(self._ss_builds.spawn(1)[0]))
        if build.wheel_count != config.robot.wheel_count:
            raise ValueError("config: wheel count differs from the build")
        chassis = spec.chassis
        body = pymunk.Body(chassis.mass_kg, chassis.yaw_inertia_kgm2)
        body.position = (float(x_m), float(y_m))
        body.angle = wrap(float(theta_rad))  # the controller's unwrapped origin too
        shape = pymunk.Poly(body, chassis_outline(chassis))
        shape.elasticity = chassis.elasticity
        shape.friction = chassis.friction
        if ball_xy is not None and shape.point_query(ball_xy).distance < self.ball_params.radius_m:
            raise ValueError("x_m, y_m: robot overlaps the ball")
        firmware = None
        if controller == "firmware":
            firmware = self._firmware.get(firmware_precision)
            if firmware is None:
                from sim2d.firmware import FirmwareBatch  # compiles on first use

                firmware = self._firmware[firmware_precision] = FirmwareBatch(
                    firmware_precision)
        robot = _Robot(team, robot_id, len(self._robots), body, shape, spec, build, config, mode,
                       self._control_period_s, firmware)
        self.space.add(body, shape)
        self._robots.append(robot)
        self._by_key[(team, robot_id)] = robot
        self._names[body.id] = robot.name

    def add_ball(self, x_m: float = 0.0, y_m: float = 0.0, vx_mps: float = 0.0,
                 vy_mps: float = 0.0) -> None:
        """Place the ball (one per world), rolling with the given velocity.

        Raises ValueError (naming the argument) for a second ball, a number
        that is not finite, a spot outside the walls or on a robot, or a speed
        above :data:`~sim2d.ball.MAX_PLACED_BALL_SPEED_MPS` (10 m/s: faster
        than any SSL robot kicks; the rules allow 6.5 m/s).
        """
        if self._ball_body is not None:
            raise ValueError("add_ball: the world already has a ball")
        self._check_ball_spot(x_m, y_m, vx_mps, vy_mps)
        p = self.ball_params
        body = pymunk.Body(p.mass_kg, pymunk.moment_for_circle(p.mass_kg, 0.0, p.radius_m))
        body.position = (float(x_m), float(y_m))
        body.velocity = (float(vx_mps), float(vy_mps))
        shape = pymunk.Circle(body, p.radius_m)
        shape.elasticity = p.elasticity
        shape.friction = 0.0
        self.space.add(body, shape)
        self._ball_body = body
        self._ball_spin[0] = (vx_mps, vy_mps)
        self._names[body.id] = "ball"
        if self._started:
            self._layout_bodies()

    def _check_ball_spot(self, x_m: float, y_m: float, vx_mps: float, vy_mps: float) -> None:
        """Raise ValueError unless the ball can be at (x_m, y_m) with that velocity:
        finite numbers, at most ``MAX_PLACED_BALL_SPEED_MPS``, inside the walls, on
        no robot."""
        for name, value in (("x_m", x_m), ("y_m", y_m), ("vx_mps", vx_mps), ("vy_mps", vy_mps)):
            _finite_number(name, value)
        speed = math.hypot(vx_mps, vy_mps)
        if speed > MAX_PLACED_BALL_SPEED_MPS:
            raise ValueError(f"vx_mps, vy_mps: a ball at {speed:g} m/s is faster than any SSL "
                             f"robot kicks (at most {MAX_PLACED_BALL_SPEED_MPS:g} m/s may be "
                             f"placed; the rules allow {MAX_BALL_SPEED_MPS:g} m/s), got "
                             f"({vx_mps!r}, {vy_mps!r})")
        radius = self.ball_params.radius_m
        if not self.field.contains(x_m, y_m, margin_m=radius):
            raise ValueError(f"x_m, y_m: ball at ({x_m}, {y_m}) is not inside the walls")
        for other in self._robots:
            if (other.present
                    and other.shape.point_query((float(x_m), float(y_m))).distance < radius):
                raise ValueError(f"x_m, y_m: ball overlaps {other.name}")

    def place_ball(self, x_m: float, y_m: float, vx_mps: float = 0.0,
                   vy_mps: float = 0.0) -> None:
        """Move the existing ball (a referee's ball placement): it appears at
        (x_m, y_m) with the given velocity, rolling without slip.

        Raises ValueError without a ball, outside the walls, on a robot, for a
        number that is not finite or a speed above 10 m/s (as :meth:`add_ball`).
        """
        body = self._ball_body
        if body is None:
            raise ValueError("place_ball: the world has no ball (add_ball first)")
        self._check_ball_spot(x_m, y_m, vx_mps, vy_mps)
        body.position = (float(x_m), float(y_m))
        body.velocity = (float(vx_mps), float(vy_mps))
        body.angular_velocity = 0.0
        self._ball_spin[0] = (vx_mps, vy_mps)
        self._ball_vel[0] = (vx_mps, vy_mps)
        self.space.reindex_shapes_for_body(body)

    def add_periodic(self, period_ticks: int, callback: Callable[[World], None],
                     offset_ticks: int = 0, name: str | None = None) -> Part:
        """Declare a periodic part: ``callback(world)`` at ticks
        ``offset_ticks + j·period_ticks`` (camera, strategy, scripts).

        It runs at the start of a due tick, after the robots' controllers and
        after the callbacks attached before it.

        Args:
            period_ticks: period (840 Hz ticks), >= 1.
            callback: called with the world.
            offset_ticks: first tick, ``0 <= offset_ticks < period_ticks``.
            name: what the part is, for diagnostics (default: the callback's name).

        Returns:
            The part's handle, as listed by :attr:`periodic_parts`.
        """
        for arg, value in (("period_ticks", period_ticks), ("offset_ticks", offset_ticks)):
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f"{arg}: must be an integer number of 840 Hz ticks, "
                                 f"got {value!r}")
        if period_ticks < 1:
            raise ValueError(f"period_ticks: must be >= 1, got {period_ticks!r}")
        if not 0 <= offset_ticks < period_ticks:
            raise ValueError(f"offset_ticks: must satisfy 0 <= offset_ticks < period_ticks = "
                             f"{period_ticks}, got {offset_ticks!r}")
        if not callable(callback):
            raise ValueError(f"callback: must be callable, got {callback!r}")
        if name is None:
            name = getattr(callback, "__qualname__", None) or type(callback).__name__
        if not isinstance(name, str) or not name:
            raise ValueError(f"name: must be a non-empty string, got {name!r}")
        part = self._scheduler.declare(name, period_ticks, offset_ticks)
        self._callbacks[part] = callback
        self._tabulate_due()
        return part

    def _tabulate_due(self) -> None:
        """The parts due at each tick of one cycle of the scheduler (the lcm of the
        periods), so a tick looks them up instead of asking every part; none when the
        cycle is longer than ``_DUE_TABLE_MAX_TICKS`` (the scheduler is asked then)."""
        cycle = 1
        for part in self._scheduler.parts:
            cycle = math.lcm(cycle, part.rate.period_ticks)
            if cycle > _DUE_TABLE_MAX_TICKS:
                self._due_table: tuple[tuple[Part, ...], ...] = ()
                self._due_period = 1
                return
        self._due_table = tuple(self._scheduler.due(k) for k in range(cycle))
        self._due_period = cycle

    # -------------------------------------------------------------- commands

    def _robot(self, team: str, robot_id: int) -> _Robot:
        if team not in TEAMS:
            raise ValueError(f"team: must be one of {TEAMS}, got {team!r}")
        try:
            robot = self._by_key.get((team, robot_id))
        except TypeError:  # an unhashable robot_id names no robot
            robot = None
        if robot is None:
            raise ValueError(f"robot_id: no {team} robot {robot_id!r}")
        return robot

    def command(self, team: str, robot_id: int, command: MotionCommand) -> None:
        """Set the motion command the team AI keeps sending to a robot.

        A non-finite command is rejected (ValueError) and changes nothing.
        """
        robot = self._robot(team, robot_id)
        if not isinstance(command, MotionCommand):
            raise ValueError(f"command: must be a MotionCommand, got {type(command).__name__}")
        values = (command.vx_mps, command.vy_mps, command.heading_rad)
        if command.yaw_rate_rad_s is not None:
            values += (command.yaw_rate_rad_s,)
        if not all(not isinstance(v, bool) and isinstance(v, numbers.Real) and math.isfinite(v)
                   for v in values):
            raise ValueError(f"command: must be finite, got {command}")
        if robot.firmware_slot >= 0:
            batch = self._firmware[robot.firmware_precision]
            batch.set_command(robot.firmware_slot, command)
        robot.radio.command = command

    def set_radio_lost(self, team: str, robot_id: int, lost: bool) -> None:
        """Cut (or restore) a robot's radio; its watchdog then stops it."""
        self._robot(team, robot_id).radio.lost = bool(lost)
        self._firmware_special = True  # the firmware robots' per-robot path from now on

    def inject_fault(self, team: str, robot_id: int, fault: Fault) -> None:
        """Schedule a :class:`~sim2d.sensors.Fault` on a robot (before or while running).

        It acts between the robot's sensor models and its controller, between
        the radio and the robot (``radio_loss``) or on its body (``push``);
        see :mod:`sim2d.sensors.faults`. Raises ValueError (naming the field)
        for a fault that does not fit the robot or whose window is over.
        """
        robot = self._robot(team, robot_id)
        injector = robot.faults or FaultInjector(
            robot.config.robot.wheel_count, self._control.rate, self.seed,
            (TEAMS.index(team), robot_id), robot.spec.chassis.radius_m)
        injector.add(fault, now_tick=self.tick)
        self._firmware_special = True
        if robot.faults is None:
            robot.faults = injector
            robot.link = FaultyLink(robot.radio, injector)
            if robot.loop is not None:
                robot.loop.link = robot.link

    def robot_faults(self, team: str, robot_id: int) -> FaultInjector | None:
        """The robot's fault injector (its faults and counters), None without faults."""
        return self._robot(team, robot_id).faults

    def kick(self, team: str, robot_id: int, speed_mps: float) -> None:
        """Arm the kicker: a flat kick along the heading the next time the ball
        is at the front (0 disarms).

        The ball leaves at no more than the rules' 6.5 m/s: a request between
        6.5 and :data:`~sim2d.ball.MAX_KICK_SPEED_MPS` (10 m/s, the hardest
        kick of any SSL kicker) is capped; a faster, negative or non-finite one
        raises ValueError and leaves the kicker as it was.
        """
        robot = self._robot(team, robot_id)
        speed = _finite_number("speed_mps", speed_mps)
        if not 0.0 <= speed <= MAX_KICK_SPEED_MPS:
            raise ValueError(f"speed_mps: must be within [0, {MAX_KICK_SPEED_MPS:g}] m/s (no "
                             f"SSL kicker is faster; the ball is capped at "
                             f"{MAX_BALL_SPEED_MPS:g} m/s), got {speed_mps!r}")
        robot.kick_speed_mps = min(speed, MAX_BALL_SPEED_MPS)
        self._actuators_armed = self._actuators_armed or robot.kick_speed_mps > 0.0

    def dribble(self, team: str, robot_id: int, on: bool) -> None:
        """Switch the dribbler: while on, a ball at the front is held there."""
        robot = self._robot(team, robot_id)
        robot.dribbler_on = bool(on)
        self._actuators_armed = self._actuators_armed or robot.dribbler_on

    def teleport_robot(self, team: str, robot_id: int, x_m: float, y_m: float,
                       theta_rad: float, vx_mps: float = 0.0, vy_mps: float = 0.0,
                       omega_rad_s: float = 0.0) -> None:
        """Put a robot at (x_m, y_m) facing ``theta_rad`` with the world-frame velocity
        (vx_mps, vy_mps, omega_rad_s) — a simulator's teleport, not physics.

        The robot is picked up and set down: its wheels stop turning (the traction
        solver matches them to a non-zero velocity within a few ticks, with slip), its
        gyro sees no turn, and its controller is reset to the new heading (as a robot
        re-initialised where it is put down; the reset holds position and heading until
        it is commanded). Raises ValueError for a number that is not finite or a spot
        outside the walls; overlapping a body is allowed (the contact solver separates
        them).
        """
        robot = self._robot(team, robot_id)
        for name, value in (("x_m", x_m), ("y_m", y_m), ("theta_rad", theta_rad),
                            ("vx_mps", vx_mps), ("vy_mps", vy_mps),
                            ("omega_rad_s", omega_rad_s)):
            _finite_number(name, value)
        if not self.field.contains(x_m, y_m, margin_m=robot.spec.chassis.radius_m):
            raise ValueError(f"x_m, y_m: robot at ({x_m}, {y_m}) is not inside the walls")
        theta = wrap(float(theta_rad))
        body = robot.body
        body.position = (float(x_m), float(y_m))
        body.angle = theta
        body.velocity = (float(vx_mps), float(vy_mps))
        body.angular_velocity = float(omega_rad_s)
        self.space.reindex_shapes_for_body(body)
        if self._started:
            i = robot.index
            self._angle[i] = theta
            self._angle_prev[i] = theta
            self._bodyv[i] = (vx_mps, vy_mps, omega_rad_s)
            self._wheel[i, :, 0] = 0.0
        robot.controller.reset(theta)

    def set_robot_present(self, team: str, robot_id: int, present: bool) -> None:
        """Take a robot off the field (``present=False``) or put it back.

        An absent robot keeps its place in the world (its controller keeps running,
        its sensors keep being sampled) but collides with nothing — no ball, robot or
        wall — and its kicker and dribbler are switched off; :meth:`robot_present`
        tells which robots are on the field (a camera should not see the others).
        Put it back with :meth:`teleport_robot` to where it should reappear.
        """
        robot = self._robot(team, robot_id)
        present = bool(present)
        if present == robot.present:
            return
        robot.present = present
        robot.shape.filter = (pymunk.ShapeFilter() if present
                              else pymunk.ShapeFilter(categories=0, mask=0))
        if not present:
            robot.kick_speed_mps = 0.0
            robot.dribbler_on = False

    def robot_present(self, team: str, robot_id: int) -> bool:
        """Whether the robot is on the field (see :meth:`set_robot_present`)."""
        return self._robot(team, robot_id).present

    # --------------------------------------------------------------- queries

    @property
    def tick(self) -> int:
        """Ticks (1/840 s) since the start, from the world's one clock."""
        return self.clock.tick

    @property
    def time_s(self) -> float:
        """Simulated time, ``tick / 840`` s."""
        return self.clock.time_s

    @property
    def periodic_parts(self) -> tuple[Part, ...]:
        """Every periodic part declared on the world's clock, in order: the
        controller, the compass, then the :meth:`add_periodic` callbacks."""
        return self._scheduler.parts

    @property
    def events(self) -> tuple[Event, ...]:
        """Collisions and kicks so far, in order."""
        return tuple(self._events)

    def robots(self) -> tuple[tuple[str, int], ...]:
        """(team, robot_id) of every robot, in the order added."""
        return tuple((r.team, r.robot_id) for r in self._robots)

    def robot_truth(self, team: str, robot_id: int) -> Pose2D:
        """The robot's physical pose (theta wrapped to [-π, π))."""
        body = self._robot(team, robot_id).body
        x, y = body.position
        return Pose2D(float(x), float(y), wrap(float(body.angle)))

    def robot_poses(self) -> tuple[tuple[str, int, float, float, float], ...]:
        """(team, robot_id, x_m, y_m, theta_rad) of every robot in the order added,
        theta wrapped to [-π, π): all of :meth:`robot_truth` in one call."""
        out = []
        for r in self._robots:
            b = r.body
            x, y = b.position
            out.append((r.team, r.robot_id, float(x), float(y), wrap(float(b.angle))))
        return tuple(out)

    def robot_heading_unwrapped(self, team: str, robot_id: int) -> float:
        """True heading without wrapping (a full turn adds 2π), rad."""
        return float(self._robot(team, robot_id).body.angle)

    def robot_velocity(self, team: str, robot_id: int) -> tuple[float, float, float]:
        """True (vx, vy, ω) in the world frame, m/s and rad/s."""
        body = self._robot(team, robot_id).body
        vx, vy = body.velocity
        return (float(vx), float(vy), float(body.angular_velocity))

    def robot_estimate(self, team: str, robot_id: int) -> float:
        """The heading the robot's estimator believes, rad."""
        return self._robot(team, robot_id).controller.heading_rad

    def robot_controller(self, team: str, robot_id: int) -> HeadingController:
        """The robot's controller (for diagnostics: estimator counters, gains)."""
        return self._robot(team, robot_id).controller

    def robot_build(self, team: str, robot_id: int) -> RobotBuild:
        """The robot's true (as-built) wheel geometry."""
        return self._robot(team, robot_id).build

    def robot_spec(self, team: str, robot_id: int) -> SimRobotSpec:
        """The robot's chassis, drive and build-error parameters."""
        return self._robot(team, robot_id).spec

    def wheel_slip_mps(self, team: str, robot_id: int) -> tuple[float, ...]:
        """Slip speed along each wheel's drive direction after the last tick, m/s."""
        self._ensure_started()
        return tuple(self._slip[self._robot(team, robot_id).index].tolist())

    def ball_truth(self) -> BallState | None:
        """The ball's physical state, or None when the world has no ball."""
        b = self._ball_body
        if b is None:
            return None
        x, y = b.position
        vx, vy = b.velocity
        slip = math.hypot(vx - self._ball_spin[0, 0], vy - self._ball_spin[0, 1])
        return BallState(float(x), float(y), float(vx), float(vy), slip < 1e-9)

    def robot_log(self, team: str, robot_id: int) -> RobotLog:
        """The robot's control-rate log as arrays (empty when logging is off)."""
        robot = self._robot(team, robot_id)
        nw = robot.config.robot.wheel_count
        if self._started and self._log_blocks:
            rows = np.stack([block[robot.index] for block in self._log_blocks])
        else:
            rows = np.zeros((0, log_width(nw)))
        return RobotLog.from_rows(rows, nw)

    # ---------------------------------------------------------- snapshotting

    def snapshot(self) -> bytes:
        """The complete state as bytes; :meth:`restore` gives an identical world back.

        The bytes are the versioned format of :mod:`sim2d.snapshot` (header,
        format version, SHA-256, pickled world), safe to save to disk.
        Everything attached to the world is part of its state: periodic
        callbacks must be picklable (module-level functions or methods of
        picklable objects, not lambdas), and, to be restored, registered with
        :func:`sim2d.snapshot.allow`; a camera writing video files cannot be
        snapshot.
        """
        from sim2d.snapshot import dump_world

        try:
            return dump_world(self)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            names = ", ".join(getattr(cb, "__qualname__", repr(cb))
                              for cb in self._callbacks.values())
            raise ValueError(f"snapshot: the world holds something that cannot be pickled "
                             f"({exc}); periodic callbacks: {names or 'none'}") from None

    @staticmethod
    def restore(snapshot: bytes) -> World:
        """A world in exactly the state a :meth:`snapshot` captured.

        Accepts only what :meth:`snapshot` writes: the ``smallsize-world``
        header, format version 1, the exact payload length and its SHA-256,
        and a payload that names nothing but the classes a World holds
        (:data:`sim2d.snapshot.SNAPSHOT_CLASSES`, plus what the application
        registered with :func:`sim2d.snapshot.allow`). It is safe on bytes
        from an untrusted source: the payload is read by a restricted
        unpickler that refuses every other global (``os.system``,
        ``builtins.eval``, ...) before importing it and calls nothing but the
        listed classes' constructors, so a crafted file cannot run code (see
        :mod:`sim2d.snapshot`). A bare pickle (the format before version 1), a
        foreign, truncated or corrupted file raises ValueError (``snapshot:
        ...``) saying which.
        """
        from sim2d.snapshot import load_world

        return load_world(snapshot, World)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state.pop("_buf_get", None)
        state.pop("_buf_set", None)
        state.pop("_buf_pos", None)
        state.pop("_firmware_rows", None)    # rebuilt on load
        state.pop("_firmware_index", None)
        state.pop("_firmware_robots", None)
        state.pop("_io", None)
        state.pop("_tick_data", None)
        state.pop("_traction", None)
        state.pop("_due_table", None)
        state.pop("_due_period", None)
        state.pop("_set_array", None)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._contacts = []
        self._actuators_armed = True  # re-derived on the first tick
        self._firmware_special = True
        self._tabulate_due()
        if self.space._handlers.get((None, None)) is not None:  # snapshots of the
            self.space.on_collision(begin=self._on_contact_begin,  # post-solve days
                                    post_solve=pymunk.empty_callback)
        # pymunk body ids are addresses: new ones after unpickling.
        self._names = {self.space.static_body.id: "wall"}
        for r in self._robots:
            self._names[r.body.id] = r.name
        if self._ball_body is not None:
            self._names[self._ball_body.id] = "ball"
        if self._started:
            self._traction = kernels.traction_constants(self._geom, self._drive, DT_S)
            self._layout_bodies()
            self._layout_firmware()

    # --------------------------------------------------------------- running

    def run_for(self, seconds: float) -> None:
        """Advance by ``seconds`` of simulated time (rounded to whole ticks)."""
        if (isinstance(seconds, bool) or not isinstance(seconds, numbers.Real)
                or not math.isfinite(seconds) or seconds < 0):
            raise ValueError(f"seconds: must be finite and >= 0, got {seconds!r}")
        if seconds > _MAX_TICKS * DT_S:
            raise ValueError(f"seconds: must be at most {_MAX_TICKS * DT_S:.3g} s (2⁵³ ticks), "
                             f"got {seconds!r}")
        self.step(ticks_for(seconds))

    def run_until(self, tick: int) -> None:
        """Advance until the clock reads ``tick`` (nothing if it already has)."""
        if (isinstance(tick, bool) or not isinstance(tick, numbers.Real)
                or not math.isfinite(tick) or abs(tick) > _MAX_TICKS):
            raise ValueError(f"tick: must be a finite tick count of at most 2⁵³, got {tick!r}")
        self.step(max(0, int(tick) - self.tick))

    def step(self, ticks: int = 1) -> None:
        """Advance by ``ticks`` base ticks (1/840 s each)."""
        if isinstance(ticks, bool) or not isinstance(ticks, (int, np.integer)) or ticks < 0:
            raise ValueError(f"ticks: must be an integer >= 0, got {ticks!r}")
        if ticks > _MAX_TICKS:
            raise ValueError(f"ticks: must be at most 2⁵³, got {ticks!r}")
        self._ensure_started()
        for _ in range(int(ticks)):
            self._tick_once()

    def _ensure_started(self) -> None:
        if self._started:
            return
        if not self._robots and self._ball_body is None:
            raise ValueError("step: the world has no robots and no ball")
        n = len(self._robots)
        nw = max((r.config.robot.wheel_count for r in self._robots), default=4)
        if any(r.config.robot.wheel_count != nw for r in self._robots):
            raise ValueError("add_robot: all robots of a world need the same wheel count")
        self._n = n
        self._nw = nw
        self._geom = np.zeros((n, nw, 7))
        self._drive = np.zeros((n, 11))
        for r in self._robots:
            self._geom[r.index] = wheel_geometry_rows(r.build, r.spec.drive, r.spec.chassis)
            self._drive[r.index] = drive_row(r.spec.chassis, r.spec.drive)
        self._traction = kernels.traction_constants(self._geom, self._drive, DT_S)
        self._wheel = np.zeros((n, nw, 3))
        self._voltage = np.zeros((n, nw))
        self._slip = np.zeros((n, nw))
        self._bodyv = np.zeros((n, 3))
        self._angle = np.zeros(n)
        self._angle_prev = np.array([r.body.angle for r in self._robots], dtype=np.float64)
        self._nominal_radius = np.array([r.config.robot.wheel_radius_m for r in self._robots])
        suite = self.sensor_suite
        if n:
            self._gyro = GyroModel(suite.gyro, n, np.random.default_rng(self._ss_gyro))
            self._compass = CompassModel(suite.compass, n, np.random.default_rng(self._ss_compass))
            self._encoders = EncoderBank(suite.encoders, n, nw)
            self._encoders.reset(self._wheel[:, :, 1])
        self._layout_firmware()
        self._log_width = log_width(nw)
        self._log_blocks: list[np.ndarray] = []
        self._log_pos = np.zeros((n, 2))
        self._log_setp = np.zeros((n, nw))
        self._log_misc = np.zeros((n, 4))
        self._log_compass = np.zeros(n)
        self._true_rate = np.zeros(n)
        self._current = np.zeros(n)
        if n:
            # The robot's driver converts counts with the values it was configured
            # with (RobotParams), not the simulator's true encoder and gear.
            believed_counts = np.array([r.config.robot.encoder_counts_per_rev
                                        * r.config.robot.gear_ratio for r in self._robots])
            self._speed_per_count = (counts_to_speed_mps(
                np.ones((n, nw)), 1.0, 1.0, self._control_period_s)
                * (self._nominal_radius / believed_counts)[:, None])
        self._layout_bodies()
        self._started = True

    def _layout_bodies(self) -> None:
        """Map pymunk's batch order to our robots and the ball."""
        flags = pmb.BodyFields.BODY_ID
        buf = pmb.Buffer()
        pmb.get_space_bodies(self.space, flags, buf)
        ids = list(memoryview(buf.int_buf()).cast("P"))
        self._batch_count = len(ids)
        where = {bid: k for k, bid in enumerate(ids)}
        self._robot_rows = np.array([where[r.body.id] for r in self._robots], dtype=np.int64)
        self._ball_row = where[self._ball_body.id] if self._ball_body is not None else -1
        self._get_flags = (pmb.BodyFields.POSITION | pmb.BodyFields.ANGLE
                           | pmb.BodyFields.VELOCITY | pmb.BodyFields.ANGULAR_VELOCITY)
        layout = pmb.get_body_layout(self._get_flags)
        self._stride = layout.float_stride
        self._col_angle = layout[pmb.BodyFields.ANGLE][0]
        self._col_vel = layout[pmb.BodyFields.VELOCITY][0]
        self._col_w = layout[pmb.BodyFields.ANGULAR_VELOCITY][0]
        self._set_flags = pmb.BodyFields.VELOCITY | pmb.BodyFields.ANGULAR_VELOCITY
        set_layout = pmb.get_body_layout(self._set_flags)
        self._set_vel = set_layout[pmb.BodyFields.VELOCITY][0]
        self._set_w = set_layout[pmb.BodyFields.ANGULAR_VELOCITY][0]
        self._io = SpaceIO(self.space, self._get_flags, self._set_flags, self._batch_count)
        self._col_pos = layout[pmb.BodyFields.POSITION][0]
        self._tick_data = self._io.read()

    def _layout_firmware(self) -> None:
        """Each firmware batch's robots (in the batch's order) and their world rows."""
        self._firmware_robots = {
            precision: sorted((r for r in self._robots
                               if r.loop is None and r.controller in batch),
                              key=lambda r: r.firmware_slot)
            for precision, batch in self._firmware.items()}
        self._firmware_index = {
            precision: np.array([r.index for r in robots], dtype=np.int64)
            for precision, robots in self._firmware_robots.items()}

    def _log_positions(self) -> None:
        """Every robot's position into the log row, from this tick's read of pymunk's
        bodies (nothing moves a body between that read and the controllers)."""
        kernels.gather_positions(self._tick_data, self._robot_rows, self._col_pos,
                                 self._log_pos)

    # --------------------------------------------------------------- one tick

    def _tick_once(self) -> None:
        k = self.tick
        br = self._ball_row
        io = self._io
        data = self._tick_data = io.read()
        if self._n:
            kernels.gather_bodies(data, self._robot_rows, self._col_angle, self._col_vel,
                                  self._col_w, self._angle, self._bodyv)
        if br >= 0:
            self._ball_vel[0, 0] = data[br, self._col_vel]
            self._ball_vel[0, 1] = data[br, self._col_vel + 1]
        due = self._due_table[k % self._due_period] if self._due_table else self._scheduler.due(k)
        if due:
            if self._n and due[0] is self._control:
                self._run_controllers(k, self._compass_part in due)
            callbacks = self._callbacks
            for part in due:
                callback = callbacks.get(part)
                if callback is not None:
                    callback(self)
            if self._io is not io:  # a callback added the ball: its layout from here on
                io = self._io
                data = self._tick_data = io.read()
                br = self._ball_row
                self._ball_vel[0] = data[br, self._col_vel:self._col_vel + 2]
        traction = self._n > 0
        if br >= 0 and self._actuators_armed:
            self._actuators_armed = self._any_ball_actuator()
            if self._actuators_armed:  # kickers and dribblers act after traction
                if traction:
                    kernels.wheel_traction_step(self._bodyv, self._angle, self._wheel,
                                                self._drive, self._traction, self._voltage,
                                                self._slip, DT_S)
                    traction = False
                self._ball_interactions(k)
        bp = self.ball_params
        kernels.advance_bodies(self._bodyv, self._angle, self._wheel, self._drive,
                               self._traction, self._voltage, self._slip, traction,
                               self._ball_vel, self._ball_spin, bp.mu_slide,
                               bp.roll_decel_mps2, br >= 0, data, self._col_vel, self._col_w,
                               self._robot_rows, br, io.out, self._set_vel, self._set_w,
                               DT_S)
        io.write()
        io.step(DT_S)
        if self._contacts:
            self._record_contacts(k)
        self.clock.advance()

    def _any_ball_actuator(self) -> bool:
        return any(r.dribbler_on or r.kick_speed_mps > 0.0 for r in self._robots)

    def _run_controllers(self, k: int, compass_due: bool) -> None:
        """Sample every robot's sensors (the compass only when ``compass_due``),
        run its controller, latch its voltages."""
        period_s = self._control_period_s
        counts = self._encoders.read(self._wheel[:, :, 1])
        # v = Δn·2π·r_nominal / (counts per wheel turn · T)
        speeds = counts * self._speed_per_count
        true_rate, current = self._true_rate, self._current
        kernels.control_inputs(self._angle, self._angle_prev, self._wheel, period_s, true_rate,
                               current)
        gyro = self._gyro.sample(true_rate)
        compass_l = None
        if compass_due:
            # The compass model already reports the world-frame heading the robot's
            # driver computes from the raw reading (raw − compass_offset_rad).
            compass = self._compass.sample(self._angle, current)
            compass_l = [wrap(c) for c in compass.tolist()]
        now_s = tick_time_s(k)
        logging = self.log_enabled
        python_robots = [r for r in self._robots if r.loop is not None]  # the others run
        if python_robots:                                                # in their batch
            speeds_l = speeds.tolist()
            gyro_l = gyro.tolist()
        for r in python_robots:
            i = r.index
            c = compass_l[i] if compass_l is not None else None
            sample = SensorSample(tuple(speeds_l[i]), gyro_l[i], c)
            if r.faults is not None:  # sensor faults (logged as received), radio, pushes
                sample = r.faults.sample(k, sample)
                speeds[i], gyro[i] = sample.wheel_speeds_mps, sample.gyro_rad_s
                if compass_l is not None:
                    compass_l[i] = sample.compass_rad
                r.faults.push_velocity(k, self._bodyv[i], r.body.mass, r.body.moment)
            r.hardware.sample = sample
            out = r.loop.step_once(now_s)
            self._voltage[i] = out.voltages_v
            if logging:
                ctrl = r.controller
                cmd = ctrl.command
                self._log_setp[i] = out.speeds_mps
                self._log_misc[i] = (ctrl.heading_rad, cmd.vx_mps, cmd.vy_mps, cmd.heading_rad)
        if self._firmware:
            self._run_firmware(k, speeds, gyro, compass_l)
        if logging:
            self._log_positions()
            self._append_log(k, speeds, gyro, compass_l, current)

    def _run_firmware(self, k: int, speeds: np.ndarray, gyro: np.ndarray,
                      compass: list[float] | None) -> None:
        """The firmware robots' control period: readings into each batch's C arrays,
        one ``rc_loop_step_batch`` call, voltages (and log values) out.

        Commands are written to the batch when set (:meth:`command`); a robot with
        faults or a lost radio takes the per-robot path of the Python robots (faults
        between its sensors and its controller, its link asked every period)."""
        compass_due = compass is not None
        if compass_due:
            self._log_compass[:] = compass
        for precision, batch in self._firmware.items():
            robots = self._firmware_robots[precision]
            rows = self._firmware_index[precision]
            kernels.firmware_inputs(speeds, gyro, self._log_compass, compass_due, rows,
                                    batch.wheel_mps, batch.gyro_rad_s, batch.compass_rad,
                                    batch.has_wheels, batch.has_gyro, batch.has_compass,
                                    batch.has_command, batch.commanded)
            if self._firmware_special:
                self._firmware_special_rows(k, batch, robots, speeds, gyro, compass)
            batch.step()
            kernels.firmware_outputs(rows, batch.voltages_v, batch.speeds_mps,
                                     batch.log_heading_rad, batch.log_vx_mps, batch.log_vy_mps,
                                     batch.log_command_heading_rad, self._voltage,
                                     self._log_setp, self._log_misc, self.log_enabled)

    def _firmware_special_rows(self, k: int, batch: FirmwareBatch, robots: list[_Robot],
                               speeds: np.ndarray, gyro: np.ndarray,
                               compass: list[float] | None) -> None:
        """Firmware robots with faults or a lost radio: faults between their sensors and
        controller (logged as received), their link asked for a command."""
        from sim2d.firmware import set_sample_row

        nw = self._nw
        for j, r in enumerate(robots):
            if r.faults is None and not r.radio.lost:
                continue
            i = r.index
            if r.faults is not None:  # as the Python robots: faults between sensors
                sample = r.faults.sample(k, SensorSample(  # and controller, logged
                    tuple(speeds[i].tolist()), float(gyro[i]),  # as received
                    None if compass is None else compass[i]))
                set_sample_row(batch.samples, j, sample, nw)
                speeds[i], gyro[i] = sample.wheel_speeds_mps, sample.gyro_rad_s
                if compass is not None:
                    compass[i] = sample.compass_rad
                r.faults.push_velocity(k, self._bodyv[i], r.body.mass, r.body.moment)
            batch.has_command[j] = r.link.latest_command() is not None

    def _append_log(self, k: int, speeds: np.ndarray, gyro: np.ndarray,
                    compass: list[float] | None, current: np.ndarray) -> None:
        """One control period's row for every robot (see :class:`RobotLog`)."""
        block = np.zeros((self._n, self._log_width))
        if compass is None:
            self._log_compass.fill(np.nan)
        else:
            self._log_compass[:] = compass
        kernels.fill_log_block(block, k, self._log_pos, self._angle, self._log_misc, speeds,
                               gyro, self._log_compass, self._log_setp, self._voltage, current,
                               self._wheel, self._geom, self._bodyv)
        self._log_blocks.append(block)

    def _ball_interactions(self, k: int) -> None:
        """Kickers and dribblers acting on the ball this tick."""
        ball = self._ball_body
        assert ball is not None
        bx, by = ball.position
        for r in self._robots:
            if r.kick_speed_mps <= 0.0 and not r.dribbler_on:
                continue
            rx, ry = r.body.position
            kicked = actuate_ball(r.spec.chassis, self.ball_params, (rx, ry),
                                  float(self._angle[r.index]), self._bodyv[r.index], (bx, by),
                                  self._ball_vel[0], self._ball_spin[0], r.kick_speed_mps,
                                  r.dribbler_on, DT_S)
            if kicked is not None:
                self._events.append(Event(k, tick_time_s(k), "kick", r.name, "ball", kicked))
                r.kick_speed_mps = 0.0

    def _on_contact_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space,
                          data: object) -> None:
        """Note two shapes touching for the first time (pymunk's begin callback).

        The contact becomes an event in :meth:`_record_contacts`, after the step,
        when its impulse is known. Only first contacts reach Python; a contact that
        lasts costs nothing per tick.
        """
        self._contacts.append(arbiter)

    def _record_contacts(self, k: int) -> None:
        """Every first contact of the step just taken whose total impulse reaches
        ``_COLLISION_EVENT_MIN_IMPULSE_NS`` becomes a collision event at tick ``k``.

        The order is the solver's (pymunk adds arbiters to the step's list in the
        order it calls begin), and the impulse is the one the post-solve phase
        reports (nothing changes an arbiter's accumulated impulses between the
        solver and the next step), so the events are those a post-solve callback
        would record.
        """
        t = tick_time_s(k)
        names = self._names
        for arbiter in self._contacts:
            impulse = arbiter.total_impulse.length
            if impulse < _COLLISION_EVENT_MIN_IMPULSE_NS:
                continue
            a, b = arbiter.shapes
            na = names.get(a.body.id, "wall")
            nb = names.get(b.body.id, "wall")
            self._events.append(Event(k, t, "collision", na, nb, float(impulse)))
        self._contacts.clear()

    def _on_post_solve(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        """Snapshots written before contacts were read after the step name this
        callback; :meth:`__setstate__` replaces it with :meth:`_on_contact_begin`."""
        if arbiter.is_first_contact:
            self._contacts.append(arbiter)


__all__ = ["DT_S", "TEAMS", "SensorSuite", "World"]
