"""A generic TOML mapping for frozen dataclasses (the simulator's configuration file).

:func:`dataclass_from_table` and :func:`dataclass_to_toml` walk any frozen
dataclass whose fields are numbers, booleans, strings, tuples of those, unions
of them, or nested dataclasses, resolving field types with
:func:`typing.get_type_hints`. Floats are written with ``repr`` so that a dump
reads back bit for bit; each key gets a comment from its field's documentation
(and, with limits, an "allowed:" line). Errors name the key path.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import re
import textwrap
import types
import typing
from dataclasses import fields, is_dataclass
from typing import Any

from robot_ctrl.limits import Limit

_COMMENT_WIDTH = 98

def join_key(path: str, key: str) -> str:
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
        try:
            return float(value)
        except OverflowError:
            raise ValueError(f"{path}: the integer {value} is too large for a number") from None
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
    return f"{', '.join(join_key(path, h) for h in heads)}: {rest}"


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
        raise ValueError(f"{', '.join(join_key(path, k) for k in unknown)}: unknown {what}"
                         f"{'s' if len(unknown) > 1 else ''} (known in {where}: "
                         f"{', '.join(known)})")
    values = {key: _convert(hints[key], raw, join_key(path, key),
                            getattr(base, key, None) if base is not None else None)
              for key, raw in table.items()}
    try:
        if base is None:
            return cls(**values)
        return dataclasses.replace(base, **values)
    except ValueError as exc:
        built = {n: values.get(n, getattr(base, n, None)) for n in known}
        raise ValueError(_locate(cls, path, str(exc), values, built)) from None
    except (TypeError, ArithmeticError) as exc:  # e.g. an integer too large for a float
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


def dataclass_to_toml(obj: Any, path: str = "", limits: dict[str, Limit] | None = None) -> str:
    """Write dataclass instance ``obj`` as TOML, one table per (nested) dataclass.

    Each table is headed by the class's docstring summary, each key by its
    docstring entry; scalar keys come before sub-tables, as TOML requires.
    ``path`` is the dotted name of ``obj``'s own table ("" at the root: its
    scalar fields, if any, are written as top-level keys). ``limits`` (key
    path → :class:`~robot_ctrl.limits.Limit`) adds an "allowed:" comment to
    the keys it lists.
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
        limit = limits.get(join_key(path, f.name)) if limits else None
        if limit is not None:
            scalars.extend(_comment(f"allowed: {limit.text(f.name)} ({limit.reason})"))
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
        text += dataclass_to_toml(value, join_key(path, name), limits)
    return text
