"""Same seed, same numbers — in a fresh process, whatever Python's hash seed.

The goldens in tests/golden/ were written by ``python tests/golden/regenerate.py``
(a deliberate, documented step: regenerate only when a change is meant to change
results, and say why in the commit). Each test runs the public command line in
a new interpreter with a PYTHONHASHSEED different from the one that made the
golden, so anything that leaks process state into a run (``hash(str)`` mixed
into a seed, set iteration order, id()-keyed ordering) shows up as a diff.
Comparing two runs inside one interpreter, or its forked workers, cannot see
that.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

GOLDEN = Path(__file__).resolve().parent.parent / "golden"
sys.path.insert(0, str(GOLDEN))
import regenerate  # noqa: E402


def test_sim_turn_matches_its_golden_in_a_fresh_process():
    assert regenerate.turn_text("271828") == (GOLDEN / "sim_turn_seed3.txt").read_text("utf-8")


@pytest.mark.claims
def test_match_matches_its_golden_in_a_fresh_process():
    expected = json.loads((GOLDEN / "match_30s_seed4.json").read_text("utf-8"))
    assert regenerate.match_document("314159") == expected


@pytest.mark.claims
def test_reproduce_quick_matches_its_golden_in_a_fresh_process():
    expected = json.loads((GOLDEN / "reproduce_quick_seed1.json").read_text("utf-8"))
    assert regenerate.reproduce_document("161803") == expected
