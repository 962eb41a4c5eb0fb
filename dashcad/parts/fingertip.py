"""Fingertip shapes: the last ``fingertip.length_mm`` of the distal phalanx.

All shapes keep the back of the finger flat and put the tip's thickness against it (a
fingernail side); the step from the finger's thickness down to the tip thickness is a 45
degree taper on the palmar side, so an upright print needs no support.

* ``round``: a dome, the hull of the section and an ellipsoid (W/2, t/2, t/2) at the end.
* ``wedge``: the palmar face slopes to an end edge ``edge_mm`` thick (Table 5.3, v3).
* ``flat_pad``: a flat pad of thickness t whose end is rounded with radius ``edge_mm``.

Coordinates: the distal link's segment frame (z from the DIP plane, y as the finger's).
"""

from __future__ import annotations

import math

import numpy as np
from manifold3d import JoinType, Manifold

from dashcad.params.hand import Finger, FingertipShape
from dashcad.parts.primitives import ellipsoid_points, hull, rounded_rect, segments, slab_points, union


def tip_section(p: Finger, thickness: float):
    """Tip cross-section: full width, ``thickness`` thick, against the back (y = +T/2)."""
    half_t = p.thickness_mm / 2
    return rounded_rect(p.width_mm, thickness, min(p.corner_radius_mm, thickness / 2), 0.0, half_t - thickness / 2)


def fingertip(p: Finger, z0: float, z1: float) -> Manifold:
    """The tip zone from z0 (start of the zone) to z1 (end of the finger)."""
    tip = p.fingertip
    full = rounded_rect(p.width_mm, p.thickness_mm, p.corner_radius_mm)
    t = min(tip.thickness_mm, p.thickness_mm)
    step = p.thickness_mm - t
    pad = tip_section(p, t)
    pieces = []
    if step > 1e-3:
        pieces.append(hull(np.vstack([slab_points(full, z0), slab_points(pad, z0 + step)])))
        z0 = z0 + step
        start = pad
    else:
        start = full
    if tip.shape is FingertipShape.ROUND:
        yc = p.thickness_mm / 2 - t / 2
        dome = ellipsoid_points(p.width_mm / 2, t / 2, t / 2, (0.0, yc, z1 - t / 2), n=segments(t, 24))
        pieces.append(hull(np.vstack([slab_points(start, z0), dome[dome[:, 2] >= z1 - t / 2 - 1e-9]])))
    elif tip.shape is FingertipShape.WEDGE:
        e = tip.edge_mm
        # the edge's rounded corners sit on the same centres as the section's, so the
        # sides taper inward toward the edge instead of overhanging it (no knife corners)
        re = e / 2 - 1e-3
        width = p.width_mm - 2 * max(0.0, min(p.corner_radius_mm, t / 2) - re)
        edge = rounded_rect(width, e, re, 0.0, p.thickness_mm / 2 - e / 2)
        pieces.append(hull(np.vstack([slab_points(start, z0), slab_points(edge, z1)])))
    else:  # flat pad with rounded end
        r = tip.edge_mm
        pts = [slab_points(start, z0)]
        for k in range(7):
            phi = math.radians(90.0 * k / 6)
            inset = r * (1 - math.cos(phi))
            z = z1 - r + r * math.sin(phi)
            sec = start if inset < 1e-9 else start.offset(-inset, JoinType.Round, circular_segments=32)
            pts.append(slab_points(sec, z))
        pieces.append(hull(np.vstack(pts)))
    return union(pieces)
