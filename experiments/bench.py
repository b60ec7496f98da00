"""Benchmarks behind ``smallsize bench``: medians of repeated timed runs."""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass

from robot_ctrl import (
    MODES,
    EstimatorConfig,
    HeadingController,
    MotionCommand,
    RobotParams,
    SensorSample,
)
from sim2d.clock import COMPASS_PERIOD_TICKS, CONTROL_PERIOD_TICKS, Periodic

CONTROL_BUDGET_US = 1e6 / 140.0


@dataclass(frozen=True)
class ControlBench:
    """Median cost of one ``HeadingController.step`` per mode, µs."""

    step_us: dict[str, float]
    budget_us: float = CONTROL_BUDGET_US


def _samples(n: int) -> list[SensorSample]:
    """A turning robot's readings: a compass sample every 7th period (20 Hz of 140 Hz)."""
    compass_due = Periodic(COMPASS_PERIOD_TICKS // CONTROL_PERIOD_TICKS)  # in control periods
    out = []
    for k in range(n):
        t = k / 140.0
        w = 2.0 * math.sin(0.5 * t)
        wheels = tuple(0.08 * w + 0.3 * math.sin(t + i) for i in range(4))
        compass = math.atan2(math.sin(0.3 * t), math.cos(0.3 * t)) if compass_due.fires(k) else None
        out.append(SensorSample(wheel_speeds_mps=wheels, gyro_rad_s=w, compass_rad=compass))
    return out


def bench_control(steps: int = 1400, repeats: int = 15) -> ControlBench:
    """Time ``steps`` controller steps ``repeats`` times per mode; report medians in µs."""
    samples = _samples(steps)
    command = MotionCommand(vx_mps=0.3, vy_mps=0.5, heading_rad=1.0)
    result: dict[str, float] = {}
    for mode in MODES:
        ctrl = HeadingController(mode, RobotParams(), EstimatorConfig(), dt_s=1.0 / 140.0)
        for s in samples[:100]:  # warm up
            ctrl.step(s, command)
        per_step = []
        for _ in range(repeats):
            ctrl.reset(0.0)
            step = ctrl.step
            t0 = time.perf_counter()
            for s in samples:
                step(s, command)
            per_step.append((time.perf_counter() - t0) / steps * 1e6)
        result[mode] = statistics.median(per_step)
    return ControlBench(step_us=result)


SCALING_ROBOTS = (1, 2, 6, 12, 22)
"""Robots per world of the scaling series (22: Division A, 11 v 11)."""


@dataclass(frozen=True)
class ScalingPoint:
    """One world size of the scaling series: its real-time factor with sensors,
    controllers and logging, and pymunk alone stepping the same bodies, same run."""

    robots: int
    rtf: float
    reference_pymunk_rtf: float

    @property
    def ratio(self) -> float:
        """Real-time factor over pymunk alone's (1 would be no cost beyond pymunk)."""
        return self.rtf / self.reference_pymunk_rtf


@dataclass(frozen=True)
class SimBench:
    """Real-time factors (simulated seconds per wall second), medians of repeats.

    ``controller`` is what the robots' controllers run on in the headline figures:
    "firmware" (the C99 controller, double build, bit-identical to the Python run,
    stepped for all robots in one call per control period) or "python". The
    ``*_python`` and ``*_firmware`` figures are the same worlds with the other kind,
    side by side; firmware figures are ``None`` without the compiled controller.
    ``reference_pymunk_rtf`` is the same-run reference: pymunk alone stepping the
    12-robot world's bodies at 840 Hz (no sensors, motors or controllers), so
    figures compare across machines. ``rtf_push_12_robots``: twelve robots driving
    into the wall and into each other for 10 s (about 17 touching pairs every tick),
    with ``reference_push_pymunk_rtf`` its pymunk alone. ``scaling``: real-time
    factor against robots per world (Division B up to 12, Division A for 22).
    """

    controller: str
    rtf_single: float
    rtf_single_python: float
    rtf_12_robots: float
    rtf_12_robots_python: float
    rtf_12_robots_firmware: float | None
    rtf_push_12_robots: float
    reference_pymunk_rtf: float
    reference_push_pymunk_rtf: float
    scaling: tuple[ScalingPoint, ...]

    @property
    def firmware_speedup(self) -> float | None:
        """12-robot real-time factor with firmware over the same with Python."""
        if self.rtf_12_robots_firmware is None:
            return None
        return self.rtf_12_robots_firmware / self.rtf_12_robots_python


def _single_robot_world(controller: str = "python"):
    from sim2d import Field, World

    world = World(Field.lab(), seed=1)
    world.add_robot("blue", 0, -2.0, 0.0, 0.0, mode="fusion", controller=controller)
    world.command("blue", 0, MotionCommand(vx_mps=0.1, vy_mps=0.3, heading_rad=1.0))
    return world


def _twelve_robot_world(controller: str = "python"):
    return _scaling_world(12, controller)


def _scaling_world(robots: int, controller: str = "python"):
    """``robots`` robots (both teams, blue first) and a rolling ball, each robot driving
    and turning: Division B up to 12 robots (the 12-robot world of every earlier
    figure), Division A beyond. Robot ``i`` of a team stands at
    ``x = ±(0.6 + 0.6·(i mod 6) + 0.3·(i div 6))``, ``y = 0.9·((i mod 3) − 1) ± 2.4·(i div 6)``."""
    from sim2d import Field, World

    world = World(Field.division_b() if robots <= 12 else Field.division_a(), seed=2)
    counts = {"blue": (robots + 1) // 2, "yellow": robots // 2}
    for team, side in (("blue", -1.0), ("yellow", 1.0)):
        for i in range(counts[team]):
            col, row = i % 6, i // 6
            x = side * (0.6 + 0.6 * col + 0.3 * row)
            y = 0.9 * ((col % 3) - 1) + (2.4 if side < 0 else -2.4) * row
            world.add_robot(team, i, x, y, 0.0, mode="fusion", controller=controller)
            world.command(team, i, MotionCommand(0.3 * math.sin(i), 0.6, 0.5 * i - 1.0))
    world.add_ball(0.0, 0.0, 1.5, 0.7)
    return world


def _pushing_world(controller: str = "python"):
    """Twelve robots in two staggered rows facing the +y wall of Division B, all driving
    forward at 1 m/s with a little sideways drift: the front row pushes into the wall,
    the back row into the front row, neighbours rub (≈ 17 touching pairs per tick)."""
    from sim2d import Field, World

    field = Field.division_b()
    wall_y = field.half_width_m + field.boundary_width_m - 0.005
    world = World(field, seed=5)
    for row, team in enumerate(("blue", "yellow")):
        for i in range(6):
            x = -1.15 + 0.2 * i + 0.1 * row
            y = wall_y - 0.1 - 0.2 * row
            world.add_robot(team, i, x, y, math.pi / 2, mode="fusion", controller=controller)
            world.command(team, i, MotionCommand(0.2 if i % 2 else -0.2, 1.0, math.pi / 2))
    return world


def _pymunk_reference(make_world, sim_s: float, repeats: int) -> float:
    """pymunk alone: a world's space (bodies, shapes, walls) stepped at 840 Hz with
    nothing else, s simulated per s of wall time."""
    from sim2d.clock import DT_S

    rates = []
    for _ in range(repeats):
        world = make_world()
        world.run_for(0.2)
        space = world.space
        ticks = round(sim_s / DT_S)
        t0 = time.perf_counter()
        for _ in range(ticks):
            space.step(DT_S)
        rates.append(sim_s / (time.perf_counter() - t0))
    return statistics.median(rates)


def bench_sim(sim_s: float = 5.0, repeats: int = 5, controller: str | None = None,
              scaling: bool = True) -> SimBench:
    """Real-time factors of one robot on the lab floor, of 12 robots and a ball on
    Division B (sensors, controllers and logging running) with firmware and with
    Python controllers, of 12 robots pushing for 10 s, and the scaling series, each
    with its pymunk-alone reference. ``controller`` is the headline's kind: None picks
    "firmware" when its compiled controller loads, else "python"."""
    fw = _firmware_available()
    if controller is None:
        controller = "firmware" if fw else "python"
    if controller not in ("firmware", "python"):
        raise ValueError(f"controller: must be 'firmware' or 'python', got {controller!r}")
    if controller == "firmware" and not fw:
        raise ValueError("controller: the firmware controller cannot be loaded here")
    py12 = _rtf(lambda: _twelve_robot_world("python"), sim_s, repeats)
    fw12 = _rtf(lambda: _twelve_robot_world("firmware"), sim_s, repeats) if fw else None
    py1 = _rtf(lambda: _single_robot_world("python"), sim_s, repeats)
    single = py1 if controller == "python" else _rtf(
        lambda: _single_robot_world(controller), sim_s, repeats)
    push_s = 2.0 * sim_s
    push = _rtf(lambda: _pushing_world(controller), push_s, repeats)
    points = []
    if scaling:
        for n in SCALING_ROBOTS:
            points.append(ScalingPoint(
                n, _rtf(lambda n=n: _scaling_world(n, controller), sim_s, repeats),
                _pymunk_reference(lambda n=n: _scaling_world(n), sim_s, repeats)))
    return SimBench(controller=controller, rtf_single=single, rtf_single_python=py1,
                    rtf_12_robots=fw12 if controller == "firmware" else py12,
                    rtf_12_robots_python=py12, rtf_12_robots_firmware=fw12,
                    rtf_push_12_robots=push,
                    reference_pymunk_rtf=_pymunk_reference(_twelve_robot_world, sim_s,
                                                           repeats),
                    reference_push_pymunk_rtf=_pymunk_reference(_pushing_world, push_s,
                                                                repeats),
                    scaling=tuple(points))


def _firmware_available() -> bool:
    """Whether the firmware controller (double build) loads in this environment."""
    from sim2d.firmware import FirmwareBatch

    try:
        FirmwareBatch("double")
    except (OSError, RuntimeError, ImportError, ValueError):
        return False
    return True


def _rtf(make_world, sim_s: float, repeats: int) -> float:
    rates = []
    for _ in range(repeats):
        world = make_world()
        world.run_for(0.2)  # warm up (compiled kernels, caches)
        t0 = time.perf_counter()
        world.run_for(sim_s)
        rates.append(sim_s / (time.perf_counter() - t0))
    return statistics.median(rates)


def benchmark_scene() -> tuple[object, list, list]:
    """The benchmark scene of the camera and vision benchmarks: the default lab camera,
    twelve robots (both teams, IDs 0–5, scattered, all headings) and a ball."""
    from sim2d import Field
    from sim2d.camera import BallView, CameraParams, FrameRenderer, RobotView

    params = CameraParams()
    renderer = FrameRenderer(params.calibration(), Field.lab(), seed=3)
    robots = [RobotView("blue" if k < 6 else "yellow", k % 6, -2.0 + 0.8 * (k % 6),
                        -0.9 + 1.8 * (k // 6) + 0.2 * math.sin(k), 0.9 * k) for k in range(12)]
    balls = [BallView(0.35, -0.1)]
    return renderer, robots, balls


def bench_render(frames: int = 200, repeats: int = 5) -> float:
    """Frames per second of the camera renderer: 12 robots and a ball at 780 × 580."""
    renderer, robots, balls = benchmark_scene()
    renderer.render(robots, balls)  # compile and warm caches
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(frames):
            renderer.render(robots, balls)
        rates.append(frames / (time.perf_counter() - t0))
    return statistics.median(rates)
