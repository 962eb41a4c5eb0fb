"""Small closed-form geometry helpers (segments, rectangles) used by layout checks."""

from __future__ import annotations

import numpy as np


def segment_distance(p0, p1, q0, q1) -> float:
    """Shortest distance between segments p0-p1 and q0-q1 (3D)."""
    p0, p1, q0, q1 = (np.asarray(v, dtype=float) for v in (p0, p1, q0, q1))
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    if a <= 1e-12 and e <= 1e-12:
        return float(np.linalg.norm(r))
    if a <= 1e-12:
        s, t = 0.0, np.clip(f / e, 0, 1)
    else:
        c = d1 @ r
        if e <= 1e-12:
            t, s = 0.0, np.clip(-c / a, 0, 1)
        else:
            b = d1 @ d2
            denom = a * e - b * b
            s = np.clip((b * f - c * e) / denom, 0, 1) if denom > 1e-12 else 0.0
            t = (b * s + f) / e
            if t < 0:
                t, s = 0.0, np.clip(-c / a, 0, 1)
            elif t > 1:
                t, s = 1.0, np.clip((b - c) / a, 0, 1)
    return float(np.linalg.norm((p0 + d1 * s) - (q0 + d2 * t)))


def segment_apart_from_all(p0, p1, q0: np.ndarray, q1: np.ndarray, clearance: float) -> bool:
    """True when segment p0-p1 (3D) is at least ``clearance`` from every segment
    q0[i]-q1[i]. The gaps between their bounding boxes are lower bounds of the distances,
    so far-apart pairs are settled at once without computing them; the answer is that of
    :func:`segment_distance` for every pair."""
    if len(q0) == 0:
        return True
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    lo_p, hi_p = np.minimum(p0, p1), np.maximum(p0, p1)
    lo_q, hi_q = np.minimum(q0, q1), np.maximum(q0, q1)
    g = np.maximum(np.maximum(lo_q - hi_p, lo_p - hi_q), 0.0)
    gap2 = g[:, 0] * g[:, 0] + g[:, 1] * g[:, 1] + g[:, 2] * g[:, 2]
    near = np.flatnonzero(~(gap2 > clearance * clearance * (1.0 + 1e-9)))
    return all(segment_distance(p0, p1, q0[i], q1[i]) >= clearance for i in near)


def rect_corners(cx: float, cy: float, half_a: float, half_b: float, deg: float) -> np.ndarray:
    """Corners of a rectangle centred at (cx, cy) with half sizes along its own axes,
    turned by ``deg`` counter-clockwise."""
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    local = np.array([[-half_a, -half_b], [half_a, -half_b], [half_a, half_b], [-half_a, half_b]])
    R = np.array([[c, -s], [s, c]])
    return local @ R.T + (cx, cy)


def convex_polygons_overlap(a: np.ndarray, b: np.ndarray, gap: float = 0.0) -> bool:
    """Separating-axis test for two convex polygons (counter-clockwise corners), with a
    required clearance ``gap`` between them."""
    for poly in (a, b):
        n = len(poly)
        for i in range(n):
            edge = poly[(i + 1) % n] - poly[i]
            axis = np.array([-edge[1], edge[0]])
            axis /= np.linalg.norm(axis)
            pa, pb = a @ axis, b @ axis
            if pa.max() + gap <= pb.min() or pb.max() + gap <= pa.min():
                return False
    return True
