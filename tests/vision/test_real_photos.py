"""Real overhead photos of a lab field (shared test data): automatic colours, no calibration.

Ground truth: the six robot centres were labelled by hand, looking at 12× nearest-neighbour
enlargements of each robot with a 2-px grid, by reading off the left, right, top and
bottom of the blue centre dot's dark outer rim and taking the midpoints (for the robot
partly covered by a white object in the lights-on photo the top rim is hidden, so its
vertical centre is the bottom rim minus the horizontal radius). Reading uncertainty is
about 1 px; the requirement is 5 px. The camera moved slightly between the photos, so
each has its own labels. IDs are not checked (the markers are not the standard geometry).
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from vision.colors import classify
from vision.pipeline import VisionPipeline

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "real-field-photos"

LABELS_PX = {
    "lab-field-lights-on.jpg": [(840.2, 357.7), (1101.5, 298.4), (663.8, 593.8),
                                (807.8, 694.9), (1111.8, 733.5), (646.5, 876.7)],
    "lab-field-lights-off.jpg": [(840.7, 356.3), (1101.7, 298.5), (664.4, 594.2),
                                 (808.4, 695.1), (1112.3, 733.5), (647.1, 876.0)],
}
TOLERANCE_PX = 5.0

pytestmark = pytest.mark.skipif(not DATA.is_dir(),
                                reason=f"real field photos not available ({DATA} is absent)")


def _check(robots_px: list[tuple[str, float, float]], labels: list[tuple[float, float]]) -> None:
    """Every labelled robot found once as blue within 5 px, and nothing else."""
    assert len(robots_px) == len(labels), robots_px
    for lx, ly in labels:
        near = [(team, math.hypot(x - lx, y - ly)) for team, x, y in robots_px
                if math.hypot(x - lx, y - ly) <= TOLERANCE_PX]
        assert len(near) == 1, (lx, ly, robots_px)
        assert near[0][0] == "blue"


@pytest.fixture(scope="module", params=sorted(LABELS_PX))
def photo(request):
    image = cv2.imread(str(DATA / request.param))
    assert image is not None and image.shape == (1080, 1920, 3)
    pipe = VisionPipeline(None)
    return request.param, image, pipe, pipe.process(image)


def test_pipeline_finds_every_robot_and_nothing_else(photo):
    name, _, _, det = photo
    _check([(r.team, r.pixel_x, r.pixel_y) for r in det.robots], LABELS_PX[name])
    assert all(r.x_m is None and r.theta_rad is None for r in det.robots)


def test_automatic_colours_leave_carpet_lines_and_floor_out(photo):
    """The green class is the corner dots, not the carpet; nothing is yellow enough to be a
    team colour; blue is the six centre dots."""
    _, image, pipe, _ = photo
    masks = classify(image, pipe.profile)
    n = image.shape[0] * image.shape[1]
    assert cv2.countNonZero(masks.green) < 0.005 * n
    assert cv2.countNonZero(masks.yellow) < 0.0005 * n
    assert cv2.countNonZero(masks.orange) < 0.01 * n  # balls, a box, patches of wooden floor
    stats = cv2.connectedComponentsWithStats(masks.blue)[2]
    assert np.count_nonzero(stats[1:, cv2.CC_STAT_AREA] >= 20) == 6
