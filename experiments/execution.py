"""One execution layer for every parallel command: a process pool here, or a Ray cluster.

:func:`run_tasks` is ``[func(item) for item in items]`` on a :class:`Backend`:

* ``local``: :func:`experiments.outputs.pool_map` (``jobs`` worker processes that ignore
  Ctrl-C; an interrupt terminates and joins them);
* ``ray``: one Ray task per item (``max_retries=3``: a worker killed mid-task is run
  again), on the cluster at ``address`` (``HOST:PORT`` or ``auto``) or on a local Ray
  instance of ``jobs`` CPUs started for the call and shut down after it. Ray is imported
  only here, only then (``pip install '.[cluster]'``).

Whatever the backend, the results come back in **item order** (never completion order)
and ``on_result`` sees them in that order, so a command's output is a pure function of
its tasks' specs and seeds. An object every task needs (``shared``) goes to Ray's object
store once (``ray.put``) and each task receives it as ``func(shared, item)``.

A task that raises does not stop the others: when all have finished, :class:`TaskError`
lists each failure with its index and the item's description (spec and seed). On Ctrl-C
the Ray tasks are cancelled (``ray.cancel(force=True)``) and a Ray instance started here
is shut down before the KeyboardInterrupt propagates.

One progress bar (tqdm, passed in) counts the tasks; its postfix shows done / running /
failed.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from experiments.outputs import interrupt_pending, pool_map

T = TypeVar("T")
R = TypeVar("R")

BACKENDS: tuple[str, ...] = ("local", "ray")
RAY_MAX_RETRIES = 3
"""Times Ray runs a task again after its worker process died (not after an exception)."""
RAY_TASK_NAME = "smallsize_task"
"""Ray's name of every task (a worker running one is titled ``ray::smallsize_task``)."""
_CONNECT_TIMEOUT_S = 3.0
_WAIT_S = 0.5


class BackendError(Exception):
    """A backend that cannot be used (one line naming the option): exit status 2."""


@dataclass(frozen=True)
class TaskFailure:
    """One task that raised.

    Attributes:
        index: position of the task in the item list.
        task: the item's description (its spec and seed).
        error: ``ExceptionType: message`` of what it raised, one line.
    """

    index: int
    task: str
    error: str

    def line(self) -> str:
        """The one-line report of the failure."""
        return f"task {self.index} ({self.task}) failed: {self.error}"


class TaskError(Exception):
    """Some tasks raised; the others finished. ``failures`` in item order."""

    def __init__(self, failures: Sequence[TaskFailure], total: int) -> None:
        self.failures = tuple(failures)
        self.total = total
        super().__init__(f"{len(self.failures)} of {total} task(s) failed: "
                         + "; ".join(f.line() for f in self.failures))


@dataclass(frozen=True)
class Backend:
    """Where tasks run.

    Attributes:
        kind: "local" (worker processes on this machine) or "ray".
        jobs: local worker processes (≥ 1); with Ray and no ``address``, the CPUs of the
            local Ray instance started for the run.
        address: Ray's cluster address, ``HOST:PORT`` or ``auto``; None starts a local
            Ray instance. Only with ``kind == "ray"``.
    """

    kind: str = "local"
    jobs: int = 1
    address: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in BACKENDS:
            raise BackendError(f"--backend: must be one of {', '.join(BACKENDS)}, "
                               f"got {self.kind!r}")
        if isinstance(self.jobs, bool) or not isinstance(self.jobs, int) or self.jobs < 1:
            raise BackendError(f"--jobs: must be an integer >= 1, got {self.jobs!r}")
        if self.address is not None and self.kind != "ray":
            raise BackendError("--address: only with --backend ray (the local backend "
                               "runs on this machine)")

    def describe(self) -> str:
        """E.g. ``local, 2 job(s)`` or ``ray at 127.0.0.1:6379``."""
        if self.kind == "local":
            return f"local, {self.jobs} job(s)"
        return f"ray at {self.address}" if self.address else f"ray, local instance of " \
            f"{self.jobs} CPU(s)"


LOCAL = Backend()
"""One process, this one."""


class ProgressBar(Protocol):
    """What :func:`run_tasks` needs of a progress bar (a ``tqdm``)."""

    def update(self, n: int = 1) -> object: ...

    def set_postfix(self, ordered_dict: object = None, refresh: bool = True,
                    **kwargs: object) -> None: ...


# ----------------------------------------------------------------- the tasks


@dataclass(frozen=True)
class _Failed:
    """What a guarded task returns instead of raising."""

    error: str


def _one_line(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}"


def _guarded(func: Callable[..., R], shared: object, use_shared: bool, item: object
             ) -> R | _Failed:
    """``func([shared,] item)``, an exception turned into :class:`_Failed`."""
    try:
        return func(shared, item) if use_shared else func(item)
    except Exception as exc:  # reported with the task's spec; the others go on
        return _Failed(_one_line(exc))


def _ray_entry(func: Callable[..., R], shared: object, use_shared: bool, item: object
               ) -> R | _Failed:
    """The body of every Ray task (module-level: workers import it by name)."""
    return _guarded(func, shared, use_shared, item)


# -------------------------------------------------------------------- helpers


def _postfix(bar: ProgressBar | None, done: int, running: int, failed: int) -> None:
    if bar is not None:
        bar.set_postfix(done=done, running=running, failed=failed, refresh=False)


def import_ray() -> Any:
    """The ``ray`` module, or BackendError telling how to install it."""
    try:
        import ray
    except ImportError:
        raise BackendError("--backend ray: Ray is not installed; pip install '.[cluster]'"
                           ) from None
    return ray


def check_address(address: str) -> None:
    """Raise BackendError unless ``address`` is ``auto`` or a ``HOST:PORT`` that accepts a
    TCP connection (Ray's GCS port), within 3 s."""
    if address == "auto":
        return
    host, sep, port = address.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise BackendError(f"--address: expected HOST:PORT or auto, got {address!r}")
    try:
        with socket.create_connection((host, int(port)), timeout=_CONNECT_TIMEOUT_S):
            pass
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise BackendError(f"--address {address}: no Ray cluster answers there "
                           f"({reason})") from None


def _restore_handlers(handlers: dict[int, object]) -> None:
    """Put back the Python SIGINT/SIGTERM handlers (and their C-level trampoline) that
    Ray's start-up replaced: Ctrl-C must stay the command's (exit 130)."""
    if threading.current_thread() is not threading.main_thread():
        return
    for sig, handler in handlers.items():
        if handler is not None:
            with contextlib.suppress(ValueError, OSError, TypeError):
                signal.signal(sig, handler)


def connect_ray(backend: Backend) -> tuple[Any, bool]:
    """Ray, initialised for ``backend``; and whether this call initialised it (and must
    shut it down). Raises BackendError (not installed, unreachable address)."""
    ray = import_ray()
    if ray.is_initialized():
        return ray, False
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    if backend.address is not None:
        check_address(backend.address)
    kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": logging.ERROR,
                              "log_to_driver": False, "configure_logging": True}
    os.environ.setdefault("RAY_DEDUP_LOGS", "0")
    os.environ.setdefault("RAY_ACCEL_ENV_VAR_OVERRIDE_ON_ZERO", "0")
    try:
        if backend.address is None:
            ray.init(num_cpus=backend.jobs, **kwargs)
        else:
            ray.init(address=backend.address, **kwargs)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        where = backend.address or "a local instance"
        raise BackendError(f"--address {where}: cannot connect to Ray: "
                           f"{' '.join(str(exc).split())[:200]}") from None
    finally:
        _restore_handlers(handlers)
    return ray, True


def _local(func: Callable[..., R], items: list[object], backend: Backend, shared: object,
           use_shared: bool, on_result: Callable[[int, R | _Failed], None]) -> list[R | _Failed]:
    task = functools.partial(_guarded, func, shared, use_shared)
    index = iter(range(len(items)))
    return pool_map(task, items, backend.jobs, on_result=lambda r: on_result(next(index), r))


def _ray(func: Callable[..., R], items: list[object], backend: Backend, shared: object,
         use_shared: bool, on_result: Callable[[int, R | _Failed], None],
         running: Callable[[int], None]) -> list[R | _Failed]:
    ray, started = connect_ray(backend)
    refs: list[Any] = []
    pending: list[Any] = []
    try:
        remote = ray.remote(max_retries=RAY_MAX_RETRIES, num_cpus=1,
                            name=RAY_TASK_NAME)(_ray_entry)
        shared_arg = ray.put(shared) if use_shared else None  # once, not per task
        refs = [remote.remote(func, shared_arg, use_shared, item) for item in items]
        slot = {ref: i for i, ref in enumerate(refs)}
        results: list[Any] = [None] * len(items)
        arrived = [False] * len(items)
        pending = list(refs)
        reported = 0
        while pending:
            ready, pending = ray.wait(pending, num_returns=1, timeout=_WAIT_S)
            if interrupt_pending():  # Ray's native wait swallows a KeyboardInterrupt
                raise KeyboardInterrupt
            for ref in ready:
                i = slot[ref]
                try:
                    results[i] = ray.get(ref)
                except ray.exceptions.RayError as exc:  # retries used up, or cancelled
                    results[i] = _Failed(_one_line(getattr(exc, "cause", None) or exc))
                arrived[i] = True
            while reported < len(items) and arrived[reported]:  # item order
                on_result(reported, results[reported])
                reported += 1
            running(len(pending))
        return results
    except BaseException:
        for ref in pending:
            with contextlib.suppress(Exception):  # finished already, or the cluster is gone
                ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()


def run_tasks(func: Callable[..., R], items: Iterable[T], backend: Backend = LOCAL, *,
              shared: object = None, use_shared: bool = False,
              on_result: Callable[[R], None] | None = None,
              describe: Callable[[T], str] = repr,
              bar: ProgressBar | None = None) -> list[R]:
    """``[func(item) for item in items]`` (``func(shared, item)`` with ``use_shared``) on
    ``backend``, in item order.

    ``func`` must be a module-level function (workers import it by name) and each result a
    pure function of its item. ``on_result`` sees every result in item order; ``bar`` is
    advanced once per task. Raises :class:`TaskError` after all tasks have finished when
    any raised (``describe(item)`` names it), :class:`BackendError` for a backend that
    cannot be used; a KeyboardInterrupt stops every task first.
    """
    items = list(items)
    done = failed = 0
    failures: list[TaskFailure] = []
    concurrency = backend.jobs if backend.kind == "local" else len(items)

    def arrived(i: int, result: R | _Failed) -> None:
        nonlocal done, failed
        if isinstance(result, _Failed):
            failed += 1
            failures.append(TaskFailure(i, describe(items[i]), result.error))
        else:
            done += 1
            if on_result is not None:
                on_result(result)
        left = len(items) - done - failed
        _postfix(bar, done, min(left, concurrency), failed)
        if bar is not None:
            bar.update(1)  # refreshes the postfix too

    def running(n: int) -> None:
        _postfix(bar, done, n, failed)

    _postfix(bar, 0, min(len(items), concurrency), 0)
    if backend.kind == "ray":
        results = _ray(func, items, backend, shared, use_shared, arrived, running)
    else:
        results = _local(func, items, backend, shared, use_shared, arrived)
    if failures:
        raise TaskError(failures, len(items))
    return results  # type: ignore[return-value]


# ---------------------------------------------------------------- probe tasks


@dataclass(frozen=True)
class Probe:
    """A task that checks the execution layer: sleeps, then returns ``value ** 2`` or
    raises ValueError.

    Attributes:
        value: what to square.
        sleep_s: how long to wait first, s (≥ 0).
        fail: raise instead of returning.
    """

    value: int
    sleep_s: float = 0.0
    fail: bool = False


def probe(spec: Probe) -> int:
    """Run a :class:`Probe` (the empty task of ``bench study``'s overhead figure)."""
    if spec.sleep_s > 0:
        time.sleep(spec.sleep_s)
    if spec.fail:
        raise ValueError(f"probe {spec.value} was told to fail")
    return spec.value ** 2


def probe_with(offset: int, spec: Probe) -> int:
    """:func:`probe` plus a shared ``offset`` (checks the object-store path)."""
    return offset + probe(spec)


__all__ = [
    "BACKENDS",
    "LOCAL",
    "RAY_MAX_RETRIES",
    "RAY_TASK_NAME",
    "Backend",
    "BackendError",
    "Probe",
    "ProgressBar",
    "TaskError",
    "TaskFailure",
    "check_address",
    "connect_ray",
    "import_ray",
    "probe",
    "probe_with",
    "run_tasks",
]
