"""The file format of :meth:`sim2d.World.snapshot` and the only way back, :func:`load_world`.

A snapshot is a World pickled, wrapped in a small versioned container, and
read back by a *restricted* unpickler, so that a snapshot from an untrusted
source (a file sent by another team, a download, a corrupted disk) cannot
run code: a plain ``pickle.loads`` would import and call whatever the bytes
name (``os.system``, ``builtins.eval``, ...).

Container, format version 1 (integers big-endian)::

    offset  size  content
    0       16    magic  b"smallsize-world\\0"
    16      2     format version (1)
    18      8     payload length n, bytes
    26      32    SHA-256 of the payload
    58      n     payload: the World, pickle protocol 5

What :func:`load_world` accepts, checked in this order (every refusal is a
``ValueError`` starting ``snapshot:``, and nothing is imported or run):

1. bytes that start with the magic: a bare pickle (what ``World.snapshot``
   wrote before format 1) or any other file is refused;
2. format version 1: an older or newer layout is refused by number;
3. exactly the payload length the header gives (a truncated or padded file
   is refused) and the payload's SHA-256 (a flipped bit is refused). The
   digest detects damage, it does not authenticate: anyone can compute it,
   so safety does not rest on it but on step 4;
4. a payload that names only the globals a World snapshot holds:

   * :data:`SNAPSHOT_CLASSES`: the classes of the simulator, the on-robot
     controller, the field, pymunk's space and bodies, and numpy's arrays,
     dtypes and random generators; these are the only things the file can
     construct (``REDUCE``/``NEWOBJ``/``OBJ``/``INST``) or set the state of
     (``BUILD``, on instances of these classes only);
   * :data:`SNAPSHOT_RECONSTRUCTORS`: numpy's pickle helpers for arrays,
     scalars and random generators. numpy's generator helper calls whatever
     callable the file hands it, so it is replaced by a checked copy that
     accepts only numpy's bit generators;
   * :data:`SNAPSHOT_VALUES`: functions a World stores but that the file may
     not call (the control loop's ``time.monotonic`` and ``time.sleep``);
   * :data:`SNAPSHOT_METHODS`: bound methods a World stores (its pymunk
     collision callback), handed out as values, never called while loading;
   * whatever the application registered with :func:`allow` (classes and
     functions its periodic callbacks need).

   Anything else (``os``, ``subprocess``, ``builtins.eval``/``exec``/
   ``getattr``, any other module) is refused by name *before it is
   imported*. Appending and item assignment are allowed on plain lists,
   sets and dicts only, so no stored attribute can be called that way.

So the worst a crafted snapshot can do is build objects of the listed classes
with odd state (a world that then fails or misbehaves when run) or exhaust
memory; it cannot import a module or call a function of its choosing.
"""

from __future__ import annotations

import hashlib
import importlib
import pickle
import struct
import types
from collections.abc import Callable
from typing import Any, ClassVar

__all__ = [
    "FORMAT_VERSION",
    "MAGIC",
    "SNAPSHOT_CLASSES",
    "SNAPSHOT_METHODS",
    "SNAPSHOT_RECONSTRUCTORS",
    "SNAPSHOT_VALUES",
    "allow",
    "dump_world",
    "load_world",
]

MAGIC = b"smallsize-world\x00"
"""First 16 bytes of every snapshot."""

FORMAT_VERSION = 1
"""Version of the container and of what the payload may hold."""

PICKLE_PROTOCOL = 5
"""Pickle protocol of the payload (fixed, so a newer Python writes the same format)."""

_HEADER = struct.Struct(">16sHQ32s")

SNAPSHOT_CLASSES: frozenset[tuple[str, str]] = frozenset({
    # the simulator
    ("sim2d.world", "World"),
    ("sim2d.world", "_Robot"),
    ("sim2d.world", "SensorSuite"),
    ("sim2d.ball", "BallParams"),
    ("sim2d.clock", "Clock"),
    ("sim2d.clock", "Part"),
    ("sim2d.clock", "Periodic"),
    ("sim2d.clock", "Scheduler"),
    ("sim2d.events", "Event"),
    ("sim2d.firmware", "FirmwareBatch"),       # the C controllers: their states as bytes
    ("sim2d.firmware", "FirmwareController"),  # (rebuilt from our own sources on load)
    ("sim2d.hardware", "SimHardware"),
    ("sim2d.hardware", "SimRadio"),
    ("sim2d.robot", "AsBuiltErrors"),
    ("sim2d.robot", "ChassisParams"),
    ("sim2d.robot", "DriveParams"),
    ("sim2d.robot", "RobotBuild"),
    ("sim2d.robot", "SimRobotSpec"),
    ("sim2d.sensors.compass", "CompassModel"),
    ("sim2d.sensors.compass", "CompassParams"),
    ("sim2d.sensors.encoders", "EncoderBank"),
    ("sim2d.sensors.encoders", "EncoderParams"),
    ("sim2d.sensors.gyro", "GyroModel"),
    ("sim2d.sensors.gyro", "GyroParams"),
    ("sim2d.sensors.faults", "Fault"),
    ("sim2d.sensors.faults", "FaultInjector"),
    ("sim2d.sensors.faults", "FaultyLink"),
    ("vision.field", "Field"),
    # the on-robot controller each robot runs
    ("robot_ctrl.controller", "HeadingController"),
    ("robot_ctrl.estimators.encoder", "EncoderOdometry"),
    ("robot_ctrl.estimators.fusion", "ComplementaryHeading"),
    ("robot_ctrl.estimators.fusion", "GyroEncoderFusion"),
    ("robot_ctrl.estimators.kalman", "KalmanHeading"),
    ("robot_ctrl.kinematics", "OmniKinematics"),
    ("robot_ctrl.params", "ControllerConfig"),
    ("robot_ctrl.params", "ControllerGains"),
    ("robot_ctrl.params", "EstimatorConfig"),
    ("robot_ctrl.params", "RobotParams"),
    ("robot_ctrl.pid", "PID"),
    ("robot_ctrl.runtime", "ControlLoop"),
    ("robot_ctrl.types", "MotionCommand"),
    ("robot_ctrl.types", "Pose2D"),
    ("robot_ctrl.types", "SensorSample"),
    ("robot_ctrl.types", "WheelCommand"),
    # pymunk's space, bodies and shapes
    ("pymunk.batch", "BodyFields"),
    ("pymunk.body", "Body"),
    ("pymunk.shape_filter", "ShapeFilter"),
    ("pymunk.shapes", "Circle"),
    ("pymunk.shapes", "Poly"),
    ("pymunk.shapes", "Segment"),
    ("pymunk.space", "SolverMode"),
    ("pymunk.space", "Space"),
    ("pymunk.vec2d", "Vec2d"),
    # numpy's arrays and random generators
    ("numpy", "dtype"),
    ("numpy", "ndarray"),
    ("numpy.random._generator", "Generator"),
    ("numpy.random._pcg64", "PCG64"),
    ("numpy.random.bit_generator", "SeedSequence"),
})
"""(module, name) of every class a World snapshot holds: the only things it may build."""

SNAPSHOT_RECONSTRUCTORS: frozenset[tuple[str, str]] = frozenset({
    ("numpy._core.numeric", "_frombuffer"),
    ("numpy.core.numeric", "_frombuffer"),
    ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "scalar"),
    ("numpy.core.multiarray", "scalar"),
    ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
    ("numpy.random._pickle", "__bit_generator_ctor"),  # checked copy below
    ("numpy.random._pickle", "__generator_ctor"),      # checked copy below
})
"""numpy's pickle helpers (array from bytes, scalar, random generator) a snapshot may call."""

SNAPSHOT_VALUES: frozenset[tuple[str, str]] = frozenset({
    ("time", "monotonic"),  # robot_ctrl.runtime.ControlLoop's clock and sleep: stored,
    ("time", "sleep"),      # never called by the simulator, never callable while loading
})
"""Functions a snapshot may store but not call."""

SNAPSHOT_METHODS: frozenset[tuple[str, str, str]] = frozenset({
    ("sim2d.world", "World", "_on_contact_begin"),  # the pymunk collision callback
    ("sim2d.world", "World", "_on_post_solve"),  # the same in snapshots before 2026-12-18
})
"""(module, class, method) of the bound methods a snapshot may store (not call)."""

_extra_classes: dict[tuple[str, str], type] = {}
_extra_values: dict[tuple[str, str], Callable[..., Any]] = {}


def allow(*objects: type | Callable[..., Any]) -> None:
    """Let snapshots hold these application classes and functions.

    A periodic callback (``World.add_periodic``) is part of the world's state;
    to restore a world whose callback is a module-level function, or a method
    of an application object, register that function or the object's class
    (and the classes the object holds) once, in the code that restores. A
    registered class may be built by a snapshot and its public methods stored
    as callbacks; a registered function may be stored, never called while
    loading. The decision is made by code, never by the file.

    Raises:
        ValueError: not a class or a module-level function.
    """
    for obj in objects:
        module = getattr(obj, "__module__", None)
        name = getattr(obj, "__qualname__", None)
        if not isinstance(module, str) or not isinstance(name, str) or "<" in name:
            raise ValueError(f"allow: {obj!r} is not a module-level class or function")
        if isinstance(obj, type):
            _extra_classes[(module, name)] = obj
        elif isinstance(obj, (types.FunctionType, types.BuiltinFunctionType)):
            _extra_values[(module, name)] = obj
        else:
            raise ValueError(f"allow: {obj!r} is not a module-level class or function")


def dump_world(world: object) -> bytes:
    """The container around a pickled world (raises what pickling raises)."""
    payload = pickle.dumps(world, protocol=PICKLE_PROTOCOL)
    return _HEADER.pack(MAGIC, FORMAT_VERSION, len(payload),
                        hashlib.sha256(payload).digest()) + payload


def _payload(data: object) -> bytes:
    """The checked payload of a snapshot (steps 1–3 of the module docstring)."""
    if isinstance(data, (bytearray, memoryview)):
        data = bytes(data)
    if not isinstance(data, bytes):
        raise ValueError(f"snapshot: must be the bytes World.snapshot() returned, got "
                         f"{type(data).__name__}")
    if not data.startswith(MAGIC):
        if data[:1] == b"\x80":
            raise ValueError("snapshot: a bare pickle, not a World snapshot (snapshots "
                             "written before format version 1 were bare pickles); refused, "
                             "since unpickling it could run code: take a new snapshot")
        raise ValueError("snapshot: not a World snapshot (it does not start with the "
                         "'smallsize-world' header)")
    if len(data) < _HEADER.size:
        raise ValueError(f"snapshot: truncated ({len(data)} bytes, shorter than the "
                         f"{_HEADER.size}-byte header)")
    _, version, length, digest = _HEADER.unpack_from(data)
    if version != FORMAT_VERSION:
        raise ValueError(f"snapshot: format version {version} is not supported (this "
                         f"version of smallsize reads version {FORMAT_VERSION})")
    payload = data[_HEADER.size:]
    if len(payload) != length:
        what = "truncated" if len(payload) < length else "has extra bytes"
        raise ValueError(f"snapshot: {what} (the header gives a {length}-byte payload, "
                         f"{len(payload)} bytes follow it)")
    if hashlib.sha256(payload).digest() != digest:
        raise ValueError("snapshot: corrupted (the payload's SHA-256 does not match the "
                         "header)")
    return payload


class _Refused(pickle.UnpicklingError):
    """A payload asked for something a World snapshot never holds."""


_BIT_GENERATORS = ("MT19937", "PCG64", "PCG64DXSM", "Philox", "SFC64")


def _bit_generator_ctor(bit_generator: object = "MT19937") -> object:
    """numpy's ``__bit_generator_ctor``, for numpy's own bit generators only."""
    import numpy.random as npr

    classes = {name: getattr(npr, name) for name in _BIT_GENERATORS}
    if isinstance(bit_generator, str) and bit_generator in classes:
        return classes[bit_generator]()
    if isinstance(bit_generator, type) and bit_generator in classes.values():
        return bit_generator()
    raise _Refused(f"snapshot: refuses bit generator {bit_generator!r}")


def _generator_ctor(bit_generator_name: object = "MT19937",
                    bit_generator_ctor: object = None) -> object:
    """numpy's ``__generator_ctor`` without its "call any callable" argument."""
    import numpy.random as npr
    import numpy.random._pickle as npp

    if isinstance(bit_generator_name, npr.BitGenerator):
        return npr.Generator(bit_generator_name)
    original = getattr(npp, "__bit_generator_ctor", None)
    if bit_generator_ctor not in (None, original, _bit_generator_ctor):
        raise _Refused("snapshot: refuses a random generator built by another function")
    return npr.Generator(_bit_generator_ctor(bit_generator_name))


_CHECKED = {
    ("numpy.random._pickle", "__bit_generator_ctor"): _bit_generator_ctor,
    ("numpy.random._pickle", "__generator_ctor"): _generator_ctor,
}


def _resolve(module: str, name: str) -> Any:
    obj: Any = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


_classes_cache: dict[tuple[str, str], type] = {}


def _listed_classes() -> dict[tuple[str, str], type]:
    """:data:`SNAPSHOT_CLASSES` resolved (once); a listed class that no longer exists
    is left out."""
    if not _classes_cache:
        for module, name in sorted(SNAPSHOT_CLASSES):
            try:
                cls = _resolve(module, name)
            except (ImportError, AttributeError):
                continue
            if isinstance(cls, type):
                _classes_cache[(module, name)] = cls
    return _classes_cache


class _SnapshotUnpickler(pickle._Unpickler):  # type: ignore[name-defined]
    """pickle's pure-Python unpickler with every global and every call checked.

    (The C unpickler cannot be told which opcodes may call what; this one
    overrides the opcodes that call, build or store.)
    """

    dispatch: ClassVar[dict[int, Callable[..., None]]] = dict(
        pickle._Unpickler.dispatch)  # type: ignore[attr-defined]

    def __init__(self, payload: bytes) -> None:
        import io

        super().__init__(io.BytesIO(payload))
        self._classes: set[type] = set(_listed_classes().values()) | set(_extra_classes.values())
        self._callables: set[object] = set(self._classes)
        self._class_tuple = tuple(self._classes)

    # -- globals
    def find_class(self, module: str, name: str) -> Any:
        if not isinstance(module, str) or not isinstance(name, str):
            raise _Refused("snapshot: a global whose name is not a string")
        key = (module, name)
        if key in _extra_classes:
            return _extra_classes[key]
        if key in _extra_values:
            return _extra_values[key]
        if key in SNAPSHOT_CLASSES:
            cls = _listed_classes().get(key)
            if cls is None:
                raise _Refused(f"snapshot: {module}.{name} no longer exists")
            return cls
        if key in SNAPSHOT_RECONSTRUCTORS:
            fn = _CHECKED.get(key) or _resolve(module, name)
            self._callables.add(fn)
            return fn
        if key in SNAPSHOT_VALUES:
            return _resolve(module, name)
        if key == ("builtins", "getattr"):
            self._callables.add(self._bound_method)
            return self._bound_method
        raise _Refused(f"snapshot: refuses {module}.{name}: not one of the classes a World "
                       "snapshot holds (sim2d.snapshot.SNAPSHOT_CLASSES; applications add "
                       "theirs with sim2d.snapshot.allow); nothing was imported or run")

    def _bound_method(self, obj: object, name: object) -> object:
        """``getattr`` for the listed methods of listed classes only."""
        cls = type(obj)
        allowed = (cls.__module__, cls.__qualname__, name) in SNAPSHOT_METHODS or (
            (cls.__module__, cls.__qualname__) in _extra_classes and isinstance(name, str)
            and not name.startswith("_"))
        if not (allowed and isinstance(name, str)
                and isinstance(getattr(cls, name, None), types.FunctionType)):
            raise _Refused(f"snapshot: refuses attribute {name!r} of a {cls.__qualname__}")
        return getattr(obj, name)

    # -- calls
    def _check_callable(self, func: object) -> None:
        try:
            ok = func in self._callables
        except TypeError:  # unhashable: certainly not a listed class or helper
            ok = False
        if not ok:
            raise _Refused(f"snapshot: refuses to call {type(func).__name__} {func!r:.80} "
                           "while loading (only the listed classes are built)")

    def load_reduce(self) -> None:
        stack = self.stack
        args = stack.pop()
        func = stack[-1]
        self._check_callable(func)
        if not isinstance(args, tuple):
            raise _Refused("snapshot: call arguments are not a tuple")
        stack[-1] = func(*args)

    dispatch[pickle.REDUCE[0]] = load_reduce

    def _check_class(self, cls: object) -> None:
        try:
            ok = cls in self._classes
        except TypeError:
            ok = False
        if not ok:
            raise _Refused(f"snapshot: refuses to build {cls!r:.80} (not a listed class)")

    def load_newobj(self) -> None:
        args = self.stack.pop()
        cls = self.stack.pop()
        self._check_class(cls)
        self.append(cls.__new__(cls, *args))  # type: ignore[attr-defined]

    dispatch[pickle.NEWOBJ[0]] = load_newobj

    def load_newobj_ex(self) -> None:
        kwargs = self.stack.pop()
        args = self.stack.pop()
        cls = self.stack.pop()
        self._check_class(cls)
        self.append(cls.__new__(cls, *args, **kwargs))  # type: ignore[attr-defined]

    dispatch[pickle.NEWOBJ_EX[0]] = load_newobj_ex

    def _instantiate(self, klass: object, args: list) -> None:  # OBJ and INST
        self._check_class(klass)
        super()._instantiate(klass, args)

    # -- state
    def load_build(self) -> None:
        inst = self.stack[-2]  # the state is on top
        if isinstance(inst, type) or not isinstance(inst, self._class_tuple):
            raise _Refused(f"snapshot: refuses to set the state of {type(inst).__name__} "
                           "(not an instance of a listed class)")
        super().load_build()

    dispatch[pickle.BUILD[0]] = load_build

    def _top_is(self, kind: type, what: str) -> None:
        if type(self.stack[-1]) is not kind:
            raise _Refused(f"snapshot: refuses {what} on a {type(self.stack[-1]).__name__}")

    def load_append(self) -> None:
        value = self.stack.pop()
        self._top_is(list, "append")
        self.stack[-1].append(value)

    dispatch[pickle.APPEND[0]] = load_append

    def load_appends(self) -> None:
        items = self.pop_mark()
        self._top_is(list, "append")
        self.stack[-1].extend(items)

    dispatch[pickle.APPENDS[0]] = load_appends

    def load_additems(self) -> None:
        items = self.pop_mark()
        self._top_is(set, "add")
        self.stack[-1].update(items)

    dispatch[pickle.ADDITEMS[0]] = load_additems

    def load_setitem(self) -> None:
        value = self.stack.pop()
        key = self.stack.pop()
        self._top_is(dict, "item assignment")
        self.stack[-1][key] = value

    dispatch[pickle.SETITEM[0]] = load_setitem

    def load_setitems(self) -> None:
        items = self.pop_mark()
        self._top_is(dict, "item assignment")
        d = self.stack[-1]
        for i in range(0, len(items), 2):
            d[items[i]] = items[i + 1]

    dispatch[pickle.SETITEMS[0]] = load_setitems


def load_world(data: object, world_type: type) -> Any:
    """The world a snapshot holds; ValueError (``snapshot: ...``) for anything else.

    Args:
        data: the bytes :func:`dump_world` wrote.
        world_type: the class the snapshot must hold (``sim2d.World``).
    """
    payload = _payload(data)
    try:
        world = _SnapshotUnpickler(payload).load()
    except _Refused as exc:
        raise ValueError(str(exc)) from None
    except Exception as exc:  # a damaged payload can fail in any way
        raise ValueError(f"snapshot: the payload does not unpickle to a world "
                         f"({type(exc).__name__}: {exc})") from None
    if type(world) is not world_type:
        raise ValueError(f"snapshot: holds a {type(world).__name__}, not a "
                         f"{world_type.__name__}")
    return world
