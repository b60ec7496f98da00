"""The network and league-file fuzz targets hold their contract on a bounded, seeded run
(the long runs are `smallsize fuzz sim-packets ssl-log referee-message --seconds N`)."""

from __future__ import annotations

import pytest

from experiments import fuzz
from experiments.fuzz import run_target


@pytest.mark.parametrize("name", ["sim-packets", "ssl-log", "referee-message"])
def test_network_targets_do_not_crash(name):
    result = run_target(fuzz.TARGETS[name], max_inputs=400, seed=11)
    assert result.inputs >= 400
    assert result.crashes == [], result.crashes[0].traceback if result.crashes else ""
