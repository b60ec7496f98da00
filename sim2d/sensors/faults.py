"""Fault injection: seeded, scheduled sensor, radio and collision faults for simulated robots.

A :class:`Fault` is a frozen description (what, when, how much). The world
applies a robot's faults between its sensor models and its controller, and
between the team AI's radio and the robot::

    from sim2d.sensors import Fault
    world.add_robot("blue", 0, 0.0, 0.0, 0.0, mode="kalman")
    world.inject_fault("blue", 0, Fault.compass_dead(start_s=2.0, duration_s=10.0))
    world.inject_fault("blue", 0, Fault.radio_loss(start_s=5.0, duration_s=0.5))
    world.run_for(20.0)
    world.robot_faults("blue", 0).compass_dropped    # what the faults did

Kinds (``magnitude`` and ``probability`` mean what the kind says; fields a
kind does not use must keep their defaults):

* ``compass_dead`` — the compass delivers nothing (``compass_rad = None``,
  as between its 20 Hz samples) during the window.
* ``gyro_saturation`` — the gyro's full scale drops to ``magnitude`` rad/s:
  readings are clipped to ±magnitude (a range-select fault, or a fast spin
  beyond the part's range). The estimator is not told.
* ``encoder_stuck`` — wheel ``wheel``'s counter freezes: it reports no
  rotation (speed 0) and, when the window ends, resumes counting from where
  it froze (the counts missed are lost, not delivered in a burst).
* ``encoder_glitch`` — in each control period, with ``probability``, wheel
  ``wheel``'s reading carries a spike of ``magnitude`` m/s of random sign
  (spurious counts from electrical noise on the encoder lines).
* ``radio_loss`` — no :class:`~robot_ctrl.types.MotionCommand` arrives; the
  robot's watchdog (:class:`robot_ctrl.runtime.ControlLoop`) acts on it.
* ``push`` — an external impulse of ``magnitude`` N·s in the world
  direction ``direction_rad``, whose line of action passes ``offset_m`` to
  the right of the robot's centre (seen along the push), so a positive
  offset turns the robot counter-clockwise: ``Δv = J/m``,
  ``Δω = offset·J/I``. Spread evenly over the control periods of the
  window (``duration_s = 0``: all at the first control period at or after
  ``start_s``).
* ``camera_frame_loss`` — each camera frame in the window is lost with
  ``probability``; applied by :class:`CameraFrameLoss` between a camera and
  its consumer (not by the world: the camera is not part of a robot).

Times are converted once to ticks of the one 840 Hz clock
(:func:`sim2d.clock.ticks_for`): a fault acts at control ticks ``k`` with
``start_tick <= k < end_tick``. Random faults (glitches, frame loss) draw
from their own generator, seeded from the world's seed, the robot and the
fault's position in the robot's list, so adding a fault changes no other
random stream, and a world without faults runs bit for bit as before.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields

import numpy as np

from robot_ctrl.types import MotionCommand, SensorSample
from sim2d.clock import Periodic, ticks_for

__all__ = ["FAULT_KINDS", "CameraFrameLoss", "Fault", "FaultInjector", "FaultyLink"]

FAULT_KINDS: tuple[str, ...] = ("compass_dead", "gyro_saturation", "encoder_stuck",
                                "encoder_glitch", "radio_loss", "push", "camera_frame_loss")
"""Every kind of :class:`Fault`."""

ROBOT_FAULT_KINDS: tuple[str, ...] = FAULT_KINDS[:-1]
"""Kinds the world applies to a robot (all but ``camera_frame_loss``)."""

# The fields each kind uses beyond kind/start_s/duration_s; the others must keep defaults.
_USES: dict[str, frozenset[str]] = {
    "compass_dead": frozenset(),
    "gyro_saturation": frozenset({"magnitude"}),
    "encoder_stuck": frozenset({"wheel"}),
    "encoder_glitch": frozenset({"wheel", "magnitude", "probability"}),
    "radio_loss": frozenset(),
    "push": frozenset({"magnitude", "direction_rad", "offset_m"}),
    "camera_frame_loss": frozenset({"probability"}),
}
_OPTIONAL = ("wheel", "magnitude", "probability", "direction_rad", "offset_m")

# Salt of the faults' seed sequences (keeps them apart from every other stream).
_FAULT_SEED_KEY = 0xFA17


def _finite(value: object) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


@dataclass(frozen=True, slots=True)
class Fault:
    """One scheduled fault (see the module docstring for the kinds).

    Attributes:
        kind: one of :data:`FAULT_KINDS`.
        start_s: when it starts, s of world time (rounded to a tick), >= 0.
        duration_s: how long it lasts, s, > 0 (``math.inf``: to the end of the
            run); a ``push`` may be 0 (one impulse) but not infinite.
        wheel: encoder faults: the wheel index (order of
            ``RobotParams.wheel_angles_deg``); None for the other kinds.
        magnitude: ``gyro_saturation``: full scale, rad/s; ``encoder_glitch``:
            spike, m/s of wheel surface speed; ``push``: impulse, N·s. 0 for
            the other kinds.
        probability: ``encoder_glitch``: chance of a spike per control period;
            ``camera_frame_loss``: chance of losing each frame; in (0, 1].
            1 for the other kinds.
        direction_rad: ``push``: world-frame direction of the impulse, rad.
        offset_m: ``push``: lever arm of the impulse, m (positive turns the
            robot counter-clockwise); at most the robot's radius.

    Raises:
        ValueError: naming the field, for any parameter out of range or set
            on a kind that does not use it.
    """

    kind: str
    start_s: float
    duration_s: float
    wheel: int | None = None
    magnitude: float = 0.0
    probability: float = 1.0
    direction_rad: float = 0.0
    offset_m: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(f"kind: must be one of {', '.join(FAULT_KINDS)}, got {self.kind!r}")
        if not (_finite(self.start_s) and self.start_s >= 0.0):
            raise ValueError(f"start_s: must be finite and >= 0, got {self.start_s!r}")
        d = self.duration_s
        if not (isinstance(d, (int, float)) and not isinstance(d, bool)) or math.isnan(d):
            raise ValueError(f"duration_s: must be a number, got {d!r}")
        if self.kind == "push":
            if not (math.isfinite(d) and d >= 0.0):
                raise ValueError(f"duration_s: a push needs a finite duration >= 0, got {d!r}")
        elif not d > 0.0:
            raise ValueError(f"duration_s: must be > 0 (math.inf: to the end), got {d!r}")
        uses = _USES[self.kind]
        defaults = {f.name: f.default for f in fields(Fault) if f.name in _OPTIONAL}
        for name in _OPTIONAL:
            if name not in uses and getattr(self, name) != defaults[name]:
                raise ValueError(f"{name}: not used by a {self.kind} fault, leave it at "
                                 f"{defaults[name]!r} (got {getattr(self, name)!r})")
        if "wheel" in uses:
            w = self.wheel
            if isinstance(w, bool) or not isinstance(w, (int, np.integer)) or w < 0:
                raise ValueError(f"wheel: must be a wheel index >= 0, got {w!r}")
        if "magnitude" in uses and not (_finite(self.magnitude) and self.magnitude > 0.0):
            what = {"gyro_saturation": "full scale, rad/s", "encoder_glitch": "spike, m/s",
                    "push": "impulse, N·s"}[self.kind]
            raise ValueError(f"magnitude: the {what}, must be finite and > 0, "
                             f"got {self.magnitude!r}")
        if "probability" in uses and not (_finite(self.probability)
                                          and 0.0 < self.probability <= 1.0):
            raise ValueError(f"probability: must be in (0, 1], got {self.probability!r}")
        for name in ("direction_rad", "offset_m"):
            if not _finite(getattr(self, name)):
                raise ValueError(f"{name}: must be finite, got {getattr(self, name)!r}")

    # ------------------------------------------------------------ constructors

    @classmethod
    def compass_dead(cls, start_s: float, duration_s: float) -> Fault:
        """The compass delivers no samples from ``start_s`` for ``duration_s``."""
        return cls("compass_dead", start_s, duration_s)

    @classmethod
    def gyro_saturation(cls, start_s: float, duration_s: float,
                        full_scale_rad_s: float) -> Fault:
        """Gyro readings clipped to ±``full_scale_rad_s``."""
        return cls("gyro_saturation", start_s, duration_s, magnitude=full_scale_rad_s)

    @classmethod
    def encoder_stuck(cls, start_s: float, duration_s: float, wheel: int) -> Fault:
        """Wheel ``wheel``'s encoder count freezes (it reads 0 m/s)."""
        return cls("encoder_stuck", start_s, duration_s, wheel=wheel)

    @classmethod
    def encoder_glitch(cls, start_s: float, duration_s: float, wheel: int, spike_mps: float,
                       probability: float) -> Fault:
        """Random ±``spike_mps`` spikes on wheel ``wheel``'s reading, with
        ``probability`` per control period."""
        return cls("encoder_glitch", start_s, duration_s, wheel=wheel, magnitude=spike_mps,
                   probability=probability)

    @classmethod
    def radio_loss(cls, start_s: float, duration_s: float) -> Fault:
        """No motion command reaches the robot."""
        return cls("radio_loss", start_s, duration_s)

    @classmethod
    def push(cls, start_s: float, impulse_ns: float, direction_rad: float,
             offset_m: float = 0.0, duration_s: float = 0.0) -> Fault:
        """An external impulse ``impulse_ns`` (N·s) along ``direction_rad``, its line of
        action ``offset_m`` to the right of the centre (positive: counter-clockwise spin)."""
        return cls("push", start_s, duration_s, magnitude=impulse_ns,
                   direction_rad=direction_rad, offset_m=offset_m)

    @classmethod
    def camera_frame_loss(cls, start_s: float, duration_s: float, fraction: float) -> Fault:
        """Each camera frame is lost with probability ``fraction``."""
        return cls("camera_frame_loss", start_s, duration_s, probability=fraction)

    # ------------------------------------------------------------------ ticks

    @property
    def start_tick(self) -> int:
        """First tick of the window."""
        return ticks_for(self.start_s)

    @property
    def end_tick(self) -> int | None:
        """One past the last tick of the window (None: never ends)."""
        if math.isinf(self.duration_s):
            return None
        return self.start_tick + ticks_for(self.duration_s)

    def active(self, tick: int) -> bool:
        """True when ``tick`` lies in the window ``[start_tick, end_tick)``."""
        end = self.end_tick
        return self.start_tick <= tick and (end is None or tick < end)


def fault_rng(seed: int, robot_key: tuple[int, int], index: int) -> np.random.Generator:
    """The generator of a robot's ``index``-th fault: from the world ``seed``, the robot
    (team index, robot id) and the index, apart from every other random stream."""
    return np.random.default_rng(np.random.SeedSequence(
        int(seed), spawn_key=(_FAULT_SEED_KEY, int(robot_key[0]), int(robot_key[1]),
                              int(index))))


class FaultInjector:
    """One robot's faults, applied every control period by the world.

    Args:
        wheel_count: the robot's wheels (encoder faults name one).
        control_rate: the controller's period on the tick grid.
        seed: the world's seed.
        robot_key: (team index, robot id), for the faults' generators.
        radius_m: the robot's radius (bounds a push's lever arm).

    Per control period the world calls :meth:`sample` (which also sets the
    tick :meth:`radio_lost` answers for) and :meth:`push_velocity`. Counters:
    ``compass_dropped``, ``gyro_clipped``, ``encoder_frozen``,
    ``encoder_spikes``, ``commands_lost`` (periods with a fault active and
    acting), ``pushes`` (periods with an impulse).
    """

    def __init__(self, wheel_count: int, control_rate: Periodic, seed: int,
                 robot_key: tuple[int, int], radius_m: float) -> None:
        self._wheel_count = wheel_count
        self._control = control_rate
        self._seed = seed
        self._key = robot_key
        self._radius = radius_m
        self._faults: list[Fault] = []
        self._rngs: list[np.random.Generator | None] = []
        self._push_share: list[int] = []
        self._tick = -1
        self.compass_dropped = 0
        self.gyro_clipped = 0
        self.encoder_frozen = 0
        self.encoder_spikes = 0
        self.commands_lost = 0
        self.pushes = 0

    @property
    def faults(self) -> tuple[Fault, ...]:
        """The faults, in the order added."""
        return tuple(self._faults)

    def add(self, fault: Fault, now_tick: int = 0) -> None:
        """Schedule ``fault``, checked against the robot (wheel index, lever arm) and
        the clock (its window, or a push's first period, must not be before ``now_tick``)."""
        if not isinstance(fault, Fault):
            raise ValueError(f"fault: must be a sim2d.sensors.Fault, got {type(fault).__name__}")
        if fault.kind not in ROBOT_FAULT_KINDS:
            raise ValueError(f"kind: a {fault.kind} fault acts on a camera, not on a robot "
                             "(wrap the camera's consumer in sim2d.sensors.CameraFrameLoss)")
        end = fault.end_tick
        if fault.kind == "push":
            if self._control.next_fire(fault.start_tick) < now_tick:
                raise ValueError(f"start_s: the push's first control period is before now "
                                 f"(tick {now_tick}), got {fault.start_s!r}")
        elif end is not None and end <= now_tick:
            raise ValueError(f"start_s: the fault's window ends before now (tick {now_tick}), "
                             f"got start_s={fault.start_s!r}, duration_s={fault.duration_s!r}")
        if fault.wheel is not None and fault.wheel >= self._wheel_count:
            raise ValueError(f"wheel: the robot has wheels 0–{self._wheel_count - 1}, "
                             f"got {fault.wheel}")
        if abs(fault.offset_m) > self._radius:
            raise ValueError(f"offset_m: the lever arm must be within the robot's radius "
                             f"{self._radius} m, got {fault.offset_m!r}")
        index = len(self._faults)
        self._faults.append(fault)
        self._rngs.append(fault_rng(self._seed, self._key, index)
                          if fault.kind == "encoder_glitch" else None)
        share = 0
        if fault.kind == "push":
            first = self._control.next_fire(fault.start_tick)
            end = max(fault.end_tick or 0, first + 1)
            share = self._control.count_in(first, end)
        self._push_share.append(share)

    def sample(self, tick: int, sample: SensorSample) -> SensorSample:
        """The reading the controller gets at control tick ``tick`` instead of ``sample``."""
        self._tick = tick
        speeds: list[float] | None = None
        gyro = sample.gyro_rad_s
        compass = sample.compass_rad
        changed = False
        for fault, rng in zip(self._faults, self._rngs, strict=True):
            if not fault.active(tick):
                continue
            kind = fault.kind
            if kind == "compass_dead":
                if compass is not None:
                    compass = None
                    self.compass_dropped += 1
                    changed = True
            elif kind == "gyro_saturation":
                if gyro is not None and abs(gyro) > fault.magnitude:
                    gyro = math.copysign(fault.magnitude, gyro)
                    self.gyro_clipped += 1
                    changed = True
            elif kind in ("encoder_stuck", "encoder_glitch"):
                if sample.wheel_speeds_mps is None:
                    continue
                if speeds is None:
                    speeds = list(sample.wheel_speeds_mps)
                w = int(fault.wheel)  # type: ignore[arg-type]
                if kind == "encoder_stuck":
                    speeds[w] = 0.0
                    self.encoder_frozen += 1
                else:
                    assert rng is not None
                    u, s = rng.random(2).tolist()
                    if u < fault.probability:
                        speeds[w] += fault.magnitude if s < 0.5 else -fault.magnitude
                        self.encoder_spikes += 1
                changed = True
        if not changed:
            return sample
        wheels = tuple(speeds) if speeds is not None else sample.wheel_speeds_mps
        return SensorSample(wheels, gyro, compass)

    def radio_lost(self) -> bool:
        """True when a radio fault is active at the tick of the last :meth:`sample`."""
        for fault in self._faults:
            if fault.kind == "radio_loss" and fault.active(self._tick):
                return True
        return False

    def push_velocity(self, tick: int, body_velocity: np.ndarray, mass_kg: float,
                      inertia_kgm2: float) -> None:
        """Add this control period's share of every active push to ``body_velocity``
        (world-frame vx, vy, ω; changed in place)."""
        for fault, share in zip(self._faults, self._push_share, strict=True):
            if fault.kind != "push":
                continue
            first = self._control.next_fire(fault.start_tick)
            end = max(fault.end_tick or 0, first + 1)
            if not first <= tick < end:
                continue
            j = fault.magnitude / share
            body_velocity[0] += j * math.cos(fault.direction_rad) / mass_kg
            body_velocity[1] += j * math.sin(fault.direction_rad) / mass_kg
            body_velocity[2] += fault.offset_m * j / inertia_kgm2
            self.pushes += 1


class FaultyLink:
    """A robot's radio seen through its faults: nothing arrives while a
    ``radio_loss`` fault is active (:class:`robot_ctrl.runtime.CommandLink`)."""

    def __init__(self, link: object, injector: FaultInjector) -> None:
        self.link = link
        self.injector = injector

    def latest_command(self) -> MotionCommand | None:
        """The radio's command, or None while the radio is faulted."""
        if self.injector.radio_lost():
            self.injector.commands_lost += 1
            return None
        return self.link.latest_command()  # type: ignore[attr-defined]


class CameraFrameLoss:
    """Loses camera frames between a camera and its consumer (``camera_frame_loss`` faults).

    Wraps an ``on_frame(index, t_s, frame)`` callback (a
    :class:`~sim2d.camera.CameraRecorder`'s): a frame captured at a tick
    inside a fault's window is dropped with the fault's probability, drawn
    from a generator seeded by ``seed`` (same seed, same frames lost)::

        loss = CameraFrameLoss(world, [Fault.camera_frame_loss(0.0, math.inf, 0.2)],
                               recorder.on_frame, seed=3)
        recorder.on_frame = loss

    Args:
        world: the world whose clock dates the frames (anything with ``tick``).
        faults: ``camera_frame_loss`` faults.
        on_frame: where the frames that are not lost go.
        seed: seeds the losses.

    ``delivered`` and ``dropped`` count the frames; :attr:`loss_fraction` is
    their ratio.
    """

    def __init__(self, world: object, faults: Sequence[Fault],
                 on_frame: Callable[[int, float, np.ndarray], None] | None,
                 seed: int = 0) -> None:
        faults = tuple(faults)
        for f in faults:
            if not isinstance(f, Fault) or f.kind != "camera_frame_loss":
                raise ValueError(f"faults: only camera_frame_loss faults act on a camera, got "
                                 f"{getattr(f, 'kind', type(f).__name__)!r}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed: must be an integer >= 0, got {seed!r}")
        self.world = world
        self.faults = faults
        self.on_frame = on_frame
        self._rng = np.random.default_rng(np.random.SeedSequence(
            int(seed), spawn_key=(_FAULT_SEED_KEY, 0xCA)))
        self.delivered = 0
        self.dropped = 0

    @property
    def loss_fraction(self) -> float:
        """Frames dropped over frames captured (0 before any frame)."""
        total = self.delivered + self.dropped
        return self.dropped / total if total else 0.0

    def __call__(self, index: int, t_s: float, frame: np.ndarray) -> None:
        tick = self.world.tick  # type: ignore[attr-defined]
        for f in self.faults:
            if f.active(tick) and self._rng.random() < f.probability:
                self.dropped += 1
                return
        self.delivered += 1
        if self.on_frame is not None:
            self.on_frame(index, t_s, frame)
