"""Small, named shape builders on top of manifold3d. Circle resolution is fixed by size
(never by a global setting) so the same call always gives the same triangles."""

from __future__ import annotations

import math

import manifold3d
import numpy as np
from manifold3d import CrossSection, JoinType, Manifold, OpType

CHORD_MM = 0.6  # target chord length of circles
# manifold3d 4.0 renamed the circle-resolution argument (circular_segments -> quality)
_SEGMENTS_ARG = "quality" if hasattr(manifold3d, "CircularQuality") else "circular_segments"


def resolution(n: int) -> dict[str, int]:
    """The keyword that gives a circle, cylinder or round offset exactly ``n`` segments."""
    return {_SEGMENTS_ARG: int(n)}


def segments(diameter: float, minimum: int = 12) -> int:
    n = max(minimum, math.ceil(math.pi * diameter / CHORD_MM))
    return int(4 * math.ceil(n / 4))


def rounded_rect(width: float, height: float, radius: float, cx: float = 0.0, cy: float = 0.0) -> CrossSection:
    """A width x height rectangle centred at (cx, cy) with corners rounded to ``radius``."""
    r = max(0.0, min(radius, width / 2 - 1e-6, height / 2 - 1e-6))
    if r <= 1e-6:
        return CrossSection.square((width, height), center=True).translate((cx, cy))
    core = CrossSection.square((width - 2 * r, height - 2 * r), center=True)
    return core.offset(r, JoinType.Round, **resolution(segments(2 * r, 8) * 4)).translate((cx, cy))


def with_holes(section: CrossSection, holes: list[tuple[float, float, float]]) -> CrossSection:
    """``section`` with round holes (cx, cy, diameter) through it: extruded, the same
    solid as the extruded section minus through cylinders, for one 2D boolean."""
    if not holes:
        return section
    circles = [CrossSection.circle(d / 2, segments(d)).translate((cx, cy)) for cx, cy, d in holes]
    return section - CrossSection.batch_boolean(circles, OpType.Add)


def prism_z(section: CrossSection, z0: float, z1: float) -> Manifold:
    """Extrude a cross-section (x, y) from z0 to z1."""
    return Manifold.extrude(section, z1 - z0).translate((0.0, 0.0, z0))


def box(x0: float, x1: float, y0: float, y1: float, z0: float, z1: float) -> Manifold:
    return Manifold.cube((x1 - x0, y1 - y0, z1 - z0)).translate((x0, y0, z0))


def cylinder_z(diameter: float, z0: float, z1: float, x: float = 0.0, y: float = 0.0, n: int | None = None) -> Manifold:
    return Manifold.cylinder(z1 - z0, diameter / 2, **resolution(n or segments(diameter))).translate((x, y, z0))


def cylinder_between(a, b, diameter: float, n: int | None = None) -> Manifold:
    """A cylinder from point a to point b."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    d = b - a
    length = float(np.linalg.norm(d))
    u = d / length
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, u)
    s, c = float(np.linalg.norm(v)), float(z @ u)
    if s < 1e-12:
        R = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        R = np.eye(3) + K + K @ K * ((1 - c) / (s * s))
    cyl = Manifold.cylinder(length, diameter / 2, **resolution(n or segments(diameter)))
    M = np.hstack([R, a.reshape(3, 1)])
    return cyl.transform(M.tolist())


def cylinder_y(diameter: float, y0: float, y1: float, x: float, z: float) -> Manifold:
    """A cylinder along +y from y0 to y1 at (x, z)."""
    cyl = Manifold.cylinder(y1 - y0, diameter / 2, **resolution(segments(diameter)))
    # rotate z -> y: (x, y, z) -> (x, -z, y) maps +z to +y after the flip below
    return cyl.rotate((-90.0, 0.0, 0.0)).translate((x, y0, z))


def slab_points(section: CrossSection, z: float) -> np.ndarray:
    """The outline points of a convex cross-section lifted to height z (for hulls)."""
    pts = np.vstack([np.asarray(poly) for poly in section.to_polygons()])
    return np.column_stack([pts, np.full(len(pts), z)])


def ellipsoid_points(rx: float, ry: float, rz: float, centre, n: int = 48) -> np.ndarray:
    s = Manifold.sphere(1.0, n).to_mesh64().vert_properties[:, :3]
    return s * (rx, ry, rz) + np.asarray(centre, dtype=float)


def hull(points: np.ndarray) -> Manifold:
    return Manifold.hull_points(np.ascontiguousarray(points, dtype=float))


def union(parts: list[Manifold]) -> Manifold:
    return Manifold.batch_boolean(parts, OpType.Add)


def difference(solid: Manifold, cuts: list[Manifold]) -> Manifold:
    if not cuts:
        return solid
    return Manifold.batch_boolean([solid] + cuts, OpType.Subtract)


def prism_y(section_xz: CrossSection, y0: float, y1: float) -> Manifold:
    """Extrude a cross-section drawn in (x, z) along y, from y0 to y1."""
    return Manifold.extrude(section_xz, y1 - y0).rotate((90.0, 0.0, 0.0)).translate((0.0, y1, 0.0))


def yaw_box(cx: float, cz: float, half_x: float, half_z: float, yaw_deg: float, y0: float, y1: float) -> Manifold:
    """A box turned about the vertical (y) axis: local (x, z) -> (cx + c x - s z, cz + s x + c z)."""
    b = Manifold.cube((2 * half_x, y1 - y0, 2 * half_z)).translate((-half_x, y0, -half_z))
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return b.transform([[c, 0.0, -s, cx], [0.0, 1.0, 0.0, 0.0], [s, 0.0, c, cz]])
