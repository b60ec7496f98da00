"""The output discipline of every command that writes files, and interrupt-safe workers.

Every file a command writes goes through an :class:`OutputSet`:

* each output is written to a temporary file **beside** its target (same folder, so the
  rename is atomic; same extension, so OpenCV and matplotlib pick the right format),
  named ``.NAME.smallsize-tmp-PID-XXXXXXXX.EXT``;
* the targets are checked before any work starts (:func:`check_file`,
  :func:`check_folder`): not a folder (a file), its folder creatable and writable, not one
  of the command's inputs (resolved paths and ``os.path.samefile``), not an existing file
  unless ``force`` (a user-named file; the documented output *folders* may be rewritten);
* :meth:`OutputSet.commit` fsyncs every temporary and ``os.replace``\\ s it onto its target,
  all of them with SIGINT/SIGTERM deferred, so a multi-file output (a video with its
  calibration and truth) replaces the old files together or not at all;
* on any exception — a KeyboardInterrupt included — :meth:`OutputSet.discard` removes the
  temporaries (and folders the set created that are left empty); the old files stay
  byte-identical.

A folder output (:meth:`OutputSet.folder`) is a staging folder inside the target folder:
writers that take a folder write their fixed names there, and every file in it replaces
``target/name`` on commit.

:func:`pool_map` runs a function over items in worker processes that ignore SIGINT (the
terminal sends it to the whole process group) and take SIGTERM's default action; on an
interrupt the parent cancels what has not started and terminates and joins the workers.

Errors are :class:`OutputError` (a one-line message that names the option and the path);
the command line prints ``smallsize CMD: MESSAGE`` and exits 2.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")

TEMP_MARK = ".smallsize-tmp-"
"""Every temporary file or staging folder has this in its name."""

_COMMITTED: list[Path] = []


class OutputError(Exception):
    """An output that must not or cannot be written; the message is one line."""


# --------------------------------------------------------------------- checks


def _exists(path: Path) -> bool:
    return path.exists() or path.is_symlink()


def _same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name one file (resolved paths, or ``samefile`` when both
    exist: hard links, bind mounts)."""
    try:
        if a.resolve() == b.resolve():
            return True
    except OSError:
        pass
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _input_clash(target: Path, inputs: Iterable[str | os.PathLike[str] | None]) -> str | None:
    for given in inputs:
        if given is None or str(given) == "":
            continue
        if _same_file(target, Path(given)):
            return str(given)
    return None


def _creatable(option: str, path: Path) -> None:
    """Raise unless the missing folders up to ``path``'s parent can be created and the
    nearest existing one is a writable folder."""
    parent = path.parent
    while not _exists(parent) and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{option}: cannot create {path}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{option}: cannot create {path}: {parent} is not writable")


def check_file(path: str | os.PathLike[str], *, option: str = "--out",
               inputs: Iterable[str | os.PathLike[str] | None] = (),
               force: bool = False) -> Path:
    """Check a file output before any work: returns it as a Path or raises OutputError.

    Refused: a folder; a path whose folder cannot be created or written; one of
    ``inputs`` (even with ``force``); an existing file unless ``force``.
    """
    out = Path(path)
    if str(path) == "":
        raise OutputError(f"{option}: empty path")
    if out.is_dir():
        raise OutputError(f"{option}: {path} is a folder, not a file")
    clash = _input_clash(out, inputs)
    if clash is not None:
        what = "an input" if clash == str(path) else f"the input {clash}"
        raise OutputError(f"{option}: {path} is {what}; refusing to overwrite it")
    if _exists(out):
        if not force:
            raise OutputError(f"{option}: {path} exists; pass --force to replace it")
        if not os.access(out.parent, os.W_OK | os.X_OK):
            raise OutputError(f"{option}: cannot replace {path}: {out.parent} is not writable")
        return out
    _creatable(option, out)
    return out


def check_folder(path: str | os.PathLike[str], *, option: str = "--out",
                 inputs: Iterable[str | os.PathLike[str] | None] = (),
                 names: Iterable[str] = ()) -> Path:
    """Check an output folder before any work: returns it as a Path or raises OutputError.

    Refused: an existing file; a folder that cannot be created or written; a folder
    where one of the files ``names`` would replace one of ``inputs``.
    """
    out = Path(path)
    if str(path) == "":
        raise OutputError(f"{option}: empty path")
    if _exists(out) and not out.is_dir():
        raise OutputError(f"{option}: {path} is a file, not a folder")
    if out.is_dir():
        if not os.access(out, os.W_OK | os.X_OK):
            raise OutputError(f"{option}: cannot write into {path}: not writable")
    else:
        _creatable(option, out / "x")
    inputs = list(inputs)
    for name in names:
        clash = _input_clash(out / name, inputs)
        if clash is not None:
            raise OutputError(f"{option}: {out / name} would replace the input {clash}")
    return out


# ----------------------------------------------------------- deferred signals


@contextlib.contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block has finished, then raise KeyboardInterrupt
    if one arrived (main thread only; elsewhere the block just runs)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []

    def hold(signum: int, frame: object) -> None:
        caught.append(signum)
        _PENDING.append(signum)

    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(ValueError, OSError):  # not the main interpreter
            previous[sig] = signal.signal(sig, hold)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if caught:
        raise KeyboardInterrupt


_REDELIVER_S = 0.05
"""Delay before an interrupt that native code swallowed is delivered again."""

_PENDING: list[int] = []
"""Signals raised as KeyboardInterrupt since :func:`install_interrupts` (cleared by it)."""


def interrupt_pending() -> bool:
    """Whether a SIGINT/SIGTERM arrived since :func:`install_interrupts`."""
    return bool(_PENDING)


def install_interrupts() -> Callable[[], None]:
    """Make SIGINT and SIGTERM raise KeyboardInterrupt, reliably; returns the undo.

    A KeyboardInterrupt raised while native code is calling back into Python (numba's
    compiler notifying its object cache, ctypes or cffi callbacks) is printed as
    "Exception ignored" and dropped, and the command would run on. So the handler records
    every signal (:func:`interrupt_pending`, which :meth:`OutputSet.commit` checks before
    renaming anything), an unraisable KeyboardInterrupt is not printed, and the signal is
    delivered again after 50 ms until it lands in plain Python code.
    """
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    _PENDING.clear()

    def interrupt(signum: int, frame: object) -> None:
        _PENDING.append(signum)
        raise KeyboardInterrupt

    previous_hook = sys.unraisablehook

    def unraisable(info: object) -> None:
        if getattr(info, "exc_type", None) is KeyboardInterrupt:
            signum = _PENDING[-1] if _PENDING else signal.SIGINT
            timer = threading.Timer(_REDELIVER_S, os.kill, (os.getpid(), signum))
            timer.daemon = True
            timer.start()
            return
        previous_hook(info)

    previous = {sig: signal.signal(sig, interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    sys.unraisablehook = unraisable

    def undo() -> None:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        sys.unraisablehook = previous_hook

    return undo


# ---------------------------------------------------------------- output sets


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def temporary_name(target: Path) -> Path:
    """A fresh temporary path beside ``target`` with its extension."""
    stem = target.stem if target.suffix else target.name
    token = f"{os.getpid()}-{secrets.token_hex(4)}"
    return target.with_name(f".{stem}{TEMP_MARK}{token}{target.suffix}")


def committed() -> list[Path]:
    """Files committed since :func:`reset_committed` (what an interrupt leaves written)."""
    return list(_COMMITTED)


def reset_committed() -> None:
    """Forget the committed files (called when a command starts)."""
    _COMMITTED.clear()


class OutputSet:
    """Outputs written together: temporaries beside their targets, renamed on commit.

    ``with OutputSet(inputs=..., force=...) as out:`` — the block writes to the paths
    :meth:`file` and :meth:`folder` return; leaving it normally commits, an exception
    (KeyboardInterrupt included) discards. ``inputs`` are the command's input files (never
    replaced, even with ``force``); ``force`` allows replacing existing files named by
    :meth:`file`.
    """

    def __init__(self, *, inputs: Iterable[str | os.PathLike[str] | None] = (),
                 force: bool = False) -> None:
        self.inputs = [i for i in inputs if i is not None and str(i) != ""]
        self.force = force
        self._files: list[tuple[Path, Path, str]] = []      # (temporary, target, option)
        self._folders: list[tuple[Path, Path, str]] = []    # (staging folder, target, option)
        self._created: list[Path] = []                      # folders made here, deepest last
        self.done = False

    # -- reserve

    def _make_parents(self, folder: Path) -> None:
        missing = []
        p = folder
        while not _exists(p) and p != p.parent:
            missing.append(p)
            p = p.parent
        for d in reversed(missing):
            d.mkdir()
            self._created.append(d)

    def _taken(self, target: Path, option: str) -> None:
        for _, other, other_option in self._files:
            if _same_file(target, other):
                raise OutputError(f"{option}: {target} is also the output of {other_option}")

    def file(self, target: str | os.PathLike[str], option: str = "--out") -> Path:
        """Check ``target`` (:func:`check_file`) and return the temporary to write instead;
        its folder is created (and removed again on discard when left empty)."""
        out = check_file(target, option=option, inputs=self.inputs, force=self.force)
        self._taken(out, option)
        try:
            self._make_parents(out.parent if str(out.parent) else Path("."))
        except OSError as exc:
            raise OutputError(f"{option}: cannot create {out.parent}: {exc.strerror}") from None
        tmp = temporary_name(out)
        self._files.append((tmp, out, option))
        return tmp

    def folder(self, target: str | os.PathLike[str], option: str = "--out",
               names: Iterable[str] = ()) -> Path:
        """Check the folder ``target`` (:func:`check_folder`) and return a staging folder
        inside it; every file written there replaces ``target/NAME`` on commit."""
        out = check_folder(target, option=option, inputs=self.inputs, names=names)
        try:
            self._make_parents(out)
            stage = out / f"{TEMP_MARK}{os.getpid()}-{secrets.token_hex(4)}"
            stage.mkdir()
        except OSError as exc:
            raise OutputError(f"{option}: cannot create a folder in {out}: "
                              f"{exc.strerror}") from None
        self._folders.append((stage, out, option))
        return stage

    # -- finish

    def _plan(self) -> list[tuple[Path, Path, str]]:
        """Every (temporary, target, option) to rename, checked."""
        plan: list[tuple[Path, Path, str]] = []
        for tmp, target, option in self._files:
            if not tmp.is_file():
                raise OutputError(f"{option}: {target} was not written")
            if _exists(target) and not self.force:
                raise OutputError(f"{option}: {target} exists; pass --force to replace it")
            plan.append((tmp, target, option))
        for stage, target, option in self._folders:
            for item in sorted(stage.iterdir()):
                if not item.is_file():
                    raise OutputError(f"{option}: unexpected folder {item.name} in the output")
                final = target / item.name
                if final.is_dir():
                    raise OutputError(f"{option}: {final} is a folder, not a file")
                clash = _input_clash(final, self.inputs)
                if clash is not None:
                    raise OutputError(f"{option}: {final} would replace the input {clash}")
                plan.append((item, final, option))
        return plan

    def commit(self) -> list[Path]:
        """fsync every temporary and rename it onto its target (SIGINT/SIGTERM deferred
        until all are renamed); returns the targets. On an error nothing is renamed."""
        if self.done:
            return []
        with deferred_interrupts():
            try:
                if interrupt_pending():  # an interrupt that native code swallowed
                    raise KeyboardInterrupt
                plan = self._plan()
                for tmp, _, _ in plan:
                    _fsync_file(tmp)
            except BaseException:
                self._discard()
                raise
            done: list[Path] = []
            for tmp, target, option in plan:
                if target.is_file():  # a replaced file keeps its permissions
                    with contextlib.suppress(OSError):
                        shutil.copymode(target, tmp)
                try:
                    os.replace(tmp, target)
                except OSError as exc:
                    _COMMITTED.extend(done)
                    self._discard()
                    raise OutputError(f"{option}: cannot replace {target}: "
                                      f"{exc.strerror or exc}") from None
                done.append(target)
            _COMMITTED.extend(done)
            for folder in {t.parent for t in done}:
                _fsync_dir(folder)
            for stage, _, _ in self._folders:
                shutil.rmtree(stage, ignore_errors=True)
            self.done = True
            return done

    def _discard(self) -> None:
        for tmp, _, _ in self._files:
            with contextlib.suppress(OSError):
                tmp.unlink()
        for stage, _, _ in self._folders:
            shutil.rmtree(stage, ignore_errors=True)
        for folder in reversed(self._created):
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when empty
        self.done = True

    def discard(self) -> None:
        """Remove the temporaries and staging folders (and folders this set created that are
        left empty); no target is touched."""
        if self.done:
            return
        with deferred_interrupts():
            self._discard()

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: object) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


def write_text(path: str | os.PathLike[str], text: str, *, option: str = "--out",
               inputs: Iterable[str | os.PathLike[str] | None] = (),
               force: bool = True) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (its folder created); returns the path.

    ``force`` (default True for library callers) allows replacing an existing file.
    """
    with OutputSet(inputs=inputs, force=force) as out:
        tmp = out.file(path, option)
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
    return Path(path)


# -------------------------------------------------------------------- workers


def ignore_sigint() -> None:
    """Initializer of worker processes: Ctrl-C is the parent's to handle (the terminal
    sends SIGINT to the whole process group), SIGTERM ends the worker at once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started, terminate and join the workers of ``pool``.

    The pool's own manager thread cancels the pending items (``shutdown(cancel_futures=
    True)``) and fails the running ones when their workers are gone; cancelling futures
    from here instead would race with it (and print its traceback)."""
    with deferred_interrupts():
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            with contextlib.suppress(Exception):
                p.terminate()
        for p in processes:
            with contextlib.suppress(Exception):
                p.join(2.0)
                if p.is_alive():
                    p.kill()
                    p.join(2.0)


def pool_map(func: Callable[[T], R], items: Iterable[T], jobs: int,
             on_result: Callable[[R], None] | None = None) -> list[R]:
    """``[func(item) for item in items]`` in ``min(jobs, len(items))`` worker processes
    (in this process when that is 1), in item order; ``on_result`` sees each result as it
    arrives in order. Workers ignore SIGINT; on any exception in the parent (Ctrl-C) the
    pending items are cancelled and the workers terminated and joined before it
    propagates."""
    items = list(items)
    workers = max(1, min(int(jobs), len(items)))
    results: list[R] = []
    if workers <= 1:
        for item in items:
            results.append(func(item))
            if on_result is not None:
                on_result(results[-1])
        return results
    pool = ProcessPoolExecutor(max_workers=workers, initializer=ignore_sigint)
    futures: list[Future[R]] = []
    try:
        with deferred_interrupts():  # forked workers must not inherit a raising handler
            futures = [pool.submit(func, item) for item in items]
        for f in futures:
            results.append(f.result())
            if on_result is not None:
                on_result(results[-1])
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown(wait=True)
    return results


__all__ = [
    "TEMP_MARK",
    "OutputError",
    "OutputSet",
    "check_file",
    "check_folder",
    "committed",
    "deferred_interrupts",
    "ignore_sigint",
    "install_interrupts",
    "interrupt_pending",
    "pool_map",
    "reset_committed",
    "stop_pool",
    "temporary_name",
    "write_text",
]
