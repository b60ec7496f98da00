"""``smallsize measure VIDEO``: Table 1 / Fig. 4 figures of a team's own robot from video."""

from __future__ import annotations

from experiments.measure_cli import register

__all__ = ["register"]
