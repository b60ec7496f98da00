"""robot_ctrl runs on robots: standard library only, nothing else of this project."""

import ast
import sys
from pathlib import Path

import robot_ctrl

PACKAGE = Path(robot_ctrl.__file__).parent


def _imports(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split(".")[0]


def test_only_stdlib_and_itself():
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) >= 10
    allowed = set(sys.stdlib_module_names) | {"robot_ctrl", "__future__"}
    offenders = {(f.name, m) for f in files for m in _imports(f) if m not in allowed}
    assert offenders == set()


def test_step_path_reads_no_clock():
    for f in PACKAGE.rglob("*.py"):
        if f.name == "runtime.py":
            continue  # the one place that reads a clock
        names = set(_imports(f))
        assert "time" not in names and "datetime" not in names, f.name
