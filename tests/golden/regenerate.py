"""Regenerate the golden results that tests/integration/test_golden.py compares against.

    python tests/golden/regenerate.py [match|reproduce|turn ...]   (default: all)

Run it deliberately, only when a change is meant to change results, and say
why in the commit (the diff of these files is the change in behaviour). Each
golden is produced in a fresh interpreter by the public command line, with wall
times removed; files are written atomically.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent

MATCH_ARGS = ["match", "--duration", "30", "--seed", "4", "--blue", "fusion",
              "--yellow", "kalman"]
"""The 30 s match (both estimators, a goal-scoring seed is not needed: stats and events are)."""

REPRODUCE_ARGS = ["reproduce", "--quick", "--seed", "1", "--jobs", "2", "--no-progress"]
"""The quick run of the paper's experiments."""

TURN_ARGS = ["sim", "turn", "--angles", "90", "360", "--trials", "2", "--seed", "3"]
"""Table 1 from simulator truth, two trials per cell (its stdout is the golden)."""


def strip_wall_times(value: object) -> object:
    """The document without keys that hold wall-clock times (they differ run to run)."""
    if isinstance(value, dict):
        return {k: strip_wall_times(v) for k, v in value.items() if "wall" not in k}
    if isinstance(value, list):
        return [strip_wall_times(v) for v in value]
    return value


def run_cli(args: list[str], env_hash_seed: str) -> subprocess.CompletedProcess[str]:
    """``smallsize ARGS`` in a fresh interpreter with the given PYTHONHASHSEED."""
    env = dict(os.environ, PYTHONHASHSEED=env_hash_seed)
    code = "import sys; from experiments.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], env=env, capture_output=True,
                          text=True, check=True, timeout=600)


def match_document(hash_seed: str) -> object:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "match.json"
        run_cli([*MATCH_ARGS, "--json", str(out)], hash_seed)
        return strip_wall_times(json.loads(out.read_text(encoding="utf-8")))


def reproduce_document(hash_seed: str) -> object:
    with tempfile.TemporaryDirectory() as tmp:
        run_cli([*REPRODUCE_ARGS, "--out", tmp], hash_seed)
        return strip_wall_times(json.loads((Path(tmp) / "results.json").read_text("utf-8")))


def turn_text(hash_seed: str) -> str:
    return run_cli(TURN_ARGS, hash_seed).stdout


def _write(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def main(names: list[str]) -> int:
    names = names or ["match", "reproduce", "turn"]
    for name in names:
        if name == "match":
            _write(HERE / "match_30s_seed4.json", json.dumps(match_document("0"), indent=1) + "\n")
        elif name == "reproduce":
            _write(HERE / "reproduce_quick_seed1.json",
                   json.dumps(reproduce_document("0"), indent=1) + "\n")
        elif name == "turn":
            _write(HERE / "sim_turn_seed3.txt", turn_text("0"))
        else:
            print(f"unknown golden {name!r} (match, reproduce, turn)", file=sys.stderr)
            return 2
        print(f"regenerated {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
