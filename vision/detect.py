"""Robots and balls from blobs: matching the SSL standard pattern (DESIGN.md §5).

Robots (:func:`detect_robots`):

1. Every blue or yellow blob of a plausible size is a candidate centre. Work in
   plane coordinates: the marker plane in metres when calibrated, otherwise the
   image with y flipped (so angles turn counter-clockwise as in the world) and
   scaled by the centre dot, whose radius stands for 25 mm.
2. Pink and green blobs of a corner dot's size within 65 mm ± 30 % of a centre
   are its candidate corners; each corner goes to the centre whose distance
   fits best.
3. Slots: around the centre the four corners lie in the counter-clockwise
   order front-left (+57.4°), back-left (+147.4°), back-right (−147.4°),
   front-right (−57.4°) of the heading, so the candidates sorted by angle map
   onto the slots by a cyclic assignment. Every assignment of the 2–4 dots
   found (and every 4-subset when more are found) is scored by the circular
   spread of ``angle − slot angle``; the best one wins.
4. Fit: a weighted least-squares rigid 2-D transform (a similarity transform
   without a calibration, whose scale is unknown) maps the model points — the
   centre and the assigned corners of ``vision.pattern.CORNER_OFFSETS_M`` — onto
   the measured ones (closed-form 2-D Procrustes: θ = atan2(Σ w m×p, Σ w m·p) on
   centred points). Its rotation is the heading and the image of the model
   origin the position: every dot found contributes. A corner whose residual
   exceeds 25 mm is dropped and the fit repeated.
5. Identity: the ID table needs all four corner colours and a fit RMS below
   ``id_max_rms_m``; otherwise ``robot_id`` is None but team and position are
   still reported. The heading is None when the fit RMS exceeds
   ``heading_max_rms_m`` or when only two corners of a diagonal or of one side
   are found (such a pair fits two slot assignments equally). Fewer than two
   corners: nothing is reported (a lone blue or yellow blob is not a robot).
   Confidence = (corners / 4) × exp(−(rms / 10 mm)²).

Balls (:func:`detect_balls`): orange blobs of a ball's size (43 mm when
calibrated), not on a detected robot, the largest first; x_m, y_m on the plane
through the ball's centre (z = 21.5 mm).

Off the field (:func:`reject_off_field`): robots and balls outside the field are
left out and counted. With a calibration the field is a :class:`vision.field.Field`
(the one the calibration file names, else the one the caller gives, else
:data:`DEFAULT_FIELD`): a detection is on it when ``|x| ≤ L/2 + b + m`` and
``|y| ≤ W/2 + b + m`` (the walls' inner faces, playing area plus boundary,
with the slack ``m =`` :data:`OFF_FIELD_MARGIN_M`). Without one it is the
carpet seen in the image (:func:`find_carpet`): the convex hull of the largest
connected carpet-green region, when that covers at least
:data:`CARPET_MIN_SHARE` of the image; a detection is on it when its pixel
centre lies inside the hull or within :data:`CARPET_MARGIN` of the image's
larger side of it. Without a carpet nothing is rejected.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from vision.blobs import BlobSet
from vision.calibration import CameraCalibration
from vision.colors import COLOR_NAMES
from vision.field import BALL_RADIUS_M, Field
from vision.pattern import (
    CENTER_DOT_RADIUS_M,
    COLORS_TO_ID,
    CORNER_COLORS,
    CORNER_DISTANCE_M,
    CORNER_DOT_RADIUS_M,
    CORNER_OFFSETS_M,
)
from vision.types import BallDetection, RobotDetection

_AMBIGUOUS_SPREAD = 0.005
"""Two slot assignments whose angular spreads (1 − |mean unit vector|) differ by less
than this (≈ 6° RMS) cannot be told apart."""
_CCW_SLOTS = (0, 2, 3, 1)
"""Corner indices (vision.pattern order FL, FR, BL, BR) in counter-clockwise order."""
_SLOT_ANGLES = np.array([math.atan2(left, fwd) for fwd, left in CORNER_OFFSETS_M])
_MODEL = np.array(CORNER_OFFSETS_M)
_PINK, _GREEN = COLOR_NAMES.index("pink"), COLOR_NAMES.index("green")
_BLUE, _YELLOW = COLOR_NAMES.index("blue"), COLOR_NAMES.index("yellow")
_ORANGE = COLOR_NAMES.index("orange")


@dataclass(frozen=True, slots=True)
class PatternConfig:
    """Tolerances of the pattern match.

    Attributes:
        ring_tolerance: accepted corner distance, fraction of 65 mm either side.
        size_low, size_high: accepted dot area, fraction of the expected one
            (metric with a calibration; corner / centre area ratio without).
        max_residual_m: a corner farther than this from the fitted model is
            dropped, m (pattern units without a calibration).
        id_max_rms_m: largest fit RMS at which the ID is decoded, m.
        heading_max_rms_m: largest fit RMS at which the heading is reported, m (a
            worse fit means misplaced or merged dots, and its heading is a guess).
        center_weight: weight of the centre dot in the fit (corners weigh 1).
        confidence_scale_m: RMS at which confidence falls by e, m.
    """

    ring_tolerance: float = 0.3
    size_low: float = 0.3
    size_high: float = 2.5
    max_residual_m: float = 0.025
    id_max_rms_m: float = 0.010
    heading_max_rms_m: float = 0.010
    center_weight: float = 1.5
    confidence_scale_m: float = 0.010


DEFAULT_PATTERN = PatternConfig()
"""The default tolerances."""


def _hypotheses(k: int) -> np.ndarray:
    """Cyclic slot assignments for k dots sorted counter-clockwise: (H, k) corner indices."""
    rows = []
    for positions in itertools.combinations(range(4), k):
        for r in range(k):
            rows.append([_CCW_SLOTS[positions[(j + r) % k]] for j in range(k)])
    return np.array(rows, dtype=np.int64)


_HYPOTHESES = {k: _hypotheses(k) for k in range(1, 5)}


@dataclass(frozen=True, slots=True)
class _Fit:
    """One robot's fitted pattern."""

    slots: np.ndarray  # corner index (vision.pattern order) of each dot used
    dots: np.ndarray  # candidate index of each dot used
    theta: float
    center: np.ndarray  # (2,) image of the model origin, relative to the centre blob
    residual: np.ndarray  # per corner, pattern units (m)
    rms: float
    ambiguous: bool  # another slot assignment fits as well (two opposite or side dots)


def _fit_batch(rel: np.ndarray, cfg: PatternConfig, with_scale: bool) -> tuple[
        np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Assign and fit R robots with k corners each at once.

    ``rel`` (R, k, 2): corner positions relative to the centre blob, pattern units,
    sorted counter-clockwise. Returns slots (R, k), θ (R,), centre (R, 2),
    corner residuals (R, k), the weighted RMS over all dots (R,) and whether the
    assignment is ambiguous (R,): two dots of a diagonal, or of one side, fit two
    assignments equally (the pattern maps such a pair onto the other one).
    """
    n, k = rel.shape[:2]
    # Slots: the cyclic assignment with the tightest spread of angle − slot angle.
    hyp = _HYPOTHESES[k]  # (H, k)
    angles = np.arctan2(rel[..., 1], rel[..., 0])  # (R, k)
    heading = angles[:, None, :] - _SLOT_ANGLES[hyp][None, :, :]  # (R, H, k)
    resultant = np.cos(heading).sum(axis=2) ** 2 + np.sin(heading).sum(axis=2) ** 2
    slots = hyp[np.argmax(resultant, axis=1)]  # (R, k)
    spread = 1.0 - np.sqrt(resultant) / k  # 0 for a perfect fit
    ranked = np.sort(spread, axis=1)
    ambiguous = ranked[:, 1] - ranked[:, 0] < _AMBIGUOUS_SPREAD
    # Weighted 2-D Procrustes of model (centre + slots) onto the measured dots:
    # θ = atan2(Σ w m×p, Σ w m·p) on centred points, s = |(Σ m·p, Σ m×p)| / Σ w |m|²,
    # t = p̄ − s R(θ) m̄.
    points = np.concatenate([np.zeros((n, 1, 2)), rel], axis=1)  # (R, k+1, 2)
    model = np.concatenate([np.zeros((n, 1, 2)), _MODEL[slots]], axis=1)
    w = np.concatenate([[cfg.center_weight], np.ones(k)])
    wsum = w.sum()
    pm = np.einsum("j,rjc->rc", w, points) / wsum
    mm = np.einsum("j,rjc->rc", w, model) / wsum
    pc, mc = points - pm[:, None, :], model - mm[:, None, :]
    cross = np.einsum("j,rj->r", w, mc[..., 0] * pc[..., 1] - mc[..., 1] * pc[..., 0])
    dot = np.einsum("j,rj->r", w, mc[..., 0] * pc[..., 0] + mc[..., 1] * pc[..., 1])
    theta = np.arctan2(cross, dot)
    if with_scale:
        scale = np.hypot(cross, dot) / np.maximum(np.einsum("j,rjc->r", w, mc * mc), 1e-12)
    else:
        scale = np.ones(n)
    c, s = np.cos(theta), np.sin(theta)
    rot_m = np.stack([c[:, None] * model[..., 0] - s[:, None] * model[..., 1],
                      s[:, None] * model[..., 0] + c[:, None] * model[..., 1]], axis=2)
    rot_mm = np.stack([c * mm[:, 0] - s * mm[:, 1], s * mm[:, 0] + c * mm[:, 1]], axis=1)
    t = pm - scale[:, None] * rot_mm
    predicted = scale[:, None, None] * rot_m + t[:, None, :]
    err = np.hypot(*np.moveaxis(points - predicted, 2, 0)) / scale[:, None]  # (R, k+1)
    rms = np.sqrt(np.einsum("j,rj->r", w, err * err) / wsum)
    return slots, theta, t, err[:, 1:], rms, ambiguous


def _fit_all(groups: list[tuple[int, np.ndarray, np.ndarray]], cfg: PatternConfig,
             with_scale: bool) -> dict[int, _Fit]:
    """Fit every robot (id, rel (k, 2), candidate ids (k,)); batches of equal k, the worst
    corner dropped and the robot refitted while a residual exceeds ``max_residual_m``."""
    pending: dict[int, list[tuple[int, np.ndarray, np.ndarray]]] = {}
    for rid, rel, cand in groups:
        if len(cand) > 4:  # try every 4-subset, keep the tightest (rare: stray blobs)
            best = None
            for subset in itertools.combinations(range(len(cand)), 4):
                idx = np.array(subset)
                order = np.argsort(np.arctan2(rel[idx, 1], rel[idx, 0]))
                r_s, c_s = rel[idx][order], cand[idx][order]
                rms = float(_fit_batch(r_s[None], cfg, with_scale)[4][0])
                if best is None or rms < best[0]:
                    best = (rms, r_s, c_s)
            assert best is not None
            rel, cand = best[1], best[2]
        pending.setdefault(len(cand), []).append((rid, rel, cand))
    fits: dict[int, _Fit] = {}
    for k in (4, 3, 2):
        batch = pending.get(k, [])
        if not batch:
            continue
        rel = np.stack([b[1] for b in batch])
        order = np.argsort(np.arctan2(rel[..., 1], rel[..., 0]), axis=1)
        rel = np.take_along_axis(rel, order[:, :, None], axis=1)
        cand = np.take_along_axis(np.stack([b[2] for b in batch]), order, axis=1)
        slots, theta, centre, resid, rms, ambiguous = _fit_batch(rel, cfg, with_scale)
        worst = np.argmax(resid, axis=1)
        for i, (rid, _, _) in enumerate(batch):
            if resid[i, worst[i]] <= cfg.max_residual_m:
                fits[rid] = _Fit(slots[i], cand[i], float(theta[i]), centre[i], resid[i],
                                 float(rms[i]), bool(ambiguous[i]))
            elif k > 2:
                keep = np.arange(k) != worst[i]
                pending.setdefault(k - 1, []).append((rid, rel[i][keep], cand[i][keep]))
    return fits


def detect_robots(blobs: BlobSet, calibration: CameraCalibration | None = None,
                  robot_height_m: float = 0.14,
                  config: PatternConfig = DEFAULT_PATTERN) -> tuple[RobotDetection, ...]:
    """Robot patterns among ``blobs`` (method in the module docstring).

    With a calibration, ``blobs`` must carry x_m, y_m on the marker plane
    (:func:`vision.blobs.to_plane` at ``robot_height_m``) and the result has
    x_m, y_m, theta_rad; pixel_x, pixel_y are then the fitted centre projected
    into the (distorted) image. Without one, pixel_x, pixel_y are the centre
    dot's centroid.
    """
    metric = calibration is not None
    if metric and (blobs.x_m is None or blobs.y_m is None or blobs.m_per_px is None):
        raise ValueError("detect_robots: calibrated detection needs blobs on the marker "
                         "plane (vision.blobs.to_plane)")
    is_team = (blobs.color == _BLUE) | (blobs.color == _YELLOW)
    is_corner = (blobs.color == _PINK) | (blobs.color == _GREEN)
    if not is_team.any() or not is_corner.any():
        return ()
    if metric:
        assert blobs.x_m is not None and blobs.y_m is not None and blobs.m_per_px is not None
        pos = np.column_stack([blobs.x_m, blobs.y_m])
        area_m2 = blobs.area * blobs.m_per_px ** 2
        expect = np.where(is_team, math.pi * CENTER_DOT_RADIUS_M ** 2,
                          math.pi * CORNER_DOT_RADIUS_M ** 2)
        sized = (area_m2 >= config.size_low * expect) & (area_m2 <= config.size_high * expect)
        is_team &= sized
        is_corner &= sized
    else:
        pos = np.column_stack([blobs.x, -blobs.y])
    centres = np.flatnonzero(is_team)
    corners = np.flatnonzero(is_corner)
    if len(centres) == 0 or len(corners) == 0:
        return ()
    # Pattern units per plane unit: 1 when metric, else 25 mm per centre-dot radius.
    if metric:
        unit = np.ones(len(centres))
    else:
        unit = CENTER_DOT_RADIUS_M / np.sqrt(blobs.area[centres] / math.pi)
    rel_all = (pos[corners][None, :, :] - pos[centres][:, None, :]) * unit[:, None, None]
    dist = np.hypot(rel_all[..., 0], rel_all[..., 1])
    misfit = np.abs(dist / CORNER_DISTANCE_M - 1.0)
    near = misfit <= config.ring_tolerance
    if not metric:
        ratio = blobs.area[corners][None, :] / blobs.area[centres][:, None]
        expected_ratio = (CORNER_DOT_RADIUS_M / CENTER_DOT_RADIUS_M) ** 2
        near &= (ratio >= config.size_low * expected_ratio) & (
            ratio <= config.size_high * expected_ratio)
    # Each corner belongs to the centre it fits best.
    owner = np.where(near.any(axis=0), np.argmin(np.where(near, misfit, np.inf), axis=0), -1)

    owned = np.flatnonzero(owner >= 0)
    owned = owned[np.argsort(owner[owned], kind="stable")]
    first = np.searchsorted(owner[owned], np.arange(len(centres) + 1))
    groups = []
    for ci in np.flatnonzero(np.diff(first) >= 2).tolist():
        mine = owned[first[ci]:first[ci + 1]]
        groups.append((ci, rel_all[ci, mine], mine))
    fits = _fit_all(groups, config, with_scale=not metric)
    found = sorted(fits.items())
    if not found:
        return ()

    team_of = [COLOR_NAMES[c] for c in blobs.color[centres].tolist()]
    corner_color = [CORNER_COLORS[0] if c == _PINK else CORNER_COLORS[1]
                    for c in blobs.color[corners].tolist()]
    if metric:
        assert calibration is not None
        # Fitted centres (pattern units = metres here) back into the distorted image.
        world = np.array([pos[centres[ci]] + fit.center for ci, fit in found])
        pixels = calibration.project(np.column_stack([world, np.full(len(world),
                                                                     robot_height_m)]))
        world_l, pixels_l = world.tolist(), pixels.tolist()
    else:
        px_l = np.column_stack([blobs.x[centres], blobs.y[centres]]).tolist()
    robots = []
    for k, (ci, fit) in enumerate(found):
        colors: list[str | None] = [None, None, None, None]
        if not fit.ambiguous:
            for slot, dot in zip(fit.slots.tolist(), fit.dots.tolist(), strict=True):
                colors[slot] = corner_color[dot]
        corner_colors = (colors[0], colors[1], colors[2], colors[3])
        robot_id = None
        if None not in colors and fit.rms <= config.id_max_rms_m:
            robot_id = COLORS_TO_ID.get(corner_colors)  # type: ignore[arg-type]
        confidence = len(fit.slots) / 4.0 * math.exp(-(fit.rms / config.confidence_scale_m) ** 2)
        if metric:
            theta = None if fit.ambiguous or fit.rms > config.heading_max_rms_m else (
                (fit.theta + math.pi) % (2.0 * math.pi) - math.pi)
            robots.append(RobotDetection(team_of[ci], robot_id, pixels_l[k][0], pixels_l[k][1],
                                         corner_colors, confidence, world_l[k][0],
                                         world_l[k][1], theta))
        else:
            robots.append(RobotDetection(team_of[ci], robot_id, px_l[ci][0], px_l[ci][1],
                                         corner_colors, confidence))
    return tuple(robots)


def _centre_dot_areas(blobs: BlobSet, robots: tuple[RobotDetection, ...]) -> np.ndarray:
    """Areas of the team-colour blobs that are the centres of uncalibrated robots, px."""
    team = np.flatnonzero((blobs.color == _BLUE) | (blobs.color == _YELLOW))
    if len(team) == 0 or not robots:
        return np.zeros(0)
    centres = np.array([[r.pixel_x, r.pixel_y] for r in robots])
    d = np.hypot(blobs.x[team][:, None] - centres[None, :, 0],
                 blobs.y[team][:, None] - centres[None, :, 1])
    return blobs.area[team][d.min(axis=1) < 0.5]


def detect_balls(blobs: BlobSet, robots: tuple[RobotDetection, ...] = (),
                 calibration: CameraCalibration | None = None, robot_height_m: float = 0.14,
                 config: PatternConfig = DEFAULT_PATTERN) -> tuple[BallDetection, ...]:
    """Orange blobs of a ball's size that are not part of a robot, the largest first.

    With a calibration (``blobs`` on the marker plane, :func:`vision.blobs.to_plane`),
    the size is checked in metres and x_m, y_m are on the plane z = 21.5 mm.
    """
    orange = np.flatnonzero(blobs.color == _ORANGE)
    if len(orange) == 0:
        return ()
    px = np.column_stack([blobs.x[orange], blobs.y[orange]])
    area = blobs.area[orange]
    fill = area / np.maximum(blobs.width[orange] * blobs.height[orange], 1.0)
    keep = np.ones(len(orange), bool)
    quality = np.clip(fill / (math.pi / 4.0), 0.0, 1.0)
    world = None
    if calibration is not None:
        if blobs.m_per_px is None:
            raise ValueError("detect_balls: calibrated detection needs blobs on a plane "
                             "(vision.blobs.to_plane)")
        world = calibration.pixels_to_plane(px, BALL_RADIUS_M)
        # m/px on the ball plane: scale the marker-plane value by the depth ratio.
        center = calibration.camera_center_m
        depth_ratio = (center[2] - BALL_RADIUS_M) / max(center[2] - robot_height_m, 1e-6)
        area_m2 = area * (blobs.m_per_px[orange] * depth_ratio) ** 2
        expected = math.pi * BALL_RADIUS_M ** 2
        ratio = area_m2 / expected
        keep &= (ratio >= config.size_low) & (ratio <= config.size_high)
        quality = quality * np.exp(-np.abs(np.log(np.maximum(ratio, 1e-6))))
        for r in robots:  # a ball is never closer than 90 + 21.5 mm to a robot's centre
            if r.x_m is not None and r.y_m is not None:
                keep &= np.hypot(world[:, 0] - r.x_m, world[:, 1] - r.y_m) > 0.07
    else:
        ball_radius_px = np.sqrt(area / math.pi)
        for r in robots:  # 70 mm ≈ 3.3 ball radii
            keep &= np.hypot(px[:, 0] - r.pixel_x, px[:, 1] - r.pixel_y) > 3.0 * ball_radius_px
        team_area = _centre_dot_areas(blobs, robots)
        if len(team_area):
            # The image's scale: a ball is 0.74 centre-dot areas, but without a calibration
            # the markers need not be standard, so only gross misfits (×2 in size) go.
            ratio = area / (float(np.median(team_area)) * (BALL_RADIUS_M / CENTER_DOT_RADIUS_M)
                            ** 2)
            keep &= (ratio >= 0.25) & (ratio <= 4.0 * config.size_high)
            quality = quality * np.exp(-0.5 * np.abs(np.log(np.maximum(ratio, 1e-6))))
    order = [i for i in np.argsort(-area) if keep[i]]
    balls = []
    for i in order:
        if world is not None:
            balls.append(BallDetection(float(px[i, 0]), float(px[i, 1]), float(area[i]),
                                       float(quality[i]), float(world[i, 0]),
                                       float(world[i, 1])))
        else:
            balls.append(BallDetection(float(px[i, 0]), float(px[i, 1]), float(area[i]),
                                       float(quality[i])))
    return tuple(balls)


# ----------------------------------------------------------------- off the field

DEFAULT_FIELD = Field.division_a()
"""The field of a calibration that names none, when the caller gives none either: the
league's largest, so that nothing on any league field is rejected."""

OFF_FIELD_MARGIN_M = 0.05
"""Slack outside the walls' inner faces before a calibrated detection is off the field, m
(measurement error; a robot's or ball's centre never comes closer than its radius)."""

CARPET_HUE = (35, 90)
"""Hue range of a carpet (OpenCV 8-bit HSV: 70°–180°, green, as the rules ask)."""

CARPET_MIN_SV = (50, 30)
"""Least saturation and value of a carpet pixel (leaves grey, white and black out)."""

CARPET_WORK_WIDTH_PX = 480
"""The carpet is looked for in a copy of the image scaled down to this width, px."""

CARPET_MIN_SHARE = 0.1
"""Least share of the image the carpet must cover to be used."""

CARPET_MARGIN = 0.01
"""Slack outside the carpet's hull, as a share of the image's larger side (19 px at 1920)."""


def find_carpet(frame_bgr: np.ndarray) -> np.ndarray | None:
    """The carpet's outline in the image: the convex hull (N, 2), px, of the largest
    connected carpet-coloured region; None when that covers less than
    :data:`CARPET_MIN_SHARE` of the image.

    Carpet-coloured: hue in :data:`CARPET_HUE`, saturation and value at least
    :data:`CARPET_MIN_SV`, in a copy scaled to :data:`CARPET_WORK_WIDTH_PX` wide and
    closed by 5 px (bridging the painted lines, which split the carpet, but not a wall).
    """
    h, w = frame_bgr.shape[:2]
    scale = min(1.0, CARPET_WORK_WIDTH_PX / w)
    small = frame_bgr if scale == 1.0 else cv2.resize(
        frame_bgr, (max(1, round(w * scale)), max(1, round(h * scale))),
        interpolation=cv2.INTER_AREA)
    hsv = cv2.cvtColor(small, cv2.COLOR_BGR2HSV)
    mask = cv2.inRange(hsv, (CARPET_HUE[0], CARPET_MIN_SV[0], CARPET_MIN_SV[1]),
                       (CARPET_HUE[1], 255, 255))
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE,
                            cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5)))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n < 2:
        return None
    biggest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    if stats[biggest, cv2.CC_STAT_AREA] < CARPET_MIN_SHARE * mask.size:
        return None
    points = cv2.findNonZero((labels == biggest).astype(np.uint8))
    hull = cv2.convexHull(points).reshape(-1, 2).astype(np.float64)
    # Pixel centres of the small image back onto the full one.
    sx, sy = w / small.shape[1], h / small.shape[0]
    return np.column_stack([(hull[:, 0] + 0.5) * sx - 0.5, (hull[:, 1] + 0.5) * sy - 0.5])


def _on_field(x_m: float | None, y_m: float | None, field: Field, margin_m: float) -> bool:
    if x_m is None or y_m is None:
        return True  # nothing to judge by (uncalibrated)
    return (math.isfinite(x_m) and math.isfinite(y_m)
            and abs(x_m) <= field.wall_half_length_m + margin_m
            and abs(y_m) <= field.wall_half_width_m + margin_m)


def _on_carpet(pixel_x: float, pixel_y: float, hull: np.ndarray, margin_px: float) -> bool:
    contour = hull.astype(np.float32).reshape(-1, 1, 2)
    return cv2.pointPolygonTest(contour, (float(pixel_x), float(pixel_y)), True) >= -margin_px


def reject_off_field(robots: tuple[RobotDetection, ...], balls: tuple[BallDetection, ...], *,
                     field: Field | None = None, carpet: np.ndarray | None = None,
                     image_size: tuple[int, int] | None = None,
                     margin_m: float = OFF_FIELD_MARGIN_M) -> tuple[
        tuple[RobotDetection, ...], tuple[BallDetection, ...], int, int]:
    """The robots and balls on the field, and how many of each were not (module docstring).

    ``field`` judges calibrated positions (x_m, y_m) against its walls; else ``carpet``
    (a hull from :func:`find_carpet`; ``image_size`` (width, height) sets its margin)
    judges pixel centres; with neither everything is kept. Order is kept.
    """
    if field is not None:
        def keep_robot(r: RobotDetection) -> bool:
            return _on_field(r.x_m, r.y_m, field, margin_m)

        def keep_ball(b: BallDetection) -> bool:
            return _on_field(b.x_m, b.y_m, field, margin_m)
    elif carpet is not None:
        if image_size is None:
            raise ValueError("reject_off_field: a carpet needs the image size")
        margin_px = CARPET_MARGIN * max(image_size)

        def keep_robot(r: RobotDetection) -> bool:
            return _on_carpet(r.pixel_x, r.pixel_y, carpet, margin_px)

        def keep_ball(b: BallDetection) -> bool:
            return _on_carpet(b.pixel_x, b.pixel_y, carpet, margin_px)
    else:
        return robots, balls, 0, 0
    kept_robots = tuple(r for r in robots if keep_robot(r))
    kept_balls = tuple(b for b in balls if keep_ball(b))
    return (kept_robots, kept_balls, len(robots) - len(kept_robots),
            len(balls) - len(kept_balls))
