"""Blobs: connected regions of each colour mask, size-filtered, with sub-pixel centroids.

Stage: masks (one per colour class) → :class:`BlobSet` (arrays, one row per blob).

1. Regions: the outer contours of the union of the class masks (one
   ``cv2.findContours``, external only, so holes such as an over-exposed ball
   centre do not matter; a region holding two classes is split per class) give
   each blob's bounding box; its centre and half-size are the coarse centre and
   radius.
2. Sub-pixel centroid: inside a disc of radius (coarse radius + 1.5 px) around the
   coarse centre, every pixel gets the weight

       w = clip(a·(c − T), 0, 3),   a·(D − T) = 1,  a·(F − T) = 0,

   where c is the pixel's BGR colour, D the blob's colour (mean of its mask
   pixels), T the robot-top colour (median of a ring around the team-colour
   blobs) and F the field colour (median of a sparse grid over the frame); ``a``
   is the smallest vector meeting both conditions (the least-squares dot fraction
   of c in the plane of D − T and F − T). Pixels far off that plane (a white
   line, the floor, a neighbouring dot) are gated out. ``w`` is linear in colour, so
   an edge pixel that is a mixture of the dot and either background gets exactly
   the fraction of it the dot covers, and the weighted centroid ``Σ w·x / Σ w``
   is the centroid of the dot's area, not of a quantised mask (≈ 0.03 px on
   rendered anti-aliased dots). ``Σ w``, normalised by the weight of the blob's
   fully covered pixels, is the dot's area in pixels.
3. Filters: area (``Σ w``) within :class:`SizeFilter` bounds, bounding-box aspect
   and fill, so lines, carpet and floor regions are dropped.
4. Optionally (:func:`to_plane`) each centroid is back-projected onto a plane
   (the marker plane at robot height) with the calibration, and the local
   metres-per-pixel scale is kept for metric size checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from vision.calibration import CameraCalibration
from vision.colors import COLOR_NAMES, ColorMasks
from vision.types import Blob, Rejection

TEAM_INDICES = (COLOR_NAMES.index("blue"), COLOR_NAMES.index("yellow"))
_WINDOW_MARGIN_PX = 1.5
_MAX_HALF_PX = 40
_WEIGHT_MAX = 3.0
_CHANNELS = np.arange(3).reshape(1, 3, 1)


@dataclass(frozen=True, slots=True)
class SizeFilter:
    """Accepted blobs: area (coverage-weighted, px) and shape.

    Attributes:
        min_area_px, max_area_px: area bounds, px.
        max_aspect: largest bounding-box side ratio.
        min_fill: smallest area / bounding-box area (a disc is π/4 ≈ 0.79).
    """

    min_area_px: float = 4.0
    max_area_px: float = 2000.0
    max_aspect: float = 2.2
    min_fill: float = 0.3

    def __post_init__(self) -> None:
        if not 0 < self.min_area_px <= self.max_area_px:
            raise ValueError(f"SizeFilter: need 0 < min_area_px ≤ max_area_px, got "
                             f"{self.min_area_px}, {self.max_area_px}")

    @classmethod
    def for_dot_diameter(cls, min_diameter_px: float, max_diameter_px: float | None = None,
                         low: float = 0.3, high: float = 2.5) -> SizeFilter:
        """Areas from ``low`` × the smallest to ``high`` × the largest expected dot, px."""
        top = min_diameter_px if max_diameter_px is None else max_diameter_px
        return cls(max(2.0, low * math.pi * min_diameter_px ** 2 / 4.0),
                   high * math.pi * top ** 2 / 4.0)

    @classmethod
    def for_image(cls, width: int, height: int) -> SizeFilter:
        """Without a calibration: 4 px up to 1/1000 of the image."""
        return cls(4.0, max(200.0, width * height / 1000.0))


@dataclass(frozen=True)
class BlobSet:
    """Blobs of one frame as arrays (one row per blob), the stage's fast form.

    Attributes:
        color: index into :data:`vision.colors.COLOR_NAMES`.
        x, y: sub-pixel centroid, px.
        area: coverage-weighted area, px.
        width, height: bounding box of the mask region, px.
        x_m, y_m: centroid on the plane passed to :func:`to_plane`, m (None before).
        m_per_px: local ground size of one pixel on that plane, m (None before).
    """

    color: np.ndarray
    x: np.ndarray
    y: np.ndarray
    area: np.ndarray
    width: np.ndarray
    height: np.ndarray
    x_m: np.ndarray | None = None
    y_m: np.ndarray | None = None
    m_per_px: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.x)

    @classmethod
    def empty(cls) -> BlobSet:
        """No blobs."""
        z = np.zeros(0)
        return cls(np.zeros(0, np.int64), z, z, z, z, z)

    def take(self, keep: np.ndarray) -> BlobSet:
        """The rows selected by a boolean mask or index array."""
        def sel(a: np.ndarray | None) -> np.ndarray | None:
            return None if a is None else a[keep]
        return BlobSet(self.color[keep], self.x[keep], self.y[keep], self.area[keep],
                       self.width[keep], self.height[keep], sel(self.x_m), sel(self.y_m),
                       sel(self.m_per_px))

    def of_colors(self, *colors: str) -> np.ndarray:
        """Boolean mask of the rows of the given colour classes."""
        idx = [COLOR_NAMES.index(c) for c in colors]
        return np.isin(self.color, idx)

    def to_blobs(self) -> tuple[Blob, ...]:
        """The :class:`vision.types.Blob` records."""
        names = [COLOR_NAMES[i] for i in self.color.tolist()]
        if self.x_m is None or self.y_m is None:
            return tuple(Blob(c, x, y, a) for c, x, y, a in
                         zip(names, self.x.tolist(), self.y.tolist(), self.area.tolist(),
                             strict=True))
        return tuple(Blob(c, x, y, a, xm, ym) for c, x, y, a, xm, ym in
                     zip(names, self.x.tolist(), self.y.tolist(), self.area.tolist(),
                         self.x_m.tolist(), self.y_m.tolist(), strict=True))

    @classmethod
    def from_blobs(cls, blobs: tuple[Blob, ...] | list[Blob]) -> BlobSet:
        """Arrays from Blob records (bounding boxes estimated as the area's disc)."""
        if not blobs:
            return cls.empty()
        color = np.array([COLOR_NAMES.index(b.color) for b in blobs], np.int64)
        x = np.array([b.pixel_x for b in blobs], float)
        y = np.array([b.pixel_y for b in blobs], float)
        area = np.array([b.area_px for b in blobs], float)
        d = 2.0 * np.sqrt(area / math.pi)
        if all(b.x_m is not None and b.y_m is not None for b in blobs):
            return cls(color, x, y, area, d, d, np.array([b.x_m for b in blobs], float),
                       np.array([b.y_m for b in blobs], float))
        return cls(color, x, y, area, d, d)


# ------------------------------------------------------------------ regions


def _contour_boxes(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bounding boxes (N, 4: x0, y0, x1, y1 inclusive) of a mask's outer contours, the
    contours' points (M, 2) and the index of each contour's first point (N,)."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return np.zeros((0, 4), np.int64), np.zeros((0, 2), np.int64), np.zeros(0, np.int64)
    lengths = np.fromiter((len(c) for c in contours), np.int64, len(contours))
    pts = np.concatenate(contours).reshape(-1, 2)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    box = np.column_stack([np.minimum.reduceat(pts[:, 0], starts),
                           np.minimum.reduceat(pts[:, 1], starts),
                           np.maximum.reduceat(pts[:, 0], starts),
                           np.maximum.reduceat(pts[:, 1], starts)]).astype(np.int64)
    return box, pts, starts


def _regions(bits: np.ndarray, max_side_px: float) -> tuple[np.ndarray, np.ndarray]:
    """(boxes (N, 4), colour index (N,)) of the regions of every class.

    One contour pass over the union of the masks; a region that holds more than one
    class (two dots of different colours touching) is split by a contour pass per class
    inside its box, and the fringe of mixed colour round a blob (the yellowish edge of
    an orange ball on a green carpet) is dropped (:func:`_split_region`).
    """
    box, pts, starts = _contour_boxes(bits)
    if len(box) == 0:
        return np.zeros((0, 4), np.int64), np.zeros(0, np.int64)
    side = np.maximum(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1]) + 1
    # Class bits seen on each region's boundary and at its box centre (the core of a
    # blob ringed by a fringe of another class).
    seen = np.bitwise_or.reduceat(bits[pts[:, 1], pts[:, 0]], starts)
    seen |= bits[(box[:, 1] + box[:, 3]) // 2, (box[:, 0] + box[:, 2]) // 2]
    single = (seen & (seen - 1)) == 0
    color = np.zeros(len(box), np.int64)
    for ci in range(len(COLOR_NAMES)):
        color[seen == (1 << ci)] = ci
    ok = single & (side <= max_side_px)
    out_box, out_color = [box[ok]], [color[ok]]
    for i in np.flatnonzero(~single & (side <= 2 * max_side_px)):
        x0, y0, x1, y1 = box[i]
        sub_box, sub_color = _split_region(bits[y0:y1 + 1, x0:x1 + 1], int(seen[i]))
        sub_box = sub_box + np.array([x0, y0, x0, y0])
        sub_side = np.maximum(sub_box[:, 2] - sub_box[:, 0], sub_box[:, 3] - sub_box[:, 1]) + 1
        out_box.append(sub_box[sub_side <= max_side_px])
        out_color.append(sub_color[sub_side <= max_side_px])
    return np.concatenate(out_box).astype(np.int64), np.concatenate(out_color)


def _split_region(roi: np.ndarray, classes: int) -> tuple[np.ndarray, np.ndarray]:
    """Boxes (in ``roi``) and classes of the parts of a region holding several classes.

    The main class is the most compact one (pixels / box area: a dot rather than the thin
    ring or crescent of mixed colour along its edge, such as the yellowish fringe of an
    orange ball on a green carpet). Parts of other classes are dropped when centred on
    a main part or when their class has fewer than a third of the main class's pixels;
    two dots of different colours that merely touch keep both.
    """
    parts = {}
    for ci in range(len(COLOR_NAMES)):
        if classes & (1 << ci):
            # numpy, not cv2.bitwise_and: OpenCV reads an array of up to 4 elements (a
            # 4 × 1 region) as a Scalar, which gives a wrong, empty mask.
            mask = np.where(roi & (1 << ci), np.uint8(255), np.uint8(0))
            b = _contour_boxes(mask)[0]
            if len(b) == 0:
                continue
            count = cv2.countNonZero(mask)
            span = (b[:, 2].max() - b[:, 0].min() + 1) * (b[:, 3].max() - b[:, 1].min() + 1)
            parts[ci] = (b, count, count / span)
    if not parts:
        return np.zeros((0, 4), np.int64), np.zeros(0, np.int64)
    main = max(parts, key=lambda c: parts[c][2])
    main_box, main_count, _ = parts[main]
    boxes, colors = [main_box], [np.full(len(main_box), main, np.int64)]
    for ci, (b, count, _) in parts.items():
        if ci == main or count < _FRINGE_FRACTION * main_count:
            continue
        mx, my = 0.5 * (b[:, 0] + b[:, 2]), 0.5 * (b[:, 1] + b[:, 3])
        lo, hi = main_box[None, :, :2] - 1, main_box[None, :, 2:] + 1
        centre = np.column_stack([mx, my])[:, None, :]
        centred = ((centre >= lo) & (centre <= hi)).all(axis=2).any(axis=1)
        boxes.append(b[~centred])
        colors.append(np.full(int((~centred).sum()), ci, np.int64))
    return np.concatenate(boxes), np.concatenate(colors)


def find_blobs(frame_bgr: np.ndarray, masks: ColorMasks, size: SizeFilter,
               rejected: list[Rejection] | None = None) -> BlobSet:
    """Blobs of every colour class with sub-pixel centroids (method in the module docstring).

    When ``rejected`` is a list, the regions that reached the sub-pixel step and failed a
    filter are appended to it (:func:`blob_rejections`); the result does not change.
    """
    max_side = 2.0 * math.sqrt(size.max_area_px / math.pi) * math.sqrt(size.max_aspect) + 2.0
    bits = masks.bits
    box, color = _regions(bits, max_side)
    if len(box) == 0:
        return BlobSet.empty()
    bw = (box[:, 2] - box[:, 0] + 1).astype(np.float64)
    bh = (box[:, 3] - box[:, 1] + 1).astype(np.float64)
    # Pre-filter on the box alone (cheap): too small or too elongated to be a dot.
    pre = (bw * bh >= 0.5 * size.min_area_px) & (
        np.maximum(bw, bh) <= size.max_aspect * 1.5 * np.minimum(bw, bh) + 1.0)
    box, color, bw, bh = box[pre], color[pre], bw[pre], bh[pre]
    if len(box) == 0:
        return BlobSet.empty()
    cx = 0.5 * (box[:, 0] + box[:, 2])
    cy = 0.5 * (box[:, 1] + box[:, 3])
    radius = 0.5 * np.maximum(bw, bh) + _WINDOW_MARGIN_PX
    field, top = _backgrounds(frame_bgr, color, cx, cy, radius - _WINDOW_MARGIN_PX)
    x, y, area = np.empty(len(box)), np.empty(len(box)), np.empty(len(box))
    half = np.minimum(np.ceil(radius).astype(np.int64), _MAX_HALF_PX)
    for lo, hi in _BUCKETS:  # similar sizes share one patch size
        sel = np.flatnonzero((half > lo) & (half <= hi))
        if len(sel):
            x[sel], y[sel], area[sel] = _refine(frame_bgr, bits, color[sel], cx[sel], cy[sel],
                                                radius[sel], int(half[sel].max()), top, field)
    keep = ((area >= size.min_area_px) & (area <= size.max_area_px)
            & (np.maximum(bw, bh) <= size.max_aspect * np.minimum(bw, bh))
            & (area >= size.min_fill * bw * bh))
    if rejected is not None:
        rejected.extend(blob_rejections(color, x, y, area, bw, bh, size, ~keep))
    return BlobSet(color[keep], x[keep], y[keep], area[keep], bw[keep], bh[keep])


def blob_rejections(color: np.ndarray, x: np.ndarray, y: np.ndarray, area: np.ndarray,
                    bw: np.ndarray, bh: np.ndarray, size: SizeFilter,
                    dropped: np.ndarray) -> list[Rejection]:
    """Why each ``dropped`` region failed :func:`find_blobs`'s filters (the first that
    failed, in the order: area below, area above, aspect, fill)."""
    out = []
    for i in np.flatnonzero(dropped).tolist():
        if area[i] < size.min_area_px:
            reason = f"too small ({area[i]:.0f} < {size.min_area_px:.0f} px)"
        elif area[i] > size.max_area_px:
            reason = f"too large ({area[i]:.0f} > {size.max_area_px:.0f} px)"
        elif max(bw[i], bh[i]) > size.max_aspect * min(bw[i], bh[i]):
            reason = "elongated"
        else:
            reason = "not a disc (fill)"
        out.append(Rejection("blob", reason, float(x[i]), float(y[i]),
                             math.sqrt(max(float(area[i]), 1.0) / math.pi),
                             COLOR_NAMES[int(color[i])]))
    return out


_FRINGE_FRACTION = 1.0 / 3.0
_BUCKETS = ((0, 6), (6, 12), (12, 24), (24, _MAX_HALF_PX))


def _cross(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (N, 3) arrays (np.cross is slow for small arrays)."""
    return np.column_stack([p[:, 1] * q[:, 2] - p[:, 2] * q[:, 1],
                            p[:, 2] * q[:, 0] - p[:, 0] * q[:, 2],
                            p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]])


def _unit(p: np.ndarray) -> np.ndarray:
    return p / np.maximum(np.sqrt((p * p).sum(axis=1)), 1e-9)[:, None]


def _unmixing_basis(dot: np.ndarray, top: np.ndarray, field: np.ndarray) -> np.ndarray:
    """Per blob a 3×3 matrix W whose columns give, for c − T, the dot fraction α and the
    residual off the two-background mixing model: ``(c − T)·W = (α, r1, r2)``.

    Model: ``c − T = α u + β v + r`` with u = D − T, v = F − T. The first column is the
    smallest a with a·u = 1, a·v = 0 (so a·(c − T) = α, the least-squares fraction);
    the others are unit normals of the model's span (one for the plane of u and v, two
    when u and v are nearly collinear, sin² < 0.005 ≈ 4°, and only the dot–top line is
    used).
    """
    u = dot - top  # (N, 3)
    v = np.broadcast_to(field - top, u.shape)
    uu = (u * u).sum(axis=1)
    vv = (v * v).sum(axis=1)
    uv = (u * v).sum(axis=1)
    det = uu * vv - uv * uv
    planar = (vv > 25.0) & (det > 0.005 * uu * vv)
    safe_det = np.where(planar, det, 1.0)
    c_u = np.where(planar, vv / safe_det, 1.0 / np.maximum(uu, 1e-6))
    c_v = np.where(planar, -uv / safe_det, 0.0)
    a = c_u[:, None] * u + c_v[:, None] * v
    n_plane = _unit(_cross(u, v))
    # Two unit normals of u: cross with the axis least aligned with it.
    n1 = _unit(_cross(u, np.eye(3)[np.argmin(np.abs(u), axis=1)]))
    n2 = _unit(_cross(u, n1))
    second = np.where(planar[:, None], n_plane, n1)
    third = np.where(planar[:, None], 0.0, n2)
    return np.stack([a, second, third], axis=2)  # (N, 3, 3)


def _backgrounds(frame_bgr: np.ndarray, color: np.ndarray, cx: np.ndarray, cy: np.ndarray,
                 radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(F, T): field colour (median of a sparse grid) and robot-top colour (median of the
    samples on a ring at 1.35 radii round the team-colour blobs that differ from F; F
    when there are none), BGR."""
    height, width = frame_bgr.shape[:2]
    step = max(4, min(height, width) // 20)
    field = np.median(frame_bgr[step // 2::step, step // 2::step].reshape(-1, 3),
                      axis=0).astype(np.float64)
    team = np.isin(color, TEAM_INDICES)
    if not team.any():
        return field, field
    ang = np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)
    r_ring = 1.35 * radius[team]
    rx = np.rint(cx[team, None] + r_ring[:, None] * np.cos(ang)).astype(np.int64)
    ry = np.rint(cy[team, None] + r_ring[:, None] * np.sin(ang)).astype(np.int64)
    ok = (rx >= 0) & (rx < width) & (ry >= 0) & (ry < height)
    samples = frame_bgr[ry[ok], rx[ok]].astype(np.float64)
    # Ring samples that look like the field come from blobs that are not on a robot.
    top_like = samples[np.abs(samples - field).sum(axis=1) > 30.0]
    return field, (np.median(top_like, axis=0) if len(top_like) >= 4 else field)


def _refine(frame_bgr: np.ndarray, bits: np.ndarray, color: np.ndarray, cx: np.ndarray,
            cy: np.ndarray, radius: np.ndarray, half: int, top: np.ndarray,
            field: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Colour-unmixing weighted centroids and areas of blobs sharing one patch size.

    Weight of a pixel: its dot fraction α clipped to [0, 3], times a gate that falls
    from 1 to 0 as the residual off the mixing model grows from τ to 2τ
    (τ = max(10, |D − T| / 10, twice the residual RMS over the blob's own pixels)), so a
    third colour (a white line, the floor, another dot) does not pull the centroid.
    """
    height, width = frame_bgr.shape[:2]
    n, side = len(cx), 2 * half + 1
    offsets = np.arange(-half, half + 1)
    icx, icy = np.rint(cx).astype(np.int64), np.rint(cy).astype(np.int64)
    gx = icx[:, None] + offsets[None, :]  # (N, P)
    gy = icy[:, None] + offsets[None, :]
    gxc, gyc = np.clip(gx, 0, width - 1), np.clip(gy, 0, height - 1)
    flat = (gyc[:, :, None] * width + gxc[:, None, :]).reshape(n, 1, side * side)
    # Channel-first (N, 3, P²) so every broadcast runs along the long pixel axis.
    pixels = frame_bgr.reshape(-1)[flat * 3 + _CHANNELS].astype(np.float32)
    dx = (gx - cx[:, None]).astype(np.float32)
    dy = (gy - cy[:, None]).astype(np.float32)
    window = (dy[:, :, None] ** 2 + dx[:, None, :] ** 2) <= (radius ** 2).astype(
        np.float32)[:, None, None]
    window &= (gx == gxc)[:, None, :] & (gy == gyc)[:, :, None]  # inside the image
    window = window.reshape(n, side * side)

    # Blob colour D: mean of the pixels of its own class inside the window.
    own = (bits.reshape(-1)[flat[:, 0]] & (1 << color).astype(np.uint8)[:, None]) > 0
    own = (own & window).astype(np.float32)
    dot = (pixels @ own[:, :, None])[:, :, 0] / np.maximum(own.sum(axis=1), 1.0)[:, None]

    basis = _unmixing_basis(dot.astype(np.float64), top, field)  # (N, 3, 3)
    basis_t = np.ascontiguousarray(basis.transpose(0, 2, 1)).astype(np.float32)
    offset = (basis_t @ top.astype(np.float32))[:, :, None]  # (N, 3, 1)
    y = basis_t @ pixels - offset  # rows: α, r1, r2 per pixel
    residual = np.sqrt(y[:, 1] ** 2 + y[:, 2] ** 2)
    # τ: 10 levels, a tenth of the dot's contrast, or twice the residual RMS over the
    # blob's own pixels (a real print's colour varies across the dot), whichever is largest.
    own_rms = np.sqrt((own * residual * residual).sum(axis=1) / np.maximum(own.sum(axis=1), 1))
    tau = np.maximum(np.maximum(10.0, 0.1 * np.linalg.norm(dot - top, axis=1)),
                     2.0 * own_rms).astype(np.float32)
    gate = np.clip(2.0 - residual / tau[:, None], 0.0, 1.0)
    weight = np.clip(y[:, 0], 0.0, _WEIGHT_MAX) * gate * window
    # D is the mean of the mask, edge pixels included, so fully covered pixels weigh a
    # little more than 1; the centroid does not care, the area does: scale by the mean
    # weight of the blob's most covered pixels (within 15 % of its largest weight).
    top_w = (weight * own).max(axis=1, keepdims=True)
    core = (own > 0) & (weight >= 0.85 * top_w)
    full = (weight * core).sum(axis=1) / np.maximum(core.sum(axis=1), 1)
    weight = (weight / np.maximum(full, 1e-6)[:, None]).reshape(n, side, side)
    area = weight.sum(axis=(1, 2))
    safe = np.maximum(area, 1e-9)
    off = offsets.astype(np.float32)
    x = icx + weight.sum(axis=1) @ off / safe
    y_c = icy + weight.sum(axis=2) @ off / safe
    return x, y_c, area.astype(np.float64)


def to_plane(blobs: BlobSet, calibration: CameraCalibration, z_m: float,
             distorted: bool = True) -> BlobSet:
    """Blobs with x_m, y_m on the plane ``z = z_m`` and the local m/px there.

    ``distorted=False`` for pixels of a frame undistorted with
    ``calibration.undistort_maps()``.
    """
    n = len(blobs)
    if n == 0:
        z = np.zeros(0)
        return replace(blobs, x_m=z, y_m=z, m_per_px=z)
    px = np.column_stack([blobs.x, blobs.y])
    pts = np.vstack([px, px + np.array([1.0, 0.0]), px + np.array([0.0, 1.0])])
    world = calibration.pixels_to_plane(pts, z_m, distorted=distorted)
    centre, ex, ey = world[:n], world[n:2 * n], world[2 * n:]
    # Ground size of a pixel: square root of the Jacobian's determinant (area scale).
    jx, jy = ex - centre, ey - centre
    m_per_px = np.sqrt(np.abs(jx[:, 0] * jy[:, 1] - jx[:, 1] * jy[:, 0]))
    return replace(blobs, x_m=centre[:, 0], y_m=centre[:, 1], m_per_px=m_per_px)
