"""Mesh validity checks, shared by the test suite and the build: one watertight,
winding-consistent, positive-volume body (trimesh and manifold3d must both agree), and
the thinnest wall measured by casting a ray inward from every face."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MeshReport:
    watertight: bool
    winding_consistent: bool
    volume_mm3: float
    bodies_trimesh: int
    bodies_manifold: int
    manifold_status: str

    @property
    def ok(self) -> bool:
        return (self.watertight and self.winding_consistent and self.volume_mm3 > 0
                and self.bodies_trimesh == 1 and self.bodies_manifold == 1 and self.manifold_status == "NoError")


def report(vertices: np.ndarray, faces: np.ndarray) -> MeshReport:
    import trimesh
    from manifold3d import Manifold, Mesh

    tm = trimesh.Trimesh(vertices=vertices, faces=faces, process=True)
    bodies_t = len(tm.split(only_watertight=False))
    m = Manifold(Mesh(vert_properties=np.asarray(vertices, dtype=np.float32),
                      tri_verts=np.asarray(faces, dtype=np.uint32)))
    return MeshReport(bool(tm.is_watertight), bool(tm.is_winding_consistent), float(tm.volume), bodies_t,
                      len(m.decompose()), m.status().name)


SLIVER_MM = 0.005  # a triangle whose inscribed circle is narrower than this has no reliable normal


def wall_thickness(vertices: np.ndarray, faces: np.ndarray, cone_deg: float = 25.0, rays: int = 8,
                   eps: float = 1e-4) -> np.ndarray:
    """Local wall thickness at every face centre, as a shape-diameter estimate: the median
    distance to the opposite surface over a ray along the inward normal and ``rays`` more
    on a cone of ``cone_deg`` around it. A single ray would report near-zero thickness
    at every convex corner; the median of a cone does not, while a real thin wall (two
    close parallel faces) still measures its thickness (times at most 1/cos(cone)).
    Sliver triangles (inscribed diameter under ``SLIVER_MM``, e.g. three nearly collinear
    points along a cylinder) report inf: their normal is rounding, not the surface's, and
    the wall they sit on is measured from their neighbours."""
    import trimesh

    tm = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    tri = tm.triangles
    perimeter = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).sum(axis=1)
    sliver = 4.0 * tm.area_faces < SLIVER_MM * np.maximum(perimeter, 1e-12)  # 2 x inradius = 4 A / P
    n = -tm.face_normals
    a = np.where(np.abs(n[:, 0:1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    u = np.cross(n, a)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(n, u)
    c, s = np.cos(np.radians(cone_deg)), np.sin(np.radians(cone_deg))
    dirs = [n] + [c * n + s * (np.cos(t) * u + np.sin(t) * v) for t in np.linspace(0, 2 * np.pi, rays, endpoint=False)]
    origins = tm.triangles_center + n * eps
    all_o = np.vstack([origins] * len(dirs))
    all_d = np.vstack(dirs)
    locs, idx, _ = tm.ray.intersects_location(all_o, all_d, multiple_hits=True)
    d = np.full(len(all_o), np.inf)
    if len(idx):
        dist = np.linalg.norm(locs - all_o[idx], axis=1)
        keep = dist > 10 * eps
        np.minimum.at(d, idx[keep], dist[keep] + eps)
    return np.where(sliver, np.inf, np.median(d.reshape(len(dirs), len(origins)), axis=0))
