import pytest

from robot_ctrl import EstimatorConfig, HeadingController, MotionCommand, RobotParams, SensorSample
from robot_ctrl.runtime import ControlLoop


class FakeHardware:
    def __init__(self):
        self.written = []

    def read_sensors(self):
        return SensorSample((0.0,) * 4, 0.0, None)

    def write_voltages(self, voltages_v):
        self.written.append(voltages_v)


class ScriptedLink:
    def __init__(self, commands):
        self.commands = list(commands)

    def latest_command(self):
        return self.commands.pop(0) if self.commands else None


class FakeTime:
    """A clock that advances by the sleeps and by a scripted work time per step."""

    def __init__(self, work_s):
        self.t = 0.0
        self.work_s = list(work_s)
        self.calls = 0

    def clock(self):
        return self.t

    def sleep(self, s):
        assert s >= 0.0
        self.t += s


def _loop(link, fake, timeout=0.25):
    ctrl = HeadingController("fusion", RobotParams(), EstimatorConfig(), dt_s=1 / 140)
    hw = FakeHardware()
    loop = ControlLoop(ctrl, hw, link, command_timeout_s=timeout, clock=fake.clock,
                       sleep=fake.sleep)
    return loop, hw


def test_watchdog_stops_the_robot_after_timeout():
    period = 1 / 140
    link = ScriptedLink([MotionCommand(0.0, 1.0, 0.0)])
    loop, _ = _loop(link, FakeTime([]))
    t = 0.0
    for _ in range(int(0.2 / period)):
        loop.step_once(t)
        t += period
    assert loop.controller.command.vy_mps == 1.0 and loop.watchdog_stops == 0
    for _ in range(20):
        loop.step_once(t)
        t += period
    assert loop.controller.command.vy_mps == 0.0
    assert loop.watchdog_stops > 0


def test_run_keeps_the_period_and_counts_overruns():
    fake = FakeTime([])
    period = 1 / 140

    class SlowLink(ScriptedLink):
        def latest_command(self):
            # every 10th step takes 2.5 periods of work
            fake.calls += 1
            if fake.calls % 10 == 0:
                fake.t += 2.5 * period
            return MotionCommand(0.0, 0.0, 0.0)

    loop, hw = _loop(SlowLink([]), fake)
    stats = loop.run(max_steps=100)
    assert stats.steps == 100 and len(hw.written) == 100
    assert stats.overruns == 10
    assert stats.worst_step_s == pytest.approx(2.5 * period)
    # Deadlines stay on the k·period grid (no drift).
    assert fake.t / period == pytest.approx(round(fake.t / period), abs=1e-6)


def test_bad_loop_parameters():
    with pytest.raises(ValueError, match="period_s"):
        ControlLoop(None, None, None, period_s=0.0)  # type: ignore[arg-type]
