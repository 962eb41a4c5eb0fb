"""Convex covers: closed-form checks of the measurement, pruning and merging, and every
shipped design's construction covers against their envelopes."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import ALL_DESIGNS, design
from manifold3d import Manifold

from dashcad import families
from dashcad.export import collision as col
from dashcad.geometry.cover import Cover, Piece
from dashcad.geometry.deviation import BRUTE_FORCE_PAIRS, fit, point_triangle_distance, solid64
from dashcad.geometry.primitives import box, cylinder_z, union

TOL_MM, TOL_PCT = 0.5, 1.0
SIM_DESIGNS = [n for n in ALL_DESIGNS if design(n).family.has_sim]


def _l_shape():
    """An L of two 1 mm thick bars: [0,10]x[0,2] and [0,2]x[2,10] (36 mm^3)."""
    return box(0, 10, 0, 2, 0, 1), box(0, 2, 2, 10, 0, 1)


def test_an_exact_cover_fits_with_nothing_to_sample():
    a, b = _l_shape()
    f = fit([a, b], union([a, b]))
    assert f.excess_pct == pytest.approx(0, abs=1e-9) and f.missing_pct == pytest.approx(0, abs=1e-9)
    assert f.outward_mm == 0 and f.inward_mm == 0 and f.samples == 0
    assert f.within(TOL_MM, TOL_PCT)


def test_a_hull_over_a_concave_corner_is_measured_in_closed_form():
    a, b = _l_shape()
    f = fit([union([a, b]).hull()], union([a, b]))
    # the hull adds the triangle (10,2) (2,10) (2,2): 32 mm^3 over 36; its far edge is 4 mm from the L
    assert f.excess_pct == pytest.approx(100 * 32 / 36, rel=1e-9)
    assert 3.95 < f.outward_mm <= 4.0 + 1e-9 and f.inward_mm == 0
    assert not f.within(TOL_MM, TOL_PCT)
    assert "4.00 mm outside the solid" in " ".join(f.problems(TOL_MM, TOL_PCT))


def test_a_missing_piece_is_measured_in_closed_form():
    a = box(0, 10, 0, 10, 0, 10)
    top = box(0, 10, 0, 10, 10, 12)
    f = fit([a], union([a, top]))
    assert f.missing_pct == pytest.approx(100 * 2 / 12, rel=1e-9) and f.excess_pct == pytest.approx(-100 * 2 / 12)
    assert f.inward_mm == pytest.approx(2.0, abs=1e-9) and f.outward_mm == 0


def test_measurement_is_deterministic():
    a, b = _l_shape()
    hull = union([a, b]).hull()
    assert fit([hull], union([a, b])) == fit([hull], union([a, b]))


def test_point_triangle_distance_closed_forms():
    tri = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]])
    pts = np.array([[0.2, 0.2, 3.0],  # over the face
                    [-2.0, 0.5, 0.0],  # beside an edge
                    [2.0, -1.0, 0.0],  # beyond a corner
                    [0.25, 0.25, 0.0]])  # on it
    d = point_triangle_distance(pts, tri)
    assert d == pytest.approx([3.0, 2.0, np.sqrt(2.0), 0.0], abs=1e-6)


def test_a_triangle_with_two_equal_corners_is_its_segment():
    seg = np.array([[[0.0, 0, 0], [0, 0, 0], [4, 0, 0]], [[0.0, 0, 0], [4, 0, 0], [0, 0, 0]],
                    [[4.0, 0, 0], [0, 0, 0], [0, 0, 0]]])
    pts = np.array([[2.0, 3.0, 0.0], [1.0, 0.0, 2.0], [-3.0, 4.0, 0.0], [6.0, 0.0, 0.0]])
    for tri in seg:
        assert point_triangle_distance(pts, tri[None]) == pytest.approx([3.0, 2.0, 5.0, 2.0], abs=1e-9)


def test_point_triangle_distance_large_problems_match_brute_force():
    """Above the brute-force size the distances come from a spatial index: same values."""
    rng = np.random.default_rng(1)
    tris = rng.random((700, 3, 3)) * 20.0
    pts = rng.random((900, 3)) * 24.0 - 2.0
    assert len(pts) * len(tris) > BRUTE_FORCE_PAIRS
    step = BRUTE_FORCE_PAIRS // len(tris)  # chunks small enough for the brute-force path
    brute = np.concatenate([point_triangle_distance(pts[i:i + step], tris) for i in range(0, len(pts), step)])
    assert point_triangle_distance(pts, tris) == pytest.approx(brute, abs=1e-9)


def test_pruning_drops_pieces_inside_another():
    big, inner, beside = box(0, 10, 0, 10, 0, 10), box(2, 4, 2, 4, 0, 10), box(10, 12, 0, 10, 0, 10)
    c = Cover.of([("big", big), ("inner", inner), ("beside", beside), ("again", box(0, 10, 0, 10, 0, 10))]).pruned()
    assert [p.name for p in c.pieces] == ["big", "beside"]


def test_merging_meets_the_budget_at_the_least_added_volume():
    row = [box(0, 1, 0, 1, 0, 1), box(1, 2, 0, 1, 0, 1), box(5, 6, 0, 1, 0, 1)]
    c = Cover.of((str(i), b) for i, b in enumerate(row)).within(2)
    assert len(c) == 2 and c.merged == 1
    assert sorted(p.name for p in c.pieces) == ["0+1", "2"]  # the touching pair merges for nothing
    assert sum(p.volume for p in c.pieces) == pytest.approx(3.0)


def test_a_moved_cover_moves_its_points():
    T = np.eye(4)
    T[:3, 3] = (1.0, 2.0, 3.0)
    c = Cover.of([("cube", box(0, 1, 0, 1, 0, 1))]).moved(T)
    assert c.pieces[0].points.min(axis=0) == pytest.approx([1, 2, 3])


@functools.cache
def _jobs(name: str) -> list[col.Job]:
    d = design(name)
    return [j for b in families.session(d).collision_batches() for j in b.jobs]


@functools.cache
def _constructed(name: str) -> tuple[dict, dict]:
    """What the build's construct step accepts and rejects for a design."""
    return col.construct(_jobs(name), design(name).params.sim.covers)


@pytest.mark.parametrize("name", SIM_DESIGNS)
def test_every_link_of_every_design_gets_its_construction(name):
    """Each collision mesh's cover passes the default check: neither surface more than
    0.5 mm outside the other, volumes within 1 %, pieces within the budget."""
    cfg = design(name).params.sim.covers
    jobs = _jobs(name)
    assert all(j.cover is not None for j in jobs)
    accepted, rejected = _constructed(name)
    assert rejected == {} and set(accepted) == {j.name for j in jobs}
    for r in accepted.values():
        f = r.fit
        assert r.method == "construct" and 1 <= len(r.hulls) <= cfg.max_pieces
        assert f.outward_mm <= TOL_MM and f.inward_mm <= TOL_MM, (r.name, f)
        assert f.outside_pct + f.missing_pct <= TOL_PCT, (r.name, f)
    if "palm_envelope" in accepted:
        assert abs(accepted["palm_envelope"].fit.excess_pct) < 2.0


def test_the_v7_collision_fits_its_envelope_by_independent_sampling():
    """Whole surfaces sampled both ways with trimesh (not the check's difference regions):
    no point of the collision's surface more than 0.5 mm outside the envelope, no point of
    the envelope's surface more than 0.5 mm outside the collision."""
    import trimesh

    from dashcad.geometry.solid import arrays
    jobs = _jobs("v7")
    accepted, _ = _constructed("v7")
    for job in jobs:
        env = trimesh.Trimesh(job.vertices, job.faces, process=False)
        hulls = trimesh.Trimesh(*arrays(union([Manifold.hull_points(v.tolist()) for v, _ in accepted[job.name].hulls])),
                                process=False)
        for src, dst in ((hulls, env), (env, hulls)):
            corners = src.vertices[::max(1, len(src.vertices) // 200)]
            pts = np.vstack([trimesh.sample.sample_surface(src, 500, seed=1)[0], corners])
            out = pts[~dst.contains(pts)]
            if len(out):
                assert point_triangle_distance(out, dst.triangles).max() <= TOL_MM, job.name


def test_cavities_never_become_collision_geometry():
    """Where the tendon channels and the palm's passages run inside the part, they lie
    inside the collision: filled, never modelled."""
    from dashcad.families.hand.layout import hand_layout
    from dashcad.families.hand.parts import finger as finger_part
    p = design("v7").params
    lay = hand_layout(p)
    fl = lay.finger
    accepted, _ = _constructed("v7")
    checked = 0
    for link in ("proximal", "middle", "distal"):
        start = fl.link_start(link)
        hulls = [Piece("", v) for v, _ in accepted[f"finger_{link}_envelope"].hulls]
        envelope = finger_part.link_cover(fl, link).pieces  # exact (checked above): inside-the-part test
        bored = [(ch.x, ch.y, z) for ch in fl.channels for z in np.linspace(0.0, fl.length(link), 25)
                 if z <= ch.z_anchor - start and any(e.contains([(ch.x, ch.y, z)]) for e in envelope)]
        assert all(any(h.contains([q], 1e-6) for h in hulls) for q in bored), link
        checked += len(bored)
    assert checked > 20
    palm = [Piece("", v) for v, _ in accepted["palm_envelope"].hulls]
    mids = [(np.asarray(s.a) + np.asarray(s.b)) / 2 for s in lay.palm.passages]
    assert mids and all(any(h.contains([q]) for h in palm) for q in mids if q[1] > 0)


def test_a_rejected_cover_falls_back_with_a_note(tmp_path):
    """A cover that misses part of its solid is caught; without CoACD settings the link
    gets its hull (with them, CoACD: see test_collision) and the note says why."""
    solid = union([box(0, 10, 0, 10, 0, 10), cylinder_z(6, 10, 14, 5, 5)])
    from dashcad.geometry.solid import arrays
    v, f = arrays(solid)
    wrong = Cover.of([("block only", box(0, 10, 0, 10, 0, 10))])
    job = col.Job("lump", v, f, cover=wrong)
    cfg = design("v7").params.sim.covers
    r = col.decompose([job], None, "construct", covers_cfg=cfg, cache_dir=tmp_path)["lump"]
    assert r.method == "hull" and "construction cover rejected" in r.note and "4.00 mm outside it" in r.note
    assert r.fit.inward_mm == 0 and r.fit.outward_mm > 0.5  # the hull, measured like any result
    right = col.Job("lump", v, f, cover=wrong + Cover.of([("stub", cylinder_z(6, 10, 14, 5, 5))]))
    assert col.decompose([right], None, "construct", covers_cfg=cfg)["lump"].method == "construct"


def test_envelope_meshes_rebuild_exactly_in_float64():
    solid = cylinder_z(8, 0, 10)
    from dashcad.geometry.solid import arrays
    v, f = arrays(solid)
    assert solid64(v, f).volume() == pytest.approx(solid.volume(), rel=1e-12)


def _visual_of(job: str, meshes: dict) -> str:
    """The model mesh a collision mesh stands for (same frame)."""
    if job in meshes and not job.endswith("_envelope"):
        return job
    return job.removesuffix("_envelope")


@pytest.mark.parametrize("calibrated", [False, True])
@pytest.mark.parametrize("name", ["v7", "delta-pp"])
def test_every_envelope_holds_the_models_own_mesh(name, calibrated):
    """Each collision envelope sits in its model mesh's frame and contains it (it only
    fills what no neighbour reaches), also for a delta whose model follows a calibration."""
    import dataclasses
    d = design(name)
    if calibrated:
        if d.family.name != "delta":
            pytest.skip("only the delta's model follows a calibration")
        from dashcad.families.delta.schema import CalibrationStd, DeltaCalibration
        k = d.params.kinematics
        cal = DeltaCalibration(k.leg_length_mm - 2.0, k.actuator_spacing_mm + 1.5, k.platform_spacing_mm,
                               k.joint_offset_mm + 1.0, (0.0, 0.0, 0.0), CalibrationStd(0.1, 0.1, 0.1, (0.1,) * 3),
                               "test", "0" * 64, 10)
        d = dataclasses.replace(d, params=dataclasses.replace(d.params, calibration=cal))
    session = families.session(d)
    meshes = session.meshes()
    for job in (j for b in session.collision_batches() for j in b.jobs):
        env, vis = solid64(job.vertices, job.faces), solid64(*meshes[_visual_of(job.name, meshes)])
        assert (vis - env).volume() <= 1e-6 * vis.volume(), job.name
        assert env.volume() >= vis.volume() * (1 - 1e-9), job.name


def test_hulls_stand_proud_of_the_visual_mesh_only_over_filled_cavities():
    """Against the visual mesh (not the envelope) a hull may stand proud only where the
    envelope fills a cavity (tendon channels, knot counterbores, screw counterbores, the
    motor pockets the motors fill): the envelope holds the whole visual mesh, and the hulls
    are within 0.5 mm of the envelope (above). Measured on v7, worst outward distance to the
    visual mesh (mm): knuckle 0.0, proximal 1.98 and distal 1.98 (knot counterbores 2 mm
    deep), middle 0.72 (channel mouths), palm 1.24, top plate 2.99, arm mount 5.49 (screw
    counterbores), motor housing 10.2 (motor pockets)."""
    from dashcad.families.hand.model import ALL_FINGERS, FINGER_LINKS
    from dashcad.geometry.solid import transform
    d = design("v7")
    s = families.session(d)
    meshes, lay = s.meshes(), s.layout()
    visual = {f"finger_{k}_envelope": solid64(*meshes[f"finger_{k}"]) for k in FINGER_LINKS}
    visual["palm_envelope"] = union([solid64(*meshes["palm"])] + [
        transform(solid64(*meshes["finger_base"]), lay.palm.T_palm_finger[f]) for f in ALL_FINGERS])
    for key in ("top_plate", "arm_mount"):
        visual[key] = solid64(*meshes[key])
    visual["motor_housing_envelope"] = solid64(*meshes["motor_housing"])
    for job in _jobs("v7"):
        env = solid64(job.vertices, job.faces)
        assert (visual[job.name] - env).volume() <= 1e-6 * visual[job.name].volume(), job.name


@pytest.mark.parametrize("contains", [True, False])
def test_the_fit_of_a_hull_that_holds_its_solid_matches_the_closed_form(contains):
    """An L (two 10 mm thick slabs) and its convex hull: the hull adds the 10 x 10
    triangle over the inner corner (500 mm^3 of 3000, 16.67 %), whose slanted face stands
    at most 5 mm (its middle) off the L; measured without booleans (``contains``) and
    with them, the same."""
    ell = Manifold.cube([20, 10, 10]) + Manifold.cube([10, 20, 10])
    h = ell.hull()
    got = fit([h], ell, contains=contains)
    assert got.excess_pct == pytest.approx(100 * 500 / 3000, abs=1e-6)
    assert got.outside_pct == pytest.approx(100 * 500 / 3000, abs=1e-6)
    assert got.missing_pct == pytest.approx(0.0, abs=1e-9) and got.inward_mm == pytest.approx(0.0, abs=1e-9)
    assert got.outward_mm == pytest.approx(5.0, abs=1e-6 if contains else 0.05)
    same = fit([Manifold.cube([20, 20, 10]).hull()], Manifold.cube([20, 20, 10]), contains=contains)  # its own hull
    assert same.excess_pct == pytest.approx(0.0, abs=1e-9) and same.outward_mm == 0.0
    for w in (2.0, 0.6):  # a nearly convex solid: a narrow slot under its hull's face stands w / 2 off
        slotted = Manifold.cube([100, 100, 100]) - Manifold.cube([w, 20, 10]).translate([40, 40, 90])
        assert fit([slotted.hull()], slotted, contains=contains).outward_mm == pytest.approx(w / 2, abs=1e-6)
