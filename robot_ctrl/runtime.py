"""Deployment: the fixed-rate loop around :class:`HeadingController`.

This is the only module of ``robot_ctrl`` that reads a clock. A team
implements :class:`RobotHardware` for its drivers (encoders, gyro, compass,
motor drivers) and :class:`CommandLink` for its radio, and runs
:meth:`ControlLoop.run` on the robot computer::

    loop = ControlLoop(HeadingController("fusion", params, config), hardware, radio)
    loop.run()

The simulator drives the same controller through the same protocol, calling
:meth:`ControlLoop.step_once` with its own tick-based time instead of the
wall clock.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from robot_ctrl.controller import HeadingController
from robot_ctrl.types import MotionCommand, SensorSample, WheelCommand


class RobotHardware(Protocol):
    """What the loop needs from the robot's drivers."""

    def read_sensors(self) -> SensorSample:
        """Latest encoder speeds (m/s), gyro rate (rad/s) and, when a new one
        arrived since the last read, compass heading (world frame, rad)."""
        ...

    def write_voltages(self, voltages_v: tuple[float, ...]) -> None:
        """Apply motor terminal voltages, V, one per wheel."""
        ...


class CommandLink(Protocol):
    """The radio: the newest motion command received since the last call."""

    def latest_command(self) -> MotionCommand | None:
        """The newest command since the previous call, or None if none arrived."""
        ...


@dataclass(frozen=True)
class LoopStats:
    """What a run of the loop did.

    Attributes:
        steps: control periods executed.
        overruns: periods whose work took longer than the period.
        worst_step_s: longest work time of one period, s.
        watchdog_stops: periods in which the command had timed out.
    """

    steps: int
    overruns: int
    worst_step_s: float
    watchdog_stops: int


class ControlLoop:
    """Fixed-rate loop: read sensors, take the newest command, step, write voltages.

    If no command has arrived for ``command_timeout_s`` the robot stops
    translating and holds its present heading (a lost radio must not leave a
    robot driving).

    Args:
        controller: the heading controller.
        hardware: sensor and motor drivers.
        link: where commands come from.
        period_s: loop period, s (default 1/140 s, the paper's loop).
        command_timeout_s: watchdog on the command link, s.
        clock: monotonic clock in seconds (injectable for tests).
        sleep: sleep function in seconds (injectable for tests).
    """

    def __init__(self, controller: HeadingController, hardware: RobotHardware,
                 link: CommandLink, period_s: float = 1.0 / 140.0,
                 command_timeout_s: float = 0.25,
                 clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        if not period_s > 0:
            raise ValueError(f"period_s: must be > 0, got {period_s!r}")
        if not command_timeout_s > 0:
            raise ValueError(f"command_timeout_s: must be > 0, got {command_timeout_s!r}")
        self.controller = controller
        self.hardware = hardware
        self.link = link
        self.period_s = period_s
        self.command_timeout_s = command_timeout_s
        self._clock = clock
        self._sleep = sleep
        self._last_command_s: float | None = None
        self._stopped = False
        self.steps = 0
        self.overruns = 0
        self.worst_step_s = 0.0
        self.watchdog_stops = 0

    def step_once(self, now_s: float) -> WheelCommand:
        """One period's work at time ``now_s`` (s, any monotonic origin)."""
        command = self.link.latest_command()
        if command is not None:
            self._last_command_s = now_s
            self._stopped = False
        elif (self._last_command_s is None
              or now_s - self._last_command_s > self.command_timeout_s):
            self.watchdog_stops += 1
            if not self._stopped:
                ctrl = self.controller
                command = MotionCommand(0.0, 0.0, ctrl.heading_rad)
                self._stopped = True
        out = self.controller.step(self.hardware.read_sensors(), command)
        self.hardware.write_voltages(out.voltages_v)
        self.steps += 1
        return out

    def run(self, max_steps: int | None = None,
            should_stop: Callable[[], bool] = lambda: False) -> LoopStats:
        """Run at the fixed period until ``max_steps`` or ``should_stop()``.

        Deadlines are ``start + k·period`` (no drift); a period whose work
        overruns is counted and the loop skips ahead to the next deadline
        instead of bursting to catch up.
        """
        start = self._clock()
        slot = 0  # index of the period deadline on the start + k·period grid
        done = 0
        while (max_steps is None or done < max_steps) and not should_stop():
            t0 = self._clock()
            self.step_once(t0)
            done += 1
            now = self._clock()
            self.worst_step_s = max(self.worst_step_s, now - t0)
            slot += 1
            deadline = start + slot * self.period_s
            if now > deadline:
                self.overruns += 1
                slot = int((now - start) / self.period_s) + 1
                deadline = start + slot * self.period_s
            self._sleep(max(0.0, deadline - now))
        return self.stats

    @property
    def stats(self) -> LoopStats:
        """Counters so far."""
        return LoopStats(self.steps, self.overruns, self.worst_step_s, self.watchdog_stops)
