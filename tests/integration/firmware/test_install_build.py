"""``pip install`` builds the binding (setup.py → sim2d/firmware_build.py), and a stale
installed build is never used."""

from __future__ import annotations

import importlib

import pytest

from sim2d import firmware
from sim2d.firmware_build import INSTALLED_WHEELS, digest


@pytest.mark.parametrize("precision", ["double", "float32"])
def test_the_install_built_both_extensions_and_build_uses_them_when_current(precision):
    module = importlib.import_module(f"sim2d._rc_{precision}")   # made by pip install
    installed = module.ffi.string(module.lib.rc_build_digest()).decode()
    built = firmware.build(precision)
    if installed == digest(precision, INSTALLED_WHEELS, ""):
        assert built.lib is module.lib                  # no compiler run at all
    else:                                               # sources edited since the install
        assert built.lib is not module.lib
        assert built.ffi.string(built.lib.rc_build_digest()).decode() != installed


def test_a_stale_install_is_refused(monkeypatch):
    """An installed build whose digest differs from the present sources is not used."""
    monkeypatch.setattr(firmware, "_CACHE", {})
    assert firmware._installed("double", "0" * 16) is None
