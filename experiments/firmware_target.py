"""The C controller on its target: a Cortex-M4F build, its sizes, and an emulated run.

:func:`build_target` cross-compiles ``robot_ctrl/c`` with ``arm-none-eabi-gcc``
(:data:`CPU_FLAGS` + :data:`robot_ctrl.c.COMPILE_FLAGS` + :data:`OPT_FLAGS`) into a
static library (``librc.a``, ``rc.h``, ``rc_config.h``) and a bare-metal benchmark
ELF (``robot_ctrl/c/target``: ``startup.c``, ``bench.ld``, ``bench_main.c``).

:class:`BenchEmulator` runs that ELF under Unicorn (Thumb, M-class, a Cortex-M4 CPU
model): it performs the reset (SP and PC from the vector table), stops at the
harness's ``bench_host_sync``, puts a stimulus into the ``bench_io`` mailbox in RAM
and resumes. A block hook counts the instructions executed between the entry of
``rc_step`` and its return (code hooks on the IT-block instructions add those whose
condition passed: Unicorn skips the others, as UC_HOOK_CODE on every instruction
would see), and estimates cycles from the instruction mix
(:func:`instruction_cycles`, Cortex-M4 TRM timings); the stack is painted before the
run and its high-water mark read after (:meth:`BenchEmulator.stack_high_water`).

The toolchain parsing (``arm-none-eabi-size``, ``nm``, ``objdump -d``) is here too.
"""

from __future__ import annotations

import re
import shutil
import struct
import subprocess
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import robot_ctrl.c as rc_c
from robot_ctrl import ControllerConfig
from robot_ctrl.c.config import MODES, render_config_header

TARGETS = ("cortex-m4",)
"""Targets ``smallsize firmware build --target`` knows."""

PRECISIONS = ("float32", "double")
"""Real types of a target build (double runs in software on an FPv4-SP FPU)."""

CPU_FLAGS: tuple[str, ...] = ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard",
                              "-mfpu=fpv4-sp-d16")
"""Cortex-M4F: Thumb-2, single-precision FPU, floats passed in FPU registers."""

OPT_FLAGS: tuple[str, ...] = ("-O2", "-ffunction-sections", "-fdata-sections")
"""-O2 (what the host build uses, so both compile the same expressions with the same
rules; -Os saves little here and -O3 unrolls the wheel loops for size), one section
per function so the link drops what the step never calls."""

LINK_FLAGS: tuple[str, ...] = ("-nostartfiles", "--specs=nano.specs", "-Wl,--gc-sections")
"""Our own startup (no crt0), newlib-nano, unused sections dropped."""

TARGET_DIR = rc_c.SOURCE_DIR / "target"
"""Where ``startup.c``, ``bench.ld`` and ``bench_main.c`` live."""

LIBRARY = "librc.a"
CONFIG_HEADER = "rc_config.h"
BENCH_ELF = "rc_bench.elf"
OUTPUT_NAMES = (LIBRARY, rc_c.HEADER, CONFIG_HEADER, BENCH_ELF)
"""The files a target build leaves in its folder."""

FLASH_BASE, FLASH_BYTES = 0x08000000, 1024 * 1024
RAM_BASE, RAM_BYTES = 0x20000000, 128 * 1024
PPB_BASE, PPB_BYTES = 0xE0000000, 1024 * 1024
"""The bench ELF's memory map (bench.ld) and the private peripheral bus (SCS, DWT)."""

STACK_PAINT = 0xA5A5A5A5
"""The word the stack is painted with before a run."""

SOFT_DOUBLE = re.compile(
    r"^__aeabi_(d\w+|\w*2d)$"
    r"|^__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|unord)df\d$"
    r"|^__(extendsfdf|truncdfsf)2$|^__fix(uns)?df\w+$|^__float(un)?[sdt]idf$")
"""libgcc's software-double routines (``__aeabi_dmul``, ``__aeabi_f2d``, ``__muldf3``, ...)."""


class ToolchainError(RuntimeError):
    """The cross toolchain is missing or a build step failed (one-line message first)."""


@dataclass(frozen=True)
class Toolchain:
    """Paths of the Arm GNU toolchain programs."""

    gcc: str
    ar: str
    size: str
    nm: str
    objdump: str


def find_toolchain(prefix: str = "arm-none-eabi-") -> Toolchain | None:
    """The ``arm-none-eabi-*`` programs on PATH, or None when any is missing."""
    found = [shutil.which(prefix + name) for name in ("gcc", "ar", "size", "nm", "objdump")]
    if any(path is None for path in found):
        return None
    return Toolchain(*(str(p) for p in found))


MISSING_TOOLCHAIN = ("arm-none-eabi-gcc not found: install the Arm GNU toolchain and newlib "
                     "(Debian: gcc-arm-none-eabi libnewlib-arm-none-eabi)")


@dataclass(frozen=True)
class TargetBuild:
    """A Cortex-M4 build in ``directory``: the library, its objects and the bench ELF."""

    directory: Path
    precision: str
    library: Path
    config_header: Path
    elf: Path
    step_objects: tuple[Path, ...]
    warnings: str
    toolchain: Toolchain


def _run(cmd: Sequence[str], what: str) -> str:
    done = subprocess.run(list(cmd), capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise ToolchainError(f"{what} failed: {done.stderr.strip() or done.stdout.strip()}")
    return done.stderr


def build_target(directory: str | Path, precision: str = "float32",
                 config: ControllerConfig | None = None, dt_s: float = 1.0 / 140.0,
                 source: str = "defaults", toolchain: Toolchain | None = None) -> TargetBuild:
    """Cross-compile the controller and the bench ELF into ``directory`` (created).

    Args:
        directory: the build folder (its files are overwritten).
        precision: "float32" (the robot's) or "double" (``-DRC_DOUBLE``, software double).
        config: the robot's configuration for ``rc_config.h``; defaults when None.
        dt_s: control period, s.
        source: where the configuration came from, for the header's comment.
        toolchain: the programs to use; found on PATH when None.

    Raises:
        ToolchainError: no toolchain, or a compile or link step failed.
        ValueError: an unknown precision.
    """
    if precision not in PRECISIONS:
        raise ValueError(f"precision: must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    tools = toolchain if toolchain is not None else find_toolchain()
    if tools is None:
        raise ToolchainError(MISSING_TOOLCHAIN)
    out = Path(directory)
    (out / "obj").mkdir(parents=True, exist_ok=True)
    header = out / CONFIG_HEADER
    header.write_text(render_config_header(config, dt_s, source), encoding="utf-8")
    shutil.copyfile(rc_c.SOURCE_DIR / rc_c.HEADER, out / rc_c.HEADER)
    defines = ["-DRC_DOUBLE"] if precision == "double" else []
    base = [tools.gcc, *CPU_FLAGS, *rc_c.COMPILE_FLAGS, *OPT_FLAGS, *defines]
    warnings: list[str] = []
    objects: list[Path] = []
    for src in rc_c.source_paths():
        obj = out / "obj" / (src.stem + ".o")
        warnings.append(_run([*base, "-I", str(rc_c.SOURCE_DIR), "-c", str(src), "-o",
                              str(obj)], f"compiling {src.name}"))
        objects.append(obj)
    library = out / LIBRARY
    library.unlink(missing_ok=True)
    _run([tools.ar, "rcs", str(library), *map(str, objects)], "archiving librc.a")
    bench_objects = []
    for name in ("startup.c", "bench_main.c"):
        obj = out / "obj" / (Path(name).stem + ".o")
        warnings.append(_run([*base, "-I", str(out), "-I", str(rc_c.SOURCE_DIR), "-c",
                              str(TARGET_DIR / name), "-o", str(obj)], f"compiling {name}"))
        bench_objects.append(str(obj))
    elf = out / BENCH_ELF
    _run([tools.gcc, *CPU_FLAGS, *LINK_FLAGS, "-T", str(TARGET_DIR / "bench.ld"),
          f"-Wl,-Map={out / 'obj' / 'rc_bench.map'}", *bench_objects, str(library), "-lm",
          "-o", str(elf)], "linking rc_bench.elf")
    return TargetBuild(out, precision, library, header, elf, tuple(objects),
                       "".join(warnings), tools)


# ------------------------------------------------------------------ tool output


@dataclass(frozen=True)
class SectionSizes:
    """Bytes of code (+ read-only data), initialised data and zeroed data."""

    text_bytes: int
    data_bytes: int
    bss_bytes: int


def library_sizes(build: TargetBuild) -> SectionSizes:
    """``arm-none-eabi-size -t librc.a``: the controller's own code and data (the totals)."""
    text = _run_out([build.toolchain.size, "-t", str(build.library)])
    totals = [line for line in text.splitlines() if "(TOTALS)" in line]
    if not totals:
        raise ToolchainError(f"arm-none-eabi-size: no totals in {text!r}")
    t, d, b = (int(v) for v in totals[-1].split()[:3])
    return SectionSizes(t, d, b)


def elf_sizes(build: TargetBuild) -> SectionSizes:
    """``arm-none-eabi-size`` of the whole bench ELF (with startup, harness and libm)."""
    lines = _run_out([build.toolchain.size, str(build.elf)]).splitlines()
    t, d, b = (int(v) for v in lines[1].split()[:3])
    return SectionSizes(t, d, b)


def _run_out(cmd: Sequence[str]) -> str:
    done = subprocess.run(list(cmd), capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise ToolchainError(f"{Path(cmd[0]).name} failed: {done.stderr.strip()}")
    return done.stdout


def undefined_symbols(toolchain: Toolchain, paths: Iterable[Path]) -> frozenset[str]:
    """Every symbol ``nm -u`` lists as undefined in the objects or archives."""
    text = _run_out([toolchain.nm, "-u", *map(str, paths)])
    return frozenset(line.split()[-1] for line in text.splitlines()
                     if line.strip().startswith("U "))


def library_imports(build: TargetBuild) -> frozenset[str]:
    """What the controller's objects need from elsewhere (libm, libc): their undefined
    symbols that none of them defines."""
    text = _run_out([build.toolchain.nm, "--defined-only", *map(str, build.step_objects)])
    defined = {line.split()[-1] for line in text.splitlines() if len(line.split()) == 3}
    return undefined_symbols(build.toolchain, build.step_objects) - defined


def soft_double_routines(names: Iterable[str]) -> list[str]:
    """The names among ``names`` that are libgcc software-double routines."""
    return sorted(n for n in names if SOFT_DOUBLE.match(n))


@dataclass(frozen=True)
class Symbol:
    """An ELF symbol: address (Thumb bit cleared) and size, bytes."""

    address: int
    size: int


def symbols(toolchain: Toolchain, elf: Path) -> dict[str, Symbol]:
    """``nm -S`` of the ELF: name -> address and size (symbols without a size get 0)."""
    table: dict[str, Symbol] = {}
    for line in _run_out([toolchain.nm, "-S", str(elf)]).splitlines():
        parts = line.split()
        if len(parts) == 4:
            table[parts[3]] = Symbol(int(parts[0], 16) & ~1, int(parts[1], 16))
        elif len(parts) == 3:
            table.setdefault(parts[2], Symbol(int(parts[0], 16) & ~1, 0))
    return table


@dataclass(frozen=True)
class Instruction:
    """One disassembled instruction: address, bytes, mnemonic and operands."""

    address: int
    size: int
    mnemonic: str
    operands: str
    conditional: bool = False
    """Inside an IT block: when its condition fails it is issued as a NOP (1 cycle), and
    Unicorn does not call a code hook for it."""


def disassemble(toolchain: Toolchain, elf: Path) -> dict[int, Instruction]:
    """``objdump -d`` of the ELF's code: address -> instruction (data words left out);
    the instructions an IT, ITT, ITE, ... covers are marked ``conditional``."""
    rows: list[tuple[int, str, str]] = []
    for line in _run_out([toolchain.objdump, "-d", "--no-show-raw-insn", "-z", str(elf)]
                         ).splitlines():
        m = re.match(r"^\s*([0-9a-f]+):\s+(\S+)\s*([^;@]*)", line)
        if m and not m.group(2).startswith("."):
            rows.append((int(m.group(1), 16), m.group(2), m.group(3).strip()))
    table: dict[int, Instruction] = {}
    it_left = 0
    for i, (address, mnemonic, operands) in enumerate(rows):
        following = rows[i + 1][0] if i + 1 < len(rows) else address + 2
        table[address] = Instruction(address, min(following - address, 4), mnemonic,
                                     operands, it_left > 0)
        it_left = max(0, it_left - 1)
        if re.fullmatch(r"it[te]{0,3}", mnemonic):
            it_left = len(mnemonic) - 1
    return table


# ------------------------------------------------------------------ cycle model

PIPELINE_REFILL = 2
"""P of the Cortex-M4 TRM: a taken branch refills the pipeline in 1-3 cycles; 2 assumed."""

_CONDITIONS = ("eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge",
               "lt", "gt", "le", "al")
_ONE_CYCLE = frozenset({
    "mov", "mvn", "add", "adc", "sub", "sbc", "rsb", "and", "orr", "orn", "eor", "bic",
    "cmp", "cmn", "tst", "teq", "lsl", "lsr", "asr", "ror", "rrx", "neg", "mul", "uxtb",
    "uxth", "sxtb", "sxth", "ubfx", "sbfx", "bfi", "bfc", "clz", "rbit", "rev", "rev16",
    "revsh", "movw", "movt", "adr", "ssat", "usat", "it", "nop", "sel", "vabs", "vadd",
    "vsub", "vmul", "vnmul", "vneg", "vcmp", "vcmpe", "vcvt", "vmov", "vmrs", "vmsr",
    "vcvtr"
})
_FIXED = {"mla": 2, "mls": 2, "smull": 1, "umull": 1, "smlal": 1, "umlal": 1,
          "sdiv": 12, "udiv": 12, "vdiv": 14, "vsqrt": 14, "vmla": 3, "vmls": 3,
          "vnmla": 3, "vnmls": 3, "vfma": 3, "vfms": 3, "vfnma": 3, "vfnms": 3,
          "ldr": 2, "ldrb": 2, "ldrh": 2, "ldrsb": 2, "ldrsh": 2, "ldrex": 2,
          "str": 2, "strb": 2, "strh": 2, "strex": 2, "vldr": 2, "vstr": 2,
          "ldrd": 3, "strd": 3, "dsb": 4, "isb": 4, "dmb": 4}
_MULTIPLE = frozenset({
    "push", "pop", "ldm", "ldmia", "ldmdb", "stm", "stmia", "stmdb", "vpush", "vpop",
    "vldm", "vldmia", "vstm", "vstmia", "vstmdb"
})
_BRANCHES = frozenset({
    "b", "bl", "blx", "bx", "cbz", "cbnz", "tbb", "tbh"
})
_KNOWN = _ONE_CYCLE | _FIXED.keys() | _MULTIPLE | _BRANCHES


def base_mnemonic(mnemonic: str) -> str:
    """The mnemonic without width (``.w``, ``.n``), data type (``.f32``), flags or condition:
    ``beq.n`` -> ``b``, ``bls`` -> ``b``, ``vmul.f32`` -> ``vmul``, ``movs`` -> ``mov``,
    ``ldrbeq`` -> ``ldrb``, ``itte`` -> ``it``."""
    m = mnemonic.lower().split(".")[0]
    if m in _KNOWN:
        return m
    if m.startswith("it") and set(m[2:]) <= {"t", "e"}:
        return "it"
    conditional = m[-2:] in _CONDITIONS
    for candidate in (m[:-2] if conditional else "", m[:-1] if m.endswith("s") else "",
                      m[:-3] if conditional and m[-3:-2] == "s" else ""):
        if candidate in _KNOWN:
            return candidate
    return m


def _register_count(operands: str) -> int:
    inside = operands[operands.find("{") + 1:operands.find("}")] if "{" in operands else ""
    count = 0
    for item in (s.strip() for s in inside.split(",") if s.strip()):
        if "-" in item:
            lo, hi = item.split("-")
            n = int(hi.strip()[1:]) - int(lo.strip()[1:]) + 1
        else:
            n = 1
        count += 2 * n if item.startswith("d") else n  # a D register moves two words
    return count


def writes_pc(ins: Instruction) -> bool:
    """Whether the instruction can branch: B/BL/BX/CBZ/TBB, or a load or POP into PC."""
    base = base_mnemonic(ins.mnemonic)
    if base in _BRANCHES:
        return True
    ops = ins.operands.replace(" ", "")
    if base in ("pop", "ldm", "ldmia") and "pc" in ops:
        return True
    return base in ("ldr", "mov") and ops.startswith("pc,")


def instruction_cycles(ins: Instruction) -> tuple[int, int]:
    """(cycles when not branching, extra cycles when the branch is taken), Cortex-M4 TRM.

    Data processing, MUL, IT and the single-cycle FPU operations (VADD/VSUB/VMUL/VNMUL/
    VABS/VNEG/VCMP/VCVT/VMOV/VMRS) 1; MLA/MLS 2; SDIV/UDIV 12 (the worst of 2-12);
    VDIV/VSQRT 14; VMLA/VFMA and their kin 3; LDR/STR (all widths) and VLDR/VSTR 2, no
    credit for pipelined neighbours; LDRD/STRD 3; LDM/STM/PUSH/POP/VPUSH/VPOP/VLDM/VSTM
    1 + N words; a taken branch (B, BL, BX, CBZ/CBNZ, POP or LDR into PC) adds P = 2.
    Flash wait states are not modelled (an STM32F4's ART accelerator hides most of them).
    Unknown mnemonics count 1 (:func:`unclassified` lists them).
    """
    base = base_mnemonic(ins.mnemonic)
    if base in _MULTIPLE:
        cycles = 1 + _register_count(ins.operands)
    elif base in _FIXED:
        cycles = _FIXED[base]
    elif base in ("tbb", "tbh"):
        cycles = 2
    else:
        cycles = 1
    return cycles, (PIPELINE_REFILL if writes_pc(ins) else 0)


def unclassified(instructions: Iterable[Instruction]) -> set[str]:
    """Mnemonics the cycle model does not know (each counts 1 cycle)."""
    return {i.mnemonic for i in instructions if base_mnemonic(i.mnemonic) not in _KNOWN}


# ------------------------------------------------------------------ the ELF and its layout

LAYOUT_FIELDS = (
    "magic", "real_bytes", "params_bytes", "state_bytes", "sample_bytes", "command_bytes",
    "output_bytes", "sample_has_wheels", "state_counters", "state_wheel_integral",
    "step_in_bytes", "in_command", "in_has_command", "in_has_reset", "in_reset_heading",
    "step_out_bytes", "out_state", "out_reset_status", "out_cycles", "io_in", "io_out",
    "io_trig_x", "io_trig_sin", "io_trig_cos", "chunk", "trig_capacity")
"""The words of the harness's ``bench_layout``, in order."""

LAYOUT_MAGIC = 0x52434231
OP_INIT, OP_RUN, OP_TRIG = 1, 2, 3


@dataclass(frozen=True)
class BenchLayout:
    """Sizes and offsets of the harness's structs on the target, bytes (``bench_layout``)."""

    values: tuple[int, ...]

    def __getattr__(self, name: str) -> int:
        try:
            return self.values[LAYOUT_FIELDS.index(name)]
        except ValueError:
            raise AttributeError(name) from None


def load_segments(elf: Path) -> list[tuple[int, bytes]]:
    """The PT_LOAD segments of a little-endian ELF32 as (physical address, file bytes)."""
    data = elf.read_bytes()
    if data[:4] != b"\x7fELF" or data[4] != 1 or data[5] != 1:
        raise ToolchainError(f"{elf.name}: not a little-endian ELF32 file")
    phoff, = struct.unpack_from("<I", data, 0x1C)
    phentsize, phnum = struct.unpack_from("<HH", data, 0x2A)
    segments = []
    for i in range(phnum):
        p_type, offset, _vaddr, paddr, filesz, _memsz, _flags, _align = struct.unpack_from(
            "<8I", data, phoff + i * phentsize)
        if p_type == 1 and filesz > 0:
            segments.append((paddr, data[offset:offset + filesz]))
    return segments


# ------------------------------------------------------------------ the emulator


@dataclass(frozen=True)
class StepInput:
    """One period for the harness: an optional reset, then rc_step on the sample and the
    command (``None``: keep the previous one). ``sample`` and ``command`` are the bytes of
    ``rc_sample`` and ``rc_command`` (the host build's ``ffi.buffer``; same layout,
    checked against ``bench_layout``)."""

    sample: bytes
    command: bytes | None
    reset_rad: float | None


@dataclass(frozen=True)
class StepResult:
    """What one emulated period gave: the bytes of ``rc_output`` and ``rc_state``, the
    reset's status, the instructions rc_step executed and its estimated cycles."""

    output: bytes
    state: bytes
    reset_status: int
    instructions: int
    cycles_estimate: int


@dataclass(frozen=True)
class FpuReport:
    """The FPU as the emulated step ran: FPSCR, and two probes computed by the harness."""

    fpscr_at_reset: int
    fpscr: int
    subnormal_product: int
    invalid_nan: int

    @property
    def flush_to_zero(self) -> bool:
        """FPSCR.FZ (bit 24), confirmed by the subnormal probe (0x1p-126f * 0x1p-3f)."""
        return bool(self.fpscr >> 24 & 1) or self.subnormal_product == 0

    @property
    def default_nan(self) -> bool:
        """FPSCR.DN (bit 25): NaN operands give the default NaN instead of propagating."""
        return bool(self.fpscr >> 25 & 1)


class BenchEmulator:
    """The bench ELF under Unicorn: reset, then operations through the ``bench_io`` mailbox.

    Args:
        build: a :func:`build_target` result.
        timeout_s: wall-time limit of one emulated operation (a fault loops forever).

    Raises:
        ImportError: unicorn is not installed.
        ToolchainError: the ELF does not have the harness's symbols or layout.
    """

    def __init__(self, build: TargetBuild, timeout_s: float = 120.0) -> None:
        import unicorn
        from unicorn import arm_const

        self._uc_mod, self._arm = unicorn, arm_const
        self.build = build
        self.timeout_us = int(timeout_s * 1e6)
        self.symbols = symbols(build.toolchain, build.elf)
        need = ("bench_io", "bench_layout", "bench_fpu", "bench_host_sync", "bench_params",
                "rc_step", "rc_fault_handler", "_sstack", "_estack", "rc_vectors")
        missing = [n for n in need if n not in self.symbols]
        if missing:
            raise ToolchainError(f"{build.elf.name}: missing symbols {', '.join(missing)}")
        self.code = disassemble(build.toolchain, build.elf)
        uc = unicorn.Uc(unicorn.UC_ARCH_ARM, unicorn.UC_MODE_THUMB | unicorn.UC_MODE_MCLASS)
        uc.ctl_set_cpu_model(arm_const.UC_CPU_ARM_CORTEX_M4)
        uc.mem_map(FLASH_BASE, FLASH_BYTES)
        uc.mem_map(RAM_BASE, RAM_BYTES)
        uc.mem_map(PPB_BASE, PPB_BYTES)  # SCS and DWT are not modelled: plain memory
        for address, data in load_segments(build.elf):
            uc.mem_write(address, data)
        self.uc = uc
        self._blocks: dict[tuple[int, int], tuple[int, int, int, int]] = {}
        self._pass_cycles: dict[int, int] = {}
        self._counting = False
        self._return_to = 0
        self._prev_end = -1
        self._prev_extra = 0
        self._n = 0
        self._cycles = 0
        self._counts: list[tuple[int, int]] = []
        self.step_entry_sp: int | None = None
        self.faulted = False
        self.executed: set[int] = set()
        fpscr_at_reset = uc.reg_read(arm_const.UC_ARM_REG_FPSCR)
        vectors = uc.mem_read(self.symbols["rc_vectors"].address, 8)
        sp, reset = struct.unpack("<II", vectors)
        uc.reg_write(arm_const.UC_ARM_REG_SP, sp)
        uc.hook_add(unicorn.UC_HOOK_BLOCK, self._on_block, begin=FLASH_BASE,
                    end=FLASH_BASE + FLASH_BYTES - 1)
        for ins in self.code.values():
            if ins.conditional:
                uc.hook_add(unicorn.UC_HOOK_CODE, self._on_conditional, begin=ins.address,
                            end=ins.address)
        self._sync = self.symbols["bench_host_sync"].address
        self._step_at = self.symbols["rc_step"].address
        self._fault_at = self.symbols["rc_fault_handler"].address
        self._resume = reset | 1
        self._go()
        words = uc.mem_read(self.symbols["bench_layout"].address, 4 * len(LAYOUT_FIELDS))
        self.layout = BenchLayout(struct.unpack(f"<{len(LAYOUT_FIELDS)}I", words))
        if self.layout.magic != LAYOUT_MAGIC:
            raise ToolchainError(f"{build.elf.name}: bench_layout has the wrong magic")
        fpscr, subnormal, nan, ready = struct.unpack(
            "<4I", uc.mem_read(self.symbols["bench_fpu"].address, 16))
        if ready != 1:
            raise ToolchainError("the harness did not reach its host loop")
        self.fpu = FpuReport(fpscr_at_reset, fpscr, subnormal, nan)
        self._paint_stack()

    # -- running

    def _go(self) -> None:
        uc = self.uc
        uc.emu_start(self._resume, self._sync, timeout=self.timeout_us)
        pc = uc.reg_read(self._arm.UC_ARM_REG_PC)
        if self.faulted or pc != self._sync:
            why = "fault handler" if self.faulted else "timeout"
            raise ToolchainError(f"the emulated harness stopped at {pc:#010x}, not at "
                                 f"bench_host_sync ({why})")
        self._resume = uc.reg_read(self._arm.UC_ARM_REG_LR) | 1

    def _block_cost(self, address: int, size: int) -> tuple[int, int, int, int]:
        """(instructions, cycles, extra cycles if its last one branches, end address) of a
        translation block, counting its IT-block instructions as failed: each one that
        passes is added by :meth:`_on_conditional`."""
        n = cycles = extra = 0
        a = address
        while a < address + size:
            ins = self.code.get(a)
            if ins is None:  # not an instruction start (should not happen)
                a += 2
                continue
            base, taken = instruction_cycles(ins)
            if ins.conditional:
                self._pass_cycles[a] = base - 1
                base = 1  # a failed condition issues a NOP
            else:
                n += 1
            cycles += base
            extra = taken
            self.executed.add(a)
            a += ins.size
        cost = (n, cycles, extra, address + size)
        self._blocks[(address, size)] = cost
        return cost

    def _on_conditional(self, uc: object, address: int, size: int, _data: object) -> None:
        """An IT-block instruction whose condition passed (Unicorn calls code hooks for no
        other): one more instruction, and its full cost."""
        if self._counting:
            self._n += 1
            self._cycles += self._pass_cycles.get(address, 0)

    def _on_block(self, uc: object, address: int, size: int, _data: object) -> None:
        if address == self._fault_at:
            self.faulted = True
            uc.emu_stop()  # type: ignore[attr-defined]
            return
        if self._counting:
            if self._prev_end != address:
                self._cycles += self._prev_extra
            if address == self._return_to:
                self._counting = False
                self._counts.append((self._n, self._cycles))
                return
        elif address == self._step_at:
            self._counting = True
            self._n = self._cycles = 0
            arm = self._arm
            self._return_to = uc.reg_read(arm.UC_ARM_REG_LR) & ~1  # type: ignore[attr-defined]
            if self.step_entry_sp is None:
                self.step_entry_sp = uc.reg_read(arm.UC_ARM_REG_SP)  # type: ignore[attr-defined]
        else:
            return
        cost = self._blocks.get((address, size)) or self._block_cost(address, size)
        self._n += cost[0]
        self._cycles += cost[1]
        self._prev_extra = cost[2]
        self._prev_end = cost[3]

    @property
    def in_step(self) -> bool:
        """Whether execution is between rc_step's entry and its return (a code hook added
        after construction sees the same instructions the count includes)."""
        return self._counting

    def _io(self, name: str) -> int:
        return self.symbols["bench_io"].address + getattr(self.layout, name)

    def _op(self, op: int, count: int, mode: int = 0) -> int:
        self.uc.mem_write(self.symbols["bench_io"].address,
                          struct.pack("<IiIi", op, mode, count, 0x7FFFFFFF))
        self._go()
        return struct.unpack("<i", self.uc.mem_read(self.symbols["bench_io"].address + 12, 4))[0]

    # -- operations

    def init(self, mode: str) -> int:
        """``rc_init`` of the bench robot in a mode; returns RC_OK (0) or RC_ERR_ARG."""
        return self._op(OP_INIT, 0, MODES[mode])

    def run(self, steps: Sequence[StepInput]) -> list[StepResult]:
        """Run the steps (in chunks of the mailbox's capacity); one result per step."""
        lay = self.layout
        real = "<f" if lay.real_bytes == 4 else "<d"
        results: list[StepResult] = []
        for start in range(0, len(steps), lay.chunk):
            chunk = steps[start:start + lay.chunk]
            buf = bytearray(lay.step_in_bytes * len(chunk))
            for i, step in enumerate(chunk):
                at = i * lay.step_in_bytes
                if len(step.sample) != lay.sample_bytes:
                    raise ValueError(f"sample: {len(step.sample)} bytes, the target's "
                                     f"rc_sample has {lay.sample_bytes}")
                buf[at:at + lay.sample_bytes] = step.sample
                if step.command is not None:
                    c = at + lay.in_command
                    buf[c:c + lay.command_bytes] = step.command
                    buf[at + lay.in_has_command] = 1
                if step.reset_rad is not None:
                    buf[at + lay.in_has_reset] = 1
                    struct.pack_into(real, buf, at + lay.in_reset_heading, step.reset_rad)
            self.uc.mem_write(self._io("io_in"), bytes(buf))
            self._counts = []
            self._op(OP_RUN, len(chunk))
            if len(self._counts) != len(chunk):
                raise ToolchainError(f"counted {len(self._counts)} rc_step calls for "
                                     f"{len(chunk)} steps")
            out = bytes(self.uc.mem_read(self._io("io_out"), lay.step_out_bytes * len(chunk)))
            for i, (n, cycles) in enumerate(self._counts):
                at = i * lay.step_out_bytes
                status, = struct.unpack_from("<i", out, at + lay.out_reset_status)
                results.append(StepResult(
                    out[at:at + lay.output_bytes],
                    out[at + lay.out_state:at + lay.out_state + lay.state_bytes],
                    status, n, cycles))
        return results

    def trig(self, xs: Sequence[float]) -> tuple[list[int], list[int]]:
        """The bits of ``rc_sinf`` and ``rc_cosf`` of each float32 ``x`` on the target."""
        lay = self.layout
        sines: list[int] = []
        cosines: list[int] = []
        for start in range(0, len(xs), lay.trig_capacity):
            part = xs[start:start + lay.trig_capacity]
            self.uc.mem_write(self._io("io_trig_x"), struct.pack(f"<{len(part)}f", *part))
            self._op(OP_TRIG, len(part))
            sines += struct.unpack(f"<{len(part)}I", self.uc.mem_read(self._io("io_trig_sin"),
                                                                      4 * len(part)))
            cosines += struct.unpack(f"<{len(part)}I", self.uc.mem_read(self._io("io_trig_cos"),
                                                                        4 * len(part)))
        return sines, cosines

    def params_bytes(self) -> bytes:
        """The ``rc_params`` the ELF carries in flash (``RC_CONFIG_INIT``)."""
        return bytes(self.uc.mem_read(self.symbols["bench_params"].address,
                                      self.layout.params_bytes))

    # -- the stack

    def _paint_stack(self) -> None:
        bottom = self.symbols["_sstack"].address
        sp = self.uc.reg_read(self._arm.UC_ARM_REG_SP)
        words = (sp - bottom) // 4
        self.uc.mem_write(bottom, struct.pack("<I", STACK_PAINT) * words)

    def stack_high_water(self) -> int:
        """The lowest stack address written since the paint (start-up), bytes address."""
        bottom = self.symbols["_sstack"].address
        top = self.symbols["_estack"].address
        data = bytes(self.uc.mem_read(bottom, top - bottom))
        paint = struct.pack("<I", STACK_PAINT)
        for i in range(0, len(data), 4):
            if data[i:i + 4] != paint:
                return bottom + i
        return top

    def step_stack_bytes(self) -> int:
        """Stack the rc_step calls used: SP at rc_step's entry minus the high-water mark
        (an upper bound: the harness's own calls from the same frame count too)."""
        if self.step_entry_sp is None:
            raise ToolchainError("rc_step has not run yet")
        return self.step_entry_sp - self.stack_high_water()
