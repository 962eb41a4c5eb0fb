"""How closely a union of convex hulls matches a solid: volumes exactly (booleans),
surface deviations by sampling.

Only the two difference regions can deviate: U - S (collision where there is no solid)
and S - U (solid the collision misses). Each region is bounded partly by U's surface and
partly by S's, and manifold3d says which triangle came from which input. The outward
deviation is the largest distance from a sampled point of U's surface in U - S to S's
surface bounding that region (the distance to the solid itself is at most that: an upper
bound, so the check errs on the safe side); the inward deviation likewise for S - U.
Exact covers leave both regions empty and cost nothing to sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from manifold3d import Manifold, Mesh64, OpType

from dashcad.geometry.solid import canonical_order

BRUTE_FORCE_PAIRS = 1 << 16  # up to this many point-triangle pairs: brute force, no spatial index
SLIVER_MM = 1e-4  # a difference region thinner than this on average is rounding (float32 meshes), not shape
EXACT = 1e-9  # of the solid's volume: a union this close to it has nothing outside it


@dataclass(frozen=True)
class Fit:
    """A collision (union of convex hulls) against the solid it stands for. Volumes in
    percent of the solid's, deviations in mm (largest sampled)."""

    excess_pct: float  # (vol(U) - vol(S)) / vol(S)
    outside_pct: float  # vol(U - S): collision where there is no solid
    missing_pct: float  # vol(S - U): solid the collision misses
    outward_mm: float  # collision surface outside the solid
    inward_mm: float  # solid surface outside the collision
    samples: int

    def within(self, deviation_mm: float, volume_pct: float) -> bool:
        return (self.outward_mm <= deviation_mm and self.inward_mm <= deviation_mm
                and self.outside_pct + self.missing_pct <= volume_pct)

    def problems(self, deviation_mm: float, volume_pct: float) -> list[str]:
        """What exceeds the tolerance, in words (empty when it fits)."""
        out = []
        if self.outward_mm > deviation_mm:
            out.append(f"its surface lies up to {self.outward_mm:.2f} mm outside the solid")
        if self.inward_mm > deviation_mm:
            out.append(f"the solid's surface lies up to {self.inward_mm:.2f} mm outside it")
        if self.outside_pct + self.missing_pct > volume_pct:
            out.append(f"the volumes differ by {self.outside_pct + self.missing_pct:.2f} % of the solid "
                       f"(allowed {volume_pct:g} %)")
        return out

    def summary(self) -> dict:
        """Rounded figures for the manifest."""
        def r(x: float) -> float:
            return round(x, 3) + 0.0  # no -0.0
        return {"excess_volume_pct": r(self.excess_pct), "outside_volume_pct": r(self.outside_pct),
                "missing_volume_pct": r(self.missing_pct), "outward_deviation_mm": r(self.outward_mm),
                "inward_deviation_mm": r(self.inward_mm)}


def fit(hulls: list[Manifold], solid: Manifold, spacing_mm: float = 0.2, max_samples: int = 1500,
        contains: bool = False) -> Fit:
    """Measure ``hulls`` (convex solids) against ``solid``. One split gives the solid's
    part inside and outside the union; the union's part outside the solid is built only
    when the volumes say there is one. ``contains``: the hulls hold the solid by
    construction (the convex hull of its own vertices), so nothing of it lies outside
    them and the split is skipped."""
    s = solid.as_original()
    u = Manifold.batch_boolean(list(hulls), OpType.Add).as_original()
    vs, vu = s.volume(), u.volume()
    inside, missing = (s, Manifold()) if contains else s.split(u)
    out_vol = max(0.0, vu - inside.volume())
    outside = u - s if out_vol > EXACT * vs else Manifold()
    args = (spacing_mm, max_samples)
    out_mm, n_out = region_deviation(outside, u.original_id(), s, *args)
    in_mm, n_in = region_deviation(missing, s.original_id(), u, *args)
    pct = 100.0 / vs if vs > 0 else 0.0
    return Fit((vu - vs) * pct + 0.0, out_vol * pct, missing.volume() * pct, out_mm, in_mm, n_out + n_in)


def solid64(vertices: np.ndarray, faces: np.ndarray) -> Manifold:
    """A solid from float64 arrays, without rounding them to float32."""
    v = np.array(vertices, dtype=np.float64, order="C")  # manifold3d takes writeable arrays only
    f = np.array(faces, dtype=np.uint64, order="C")
    return Manifold(Mesh64(vert_properties=v, tri_verts=f))  # tolerance 0: no simplification


def region_deviation(region: Manifold, src: int, dst: Manifold, spacing_mm: float,
                     max_samples: int) -> tuple[float, int]:
    """Largest distance from the surface of ``region`` that came from input ``src`` to the
    surface of ``region`` that came from ``dst`` (or, where there is none, to all of
    ``dst``'s surface); (mm, samples)."""
    if region.is_empty() or region.volume() <= SLIVER_MM * region.surface_area() / 2:
        return 0.0, 0  # nothing, or rounding slivers where the surfaces coincide
    mesh = region.to_mesh64()
    # in canonical order, so the seeded samples do not depend on the kernel's triangle order
    v, f, owner = canonical_order(mesh.vert_properties[:, :3], mesh.tri_verts,
                                  triangle_owners(mesh, len(mesh.tri_verts)))
    a, b = f[owner == src], f[owner == dst.original_id()]
    if len(a) == 0:
        return 0.0, 0
    pts = surface_samples(v, a, spacing_mm, max_samples)
    if len(b):
        tris = v[b]
    else:  # the region touches no part of dst (a piece floating clear of the solid)
        dm = dst.to_mesh64()
        tris = np.asarray(dm.vert_properties[:, :3], dtype=np.float64)[np.asarray(dm.tri_verts, dtype=np.int64)]
    return float(point_triangle_distance(pts, tris).max()), len(pts)


def triangle_owners(mesh, n_tri: int) -> np.ndarray:
    """The original id of the input each triangle came from."""
    starts = np.asarray(mesh.run_index, dtype=np.int64) // 3
    ids = np.asarray(mesh.run_original_id, dtype=np.int64)
    owner = np.full(n_tri, -1, dtype=np.int64)
    for k, oid in enumerate(ids):
        owner[starts[k]:starts[k + 1]] = oid
    return owner


def surface_samples(v: np.ndarray, faces: np.ndarray, spacing_mm: float, max_samples: int) -> np.ndarray:
    """The triangles' corners and edge midpoints (where a distance that grows along a face
    peaks) and about one point per spacing^2 of their area (at most ``max_samples``),
    area-weighted, from a fixed seed (the same points every run)."""
    tri = v[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    mids = (tri + np.roll(tri, 1, axis=1)) / 2
    corners = np.unique(np.vstack([tri.reshape(-1, 3), mids.reshape(-1, 3)]), axis=0)
    if len(corners) > max_samples:  # evenly thinned, never more than the budget
        corners = corners[np.linspace(0, len(corners) - 1, max_samples).astype(np.int64)]
    total = float(area.sum())
    n = min(max_samples, math.ceil(total / spacing_mm ** 2)) if total > 0 else 0
    if n == 0:
        return corners
    rng = np.random.default_rng(0)
    pick = rng.choice(len(tri), size=n, p=area / total)
    r1, r2 = rng.random(n), rng.random(n)
    flip = r1 + r2 > 1
    r1[flip], r2[flip] = 1 - r1[flip], 1 - r2[flip]
    t = tri[pick]
    pts = t[:, 0] + r1[:, None] * (t[:, 1] - t[:, 0]) + r2[:, None] * (t[:, 2] - t[:, 0])
    return np.vstack([corners, pts])


def point_triangle_distance(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Distance from every point (n, 3) to the nearest of the triangles (m, 3, 3), exact.

    Small problems are solved by brute force here; larger ones by libigl's AABB tree
    (point_mesh_squared_distance), imported only then: a hull's check of a finger link
    (2000 points, 3000 triangles) takes 20 ms there, against 0.6 s pruned by hand."""
    points = np.asarray(points, dtype=np.float64)
    tris = np.asarray(tris, dtype=np.float64)
    if len(points) * len(tris) <= BRUTE_FORCE_PAIRS or len(points) == 0:
        return _nearest(points, tris)
    import igl  # noqa: PLC0415 - 0.3 s to import; most builds measure nothing this large
    origin = points.mean(axis=0)  # small coordinates, as in _nearest
    v = np.ascontiguousarray((tris - origin).reshape(-1, 3))
    f = np.arange(len(v), dtype=np.int64).reshape(-1, 3)
    d2, _, _ = igl.point_mesh_squared_distance(np.ascontiguousarray(points - origin), v, f)
    return np.sqrt(np.maximum(np.asarray(d2, dtype=np.float64), 0.0))


def _nearest(p: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Brute force, every point against every triangle: the closest point's region on
    each triangle (Ericson, Real-Time Collision Detection 5.1.5) from dot products, which
    are three matrix products (points x edges)."""
    if len(tris) == 0:
        return np.full(len(p), np.inf)
    origin = p.mean(axis=0)
    p, tris = p - origin, tris - origin  # small coordinates: no cancellation in |p - a|^2
    a, ab, ac = tris[:, 0], tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    pab, pac, pa = _dots(p, ab), _dots(p, ac), _dots(p, a)  # (n, m)
    aab, aac = np.einsum("ij,ij->i", a, ab), np.einsum("ij,ij->i", a, ac)
    abab, acac, abac = np.einsum("ij,ij->i", ab, ab), np.einsum("ij,ij->i", ac, ac), np.einsum("ij,ij->i", ab, ac)
    d1, d2 = pab - aab, pac - aac  # ab.(p-a), ac.(p-a)
    d3, d4 = d1 - abab, d2 - abac  # ab.(p-b), ac.(p-b)
    d5, d6 = d1 - abac, d2 - acac  # ab.(p-c), ac.(p-c)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        s, t = vb / denom, vc / denom  # inside the face
        # an edge region only where the edge has a length (a triangle with two equal corners
        # is its other edge, which must not be overridden by the zero-length one)
        for cond, s_, t_ in (
                ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0) & ((d4 - d3) + (d5 - d6) > 0),
                 1 - (d4 - d3) / ((d4 - d3) + (d5 - d6)), (d4 - d3) / ((d4 - d3) + (d5 - d6))),  # edge bc
                ((vb <= 0) & (d2 >= 0) & (d6 <= 0) & (d2 - d6 > 0), 0.0, d2 / (d2 - d6)),  # edge ac
                ((vc <= 0) & (d1 >= 0) & (d3 <= 0) & (d1 - d3 > 0), d1 / (d1 - d3), 0.0),  # edge ab
                ((d6 >= 0) & (d5 <= d6), 0.0, 1.0),  # corner c
                ((d3 >= 0) & (d4 <= d3), 1.0, 0.0),  # corner b
                ((d1 <= 0) & (d2 <= 0), 0.0, 0.0)):  # corner a
            s, t = np.where(cond, s_, s), np.where(cond, t_, t)
    s, t = np.nan_to_num(s), np.nan_to_num(t)  # degenerate triangles: their corners still count
    pp = np.einsum("ij,ij->i", p, p)[:, None]
    aa = np.einsum("ij,ij->i", a, a)[None]
    d2_ = (pp - 2 * pa + aa - 2 * s * d1 - 2 * t * d2 + s * s * abab + 2 * s * t * abac + t * t * acac)
    return np.sqrt(np.maximum(d2_, 0.0).min(axis=1))


def _dots(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """x @ y.T for 3-vectors without BLAS (whose threads only contend on a busy machine)."""
    return np.einsum("ik,jk->ij", x, y)
