"""Never trust a solid silently: checks after every build, and conversion to trimesh."""

from __future__ import annotations

import numpy as np
from manifold3d import Error, Manifold

from dashcad.errors import GeometryError
from dashcad.frames import to_manifold
from dashcad.geometry.memo import ByIdentity


def check(name: str, solid: Manifold, bodies: int = 1) -> Manifold:
    """Raise GeometryError unless ``solid`` is a valid, non-empty solid of ``bodies`` bodies."""
    status = solid.status()
    if status != Error.NoError:
        raise GeometryError(f"part '{name}': manifold3d reports {status.name}")
    if solid.is_empty():
        raise GeometryError(f"part '{name}' came out empty (check the parameters that size it)")
    vol = solid.volume()
    if not vol > 0:
        raise GeometryError(f"part '{name}' has no volume ({vol})")
    n = len(solid.decompose())
    if n != bodies:
        raise GeometryError(f"part '{name}' has {n} separate bodies, expected {bodies}: "
                            "some feature cuts it apart or floats free")
    return solid


_ARRAYS = ByIdentity(64)  # solid -> its arrays
_SOLIDS_OF = ByIdentity(64)  # read-only arrays -> their solid


def canonical_order(vertices: np.ndarray, faces: np.ndarray, *per_face: np.ndarray) -> tuple[np.ndarray, ...]:
    """The same mesh with vertices sorted by (x, y, z), each triangle turned (winding kept)
    to start at its smallest vertex, and triangles sorted (``per_face`` arrays follow
    their triangles). Equal meshes then give equal arrays whatever order the kernel
    produced them in (manifold3d's parallel booleans may order ties differently from run
    to run), so the bytes written from them are equal."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    order = np.lexsort((v[:, 2], v[:, 1], v[:, 0]))
    rank = np.empty(len(v), dtype=np.int64)
    rank[order] = np.arange(len(v))
    f = rank[f]
    start = np.argmin(f, axis=1)
    f = np.take_along_axis(f, (start[:, None] + np.arange(3)[None, :]) % 3, axis=1)
    by = np.lexsort((f[:, 2], f[:, 1], f[:, 0]))
    return (v[order], f[by], *(np.asarray(x)[by] for x in per_face))


def arrays(solid: Manifold) -> tuple[np.ndarray, np.ndarray]:
    """(vertices float64 (n, 3), faces int64 (m, 3)) in :func:`canonical_order`, read-only.
    The last few solids' arrays are kept, so a part's mesh is extracted once however many
    writers ask."""
    def extract() -> tuple[np.ndarray, np.ndarray]:
        mesh = solid.to_mesh64()
        v, f = canonical_order(mesh.vert_properties[:, :3], mesh.tri_verts)
        v.flags.writeable = f.flags.writeable = False
        return v, f
    return _ARRAYS.get((solid,), extract)


def to_trimesh(solid: Manifold):
    import trimesh
    v, f = arrays(solid)
    return trimesh.Trimesh(vertices=v, faces=f, process=False)


def from_arrays(vertices, faces) -> Manifold:
    """A solid from (vertices, faces). For the read-only arrays :func:`arrays` returns,
    the solid is kept with them (the same mesh is not rebuilt for each use)."""
    from manifold3d import Mesh

    def build() -> Manifold:
        return Manifold(Mesh(vert_properties=np.asarray(vertices, dtype=np.float32),
                             tri_verts=np.asarray(faces, dtype=np.uint32)))
    frozen = isinstance(vertices, np.ndarray) and isinstance(faces, np.ndarray) and not (
        vertices.flags.writeable or faces.flags.writeable)
    return _SOLIDS_OF.get((vertices, faces), build, keep=frozen)


def transform(solid: Manifold, T: np.ndarray) -> Manifold:
    return solid.transform(to_manifold(T))
