"""``smallsize match``, ``smallsize tournament`` and ``smallsize bench match``."""

from __future__ import annotations

import argparse

from strategy.cli import register as _register


def register(sub: argparse._SubParsersAction, bench_sub: argparse._SubParsersAction) -> None:
    """Add ``match`` and ``tournament`` to ``sub`` and ``match`` to the bench group."""
    del bench_sub  # the strategy module still finds the bench group itself
    _register(sub)
