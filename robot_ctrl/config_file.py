"""One TOML file per robot: read, check and write a :class:`~robot_ctrl.params.ControllerConfig`.

Sections ``[robot]``, ``[estimator]``, ``[gains]``; keys are the dataclass
fields with their units in the name. A file must also pass
:func:`robot_ctrl.limits.check_config`; errors name the key as ``[section].key``.
"""

from __future__ import annotations

import tomllib
import typing
from dataclasses import fields
from pathlib import Path
from typing import Any

from robot_ctrl.limits import check_config
from robot_ctrl.params import ControllerConfig, ControllerGains, EstimatorConfig, RobotParams

_SECTIONS: dict[str, type] = {
    "robot": RobotParams,
    "estimator": EstimatorConfig,
    "gains": ControllerGains,
}


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where}: expected a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{where}: the integer {value} is too large for a number") from None


def _convert(tp: Any, value: Any, where: str) -> Any:
    """A TOML value as the field type (``int``, ``float``, ``tuple[float, ...]`` or
    ``float | tuple[float, ...]``)."""
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{where}: expected an integer, got {value!r}")
        return value
    if tp is float:
        return _number(value, where)
    if typing.get_origin(tp) is tuple:
        if not isinstance(value, list):
            raise ValueError(f"{where}: expected an array of numbers, got {value!r}")
        return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))
    args = typing.get_args(tp)  # float | tuple[float, ...]
    if isinstance(value, list) and any(typing.get_origin(a) is tuple for a in args):
        return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))
    if float in args:
        return _number(value, where)
    raise ValueError(f"{where}: expected a number or an array of numbers, got {value!r}")


def _from_table(cls: type, table: Any, section: str) -> Any:
    if not isinstance(table, dict):
        raise ValueError(f"[{section}]: expected a table, got {table!r}")
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise ValueError(f"[{section}]: unknown key(s) {', '.join(unknown)}")
    hints = typing.get_type_hints(cls)
    values = {key: _convert(hints[key], value, f"[{section}].{key}")
              for key, value in table.items()}
    try:
        return cls(**values)
    except ValueError as exc:
        raise ValueError(f"[{section}].{exc}") from None


def config_from_toml(text: str) -> ControllerConfig:
    """Parse a controller configuration from TOML text.

    Sections ``[robot]``, ``[estimator]``, ``[gains]``; every key optional
    (missing keys keep their defaults). Unknown sections or keys, values of
    the wrong type, values a dataclass refuses and values outside
    :data:`~robot_ctrl.limits.LIMITS` or the geometry checks of :func:`check_config` raise
    ``ValueError`` naming the key (``[robot].wheel_angles_deg: ...``).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"not valid TOML: {exc}") from None
    unknown = sorted(set(data) - set(_SECTIONS))
    if unknown:
        raise ValueError(f"unknown section(s) {', '.join(unknown)}")
    parts = {name: _from_table(cls, data.get(name, {}), name) for name, cls in _SECTIONS.items()}
    config = ControllerConfig(**parts)
    check_config(config)
    return config


def load_config(path: str | Path) -> ControllerConfig:
    """Read a controller configuration TOML file (see :func:`config_from_toml`)."""
    return config_from_toml(Path(path).read_text(encoding="utf-8"))


def _toml_value(value: Any) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    return repr(float(value))


def config_to_toml(config: ControllerConfig) -> str:
    """Write a configuration as TOML that :func:`config_from_toml` reads back exactly."""
    lines: list[str] = []
    for name in _SECTIONS:
        part = getattr(config, name)
        lines.append(f"[{name}]")
        for f in fields(part):
            lines.append(f"{f.name} = {_toml_value(getattr(part, f.name))}")
        lines.append("")
    return "\n".join(lines)
