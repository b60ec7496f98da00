"""The heading controller in C99 for robot firmware (the Python package stays the reference).

This folder ships the C sources (``rc.h`` and one ``.c`` file per module, cut
like the Python package) and :mod:`robot_ctrl.c.config`, which computes every
derived constant once, in double, from the Python reference and writes them
as exact hex floats into ``rc_config.h``. Standard library only: it is the
part of the firmware path that needs no compiler.
"""

from __future__ import annotations

from pathlib import Path

SOURCE_DIR = Path(__file__).resolve().parent
"""Where ``rc.h`` and the ``.c`` sources live."""

HEADER = "rc.h"
"""The one header of the C controller."""

SOURCES: tuple[str, ...] = (
    "rc_math.c",
    "rc_angles.c",
    "rc_kinematics.c",
    "rc_compass.c",
    "rc_checks.c",
    "rc_encoder.c",
    "rc_fusion.c",
    "rc_kalman.c",
    "rc_pid.c",
    "rc_controller.c",
    "rc_batch.c",
    "rc_loop.c",
)
"""The C translation units, in dependency order (every one includes only ``rc.h``)."""

COMPILE_FLAGS: tuple[str, ...] = (
    "-std=c99", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror", "-Wdouble-promotion",
)
"""Flags every build uses: C99, no fused multiply-add contraction, warnings as errors."""


def source_paths() -> tuple[Path, ...]:
    """Absolute paths of the C sources."""
    return tuple(SOURCE_DIR / name for name in SOURCES)
