"""Automatic colour calibration: a :class:`~vision.colors.ColorProfile` fitted to one frame.

:func:`auto_calibrate` works in OpenCV's 8-bit HSV, the space of the profile's
boxes (:mod:`vision.colors`), in six steps:

1. Candidate dots: for each class, a wide hue sector is thresholded at several
   value floors (so a pale dot on a grey top and a saturated dot on black are
   both isolated at some level) and its connected components that are dot-like
   (small, compact, not elongated) are kept and merged across levels. The
   field carpet, white lines, wooden floor or a shoe form huge, elongated or
   unsaturated regions and drop out here.
2. Pattern evidence: a blue or yellow candidate is a marker centre only when at
   least two pink/green candidates of a plausible size lie at the standard
   pattern's corner distance (2.6 centre-dot radii, ±40 %); those corner dots
   are the pink and green samples. Orange samples are dot-like orange blobs
   away from every robot that stand out from their surroundings (a lit patch of
   a brownish floor is dot-like at a high value floor but is the floor's colour).
   So green carpet texture, lines and furniture never become samples: they are
   never arranged like a pattern.
3. Ranges: from the core pixels of each class's samples, the hue interval is the
   1–99 % spread plus a margin, the S and V floors half the median (about the
   level of a pixel half covered by the dot).
4. Rejection of the background: an HSV histogram of the whole frame counts
   how many pixels outside the samples each box would accept; the box is
   tightened (raising floors, narrowing hue; a coordinate search in which each
   step moves one bound by the amount that pays best) until those false pixels
   are few compared with the true ones. Thin elongated structures (lines,
   edges) are not counted, because the blob filters discard them anyway; large
   regions (the carpet, the floor) are. Classes without samples start from
   :data:`DEFAULT_PROFILE` and are tightened against large regions only (a lone
   ball must not narrow the orange class). Then floors rise until no dot-sized
   clump of false pixels is left.
5. Clearing of the background regions: the bounds move, exactly on the pixels,
   until the box accepts no pixel at all of a large region (carpet, floor) of a
   colour near the class, while every sample dot keeps most of its core
   (:func:`_clear_background`; why in :func:`auto_calibrate`).
6. Overlapping hue intervals of two classes are split between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from vision.colors import (
    COLOR_NAMES,
    DEFAULT_PROFILE,
    HUE_MAX,
    ColorProfile,
    HsvRange,
    check_bgr,
)
from vision.field import BALL_RADIUS_M, TEAMS
from vision.pattern import CENTER_DOT_RADIUS_M, CORNER_DISTANCE_M, CORNER_DOT_RADIUS_M

# ------------------------------------------------ one box on the HSV planes


def _channel_test(plane: np.ndarray, lo: int, hi: int, value: int) -> np.ndarray | None:
    """``value`` where lo ≤ plane ≤ hi, else 0 (None when the test passes everywhere)."""
    if lo <= 0 and hi >= 255:
        return None
    if hi >= 255:  # one-sided: a threshold is twice as fast as inRange
        return cv2.threshold(plane, lo - 1, value, cv2.THRESH_BINARY)[1]
    if lo <= 0:
        return cv2.threshold(plane, hi, value, cv2.THRESH_BINARY_INV)[1]
    r = cv2.inRange(plane, lo, hi)
    return r if value == 255 else cv2.bitwise_and(r, value)


def _hue_mask(h: np.ndarray, rng: HsvRange) -> np.ndarray:
    """255 where the hue plane is in the box's hue interval (wrapping through 0)."""
    if rng.wraps:
        return cv2.bitwise_or(cv2.inRange(h, rng.h_min, HUE_MAX), cv2.inRange(h, 0, rng.h_max))
    return cv2.inRange(h, rng.h_min, rng.h_max)


def _mask(planes: tuple[np.ndarray, np.ndarray, np.ndarray], rng: HsvRange,
          value: int = 255, hue: np.ndarray | None = None) -> np.ndarray:
    """``value`` where the pixel is in the box ``rng``, else 0 (uint8); ``hue`` is the
    hue test if already computed (not modified)."""
    h, s, v = planes
    mask = _hue_mask(h, rng) if hue is None else hue.copy()
    tests = [(p, lo, hi) for p, lo, hi in ((s, rng.s_min, rng.s_max), (v, rng.v_min, rng.v_max))
             if lo > 0 or hi < 255]
    for k, (plane, lo, hi) in enumerate(tests):
        # The last test writes ``value`` directly (255 & value = value).
        t = _channel_test(plane, lo, hi, value if k == len(tests) - 1 else 255)
        assert t is not None
        cv2.bitwise_and(mask, t, dst=mask)
    if not tests and value != 255:
        cv2.bitwise_and(mask, value, dst=mask)
    return mask



_SECTORS: dict[str, tuple[int, int, int]] = {
    # colour: (h_min, h_max, s_min) of the wide search sector
    "blue": (85, 135, 60),
    "yellow": (18, 42, 70),
    "pink": (135, 8, 45),
    "green": (35, 95, 15),
    "orange": (0, 24, 90),
}
_V_LEVELS = (60, 100, 140, 180, 215)
"""Value floors at which the sectors are searched for dot-like components."""
_RING_LO, _RING_HI = 0.6, 1.4
"""Accepted corner distance, as a fraction of the standard one (2.6 centre radii)."""
_CORNER_TO_CENTER = CORNER_DISTANCE_M / CENTER_DOT_RADIUS_M
_CORNER_AREA_RATIO = (CORNER_DOT_RADIUS_M / CENTER_DOT_RADIUS_M) ** 2
_S_BIN, _V_BIN = 8, 8
_BALL_AREA_RATIO = (BALL_RADIUS_M / CENTER_DOT_RADIUS_M) ** 2


@dataclass(frozen=True)
class _Candidates:
    x: np.ndarray
    y: np.ndarray
    area: np.ndarray

    @property
    def radius(self) -> np.ndarray:
        return np.sqrt(self.area / math.pi)

    def __len__(self) -> int:
        return len(self.x)

    def take(self, keep: np.ndarray) -> _Candidates:
        return _Candidates(self.x[keep], self.y[keep], self.area[keep])


def _sector_mask(planes: tuple[np.ndarray, np.ndarray, np.ndarray], color: str,
                 v_floor: int) -> np.ndarray:
    h_min, h_max, s_min = _SECTORS[color]
    return _mask(planes, HsvRange(h_min, h_max, s_min, 255, v_floor, 255))


def _dot_like(mask: np.ndarray, min_area: float, max_area: float) -> _Candidates:
    """Compact components of a mask: small, filled, not elongated."""
    _, _, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    w = stats[1:, cv2.CC_STAT_WIDTH].astype(np.float64)
    h = stats[1:, cv2.CC_STAT_HEIGHT].astype(np.float64)
    area = stats[1:, cv2.CC_STAT_AREA].astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        keep = ((area >= min_area) & (area <= max_area) & (np.minimum(w, h) >= 2)
                & (np.maximum(w, h) <= 2.2 * np.minimum(w, h)) & (area >= 0.5 * w * h))
    c = centroids[1:][keep]
    return _Candidates(c[:, 0], c[:, 1], area[keep])


def _merge_levels(levels: list[_Candidates]) -> _Candidates:
    """One candidate per dot across value levels: the largest compact version."""
    x = np.concatenate([c.x for c in levels])
    y = np.concatenate([c.y for c in levels])
    area = np.concatenate([c.area for c in levels])
    order = np.argsort(-area)
    kept: list[int] = []
    for i in order:
        r = math.sqrt(area[i] / math.pi)
        if all(math.hypot(x[i] - x[j], y[i] - y[j]) > r for j in kept):
            kept.append(int(i))
    idx = np.array(kept, dtype=np.int64)
    return _Candidates(x[idx], y[idx], area[idx])


def _find_candidates(planes: tuple[np.ndarray, np.ndarray, np.ndarray], color: str,
                     min_area: float, max_area: float) -> _Candidates:
    return _merge_levels([_dot_like(_sector_mask(planes, color, v), min_area, max_area)
                          for v in _V_LEVELS])


def _pattern_evidence(centres: _Candidates, corners: _Candidates) -> tuple[np.ndarray,
                                                                           np.ndarray]:
    """(centre is a marker centre, corner belongs to one) from the corner ring test."""
    if len(centres) == 0 or len(corners) == 0:
        return np.zeros(len(centres), bool), np.zeros(len(corners), bool)
    d = np.hypot(corners.x[None, :] - centres.x[:, None], corners.y[None, :] - centres.y[:, None])
    expected = _CORNER_TO_CENTER * centres.radius[:, None]
    ratio = corners.area[None, :] / centres.area[:, None]
    near = ((d >= _RING_LO * expected) & (d <= _RING_HI * expected)
            & (ratio >= 0.2 * _CORNER_AREA_RATIO) & (ratio <= 2.5 * _CORNER_AREA_RATIO))
    is_centre = near.sum(axis=1) >= 2
    is_corner = near[is_centre].any(axis=0)
    return is_centre, is_corner


def _disc_mask(shape: tuple[int, int], cands: _Candidates, scale: float,
               extra_px: float = 0.0) -> np.ndarray:
    mask = np.zeros(shape, np.uint8)
    for x, y, r in zip(cands.x, cands.y, cands.radius, strict=True):
        cv2.circle(mask, (round(x * 16), round(y * 16)), max(1, round((scale * r + extra_px) * 16)),
                   255, -1, lineType=cv2.LINE_8, shift=4)
    return mask


def _hue_shift(color: str) -> int:
    """Shift that moves a wrapping class away from the 0/179 seam."""
    return 90 if color in ("pink", "orange") else 0


def _box_from_samples(hsv: np.ndarray, core: np.ndarray, color: str) -> HsvRange | None:
    px = hsv[core > 0]
    if len(px) < 4:
        return None
    shift = _hue_shift(color)
    hue = (px[:, 0].astype(np.int32) + shift) % 180
    h_lo = int(np.percentile(hue, 1)) - 4
    h_hi = int(np.percentile(hue, 99)) + 4
    if h_hi - h_lo > 60:  # not one colour
        return None
    # Floors at half the dots' typical S and V: about where an edge pixel is half dot,
    # so blurred neighbouring dots stay apart.
    s_min = max(10, int(0.5 * np.median(px[:, 1])))
    v_min = max(40, int(0.5 * np.median(px[:, 2])))
    return HsvRange((h_lo - shift) % 180, (h_hi - shift) % 180, s_min, 255, v_min, 255)


class _BoxCounter:
    """Pixel counts of HSV boxes from a 3-D histogram (integral volume, O(1) per box)."""

    def __init__(self, hsv: np.ndarray, mask: np.ndarray | None):
        hist = cv2.calcHist([hsv], [0, 1, 2], mask, [180, 256 // _S_BIN, 256 // _V_BIN],
                            [0, 180, 0, 256, 0, 256]).astype(np.float64)
        self.total = float(hist.sum())
        cum = np.zeros((181, hist.shape[1] + 1, hist.shape[2] + 1))
        cum[1:, 1:, 1:] = hist.cumsum(0).cumsum(1).cumsum(2)
        self.cum = cum

    def _box(self, h0: int, h1: int, s0: int, s1: int, v0: int, v1: int) -> float:
        c = self.cum
        h1, s1, v1 = h1 + 1, s1 + 1, v1 + 1
        return float(c[h1, s1, v1] - c[h0, s1, v1] - c[h1, s0, v1] - c[h1, s1, v0]
                     + c[h0, s0, v1] + c[h0, s1, v0] + c[h1, s0, v0] - c[h0, s0, v0])

    def count(self, b: tuple[int, int, int, int, int, int]) -> float:
        """Pixels in the box (h_min, h_max, s_bin_min, s_bin_max, v_bin_min, v_bin_max)."""
        h0, h1, s0, s1, v0, v1 = b
        if h0 <= h1:
            return self._box(h0, h1, s0, s1, v0, v1)
        return self._box(h0, HUE_MAX, s0, s1, v0, v1) + self._box(0, h1, s0, s1, v0, v1)


def _hue_width(h0: int, h1: int) -> int:
    return (h1 - h0) % 180 + 1


def _tighten(rng: HsvRange, everything: _BoxCounter, ignored: _BoxCounter, truth: _BoxCounter,
             n_pixels: int) -> HsvRange:
    """Shrink ``rng`` until it accepts few pixels outside the samples.

    Coordinate search: each step moves the one bound, by whatever amount, that most
    improves (false pixels removed − 3 × sample pixels lost), keeping at least half of
    the sample pixels; it stops when the false pixels are at most 15 % of the sample
    pixels (plus 2·10⁻⁵ of the frame) or nothing improves. Moving a bound any distance
    (not one bin) crosses plateaus: raising V past a dark carpet only pays at the end.
    """
    box = (rng.h_min, rng.h_max, rng.s_min // _S_BIN, rng.s_max // _S_BIN,
           rng.v_min // _V_BIN, rng.v_max // _V_BIN)

    def false_true(b: tuple[int, int, int, int, int, int]) -> tuple[float, float]:
        t = truth.count(b)
        return max(0.0, everything.count(b) - ignored.count(b) - t), t

    fp, tp = false_true(box)
    tp0 = tp
    limit = 0.15 * tp0 + 2e-5 * n_pixels
    max_s_bin, max_v_bin = 200 // _S_BIN, 220 // _V_BIN
    while fp > limit:
        h0, h1, s0, s1, v0, v1 = box
        width = _hue_width(h0, h1)
        moves = [((h0 + d) % 180, h1, s0, s1, v0, v1) for d in range(1, width - 5)]
        moves += [(h0, (h1 - d) % 180, s0, s1, v0, v1) for d in range(1, width - 5)]
        moves += [(h0, h1, b, s1, v0, v1) for b in range(s0 + 1, min(s1 - 4, max_s_bin) + 1)]
        moves += [(h0, h1, s0, s1, b, v1) for b in range(v0 + 1, min(v1 - 4, max_v_bin) + 1)]
        moves += [(h0, h1, s0, b, v0, v1) for b in range(s0 + 4, s1)]
        moves += [(h0, h1, s0, s1, v0, b) for b in range(v0 + 4, v1)]
        best, best_gain = None, 0.0
        for m in moves:
            f, t = false_true(m)
            if t < 0.5 * tp0:
                continue
            gain = (fp - f) - 3.0 * (tp - t)
            if gain > best_gain:
                best, best_gain = m, gain
        if best is None:
            break
        box = best
        fp, tp = false_true(box)
    h0, h1, s0, s1, v0, v1 = box
    return HsvRange(h0, h1, s0 * _S_BIN, s1 * _S_BIN + _S_BIN - 1, v0 * _V_BIN,
                    v1 * _V_BIN + _V_BIN - 1)


_MAX_FALSE_DOTS = 2
"""Dot-sized components a class may still accept outside its samples after tightening."""


def _suppress_false_dots(planes: tuple[np.ndarray, np.ndarray, np.ndarray], rng: HsvRange,
                         truth_mask: np.ndarray, min_area: float) -> HsvRange:
    """Raise the V (else S) floor until the box no longer accepts dot-sized specks
    outside the samples.

    The tightening tolerates scattered pixels (they vanish under an opening), but
    on a noisy carpet whose hue touches a marker's, such pixels clump into
    components the size of a far dot and would become false corners. Each step
    raises one floor by 8 while at least half of the sample pixels stay in.
    """
    outside = cv2.bitwise_not(truth_mask)
    truth_total = max(1, cv2.countNonZero(cv2.bitwise_and(_mask(planes, rng), truth_mask)))

    def false_dots(r: HsvRange) -> int:
        mask = cv2.bitwise_and(_mask(planes, r), outside)
        # Components lie inside the box of the mask's pixels: label only that box.
        x, y, w, h = cv2.boundingRect(mask)
        if w * h < min_area:
            return 0
        _, _, stats, _ = cv2.connectedComponentsWithStats(mask[y:y + h, x:x + w],
                                                          connectivity=8)
        return int(np.count_nonzero(stats[1:, cv2.CC_STAT_AREA] >= min_area))

    def kept(r: HsvRange) -> int:
        return cv2.countNonZero(cv2.bitwise_and(_mask(planes, r), truth_mask))

    count = false_dots(rng)
    while count > _MAX_FALSE_DOTS:
        options = []
        if rng.v_min + 8 <= min(rng.v_max, 240):
            options.append(HsvRange(rng.h_min, rng.h_max, rng.s_min, rng.s_max,
                                    rng.v_min + 8, rng.v_max))
        if rng.s_min + 8 <= min(rng.s_max, 240):
            options.append(HsvRange(rng.h_min, rng.h_max, rng.s_min + 8, rng.s_max,
                                    rng.v_min, rng.v_max))
        options = [o for o in options if kept(o) >= 0.5 * truth_total]
        if not options:
            break
        scored = sorted(((false_dots(o), -kept(o), k, o) for k, o in enumerate(options)))
        new_count, _, _, rng = scored[0]
        count = new_count
    return rng


def _harmless_pixels(planes: tuple[np.ndarray, np.ndarray, np.ndarray], rng: HsvRange,
                     radius_px: int, max_dot_area: float | None) -> np.ndarray:
    """Pixels of a class box that do not count against it while it is tightened.

    Always the pixels an opening with a disc of ``radius_px`` removes (lines, edges,
    speckle thinner than a dot: the blob filters discard them anyway). With
    ``max_dot_area`` (a class without samples in the frame) also every dot-sized
    component: unvalidated objects of the class itself, such as a lone ball, must not
    narrow it; only large regions (carpet, floor) should.
    """
    mask = _mask(planes, rng)
    k = 2 * radius_px + 1
    opened = cv2.morphologyEx(mask, cv2.MORPH_OPEN,
                              cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)))
    harmless = cv2.subtract(mask, opened)
    if max_dot_area is not None:
        _, labels, stats, _ = cv2.connectedComponentsWithStats(opened, connectivity=8)
        small = stats[:, cv2.CC_STAT_AREA] <= max_dot_area
        small[0] = False
        harmless = cv2.bitwise_or(harmless, (small[labels] * 255).astype(np.uint8))
    return harmless


def _stands_out(planes: tuple[np.ndarray, np.ndarray, np.ndarray], color: str,
                cands: _Candidates) -> np.ndarray:
    """Which candidates differ from their surroundings: at most 30 % of a ring 2–3 radii
    (at least 2–4 px) around each lies in the colour's wide sector at the lowest value
    floor. A ball on the carpet does; a lit patch of a floor of the ball's hue (a brownish
    wooden floor is a dull orange) does not, it is the same colour as its neighbours."""
    keep = np.ones(len(cands), bool)
    if len(cands) == 0:
        return keep
    sector = _sector_mask(planes, color, _V_LEVELS[0])
    height, width = sector.shape
    for i, (x, y, r) in enumerate(zip(cands.x, cands.y, cands.radius, strict=True)):
        r_in, r_out = max(2.0 * r, r + 2.0), max(3.0 * r, r + 4.0)
        x0, x1 = max(0, math.floor(x - r_out)), min(width, math.ceil(x + r_out) + 1)
        y0, y1 = max(0, math.floor(y - r_out)), min(height, math.ceil(y + r_out) + 1)
        yy, xx = np.mgrid[y0:y1, x0:x1]
        d = np.hypot(xx - x, yy - y)
        ring = (d >= r_in) & (d <= r_out)
        if ring.any():
            keep[i] = np.count_nonzero(sector[y0:y1, x0:x1][ring]) <= 0.3 * np.count_nonzero(ring)
    return keep


_RELAX_HUE = 15
_RELAX_FLOOR = 0.6
"""The relaxed box of :func:`_background_regions`: hue widened by 15 on each side, S and V
floors at 0.6 of the class box's."""


def _background_regions(planes: tuple[np.ndarray, np.ndarray, np.ndarray], rng: HsvRange,
                        radius_px: int, max_dot_area: float) -> np.ndarray:
    """Large regions (carpet, floor) whose colour is near the class box ``rng``.

    The pixels of a relaxed box (:data:`_RELAX_HUE`, :data:`_RELAX_FLOOR`) that survive an
    opening with a disc of ``radius_px`` and form components larger than any dot
    (``max_dot_area``), grown back by the disc. Where noise lifts single pixels of such a
    region into the class box, they lie inside it; the dots, lines and edges do not.
    """
    width = _hue_width(rng.h_min, rng.h_max)
    if width + 2 * _RELAX_HUE >= 180:
        h_min, h_max = 0, HUE_MAX
    else:
        h_min, h_max = (rng.h_min - _RELAX_HUE) % 180, (rng.h_max + _RELAX_HUE) % 180
    relaxed = HsvRange(h_min, h_max, int(_RELAX_FLOOR * rng.s_min), 255,
                       int(_RELAX_FLOOR * rng.v_min), 255)
    k = 2 * radius_px + 1
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
    opened = cv2.morphologyEx(_mask(planes, relaxed), cv2.MORPH_OPEN, disc)
    _, labels, stats, _ = cv2.connectedComponentsWithStats(opened, connectivity=8)
    large = stats[:, cv2.CC_STAT_AREA] > max_dot_area
    large[0] = False
    return cv2.dilate((large[labels] * 255).astype(np.uint8), disc)


_MIN_HUE_WIDTH, _MIN_SV_WIDTH = 6, 32
_MAX_S_FLOOR, _MAX_V_FLOOR = 200, 220
"""Limits of :func:`_clear_background` (as in :func:`_tighten`): the narrowest hue interval,
S and V ranges it leaves and the highest floors it sets."""
_KEEP_DOT_CORE, _KEEP_TRUTH = 0.75, 0.5
"""Sample pixels :func:`_clear_background` must keep: of each dot's core (the disc of half
its radius), of all the dots with their blurred rims."""
_CORE_WEIGHT = 10.0
"""What losing a core pixel costs :func:`_clear_background`, in rim pixels: a rim pixel,
half dot, half black top, may look like the carpet; a core pixel is the dot (an
over-exposed centre has a lower S than the rest of the dot, so an S floor would cut it)."""


def _disc_labels(shape: tuple[int, int], cands: _Candidates, scale: float,
                 extra_px: float = 0.0) -> np.ndarray:
    """int32 image: i + 1 on the disc of candidate i (as :func:`_disc_mask`), 0 elsewhere."""
    labels = np.zeros(shape, np.int32)
    for i, (x, y, r) in enumerate(zip(cands.x, cands.y, cands.radius, strict=True)):
        cv2.circle(labels, (round(x * 16), round(y * 16)),
                   max(1, round((scale * r + extra_px) * 16)), i + 1, -1,
                   lineType=cv2.LINE_8, shift=4)
    return labels


def _clear_background(hsv: np.ndarray, rng: HsvRange, region: np.ndarray,
                      truth_mask: np.ndarray, core_labels: np.ndarray | None) -> HsvRange:
    """Move the box's bounds until it accepts no pixel of a large background region.

    Exact, on the pixels themselves (the tightening's histogram has 8-wide S and V bins and
    tolerates a few false pixels). Each step moves one bound just past one or more of the
    remaining background pixels: the move that loses the fewest sample pixels (a core
    pixel counts :data:`_CORE_WEIGHT`) per background pixel removed (free moves first, the
    one removing the most). A move is allowed only while every sample dot keeps
    :data:`_KEEP_DOT_CORE` of its core pixels (``core_labels``: dot index + 1 per pixel)
    and the class :data:`_KEEP_TRUTH` of its sample pixels, and the box stays within the
    limits; the search ends when no background pixel is left or no move is allowed.
    """
    width = _hue_width(rng.h_min, rng.h_max)
    shift = (90 - (rng.h_min + width // 2)) % 180  # the interval's centre to 90: no wrap
    inside = _mask(cv2.split(hsv), rng)
    sel = (inside > 0) & (region > 0) & (truth_mask == 0)
    if not sel.any():
        return rng

    def pixels(mask: np.ndarray) -> np.ndarray:
        px = hsv[mask].astype(np.int32)
        px[:, 0] = (px[:, 0] + shift) % 180
        return px

    bg = pixels(sel)
    truth = pixels((inside > 0) & (truth_mask > 0))
    if core_labels is None:
        core, dot = truth[:0], np.zeros(0, np.int64)
    else:
        in_core = (inside > 0) & (core_labels > 0)
        core, dot = pixels(in_core), core_labels[in_core].astype(np.int64) - 1
    n_dots = int(dot.max()) + 1 if len(dot) else 0
    need_dot = _KEEP_DOT_CORE * np.bincount(dot, minlength=n_dots)
    need_truth = _KEEP_TRUTH * len(truth)
    lo = np.array([(rng.h_min + shift) % 180, rng.s_min, rng.v_min])
    hi = np.array([lo[0] + width - 1, rng.s_max, rng.v_max])
    min_width = (_MIN_HUE_WIDTH, _MIN_SV_WIDTH, _MIN_SV_WIDTH)
    max_floor = (HUE_MAX, _MAX_S_FLOOR, _MAX_V_FLOOR)
    while len(bg):
        best = None
        kept_dot = np.bincount(dot, minlength=n_dots)
        for ch in range(3):
            values = np.unique(bg[:, ch])
            sorted_bg, sorted_t, sorted_c = (np.sort(a[:, ch]) for a in (bg, truth, core))
            per_dot = [np.sort(core[dot == d, ch]) for d in range(n_dots)]
            for upper in (False, True):
                # Moving the bound just past a value removes every background pixel beyond it.
                if upper:
                    bounds = values - 1
                    bounds = bounds[bounds - lo[ch] + 1 >= min_width[ch]]
                else:
                    bounds = values + 1
                    bounds = bounds[(hi[ch] - bounds + 1 >= min_width[ch])
                                    & (bounds <= max_floor[ch])]
                if len(bounds) == 0:
                    continue

                def lost(arr: np.ndarray, b: np.ndarray = bounds, up: bool = upper) -> np.ndarray:
                    if up:
                        return len(arr) - np.searchsorted(arr, b, side="right")
                    return np.searchsorted(arr, b, side="left")

                removed, lost_t = lost(sorted_bg), lost(sorted_t)
                ok = (removed > 0) & (len(truth) - lost_t >= need_truth)
                for d in range(n_dots):
                    ok &= kept_dot[d] - lost(per_dot[d]) >= need_dot[d]
                if not ok.any():
                    continue
                idx = np.flatnonzero(ok)
                cost = (lost_t[idx] + _CORE_WEIGHT * lost(sorted_c)[idx]) / removed[idx]
                k = np.lexsort((-removed[idx], cost))[0]
                key = (float(cost[k]), -int(removed[idx[k]]))
                if best is None or key < best[0]:
                    best = (key, ch, upper, int(bounds[idx[k]]))
        if best is None:
            break
        _, ch, upper, b = best
        if upper:
            hi[ch] = b
            keep_bg, keep_t, keep_c = bg[:, ch] <= b, truth[:, ch] <= b, core[:, ch] <= b
        else:
            lo[ch] = b
            keep_bg, keep_t, keep_c = bg[:, ch] >= b, truth[:, ch] >= b, core[:, ch] >= b
        bg, truth, core, dot = bg[keep_bg], truth[keep_t], core[keep_c], dot[keep_c]
    return HsvRange(int((lo[0] - shift) % 180), int((hi[0] - shift) % 180), int(lo[1]),
                    int(hi[1]), int(lo[2]), int(hi[2]))


def _split_overlaps(ranges: dict[str, HsvRange], sampled: set[str]) -> dict[str, HsvRange]:
    """Make the hue intervals of classes disjoint (a sampled class keeps its interval)."""
    out = dict(ranges)
    names = list(out)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            ra, rb = out[a], out[b]
            ha = {(ra.h_min + k) % 180 for k in range(_hue_width(ra.h_min, ra.h_max))}
            hb = {(rb.h_min + k) % 180 for k in range(_hue_width(rb.h_min, rb.h_max))}
            common = ha & hb
            if not common or ra.v_max < rb.v_min or rb.v_max < ra.v_min or (
                    ra.s_max < rb.s_min or rb.s_max < ra.s_min):
                continue
            for loser, keeper in ((a, b), (b, a)):
                if loser in sampled and keeper not in sampled:
                    continue
                rl = out[loser]
                hl = [(rl.h_min + k) % 180 for k in range(_hue_width(rl.h_min, rl.h_max))]
                rest = [h for h in hl if h not in common]
                if not rest:
                    continue
                # keep the longest run of the loser's interval outside the other class
                runs, run = [], [rest[0]]
                for h in rest[1:]:
                    if h == (run[-1] + 1) % 180:
                        run.append(h)
                    else:
                        runs.append(run)
                        run = [h]
                runs.append(run)
                longest = max(runs, key=len)
                out[loser] = replace(rl, h_min=longest[0], h_max=longest[-1])
                break
    return out


def auto_calibrate(frame_bgr: np.ndarray, base: ColorProfile = DEFAULT_PROFILE) -> ColorProfile:
    """A colour profile fitted to one frame (method in the module docstring).

    ``base`` supplies the boxes of classes that have no samples in the frame
    (they are still tightened against the frame's background).

    Carpet specks (fixed; audit over set-up frames of the simulated camera, seeds
    0–39, both teams and a ball as in :func:`experiments.rig.lab_color_profile`).
    Before, the classified frame held carpet pixels in the green class on 29 of 40
    seeds (up to 480 px); with the floor outside the walls, 37 seeds had pixels far
    from every marker in some class (yellow up to 207 px; orange 1 262–20 214 px on
    4 seeds, with 52–609 false balls). Causes:

    * The S and V floors start at half the dots' median (step 3), which for
      marker green is the carpet's own brightness (the carpet is about 45 % of
      the marker's V, with the same hue within a few units). The tightening
      (step 4) then ignores every false pixel that an opening removes, because
      the blob filters drop lines and edges; but the carpet's noise tail is
      exactly such scattered pixels, so it never counted, and
      :func:`_suppress_false_dots` only counts clumps of ≥ 5 px. Single pixels
      and pairs of the carpet stayed in the class (on 10 seeds they made extra
      blobs). The floor's hue tail reached yellow the same way.
    * A lit patch of the wooden floor outside the walls (a dull orange: hue ≈ 15,
      S ≈ 120–150) is dot-like at a high value floor, so it became an orange
      "ball" sample; the orange box was then fitted to the floor itself.

    Fix: a ball sample must stand out from its surroundings (:func:`_stands_out`),
    and after the tightening :func:`_clear_background` removes, exactly (on the
    pixels, not the 8-wide histogram bins) and greedily (fewest sample pixels lost
    per background pixel removed), every pixel that belongs to a large region of
    a colour near the class (:func:`_background_regions`: a relaxed box, ±15 hue,
    floors × 0.6, opened, components larger than any dot), as long as every sample
    dot keeps 75 % of its core pixels and the class half of its sample pixels (a
    core pixel costs as much as ten rim pixels, so over-exposed dot centres, whose S
    is lower, are not cut by an S floor). After it, no carpet or floor pixel is in
    any class on the 40 seeds, every dot centre is still in its class, and the
    pipeline finds the 8 robots, the ball and no other blob
    (``tests/vision/test_color_autocal.py``); on the lab photos no carpet pixel
    either, the same six robots and corner dots, only blobs off the robots fewer.
    What it costs: marker green loses some dim rim pixels (a rim, half dot and half
    black top, looks like the carpet). Blob centroids come from colour unmixing,
    not from the mask, so poses hardly move: on ``smallsize reproduce --quick`` only
    green's S and V floors change (80, 120 → 135, 138); results measured through the
    camera move by ≤ 0.06° and ≤ 0.23 mm, the truth of the camera-calibrated modes
    (``*_cc``, ``*_kc``) by ≤ 0.035° and ≤ 0.23 mm, and the vision-vs-truth RMS goes
    0.142 → 0.140 mm, 0.080 → 0.076°.
    """
    check_bgr(frame_bgr)
    hsv = cv2.cvtColor(frame_bgr, cv2.COLOR_BGR2HSV)
    planes = cv2.split(hsv)
    n_pixels = hsv.shape[0] * hsv.shape[1]
    min_area, max_area = 5.0, max(60.0, n_pixels / 600.0)
    cands = {c: _find_candidates(planes, c, min_area, max_area) for c in COLOR_NAMES}

    # Pattern evidence: team-colour centres with ≥ 2 pink/green dots on the corner ring.
    corners = _Candidates(np.concatenate([cands["pink"].x, cands["green"].x]),
                          np.concatenate([cands["pink"].y, cands["green"].y]),
                          np.concatenate([cands["pink"].area, cands["green"].area]))
    n_pink = len(cands["pink"])
    samples: dict[str, _Candidates] = {}
    corner_used = np.zeros(len(corners), bool)
    centres = []
    for team in TEAMS:
        is_centre, is_corner = _pattern_evidence(cands[team], corners)
        samples[team] = cands[team].take(is_centre)
        centres.append(samples[team])
        corner_used |= is_corner
    samples["pink"] = cands["pink"].take(corner_used[:n_pink])
    samples["green"] = cands["green"].take(corner_used[n_pink:])
    robots = _Candidates(np.concatenate([c.x for c in centres]),
                         np.concatenate([c.y for c in centres]),
                         np.concatenate([c.area for c in centres]))
    orange = cands["orange"]
    if len(orange):
        # A ball is a saturated dot about as large as a centre dot (Ø 43 vs 50 mm), off robots.
        core_s = hsv[orange.y.round().astype(int), orange.x.round().astype(int), 1]
        keep = core_s >= 120
        if len(robots):
            d = np.hypot(orange.x[:, None] - robots.x[None, :],
                         orange.y[:, None] - robots.y[None, :])
            keep &= (d > 4.0 * robots.radius[None, :]).all(axis=1)  # 100 mm: off the robot
            expected = _BALL_AREA_RATIO * float(np.median(robots.area))
            keep &= (orange.area >= 0.3 * expected) & (orange.area <= 3.0 * expected)
        else:
            keep &= orange.area >= 20
        orange = orange.take(keep)
        orange = orange.take(_stands_out(planes, "orange", orange))
    samples["orange"] = orange

    radii = np.concatenate([samples[c].radius for c in COLOR_NAMES])
    open_px = max(1, round(0.5 * float(np.median(radii)))) if len(radii) else 1
    shape = hsv.shape[:2]
    everything = _BoxCounter(hsv, None)
    ranges: dict[str, HsvRange] = {}
    sampled: set[str] = set()
    for color in COLOR_NAMES:
        s = samples[color]
        rng = None
        if len(s):
            rng = _box_from_samples(hsv, _disc_mask(shape, s, 0.5, 0.5), color)
        if rng is None:
            rng = base.range_of(color)
            truth_mask = np.zeros(shape, np.uint8)
        else:
            sampled.add(color)
            truth_mask = _disc_mask(shape, s, 1.3, 1.5)
        truth = _BoxCounter(hsv, truth_mask)
        harmless = _harmless_pixels(planes, rng, open_px,
                                    None if color in sampled else max_area)
        ignored = _BoxCounter(hsv, cv2.bitwise_and(harmless, cv2.bitwise_not(truth_mask)))
        rng = _tighten(rng, everything, ignored, truth, n_pixels)
        rng = _suppress_false_dots(planes, rng, truth_mask, min_area)
        region = _background_regions(planes, rng, open_px, max_area)
        core = _disc_labels(shape, s, 0.5, 0.5) if color in sampled else None
        ranges[color] = _clear_background(hsv, rng, region, truth_mask, core)
    ranges = _split_overlaps(ranges, sampled)
    return ColorProfile(**ranges)
