"""``smallsize bench firmware``: what the float32 step costs on a Cortex-M4 and on the host.

One recorded stimulus per mode (:func:`record_stimulus`: the Python reference
``HeadingController`` closes the loop around a seeded kinematic robot; turns,
translations, 20 Hz compass samples, NaN and missing readings, gyro saturation in
collision spins, compass gaps, non-finite commands, resets) is replayed

* on the emulated Cortex-M4 (:class:`experiments.firmware_target.BenchEmulator`):
  instructions per ``rc_step`` (median, max), the cycle estimate from the
  instruction mix, stack high-water mark, and the step's outputs and state;
* on the host float32 build (cffi): the same outputs and state, bit for bit
  (:func:`first_difference`);
* on the host through :class:`sim2d.firmware.FirmwareController`, through a bare
  cffi ``lib.rc_step`` call on samples packed beforehand, and through the batched
  ``rc_step_batch`` (12 robots), timed: medians of repeats, µs.

A same-run reference (a plain Python loop of float multiplications and the Python
``HeadingController`` step) lets the host timings be compared across machines.
"""

from __future__ import annotations

import math
import random
import statistics
import struct
import tempfile
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from robot_ctrl import (
    ControllerConfig,
    EstimatorConfig,
    HeadingController,
    MotionCommand,
    OmniKinematics,
    SensorSample,
    wrap,
)
from robot_ctrl.c.config import MODES, firmware_constants

DT_S = 1.0 / 140.0
"""Control period, s (140 Hz)."""
COMPASS_EVERY = 7
"""A compass sample every 7th period: 20 Hz."""
STRATEGY_EVERY = 14
"""The team AI repeats its command every 14th period: 10 Hz."""
BATCH_ROBOTS = 12
"""Robots per rc_step_batch call: two teams of six (Division B)."""

BENCH_CONFIG = ControllerConfig(
    estimator=EstimatorConfig(compass_deviation=(0.004, 0.003, 0.02, 0.012, -0.002)))
"""The default robot with compass deviation harmonics, as after a compass calibration:
every compass sample then costs the four sines and cosines of the correction."""


@dataclass(frozen=True)
class BenchStep:
    """One period of the stimulus: an optional reset, the readings and the command."""

    reset_rad: float | None
    sample: SensorSample
    command: MotionCommand | None


@dataclass(frozen=True)
class Stimulus:
    """A recorded stimulus for one mode, and how often each event was injected."""

    mode: str
    steps: tuple[BenchStep, ...]
    events: dict[str, int] = field(default_factory=dict)


def _segment_command(rng: random.Random, events: Counter[str]) -> MotionCommand:
    kind = rng.choice(("turn", "turn", "translate", "combined", "stop", "pi"))
    events["segment_" + kind] += 1
    vx = vy = 0.0
    target = 0.0
    if kind == "turn":
        target = rng.uniform(-math.pi, math.pi)
    elif kind == "translate":
        vx, vy = rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)
    elif kind == "combined":
        vx, vy = rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)
        target = rng.uniform(-math.pi, math.pi)
    elif kind == "pi":
        target = rng.choice((math.pi, -math.pi))
    return MotionCommand(vx, vy, target)


def record_stimulus(mode: str, seconds: float = 60.0, seed: int = 1,
                    config: ControllerConfig = BENCH_CONFIG) -> Stimulus:
    """Record a closed-loop stimulus for ``mode`` (seeded; nothing is read from disk).

    The plant: each wheel follows its setpoint with a first-order lag
    (m[k+1] = m[k] + 0.35 (m*[k] - m[k])); the as-built robot has R 3 % larger and
    wheels 2 % smaller than nominal; the heading integrates its yaw rate
    (theta[k+1] = theta[k] + dt omega[k]). Sensors: gyro = 1.004 omega + bias (random
    walk) + noise, clipped at the gyro's range; encoders quantised to counts;
    compass every 7th period, theta + deviation + noise, 0.1 degree steps.
    Injected per period: gyro missing 0.4 %, NaN 0.3 %; wheels missing 0.4 %, one
    NaN 0.3 %, one beyond the plausible limit 0.2 %; compass NaN 1 % of samples,
    gaps of 0.5-3 s; slip (about every 6 s; half of them collision spins at
    5.5-8 rad/s, beyond a 5.2 rad/s gyro); commands: a new segment (turn,
    translation, both, stop, +-pi) every 1.5-5 s, repeated at 10 Hz, 1 % of
    repeats non-finite; a reset to the true heading about every 20 s.
    """
    if mode not in MODES:
        raise ValueError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
    robot, est = config.robot, config.estimator
    ref = HeadingController(mode, robot, est, DT_S, config.gains)
    rng = random.Random(seed)
    n = robot.wheel_count
    true_kin = OmniKinematics(robot.wheel_angles_deg,
                              tuple(1.03 * d for d in robot.wheel_distances_m))
    m_per_count = (2.0 * math.pi * robot.wheel_radius_m
                   / (robot.encoder_counts_per_rev * robot.gear_ratio))
    gyro_range = est.gyro_range_rad_s
    wheels = [0.0] * n
    setpoints = [0.0] * n
    theta = 0.0
    bias = rng.gauss(0.0, 0.005)
    slip_left = gap_left = segment_left = 0
    slip_factor = spin = 0.0
    command = MotionCommand(0.0, 0.0, 0.0)
    events: Counter[str] = Counter()
    steps: list[BenchStep] = []
    for k in range(round(seconds / DT_S)):
        reset = None
        if k > 0 and rng.random() < 1.0 / 2800:
            reset = wrap(theta)
            events["reset"] += 1
            ref.reset(reset)
        # the plant
        if slip_left == 0 and rng.random() < 1.0 / 840:
            slip_left, slip_factor = rng.randint(40, 140), rng.uniform(0.2, 0.7)
            spin = rng.uniform(-1.5, 1.5)
            events["slip"] += 1
            if rng.random() < 0.5:
                spin = rng.choice((-1.0, 1.0)) * rng.uniform(5.5, 8.0)
                slip_left = rng.randint(15, 40)
                events["spin"] += 1
        for i in range(n):
            wheels[i] += 0.35 * (setpoints[i] - wheels[i])
        _, _, omega = true_kin.body_velocity([0.98 * w for w in wheels])
        if slip_left > 0:
            slip_left -= 1
            omega = slip_factor * omega + spin
        theta += omega * DT_S
        # the sensors
        bias += rng.gauss(0.0, 2e-5)
        r = rng.random()
        gyro: float | None
        if r < 0.004:
            gyro = None
            events["gyro_missing"] += 1
        elif r < 0.007:
            gyro = math.nan
            events["gyro_nan"] += 1
        else:
            gyro = 1.004 * omega + bias + rng.gauss(0.0, 0.012)
            if abs(gyro) >= gyro_range:
                gyro = math.copysign(gyro_range, gyro)
                events["gyro_saturated"] += 1
        speeds: list[float | None] | None = [round(w * DT_S / m_per_count) * m_per_count / DT_S
                                             for w in wheels]
        r = rng.random()
        if r < 0.004:
            speeds = None
            events["wheels_missing"] += 1
        elif r < 0.007:
            speeds[rng.randrange(n)] = math.nan  # type: ignore[index]
            events["wheel_nan"] += 1
        elif r < 0.009:
            speeds[rng.randrange(n)] = rng.choice((-1.0, 1.0)) * 12.0  # type: ignore[index]
            events["wheel_over_limit"] += 1
        compass: float | None = None
        if gap_left > 0:
            gap_left -= 1
        elif rng.random() < 1.0 / 2800:
            gap_left = rng.randint(70, 420)
            events["compass_gap"] += 1
        elif k % COMPASS_EVERY == 0:
            if rng.random() < 0.01:
                compass = math.nan
                events["compass_nan"] += 1
            else:
                value = (theta + 0.02 * math.sin(theta) + 0.012 * math.cos(2.0 * theta)
                         + rng.gauss(0.0, 0.004))
                step = math.radians(0.1)
                compass = round(wrap(value) / step) * step
                events["compass_sample"] += 1
        sample = SensorSample(None if speeds is None else tuple(speeds), gyro, compass)
        # the team AI
        cmd: MotionCommand | None = None
        if segment_left <= 0:
            segment_left = rng.randint(210, 700)
            command = _segment_command(rng, events)
            cmd = command
        else:
            segment_left -= 1
            if k % STRATEGY_EVERY == 0:
                cmd = command
                if rng.random() < 0.01:
                    cmd = MotionCommand(math.nan, command.vy_mps, command.heading_rad)
                    events["command_nonfinite"] += 1
        out = ref.step(sample, cmd)
        setpoints = list(out.speeds_mps)
        steps.append(BenchStep(reset, sample, cmd))
    return Stimulus(mode, tuple(steps), dict(events))


# ------------------------------------------------------------------ host and target runs


def pack_steps(built: Any, stimulus: Stimulus, wheel_count: int) -> list[Any]:
    """The stimulus as :class:`~experiments.firmware_target.StepInput` (rc_sample and
    rc_command bytes of the host build ``built``, a :class:`sim2d.firmware.FirmwareLibrary`)."""
    from experiments.firmware_target import StepInput
    from sim2d.firmware import set_command, set_sample

    ffi = built.ffi
    sample = ffi.new("rc_sample *")
    command = ffi.new("rc_command *")
    packed = []
    for step in stimulus.steps:
        ffi.buffer(sample)[:] = bytes(ffi.sizeof("rc_sample"))
        set_sample(sample, step.sample, wheel_count)
        cmd = None
        if step.command is not None:
            set_command(command, step.command)
            cmd = bytes(ffi.buffer(command))
        packed.append(StepInput(bytes(ffi.buffer(sample)), cmd, step.reset_rad))
    return packed


@dataclass(frozen=True)
class HostStep:
    """One host period: the bytes of rc_output and rc_state, and the reset's status."""

    output: bytes
    state: bytes
    reset_status: int


def run_host(built: Any, mode: str, config: ControllerConfig, steps: Sequence[Any]
             ) -> list[HostStep]:
    """Replay packed steps on a host build (same calls as the harness's BENCH_OP_RUN)."""
    from sim2d.firmware import fill_params

    ffi, lib = built.ffi, built.lib
    params = fill_params(built, firmware_constants(config, DT_S))
    state = ffi.new("rc_state *")
    out = ffi.new("rc_output *")
    if lib.rc_init(state, params, MODES[mode]) != lib.RC_OK:
        raise ValueError("rc_init refused the configuration")
    sample = ffi.new("rc_sample *")
    command = ffi.new("rc_command *")
    results = []
    for step in steps:
        status = lib.RC_OK
        if step.reset_rad is not None:
            status = lib.rc_reset(state, params, step.reset_rad)
        ffi.buffer(sample)[:] = step.sample
        cmd = ffi.NULL
        if step.command is not None:
            ffi.buffer(command)[:] = step.command
            cmd = command
        lib.rc_step(state, params, sample, cmd, out)
        results.append(HostStep(bytes(ffi.buffer(out)), bytes(ffi.buffer(state)), status))
    return results


def _fields(ffi: Any, ctype: str, data: bytes) -> list[tuple[str, int]]:
    """Every member of a struct as (name, bits): floats by their IEEE bits, padding left out."""
    obj = ffi.from_buffer(ctype + " *", bytearray(data))
    values: list[tuple[str, int]] = []

    def walk(name: str, value: Any, kind: Any) -> None:
        if kind.kind == "struct":
            for fname, f in kind.fields:
                walk(f"{name}.{fname}" if name else fname, getattr(value, fname), f.type)
        elif kind.kind == "array":
            for i in range(kind.length):
                walk(f"{name}[{i}]", value[i], kind.item)
        elif kind.cname == "float":
            values.append((name, struct.unpack("<I", struct.pack("<f", value))[0]))
        elif kind.cname == "double":
            values.append((name, struct.unpack("<Q", struct.pack("<d", value))[0]))
        else:
            values.append((name, int(value)))

    walk("", obj[0], ffi.typeof(obj[0]))
    return values


def first_difference(ffi: Any, host: Sequence[HostStep], target: Sequence[Any]) -> str | None:
    """None when every output, state member and reset status is bit-identical; else the
    first differing step and members."""
    if len(host) != len(target):
        return f"{len(host)} host steps, {len(target)} target steps"
    for k, (h, t) in enumerate(zip(host, target, strict=True)):
        if h.output == t.output and h.state == t.state and h.reset_status == t.reset_status:
            continue
        diffs = [f"{kind}.{a[0]}: host {a[1]:#x} target {b[1]:#x}"
                 for kind, ctype, x, y in (("output", "rc_output", h.output, t.output),
                                           ("state", "rc_state", h.state, t.state))
                 for a, b in zip(_fields(ffi, ctype, x), _fields(ffi, ctype, y), strict=True)
                 if a != b]
        if h.reset_status != t.reset_status:
            diffs.append(f"reset status host {h.reset_status} target {t.reset_status}")
        if diffs:  # else only padding bytes differ
            return f"step {k}: " + "; ".join(diffs[:6])
    return None


# ------------------------------------------------------------------ timings


def _median_us(fn: Any, calls: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(times)


def host_step_us(built: Any, stimulus: Stimulus, config: ControllerConfig,
                 repeats: int = 5) -> float:
    """Median µs per :meth:`sim2d.firmware.FirmwareController.step` over the stimulus."""
    from sim2d.firmware import FirmwareController

    ctrl = FirmwareController(stimulus.mode, config.robot, config.estimator, DT_S,
                              config.gains, precision=built.precision, library=built)
    pairs = [(s.sample, s.command) for s in stimulus.steps]
    step = ctrl.step

    def run() -> None:
        for sample, command in pairs:
            step(sample, command)

    run()  # warm up
    return _median_us(run, len(pairs), repeats)


def host_call_us(built: Any, stimulus: Stimulus, config: ControllerConfig,
                 repeats: int = 5) -> float:
    """Median µs per bare ``lib.rc_step`` call through cffi, the samples packed beforehand
    (what :func:`host_step_us` costs without the Python-side conversions)."""
    from sim2d.firmware import fill_params, set_command, set_sample

    ffi, lib = built.ffi, built.lib
    params = fill_params(built, firmware_constants(config, DT_S))
    state = ffi.new("rc_state *")
    out = ffi.new("rc_output *")
    lib.rc_init(state, params, MODES[stimulus.mode])
    packed = []
    for s in stimulus.steps:
        sample = ffi.new("rc_sample *")
        set_sample(sample, s.sample, config.robot.wheel_count)
        command = ffi.NULL
        if s.command is not None:
            command = ffi.new("rc_command *")
            set_command(command, s.command)
        packed.append((sample, command))
    step = lib.rc_step

    def run() -> None:
        for sample, command in packed:
            step(state, params, sample, command, out)

    run()
    return _median_us(run, len(packed), repeats)


def host_batch_us_per_robot(built: Any, stimulus: Stimulus, config: ControllerConfig,
                            robots: int = BATCH_ROBOTS, repeats: int = 5) -> float:
    """Median µs per robot of ``rc_step_batch`` for ``robots`` robots over the stimulus
    (every robot gets the stimulus, shifted by its index; one call per period)."""
    from sim2d.firmware import fill_params, set_command, set_sample

    ffi, lib = built.ffi, built.lib
    n = config.robot.wheel_count
    one = fill_params(built, firmware_constants(config, DT_S))
    params = ffi.new("rc_params[]", robots)
    states = ffi.new("rc_state[]", robots)
    outputs = ffi.new("rc_output[]", robots)
    for i in range(robots):
        params[i] = one[0]
        lib.rc_init(ffi.addressof(states, i), ffi.addressof(params, i), MODES[stimulus.mode])
    periods = len(stimulus.steps)
    samples = ffi.new("rc_sample[]", periods * robots)
    commands = ffi.new("rc_command[]", periods * robots)
    has_command = ffi.new("uint8_t[]", periods * robots)
    for k in range(periods):
        for i in range(robots):
            step = stimulus.steps[(k + 97 * i) % periods]
            set_sample(ffi.addressof(samples, k * robots + i), step.sample, n)
            if step.command is not None:
                set_command(ffi.addressof(commands, k * robots + i), step.command)
                has_command[k * robots + i] = 1
    batch = lib.rc_step_batch
    args = [(samples + k * robots, commands + k * robots, has_command + k * robots)
            for k in range(periods)]

    def run() -> None:
        for s, c, h in args:
            batch(robots, states, params, s, c, h, outputs)

    run()
    return _median_us(run, periods * robots, repeats)


def reference_figures(repeats: int = 5) -> dict[str, float]:
    """Same-run figures of this machine: ns per float multiplication in a plain Python
    loop, and µs per Python ``HeadingController.step`` (fusion)."""
    count = 200_000

    def multiply() -> None:
        x = 1.0000001
        for _ in range(count):
            x = x * 1.0000001

    stim = record_stimulus("fusion", seconds=5.0, seed=4)
    ctrl = HeadingController("fusion", BENCH_CONFIG.robot, BENCH_CONFIG.estimator, DT_S,
                             BENCH_CONFIG.gains)
    pairs = [(s.sample, s.command) for s in stim.steps]

    def python_steps() -> None:
        for sample, command in pairs:
            ctrl.step(sample, command)

    python_steps()
    return {"python_float_mul_ns": round(1e3 * _median_us(multiply, count, repeats), 2),
            "python_fusion_step_us": round(_median_us(python_steps, len(pairs), repeats), 2)}


# ------------------------------------------------------------------ the benchmark


@dataclass(frozen=True)
class ModeCost:
    """Per-step figures of one mode on the emulated target: median and max."""

    instructions_median: float
    instructions_max: int
    cycles_median: float
    cycles_max: int
    bit_identical: bool


@dataclass(frozen=True)
class FirmwareBench:
    """Everything ``smallsize bench firmware`` reports (see :meth:`as_json`)."""

    modes: dict[str, ModeCost]
    text_bytes: int
    elf_text_bytes: int
    state_bytes: int
    stack_bytes: int
    host_step_us: dict[str, float]
    host_call_us: dict[str, float]
    host_batch_us_per_robot: float
    reference: dict[str, float]
    fpscr: int
    steps_per_mode: int

    def as_json(self) -> dict[str, Any]:
        """The JSON object of the command (numbers rounded for reading)."""
        def shape(key: str) -> dict[str, dict[str, float]]:
            return {m: {"median": getattr(c, f"{key}_median"), "max": getattr(c, f"{key}_max")}
                    for m, c in self.modes.items()}

        return {
            "instructions_per_step": shape("instructions"),
            "cycles_per_step_estimate": shape("cycles"),
            "text_bytes": self.text_bytes,
            "elf_text_bytes": self.elf_text_bytes,
            "state_bytes": self.state_bytes,
            "stack_bytes": self.stack_bytes,
            "host_step_us": {k: round(v, 3) for k, v in self.host_step_us.items()},
            "host_call_us": {k: round(v, 3) for k, v in self.host_call_us.items()},
            "host_batch_us_per_robot": round(self.host_batch_us_per_robot, 3),
            "float32_bit_identical": {m: c.bit_identical for m, c in self.modes.items()},
            "fpscr": f"{self.fpscr:#010x}",
            "steps_per_mode": self.steps_per_mode,
            "reference": self.reference,
        }


def bench_firmware(seconds: float = 60.0, seed: int = 1, repeats: int = 5,
                   work_dir: str | Path | None = None) -> FirmwareBench:
    """Build, emulate, compare and time (see the module docstring).

    Raises:
        experiments.firmware_target.ToolchainError: no cross toolchain.
        ImportError: unicorn is missing.
        RuntimeError: no host C compiler.
    """
    from experiments.firmware_target import (
        BenchEmulator,
        build_target,
        elf_sizes,
        library_sizes,
    )
    from sim2d.firmware import build

    config = BENCH_CONFIG
    with tempfile.TemporaryDirectory(prefix="smallsize-m4-") as tmp:
        root = Path(work_dir) if work_dir is not None else Path(tmp)
        target = build_target(root / "cortex-m4", "float32", config, DT_S, "bench")
        host32 = build("float32")
        host64 = build("double")
        emu = BenchEmulator(target)
        modes: dict[str, ModeCost] = {}
        stimuli = {}
        for mode in MODES:
            stim = record_stimulus(mode, seconds, seed, config)
            stimuli[mode] = stim
            steps = pack_steps(host32, stim, config.robot.wheel_count)
            if emu.init(mode) != 0:
                raise RuntimeError(f"rc_init refused mode {mode} on the target")
            on_target = emu.run(steps)
            on_host = run_host(host32, mode, config, steps)
            same = first_difference(host32.ffi, on_host, on_target) is None
            counts = [r.instructions for r in on_target]
            cycles = [r.cycles_estimate for r in on_target]
            modes[mode] = ModeCost(statistics.median(counts), max(counts),
                                   statistics.median(cycles), max(cycles), same)
        host = {"double": host_step_us(host64, stimuli["kalman"], config, repeats),
                "float32": host_step_us(host32, stimuli["kalman"], config, repeats)}
        call = {"double": host_call_us(host64, stimuli["kalman"], config, repeats),
                "float32": host_call_us(host32, stimuli["kalman"], config, repeats)}
        batch = host_batch_us_per_robot(host64, stimuli["kalman"], config, BATCH_ROBOTS,
                                        repeats)
        return FirmwareBench(modes, library_sizes(target).text_bytes,
                             elf_sizes(target).text_bytes, emu.layout.state_bytes,
                             emu.step_stack_bytes(), host, call, batch,
                             reference_figures(repeats),
                             emu.fpu.fpscr, len(stimuli["kalman"].steps))
