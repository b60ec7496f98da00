"""The firmware path: ``smallsize firmware config ROBOT.toml --out rc_config.h``.

The C controller lives in ``robot_ctrl/c`` (the Python package stays the
reference); its constants are computed by :mod:`robot_ctrl.c.config` in double
and written as exact hex floats. This module is what the command-line group
calls: :func:`firmware_config` reads a robot's TOML (or uses the defaults) and
writes the header, :func:`firmware_header` returns its text (the command line,
:mod:`experiments.cli.firmware`, writes it through the output discipline).
"""

from __future__ import annotations

from pathlib import Path

from robot_ctrl import ControllerConfig, load_config
from robot_ctrl.c import SOURCE_DIR, SOURCES
from robot_ctrl.c.config import firmware_constants, render_config_header

DEFAULT_DT_S = 1.0 / 140.0
"""The robot's control period, s (140 Hz, DESIGN.md §3)."""


def firmware_config(toml_path: str | Path | None, out_path: str | Path,
                    dt_s: float = DEFAULT_DT_S) -> Path:
    """Write ``rc_config.h`` for a robot.

    Args:
        toml_path: the robot's controller TOML (:func:`robot_ctrl.load_config`);
            None for the defaults.
        out_path: the header to write.
        dt_s: control period, s.

    Returns:
        The path written.

    Raises:
        ValueError: the TOML is invalid (the message names the key), or ``dt_s`` is not
            in (0, 1) s.
    """
    from experiments.outputs import write_text

    text, _ = firmware_header(toml_path, dt_s)
    return write_text(out_path, text, inputs=(toml_path,))


def firmware_header(toml_path: str | Path | None,
                    dt_s: float = DEFAULT_DT_S) -> tuple[str, ControllerConfig]:
    """The text of ``rc_config.h`` for a robot and the configuration it was made from.

    Raises:
        ValueError: the TOML is invalid (the message names the key), or ``dt_s`` is not
            in (0, 1) s.
    """
    if not (0.0 < dt_s < 1.0):
        raise ValueError(f"dt_s: must be in (0, 1) s, got {dt_s!r}")
    if toml_path is None:
        config, source = ControllerConfig(), "the default configuration"
    else:
        config, source = load_config(toml_path), Path(toml_path).name
    return render_config_header(config, dt_s, source), config


def describe(config: ControllerConfig | None = None, dt_s: float = DEFAULT_DT_S) -> str:
    """A short summary of what the header holds (for the command's output)."""
    constants = firmware_constants(config, dt_s)
    count = sum(len(fields) for fields in constants.values())
    wheels = constants["kin"]["wheel_count"]
    return (f"{count} constants, {wheels} wheels, control period {dt_s:.6g} s; "
            f"C sources: {SOURCE_DIR} ({', '.join(SOURCES)} and rc.h)")
