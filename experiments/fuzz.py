"""Fuzzing: the registry of fuzz targets and the runner behind ``smallsize fuzz``.

A :class:`vision.fuzzing.FuzzTarget` is a named pair of a Hypothesis strategy (the
inputs) and a check (one input through a reader and what comes after it). Its
contract: the check either succeeds or raises one of the target's ``allowed``
error types; any other exception (a traceback a user would see) is a *crash*, and
so is a wrong result a check can see (an ``AssertionError``).

Targets (:data:`TARGETS`; :func:`register` adds more — call it here, or in a module
imported here, so that the command line sees the target):

* vision's readers (:data:`vision.fuzzing.VISION_TARGETS`: ``calibration``,
  ``colors``, ``video``, ``frames``, ``csv``; allowed: ``vision.errors.InputError``);
* ``controller-toml`` — :func:`robot_ctrl.config_file.config_from_toml`; ``sim-toml`` —
  :func:`sim2d.config.sim_config_from_toml`: the default file with values replaced,
  lines dropped or repeated, and byte mutations. Allowed: ``ValueError`` (their
  documented error);
* what arrives over the network or in league files (:mod:`experiments.fuzz_net`):
  ``sim-packets`` (``sim serve``'s datagram handler), ``ssl-log`` (the SSL log reader),
  ``referee-message`` (the team client's reading of the game controller).

:func:`run_target` runs one target for a time or a number of inputs (batches of
Hypothesis examples from seeds derived from one seed, so a run is repeatable),
counts the inputs tried, shrinks each crash to a small input and hands it to a
callback (the command line saves it to a file); a watchdog reports an input that
hangs. ``smallsize fuzz`` is its command line (:mod:`experiments.cli.fuzz`).
Needs Hypothesis (the ``test`` extra).
"""

from __future__ import annotations

import hashlib
import math
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, Phase, Verbosity, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st

from vision.fuzzing import KIND, SEED, VISION_TARGETS, FuzzTarget, Gen

__all__ = ["TARGETS", "Crash", "FuzzResult", "FuzzTarget", "register", "run_target"]


@dataclass(frozen=True)
class Crash:
    """An input that broke a target's contract (shrunk by Hypothesis).

    Attributes:
        target: the target's name.
        error: ``"Type: message"`` of the exception (first line).
        where: the innermost frame of the traceback (``file:line in function``).
        traceback: the whole traceback.
        data: the input as a file's bytes; suffix: its extension.
    """

    target: str
    error: str
    where: str
    traceback: str
    data: bytes
    suffix: str

    @property
    def signature(self) -> tuple[str, str]:
        """(exception type, where): crashes with one signature are one bug."""
        return (self.error.split(":", 1)[0], self.where)

    @property
    def digest(self) -> str:
        """The first 12 hex digits of the input's SHA-256 (for a file name)."""
        return hashlib.sha256(self.data).hexdigest()[:12]


@dataclass
class FuzzResult:
    """What one run of a target found.

    Attributes:
        target: its name.
        inputs: inputs tried (shrinking steps included).
        seconds: time spent, s.
        crashes: one :class:`Crash` per distinct signature, in the order found.
    """

    target: str
    inputs: int = 0
    seconds: float = 0.0
    crashes: list[Crash] = field(default_factory=list)


TARGETS: dict[str, FuzzTarget] = {}
"""The registered targets by name."""


def register(target: FuzzTarget) -> FuzzTarget:
    """Add (or replace) a target of :data:`TARGETS`; returns it."""
    TARGETS[target.name] = target
    return target


# ---------------------------------------------------------------------- runner


def run_target(target: FuzzTarget, *, seconds: float | None = None,
               max_inputs: int | None = None, seed: int = 0, batch: int = 250,
               on_crash: Callable[[Crash], None] | None = None,
               max_crashes: int = 5, hang_seconds: float | None = None,
               on_hang: Callable[[Crash], None] | None = None) -> FuzzResult:
    """Feed ``target`` generated inputs until ``seconds`` pass or ``max_inputs`` were tried
    (at least one must be given), or ``max_crashes`` distinct crashes were found.

    Inputs come in batches of ``batch`` Hypothesis examples, batch k from the seed
    ``(seed, k)``, so the same arguments try the same inputs. A crash is shrunk by
    Hypothesis; the smallest failing input goes to ``on_crash`` as soon as it is known
    (crashes whose signature was seen already are not reported again).

    A hang cannot be stopped from Python (it is native code, such as a parser loop): with
    ``hang_seconds``, a watchdog thread hands an input still running after that long to
    ``on_hang`` (error ``"Hang: ..."``, the traceback where it hangs) — the caller saves
    it and ends the process.
    """
    if seconds is None and max_inputs is None:
        raise ValueError("run_target: give seconds or max_inputs")
    result = FuzzResult(target.name)
    start = time.monotonic()
    deadline = math.inf if seconds is None else start + seconds
    limit = math.inf if max_inputs is None else max_inputs
    strategy = target.inputs()
    seen: set[tuple[str, str]] = set()
    failing: list[Crash] = []
    running: list[tuple[float, Any]] = []  # (start, input) of the input being checked
    watchdog = _Watchdog(target, running, hang_seconds, on_hang)

    with tempfile.TemporaryDirectory(prefix=f"smallsize-fuzz-{target.name}-") as tmp, \
            watchdog:
        workdir = Path(tmp)

        def one(case: Any) -> None:
            if time.monotonic() >= deadline or result.inputs >= limit:
                return  # the budget is spent: let Hypothesis finish the batch idle
            result.inputs += 1
            running[:] = [(time.monotonic(), case)]
            try:
                target.check(case, workdir)
            except target.allowed:
                return
            except Exception as exc:  # a crash: record it, let Hypothesis shrink it
                failing.append(_crash(target, case, exc))
                raise
            finally:
                running.clear()

        k = 0
        while (time.monotonic() < deadline and result.inputs < limit
               and len(result.crashes) < max_crashes):
            failing.clear()
            test = settings(max_examples=batch, deadline=None, database=None,
                            derandomize=False, phases=(Phase.generate, Phase.shrink),
                            suppress_health_check=list(HealthCheck),
                            report_multiple_bugs=False, print_blob=False,
                            verbosity=Verbosity.quiet)(given(strategy)(one))
            test = hypothesis_seed(_batch_seed(seed, k))(test)
            try:
                test()
            except Exception:
                if not failing:
                    raise  # Hypothesis itself failed (a bad strategy): not the target's crash
                crash = failing[-1]  # the last failure Hypothesis replays is the shrunk one
                if crash.signature not in seen:
                    seen.add(crash.signature)
                    result.crashes.append(crash)
                    if on_crash is not None:
                        on_crash(crash)
            k += 1
    result.seconds = time.monotonic() - start
    return result


class _Watchdog:
    """A thread that reports an input running for longer than ``hang_seconds`` (once)."""

    def __init__(self, target: FuzzTarget, running: list[tuple[float, Any]],
                 hang_seconds: float | None, on_hang: Callable[[Crash], None] | None) -> None:
        self.target, self.running = target, running
        self.hang_seconds, self.on_hang = hang_seconds, on_hang
        self.stop = threading.Event()
        self.thread: threading.Thread | None = None

    def __enter__(self) -> _Watchdog:
        if self.hang_seconds is not None and self.on_hang is not None:
            self.thread = threading.Thread(target=self._watch, name="fuzz-watchdog",
                                           daemon=True)
            self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        if self.thread is not None:
            self.thread.join()

    def _watch(self) -> None:
        assert self.hang_seconds is not None and self.on_hang is not None
        main = threading.main_thread().ident
        while not self.stop.wait(min(1.0, self.hang_seconds / 4)):
            current = list(self.running)
            if not current or time.monotonic() - current[0][0] < self.hang_seconds:
                continue
            frame = sys._current_frames().get(main) if main is not None else None
            stack = "".join(traceback.format_stack(frame)) if frame is not None else ""
            where = "?"
            if frame is not None:
                where = f"{Path(frame.f_code.co_filename).name}:{frame.f_lineno} in " \
                        f"{frame.f_code.co_name}"
            try:
                data = self.target.to_bytes(current[0][1])
            except Exception as err:
                data = f"(input not saved: {err})".encode()
            self.on_hang(Crash(self.target.name, f"Hang: no result after "
                               f"{self.hang_seconds:g} s", where, stack, data,
                               self.target.suffix))
            return


def _batch_seed(seed: int, k: int) -> int:
    return int.from_bytes(hashlib.sha256(f"{seed}:{k}".encode()).digest()[:8], "little")


def _crash(target: FuzzTarget, case: Any, exc: BaseException) -> Crash:
    frames = traceback.extract_tb(exc.__traceback__)
    inner = frames[-1] if frames else None
    where = f"{Path(inner.filename).name}:{inner.lineno} in {inner.name}" if inner else "?"
    first = " ".join(str(exc).split())[:300]
    try:
        data = target.to_bytes(case)
    except Exception as err:  # still report the crash
        data = f"(input not saved: {err})\n{case!r}"[:100000].encode()
    return Crash(target.name, f"{type(exc).__name__}: {first}", where,
                 "".join(traceback.format_exception(exc)), data, target.suffix)


# ------------------------------------------------------------------------- TOML


@st.composite
def toml_text(draw: st.DrawFn, base: str) -> bytes:
    """A TOML file: ``base`` with values replaced, lines dropped, repeated or added, then
    (1 in 5) byte edits; or (1 in 20) random text."""
    kind, g = draw(KIND), Gen(draw(SEED))
    if kind == 0:
        return g.text(300).encode("utf-8", "surrogatepass")
    lines = base.splitlines()
    for _ in range(g.randint(0, 6)):
        if not lines:
            break
        i = g.randrange(len(lines))
        op = g.randrange(6)
        if op <= 2 and "=" in lines[i]:
            lines[i] = lines[i].split("=", 1)[0] + "= " + g.toml_value()
        elif op == 3:
            del lines[i]
        elif op == 4:
            lines.insert(i, lines[i])
        else:
            lines.insert(i, f"unknown_{g.randrange(10)} = {g.toml_value()}")
    data = ("\n".join(lines) + "\n").encode()
    if kind >= 16:
        data = g.mutate(data)
    return data


@cache
def _controller_toml() -> str:
    from robot_ctrl.config_file import config_to_toml
    from robot_ctrl.params import ControllerConfig

    return config_to_toml(ControllerConfig())


@cache
def _sim_toml() -> str:
    from sim2d.config import SimConfig, sim_config_to_toml

    return sim_config_to_toml(SimConfig())


def _check_controller_toml(data: bytes, workdir: Path) -> None:
    from robot_ctrl.config_file import config_from_toml

    config_from_toml(data.decode("utf-8", "replace"))


def _check_sim_toml(data: bytes, workdir: Path) -> None:
    from sim2d.config import sim_config_from_toml

    sim_config_from_toml(data.decode("utf-8", "replace"))


# ------------------------------------------------------------------- the targets


def _identity(data: bytes) -> bytes:
    return data


for _target in VISION_TARGETS.values():
    register(_target)
register(FuzzTarget("controller-toml", "robot controller TOML (robot_ctrl config_from_toml)",
                    lambda: toml_text(_controller_toml()), _check_controller_toml,
                    (ValueError,), _identity, ".toml"))
register(FuzzTarget("sim-toml", "simulator TOML (sim2d sim_config_from_toml)",
                    lambda: toml_text(_sim_toml()), _check_sim_toml, (ValueError,), _identity,
                    ".toml"))


def _register_network_targets() -> None:
    from experiments.fuzz_net import targets

    for target in targets():
        register(target)


_register_network_targets()
