"""Builds of the C controller shared by the firmware tests (compiled once per session)."""

from __future__ import annotations

import pytest

from robot_ctrl.c.config import write_config_header
from sim2d.firmware import FirmwareLibrary, build, find_compiler

NO_COMPILER = ("no C compiler on this machine ($CC, cc, gcc or clang): "
               "the C controller cannot be built")


def _build(tmp_path_factory: pytest.TempPathFactory, precision: str) -> FirmwareLibrary:
    if find_compiler() is None:
        pytest.skip(NO_COMPILER)
    root = tmp_path_factory.mktemp(f"rc_{precision}")
    header = write_config_header(None, root / "rc_config.h")
    return build(precision, build_dir=root, config_header=header)


@pytest.fixture(scope="session")
def rc_double(tmp_path_factory: pytest.TempPathFactory) -> FirmwareLibrary:
    """The host double build (``-DRC_DOUBLE``), with the default ``rc_config.h`` compiled in."""
    return _build(tmp_path_factory, "double")


@pytest.fixture(scope="session")
def rc_float(tmp_path_factory: pytest.TempPathFactory) -> FirmwareLibrary:
    """The float32 build, with the default ``rc_config.h`` compiled in."""
    return _build(tmp_path_factory, "float32")
