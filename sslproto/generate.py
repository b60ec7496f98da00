"""Regenerate the checked-in ``*_pb2.py`` / ``*_pb2.pyi`` from this package's ``.proto`` files.

Run from anywhere (it finds the repository root itself)::

    python -m sslproto.generate            # rewrite the generated modules in place
    python -m sslproto.generate --check    # exit 1 if any would change

which runs, from the repository root, ::

    python -m grpc_tools.protoc -I . --python_out=. --pyi_out=. sslproto/*.proto

The ``.proto`` files live in the package folder and import each other as
``"sslproto/NAME.proto"``, so protoc writes ``from sslproto import NAME_pb2`` into the
generated code: the modules import each other as a normal package, nothing is patched
afterwards, and the names registered in protobuf's descriptor pool are
``sslproto/NAME.proto``. The generator is pinned (:data:`GENERATOR`, the test extra of
``pyproject.toml``) because the checked-in code is its byte-for-byte output;
``tests/sslproto/test_generated.py`` regenerates into a temporary folder and compares.

This module imports no third-party code: it runs protoc in a subprocess.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
ROOT = PACKAGE_DIR.parent
GENERATOR = "grpcio-tools==1.86.0"
"""The generator the checked-in code came from (protoc 7.35.1 gencode)."""


def proto_files() -> list[Path]:
    """The package's ``.proto`` files, sorted, relative to the repository root."""
    return sorted(p.relative_to(ROOT) for p in PACKAGE_DIR.glob("*.proto"))


def generated_names() -> list[str]:
    """The file names protoc writes for :func:`proto_files` (``NAME_pb2.py`` and ``.pyi``)."""
    return [f"{p.stem}_pb2{ext}" for p in proto_files() for ext in (".py", ".pyi")]


def generate(out_root: Path) -> list[Path]:
    """Run protoc with the output root ``out_root`` (it gets ``sslproto/NAME_pb2.py`` and
    ``.pyi``); returns the written files. Raises RuntimeError with protoc's message."""
    out_root.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", "grpc_tools.protoc", "-I", ".",
               f"--python_out={out_root}", f"--pyi_out={out_root}",
               *(str(p) for p in proto_files())]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"protoc failed ({done.returncode}): {done.stderr.strip()}")
    return [out_root / "sslproto" / name for name in generated_names()]


def differences() -> list[str]:
    """Names of the checked-in generated files that differ from a fresh generation
    (or are missing)."""
    with tempfile.TemporaryDirectory() as tmp:
        fresh = generate(Path(tmp))
        return [f.name for f in fresh
                if not (PACKAGE_DIR / f.name).is_file()
                or not filecmp.cmp(f, PACKAGE_DIR / f.name, shallow=False)]


def main(argv: list[str] | None = None) -> int:
    """``python -m sslproto.generate [--check]``; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m sslproto.generate",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="compare only; exit 1 when a generated file would change")
    args = parser.parse_args(argv)
    if args.check:
        changed = differences()
        for name in changed:
            print(f"sslproto/{name} differs from a fresh generation ({GENERATOR})")
        return 1 if changed else 0
    with tempfile.TemporaryDirectory() as tmp:
        for fresh in generate(Path(tmp)):
            target = PACKAGE_DIR / fresh.name
            staged = target.with_name(f".{fresh.name}.tmp")
            shutil.copyfile(fresh, staged)
            os.replace(staged, target)  # atomic: a reader sees the old or the new file
            print(f"wrote sslproto/{fresh.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
