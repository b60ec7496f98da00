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


@dataclass(frozen=True)
class SimBench:
    """Real-time factors (simulated seconds per wall second), medians of repeats.

    ``rtf_12_robots_firmware`` is the 12-robot world with every controller the C99
    firmware (double build, bit-identical to the Python run), stepped in one call per
    control period; ``None`` without a C compiler. ``reference_pymunk_rtf`` is the
    same-run reference: pymunk alone stepping the 12-robot world's bodies at 840 Hz
    (no sensors, motors or controllers), so figures compare across machines.
    """

    rtf_single: float
    rtf_12_robots: float
    rtf_12_robots_firmware: float | None
    reference_pymunk_rtf: float

    @property
    def firmware_speedup(self) -> float | None:
        """12-robot real-time factor with firmware over the same with Python."""
        if self.rtf_12_robots_firmware is None:
            return None
        return self.rtf_12_robots_firmware / self.rtf_12_robots


def _single_robot_world(controller: str = "python"):
    from sim2d import Field, World

    world = World(Field.lab(), seed=1)
    world.add_robot("blue", 0, -2.0, 0.0, 0.0, mode="fusion", controller=controller)
    world.command("blue", 0, MotionCommand(vx_mps=0.1, vy_mps=0.3, heading_rad=1.0))
    return world


def _twelve_robot_world(controller: str = "python"):
    from sim2d import Field, World

    world = World(Field.division_b(), seed=2)
    for team, side in (("blue", -1.0), ("yellow", 1.0)):
        for i in range(6):
            world.add_robot(team, i, side * (0.6 + 0.6 * i), 0.9 * ((i % 3) - 1), 0.0,
                            mode="fusion", controller=controller)
            world.command(team, i, MotionCommand(0.3 * math.sin(i), 0.6, 0.5 * i - 1.0))
    world.add_ball(0.0, 0.0, 1.5, 0.7)
    return world


def _pymunk_reference(sim_s: float, repeats: int) -> float:
    """pymunk alone: the 12-robot world's space (bodies, shapes, walls) stepped at
    840 Hz with nothing else, s simulated per s of wall time."""
    from sim2d.clock import DT_S

    rates = []
    for _ in range(repeats):
        world = _twelve_robot_world()
        world.run_for(0.2)
        space = world.space
        ticks = round(sim_s / DT_S)
        t0 = time.perf_counter()
        for _ in range(ticks):
            space.step(DT_S)
        rates.append(sim_s / (time.perf_counter() - t0))
    return statistics.median(rates)


def bench_sim(sim_s: float = 5.0, repeats: int = 5, firmware: bool = True) -> SimBench:
    """Real-time factor of one robot on the lab floor and of 12 robots and a ball on
    Division B, sensors and controllers running — with Python controllers and, side by
    side, with the firmware's (when a C compiler is there and ``firmware``)."""
    from sim2d.firmware import find_compiler

    rtf_fw = None
    if firmware and find_compiler() is not None:
        rtf_fw = _rtf(lambda: _twelve_robot_world("firmware"), sim_s, repeats)
    return SimBench(rtf_single=_rtf(_single_robot_world, sim_s, repeats),
                    rtf_12_robots=_rtf(_twelve_robot_world, sim_s, repeats),
                    rtf_12_robots_firmware=rtf_fw,
                    reference_pymunk_rtf=_pymunk_reference(sim_s, repeats))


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
