"""The C99 controller (``robot_ctrl/c``) compiled for the host and driven from Python.

Software in the loop: :class:`FirmwareController` has the constructor, ``step``
and ``reset`` of :class:`robot_ctrl.HeadingController`, but every period runs
the firmware's ``rc_step`` through a cffi binding in API mode (the compiler
checks the binding's struct layout against ``rc.h``). ``precision="double"``
is the build that equals the Python reference bit for bit; ``"float32"`` is
what a Cortex-M4F runs.

:func:`build` compiles the sources with the firmware's own flags
(:data:`robot_ctrl.c.COMPILE_FLAGS`: C99, no FMA contraction, warnings as
errors) and links them into a Python extension; it needs a C compiler
(``$CC``, else ``cc``/``gcc``) and the Python headers. Builds are cached by a
hash of the sources and options.
"""

from __future__ import annotations

import importlib.util
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robot_ctrl import (
    ControllerConfig,
    ControllerGains,
    EstimatorConfig,
    MotionCommand,
    RobotParams,
    SensorSample,
    WheelCommand,
)
from robot_ctrl.c.config import INT_FIELDS, MODES, firmware_constants
from robot_ctrl.estimators import EstimatorDiagnostics
from sim2d.firmware_build import (
    INSTALLED_WHEELS,
    PRECISIONS,
    cdef_text,
    check_precision,
    digest,
    find_compiler,
    make_ffibuilder,
)

_CACHE: dict[tuple[str, int, str], FirmwareLibrary] = {}


@dataclass(frozen=True)
class FirmwareLibrary:
    """A compiled build: the cffi ``ffi`` and ``lib`` objects and how it was made."""

    ffi: Any
    lib: Any
    precision: str
    max_wheels: int
    path: Path


def _check_precision(precision: str) -> None:
    check_precision(precision)


def build(precision: str = "double", build_dir: str | Path | None = None,
          config_header: str | Path | None = None, max_wheels: int = 8) -> FirmwareLibrary:
    """Compile the C controller into a Python extension and load it.

    Args:
        precision: "double" (``-DRC_DOUBLE``) or "float32".
        build_dir: where to build; a per-user cache folder under the temp dir when None.
        config_header: an ``rc_config.h``; when given the extension also exports
            ``rc_config_params(rc_params *out)``, which copies ``RC_CONFIG_INIT``.
        max_wheels: ``RC_MAX_WHEELS`` of the build.

    Raises:
        RuntimeError: no C compiler, or the sources do not compile.
    """
    _check_precision(precision)
    header_text = Path(config_header).read_text(encoding="utf-8") if config_header else ""
    tag = digest(precision, max_wheels, header_text)
    key = (precision, max_wheels, tag)
    if key in _CACHE:
        return _CACHE[key]
    if build_dir is None and not header_text and max_wheels == INSTALLED_WHEELS:
        installed = _installed(precision, tag)
        if installed is not None:
            _CACHE[key] = installed
            return installed
    if find_compiler() is None:
        raise RuntimeError("no C compiler found (set $CC, or install gcc or clang)")
    root = Path(build_dir) if build_dir is not None else (
        Path(tempfile.gettempdir()) / f"smallsize-firmware-{os.getuid()}")
    out_dir = root / f"{precision}-{tag}"
    out_dir.mkdir(parents=True, exist_ok=True)
    name = f"_rc_{precision}_w{max_wheels}_{tag}"
    built_before = sorted(out_dir.glob(f"{name}*.so"))
    if built_before:  # the same sources and options were built here already
        built = _load(name, built_before[0], precision, max_wheels)
        _CACHE[key] = built
        return built
    ffi = make_ffibuilder(name, precision, max_wheels, out_dir, header_text)
    so_path = Path(ffi.compile(tmpdir=str(out_dir), verbose=False))
    built = _load(name, so_path, precision, max_wheels)
    _CACHE[key] = built
    return built


def _installed(precision: str, tag: str) -> FirmwareLibrary | None:
    """The build ``pip install`` made (``sim2d._rc_<precision>``), if it exists and was
    built from the present sources."""
    try:
        module = importlib.import_module(f"sim2d._rc_{precision}")
    except ImportError:
        return None
    if module.ffi.string(module.lib.rc_build_digest()).decode() != tag:
        return None  # sources changed since the install (an editable checkout)
    return FirmwareLibrary(module.ffi, module.lib, precision, INSTALLED_WHEELS,
                           Path(module.__file__ or ""))


def _load(name: str, so_path: Path, precision: str, max_wheels: int) -> FirmwareLibrary:
    spec = importlib.util.spec_from_file_location(name, so_path)
    if spec is None or spec.loader is None:
        raise RuntimeError(f"cannot load the built extension {so_path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return FirmwareLibrary(module.ffi, module.lib, precision, max_wheels, so_path)


def fill_params(built: FirmwareLibrary, constants: dict[str, dict[str, Any]]) -> Any:
    """A new ``rc_params *`` filled from :func:`robot_ctrl.c.config.firmware_constants`."""
    p = built.ffi.new("rc_params *")
    for group, fields in constants.items():
        target = p if group == "" else getattr(p, group)
        for key, value in fields.items():
            if key in INT_FIELDS:
                setattr(target, key, int(value))
            elif isinstance(value, tuple) and value and isinstance(value[0], tuple):
                arr = getattr(target, key)
                for i, row in enumerate(value):
                    for j, v in enumerate(row):
                        arr[i][j] = v
            elif isinstance(value, tuple):
                arr = getattr(target, key)
                for i, v in enumerate(value):
                    arr[i] = v
            else:
                setattr(target, key, value)
    return p


def set_sample(c_sample: Any, sample: SensorSample, wheel_count: int) -> None:
    """Copy a :class:`SensorSample` into an ``rc_sample``, with explicit presence flags.

    ``None`` is "missing" (flag 0); a NaN stays a present NaN. A wheel tuple of the
    wrong length is passed as missing (the reference rejects and counts it alike);
    a ``None`` element becomes NaN (also rejected and counted alike).
    """
    ws = sample.wheel_speeds_mps
    if ws is None or len(ws) != wheel_count:
        c_sample.has_wheels = 0
    else:
        c_sample.has_wheels = 1
        arr = c_sample.wheel_mps
        for i, v in enumerate(ws):
            arr[i] = math.nan if v is None else v
    g = sample.gyro_rad_s
    c_sample.has_gyro = 0 if g is None else 1
    c_sample.gyro_rad_s = 0.0 if g is None else g
    c = sample.compass_rad
    c_sample.has_compass = 0 if c is None else 1
    c_sample.compass_rad = 0.0 if c is None else c


def set_sample_row(samples: Any, row: int, sample: SensorSample, wheel_count: int) -> None:
    """:func:`set_sample` into row ``row`` of a :attr:`FirmwareBatch.samples` view."""
    ws = sample.wheel_speeds_mps
    if ws is None or len(ws) != wheel_count:
        samples["has_wheels"][row] = 0
    else:
        samples["has_wheels"][row] = 1
        samples["wheel_mps"][row, :wheel_count] = [math.nan if v is None else v for v in ws]
    g, c = sample.gyro_rad_s, sample.compass_rad
    samples["has_gyro"][row] = g is not None
    samples["gyro_rad_s"][row] = 0.0 if g is None else g
    samples["has_compass"][row] = c is not None
    samples["compass_rad"][row] = 0.0 if c is None else c


def set_command(c_command: Any, command: MotionCommand) -> None:
    """Copy a :class:`MotionCommand` into an ``rc_command`` (rate mode when
    ``yaw_rate_rad_s`` is set)."""
    c_command.vx_mps = command.vx_mps
    c_command.vy_mps = command.vy_mps
    c_command.heading_rad = command.heading_rad
    c_command.heading_unwrapped = 1 if command.heading_unwrapped else 0
    rate = command.yaw_rate_rad_s
    c_command.has_yaw_rate = 0 if rate is None else 1
    c_command.yaw_rate_rad_s = 0.0 if rate is None else rate


class FirmwareController:
    """:class:`robot_ctrl.HeadingController`'s interface, run by the compiled C step.

    Args:
        mode: estimator, "encoder" | "fusion" | "kalman".
        params: nominal robot parameters.
        config: estimator configuration.
        dt_s: control period, s.
        gains: loop gains (defaults when None).
        precision: "double" (equals the Python reference bit for bit) or "float32".
        library: a build of that precision to use (:func:`build`); built (or taken
            from the cache) when None.
    """

    def __init__(self, mode: str, params: RobotParams, config: EstimatorConfig,
                 dt_s: float = 1.0 / 140.0, gains: ControllerGains | None = None,
                 precision: str = "double", library: FirmwareLibrary | None = None) -> None:
        if mode not in MODES:
            raise ValueError(f"mode: must be one of {', '.join(MODES)}, got {mode!r}")
        _check_precision(precision)
        self.mode = mode
        self.params = params
        self.config = config
        self.gains = gains if gains is not None else ControllerGains()
        self.dt_s = dt_s
        self.precision = precision
        if library is not None and library.precision != precision:
            raise ValueError(f"library: a {library.precision} build, not {precision}")
        self._lib = library if library is not None else build(precision)
        ffi, lib = self._lib.ffi, self._lib.lib
        self._constants = firmware_constants(
            ControllerConfig(robot=params, estimator=config, gains=self.gains), dt_s)
        self._n = params.wheel_count
        if self._n > self._lib.max_wheels:
            raise ValueError(f"params: {self._n} wheels, the build has at most "
                             f"{self._lib.max_wheels}")
        self._params = fill_params(self._lib, self._constants)
        self._own_state = ffi.new("rc_state *")
        self._slot: tuple[FirmwareBatch, int] | None = None
        self._sample = ffi.new("rc_sample *")
        self._command = ffi.new("rc_command *")
        self._out = ffi.new("rc_output *")
        if lib.rc_init(self._own_state, self._params, MODES[mode]) != lib.RC_OK:
            raise ValueError("rc_init refused the configuration")
        self.last_output = WheelCommand((0.0,) * self._n, (0.0,) * self._n)

    @property
    def _state(self) -> Any:
        """The ``rc_state *`` this controller runs on: its own, or its slot in a batch."""
        if self._slot is None:
            return self._own_state
        batch, index = self._slot
        return batch.state_pointer(index)

    def __getstate__(self) -> dict[str, Any]:
        state = {k: v for k, v in self.__dict__.items()
                 if k not in ("_lib", "_params", "_own_state", "_sample", "_command", "_out")}
        state["_state_bytes"] = bytes(self._lib.ffi.buffer(self._own_state))
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        raw = state.pop("_state_bytes")
        self.__dict__.update(state)
        self._lib = build(self.precision)
        ffi = self._lib.ffi
        self._params = fill_params(self._lib, self._constants)
        self._own_state = ffi.new("rc_state *")
        if len(raw) != ffi.sizeof("rc_state"):
            raise ValueError("firmware state: the snapshot's rc_state has another size")
        ffi.memmove(self._own_state, raw, len(raw))
        self._sample = ffi.new("rc_sample *")
        self._command = ffi.new("rc_command *")
        self._out = ffi.new("rc_output *")

    @property
    def state(self) -> Any:
        """The C ``rc_state`` (a cffi struct; ``ffi.buffer`` of it is a snapshot)."""
        return self._state

    @property
    def c_params(self) -> Any:
        """The C ``rc_params`` the step runs with."""
        return self._params

    @property
    def library(self) -> FirmwareLibrary:
        """The compiled build."""
        return self._lib

    def reset(self, heading_rad: float) -> None:
        """Start from rest at a known heading (ValueError if it is not finite)."""
        if self._lib.lib.rc_reset(self._state, self._params, heading_rad) != self._lib.lib.RC_OK:
            raise ValueError(f"heading_rad: must be finite, got {heading_rad!r}")
        self.last_output = WheelCommand((0.0,) * self._n, (0.0,) * self._n)

    def step(self, sample: SensorSample, command: MotionCommand | None = None) -> WheelCommand:
        """One control period. ``command=None`` keeps the previous command."""
        n = self._n
        c_sample = self._sample
        ws = sample.wheel_speeds_mps
        if ws is not None and len(ws) == n and None not in ws:  # the common case, fast
            c_sample.wheel_mps[0:n] = ws
            c_sample.has_wheels = 1
            g, c = sample.gyro_rad_s, sample.compass_rad
            if g is None:
                c_sample.has_gyro = 0
            else:
                c_sample.has_gyro = 1
                c_sample.gyro_rad_s = g
            if c is None:
                c_sample.has_compass = 0
            else:
                c_sample.has_compass = 1
                c_sample.compass_rad = c
        else:
            set_sample(c_sample, sample, n)
        cmd = self._lib.ffi.NULL
        if command is not None:
            set_command(self._command, command)
            cmd = self._command
        out = self._out
        self._lib.lib.rc_step(self._state, self._params, c_sample, cmd, out)
        self.last_output = WheelCommand(tuple(out.speeds_mps[0:n]), tuple(out.voltages_v[0:n]))
        return self.last_output

    @property
    def heading_rad(self) -> float:
        """Estimated heading, rad, in [-π, π)."""
        return float(self._state.heading_rad)

    @property
    def heading_unwrapped_rad(self) -> float:
        """The unwrapped heading the controller tracks targets on, rad.

        ``θu = 2π·n + r`` in Python double: the float32 build keeps the whole turns n
        (``heading_turns``) apart from the remainder r in [-π, π); the double build
        keeps θu itself (n = 0, returned unchanged).
        """
        turns = int(self._state.heading_turns)
        remainder = float(self._state.heading_unwrapped_rad)
        return remainder if turns == 0 else 2.0 * math.pi * turns + remainder

    @property
    def heading_error_rad(self) -> float:
        """The last heading error, rad."""
        return float(self._state.heading_error_rad)

    @property
    def motor_current_a(self) -> float:
        """Estimated total motor current of the last period, A."""
        return float(self._state.motor_current_a)

    @property
    def command(self) -> MotionCommand:
        """The command being followed (the last accepted one)."""
        c = self._state.command
        return MotionCommand(float(c.vx_mps), float(c.vy_mps), float(c.heading_rad),
                             heading_unwrapped=bool(c.heading_unwrapped),
                             yaw_rate_rad_s=float(c.yaw_rate_rad_s) if c.has_yaw_rate else None)

    @property
    def estimator(self) -> FirmwareController:
        """The estimator's view (``diagnostics``, ``heading_rad``): the controller itself,
        whose state holds both."""
        return self

    @property
    def rejected_commands(self) -> int:
        """Non-finite commands ignored since construction."""
        return int(self._state.counters.rejected_commands)

    @property
    def diagnostics(self) -> EstimatorDiagnostics:
        """The estimator's rejection counters, as the Python estimators report them."""
        c = self._state.counters
        return EstimatorDiagnostics(c.rejected_gyro, c.rejected_encoder, c.rejected_compass,
                                    c.gated_encoder, c.gated_compass)


def command_timeout_periods(timeout_s: float, period_s: float) -> int:
    """The watchdog timeout in control periods: the largest n with n·period ≤ timeout
    (the loop stops a robot once more than n periods have passed without a command,
    as :class:`robot_ctrl.runtime.ControlLoop` does once more than ``timeout_s`` have)."""
    if not (timeout_s > 0 and period_s > 0):
        raise ValueError("timeout_s and period_s: must be > 0")
    n = 0
    while (n + 1) * period_s <= timeout_s:
        n += 1
    return max(n, 1)


class FirmwareBatch:
    """Firmware controllers of many robots in contiguous C arrays, stepped in one call.

    Each robot is an ``rc_loop`` (its ``rc_state`` and radio watchdog) with its own
    ``rc_params``; :meth:`step` runs ``rc_loop_step_batch`` over all of them. The
    readings, commands and outputs are numpy views of the C arrays (:attr:`samples`,
    :attr:`commands`, :attr:`has_command`, :attr:`outputs`, :attr:`loops`), so a
    simulator fills and reads them without a Python call per robot.
    :meth:`add` returns a :class:`FirmwareController` bound to the robot's slot (its
    ``reset``, ``heading_rad``, ``diagnostics`` act on the batch's state).

    Args:
        precision: "double" or "float32" (every robot of a batch shares the build).
        command_timeout_s: the radio watchdog, s (robot_ctrl.runtime's default 0.25 s).
    """

    def __init__(self, precision: str = "double", command_timeout_s: float = 0.25) -> None:
        _check_precision(precision)
        self.precision = precision
        self.command_timeout_s = float(command_timeout_s)
        self._controllers: list[FirmwareController] = []
        self._attach(build(precision), b"", b"")

    # --------------------------------------------------------------- storage

    def _attach(self, lib: FirmwareLibrary, loop_bytes: bytes, params_bytes: bytes) -> None:
        """(Re)allocate the arrays for the present robots, loops and parameters from the
        bytes of their C arrays."""
        import numpy as np

        self._lib = lib
        ffi = lib.ffi
        n = len(self._controllers)
        size = max(n, 1)
        self._loops = ffi.new("rc_loop[]", size)
        self._params = ffi.new("rc_params[]", size)
        self._samples = ffi.new("rc_sample[]", size)
        self._commands = ffi.new("rc_command[]", size)
        self._has = ffi.new("uint8_t[]", size)
        self._outputs = ffi.new("rc_output[]", size)
        if loop_bytes:
            ffi.memmove(self._loops, loop_bytes, len(loop_bytes))
        if params_bytes:
            ffi.memmove(self._params, params_bytes, len(params_bytes))
        real = np.float64 if self.precision == "double" else np.float32
        w = lib.max_wheels

        def view(array: Any, ctype: str, fields: dict[str, tuple[tuple[str, ...], Any]]) -> Any:
            dtype = np.dtype({
                "names": list(fields),
                "formats": [f[1] for f in fields.values()],
                "offsets": [ffi.offsetof(ctype, *f[0]) for f in fields.values()],
                "itemsize": ffi.sizeof(ctype)})
            return np.frombuffer(ffi.buffer(array), dtype=dtype)[:n]

        self.samples = view(self._samples, "rc_sample", {
            "wheel_mps": (("wheel_mps",), (real, (w,))),
            "gyro_rad_s": (("gyro_rad_s",), real),
            "compass_rad": (("compass_rad",), real),
            "has_wheels": (("has_wheels",), np.uint8),
            "has_gyro": (("has_gyro",), np.uint8),
            "has_compass": (("has_compass",), np.uint8)})
        self.commands = view(self._commands, "rc_command", {
            "vx_mps": (("vx_mps",), real),
            "vy_mps": (("vy_mps",), real),
            "heading_rad": (("heading_rad",), real),
            "heading_unwrapped": (("heading_unwrapped",), np.uint8)})
        self.outputs = view(self._outputs, "rc_output", {
            "speeds_mps": (("speeds_mps",), (real, (w,))),
            "voltages_v": (("voltages_v",), (real, (w,))),
            "heading_rad": (("heading_rad",), real)})
        self.loops = view(self._loops, "rc_loop", {
            "heading_rad": (("ctl", "heading_rad"), real),
            "vx_mps": (("ctl", "command", "vx_mps"), real),
            "vy_mps": (("ctl", "command", "vy_mps"), real),
            "command_heading_rad": (("ctl", "command", "heading_rad"), real),
            "watchdog_stops": (("watchdog_stops",), np.uint32),
            "steps": (("steps",), np.uint32)})
        self.has_command = np.frombuffer(ffi.buffer(self._has), dtype=np.uint8)[:n]
        # Plain views of single fields (no structured-array lookup per period).
        self.wheel_mps = self.samples["wheel_mps"]
        self.gyro_rad_s = self.samples["gyro_rad_s"]
        self.compass_rad = self.samples["compass_rad"]
        self.has_wheels = self.samples["has_wheels"]
        self.has_gyro = self.samples["has_gyro"]
        self.has_compass = self.samples["has_compass"]
        self.speeds_mps = self.outputs["speeds_mps"]
        self.voltages_v = self.outputs["voltages_v"]
        commanded = getattr(self, "commanded", np.zeros(0, dtype=np.uint8))
        self.commanded = np.zeros(n, dtype=np.uint8)
        self.commanded[:len(commanded)] = commanded[:n]

        # What a simulator logs: the estimate and the command in force.
        self.log_heading_rad = self.loops["heading_rad"]
        self.log_vx_mps = self.loops["vx_mps"]
        self.log_vy_mps = self.loops["vy_mps"]
        self.log_command_heading_rad = self.loops["command_heading_rad"]

    def __len__(self) -> int:
        return len(self._controllers)

    def __contains__(self, controller: object) -> bool:
        return any(c is controller for c in self._controllers)

    def set_command(self, index: int, command: MotionCommand) -> None:
        """Write robot ``index``'s command row and mark it :attr:`commanded` (a team AI
        that re-sends its command every period, as ``sim2d.hardware.SimRadio``)."""
        set_command(self._commands[index], command)
        self.commanded[index] = 1

    def state_pointer(self, index: int) -> Any:
        """The ``rc_state *`` of robot ``index``."""
        return self._lib.ffi.addressof(self._loops[index], "ctl")

    def controller(self, index: int) -> FirmwareController:
        """The controller bound to robot ``index``."""
        return self._controllers[index]

    def add(self, mode: str, params: RobotParams, config: EstimatorConfig,
            dt_s: float = 1.0 / 140.0, gains: ControllerGains | None = None,
            heading_rad: float = 0.0) -> FirmwareController:
        """Add a robot at rest at ``heading_rad``; returns its bound controller."""
        ctrl = FirmwareController(mode, params, config, dt_s, gains, self.precision,
                                  library=self._lib)
        ffi, lib = self._lib.ffi, self._lib.lib
        n = len(self._controllers)
        old = bytes(ffi.buffer(self._loops, ffi.sizeof("rc_loop") * n))
        old_params = bytes(ffi.buffer(self._params, ffi.sizeof("rc_params") * n))
        loop = ffi.new("rc_loop *")
        timeout = command_timeout_periods(self.command_timeout_s, dt_s)
        if lib.rc_loop_init(loop, ctrl.c_params, MODES[mode], timeout) != lib.RC_OK:
            raise ValueError("rc_loop_init refused the configuration")
        self._controllers.append(ctrl)
        old_commands = bytes(ffi.buffer(self._commands, ffi.sizeof("rc_command") * n))
        self._attach(self._lib, old + bytes(ffi.buffer(loop)),
                     old_params + bytes(ffi.buffer(ctrl.c_params)))
        ffi.memmove(self._commands, old_commands, len(old_commands))
        ctrl._slot = (self, len(self._controllers) - 1)
        ctrl.reset(heading_rad)
        return ctrl

    # ------------------------------------------------------------------ step

    def step(self) -> None:
        """One control period of every robot, from :attr:`samples` and the commands
        flagged in :attr:`has_command` into :attr:`outputs`."""
        n = len(self._controllers)
        self._lib.lib.rc_loop_step_batch(n, self._loops, self._params, self._samples,
                                         self._commands, self._has, self._outputs)

    # -------------------------------------------------------------- pickling

    def __getstate__(self) -> dict[str, Any]:
        ffi = self._lib.ffi
        n = len(self._controllers)
        return {"precision": self.precision, "command_timeout_s": self.command_timeout_s,
                "controllers": self._controllers,
                "loops": bytes(ffi.buffer(self._loops, ffi.sizeof("rc_loop") * n)),
                "params": bytes(ffi.buffer(self._params, ffi.sizeof("rc_params") * n)),
                "samples": bytes(ffi.buffer(self._samples, ffi.sizeof("rc_sample") * n)),
                "commands": bytes(ffi.buffer(self._commands, ffi.sizeof("rc_command") * n)),
                "has": bytes(ffi.buffer(self._has, n)),
                "commanded": bytes(self.commanded)}

    def __setstate__(self, state: dict[str, Any]) -> None:
        _check_precision(state["precision"])
        self.precision = state["precision"]
        self.command_timeout_s = float(state["command_timeout_s"])
        self._controllers = list(state["controllers"])
        lib = build(self.precision)
        ffi = lib.ffi
        n = len(self._controllers)
        for key, ctype in (("loops", "rc_loop"), ("params", "rc_params"),
                           ("samples", "rc_sample"), ("commands", "rc_command")):
            if len(state[key]) != ffi.sizeof(ctype) * n:
                raise ValueError(f"firmware batch: the snapshot's {ctype} array has another "
                                 "size")
        if len(state["has"]) != n:
            raise ValueError("firmware batch: the snapshot's command flags have another size")
        import numpy as np

        commanded = np.frombuffer(state["commanded"], dtype=np.uint8)
        if len(commanded) != n:
            raise ValueError("firmware batch: the snapshot's command marks have another size")
        self.commanded = commanded.copy()
        self._attach(lib, state["loops"], state["params"])
        ffi.memmove(self._samples, state["samples"], len(state["samples"]))
        ffi.memmove(self._commands, state["commands"], len(state["commands"]))
        ffi.memmove(self._has, state["has"], n)


__all__ = [
    "PRECISIONS",
    "FirmwareBatch",
    "FirmwareController",
    "FirmwareLibrary",
    "build",
    "cdef_text",
    "command_timeout_periods",
    "fill_params",
    "find_compiler",
    "set_command",
    "set_sample",
    "set_sample_row",
]
