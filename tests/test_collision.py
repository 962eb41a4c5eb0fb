"""Collision: construction covers by default (checked, per-link method in the manifest),
CoACD per link where asked or where a cover fails, cached, budgeted, isolated with a
fallback."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import PARAMS, design

from dashcad.cli import cli
from dashcad.export import collision as col
from dashcad.families.hand.layout.finger import finger_layout
from dashcad.families.hand.parts.finger import link_solid
from dashcad.geometry.solid import arrays


def _job(link: str) -> col.Job:
    p = design("v7").params
    fl = finger_layout(p)
    return col.Job(f"finger_{link}_envelope", *arrays(link_solid(fl, link, cavities=False)))


def test_decomposition_is_cached_by_mesh_and_settings(tmp_path):
    cfg = design("v7").params.sim.coacd
    job = _job("middle")
    first = col.decompose([job], cfg, cache_dir=tmp_path)[job.name]
    assert first.method == "coacd" and not first.cached and 1 <= len(first.hulls) <= cfg.max_hulls
    assert 0 <= first.excess_pct < 15
    again = col.decompose([job], cfg, cache_dir=tmp_path)[job.name]
    assert again.cached and all(np.array_equal(a[0], b[0]) for a, b in zip(first.hulls, again.hulls, strict=True))
    # the same mesh, re-ordered, hits the same entry; other settings do not
    v, f = job.vertices, job.faces
    order = np.random.default_rng(1).permutation(len(f))
    shuffled = col.Job(job.name, v, f[order])
    assert col.decompose([shuffled], cfg, cache_dir=tmp_path)[job.name].cached
    finer = dataclasses.replace(cfg, threshold=0.08)
    assert not col.decompose([job], finer, cache_dir=tmp_path)[job.name].cached
    variants = (cfg, finer, dataclasses.replace(cfg, seed=1))
    keys = {col.cache_key(job, col.coacd_settings(c), c.max_hulls) for c in variants}
    assert len(keys) == 3


def test_convex_links_need_no_coacd(tmp_path):
    cfg = design("v7").params.sim.coacd
    r = col.decompose([_job("knuckle")], cfg, cache_dir=tmp_path)["finger_knuckle_envelope"]
    assert r.method == "convex" and len(r.hulls) == 1 and r.excess_pct == pytest.approx(0, abs=1e-3)
    assert not list((tmp_path / "coacd").rglob("*.npz"))  # only its measured fit is kept (fit/)


def test_measured_fits_are_cached_and_a_damaged_entry_is_healed(tmp_path):
    """The deviation measurement is read back from the cache bit for bit; an entry that
    fails its checksum is reported once, deleted and measured again."""
    cfg = design("v7").params.sim.coacd
    job = _job("knuckle")
    first = col.decompose([job], cfg, method="hull", cache_dir=tmp_path)[job.name].fit
    [entry] = (tmp_path / "fit").glob("*.npz")
    again = col.start([job], cfg, method="hull", cache_dir=tmp_path)
    assert again.results()[job.name].fit == first and again.warnings == []
    data = bytearray(entry.read_bytes())
    data[-5] ^= 0xFF
    entry.write_bytes(bytes(data))
    healed = col.start([job], cfg, method="hull", cache_dir=tmp_path)
    assert healed.results()[job.name].fit == first
    [w] = healed.warnings
    assert "damaged fit" in w and "recomputed" in w


def test_hull_budget_is_enforced_by_merging():
    cubes = []
    for i in range(5):
        v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float) + (3 * i, 0, 0)
        cubes.append(col.convex_hull(v))
    merged = col.merge_to_budget(cubes, 2)
    assert len(merged) == 2
    assert sum(col.mesh_volume(*h) for h in merged) >= 5.0


def test_a_crashing_coacd_falls_back_to_a_hull(tmp_path, monkeypatch):
    cfg = design("v7").params.sim.coacd
    monkeypatch.setenv("DASHCAD_COACD_FAULT", "finger_distal")
    r = col.decompose([_job("distal")], cfg, cache_dir=tmp_path)["finger_distal_envelope"]
    assert r.method == "fallback" and len(r.hulls) == 1 and "exit code" in r.note


def test_a_hanging_coacd_times_out(tmp_path):
    cfg = dataclasses.replace(design("v7").params.sim.coacd, timeout_s=0.05)
    r = col.decompose([_job("proximal")], cfg, cache_dir=tmp_path)["finger_proximal_envelope"]
    assert r.method == "fallback" and "timed out" in r.note


def test_build_with_a_faulty_link_gives_a_valid_model(tmp_path, monkeypatch):
    import mujoco
    monkeypatch.setenv("DASHCAD_COACD_FAULT", "finger_distal")
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", "v7", "--out", str(tmp_path / "out"),
                                 "--only", "sim", "--cache", str(tmp_path / "cache"), "-q", "--collision", "coacd"])
    assert r.exit_code == 0, r.output
    assert "warning: collision for finger_distal_envelope" in r.stderr and "convex hull" in r.stderr
    m = json.loads((tmp_path / "out/v7/manifest.json").read_text())
    sim = m["targets"]["sim"]
    assert sim["collision"]["finger_distal_envelope"]["method"] == "fallback"
    assert sim["collision"]["finger_proximal_envelope"]["method"] == "coacd"
    assert any("finger_distal" in w for w in m["warnings"])
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "out/v7/sim/scene.xml"))
    d = mujoco.MjData(model)
    for _ in range(500):
        mujoco.mj_step(model, d)
    assert np.all(np.isfinite(d.qpos))


def test_only_targets_and_carry_over(tmp_path, coacd_cache):
    out = tmp_path / "out"
    base = ["--params", str(PARAMS), "build", "v7", "--out", str(out), "--cache", str(coacd_cache), "-q"]
    assert CliRunner().invoke(cli, base + ["--only", "print", "--no-preview"]).exit_code == 0
    assert not (out / "v7/sim").exists()
    r = CliRunner().invoke(cli, base + ["--only", "sim", "--collision", "hull", "--no-preview"])
    assert r.exit_code == 0
    m = json.loads((out / "v7/manifest.json").read_text())
    assert set(m["targets"]) == {"print", "sim"} and (out / "v7/print/finger.stl").is_file()
    r = CliRunner().invoke(cli, base + ["--collision", "hull", "--no-preview"])
    assert "up to date" in r.output


@pytest.mark.slow
def test_full_v7_build_with_coacd(tmp_path, coacd_cache):
    import mujoco
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", "v7", "--out", str(tmp_path), "--cache",
                                 str(coacd_cache), "-q", "--collision", "coacd"])
    assert r.exit_code == 0, r.output
    m = json.loads((tmp_path / "v7/manifest.json").read_text())
    methods = {k: v["method"] for k, v in m["targets"]["sim"]["collision"].items()}
    assert methods["finger_proximal_envelope"] == "coacd" and methods["palm_envelope"] == "coacd"
    assert methods["finger_knuckle_envelope"] == "convex" and methods["top_plate"] in ("convex", "hull")
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "v7/sim/scene.xml"))
    assert model.ngeom > 40


def test_a_fingertip_change_re_decomposes_only_the_distal_link(params_copy, tmp_path, coacd_cache):
    from dashcad.build import BuildOptions, build
    from dashcad.families import load_design
    opts = BuildOptions(out_dir=tmp_path, only="sim", collision="coacd", cache_dir=coacd_cache, preview=False)
    build(load_design("v7", params_copy), opts)  # warms the cache (a no-op if another test did)
    (params_copy / "v7tip.yaml").write_text(
        "schema_version: 1\nextends: v7\nfinger: {fingertip: {thickness_mm: 8.0}}\n")
    res = build(load_design("v7tip", params_copy), opts)
    fresh = {k for k, v in res.collision_stats.items() if v["method"] == "coacd" and not v["cached"]}
    assert fresh == {"finger_distal_envelope"}
    assert res.collision_stats["palm_envelope"]["cached"] and res.collision_stats["finger_proximal_envelope"]["cached"]


def test_construct_is_the_default_and_the_manifest_says_what_each_link_got(tmp_path):
    r = CliRunner().invoke(cli, ["--params", str(PARAMS), "build", "v7", "--out", str(tmp_path), "--only", "sim",
                                 "--cache", str(tmp_path / "cache"), "-q"])
    assert r.exit_code == 0, r.output
    m = json.loads((tmp_path / "v7/manifest.json").read_text())
    collision = m["targets"]["sim"]["collision"]
    assert set(collision) == {"palm_envelope", "top_plate", "motor_housing_envelope", "arm_mount"} | {
        f"finger_{k}_envelope" for k in ("knuckle", "proximal", "middle", "distal")}
    for name, c in collision.items():
        assert c["method"] == "construct", name
        assert c["outward_deviation_mm"] <= 0.5 and c["inward_deviation_mm"] <= 0.5 and 1 <= c["hulls"] <= 12
        assert {"excess_volume_pct", "missing_volume_pct", "outside_volume_pct"} <= set(c) and "piece" in c["note"]
    assert collision["palm_envelope"]["excess_volume_pct"] < 2.0
    # within the 12-piece budget every construction cover is exact (merging: tests/test_covers.py)
    assert all(c["outward_deviation_mm"] == 0 and "merged to the budget" not in c["note"] for c in collision.values())
    assert not (tmp_path / "cache" / "coacd").exists()  # no CoACD ran
    xml = (tmp_path / "v7/sim/dash_v7.xml").read_text()
    fingers = sum(c["hulls"] for k, c in collision.items() if k.startswith("finger_"))
    palm_link = sum(c["hulls"] for k, c in collision.items() if not k.startswith("finger_"))
    # every piece is a geom; the MCP cylinder's (one per base, knuckle and proximal) are flexures
    assert xml.count('class="collision" mesh=') + xml.count('class="flexure" mesh=') == palm_link + 4 * fingers
    assert xml.count('class="flexure" mesh=') == 3 * 4


def test_a_non_convex_fingertip_falls_back_to_coacd_for_the_distal_link_only(params_copy, tmp_path, coacd_cache):
    """A plug-in tip whose end is not convex: construction cannot say, so its distal link
    (and only it) is decomposed by CoACD, with the reason in the manifest."""
    from dashcad.build import BuildOptions, build
    from dashcad.families import load_design
    from dashcad.families.hand import fingertips
    from dashcad.geometry.primitives import box, hull, slab_points, union

    def notched(p, start, z0, z1, t):  # a tip with a notch across its end: two prongs
        pad = hull(np.vstack([slab_points(start, z0), slab_points(start, z1 - 3.0)]))
        w, y = p.width_mm / 2, p.thickness_mm / 2
        return union([pad, box(-w + 0.5, -2.0, y - t + 0.5, y - 0.5, z1 - 3.5, z1),
                      box(2.0, w - 0.5, y - t + 0.5, y - 0.5, z1 - 3.5, z1)])

    shape = fingertips.FingertipShape("notched", "two prongs", notched, lambda p: p.fingertip.thickness_mm,
                                      lambda p: 3.0)
    fingertips.register(shape)
    try:
        (params_copy / "v7n.yaml").write_text(
            "schema_version: 1\nextends: v7\nfinger: {fingertip: {shape: notched}}\n")
        res = build(load_design("v7n", params_copy),
                    BuildOptions(out_dir=tmp_path, only="sim", cache_dir=coacd_cache, preview=False))
    finally:
        fingertips.unregister("notched")
    c = res.manifest["targets"]["sim"]["collision"]
    assert c["finger_distal_envelope"]["method"] == "coacd"
    assert "construction cover rejected" in c["finger_distal_envelope"]["note"]
    assert {k for k, v in c.items() if v["method"] != "construct"} == {"finger_distal_envelope"}


def test_a_cube_dropped_on_the_palm_rests_flat(sim_root):
    """A 40 mm cube dropped onto the v7 palm face (gravity into the palm) comes to rest
    within 0.5 degrees of flat, 20 mm above the face (CoACD's palm hull tilted it 2.8)."""
    import mujoco
    from conftest import sim_build
    folder = sim_build("v7", sim_root)
    thickness = design("v7").params.palm.thickness_mm / 1000
    spec = mujoco.MjSpec.from_file(str(folder / "sim/scene.xml"))
    spec.option.gravity = [0.0, 9.81, 0.0]  # the palm's face looks along -y in the scene
    hand = spec.compile()
    d0 = mujoco.MjData(hand)
    mujoco.mj_forward(hand, d0)
    R, origin = d0.xmat[hand.body("palm").id].reshape(3, 3), d0.xpos[hand.body("palm").id].copy()
    normal = R @ np.array([0.0, 0.0, 1.0])
    for x_mm, y_mm in ((0.0, 50.0), (-20.0, 45.0)):  # clear of the thumb (x 0, y 16) and the bosses
        spec = mujoco.MjSpec.from_file(str(folder / "sim/scene.xml"))
        spec.option.gravity = [0.0, 9.81, 0.0]
        cube = spec.worldbody.add_body(name="cube", pos=R @ np.array([x_mm / 1000, y_mm / 1000, thickness + 0.023])
                                       + origin)
        cube.add_freejoint()
        cube.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.02] * 3, density=300)
        m = spec.compile()
        d = mujoco.MjData(m)
        d.qpos[:hand.nq], d.ctrl[:] = hand.key_qpos[0], hand.key_ctrl[0]
        for _ in range(int(1.0 / m.opt.timestep)):
            mujoco.mj_step(m, d)
        adr = m.jnt_qposadr[m.body("cube").jntadr[0]]
        Rc = np.zeros(9)
        mujoco.mju_quat2Mat(Rc, d.qpos[adr + 3:adr + 7])
        tilt = min(np.degrees(np.arccos(min(1.0, abs(Rc.reshape(3, 3)[:, k] @ normal)))) for k in range(3))
        height_mm = 1000 * ((d.qpos[adr:adr + 3] - origin) @ normal - thickness)
        assert tilt < 0.5 and height_mm == pytest.approx(20.0, abs=0.3), (x_mm, y_mm, tilt, height_mm)
        assert np.linalg.norm(d.qvel[-6:]) < 1e-3


@pytest.mark.slow
def test_benchmark_runs_and_incremental_builds_are_cheap():
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-m", "dashcad.bench", "--no-naive", "--runs", "1", "--json"],
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    steps = {(s["method"], s["step"]): s["seconds"] for s in data["steps"]}
    cold, warm = steps[("construct", "cold")], steps[("construct", "warm")]
    # ratios of steps of the same run, so a slower hour or a busy machine slows both sides
    assert warm < 0.6 * cold and cold < 0.6 * steps[("coacd", "cold")], steps
    assert {r["pipeline"] for r in data["quality"]} == {"construct", "coacd", "hull"}
    assert all(r["method"] == "construct" for r in data["quality"] if r["pipeline"] == "construct")
