"""Never trust a solid silently: checks after every build, and conversion to trimesh."""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
from manifold3d import Error, Manifold

from dashcad.errors import GeometryError
from dashcad.frames import to_manifold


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


_ARRAYS: OrderedDict[int, tuple[Manifold, tuple[np.ndarray, np.ndarray]]] = OrderedDict()
ARRAYS_KEPT = 64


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
    kept = _ARRAYS.get(id(solid))
    if kept is not None and kept[0] is solid:
        _ARRAYS.move_to_end(id(solid))
        return kept[1]
    mesh = solid.to_mesh64()
    v, f = canonical_order(mesh.vert_properties[:, :3], mesh.tri_verts)
    v.flags.writeable = f.flags.writeable = False
    _ARRAYS[id(solid)] = (solid, (v, f))
    if len(_ARRAYS) > ARRAYS_KEPT:
        _ARRAYS.popitem(last=False)
    return v, f


def to_trimesh(solid: Manifold):
    import trimesh
    v, f = arrays(solid)
    return trimesh.Trimesh(vertices=v, faces=f, process=False)


_SOLIDS_OF: OrderedDict[tuple[int, int], tuple[np.ndarray, np.ndarray, Manifold]] = OrderedDict()


def from_arrays(vertices, faces) -> Manifold:
    """A solid from (vertices, faces). For the read-only arrays :func:`arrays` returns,
    the solid is kept with them (the same mesh is not rebuilt for each use)."""
    from manifold3d import Mesh
    key = (id(vertices), id(faces))
    kept = _SOLIDS_OF.get(key)
    if kept is not None and kept[0] is vertices and kept[1] is faces:
        _SOLIDS_OF.move_to_end(key)
        return kept[2]
    m = Manifold(Mesh(vert_properties=np.asarray(vertices, dtype=np.float32),
                      tri_verts=np.asarray(faces, dtype=np.uint32)))
    if isinstance(vertices, np.ndarray) and isinstance(faces, np.ndarray) and not (
            vertices.flags.writeable or faces.flags.writeable):
        _SOLIDS_OF[key] = (vertices, faces, m)
        if len(_SOLIDS_OF) > ARRAYS_KEPT:
            _SOLIDS_OF.popitem(last=False)
    return m


def transform(solid: Manifold, T: np.ndarray) -> Manifold:
    return solid.transform(to_manifold(T))
