"""robot_ctrl runs on robots: no clock in the step path.

(That it imports only the standard library is checked in tests/test_layering.py.)
"""

import ast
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


def test_step_path_reads_no_clock():
    for f in PACKAGE.rglob("*.py"):
        if f.name == "runtime.py":
            continue  # the one place that reads a clock
        names = set(_imports(f))
        assert "time" not in names and "datetime" not in names, f.name
