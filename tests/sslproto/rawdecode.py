"""protoc's ``--decode_raw`` as a tree: an independent reading of serialized bytes.

``--decode_raw`` knows no schema: it prints each field's number and what its wire type
holds (a decimal varint, ``0x`` + 8 hex digits for fixed32, + 16 for fixed64, a quoted
string for length-delimited bytes, ``N { ... }`` when those bytes parse as a message).
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import dataclass

VARINT, FIXED32, FIXED64, BYTES, MESSAGE = "varint", "fixed32", "fixed64", "bytes", "message"


@dataclass(frozen=True)
class RawField:
    """One field as protoc saw it: number, wire kind, text of the value or the fields of
    a nested message."""

    number: int
    kind: str
    text: str = ""
    fields: tuple[RawField, ...] = ()


def decode_raw(data: bytes) -> tuple[RawField, ...]:
    """Run ``python -m grpc_tools.protoc --decode_raw`` on ``data`` and parse its output."""
    done = subprocess.run([sys.executable, "-m", "grpc_tools.protoc", "--decode_raw"],
                          input=data, capture_output=True, check=True, timeout=60)
    lines = done.stdout.decode("utf-8").splitlines()
    fields, end = _parse(lines, 0)
    assert end == len(lines), lines[end:]
    return fields


def _kind(value: str) -> str:
    if value.startswith('"'):
        return BYTES
    if value.startswith("0x"):
        return FIXED32 if len(value) == 10 else FIXED64
    int(value)  # a decimal varint, or the format changed
    return VARINT


def _parse(lines: list[str], i: int) -> tuple[tuple[RawField, ...], int]:
    out: list[RawField] = []
    while i < len(lines):
        line = lines[i].strip()
        if line == "}":
            return tuple(out), i + 1
        if line.endswith("{"):
            inner, i = _parse(lines, i + 1)
            out.append(RawField(int(line[:-1].strip()), MESSAGE, fields=inner))
            continue
        number, _, value = line.partition(": ")
        out.append(RawField(int(number), _kind(value), text=value))
        i += 1
    return tuple(out), i


def kinds(fields: tuple[RawField, ...]) -> dict[int, str]:
    """``{number: kind}`` of one level (a repeated field must keep one kind)."""
    table: dict[int, str] = {}
    for f in fields:
        assert table.setdefault(f.number, f.kind) == f.kind, f
    return table


def child(fields: tuple[RawField, ...], number: int) -> tuple[RawField, ...]:
    """The fields of the first nested message with ``number``."""
    for f in fields:
        if f.number == number and f.kind == MESSAGE:
            return f.fields
    raise KeyError(number)
