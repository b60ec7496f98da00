"""The simulator's one clock: an integer tick counter at 840 Hz.

Every periodic part of the simulation declares an integer period (and an
optional phase offset) in ticks of the base rate, in the style of Drake's
periodic events. Event times are always ``tick * DT_S`` computed from the
integer tick, never a running float sum, so nothing drifts however long a run
lasts.

840 Hz is the least common multiple of the rates in use::

    controller 140 Hz = 840 / 6
    camera      60 Hz = 840 / 14
    compass     20 Hz = 840 / 42
    strategy    60 Hz = 840 / 14

The simulator (:class:`sim2d.World`) owns time: it holds the one :class:`Clock` and one
:class:`Scheduler` on which each part declares its :class:`Periodic` rate
once (the controller, the compass, then every callback attached with
``World.add_periodic``: camera, strategy, scripts), and at every tick it asks
:meth:`Scheduler.due` which parts run. No other module tests ticks against a
period itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Final, overload

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

__all__ = [
    "BASE_RATE_HZ",
    "CAMERA_PERIOD_TICKS",
    "COMPASS_PERIOD_TICKS",
    "CONTROL_PERIOD_TICKS",
    "DT_S",
    "STRATEGY_PERIOD_TICKS",
    "Clock",
    "Part",
    "Periodic",
    "Scheduler",
    "tick_time_s",
    "ticks_for",
]

BASE_RATE_HZ: Final[int] = 840
"""Base tick rate of the simulator (Hz)."""

DT_S: Final[float] = 1.0 / BASE_RATE_HZ
"""Duration of one tick (s): 1/840 s."""

CONTROL_PERIOD_TICKS: Final[int] = 6
"""Robot control loop period (ticks): 6 ticks = 1/140 s (140 Hz, the paper's loop)."""

CAMERA_PERIOD_TICKS: Final[int] = 14
"""Overhead camera frame period (ticks): 14 ticks = 1/60 s (60 fps)."""

COMPASS_PERIOD_TICKS: Final[int] = 42
"""Digital compass sample period (ticks): 42 ticks = 1/20 s (20 Hz)."""

STRATEGY_PERIOD_TICKS: Final[int] = 14
"""Strategy (team AI) period (ticks): 14 ticks = 1/60 s, one step per camera frame."""


def _require_int(name: str, value: object) -> int:
    """Return ``value`` if it is a plain ``int`` (not ``bool``), else raise ``TypeError``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    return value


@overload
def tick_time_s(tick: int) -> float: ...
@overload
def tick_time_s(tick: NDArray[np.int64]) -> NDArray[np.float64]: ...
def tick_time_s(tick: int | NDArray[np.int64]) -> float | NDArray[np.float64]:
    """Time (s) of a tick, or of an integer array of ticks: ``tick * DT_S``.

    Evaluated as ``tick / BASE_RATE_HZ``, one correctly rounded division, so
    whole seconds are exact; every event time in sim2d comes from here.
    """
    return tick / BASE_RATE_HZ


def ticks_for(seconds: float) -> int:
    """Number of base ticks closest to a duration.

    ``n = floor(seconds * BASE_RATE_HZ + 1/2)`` (round half up), so that
    ``ticks_for(1/140) == 6`` despite floating-point representation error.

    Args:
        seconds: duration (s), finite and >= 0.

    Returns:
        The duration in ticks (>= 0).

    Raises:
        ValueError: if ``seconds`` is negative, NaN or infinite.
    """
    value = float(seconds)
    if not math.isfinite(value) or value < 0.0:
        raise ValueError(f"seconds must be finite and >= 0, got {seconds!r}")
    return math.floor(value * BASE_RATE_HZ + 0.5)


@dataclass(frozen=True, slots=True)
class Periodic:
    """A periodic event on the tick grid.

    The event fires at ticks ``offset_ticks + k * period_ticks`` for
    ``k = 0, 1, 2, ...``; its times are ``(offset_ticks + k * period_ticks) * DT_S``.

    The index it is asked about is normally the base tick; a part that
    already runs on a coarser grid may decimate its own counter with one
    (a camera rendering every n-th frame slot: ``Periodic(n).fires(slot)``).

    Attributes:
        period_ticks: period (ticks), >= 1.
        offset_ticks: phase offset of the first firing (ticks),
            ``0 <= offset_ticks < period_ticks``.
    """

    period_ticks: int
    offset_ticks: int = 0

    def __post_init__(self) -> None:
        period = _require_int("period_ticks", self.period_ticks)
        offset = _require_int("offset_ticks", self.offset_ticks)
        if period < 1:
            raise ValueError(f"period_ticks must be >= 1, got {period}")
        if not 0 <= offset < period:
            raise ValueError(
                f"offset_ticks must satisfy 0 <= offset_ticks < period_ticks={period}, got {offset}"
            )

    @property
    def period_s(self) -> float:
        """Period (s): ``period_ticks / BASE_RATE_HZ``."""
        return self.period_ticks / BASE_RATE_HZ

    @property
    def rate_hz(self) -> float:
        """Firing rate (Hz): ``BASE_RATE_HZ / period_ticks``."""
        return BASE_RATE_HZ / self.period_ticks

    def fires(self, tick: int) -> bool:
        """True if the event fires at ``tick`` (>= 0): ``tick ≡ offset (mod period)``.

        Ticks before ``offset_ticks`` never fire, since ``0 <= offset < period``.
        """
        if tick < 0:
            raise ValueError(f"tick must be >= 0, got {tick}")
        return tick % self.period_ticks == self.offset_ticks

    def within(self, other: Periodic) -> bool:
        """True if every firing of this event is also a firing of ``other``.

        That is ``other.period_ticks`` divides ``period_ticks`` and
        ``offset_ticks ≡ other.offset_ticks (mod other.period_ticks)``: e.g. the
        compass (42) is sampled within the controller's periods (6).
        """
        return (self.period_ticks % other.period_ticks == 0
                and self.offset_ticks % other.period_ticks == other.offset_ticks)

    def _fired_before(self, tick: int) -> int:
        """Number of firings in ``[0, tick)``: ``max(0, ceil((tick - offset) / period))``."""
        if tick <= self.offset_ticks:
            return 0
        return (tick - self.offset_ticks + self.period_ticks - 1) // self.period_ticks

    def count_in(self, start_tick: int, end_tick: int) -> int:
        """Number of firings in the half-open tick interval ``[start_tick, end_tick)``.

        Args:
            start_tick: first tick of the interval (>= 0).
            end_tick: one past the last tick (>= ``start_tick``).

        Raises:
            ValueError: if ``start_tick < 0`` or ``end_tick < start_tick``.
        """
        if start_tick < 0:
            raise ValueError(f"start_tick must be >= 0, got {start_tick}")
        if end_tick < start_tick:
            raise ValueError(f"end_tick must be >= start_tick={start_tick}, got {end_tick}")
        return self._fired_before(end_tick) - self._fired_before(start_tick)

    def next_fire(self, tick: int) -> int:
        """First firing tick at or after ``tick`` (>= 0)."""
        if tick < 0:
            raise ValueError(f"tick must be >= 0, got {tick}")
        if tick <= self.offset_ticks:
            return self.offset_ticks
        k = (tick - self.offset_ticks + self.period_ticks - 1) // self.period_ticks
        return self.offset_ticks + k * self.period_ticks


@dataclass(frozen=True, slots=True, eq=False)
class Part:
    """One periodic part declared on a :class:`Scheduler`.

    A handle compared by identity (two parts may share a name and a rate).

    Attributes:
        name: what the part is, for diagnostics ("controller", "camera", ...).
        rate: when it runs on the tick grid.
    """

    name: str
    rate: Periodic

    def __repr__(self) -> str:
        return (f"Part({self.name!r}, period_ticks={self.rate.period_ticks}, "
                f"offset_ticks={self.rate.offset_ticks})")


class Scheduler:
    """The periodic parts of one simulation, each declared once on the one clock.

    As in Drake, every part declares its own period and offset (integer
    ticks); the simulator owning time asks, at tick ``k``, which parts are due
    (those with ``k = offset + j·period``) and runs them. Parts come back in
    the order they were declared.
    """

    __slots__ = ("_parts",)

    def __init__(self) -> None:
        self._parts: list[Part] = []

    def declare(self, name: str, period_ticks: int, offset_ticks: int = 0) -> Part:
        """Declare a part running every ``period_ticks`` (>= 1) ticks from
        ``offset_ticks`` (``0 <= offset < period``); returns its handle."""
        if not isinstance(name, str) or not name:
            raise ValueError(f"name must be a non-empty str, got {name!r}")
        part = Part(name, Periodic(period_ticks, offset_ticks))
        self._parts.append(part)
        return part

    @property
    def parts(self) -> tuple[Part, ...]:
        """Every declared part, in declaration order."""
        return tuple(self._parts)

    def due(self, tick: int) -> tuple[Part, ...]:
        """The parts that run at ``tick`` (>= 0), in declaration order."""
        return tuple(part for part in self._parts if part.rate.fires(tick))

    def __repr__(self) -> str:
        return f"Scheduler({self._parts!r})"


class Clock:
    """The simulation clock: an integer tick count at ``BASE_RATE_HZ``.

    ``time_s = tick * DT_S``, evaluated as ``tick / BASE_RATE_HZ`` (one
    correctly rounded division, so whole seconds are exact) and never
    accumulated as a float sum.
    """

    __slots__ = ("_tick",)

    def __init__(self, tick: int = 0) -> None:
        """Start the clock at ``tick`` (>= 0)."""
        _require_int("tick", tick)
        if tick < 0:
            raise ValueError(f"tick must be >= 0, got {tick}")
        self._tick = tick

    @property
    def tick(self) -> int:
        """Current tick (ticks since the start)."""
        return self._tick

    @property
    def time_s(self) -> float:
        """Current time (s): ``tick * DT_S``, see :func:`tick_time_s`."""
        return tick_time_s(self._tick)

    def advance(self, n: int = 1) -> int:
        """Advance by ``n`` >= 0 ticks and return the new tick."""
        _require_int("n", n)
        if n < 0:
            raise ValueError(f"n must be >= 0, got {n}")
        self._tick += n
        return self._tick

    def ticks_for(self, seconds: float) -> int:
        """Duration ``seconds`` (s, finite, >= 0) in ticks, rounded; see :func:`ticks_for`."""
        return ticks_for(seconds)

    def __repr__(self) -> str:
        return f"Clock(tick={self._tick})"
