"""The float32 controller on a Cortex-M4 (arm-none-eabi-gcc, emulated by Unicorn).

The same recorded stimulus per mode (experiments/firmware_bench.py: turns,
translations, 20 Hz compass, NaN and missing readings, gyro saturation in
collision spins, compass gaps, non-finite commands, resets) runs on the host
float32 build and on the emulated M4: every output, every state member (the
counters included) and every reset status must have the same bits at every step.
Also: no software-double routine on the float32 step path, -Wdouble-promotion
clean, code and state within the issue's budgets, the instruction counts within
its targets (counts are deterministic; nothing here times anything), and the
portable sine and cosine within 2 ulp of math.sin/math.cos.
"""

from __future__ import annotations

import math
import shutil
import struct
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from experiments.firmware_bench import (
    BENCH_CONFIG,
    Stimulus,
    first_difference,
    pack_steps,
    record_stimulus,
    run_host,
)
from experiments.firmware_target import (
    CPU_FLAGS,
    BenchEmulator,
    StepResult,
    TargetBuild,
    build_target,
    elf_sizes,
    find_toolchain,
    library_imports,
    library_sizes,
    soft_double_routines,
    symbols,
    unclassified,
    undefined_symbols,
)
from robot_ctrl.c import COMPILE_FLAGS
from robot_ctrl.c.config import MODES, firmware_constants
from sim2d.firmware import FirmwareLibrary, fill_params
from tests.integration.firmware.stimulus import CONFIGS

try:
    import unicorn  # noqa: F401
    HAVE_UNICORN = True
except ImportError:
    HAVE_UNICORN = False

pytestmark = [
    pytest.mark.skipif(find_toolchain() is None,
                       reason="arm-none-eabi-gcc (and its size/nm/objdump/ar) not on PATH: "
                              "install gcc-arm-none-eabi libnewlib-arm-none-eabi"),
    pytest.mark.skipif(not HAVE_UNICORN, reason="unicorn is not installed (pip install "
                                                "'unicorn>=2.1', in the test extra)"),
]

SECONDS = {"bench": 60.0, "custom3": 20.0}
"""Simulated seconds of stimulus per mode and configuration."""
CONFIG = {"bench": BENCH_CONFIG, "custom3": CONFIGS["custom3"]}
"""The bench robot (4 wheels, compass deviation harmonics) and a 3-wheel robot with
per-wheel R, other harmonics and gains."""
KB = 1024


@dataclass(frozen=True)
class ModeRun:
    """One mode's stimulus, the host's and the target's results."""

    stimulus: Stimulus
    host: list[Any]
    target: list[StepResult]


@dataclass(frozen=True)
class TargetRuns:
    """A configuration's build, its emulator after the runs, and the runs per mode."""

    build: TargetBuild
    emulator: BenchEmulator
    runs: dict[str, ModeRun]


def _run_all(tmp_path_factory: pytest.TempPathFactory, host: FirmwareLibrary,
             name: str) -> TargetRuns:
    config = CONFIG[name]
    built = build_target(tmp_path_factory.mktemp(f"m4_{name}"), "float32", config,
                         source=name)
    emu = BenchEmulator(built)
    runs = {}
    for i, mode in enumerate(MODES):
        stim = record_stimulus(mode, SECONDS[name], seed=11 + i, config=config)
        steps = pack_steps(host, stim, config.robot.wheel_count)
        assert emu.init(mode) == 0
        runs[mode] = ModeRun(stim, run_host(host, mode, config, steps), emu.run(steps))
    return TargetRuns(built, emu, runs)


@pytest.fixture(scope="module")
def bench_runs(tmp_path_factory: pytest.TempPathFactory, rc_float: FirmwareLibrary
               ) -> TargetRuns:
    """The bench robot built for the M4 and run for 60 s per mode on host and target."""
    return _run_all(tmp_path_factory, rc_float, "bench")


@pytest.fixture(scope="module")
def custom_runs(tmp_path_factory: pytest.TempPathFactory, rc_float: FirmwareLibrary
                ) -> TargetRuns:
    """The 3-wheel robot, 20 s per mode."""
    return _run_all(tmp_path_factory, rc_float, "custom3")


EXERCISED = ("gyro_missing", "gyro_nan", "gyro_saturated", "wheels_missing", "wheel_nan",
             "wheel_over_limit", "compass_nan", "compass_gap", "compass_sample", "spin",
             "slip", "reset", "command_nonfinite", "segment_turn", "segment_translate",
             "segment_combined")


def _counters(ffi: Any, state: bytes) -> dict[str, int]:
    s = ffi.from_buffer("rc_state *", bytearray(state))
    return {name: int(getattr(s.counters, name)) for name, _ in ffi.typeof("rc_counters").fields}


@pytest.mark.parametrize("mode", list(MODES))
def test_float32_host_and_cortex_m4_give_identical_bits(bench_runs, rc_float, mode):
    run = bench_runs.runs[mode]
    assert len(run.target) == len(run.stimulus.steps) == round(60.0 * 140)
    assert first_difference(rc_float.ffi, run.host, run.target) is None
    missing = [e for e in EXERCISED if run.stimulus.events.get(e, 0) == 0]
    if mode == "kalman":  # 60 s may hold no reset for one seed; the others must
        missing = [e for e in missing if e != "reset"]
    assert not missing, f"the stimulus did not exercise {missing}"
    c = _counters(rc_float.ffi, run.target[-1].state)
    assert c["rejected_encoder"] > 0 and c["rejected_commands"] > 0
    if mode != "encoder":
        assert c["rejected_gyro"] > 0 and c["rejected_compass"] > 0
    if mode == "kalman":
        assert c["gated_encoder"] > 0


@pytest.mark.parametrize("mode", list(MODES))
def test_three_wheel_robot_identical_bits(custom_runs, rc_float, mode):
    run = custom_runs.runs[mode]
    assert first_difference(rc_float.ffi, run.host, run.target) is None


def test_no_nan_reaches_outputs_or_state(bench_runs, rc_float):
    """x86 makes 0/0 the NaN 0xffc00000, the M4 0x7fc00000: the step must never carry one."""
    ffi = rc_float.ffi
    for run in bench_runs.runs.values():
        for r in run.target[::7]:
            floats = struct.unpack(f"<{len(r.output) // 4}f", r.output)
            assert not any(math.isnan(v) for v in floats)
            s = ffi.from_buffer("rc_state *", bytearray(r.state))
            assert all(math.isfinite(getattr(s, f)) for f in (
                "heading_rad", "rate_rad_s", "heading_unwrapped_rad", "p00", "p11",
                "bias_rad_s", "omega_ref_rad_s", "motor_current_a"))


def test_flash_params_are_the_host_params(bench_runs, rc_float):
    """RC_CONFIG_INIT compiled for the M4 is, byte for byte, the struct the host fills."""
    params = fill_params(rc_float, firmware_constants(BENCH_CONFIG))
    assert bench_runs.emulator.params_bytes() == bytes(rc_float.ffi.buffer(params))
    assert bench_runs.emulator.layout.state_bytes == rc_float.ffi.sizeof("rc_state")


def test_fpu_runs_ieee_defaults_like_the_host(bench_runs):
    """FPSCR = 0 (round to nearest, no flush-to-zero, no default NaN) in Unicorn at reset and
    as the step runs; subnormals are kept as on the host (SSE with MXCSR FTZ/DAZ off)."""
    fpu = bench_runs.emulator.fpu
    assert fpu.fpscr_at_reset == 0 and fpu.fpscr == 0
    assert not fpu.flush_to_zero and not fpu.default_nan
    assert fpu.subnormal_product == 0x00100000  # 2^-129, kept as a subnormal
    host = (np.float32(2.0 ** -126) * np.float32(0.125)).view(np.uint32)
    assert int(host) == fpu.subnormal_product
    assert fpu.invalid_nan == 0x7FC00000  # the ARM default NaN


def test_float32_step_has_no_software_double(bench_runs):
    build = bench_runs.build
    undefined = undefined_symbols(build.toolchain, build.step_objects)
    assert soft_double_routines(undefined) == []
    assert library_imports(build) <= {"fmodf", "sqrtf", "memset", "memcpy"}
    linked = symbols(build.toolchain, build.elf)
    assert soft_double_routines(linked) == []
    assert not {"sin", "cos", "sinf", "cosf", "fmod", "sqrt"} & linked.keys()


def test_double_target_build_is_detected_as_software_double(tmp_path):
    """The detector works: the -DRC_DOUBLE build on an FPv4-SP FPU calls libgcc's doubles."""
    built = build_target(tmp_path, "double", CONFIGS["custom3"])
    found = soft_double_routines(undefined_symbols(built.toolchain, built.step_objects))
    assert {"__aeabi_dmul", "__aeabi_dadd"} <= set(found)


def test_build_is_double_promotion_clean(bench_runs, tmp_path):
    """No warnings at all with -Wall -Wextra -Werror -Wdouble-promotion, and the flag bites:
    a float promoted to double does not compile with the same flags."""
    assert bench_runs.build.warnings == ""
    assert "-Wdouble-promotion" in COMPILE_FLAGS and "-ffast-math" not in COMPILE_FLAGS
    bad = tmp_path / "promote.c"
    bad.write_text("double twice(float x)\n{\n    return x * 2.0;\n}\n", encoding="utf-8")
    done = subprocess.run([bench_runs.build.toolchain.gcc, *CPU_FLAGS, *COMPILE_FLAGS, "-O2",
                           "-c", str(bad), "-o", str(tmp_path / "promote.o")],
                          capture_output=True, text=True, check=False)
    assert done.returncode != 0 and "double-promotion" in done.stderr


def test_code_state_and_stack_fit_the_budget(bench_runs):
    """Issue targets: text <= 12 KB, state <= 1 KB per robot; stack measured by painting."""
    lib = library_sizes(bench_runs.build)
    elf = elf_sizes(bench_runs.build)
    assert lib.text_bytes <= 12 * KB and lib.data_bytes == 0 and lib.bss_bytes == 0
    assert elf.text_bytes <= 12 * KB  # with start-up, harness, fmodf, sqrtf, memcpy
    assert bench_runs.emulator.layout.state_bytes <= 1 * KB
    stack = bench_runs.emulator.step_stack_bytes()
    assert 32 <= stack <= 512


def test_instruction_counts_meet_the_targets(bench_runs):
    """Issue targets on the M4, float32: fusion <= 1500 instructions per step (median),
    kalman <= 2000 (max over 60 s with compass correction, spins, gaps and resets)."""
    count = {m: [r.instructions for r in run.target] for m, run in bench_runs.runs.items()}
    assert np.median(count["fusion"]) <= 1500
    assert max(count["kalman"]) <= 2000
    assert max(count["encoder"]) <= 1500
    for mode, run in bench_runs.runs.items():
        cycles = np.array([r.cycles_estimate for r in run.target])
        ratio = cycles / np.array(count[mode])
        assert ratio.min() >= 1.2 and ratio.max() <= 2.5, mode  # loads, branches, VDIV
    assert unclassified(bench_runs.emulator.code[a] for a in bench_runs.emulator.executed) == set()


def test_block_count_equals_an_instruction_hook(tmp_path, rc_float):
    """The block hook's count (plus the IT-block instructions whose condition passed) is
    what a UC_HOOK_CODE on every instruction counts."""
    from unicorn import UC_HOOK_CODE

    built = build_target(tmp_path, "float32", BENCH_CONFIG)
    emu = BenchEmulator(built)
    per_instruction = [0]

    def on_code(uc: object, address: int, size: int, data: object) -> None:
        if emu.in_step:
            per_instruction[0] += 1

    emu.uc.hook_add(UC_HOOK_CODE, on_code)
    stim = record_stimulus("kalman", 2.0, seed=5)
    assert emu.init("kalman") == 0
    results = emu.run(pack_steps(rc_float, stim, 4))
    assert per_instruction[0] == sum(r.instructions for r in results) > 100 * len(results)


def _ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of float32 values in units in the last place (ordered integer mapping)."""
    def key(x: np.ndarray) -> np.ndarray:
        i = x.astype(np.float32).view(np.int32).astype(np.int64)
        return np.where(i >= 0, i, -(i & 0x7FFFFFFF))
    return np.abs(key(a) - key(b))


def test_portable_sin_cos_within_2_ulp_and_same_bits_on_the_m4(bench_runs, rc_float):
    """rc_sinf/rc_cosf against math.sin/math.cos (rounded to float32) for 120 000 inputs over
    |x| <= 8192 rad (dense in +-4 pi, where the compass correction calls them); the M4 gives
    the same bits for 4096 of them."""
    lib = rc_float.lib
    rng = np.random.default_rng(7)
    xs = np.concatenate([rng.uniform(-4 * math.pi, 4 * math.pi, 80_000),
                         rng.uniform(-8192.0, 8192.0, 30_000),
                         np.ldexp(rng.uniform(0.5, 1.0, 10_000), rng.integers(-40, 0, 10_000)),
                         np.array([0.0, -0.0, math.pi / 4, math.pi / 2, math.pi, 1e-30, 8192.0])]
                        ).astype(np.float32)
    got_sin = np.array([lib.rc_sinf(float(x)) for x in xs], dtype=np.float32)
    got_cos = np.array([lib.rc_cosf(float(x)) for x in xs], dtype=np.float32)
    want_sin = np.array([math.sin(float(x)) for x in xs]).astype(np.float32)
    want_cos = np.array([math.cos(float(x)) for x in xs]).astype(np.float32)
    assert _ulps(got_sin, want_sin).max() <= 2
    assert _ulps(got_cos, want_cos).max() <= 2
    assert np.all(np.abs(got_sin) <= 1.0) and np.all(np.abs(got_cos) <= 1.0)
    assert lib.rc_sinf(-0.5) == -lib.rc_sinf(0.5) and lib.rc_cosf(-0.5) == lib.rc_cosf(0.5)
    assert math.isnan(lib.rc_sinf(math.inf)) and math.isnan(lib.rc_cosf(math.nan))
    sample = [float(x) for x in xs[::30][:4096]]
    sines, cosines = bench_runs.emulator.trig(sample)
    bits = [struct.unpack("<I", struct.pack("<f", lib.rc_sinf(x)))[0] for x in sample]
    assert sines == bits
    bits = [struct.unpack("<I", struct.pack("<f", lib.rc_cosf(x)))[0] for x in sample]
    assert cosines == bits


def test_cli_build_writes_the_library_and_the_elf(tmp_path, capsys):
    from experiments.cli import main

    out = tmp_path / "m4"
    assert main(["firmware", "build", "--target", "cortex-m4", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["librc.a", "rc.h", "rc_config.h", "rc_bench.elf"])
    assert "librc.a text" in capsys.readouterr().out
    repo_header = Path(__file__).resolve().parents[3] / "robot_ctrl" / "c"
    assert main(["firmware", "build", "--target", "cortex-m4", "--out", str(repo_header)]) == 2
    err = capsys.readouterr().err
    assert "input" in err and len(err.strip().splitlines()) == 1


def test_cli_without_toolchain_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    import experiments.firmware_target as target
    from experiments.cli import main

    monkeypatch.setattr(target, "find_toolchain", lambda prefix="arm-none-eabi-": None)
    assert main(["firmware", "build", "--target", "cortex-m4", "--out", str(tmp_path / "x")]) == 2
    assert main(["bench", "firmware", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("arm-none-eabi-gcc not found" in line for line in err)
    assert not (tmp_path / "x").exists()
    assert shutil.which("arm-none-eabi-gcc") is not None  # only the lookup was patched
