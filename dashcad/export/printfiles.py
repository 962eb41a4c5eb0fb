"""Print outputs: one binary STL per part (mm, laid flat on z = 0) and one 3MF plate per
material holding every copy, plus the numbers the manifest records about each part."""

from __future__ import annotations

import dataclasses
import hashlib
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dashcad import __version__, frames
from dashcad.analysis.printmodel import PrintEstimate, estimate
from dashcad.errors import GeometryError
from dashcad.export.stl import write_stl
from dashcad.export.threemf import PlateObject, write_3mf
from dashcad.parts.solid import arrays


@dataclass(frozen=True)
class PrintedPart:
    """A part placed for printing: mesh in the print frame and its numbers."""

    name: str
    material: str
    quantity: int
    vertices: np.ndarray
    faces: np.ndarray
    volume_mm3: float
    area_mm2: float
    bbox_mm: tuple[float, float, float]
    thin_regions: tuple = ()
    infill: float | None = None


_PRINTED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def printed(part) -> PrintedPart:
    """The part oriented and placed on the bed (computed once per part object)."""
    if part not in _PRINTED:
        _PRINTED[part] = _printed(part)
    return _PRINTED[part]


def part_estimate(part, params) -> tuple[PrintedPart, PrintEstimate]:
    """The printed part and its fill factor, mass and print time, with the design's print
    settings (and the part's own infill when it has one). The one place these numbers
    come from: manifest, preview, metrics, diff and the simulation masses all read it."""
    pp = printed(part)
    return pp, estimate(pp.volume_mm3, pp.area_mm2, pp.bbox_mm[2], params.materials[pp.material],
                        settings_for(pp, params.print))


def _printed(part) -> PrintedPart:
    v, f = arrays(part.solid)
    T = part.print_transform()
    w = frames.apply(T, v)
    tri = w[f]
    area = float(np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum() / 2)
    size = w.max(axis=0) - w.min(axis=0)
    return PrintedPart(part.name, part.material, part.quantity, w, f, float(part.solid.volume()), area,
                       tuple(float(round(s, 4)) for s in size), tuple(r.moved(T) for r in part.thin_regions),
                       part.infill)


def settings_for(pp: PrintedPart, settings):
    """The print settings of one part (its own infill, when it has one)."""
    return settings if pp.infill is None else dataclasses.replace(settings, infill=pp.infill)


def fits(size, volume) -> bool:
    """Fits the build volume, allowing a 90 degree turn on the bed."""
    sx, sy, sz = size
    bx, by, bz = volume
    return sz <= bz and ((sx <= bx and sy <= by) or (sx <= by and sy <= bx))


def shelf_pack(footprints: list[tuple[str, float, float]], bed: tuple[float, float], gap: float):
    """Place rectangles row by row on beds of size ``bed``; returns {(name, copy): (x, y)}
    (centres) and the number of beds used. Beds after the first sit side by side in +x."""
    bx, by = bed
    out, bed_i, x, y, row_h = {}, 0, gap, gap, 0.0
    counts: dict[str, int] = {}
    for name, w, h in footprints:
        if x + w + gap > bx and x > gap:
            x, y, row_h = gap, y + row_h + gap, 0.0
        if y + h + gap > by and y > gap:
            bed_i, x, y, row_h = bed_i + 1, gap, gap, 0.0
        k = counts.get(name, 0)
        counts[name] = k + 1
        out[(name, k)] = (bed_i * (bx + 20.0) + x + w / 2 - bx / 2, y + h / 2 - by / 2)
        x += w + gap
        row_h = max(row_h, h)
    return out, bed_i + 1


def write_print(parts: dict, params, design_name: str, out: Path) -> dict:
    """Write print/<part>.stl and print/<material>.3mf; return the manifest's print section."""
    pdir = out / "print"
    pdir.mkdir(parents=True, exist_ok=True)
    printer = params.printers[params.print.printer]
    entries, by_material = [], {}
    for name in sorted(parts):
        part = parts[name]
        pp, est = part_estimate(part, params)
        if not fits(pp.bbox_mm, printer.build_volume_mm):
            bx, by, bz = printer.build_volume_mm
            raise GeometryError(
                f"part '{name}' ({pp.bbox_mm[0]:.0f} x {pp.bbox_mm[1]:.0f} x {pp.bbox_mm[2]:.0f} mm as printed) "
                f"does not fit the {printer.name} ({bx:.0f} x {by:.0f} x {bz:.0f} mm)\n"
                "  fix:  choose a larger printer (print.printer) or shrink the part")
        data = write_stl(pdir / f"{name}.stl", pp.vertices, pp.faces, f"dashcad {__version__} {design_name} {name} mm")
        entries.append({
            "name": name,
            "file": f"print/{name}.stl",
            "sha256": hashlib.sha256(data).hexdigest(),
            "material": pp.material,
            "quantity": pp.quantity,
            "triangles": int(len(pp.faces)),
            "volume_mm3": round(pp.volume_mm3, 3),
            "area_mm2": round(pp.area_mm2, 3),
            "fill_factor": round(est.fill_factor, 4),
            "mass_g": round(est.mass_g, 3),
            "print_time_h": round(est.time_s / 3600, 3),
            "bbox_mm": list(pp.bbox_mm),
            "printer": params.print.printer,
            "fits_printer": True,
            "orientation": getattr(part, "note", ""),
        })
        by_material.setdefault(pp.material, []).append(pp)
    plates = []
    for mat_key in sorted(by_material):
        mat = params.materials[mat_key]
        items = by_material[mat_key]
        foot = []
        for pp in sorted(items, key=lambda q: -q.bbox_mm[0] * q.bbox_mm[1]):
            foot += [(pp.name, pp.bbox_mm[0], pp.bbox_mm[1])] * pp.quantity
        pos, beds = shelf_pack(foot, printer.build_volume_mm[:2], params.print.part_spacing_mm)
        objects = [PlateObject(pp.name, pp.vertices, pp.faces,
                               tuple(pos[(pp.name, k)] for k in range(pp.quantity))) for pp in items]
        data = write_3mf(pdir / f"{mat_key}.3mf", f"{design_name} {mat.name}", f"dashcad {__version__}",
                         mat.name, mat.color, objects)
        plates.append({"material": mat_key, "file": f"print/{mat_key}.3mf",
                       "sha256": hashlib.sha256(data).hexdigest(),
                       "parts": {pp.name: pp.quantity for pp in items}, "beds": beds})
    totals: dict[str, dict] = {}
    for e in entries:
        t = totals.setdefault(e["material"], {"mass_g": 0.0, "print_time_h": 0.0, "pieces": 0})
        t["mass_g"] = round(t["mass_g"] + e["mass_g"] * e["quantity"], 3)
        t["print_time_h"] = round(t["print_time_h"] + e["print_time_h"] * e["quantity"], 3)
        t["pieces"] += e["quantity"]
    return {"printer": {"key": params.print.printer, "name": printer.name,
                        "build_volume_mm": list(printer.build_volume_mm), "nozzle_mm": params.print.nozzle_mm},
            "parts": entries, "plates": plates, "totals": totals}
