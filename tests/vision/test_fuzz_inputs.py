"""The vision fuzz targets (vision/fuzzing.py), a bounded number of inputs each: every
reader of outside data either succeeds or raises vision.errors.InputError.

``smallsize fuzz TARGET --seconds N`` runs the same targets for longer; the inputs here
are fixed (``derandomize=True``), so a failure here is repeatable.
"""

from __future__ import annotations

import contextlib

import pytest
from hypothesis import HealthCheck, given, settings

from vision.errors import InputError
from vision.fuzzing import VISION_TARGETS

EXAMPLES = {"calibration": 250, "colors": 250, "video": 100, "frames": 20, "csv": 250}
"""Inputs per target: together a few seconds."""


def test_every_vision_target_is_budgeted():
    assert set(EXAMPLES) == set(VISION_TARGETS)
    assert all(VISION_TARGETS[name].allowed == (InputError,) for name in VISION_TARGETS)


@pytest.mark.parametrize("name", sorted(VISION_TARGETS))
def test_reader_succeeds_or_raises_the_one_error_type(name, tmp_path):
    target = VISION_TARGETS[name]

    @settings(derandomize=True, max_examples=EXAMPLES[name], deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(target.inputs())
    def one(case):
        with contextlib.suppress(InputError):
            target.check(case, tmp_path)

    one()
