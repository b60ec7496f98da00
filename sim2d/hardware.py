"""The simulator's side of :mod:`robot_ctrl.runtime`: drivers and radio of a simulated robot.

The world fills :class:`SimHardware` with each control period's sensor
sample and reads the voltages the controller wrote; :class:`SimRadio` plays
the team AI's radio, which sends the latest command every period.
"""

from __future__ import annotations

from robot_ctrl import MotionCommand, SensorSample


class SimHardware:
    """:class:`robot_ctrl.runtime.RobotHardware` backed by the simulator's sensor models."""

    def __init__(self, wheel_count: int) -> None:
        self.sample = SensorSample((0.0,) * wheel_count, 0.0, None)
        self.voltages_v: tuple[float, ...] = (0.0,) * wheel_count

    def read_sensors(self) -> SensorSample:
        """The sample the world prepared for this control period."""
        return self.sample

    def write_voltages(self, voltages_v: tuple[float, ...]) -> None:
        """Keep the voltages; the world applies them until the next period."""
        self.voltages_v = voltages_v


class SimRadio:
    """:class:`robot_ctrl.runtime.CommandLink` of a team AI that sends every period.

    ``lost`` models a radio failure: nothing arrives, and the robot's
    watchdog stops it.
    """

    def __init__(self) -> None:
        self.command: MotionCommand | None = None
        self.lost = False

    def latest_command(self) -> MotionCommand | None:
        """The AI's current command, re-sent every period (None if lost or never sent)."""
        return None if self.lost else self.command
