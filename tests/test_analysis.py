"""dashcad diff, metrics and render."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import PARAMS, design

from dashcad.analysis.diff import diff
from dashcad.cli import cli
from dashcad.families.hand.metrics import VOXEL_MM, hand_metrics


def run(*args):
    return CliRunner().invoke(cli, ["--params", str(PARAMS), *args], catch_exceptions=False)


def verdicts(a, b):
    d = diff(design(a), design(b))
    return d, {p["part"]: p["verdict"] for p in d["parts"]}


def test_v4_to_v5_reprints_only_the_fingers():
    d, v = verdicts("v4", "v5")
    assert [r["part"] for r in d["reprint"]] == ["finger"] and d["reprint"][0]["quantity"] == 4
    assert v["finger"] == "changed" and all(v[p] == "identical" for p in v if p != "finger")
    keys = {c["key"] for c in d["parameters"]}
    assert {"finger.mcp.diameter_mm", "finger.dip_crease.width_mm", "finger.fingertip.thickness_mm"} <= keys
    finger = next(p for p in d["parts"] if p["part"] == "finger")
    assert finger["removed_mm3"] > 0 and finger["max_deviation_mm"] > 0.5
    sim = {c["key"] for c in d["simulation"]}
    assert "joint if_dip range_deg" in sim and "joint if_mcp_fwd stiffness_nmm" in sim


def test_v6_to_v7_reuses_the_fingers():
    d, v = verdicts("v6", "v7")
    assert v["finger"] == "moved" and "finger" in d["reuse"]
    assert v["palm"] == "changed" and v["top_plate"] == "changed"
    assert v["motor_housing"] == v["arm_mount"] == v["pulley"] == "identical"
    assert {r["part"] for r in d["reprint"]} == {"palm", "top_plate"}


def test_v2_to_v3_needs_a_new_motor_housing():
    d, v = verdicts("v2", "v3")
    assert v["motor_housing"] == "changed" and "motor_housing" in {r["part"] for r in d["reprint"]}


def test_a_design_against_itself_is_identical():
    d, v = verdicts("v5", "v5")
    assert set(v.values()) == {"identical"} and d["reprint"] == [] and d["parameters"] == []
    assert d["simulation"] == []


def test_a_parameter_that_shapes_nothing_reprints_nothing(params_copy):
    from dashcad.families import load_design
    (params_copy / "v7b.yaml").write_text("schema_version: 1\nextends: v7\ndescription: renamed\n"
                                          "reference: {hand_length_mm: 205}\n")
    d = diff(load_design("v7", params_copy), load_design("v7b", params_copy))
    assert d["parameters"] and d["reprint"] == []


def test_diff_cli_text_json_and_picture(tmp_path):
    r = run("diff", "v4", "v5")
    assert r.exit_code == 0 and "reprint for v5" in r.output and "finger" in r.output and "x4" in r.output
    r = run("diff", "v6", "v7", "--json")
    data = json.loads(r.output)
    assert {p["part"]: p["verdict"] for p in data["parts"]}["finger"] == "moved"
    png = tmp_path / "v6-v7.png"
    r = run("diff", "v6", "v7", "--png", str(png))
    assert r.exit_code == 0 and png.is_file()
    from PIL import Image
    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    orange = (np.abs(img - (255, 140, 25)).sum(axis=2) < 60).sum()
    blue = (np.abs(img - (76, 140, 255)).sum(axis=2) < 80).sum()
    assert orange > 2000 and blue > 2000  # changed palm and moved fingers are visible


@pytest.mark.parametrize("args, message", [
    (("diff", "v7", "v99"), "not in"),
    (("diff", "v7", "v7", "--png", "/nonexistent-folder/x.png"), "does not exist"),
    (("diff", "v7", "v6", "--png", "picture.jpg"), "must be a .png"),
    (("render", "v7", "--pose", "wave"), "unknown pose"),
    (("metrics", "v42"), "not in"),
])
def test_bad_input_exits_2(args, message):
    r = run(*args)
    assert r.exit_code == 2 and message in r.stderr and "Traceback" not in r.output


def test_diff_of_a_hand_against_a_delta(params_copy):
    (params_copy / "tiny-delta.yaml").write_text("schema_version: 1\nextends: delta\n")
    r = CliRunner().invoke(cli, ["--params", str(params_copy), "diff", "v7", "tiny-delta"])
    assert r.exit_code == 2 and "cannot diff" in r.stderr


@pytest.fixture(scope="module")
def m7():
    return hand_metrics(design("v7"))


def test_metrics_follow_the_geometry(m7):
    p = design("v7").params
    assert m7["palm_width_mm"] == pytest.approx(p.palm.width_mm)
    f = p.finger
    # hand calculation: the middle finger's mount y + base standoff + MCP cylinder + phalanges (it stands straight)
    expected = p.fingers["mf"].position_mm[1] + f.base_standoff_mm + f.mcp.height_mm + f.proximal_length_mm \
        + f.middle_length_mm + f.distal_length_mm
    assert m7["hand_length_mm"] == pytest.approx(expected, abs=1e-6)
    assert m7["hand_index"] == pytest.approx(100 * m7["palm_width_mm"] / m7["hand_length_mm"], abs=0.01)
    assert m7["phalanges_mm"] == {"proximal": 45.0, "middle": 18.0, "distal": 35.0}
    # each part's mass lies between its infill-only and its solid mass (density x volume)
    from conftest import hand_parts_of
    for name, part in hand_parts_of("v7").items():
        solid_g = p.materials[part.material].density_g_cm3 * part.solid.volume() / 1000
        assert p.print.infill * solid_g < m7["parts"][name]["mass_g"] <= solid_g * 1.0001
    assert m7["printed_mass_g"] == pytest.approx(sum(q["mass_g"] * q["quantity"] for q in m7["parts"].values()), abs=1)
    assert m7["reference"]["hand_length_mm"] == 204


@pytest.mark.parametrize("name", ["v2", "v3", "v4", "v5", "v6", "v7"])
def test_hand_length_reproduces_table_9_1(name):
    """Table 9.1's hand length (crease below the palm to the middle fingertip) from the model,
    with one set of defaults for every version (v1's tables disagree: see the hand README)."""
    from dashcad.families.hand.metrics import hand_length_mm
    d = design(name)
    ref = d.params.reference.hand_length_mm
    assert hand_length_mm(d.family.session(d).model()) == pytest.approx(ref, rel=0.02)


def test_workspace_is_bounded_by_the_finger(m7):
    from dashcad.families.hand.metrics import workspace
    from dashcad.model.chain import fk_points, joint_ranges_rad
    d = design("v7")
    model = d.family.session(d).model()
    tip = next(s for s in model.sites if s.name == "if_tip")
    ws = workspace(model, "if", grid=8)
    pts = np.array(list(ws.voxels)) * VOXEL_MM
    # every voxel is within reach: |tip - knuckle| <= distance at the zero pose (+ a voxel)
    knuckle = model.link("if_knuckle").T_parent_link[:3, 3]
    zero_tip = fk_points(model, tip.link, tip.pos_mm, np.zeros((1, 4)))[0]
    reach = np.linalg.norm(zero_tip - knuckle)
    assert np.linalg.norm(pts + VOXEL_MM / 2 - knuckle, axis=1).max() <= reach + 2 * VOXEL_MM
    assert tuple(np.floor(zero_tip / VOXEL_MM).astype(int)) in ws.voxels
    # a wider curl range gives a bigger workspace (v5's 13 mm DIP crease vs v3's 8.9)
    assert hand_metrics(design("v5"))["workspace_cm3"]["if"] > hand_metrics(design("v3"))["workspace_cm3"]["if"]
    assert len(joint_ranges_rad(model, tip.link)) == 4
    assert m7["opposability_cm3"]["mf"] > 0  # v7's thumb is opposite the middle finger


def test_metrics_cli_compare_table():
    r = run("metrics", "--compare", "v1", "v2", "v3", "v4", "v5", "v6", "v7")
    assert r.exit_code == 0
    lines = r.output.splitlines()
    assert all(v in lines[0] for v in ("v1", "v4", "v7"))
    assert any(line.startswith("hand index") for line in lines) and "102.0 (102)" in r.output


def test_render_poses_headless(tmp_path):
    from PIL import Image
    images = {}
    for pose in ("home", "curl"):
        out = tmp_path / f"{pose}.png"
        r = run("render", "v7", "--pose", pose, "-o", str(out), "--size", "320")
        assert r.exit_code == 0, r.output
        images[pose] = np.asarray(Image.open(out).convert("RGB")).astype(int)
        h, w = images[pose].shape[:2]
        assert max(h, w) == 320 and min(h, w) >= 160 and images[pose].std() > 10  # shaped like the hand, not blank
    a, b = images["home"], images["curl"]
    assert a.shape != b.shape or np.abs(a - b).mean() > 2  # the pose shows


def test_a_picture_takes_the_shape_of_what_it_shows():
    """A box 50 x 50 x 200 mm seen level is a picture twice as tall as wide (the most
    allowed; it is four times); seen from above, square; a 200 x 100 slab from above,
    twice as wide as tall."""
    from dashcad.render import framed_size
    corners = np.array(np.meshgrid([0, 1], [0, 1], [0, 1], indexing="ij")).reshape(3, -1).T.astype(float)
    tall = corners * [50, 50, 200]
    assert framed_size(tall, 0.0, 0.0, 320) == (160, 320)
    assert framed_size(corners * [200, 200, 20], 0.0, -90.0, 320) == (320, 320)
    assert sorted(framed_size(corners * [200, 100, 5], 0.0, -90.0, 320)) == [160, 320]


def test_build_preview_is_a_picture(tmp_path):
    from PIL import Image
    r = run("build", "v5", "--out", str(tmp_path), "--only", "print", "-q")
    assert r.exit_code == 0
    img = np.asarray(Image.open(tmp_path / "v5/preview.png").convert("RGB")).astype(int)
    assert img.shape[0] > 300 and img.shape[1] > 600 and img.std() > 20


def test_the_workspace_grid_is_the_forward_kinematics_of_every_grid_point():
    """fk_grid_points (level by level) gives fk_points of the full product grid, and the
    packed voxel keys give the row-wise unique voxels."""
    from dashcad.families.hand.metrics import voxel_keys, workspace
    from dashcad.model.chain import fk_grid_points, fk_points, joint_ranges_rad
    model = design("v7").family.session(design("v7")).model()
    tip = next(s for s in model.sites if s.name == "th_tip")
    axes = [np.linspace(lo, hi, n) for (lo, hi), n in zip(joint_ranges_rad(model, tip.link), (3, 4, 5, 6),
                                                            strict=True)]
    q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
    grid = fk_grid_points(model, tip.link, tip.pos_mm, axes)
    assert grid.shape == (360, 3) and np.abs(grid - fk_points(model, tip.link, tip.pos_mm, q)).max() < 1e-9
    pts = np.random.default_rng(0).normal(size=(4000, 3)) * 80
    k = voxel_keys(pts, VOXEL_MM)
    rows = np.unique(np.floor(pts / VOXEL_MM).astype(np.int64), axis=0)
    assert len(k) == len(rows) and np.all(np.diff(k) > 0)
    a, b = workspace(model, "th", 6), workspace(model, "if", 6)
    assert a.shared(b) == len(a.voxels & b.voxels) and len(a.voxels) == len(a.keys)
