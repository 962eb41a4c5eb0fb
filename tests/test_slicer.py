"""The 3MF beds in a real slicer: every bed of every design in params/ slices in
PrusaSlicer (Debian's prusa-slicer) for its printer with all extrusion inside the bed,
PrusaSlicer keeps the embedded per-object settings for every copy, and its filament agrees
with dashcad's estimate. Plus the bed packing's own properties (no slicer needed)."""

from __future__ import annotations

import functools
import hashlib
import io
import json
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import ALL_DESIGNS, design

from dashcad.build import BuildOptions, build
from dashcad.cli import cli
from dashcad.export.threemf import Bed, BedObject, bed_bytes
from dashcad.fabrication.gcode import summarize
from dashcad.fabrication.printed import Footprint, fits_bed, plan_beds

PRUSA = shutil.which("prusa-slicer")
needs_prusa = pytest.mark.skipif(PRUSA is None, reason="prusa-slicer is not installed (apt-get install prusa-slicer)")
FAST = ("delta-pp", "pp")  # one small bed (the hinged delta_top, 2 s on an idle machine) in the default run


# ---- the packing ------------------------------------------------------------------------

def _overlap(a, b, gap):
    return all(abs(a[i] - b[i]) * 2 < a[i + 2] + b[i + 2] + 2 * gap - 1e-6 for i in (0, 1))


@pytest.mark.parametrize("bed,parts", [
    ((200, 148), [Footprint("mount", 114.8, 146.1, 1), Footprint("pulley", 21, 21, 12)]),
    ((60, 130), [Footprint("bar", 100, 30, 3)]),  # fits only turned
    ((300, 300), [Footprint("a", 80, 20, 7), Footprint("b", 33, 47, 5), Footprint("c", 120, 90, 2)]),
])
def test_beds_hold_every_copy_inside_the_margin_without_overlap(bed, parts):
    margin, gap = 5.0, 8.0
    beds = plan_beds(parts, bed, margin, gap)
    size = {p.name: (p.width_mm, p.depth_mm) for p in parts}
    copies = sorted((q.name, q.copy) for b in beds for q in b)
    assert copies == sorted((p.name, k) for p in parts for k in range(p.quantity))
    for b in beds:
        rects = []
        for q in b:
            w, h = size[q.name][::-1] if q.turned else size[q.name]
            assert margin - 1e-6 <= q.x_mm - w / 2 and q.x_mm + w / 2 <= bed[0] - margin + 1e-6
            assert margin - 1e-6 <= q.y_mm - h / 2 and q.y_mm + h / 2 <= bed[1] - margin + 1e-6
            rects.append((q.x_mm, q.y_mm, w, h))
        assert not any(_overlap(r, s, gap) for i, r in enumerate(rects) for s in rects[i + 1:])
    if bed == (60, 130):
        assert all(q.turned for b in beds for q in b)


def test_a_part_that_fits_no_bed_is_a_parameter_error_naming_it(params_copy, tmp_path):
    """delta_top (120.5 x 104.3 mm) fits a 125 x 110 mm bed, but not with the 5 mm margin."""
    assert fits_bed(146.1, 114.8, (200, 148), 5) and not fits_bed(120.5, 104.3, (125, 110), 5)
    with open(params_copy / "delta-pp.yaml", "a") as f:
        f.write("printers:\n  ultimaker_s5: {build_volume_mm: [125, 110, 300]}\n")
    out = tmp_path / "out"
    r = CliRunner().invoke(cli, ["--params", str(params_copy), "build", "delta-pp", "--out", str(out), "--only",
                                 "print", "-q", "--no-preview"])
    assert r.exit_code == 2 and "Traceback" not in r.output
    for piece in ("templates/delta.yaml", "print.printer", "part 'delta_top'", "5 mm margin", "turned 90 degrees",
                  "fix:"):
        assert piece in r.stderr, (piece, r.stderr)
    assert not out.exists() or not list(out.iterdir())  # nothing half-written


# ---- PrusaSlicer ------------------------------------------------------------------------

@functools.cache
def _printed(name: str, root: str):
    out = build(design(name), BuildOptions(out_dir=root, only="print", preview=False)).out
    return out, json.loads((out / "manifest.json").read_text())


_SLICED: dict[str, dict] = {}


def _bed_key(path) -> str:
    """Identical beds of different designs are sliced once (only the title differs)."""
    z = zipfile.ZipFile(path)
    h = hashlib.sha256()
    for n in sorted(z.namelist()):
        data = z.read(n)
        if n == "3D/3dmodel.model":
            data = b"\n".join(li for li in data.split(b"\n") if b'name="Title"' not in li)
        h.update(n.encode() + data)
    return h.hexdigest()


def _slice(path, work) -> dict:
    key = _bed_key(path)
    if key not in _SLICED:
        gcode, rt = work / f"{key[:16]}.gcode", work / f"{key[:16]}.rt.3mf"
        r = subprocess.run([PRUSA, "--loglevel", "1", "--export-gcode", "--dont-arrange", "-o", str(gcode), str(path)],
                           capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, (path.name, r.stdout[-2000:], r.stderr[-2000:])
        subprocess.run([PRUSA, "--loglevel", "1", "--export-3mf", "--dont-arrange", "-o", str(rt), str(path)],
                       capture_output=True, text=True, timeout=300, check=True)
        cfg = ET.fromstring(zipfile.ZipFile(rt).read("Metadata/Slic3r_PE_model.config"))
        loaded = {o.find("metadata[@key='name']").get("value"): (
            int(o.get("instances_count")), {m.get("key"): m.get("value") for m in o.findall("metadata")})
            for o in cfg.findall("object")}
        _SLICED[key] = {"gcode": summarize(gcode.read_text(encoding="utf-8", errors="replace")), "loaded": loaded}
        gcode.unlink()
    return _SLICED[key]


@needs_prusa
@pytest.mark.parametrize("name,material", [FAST] + [pytest.param(n, None, marks=pytest.mark.slow) for n in ALL_DESIGNS])
def test_every_bed_slices_inside_the_bed(name, material, tmp_path_factory):
    out, m = _printed(name, str(tmp_path_factory.getbasetemp() / "beds"))
    pr = m["targets"]["print"]
    bed_xy = tuple(pr["printer"]["build_volume_mm"][:2])
    parts = {e["name"]: e for e in pr["parts"]}
    work = tmp_path_factory.mktemp("gcode")
    layer = design(name).params.print.layer_height_mm
    for plate in pr["plates"]:
        for bed in plate["beds"] if material in (None, plate["material"]) else []:
            got = _slice(out / bed["file"], work)
            g = got["gcode"]
            assert g.inside(bed_xy), (bed["file"], g.x_mm, g.y_mm, bed_xy)
            assert g.config["bed_shape"] == f"0x0,{bed_xy[0]:g}x0,{bed_xy[0]:g}x{bed_xy[1]:g},0x{bed_xy[1]:g}"
            # every copy kept its object's settings: the per-object metadata PrusaSlicer loaded
            for part, n in bed["parts"].items():
                count, keys = got["loaded"][part]
                assert count == n
                assert {k: keys.get(k) for k in parts[part]["slicer_settings"]} == parts[part]["slicer_settings"]
            tallest = max(parts[p]["bbox_mm"][2] for p in bed["parts"])
            assert max(g.layer_z_mm) == pytest.approx(tallest, abs=layer + 1e-6)
            assert all(abs(z / layer - round(z / layer)) < 1e-3 for z in g.layer_z_mm), "off the embedded layers"
            estimate = sum(parts[p]["mass_g"] * n for p, n in bed["parts"].items())
            assert g.filament_g == pytest.approx(estimate, rel=0.15), (bed["file"], g.filament_g, estimate)


@needs_prusa
def test_hinged_parts_print_their_thin_walls(tmp_path_factory):
    """delta_top's 0.375 mm hinges are thinner than a line: its object turns PrusaSlicer's
    thin-wall detection on, which a profile with the classic perimeter generator needs."""
    out, m = _printed("delta-pp", str(tmp_path_factory.getbasetemp() / "beds"))
    bed = next(b for pl in m["targets"]["print"]["plates"] for b in pl["beds"] if "delta_top" in b["parts"])
    got = _slice(out / bed["file"], tmp_path_factory.mktemp("gcode"))
    assert got["loaded"]["delta_top"][1]["thin_walls"] == "1"
    assert all("thin_walls" not in e["slicer_settings"] for e in m["targets"]["print"]["parts"]
               if e["name"] != "delta_top")


def test_slicer_settings_are_what_the_estimates_assume():
    m = design("v7").params.print
    from dashcad.export.printfiles import object_settings, print_profile
    from dashcad.fabrication.printed import printed
    from dashcad.families import session
    parts = session(design("v7")).parts()
    s = object_settings(printed(parts["palm"]), m)
    assert s == {"layer_height": "0.2", "perimeters": "3", "fill_density": "25%", "top_solid_layers": "7",
                 "bottom_solid_layers": "7"}
    prof = print_profile(design("v7").params, "pla")
    assert prof["bed_shape"] == "0x0,200x0,200x148,0x148" and prof["filament_density"] == "1.24"
    assert prof["first_layer_height"] == "0.2" and prof["filament_max_volumetric_speed"] == "8"


def test_names_from_parameter_files_are_escaped():
    """Material and part names come from YAML: any text is written as escaped XML."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    odd = 'a&b "c" <d>'
    data = bed_bytes(Bed(odd, "dashcad", odd, (1, 0, 0, 1), (BedObject(odd, v, f, ((10, 10, True),), {"k": odd}),),
                         {"printer_notes": "x\ny"}))
    z = zipfile.ZipFile(io.BytesIO(data))
    model = ET.fromstring(z.read("3D/3dmodel.model"))
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    assert model.find("m:resources/m:object", ns).get("name") == odd
    assert model.find("m:resources/m:basematerials/m:base", ns).get("name") == odd
    assert model.find("m:build/m:item", ns).get("transform") == "0 1 0 -1 0 0 0 0 1 10 10 0"
    cfg = ET.fromstring(z.read("Metadata/Slic3r_PE_model.config"))
    assert cfg.find("object/metadata[@key='k']").get("value") == odd
    assert z.read("Metadata/Slic3r_PE.config").decode().splitlines()[1:] == ["; printer_notes = x y"]


def test_3mf_numbers_are_formatted_one_way_however_many_at_once():
    """The batch formatter gives each value the single-value formatter's text (no '-0', no
    trailing zeros), so a bed's bytes do not depend on how its meshes were formatted."""
    from dashcad.export.threemf import num, nums
    rng = np.random.default_rng(3)
    values = np.concatenate([rng.normal(size=2000) * 10.0 ** rng.integers(-6, 4, 2000),
                             [0.0, -0.0, -4e-6, 5e-6, -5e-6, 1.5, 2.0, 100.0, -100.0, 1e-7, 99999.999995]])
    assert nums(values) == [num(v) for v in values]
    assert nums(np.zeros(0)) == []
