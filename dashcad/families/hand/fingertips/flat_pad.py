"""``flat_pad``: a flat pad of thickness t whose end is rounded with radius ``edge_mm``
(v4's rounded edges with a flat centre, v5's flat finger pad)."""

from __future__ import annotations

import math

import numpy as np
from manifold3d import JoinType

from dashcad.families.hand.fingertips import FingertipShape
from dashcad.geometry.primitives import hull, resolution, slab_points


def pad(p, start, z0: float, z1: float, t: float):
    r = p.fingertip.edge_mm
    pts = [slab_points(start, z0)]
    for k in range(7):
        phi = math.radians(90.0 * k / 6)
        inset = r * (1 - math.cos(phi))
        z = z1 - r + r * math.sin(phi)
        sec = start if inset < 1e-9 else start.offset(-inset, JoinType.Round, **resolution(32))
        pts.append(slab_points(sec, z))
    return hull(np.vstack(pts))


def check(p, nozzle_mm: float, report) -> None:
    tip = p.fingertip
    if tip.edge_mm > min(p.width_mm, tip.thickness_mm) / 2:
        report("edge_mm", tip.edge_mm, "a flat pad's edge rounding must fit half the tip's width and thickness",
               f"use at most {min(p.width_mm, tip.thickness_mm) / 2} mm")


SHAPE = FingertipShape(
    name="flat_pad",
    doc="a flat pad with a rounded end",
    end=pad,
    end_thickness=lambda p: min(p.fingertip.thickness_mm, p.thickness_mm),
    end_length=lambda p: p.fingertip.edge_mm,
    check=check,
)
