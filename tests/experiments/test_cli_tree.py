"""Every command of the README's command list parses to a handler.

The README's command list is the contract of the CLI; a leaf command that
parses but has no handler would print the group's help and exit 2 instead of
running (this happened once when the parser moved into experiments/cli/).
"""

from __future__ import annotations

import pytest

from experiments.cli import build_parser

LEAVES = [
    ["reproduce"],
    ["sweep", "k"],
    ["calibrate-kinematics"],
    ["measure", "v.avi", "--calib", "c.yaml", "--robot", "blue:3"],
    ["sim", "turn"],
    ["sim", "render", "demo"],
    ["sim", "config", "dump"],
    ["sim", "config", "check", "f.toml"],
    ["config", "dump"],
    ["config", "check", "f.toml"],
    ["vision", "calibrate", "a.png", "--board", "9x6", "--square-m", "0.03", "--out", "c.yaml"],
    ["vision", "detect", "a.png"],
    ["vision", "track", "v.avi", "--calib", "c.yaml", "--out", "p.csv"],
    ["vision", "evaluate", "p.csv", "--truth", "t.csv"],
    ["match"],
    ["tournament", "--matches", "2", "--blue", "fusion", "--yellow", "kalman"],
    ["bench", "control"],
    ["bench", "sim"],
    ["bench", "render"],
    ["bench", "vision"],
    ["bench", "match"],
    ["firmware", "config", "--out", "rc_config.h"],
    ["firmware", "build", "--target", "cortex-m4", "--out", "fw"],
    ["bench", "firmware"],
    ["log", "info", "match.log"],
    ["log", "play", "match.log"],
    ["sim", "serve"],
    ["vision", "serve", "v.avi", "--calib", "c.yaml"],
    ["team", "--color", "blue"],
    ["bench", "net"],
    ["study", "spec.toml"],
    ["bench", "study"],
    ["tournament", "--matches", "2", "--backend", "ray", "--address", "127.0.0.1:6379"],
    ["reproduce", "--backend", "ray"],
    ["sweep", "k", "--backend", "local", "--jobs", "2"],
]


@pytest.mark.parametrize("argv", LEAVES, ids=[" ".join(a[:2]) for a in LEAVES])
def test_leaf_command_has_a_handler(argv):
    args = build_parser().parse_args(argv)
    assert callable(getattr(args, "func", None)), argv
    assert args.func.__name__.startswith("_cmd"), args.func
