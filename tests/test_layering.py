"""The import matrix of DESIGN.md §8, checked on the source, not claimed.

Every ``import`` / ``from ... import`` of every module of every package
(function-level imports included: a lazy import is still an arrow) is mapped to
the project package it names; an arrow the matrix forbids fails the test with
the file and line. ``robot_ctrl`` and ``sslproto`` must also stay free of
third-party code (robot_ctrl: standard library only, it is flashed onto robots).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("robot_ctrl", "sslproto", "vision", "sim2d", "strategy", "viewer",
            "experiments")

ALLOWED: dict[str, frozenset[str]] = {
    "robot_ctrl": frozenset(),
    "sslproto": frozenset(),
    "vision": frozenset({"robot_ctrl", "sslproto"}),
    "sim2d": frozenset({"robot_ctrl", "sslproto", "vision"}),
    "strategy": frozenset({"robot_ctrl", "sslproto", "vision"}),
    # The web viewer is a league tool: the wire formats and the field's facts only.
    "viewer": frozenset({"sslproto", "vision"}),
    "experiments": frozenset({"robot_ctrl", "sslproto", "vision", "sim2d", "strategy",
                              "viewer"}),
}
"""Row: the importing package; value: the project packages it may import (itself aside)."""


def _arrows(path: Path):
    """(line, imported top-level name) for every absolute import in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module.split(".")[0]


def _files(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


def test_matrix_covers_every_package_of_the_project():
    on_disk = {p.name for p in ROOT.iterdir() if (p / "__init__.py").is_file()}
    assert on_disk - {"tests"} <= set(PACKAGES), on_disk


@pytest.mark.parametrize("package", [p for p in PACKAGES if (ROOT / p).is_dir()])
def test_no_arrow_against_the_matrix(package):
    files = _files(package)
    assert files, package
    offenders = [
        f"{f.relative_to(ROOT)}:{line} imports {name}"
        for f in files
        for line, name in _arrows(f)
        if name in PACKAGES and name != package and name not in ALLOWED[package]
    ]
    assert offenders == []


@pytest.mark.parametrize("package", [p for p in ("robot_ctrl", "sslproto") if (ROOT / p).is_dir()])
def test_ground_floor_imports_only_the_standard_library(package):
    allowed = set(sys.stdlib_module_names) | {package, "__future__"}
    if package == "sslproto":
        allowed |= {"google"}  # the protobuf runtime its generated code needs
    offenders = [
        f"{f.relative_to(ROOT)}:{line} imports {name}"
        for f in _files(package)
        for line, name in _arrows(f)
        if name not in allowed
    ]
    assert offenders == []


def test_sslproto_takes_only_the_protobuf_runtime_from_google():
    """The ``google`` exception of the ground floor is the protobuf runtime, nothing else
    under that namespace."""
    if not (ROOT / "sslproto").is_dir():
        pytest.skip("no sslproto package")
    offenders = []
    for f in _files("sslproto"):
        tree = ast.parse(f.read_text(encoding="utf-8"), filename=str(f))
        for node in ast.walk(tree):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            offenders += [f"{f.relative_to(ROOT)}:{node.lineno} imports {name}"
                          for name in names
                          if name.split(".")[0] == "google"
                          and name.split(".")[:2] != ["google", "protobuf"]]
    assert offenders == []


def test_the_check_sees_a_forbidden_arrow(tmp_path):
    """The scanner itself: a strategy module importing the simulator is found,
    also when the import hides in a function."""
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from sim2d import World\n    import experiments.cli\n",
                   encoding="utf-8")
    names = [name for _, name in _arrows(bad)]
    assert names == ["sim2d", "experiments"]
    assert not ALLOWED["strategy"] & set(names)


def test_cross_package_tests_live_in_integration():
    """A test under tests/<package>/ imports only that package (and what the matrix
    lets it import, through that package's own public names) — tests that wire
    several packages together live in tests/integration/."""
    offenders = []
    for package in PACKAGES:
        folder = ROOT / "tests" / package
        if not folder.is_dir():
            continue
        for f in sorted(folder.rglob("*.py")):
            for line, name in _arrows(f):
                if name in PACKAGES and name != package and name not in ALLOWED[package]:
                    offenders.append(f"{f.relative_to(ROOT)}:{line} imports {name}")
    assert offenders == []
