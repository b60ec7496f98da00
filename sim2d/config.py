"""Simulator parameters as one TOML file: the robot as built, its sensors, the ball, the camera.

A team models *its* robot by editing a file, not code. The file mirrors the
parameter dataclasses section by section, keys are the dataclass field names
(which carry the units), and every key is optional::

    [robot.chassis]          # sim2d.robot.ChassisParams
    mass_kg = 2.7
    [robot.errors]           # sim2d.robot.AsBuiltErrors
    radius_mean = 0.02
    [sensors.gyro]           # sim2d.sensors.GyroParams
    noise_density_rad_s_rthz = 0.0012
    [camera]                 # sim2d.camera.CameraParams
    camera_xyz_m = [0.0, 0.0, 3.5]

``smallsize sim config dump`` writes every key with its default and a comment
from the dataclass docstring; ``smallsize sim config check FILE`` validates one.

How a :class:`SimConfig` reaches the simulator::

    cfg = load_sim_config("my_robot_sim.toml")
    world = world_from_config(Field.lab(), seed, cfg)   # World(..., sensors=cfg.sensors,
                                                        #       ball=cfg.ball)
    world.add_robot("blue", 0, 0.0, 0.0, 0.0, spec=cfg.robot)   # chassis, drive, errors
    rig = VisionRig(world, camera=cfg.camera)   # or CameraRecorder(world, cfg.camera)

The sensors and the ball belong to the world (every robot carries the same
sensor models); the robot spec is per robot (``add_robot(spec=...)``); the
camera is a :class:`~sim2d.camera.CameraParams` handed to whatever renders
frames. The controller's own configuration (the *nominal* values the robot
believes, :mod:`robot_ctrl.params`) is a separate file, passed as
``add_robot(config=...)``: the difference between the two is the robot's
mechanical error.

The mapping is generic: :func:`dataclass_from_table` and
:func:`dataclass_to_toml` walk any frozen dataclass whose fields are
numbers, booleans, strings, tuples of those, unions of them, or nested
dataclasses, resolving field types with :func:`typing.get_type_hints`.
Floats are written with ``repr`` so that a dump reads back bit for bit.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import re
import textwrap
import tomllib
import types
import typing
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path
from typing import Any

from sim2d.ball import BallParams
from sim2d.camera.model import CameraParams
from sim2d.robot import SimRobotSpec
from sim2d.world import SensorSuite, World
from vision.field import Field

__all__ = [
    "SimConfig",
    "dataclass_from_table",
    "dataclass_to_toml",
    "load_sim_config",
    "sim_config_from_toml",
    "sim_config_to_toml",
    "world_from_config",
]

_COMMENT_WIDTH = 98


@dataclass(frozen=True)
class SimConfig:
    """Everything a team changes to model its robot, sensors and camera in the simulator.

    Attributes:
        robot: the robot as built: chassis, drive train, mechanical errors
            (``World.add_robot(spec=...)``).
        sensors: gyro, compass and encoder models of every robot of a world.
        ball: the ball and its carpet friction.
        camera: the overhead camera: placement, lens, imperfections.
    """

    robot: SimRobotSpec = field(default_factory=SimRobotSpec)
    sensors: SensorSuite = field(default_factory=SensorSuite)
    ball: BallParams = field(default_factory=BallParams)
    camera: CameraParams = field(default_factory=CameraParams)


def world_from_config(field: Field, seed: int, cfg: SimConfig, log: bool = True) -> World:
    """A :class:`World` with the configuration's sensors and ball (robots: add them with
    ``world.add_robot(..., spec=cfg.robot)``)."""
    return World(field, seed, sensors=cfg.sensors, ball=cfg.ball, log=log)


def sim_config_from_toml(text: str) -> SimConfig:
    """Parse a simulator configuration from TOML text.

    Missing sections and keys keep their defaults. Unknown sections or keys,
    values of the wrong type and values a dataclass rejects raise
    ``ValueError`` naming the key path (``sensors.gyro.noise_ut: ...``).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"not valid TOML: {exc}") from None
    return dataclass_from_table(SimConfig, data)


def load_sim_config(path: str | Path) -> SimConfig:
    """Read a simulator configuration TOML file (see :func:`sim_config_from_toml`)."""
    return sim_config_from_toml(Path(path).read_text(encoding="utf-8"))


def sim_config_to_toml(cfg: SimConfig) -> str:
    """Write a configuration as commented TOML that :func:`sim_config_from_toml` reads back
    exactly."""
    header = [
        "# smallsize simulator configuration (sim2d.config.SimConfig).",
        "# SI units unless the key names another (deg, dn, px, ut); every key is optional:",
        "# a missing key keeps its default. Check a file with `smallsize sim config check FILE`.",
        "",
        "",
    ]
    return "\n".join(header) + dataclass_to_toml(cfg)


# ---------------------------------------------------------------- TOML → dataclass


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return f"an array {value!r}"
    return repr(value)


def _type_name(tp: Any) -> str:
    if is_dataclass(tp):
        return "a table"
    if tp is float:
        return "a number"
    if tp is int:
        return "an integer"
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return f"an array of {_type_name(args[0]).split(' ', 1)[1]}s"
        names = {_type_name(a).split(" ", 1)[1] for a in args}
        kind = names.pop() + "s" if len(names) == 1 else "values"
        return f"an array of {len(args)} {kind}"
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in args if a is not type(None))
    return getattr(tp, "__name__", str(tp))


def _convert(tp: Any, value: Any, path: str, base: Any) -> Any:
    """A TOML value as the field type ``tp`` (``base``: the value it replaces)."""
    if is_dataclass(tp) and isinstance(tp, type):
        return dataclass_from_table(tp, value, path, base if isinstance(base, tp) else None)
    wrong = ValueError(f"{path}: expected {_type_name(tp)}, got {_describe(value)}")
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise wrong
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise wrong
        return value
    if tp is bool or tp is str:
        if not isinstance(value, tp):
            raise wrong
        return value
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is tuple:
        if not isinstance(value, list):
            raise wrong
        if len(args) == 2 and args[1] is Ellipsis:
            kinds = [args[0]] * len(value)
        elif len(args) == len(value):
            kinds = list(args)
        else:
            raise wrong
        return tuple(_convert(k, v, f"{path}[{i}]", None)
                     for i, (k, v) in enumerate(zip(kinds, value, strict=True)))
    if origin in (typing.Union, types.UnionType):
        for alternative in args:
            if alternative is type(None):
                continue
            try:
                return _convert(alternative, value, path, base)
            except ValueError:
                continue
        raise wrong
    raise TypeError(f"{path}: fields of type {tp!r} cannot be read from TOML")


_HEAD = re.compile(r"^(\w+(?:, \w+)*)(?::\s*|\s+)(.*)$", re.DOTALL)


def _locate(cls: type, path: str, message: str, values: dict[str, Any],
            built: dict[str, Any]) -> str:
    """Prefix a dataclass's own ``ValueError`` message with the key path of the field it
    names (the field the file set, when the message names several)."""
    names = {f.name for f in fields(cls)}
    clauses = []
    for clause in message.split("; "):
        match = _HEAD.match(clause)
        if match and all(n in names for n in match.group(1).split(", ")):
            clauses.append((match.group(1).split(", "), match.group(2)))
    if not clauses:
        return f"{path or 'config'}: {message}"
    heads, rest = next(((h, r) for h, r in clauses if set(h) & set(values)), clauses[0])
    heads = [h for h in heads if h in values] or heads
    if len(heads) == 1 and "got" not in rest:
        rest = f"{rest}, got {built[heads[0]]!r}"
    return f"{', '.join(_join(path, h) for h in heads)}: {rest}"


def dataclass_from_table(cls: type, table: Any, path: str = "", base: Any = None) -> Any:
    """Build dataclass ``cls`` from a parsed TOML table.

    Args:
        cls: a dataclass whose field types are numbers, booleans, strings,
            tuples or unions of those, or nested dataclasses (sub-tables).
        table: the table (``dict``) read by :mod:`tomllib`.
        path: the table's dotted key path, for error messages ("" at the root).
        base: the instance whose values missing keys keep (default ``cls()``).

    Raises:
        ValueError: unknown keys, values of the wrong type, or values the
            dataclass itself rejects, with the key path in the message.
    """
    if not isinstance(table, dict):
        raise ValueError(f"{path}: expected a table, got {_describe(table)}")
    if base is None:
        try:
            base = cls()
        except TypeError:  # required fields: the table must give them
            base = None
    hints = typing.get_type_hints(cls)
    known = [f.name for f in fields(cls) if f.init]
    unknown = sorted(k for k in table if k not in known)
    if unknown:
        what = "section" if all(isinstance(table[k], dict) for k in unknown) else "key"
        where = f"[{path}]" if path else "the file"
        raise ValueError(f"{', '.join(_join(path, k) for k in unknown)}: unknown {what}"
                         f"{'s' if len(unknown) > 1 else ''} (known in {where}: "
                         f"{', '.join(known)})")
    values = {key: _convert(hints[key], raw, _join(path, key),
                            getattr(base, key, None) if base is not None else None)
              for key, raw in table.items()}
    try:
        if base is None:
            return cls(**values)
        return dataclasses.replace(base, **values)
    except ValueError as exc:
        built = {n: values.get(n, getattr(base, n, None)) for n in known}
        raise ValueError(_locate(cls, path, str(exc), values, built)) from None
    except TypeError as exc:
        raise ValueError(f"{path or 'config'}: {exc}") from None


# ---------------------------------------------------------------- dataclass → TOML


def _toml_scalar(value: Any) -> str:
    """One value in TOML: numbers, booleans, strings, tuples/lists of those."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        # repr round-trips exactly and spells the specials as TOML does (inf, -inf, nan).
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_scalar(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as TOML")


def _field_docs(cls: type) -> dict[str, str]:
    """Field name → its entry in the class docstring ("Attributes:" section, else a
    ``* ``name``: ...`` bullet), joined to one line."""
    lines = inspect.cleandoc(cls.__doc__ or "").splitlines()
    entries: list[tuple[list[str], list[str]]] = []  # (names, text lines)
    if "Attributes:" in lines:
        for line in lines[lines.index("Attributes:") + 1:]:
            if line.strip() and not line.startswith("    "):
                break
            entry = re.match(r"^    (\w+(?:, \w+)*):\s+(.*)$", line)
            if entry:
                entries.append((entry.group(1).split(", "), [entry.group(2).strip()]))
            elif line.startswith("        ") and entries:
                entries[-1][1].append(line.strip())
    docs = {name: " ".join(text) for names, text in entries for name in names}
    bullets: list[list[str]] = []
    open_bullet = False
    for line in lines:
        if line.startswith("* "):
            bullets.append([line[2:].strip()])
            open_bullet = True
        elif open_bullet and line.startswith("  ") and line.strip():
            bullets[-1].append(line.strip())
        else:
            open_bullet = False
    for bullet in bullets:
        text = " ".join(bullet)
        head, sep, body = text.partition(": ")
        names = re.findall(r"``(\w+)``", head)
        if not sep or not names:
            continue
        plain = body if head == f"``{names[0]}``" else text.replace("``", "")
        for name in names:
            docs.setdefault(name, plain)
    return docs


def _comment(text: str) -> list[str]:
    return ["# " + line for line in textwrap.wrap(text, _COMMENT_WIDTH - 2,
                                                  break_on_hyphens=False)]


def _summary(cls: type) -> str:
    doc = inspect.cleandoc(cls.__doc__ or "")
    return doc.split("\n\n", 1)[0].replace("\n", " ") if doc else ""


def dataclass_to_toml(obj: Any, path: str = "") -> str:
    """Write dataclass instance ``obj`` as TOML, one table per (nested) dataclass.

    Each table is headed by the class's docstring summary, each key by its
    docstring entry; scalar keys come before sub-tables, as TOML requires.
    ``path`` is the dotted name of ``obj``'s own table ("" at the root: its
    scalar fields, if any, are written as top-level keys).
    """
    cls = type(obj)
    docs = _field_docs(cls)
    lines: list[str] = []
    tables: list[tuple[str, Any]] = []
    scalars: list[str] = []
    for f in fields(obj):
        if not f.init:
            continue
        value = getattr(obj, f.name)
        if is_dataclass(value):
            tables.append((f.name, value))
            continue
        if f.name in docs:
            scalars.extend(_comment(docs[f.name]))
        scalars.append(f"{f.name} = {_toml_scalar(value)}")
    if path:
        summary = _summary(cls)
        lines.extend(_comment(f"{cls.__module__}.{cls.__qualname__}: {summary}"))
        lines.append(f"[{path}]")
    lines.extend(scalars)
    if path or scalars:
        lines.append("")
    text = "\n".join(lines) + ("\n" if lines else "")
    for name, value in tables:
        text += dataclass_to_toml(value, _join(path, name))
    return text
