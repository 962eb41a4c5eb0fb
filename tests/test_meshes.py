"""Mesh validity, parametrised over every design in params/ and every part it prints:
each STL, read back from its bytes, is one watertight, winding-consistent, positive-volume
body (trimesh and manifold3d agree), has no wall thinner than the nozzle, fits the
printer and lies flat on z = 0."""

from __future__ import annotations

import io

import numpy as np
import pytest
import trimesh
from conftest import ALL_DESIGNS, design, printed_parts_of

from dashcad.export.stl import stl_bytes
from dashcad.fabrication.meshcheck import report, wall_thickness
from dashcad.fabrication.printed import fits

CASES = [(d, part) for d in ALL_DESIGNS for part in sorted(printed_parts_of(d))]


def _reloaded(name, part):
    pp = printed_parts_of(name)[part]
    return pp, trimesh.load(io.BytesIO(stl_bytes(pp.vertices, pp.faces)), file_type="stl")


@pytest.mark.parametrize("name, part", CASES)
def test_stl_is_one_valid_body(name, part):
    pp, tm = _reloaded(name, part)
    r = report(tm.vertices, tm.faces)
    assert r.watertight and r.winding_consistent, r
    assert r.volume_mm3 > 0 and r.bodies_trimesh == 1 and r.bodies_manifold == 1, r
    assert r.manifold_status == "NoError"
    assert r.volume_mm3 == pytest.approx(pp.volume_mm3, rel=1e-4)  # float32 round trip


def _with_a_sliver(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray, int]:
    """``mesh`` with one face split so that a sliver stands on an edge: a new vertex 1e-4 mm
    off the edge's midpoint, out of the face's plane (its normal is rounding). Still
    watertight. Returns vertices, faces and the sliver's index."""
    i = int(np.flatnonzero(np.abs(mesh.face_normals[:, 2]) > 0.99)[0])  # a face of the slab's top or bottom
    v, f = mesh.vertices.copy(), mesh.faces.copy()
    a, b, c = f[i]
    m = (v[a] + v[b]) / 2 + 1e-4 * mesh.face_normals[i]
    v = np.vstack([v, m])
    k = len(v) - 1
    f = np.vstack([[[a, k, c], [k, b, c], [a, b, k]], np.delete(f, i, axis=0)])
    return v, f, 2


def test_wall_thickness_measures_a_thin_slab_and_skips_slivers():
    """A 0.3 mm slab measures 0.3 mm (at most 1/cos(25 deg) more, the cone) on its faces, a
    10 mm cube 10 mm; a sliver triangle (no reliable normal) reports inf, and its
    neighbours still measure the wall."""
    slab = trimesh.creation.box((20.0, 20.0, 0.3))
    t = wall_thickness(slab.vertices, slab.faces)
    flat = np.abs(slab.face_normals[:, 2]) > 0.99
    assert np.all((t[flat] >= 0.3 - 1e-6) & (t[flat] <= 0.3 / np.cos(np.radians(25.0)) + 1e-6))
    cube = trimesh.creation.box((10.0, 10.0, 10.0))
    assert np.allclose(np.sort(wall_thickness(cube.vertices, cube.faces)), 10.0 / np.cos(np.radians(25.0)), atol=0.6)
    v, f, sliver = _with_a_sliver(slab)
    assert trimesh.Trimesh(v, f, process=False).is_watertight
    t = wall_thickness(v, f)
    assert np.isinf(t[sliver]) and np.isfinite(t[:2]).all() and t[:2].max() <= 0.34


@pytest.mark.parametrize("name, part", CASES)
def test_no_wall_thinner_than_the_nozzle(name, part):
    p = design(name).params
    pp, tm = _reloaded(name, part)
    t = wall_thickness(tm.vertices, tm.faces)
    allowed = np.zeros(len(t), dtype=bool)
    for region in getattr(pp, "thin_regions", ()):  # declared living hinges (delta parts)
        allowed |= region.contains(tm.triangles_center)
    worst = np.argmin(np.where(allowed, np.inf, t))
    assert t[worst] >= p.print.nozzle_mm, (
        f"{part}: {t[worst]:.3f} mm wall at {tm.triangles_center[worst].round(2)} (nozzle {p.print.nozzle_mm})")


@pytest.mark.parametrize("name, part", CASES)
def test_fits_the_printer_and_lies_flat(name, part):
    p = design(name).params
    pp, tm = _reloaded(name, part)
    printer = p.printers[p.print.printer]
    assert fits(pp.bbox_mm, printer.build_volume_mm)
    lo = tm.bounds[0]
    assert lo[2] == pytest.approx(0.0, abs=1e-6)
    on_bed = (np.abs(tm.triangles_center[:, 2]) < 1e-6) & (tm.face_normals[:, 2] < -0.999)
    assert tm.area_faces[on_bed].sum() > 20.0, "a part must rest on a face, not an edge or a point"


@pytest.mark.parametrize("seed", range(5))
def test_the_same_mesh_in_any_order_gives_the_same_arrays_and_bytes(seed):
    """A kernel free to order vertices and triangles differently from run to run (as
    parallel booleans are) cannot change what is written."""
    from manifold3d import Manifold

    from dashcad.geometry.solid import arrays, canonical_order
    solid = Manifold.cylinder(20.0, 6.0, 6.0, 24) - Manifold.cube((4.0, 4.0, 30.0)).translate((-2.0, -2.0, -5.0))
    v, f = arrays(solid)
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(v))  # new vertex i is old vertex perm[i]
    inverse = np.argsort(perm)
    f2 = inverse[f][rng.permutation(len(f))]
    f2 = np.roll(f2, int(rng.integers(3)), axis=1)  # same winding, another first corner
    v2, f3 = canonical_order(v[perm], f2)
    assert np.array_equal(v2, v) and np.array_equal(f3, f)
    assert stl_bytes(v2, f3) == stl_bytes(v, f)
    assert len(np.unique(np.sort(f, axis=1), axis=0)) == len(f) == solid.num_tri()
    assert trimesh.Trimesh(v, f, process=False).is_winding_consistent
    assert np.isclose(trimesh.Trimesh(v, f, process=False).volume, solid.volume())
