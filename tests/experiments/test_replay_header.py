"""The match video's header line: labels laid out so that they never overlap."""

import itertools

import cv2
import numpy as np
import pytest

from experiments.replay import (
    HEADER_MARGIN_PX,
    FrameRecord,
    TopView,
    header_labels,
    header_layout,
)
from vision.field import Field

TITLE = "blue: fused   yellow: encoder   seed 22"


def _record(t_s: float = 3.2, left_s: float = 16.8) -> FrameRecord:
    return FrameRecord(frame=192, t_s=t_s, robots=(), ball=None, stage="NORMAL_FIRST_HALF",
                       command="PREPARE_KICKOFF_YELLOW", blue_goals=1, yellow_goals=0,
                       time_left_s=left_s)


def _disjoint(placed, width_px):
    spans = sorted((p.x_px, p.x_px + p.width_px) for p in placed)
    inside = all(a >= 0 and b <= width_px for a, b in spans)
    apart = all(b1 + HEADER_MARGIN_PX <= a2 for (_, b1), (a2, _) in itertools.pairwise(spans))
    return inside and apart


def test_seed_22_at_776_px_keeps_the_clock_and_the_title_apart():
    """The case of the issue: a 20 s match, seed 22, 776 px wide."""
    placed = header_layout(header_labels(_record(), TITLE), 776)
    texts = [p.text for p in placed]
    assert any("1 : 0" in t or "1:0" in t for t in texts)
    assert any("0:16" in t for t in texts)
    assert any("seed 22" in t for t in texts)
    assert _disjoint(placed, 776)


@pytest.mark.parametrize("width_px", [400, 450, 520, 600, 700, 776, 900, 1200, 2000])
def test_labels_never_overlap_and_the_score_and_clock_stay(width_px):
    placed = header_layout(header_labels(_record(), TITLE), width_px)
    assert _disjoint(placed, width_px)
    texts = " | ".join(p.text for p in placed)
    assert "1:0" in texts or "1 : 0" in texts
    assert "0:16" in texts


def test_wide_line_shows_every_label_in_full():
    labels = header_labels(_record(), TITLE)
    placed = header_layout(labels, 2000)
    assert [p.text for p in placed] == [lab.variants[0] for lab in labels]


def test_drawn_header_has_ink_only_inside_the_placed_boxes():
    view = TopView(Field.division_b(), px_per_m=80.0)
    record = _record()
    img = view.draw(record, TITLE)
    band = img[: view.header_px].astype(int)
    ink = np.abs(band - band[0, 0]).sum(axis=2) > 60
    placed = header_layout(header_labels(record, TITLE), view.width_px)
    covered = np.zeros(view.width_px, bool)
    for p in placed:
        covered[p.x_px - 1:p.x_px + p.width_px + 2] = True
    cols = ink.any(axis=0)
    assert cols.sum() > 100
    assert not (cols & ~covered).any()


def test_narrow_line_shortens_before_it_drops():
    """At 400 px the title shrinks to its seed and the stage to its command first."""
    texts = [p.text for p in header_layout(header_labels(_record(), TITLE), 400)]
    assert "seed 22" in texts
    assert "t " not in " ".join(texts)


def test_labels_measured_with_the_header_font():
    placed = header_layout(header_labels(_record(), TITLE), 776)
    for p in placed:
        assert p.width_px == cv2.getTextSize(p.text, cv2.FONT_HERSHEY_SIMPLEX, p.scale, 1)[0][0]
