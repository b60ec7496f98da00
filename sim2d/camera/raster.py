"""Rasterisation: compiled per-pixel painting of robots and balls (numba), over small regions.

Each image pixel has two precomputed world points on its viewing ray: ``P0``
on the floor (z = 0) and ``Ph`` on the marker plane (z = h). Along a ray the
horizontal position is linear in height, ``P(z) = P0 + (Ph − P0)·z/h``, so a
point at any height is one multiply-add away. Edges are anti-aliased with
the coverage ``clip(0.5 + (r − d)/s, 0, 1)`` for a disc of radius r at
distance d, s being the pixel's size on the marker plane.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _cover(radius: float, dist: float, scale: float) -> float:  # pragma: no cover - compiled
    c = 0.5 + (radius - dist) / scale
    if c <= 0.0:
        return 0.0
    if c >= 1.0:
        return 1.0
    return c


@njit(cache=True)
def paint_robot(frame: np.ndarray, p0: np.ndarray, ph: np.ndarray, scale: np.ndarray,
                gain: np.ndarray, u0: int, v0: int, u1: int, v1: int, x: float, y: float,
                theta: float, radius: float, flat: float, top: np.ndarray, side: np.ndarray,
                dots: np.ndarray) -> None:  # pragma: no cover - compiled
    """Paint one robot into ``frame[v0:v1, u0:u1]`` (BGR uint8, in place).

    ``dots`` rows: forward, left (m, robot frame), radius (m), B, G, R.
    Layers, bottom to top: the chassis side (where the ray's path between
    the marker plane and the floor crosses the chassis circle), the dark
    top (circle with a flat front), the pattern's dots.
    """
    c = math.cos(theta)
    s = math.sin(theta)
    r2 = radius * radius
    for v in range(v0, v1):
        for u in range(u0, u1):
            sc = scale[v, u]
            hx = ph[v, u, 0] - x
            hy = ph[v, u, 1] - y
            fwd = c * hx + s * hy
            left = -s * hx + c * hy
            rho = math.sqrt(fwd * fwd + left * left)
            top_cov = _cover(radius, rho, sc) * _cover(flat, fwd, sc)
            # side: distance from the centre to the segment Ph→P0
            ax = ph[v, u, 0] - x
            ay = ph[v, u, 1] - y
            bx = p0[v, u, 0] - x
            by = p0[v, u, 1] - y
            dx = bx - ax
            dy = by - ay
            seg2 = dx * dx + dy * dy
            t = 0.0
            if seg2 > 1e-18:
                t = -(ax * dx + ay * dy) / seg2
                t = min(1.0, max(0.0, t))
            qx = ax + t * dx
            qy = ay + t * dy
            side_cov = _cover(radius, math.sqrt(qx * qx + qy * qy), sc) if qx * qx + qy * qy < (
                radius + 2.0 * sc) ** 2 else 0.0
            if top_cov <= 0.0 and side_cov <= 0.0:
                continue
            g = gain[v, u]
            b0 = float(frame[v, u, 0])
            g0 = float(frame[v, u, 1])
            r0 = float(frame[v, u, 2])
            if side_cov > 0.0:
                b0 += side_cov * (side[0] * g - b0)
                g0 += side_cov * (side[1] * g - g0)
                r0 += side_cov * (side[2] * g - r0)
            if top_cov > 0.0:
                b0 += top_cov * (top[0] * g - b0)
                g0 += top_cov * (top[1] * g - g0)
                r0 += top_cov * (top[2] * g - r0)
                if rho * rho < r2:
                    for k in range(dots.shape[0]):
                        ddx = fwd - dots[k, 0]
                        ddy = left - dots[k, 1]
                        cov = _cover(dots[k, 2], math.sqrt(ddx * ddx + ddy * ddy), sc)
                        if cov > 0.0:
                            b0 += cov * (dots[k, 3] * g - b0)
                            g0 += cov * (dots[k, 4] * g - g0)
                            r0 += cov * (dots[k, 5] * g - r0)
            frame[v, u, 0] = min(255.0, max(0.0, b0 + 0.5))
            frame[v, u, 1] = min(255.0, max(0.0, g0 + 0.5))
            frame[v, u, 2] = min(255.0, max(0.0, r0 + 0.5))


@njit(cache=True)
def paint_ball(frame: np.ndarray, p0: np.ndarray, ph: np.ndarray, scale: np.ndarray,
               gain: np.ndarray, u0: int, v0: int, u1: int, v1: int, x: float, y: float,
               radius: float, plane_height: float, marker_height: float,
               color: np.ndarray) -> None:  # pragma: no cover - compiled
    """Paint a ball as a shaded disc on the plane through its centre (z = radius)."""
    f = plane_height / marker_height
    for v in range(v0, v1):
        for u in range(u0, u1):
            px = p0[v, u, 0] + (ph[v, u, 0] - p0[v, u, 0]) * f - x
            py = p0[v, u, 1] + (ph[v, u, 1] - p0[v, u, 1]) * f - y
            d = math.sqrt(px * px + py * py)
            sc = scale[v, u]
            cov = _cover(radius, d, sc)
            if cov <= 0.0:
                continue
            z = 1.0 - (d / radius) ** 2
            shade = 0.7 + 0.3 * math.sqrt(z) if z > 0.0 else 0.7
            g = gain[v, u] * shade
            for ch in range(3):
                old = float(frame[v, u, ch])
                val = old + cov * (color[ch] * g - old)
                frame[v, u, ch] = min(255.0, max(0.0, val + 0.5))
