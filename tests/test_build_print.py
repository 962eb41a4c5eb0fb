"""dashcad build (print target) and the CLI around it, through click's CliRunner."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import pytest
import trimesh
from click.testing import CliRunner
from conftest import PARAMS, design

import dashcad
from dashcad.cli import cli
from dashcad.fingerprint import code_fingerprint, package_fingerprint


def run(*args, env=None):
    r = CliRunner(env=env).invoke(cli, list(args), catch_exceptions=False)
    return r


@pytest.fixture(scope="module")
def v7_print(tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    r = run("--params", str(PARAMS), "build", "v7", "--out", str(out), "--only", "print", "-q")
    assert r.exit_code == 0, r.output
    return out / "v7"


def _digests(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_print_outputs_and_manifest(v7_print):
    m = json.loads((v7_print / "manifest.json").read_text())
    assert m["dashcad"] and m["design"] == "v7" and m["params_hash"] == design("v7").params_hash
    pr = m["targets"]["print"]
    assert pr["printer"]["key"] == "flashforge_creator_pro_2"
    names = {e["name"]: e for e in pr["parts"]}
    assert set(names) == {"finger", "palm", "top_plate", "motor_housing", "arm_mount", "pulley"}
    assert names["finger"]["quantity"] == 4 and names["pulley"]["quantity"] == 12
    p = design("v7").params
    for e in pr["parts"]:
        data = (v7_print / e["file"]).read_bytes()
        import hashlib
        assert hashlib.sha256(data).hexdigest() == e["sha256"] == m["files"][e["file"]]
        n = int.from_bytes(data[80:84], "little")
        assert len(data) == 84 + 50 * n == 84 + 50 * e["triangles"]  # binary STL
        mat = p.materials[e["material"]]
        assert e["mass_g"] == pytest.approx(mat.density_g_cm3 * e["fill_factor"] * e["volume_mm3"] / 1000, rel=1e-3)
        assert e["fits_printer"] and 0 < e["fill_factor"] <= 1
    finger = trimesh.load(v7_print / "print/finger.stl")
    f = p.finger  # millimetres, upright: socket depth + standoff + MCP + phalanges (10 + 15 + 8 + 98)
    tall = f.base_height_mm + f.base_standoff_mm + f.mcp.height_mm + f.proximal_length_mm + f.middle_length_mm \
        + f.distal_length_mm
    assert finger.bounds[1][2] == pytest.approx(tall, abs=1e-3) == 131.0
    assert (v7_print / "preview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_3mf_beds_hold_the_quantities_inside_the_bed(v7_print):
    """One file per bed; together the beds of a material hold every copy; each bed's parts
    lie inside the bed less its margin, in the slicer's frame (origin at the bed corner)."""
    m = json.loads((v7_print / "manifest.json").read_text())
    pr = m["targets"]["print"]
    bx, by, _ = pr["printer"]["build_volume_mm"]
    margin = pr["printer"]["bed_margin_mm"]
    assert [b["file"] for b in pr["plates"][1]["beds"]] == ["print/pla-1.3mf", "print/pla-2.3mf", "print/pla-3.3mf"]
    for plate in pr["plates"]:
        total: dict[str, int] = {}
        for bed in plate["beds"]:
            scene = trimesh.load(v7_print / bed["file"])
            counts: dict[str, int] = {}
            for node in scene.graph.nodes_geometry:
                _, geom = scene.graph[node]
                key = scene.geometry[geom].metadata.get("name", geom)
                counts[key] = counts.get(key, 0) + 1
            assert sorted(counts.values()) == sorted(bed["parts"].values())
            lo, hi = scene.bounds
            assert lo[0] >= margin - 1e-3 and lo[1] >= margin - 1e-3 and lo[2] == pytest.approx(0, abs=1e-4)
            assert hi[0] <= bx - margin + 1e-3 and hi[1] <= by - margin + 1e-3
            xml = zipfile.ZipFile(v7_print / bed["file"]).read("3D/3dmodel.model").decode()
            assert 'unit="millimeter"' in xml and "<basematerials" in xml and "slic3rpe:Version3mf" in xml
            assert xml.count("<item ") == sum(bed["parts"].values())
            for name, n in bed["parts"].items():
                total[name] = total.get(name, 0) + n
        assert total == plate["parts"]


def test_same_parameters_same_bytes(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        assert run("--params", str(PARAMS), "build", "v7", "--out", str(out), "--only", "print", "-q").exit_code == 0
    da, db = _digests(a / "v7"), _digests(b / "v7")
    assert da.keys() == db.keys() and all(da[k] == db[k] for k in da), [k for k in da if da[k] != db[k]]


def test_rebuild_with_nothing_changed_is_skipped(v7_print):
    before = _digests(v7_print)
    r = run("--params", str(PARAMS), "build", "v7", "--out", str(v7_print.parent), "--only", "print", "-q")
    assert r.exit_code == 0 and "up to date" in r.output
    assert _digests(v7_print) == before
    # a damaged output is noticed and rebuilt
    (v7_print / "print/palm.stl").write_bytes(b"broken")
    r = run("--params", str(PARAMS), "build", "v7", "--out", str(v7_print.parent), "--only", "print", "-q")
    assert "up to date" not in r.output and _digests(v7_print) == before


BAD = {
    "typo": ("palm:\n  widht_mm: 90\n", ["palm.widht_mm", "90", "unknown key", "did you mean 'width_mm'"]),
    "type": ("palm:\n  width_mm: wide\n", ["palm.width_mm", "'wide'", "must be a number", "fix:"]),
    "range": ("palm:\n  width_mm: 120\n", ["palm.width_mm", "120", "Table 7.1", "fix:"]),
    "crease": ("finger:\n  dip_crease: {width_mm: 30}\n", ["finger.dip_crease.width_mm", "30", "narrower", "fix:"]),
    "extends": (None, ["extends", "'v99'", "must exist", "fix:"]),
    "yaml": ("palm: [\n", ["malformed YAML", "fix:"]),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_bad_input_exits_2_and_leaves_outputs_untouched(kind, params_copy, tmp_path):
    out = tmp_path / "out"
    assert run("--params", str(params_copy), "build", "v7", "--out", str(out), "--only", "print", "-q").exit_code == 0
    before = _digests(out / "v7")
    body, expect = BAD[kind]
    text = "schema_version: 1\nextends: v99\n" if body is None else "schema_version: 1\nextends: v6\n" + body
    (params_copy / "v7.yaml").write_text(text)
    r = run("--params", str(params_copy), "build", "v7", "--out", str(out), "--only", "print", "-q")
    assert r.exit_code == 2
    assert "Traceback" not in r.output and "v7.yaml" in r.stderr
    for piece in expect:
        assert piece in r.stderr, (piece, r.stderr)
    assert _digests(out / "v7") == before
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no half-written folders


def test_failure_during_the_build_leaves_outputs_untouched(params_copy, tmp_path):
    out = tmp_path / "out"
    assert run("--params", str(params_copy), "build", "v7", "--out", str(out), "--only", "print", "-q").exit_code == 0
    before = _digests(out / "v7")
    with open(params_copy / "v7.yaml", "a") as f:  # the fingers no longer fit this printer
        f.write("printers:\n  flashforge_creator_pro_2: {build_volume_mm: [200, 148, 100]}\n")
    r = run("--params", str(params_copy), "build", "v7", "--out", str(out), "--only", "print", "-q")
    assert r.exit_code == 2 and "does not fit" in r.stderr and "fix:" in r.stderr
    assert _digests(out / "v7") == before
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def test_unknown_design_and_list_show_new(params_copy, tmp_path):
    r = run("--params", str(params_copy), "build", "v77")
    assert r.exit_code == 2 and "v77" in r.stderr and "did you mean" in r.stderr and "Traceback" not in r.output
    r = run("--params", str(params_copy), "list")
    assert r.exit_code == 0 and all(v in r.output for v in ("v1", "v7-wedge", "dash_hand"))
    r = run("--params", str(params_copy), "show", "v5")
    assert r.exit_code == 0 and "width_mm: 13.0" in r.output and "Table 5.3" in r.output
    r = run("--params", str(params_copy), "new", "v8", "--from", "v7")
    assert r.exit_code == 0 and (params_copy / "v8.yaml").is_file()
    assert "extends: v7" in (params_copy / "v8.yaml").read_text()
    r = run("--params", str(params_copy), "new", "v8", "--from", "v7")
    assert r.exit_code == 2 and "already exists" in r.stderr
    r = run("show", "v8", env={"DASHCAD_PARAMS": str(params_copy)})
    assert r.exit_code == 0 and "v8" in r.output


def test_design_given_as_a_path_outside_params(tmp_path):
    mine = tmp_path / "designs"
    mine.mkdir()
    (mine / "wide.yaml").write_text("schema_version: 1\nextends: v7\npalm: {width_mm: 96}\n")
    r = run("--params", str(PARAMS), "build", str(mine / "wide.yaml"), "--out", str(tmp_path / "out"),
            "--only", "print", "-q", "--no-preview")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "out/wide/print/palm.stl").is_file()


def test_other_code_rebuilds_what_the_same_parameters_built(tmp_path, monkeypatch):
    import dashcad.build
    args = ("--params", str(PARAMS), "build", "v7", "--out", str(tmp_path), "--only", "print", "-q")
    assert run(*args).exit_code == 0
    assert json.loads((tmp_path / "v7/manifest.json").read_text())["dashcad_code"] == code_fingerprint()
    assert "up to date" in run(*args).output
    monkeypatch.setattr(dashcad.build, "code_fingerprint", lambda: "another-copy")
    r = run(*args)
    assert r.exit_code == 0 and "up to date" not in r.output
    assert json.loads((tmp_path / "v7/manifest.json").read_text())["dashcad_code"] == "another-copy"


def test_the_code_fingerprint_follows_the_files_not_their_times_or_caches(tmp_path):
    import os
    import shutil
    pkg = tmp_path / "pkg"
    shutil.copytree(Path(dashcad.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    first = package_fingerprint(pkg)
    assert first == code_fingerprint()  # the copy is this code
    (pkg / "__pycache__").mkdir(exist_ok=True)
    (pkg / "__pycache__" / "x.pyc").write_bytes(b"cache")
    os.utime(pkg / "build.py", (0, 0))
    assert package_fingerprint(pkg) == first
    (pkg / "README.swp").write_text("an editor's backup")  # not code
    assert package_fingerprint(pkg) == first
    (pkg / "families/hand/fingertips/extra.py").write_text("# a user's new fingertip shape\n")
    assert package_fingerprint(pkg) != first
