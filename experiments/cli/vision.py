"""``smallsize vision calibrate|detect|track|evaluate``."""

from __future__ import annotations

from vision.cli import register

__all__ = ["register"]
